//! The ground truth's passes (common.wgsl + supersampled.wgsl, and reduce.wgsl).
//!
//! Texel-aligned: `gt_shade` writes the shaded level-0 texels (`render::shade_texel`),
//! then one `reduce_main` pass per level applies the reduction step R (`pyramid::reduce`,
//! with exact integer overlaps), so level k is `render::ground_truth_texel_aligned`
//! without a CPU round trip; the levels are kept until the shading or the surface
//! changes, and `gt_main` shows one of them. Perspective: `gt_main` supersamples the
//! view as `render::supersampled_perspective` does, with another random pattern. Each
//! pass comes in the three lights (the shading's, shadowed, an environment), the latter
//! two made when first drawn; the kept levels are of one shading and one light's data.

use crate::desc::{PaneDesc, View};
use crate::lights::{Lit, env_entries, vis_entry};
use crate::panes::PaneTargets;
use crate::pipelines::{
    bind_group, compute_pipeline, dispatch_8x8, dispatch_8x8_passes, layouts, storage_entry,
    texture_entry, uniform_entry,
};
use crate::pyramids::SurfaceTextures;
use crate::shaders::{LightKind, ground_truth_source, reduce_source};
use crate::textures::float_texture;
use crate::uniforms::{PaneUniforms, SourceShape};
use ndfscope_core::lobes::Shading;
use std::collections::HashMap;
use wgpu::{BindingResource::TextureView as Tv, TextureViewDimension as Dim};

/// One level of the texel-aligned ground truth.
struct Level {
    _texture: wgpu::Texture,
    view: wgpu::TextureView,
}

/// The main and the shading pass of one light (under an environment the main pass of the
/// perspective view and the shading pass sum over chunks of its texels: `env_main`,
/// `shade`; the texel-aligned view's `main` reads a level).
struct Passes {
    main: wgpu::ComputePipeline,
    shade: wgpu::ComputePipeline,
    env_main: Option<wgpu::ComputePipeline>,
}

/// The environment's texels one pass sums over (lavapipe stops an invocation's loops at
/// 65535 iterations in all, env.wgsl): 16384 for the shading pass (one iteration each),
/// 16384 / spp for the supersampled view.
fn env_chunk(spp: u32) -> u32 {
    (16384 / spp.max(1)).max(1)
}

/// What the kept levels were shaded with besides the shading: the light and the
/// generation of its data.
type LightKey = (LightKind, u64);

/// The ground truth's pipelines and its texel-aligned levels.
pub(crate) struct GroundTruthRenderer {
    layouts: HashMap<LightKind, (wgpu::BindGroupLayout, wgpu::PipelineLayout)>,
    reduce_layout: wgpu::BindGroupLayout,
    passes: HashMap<LightKind, Passes>,
    reduce: wgpu::ComputePipeline,
    /// Bound as the level shown where no level is read (perspective, the shading pass).
    dummy_level: wgpu::TextureView,
    /// Levels 0..n of R_k of the shaded texels, for the shading and light they were
    /// made with.
    levels: Option<(Shading, LightKey, Vec<Level>)>,
}

/// A multiplier coprime to `n` near `0.618 n` (the row stride of the N-rooks pattern of
/// the supersampled ground truth).
pub(crate) fn lattice_stride(n: u32) -> u32 {
    fn gcd(a: u32, b: u32) -> u32 {
        if b == 0 { a } else { gcd(b, a % b) }
    }
    if n <= 2 {
        return 1;
    }
    let mut g = ((n as f64) * 0.618_033_988_75).round() as u32;
    while gcd(g, n) != 1 {
        g += 1;
    }
    g
}

impl GroundTruthRenderer {
    pub fn new(device: &wgpu::Device) -> GroundTruthRenderer {
        // supersampled.wgsl: uniforms, the radiance written, the albedo, the level-0
        // normals, the texel-aligned level shown; gt_shadowed.wgsl V_x, env.wgsl the
        // environment.
        let base = [
            uniform_entry(0),
            storage_entry(1),
            texture_entry(3, Dim::D2),
            texture_entry(4, Dim::D2),
            texture_entry(5, Dim::D2),
        ];
        let light_layouts: HashMap<_, _> = LightKind::ALL
            .iter()
            .map(|&light| {
                let mut entries = base.to_vec();
                match light {
                    LightKind::Direction => {}
                    LightKind::Shadowed => entries.push(vis_entry(6)),
                    LightKind::Environment => entries.extend(env_entries()),
                }
                (light, layouts(device, "ground truth", &entries))
            })
            .collect();
        let (reduce_layout, reduce_pipeline_layout) = layouts(
            device,
            "reduce",
            &[texture_entry(0, Dim::D2), storage_entry(1)],
        );
        let reduce = compute_pipeline(
            device,
            &reduce_pipeline_layout,
            reduce_source(),
            "reduce_main",
            "reduce",
        );
        let dummy_level = float_texture(
            device,
            "no level",
            (1, 1, 1),
            1,
            wgpu::TextureUsages::TEXTURE_BINDING,
        )
        .create_view(&Default::default());
        let mut r = GroundTruthRenderer {
            layouts: light_layouts,
            reduce_layout,
            passes: HashMap::new(),
            reduce,
            dummy_level,
            levels: None,
        };
        r.ensure_passes(device, LightKind::Direction);
        r
    }

    /// Make the passes of `light` if they are not made yet.
    fn ensure_passes(&mut self, device: &wgpu::Device, light: LightKind) {
        if self.passes.contains_key(&light) {
            return;
        }
        let src = ground_truth_source(light);
        let layout = &self.layouts[&light].1;
        let env = light == LightKind::Environment;
        let main = compute_pipeline(device, layout, &src, "gt_main", &format!("gt {light:?}"));
        let shade = compute_pipeline(
            device,
            layout,
            &src,
            if env { "gt_env_shade" } else { "gt_shade" },
            &format!("gt shade {light:?}"),
        );
        let env_main = env.then(|| compute_pipeline(device, layout, &src, "gt_env_main", "gt env"));
        self.passes.insert(
            light,
            Passes {
                main,
                shade,
                env_main,
            },
        );
    }

    /// The shape of what the ground truth shows: the surface's levels, 3 channels.
    pub fn shape(s: &SurfaceTextures) -> SourceShape {
        SourceShape {
            levels: s.levels,
            channels: 3,
            color_channels: 0,
            linear: true,
        }
    }

    /// Drop the texel-aligned levels (the surface changed).
    pub fn forget_levels(&mut self) {
        self.levels = None;
    }

    /// The bind group of a pass writing `out` over `texels` texels or pixels, with its
    /// environment's passes in chunks of `chunk` texels.
    #[allow(clippy::too_many_arguments)]
    fn group(
        &self,
        device: &wgpu::Device,
        uniforms: &wgpu::Buffer,
        out: &wgpu::TextureView,
        s: &SurfaceTextures,
        level: &wgpu::TextureView,
        lit: &Lit,
        (texels, chunk): (u32, u32),
    ) -> (wgpu::BindGroup, Vec<u32>) {
        let mut resources = vec![
            (0, uniforms.as_entire_binding()),
            (1, Tv(out)),
            (3, Tv(&s.albedo)),
            (4, Tv(&s.normals)),
            (5, Tv(level)),
        ];
        resources.extend(lit.resources.iter().cloned());
        let passes = lit.env.map(|e| e.passes(device, texels, chunk));
        if let Some(p) = &passes {
            resources.extend(p.resources());
        }
        let group = bind_group(
            device,
            "ground truth",
            &self.layouts[&lit.kind].0,
            &resources,
        );
        (group, passes.map_or(Vec::new(), |p| p.offsets))
    }

    /// Make the texel-aligned levels 0..=k for `desc.shading` and the light (kept
    /// while both stay the same; a deeper level extends them).
    #[allow(clippy::too_many_arguments)]
    fn ensure_levels(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        desc: &PaneDesc,
        s: &SurfaceTextures,
        k: usize,
        lit: &Lit,
    ) {
        let usage = wgpu::TextureUsages::STORAGE_BINDING
            | wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_SRC;
        let key = (lit.kind, lit.generation);
        let mut levels = match self.levels.take() {
            Some((sh, lk, lv)) if sh == desc.shading && lk == key && !lv.is_empty() => lv,
            _ => {
                let texture = float_texture(device, "gt level 0", (s.map_w, s.map_h, 1), 1, usage);
                let view = texture.create_view(&Default::default());
                let mut u = PaneUniforms::new(desc, s, Self::shape(s));
                u.pane_size = [s.map_w, s.map_h];
                let buffer =
                    crate::pipelines::uniform_buffer::<PaneUniforms>(device, "gt shade uniforms");
                queue.write_buffer(&buffer, 0, bytemuck::bytes_of(&u));
                let texels = (s.map_w * s.map_h, env_chunk(1));
                let (group, offsets) =
                    self.group(device, &buffer, &view, s, &self.dummy_level, lit, texels);
                dispatch_8x8_passes(
                    encoder,
                    &self.passes[&lit.kind].shade,
                    &group,
                    (s.map_w, s.map_h),
                    None,
                    &offsets,
                );
                vec![Level {
                    _texture: texture,
                    view,
                }]
            }
        };
        let (mw, mh) = (s.map_w as usize, s.map_h as usize);
        while levels.len() <= k {
            let n = levels.len();
            let (w, h) = ndfscope_core::pyramid::level_size(mw, mh, n);
            let (w, h) = (w as u32, h as u32);
            let texture = float_texture(device, "gt level", (w, h, 1), 1, usage);
            let view = texture.create_view(&Default::default());
            let group = bind_group(
                device,
                "reduce",
                &self.reduce_layout,
                &[(0, Tv(&levels[n - 1].view)), (1, Tv(&view))],
            );
            dispatch_8x8(encoder, &self.reduce, &group, (w, h));
            levels.push(Level {
                _texture: texture,
                view,
            });
        }
        self.levels = Some((desc.shading, key, levels));
    }

    /// Record the radiance pass of ground-truth pane `desc` (of the pane's size), after
    /// the levels it needs, lit as `light` (with its data's generation and bindings).
    #[allow(clippy::too_many_arguments)]
    pub fn render(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        desc: &PaneDesc,
        s: &SurfaceTextures,
        target: &PaneTargets,
        stamps: Option<&wgpu::QuerySet>,
        lit: &Lit,
    ) {
        self.ensure_passes(device, lit.kind);
        let u = PaneUniforms::new(desc, s, Self::shape(s));
        let shown = match desc.view {
            View::TexelAligned { .. } => {
                let k = u.level as usize;
                self.ensure_levels(device, queue, encoder, desc, s, k, lit);
                self.levels.as_ref().map(|(_, _, lv)| &lv[k].view)
            }
            // (A shape other than the plane, and a parallax view, are refused before:
            // PaneDesc::check.)
            View::Perspective(_) | View::Shape { .. } | View::TexelAlignedParallax { .. } => None,
        };
        queue.write_buffer(&target.uniforms, 0, bytemuck::bytes_of(&u));
        let level = shown.unwrap_or(&self.dummy_level);
        let pixels = (target.width * target.height, env_chunk(u.spp));
        let (group, mut offsets) = self.group(
            device,
            &target.uniforms,
            &target.radiance_view,
            s,
            level,
            lit,
            pixels,
        );
        let passes = &self.passes[&lit.kind];
        let pipeline = match (&passes.env_main, &desc.view) {
            (Some(p), View::Perspective(_)) => p,
            _ => {
                // The texel-aligned view reads a level: one pass.
                offsets.truncate(1);
                &passes.main
            }
        };
        dispatch_8x8_passes(
            encoder,
            pipeline,
            &group,
            (target.width, target.height),
            stamps,
            &offsets,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::lattice_stride;

    /// The N-rooks pattern visits every row once only if the stride is coprime to spp.
    #[test]
    fn lattice_stride_is_coprime_to_spp() {
        fn gcd(a: u32, b: u32) -> u32 {
            if b == 0 { a } else { gcd(b, a % b) }
        }
        for n in 1..=2048u32 {
            let g = lattice_stride(n);
            assert_eq!(gcd(g, n), 1, "spp {n}: stride {g}");
            assert!(g >= 1 && (n <= 2 || g < n), "spp {n}: stride {g}");
            let rows: std::collections::HashSet<u32> = (0..n).map(|i| (i * g) % n).collect();
            assert_eq!(rows.len(), n as usize, "spp {n}: rows repeat");
        }
    }
}
