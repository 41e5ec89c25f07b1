//! The ground truth's passes (common.wgsl + supersampled.wgsl, and reduce.wgsl).
//!
//! Texel-aligned: `gt_shade` writes the shaded level-0 texels (`render::shade_texel`),
//! then one `reduce_main` pass per level applies the reduction step R (`pyramid::reduce`,
//! with exact integer overlaps), so level k is `render::ground_truth_texel_aligned`
//! without a CPU round trip; the levels are kept until the shading or the surface
//! changes, and `gt_main` shows one of them. Perspective: `gt_main` supersamples the
//! view as `render::supersampled_perspective` does, with another random pattern.

use crate::desc::{PaneDesc, View};
use crate::panes::PaneTargets;
use crate::pipelines::{
    bind_group, compute_pipeline, dispatch_8x8, dispatch_8x8_timed, layouts, storage_entry,
    texture_entry, uniform_entry,
};
use crate::pyramids::SurfaceTextures;
use crate::shaders::{ground_truth_source, reduce_source};
use crate::textures::float_texture;
use crate::uniforms::{PaneUniforms, SourceShape};
use ndfscope_core::lobes::Shading;
use wgpu::{BindingResource::TextureView as Tv, TextureViewDimension as Dim};

/// One level of the texel-aligned ground truth.
struct Level {
    _texture: wgpu::Texture,
    view: wgpu::TextureView,
}

/// The ground truth's pipelines and its texel-aligned levels.
pub(crate) struct GroundTruthRenderer {
    layout: wgpu::BindGroupLayout,
    reduce_layout: wgpu::BindGroupLayout,
    main: wgpu::ComputePipeline,
    shade: wgpu::ComputePipeline,
    reduce: wgpu::ComputePipeline,
    /// Bound as the level shown where no level is read (perspective, the shading pass).
    dummy_level: wgpu::TextureView,
    /// Levels 0..n of R_k of the shaded texels, for the shading they were made with.
    levels: Option<(Shading, Vec<Level>)>,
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
        // normals, the texel-aligned level shown.
        let (layout, pipeline_layout) = layouts(
            device,
            "ground truth",
            &[
                uniform_entry(0),
                storage_entry(1),
                texture_entry(3, Dim::D2),
                texture_entry(4, Dim::D2),
                texture_entry(5, Dim::D2),
            ],
        );
        let (reduce_layout, reduce_pipeline_layout) = layouts(
            device,
            "reduce",
            &[texture_entry(0, Dim::D2), storage_entry(1)],
        );
        let src = ground_truth_source();
        let main = compute_pipeline(device, &pipeline_layout, &src, "gt_main", "gt");
        let shade = compute_pipeline(device, &pipeline_layout, &src, "gt_shade", "gt shade");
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
        GroundTruthRenderer {
            layout,
            reduce_layout,
            main,
            shade,
            reduce,
            dummy_level,
            levels: None,
        }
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

    fn group(
        &self,
        device: &wgpu::Device,
        uniforms: &wgpu::Buffer,
        out: &wgpu::TextureView,
        s: &SurfaceTextures,
        level: &wgpu::TextureView,
    ) -> wgpu::BindGroup {
        bind_group(
            device,
            "ground truth",
            &self.layout,
            &[
                (0, uniforms.as_entire_binding()),
                (1, Tv(out)),
                (3, Tv(&s.albedo)),
                (4, Tv(&s.normals)),
                (5, Tv(level)),
            ],
        )
    }

    /// Make the texel-aligned levels 0..=k for `desc.shading` (kept while the shading
    /// stays the same; a deeper level extends them).
    fn ensure_levels(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        desc: &PaneDesc,
        s: &SurfaceTextures,
        k: usize,
    ) {
        let usage = wgpu::TextureUsages::STORAGE_BINDING
            | wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_SRC;
        let mut levels = match self.levels.take() {
            Some((sh, lv)) if sh == desc.shading && !lv.is_empty() => lv,
            _ => {
                let texture = float_texture(device, "gt level 0", (s.map_w, s.map_h, 1), 1, usage);
                let view = texture.create_view(&Default::default());
                let mut u = PaneUniforms::new(desc, s, Self::shape(s));
                u.pane_size = [s.map_w, s.map_h];
                let buffer =
                    crate::pipelines::uniform_buffer::<PaneUniforms>(device, "gt shade uniforms");
                queue.write_buffer(&buffer, 0, bytemuck::bytes_of(&u));
                let group = self.group(device, &buffer, &view, s, &self.dummy_level);
                dispatch_8x8(encoder, &self.shade, &group, (s.map_w, s.map_h));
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
        self.levels = Some((desc.shading, levels));
    }

    /// Record the radiance pass of ground-truth pane `desc` (of the pane's size), after
    /// the levels it needs.
    pub fn render(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        desc: &PaneDesc,
        s: &SurfaceTextures,
        target: &PaneTargets,
        stamps: Option<&wgpu::QuerySet>,
    ) {
        let u = PaneUniforms::new(desc, s, Self::shape(s));
        let shown = match desc.view {
            View::TexelAligned { .. } => {
                let k = u.level as usize;
                self.ensure_levels(device, queue, encoder, desc, s, k);
                self.levels.as_ref().map(|(_, lv)| &lv[k].view)
            }
            View::Perspective(_) => None,
        };
        queue.write_buffer(&target.uniforms, 0, bytemuck::bytes_of(&u));
        let level = shown.unwrap_or(&self.dummy_level);
        let group = self.group(device, &target.uniforms, &target.radiance_view, s, level);
        dispatch_8x8_timed(
            encoder,
            &self.main,
            &group,
            (target.width, target.height),
            stamps,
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
