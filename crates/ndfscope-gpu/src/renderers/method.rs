//! The radiance pass of method panes: common.wgsl + the method's WGSL + pane.wgsl, one
//! compute pipeline per method of `METHODS`, reading the method's parameter array and
//! the albedo pyramid, and the sampler of the hardware lookup.

use crate::desc::PaneDesc;
use crate::panes::PaneTargets;
use crate::pipelines::{
    bind_group, compute_pipeline, dispatch_8x8_timed, filterable_texture_entry, layouts,
    sampler_entry, storage_entry, uniform_entry,
};
use crate::pyramids::{MethodPyramid, SurfaceTextures};
use crate::shaders::method_shader_source;
use crate::uniforms::{PaneUniforms, SourceShape};
use ndfscope_core::methods::METHODS;
use ndfscope_core::render::aniso::ANISO_LEVELS;
use std::collections::HashMap;
use wgpu::{BindingResource::TextureView as Tv, TextureViewDimension as Dim};

/// The pipelines of every method's radiance pass.
pub(crate) struct MethodRenderer {
    layout: wgpu::BindGroupLayout,
    pipelines: HashMap<&'static str, wgpu::ComputePipeline>,
    /// The hardware lookup's sampler per anisotropy level.
    samplers: HashMap<u32, wgpu::Sampler>,
}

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
        // sampler of the hardware lookup.
        let (layout, pipeline_layout) = layouts(
            device,
            "method pane",
            &[
                uniform_entry(0),
                storage_entry(1),
                filterable_texture_entry(2, Dim::D2Array),
                filterable_texture_entry(3, Dim::D2),
                sampler_entry(4),
            ],
        );
        let samplers = ANISO_LEVELS
            .iter()
            .map(|&n| (n, hardware_sampler(device, n)))
            .collect();
        let pipelines = METHODS
            .iter()
            .map(|e| {
                let src = method_shader_source(e.info);
                let p = compute_pipeline(device, &pipeline_layout, &src, "pane_main", e.id());
                (e.id(), p)
            })
            .collect();
        MethodRenderer {
            layout,
            pipelines,
            samplers,
        }
    }

    /// Whether method `id` has a pipeline here.
    pub fn has_pipeline(&self, id: &str) -> bool {
        self.pipelines.contains_key(id)
    }

    /// Record the radiance pass of pane `desc` (of the pane's size) showing method `id`
    /// with pyramid `pyramid`; false (nothing recorded) when the method has no pipeline.
    #[allow(clippy::too_many_arguments)]
    pub fn render(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        id: &str,
        desc: &PaneDesc,
        surface: &SurfaceTextures,
        pyramid: &MethodPyramid,
        target: &PaneTargets,
        stamps: Option<&wgpu::QuerySet>,
    ) -> bool {
        let Some(pipeline) = self.pipelines.get(id) else {
            return false;
        };
        let shape = SourceShape {
            levels: pyramid.levels,
            channels: pyramid.channels,
            color_channels: pyramid.color_channels,
            linear: pyramid.linear,
        };
        let u = PaneUniforms::new(desc, surface, shape);
        let sampler = &self.samplers[&u.max_aniso.clamp(1, 16).next_power_of_two()];
        queue.write_buffer(&target.uniforms, 0, bytemuck::bytes_of(&u));
        let group = bind_group(
            device,
            "method pane",
            &self.layout,
            &[
                (0, target.uniforms.as_entire_binding()),
                (1, Tv(&target.radiance_view)),
                (2, Tv(&pyramid.texture)),
                (3, Tv(&surface.albedo)),
                (4, wgpu::BindingResource::Sampler(sampler)),
            ],
        );
        dispatch_8x8_timed(
            encoder,
            pipeline,
            &group,
            (target.width, target.height),
            stamps,
        );
        true
    }
}
