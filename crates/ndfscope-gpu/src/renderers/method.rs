//! The radiance pass of method panes: common.wgsl + the method's WGSL + pane.wgsl + the
//! light's file, one compute pipeline per method of `METHODS` and light (the shading's
//! light made at once, the shadowed and the environment's when first drawn), reading the
//! method's parameter array and the albedo pyramid, the sampler of the hardware lookup,
//! and the light's own bindings (a V^ pyramid, a horizon-map visibility method's
//! stored values with its WGSL composed in, one pipeline per pair, or an environment).

use crate::desc::PaneDesc;
use crate::lights::{Lit, env_entries, vis_entry, vis_store_entries};
use crate::panes::PaneTargets;
use crate::pipelines::{
    bind_group, compute_pipeline, dispatch_8x8_passes, filterable_texture_entry, layouts,
    sampler_entry, storage_entry, uniform_entry,
};
use crate::pyramids::{MethodPyramid, SurfaceTextures};
use crate::shaders::{LightKind, method_source, method_source_shape, method_source_vis};
use crate::uniforms::{PaneUniforms, SourceShape};
use ndfscope_core::methods::{EnvRead, METHODS};
use ndfscope_core::render::aniso::ANISO_LEVELS;
use ndfscope_core::shadows::vis::VisMethod;
use std::collections::HashMap;
use wgpu::{BindingResource::TextureView as Tv, TextureViewDimension as Dim};

/// The pipelines of every method's radiance pass.
pub(crate) struct MethodRenderer {
    layouts: HashMap<LightKind, (wgpu::BindGroupLayout, wgpu::PipelineLayout)>,
    /// With shadows whose V^ a horizon-map method evaluates in the pass.
    vis_eval_layout: (wgpu::BindGroupLayout, wgpu::PipelineLayout),
    /// By method, light, and the horizon-map method evaluated in the pass (None: a V^
    /// pyramid read, or no shadows).
    pipelines: HashMap<PipelineKey, wgpu::ComputePipeline>,
    /// The hardware lookup's sampler per anisotropy level.
    samplers: HashMap<u32, wgpu::Sampler>,
}

/// A method pass's pipeline: the method, the light, the visibility method evaluated,
/// on a shape (`View::Shape` of a shape that is not the plane) or not.
type PipelineKey = (&'static str, LightKind, Option<&'static str>, bool);

/// Trilinear (linear within and between mip levels), repeating, with the GPU's
/// anisotropic filtering clamped to `aniso` (1: off).
fn hardware_sampler(device: &wgpu::Device, aniso: u32) -> wgpu::Sampler {
    device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("hardware lookup"),
        address_mode_u: wgpu::AddressMode::Repeat,
        address_mode_v: wgpu::AddressMode::Repeat,
        address_mode_w: wgpu::AddressMode::Repeat,
        mag_filter: wgpu::FilterMode::Linear,
        min_filter: wgpu::FilterMode::Linear,
        mipmap_filter: wgpu::MipmapFilterMode::Linear,
        anisotropy_clamp: aniso.clamp(1, 16) as u16,
        ..Default::default()
    })
}

impl MethodRenderer {
    pub fn new(device: &wgpu::Device) -> MethodRenderer {
        // pane.wgsl: uniforms, the radiance written, the parameters, the albedo, the
        // sampler of the hardware lookup; pane_shadowed.wgsl the V^ pyramid,
        // env.wgsl the environment.
        let base = [
            uniform_entry(0),
            storage_entry(1),
            filterable_texture_entry(2, Dim::D2Array),
            filterable_texture_entry(3, Dim::D2),
            sampler_entry(4),
        ];
        let light_layouts = LightKind::ALL
            .iter()
            .map(|&light| {
                let mut entries = base.to_vec();
                match light {
                    LightKind::Direction => {}
                    LightKind::Shadowed => entries.push(vis_entry(5)),
                    LightKind::Environment => entries.extend(env_entries()),
                }
                (light, layouts(device, "method pane", &entries))
            })
            .collect();
        let mut entries = base.to_vec();
        entries.extend(vis_store_entries());
        let vis_eval_layout = layouts(device, "method pane vis eval", &entries);
        let samplers = ANISO_LEVELS
            .iter()
            .map(|&n| (n, hardware_sampler(device, n)))
            .collect();
        let mut r = MethodRenderer {
            layouts: light_layouts,
            vis_eval_layout,
            pipelines: HashMap::new(),
            samplers,
        };
        for e in METHODS {
            r.ensure_pipeline(device, e.id(), LightKind::Direction, None, false);
        }
        r
    }

    /// Make method `id`'s pipeline for `light` (with shadows whose V^ horizon-map method
    /// `vis` evaluates, when given; on a shape when `shape`, made when first drawn) if it
    /// is not made yet: its key, None when the method is not in METHODS.
    fn ensure_pipeline(
        &mut self,
        device: &wgpu::Device,
        id: &str,
        light: LightKind,
        vis: Option<&'static VisMethod>,
        shape: bool,
    ) -> Option<PipelineKey> {
        let e = METHODS.iter().find(|e| e.id() == id)?;
        let key = (e.id(), light, vis.map(|m| m.id), shape);
        if !self.pipelines.contains_key(&key) {
            let (src, layout, label) = match vis {
                // (PaneDesc::check keeps shapes to the shading's light.)
                None if shape => (
                    method_source_shape(e.info),
                    &self.layouts[&LightKind::Direction].1,
                    format!("{} on a shape", e.id()),
                ),
                Some(m) => (
                    method_source_vis(e.info, m),
                    &self.vis_eval_layout.1,
                    format!("{} shadowed by {}", e.id(), m.id),
                ),
                None => (
                    method_source(e.info, light),
                    &self.layouts[&light].1,
                    format!("{} {light:?}", e.id()),
                ),
            };
            let entry = match light {
                LightKind::Environment => "pane_env_main",
                _ => "pane_main",
            };
            let p = compute_pipeline(device, layout, &src, entry, &label);
            self.pipelines.insert(key, p);
        }
        Some(key)
    }

    /// Whether method `id` has a pipeline here.
    pub fn has_pipeline(&self, id: &str) -> bool {
        METHODS.iter().any(|e| e.id() == id)
    }

    /// Record the radiance pass of pane `desc` (of the pane's size) showing method `id`
    /// with pyramid `pyramid`, lit as `lit` says (under an environment, in passes over
    /// chunks of its texels: [`env_chunk`]); false (nothing recorded) when the method has
    /// no pipeline, or reads an environment by an SH product with parameters that do not
    /// filter linearly (its clamp is of the whole sum, which its passes add up per pixel,
    /// not per tap).
    #[allow(clippy::too_many_arguments)]
    pub fn render(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        id: &str,
        desc: &PaneDesc,
        surface: &SurfaceTextures,
        pyramid: &MethodPyramid,
        target: &PaneTargets,
        stamps: Option<&wgpu::QuerySet>,
        lit: &Lit,
    ) -> bool {
        let light = lit.kind;
        let vis = lit.store.map(|st| st.method);
        let shape = matches!(desc.view, crate::desc::View::Shape { .. });
        let Some(key) = self.ensure_pipeline(device, id, light, vis, shape) else {
            return false;
        };
        let id = key.0;
        let sh_product = METHODS
            .iter()
            .any(|e| e.id() == id && e.info.env == EnvRead::ShProduct);
        if lit.env.is_some() && sh_product && !pyramid.linear {
            return false;
        }
        let pipeline = &self.pipelines[&key];
        let shape = SourceShape {
            levels: pyramid.levels,
            channels: pyramid.channels,
            color_channels: pyramid.color_channels,
            linear: pyramid.linear,
        };
        let mut u = PaneUniforms::new(desc, surface, shape);
        if let Some(st) = lit.store {
            // The light's arguments of vis_eval: all a light change rewrites.
            (u.vis_elevation, u.vis_azimuth) = st.args(desc.shading.l());
        }
        let sampler = &self.samplers[&u.max_aniso.clamp(1, 16).next_power_of_two()];
        queue.write_buffer(&target.uniforms, 0, bytemuck::bytes_of(&u));
        let mut resources = vec![
            (0, target.uniforms.as_entire_binding()),
            (1, Tv(&target.radiance_view)),
            (2, Tv(&pyramid.texture)),
            (3, Tv(&surface.albedo)),
            (4, wgpu::BindingResource::Sampler(sampler)),
        ];
        resources.extend(lit.resources.iter().cloned());
        let passes = lit.env.map(|e| {
            let chunk = env_chunk(desc, pyramid.linear);
            e.passes(device, target.width * target.height, chunk)
        });
        if let Some(p) = &passes {
            resources.extend(p.resources());
        }
        let group_layout = match vis {
            Some(_) => &self.vis_eval_layout.0,
            None => &self.layouts[&light].0,
        };
        let group = bind_group(device, "method pane", group_layout, &resources);
        let offsets = passes.as_ref().map_or(&[][..], |p| &p.offsets[..]);
        dispatch_8x8_passes(
            encoder,
            pipeline,
            &group,
            (target.width, target.height),
            stamps,
            offsets,
        );
        true
    }
}

/// The environment's texels one pass of pane `desc` sums over, so that no invocation
/// runs its loops more than about 32768 times in all (lavapipe stops them at 65535,
/// env.wgsl): an evaluation once per pixel or texel takes up to about 300 loop
/// iterations per environment texel (gaussian's lobe, made anew for each), one per tap
/// (parameters that do not filter linearly) up to 16 (vmf's lobes, twice) times the
/// kernel's taps (at most 8 per probe; EWA's ellipse, cut at eccentricity `aniso`, at
/// most about 16 aniso + 16).
pub(crate) fn env_chunk(desc: &PaneDesc, linear: bool) -> u32 {
    match desc.view {
        crate::desc::View::Perspective(cam) if !linear => {
            let aniso = cam.aniso.max(1);
            let taps = match cam.lookup {
                ndfscope_core::render::Lookup::Ewa => 16 * aniso + 16,
                _ => 8 * aniso,
            };
            (2048 / taps).max(1)
        }
        _ => 64,
    }
}
