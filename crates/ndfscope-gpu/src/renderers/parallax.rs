//! The radiance pass of method panes with a parallax method in the texel-aligned view
//! (`View::TexelAlignedParallax`): the method pass composed with pane_parallax.wgsl
//! ([`method_source_parallax`]), one compute pipeline per method of `METHODS`, made when
//! first drawn, reading the method's parameter array, the albedo pyramid and the level
//! heights ([`GpuHeights`]) with the pane's [`ParallaxUniforms`] (a block of its own per
//! draw, so that panes of one frame do not share it), and smith-slope's slope moments
//! ([`GpuSlopeMoments`]) or horizon-mask's weights and level-k footprints
//! ([`GpuHorizonMask`]; 1 x 1 stand-ins for the other methods).

use crate::desc::{PaneDesc, View};
use crate::panes::PaneTargets;
use crate::parallax::{GpuHeights, GpuHorizonMask, GpuSlopeMoments};
use crate::pipelines::{
    bind_group, compute_pipeline, dispatch_8x8_passes, filterable_texture_entry, layouts,
    read_storage_entry, sampler_entry, storage_entry, texture_entry, uniform_buffer, uniform_entry,
};
use crate::pyramids::{MethodPyramid, SurfaceTextures};
use crate::shaders::method_source_parallax;
use crate::uniforms::{PaneUniforms, ParallaxUniforms, SourceShape};
use ndfscope_core::methods::METHODS;
use std::collections::HashMap;
use wgpu::util::DeviceExt;
use wgpu::{BindingResource::TextureView as Tv, TextureViewDimension as Dim};

/// The parallax pane's pipelines, by method.
pub(crate) struct ParallaxRenderer {
    layout: (wgpu::BindGroupLayout, wgpu::PipelineLayout),
    pipelines: HashMap<&'static str, wgpu::ComputePipeline>,
    /// The hardware lookup's binding (unused by this pass, bound as pane.wgsl declares).
    sampler: wgpu::Sampler,
    /// Bound as the moments and horizon-mask's weights where the pane reads none.
    no_moments: wgpu::TextureView,
    no_weights: wgpu::TextureView,
}

impl ParallaxRenderer {
    pub fn new(device: &wgpu::Device) -> ParallaxRenderer {
        // pane.wgsl's bindings, then pane_parallax.wgsl's block and heights.
        let entries = [
            uniform_entry(0),
            storage_entry(1),
            filterable_texture_entry(2, Dim::D2Array),
            filterable_texture_entry(3, Dim::D2),
            sampler_entry(4),
            uniform_entry(20),
            texture_entry(21, Dim::D2),
            texture_entry(22, Dim::D2Array),
            texture_entry(23, Dim::D2),
            read_storage_entry(24),
        ];
        ParallaxRenderer {
            layout: layouts(device, "parallax pane", &entries),
            pipelines: HashMap::new(),
            sampler: device.create_sampler(&Default::default()),
            no_moments: GpuSlopeMoments::dummy(device),
            no_weights: GpuHorizonMask::dummy(device),
        }
    }

    /// Record the radiance pass of pane `desc` (a `View::TexelAlignedParallax` that
    /// `PaneDesc::check` accepts) showing method `id` with pyramid `pyramid` and heights
    /// `heights` (and `moments`, smith-slope's, `horizon`, horizon-mask's; stand-ins
    /// where None); false (nothing recorded) when the method is not in METHODS or the
    /// view is not a parallax view.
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
        heights: &GpuHeights,
        moments: Option<&GpuSlopeMoments>,
        horizon: Option<&GpuHorizonMask>,
        target: &PaneTargets,
        stamps: Option<&wgpu::QuerySet>,
    ) -> bool {
        let View::TexelAlignedParallax { parallax, .. } = desc.view else {
            return false;
        };
        let Some(e) = METHODS.iter().find(|e| e.id() == id) else {
            return false;
        };
        let layout = &self.layout.1;
        let pipeline = self.pipelines.entry(e.id()).or_insert_with(|| {
            let src = method_source_parallax(e.info);
            let label = format!("{} with parallax", e.id());
            compute_pipeline(device, layout, &src, "pane_parallax_main", &label)
        });
        let shape = SourceShape {
            levels: pyramid.levels,
            channels: pyramid.channels,
            color_channels: pyramid.color_channels,
            linear: pyramid.linear,
        };
        let u = PaneUniforms::new(desc, surface, shape);
        let pu = ParallaxUniforms::new(&parallax, heights, u.level as usize, &desc.shading);
        queue.write_buffer(&target.uniforms, 0, bytemuck::bytes_of(&u));
        let block = uniform_buffer::<ParallaxUniforms>(device, "parallax uniforms");
        queue.write_buffer(&block, 0, bytemuck::bytes_of(&pu));
        let taps = horizon.map_or_else(|| vec![0u32; 4], |m| m.taps(u.level as usize));
        let taps = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("horizon-mask footprints"),
            contents: bytemuck::cast_slice(&taps),
            usage: wgpu::BufferUsages::STORAGE,
        });
        let resources = [
            (0, target.uniforms.as_entire_binding()),
            (1, Tv(&target.radiance_view)),
            (2, Tv(&pyramid.texture)),
            (3, Tv(&surface.albedo)),
            (4, wgpu::BindingResource::Sampler(&self.sampler)),
            (20, block.as_entire_binding()),
            (21, Tv(&heights.view)),
            (22, Tv(moments.map_or(&self.no_moments, |m| &m.view))),
            (23, Tv(horizon.map_or(&self.no_weights, |m| &m.view))),
            (24, taps.as_entire_binding()),
        ];
        let group = bind_group(device, "parallax pane", &self.layout.0, &resources);
        dispatch_8x8_passes(
            encoder,
            pipeline,
            &group,
            (target.width, target.height),
            stamps,
            &[],
        );
        true
    }
}
