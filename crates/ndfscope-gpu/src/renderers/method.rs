//! The radiance pass of method panes: common.wgsl + the method's WGSL + pane.wgsl, one
//! compute pipeline per method of `METHODS`, reading the method's parameter array and
//! the albedo pyramid.

use crate::desc::PaneDesc;
use crate::panes::PaneTargets;
use crate::pipelines::{
    bind_group, compute_pipeline, dispatch_8x8, layouts, storage_entry, texture_entry,
    uniform_entry,
};
use crate::pyramids::{MethodPyramid, SurfaceTextures};
use crate::shaders::method_shader_source;
use crate::uniforms::{PaneUniforms, SourceShape};
use ndfscope_core::methods::METHODS;
use std::collections::HashMap;
use wgpu::{BindingResource::TextureView as Tv, TextureViewDimension as Dim};

/// The pipelines of every method's radiance pass.
pub(crate) struct MethodRenderer {
    layout: wgpu::BindGroupLayout,
    pipelines: HashMap<&'static str, wgpu::ComputePipeline>,
}

impl MethodRenderer {
    pub fn new(device: &wgpu::Device) -> MethodRenderer {
        // pane.wgsl: uniforms, the radiance written, the parameters, the albedo.
        let (layout, pipeline_layout) = layouts(
            device,
            "method pane",
            &[
                uniform_entry(0),
                storage_entry(1),
                texture_entry(2, Dim::D2Array),
                texture_entry(3, Dim::D2),
            ],
        );
        let pipelines = METHODS
            .iter()
            .map(|e| {
                let src = method_shader_source(e.info);
                let p = compute_pipeline(device, &pipeline_layout, &src, "pane_main", e.id());
                (e.id(), p)
            })
            .collect();
        MethodRenderer { layout, pipelines }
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
            ],
        );
        dispatch_8x8(encoder, pipeline, &group, (target.width, target.height));
        true
    }
}
