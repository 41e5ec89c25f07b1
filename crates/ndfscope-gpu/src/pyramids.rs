//! The pyramids on the GPU: the surface's textures (level-0 normals, the albedo
//! pyramid) and each method's parameter pyramid, keyed by the method's id.
//!
//! - Level-0 normals: one `rgba32float` 2D texture (xyz), for the ground truth, with the
//!   roughness map in w (-1 without one: the ground truth then reads the shading's
//!   constant roughness).
//! - Albedo: one `rgba32float` 2D texture whose mip k is level k of `Prepared::albedo`
//!   (1x1 and ignored when the surface has no colour map: albedo 1, as on the CPU).
//! - A method's pyramid: one `rgba32float` `texture_2d_array`, mip k = pyramid level k
//!   (`Baked::level(k)`), channel c at layer c / 4, component c % 4; the mip sizes are
//!   wgpu's, `max(1, n >> k)`, which is `pyramid::level_size`.

use crate::textures::{float_texture, layer_rgba, write_level};
use ndfscope_core::methods::Baked;
use ndfscope_core::render::Prepared;
use std::collections::HashMap;

/// The surface's textures.
pub(crate) struct SurfaceTextures {
    pub map_w: u32,
    pub map_h: u32,
    /// Levels of the surface's pyramid (`Prepared::level_count`).
    pub levels: usize,
    pub normals: wgpu::TextureView,
    pub albedo: wgpu::TextureView,
    pub has_albedo: bool,
}

/// One method's uploaded pyramid.
pub(crate) struct MethodPyramid {
    pub texture: wgpu::TextureView,
    pub levels: usize,
    pub channels: usize,
    /// Of `channels`, the colour ones (`Method::color_channels`).
    pub color_channels: usize,
    /// Whether the parameters filter linearly (`Method::linear`).
    pub linear: bool,
}

/// The surface and the methods' pyramids of that surface.
#[derive(Default)]
pub(crate) struct GpuPyramids {
    surface: Option<SurfaceTextures>,
    methods: HashMap<&'static str, MethodPyramid>,
}

const UPLOAD: wgpu::TextureUsages =
    wgpu::TextureUsages::TEXTURE_BINDING.union(wgpu::TextureUsages::COPY_DST);

impl GpuPyramids {
    pub fn surface(&self) -> Option<&SurfaceTextures> {
        self.surface.as_ref()
    }

    pub fn method(&self, id: &str) -> Option<&MethodPyramid> {
        self.methods.get(id)
    }

    /// Upload the surface: level-0 normals and the albedo pyramid. Drops the methods'
    /// pyramids (they belong to the old surface).
    pub fn set_surface(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, prepared: &Prepared) {
        let map = &prepared.map;
        let (w, h) = (map.width as u32, map.height as u32);
        let normals = float_texture(device, "normals", (w, h, 1), 1, UPLOAD);
        let rough = prepared.roughness.as_ref();
        let rgba: Vec<f32> = map
            .normals
            .iter()
            .enumerate()
            .flat_map(|(i, n)| [n.x, n.y, n.z, rough.map_or(-1.0, |r| r.texels[i])])
            .collect();
        write_level(queue, &normals, 0, 0, (w, h), &rgba);
        let (albedo, has_albedo) = match &prepared.albedo {
            Some(levels) => {
                let tex = float_texture(device, "albedo", (w, h, 1), levels.len() as u32, UPLOAD);
                for (k, p) in levels.iter().enumerate() {
                    write_level(
                        queue,
                        &tex,
                        k as u32,
                        0,
                        (p.width as u32, p.height as u32),
                        &layer_rgba(p, 0),
                    );
                }
                (tex, true)
            }
            None => (float_texture(device, "albedo", (1, 1, 1), 1, UPLOAD), false),
        };
        self.surface = Some(SurfaceTextures {
            map_w: w,
            map_h: h,
            levels: prepared.level_count(),
            normals: normals.create_view(&Default::default()),
            albedo: albedo.create_view(&Default::default()),
            has_albedo,
        });
        self.methods.clear();
    }

    /// Upload one method's pyramid, replacing the one of the same id.
    pub fn set_bake(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        prepared: &Prepared,
        baked: &Baked,
    ) {
        let id = baked.method.info().id;
        let channels = baked.channels();
        let layers = channels.div_ceil(4).max(1);
        let levels = baked.level_count();
        let (w, h) = (prepared.map.width as u32, prepared.map.height as u32);
        let tex = float_texture(device, id, (w, h, layers as u32), levels as u32, UPLOAD);
        for k in 0..levels {
            let level = baked.level(k);
            for layer in 0..layers {
                write_level(
                    queue,
                    &tex,
                    k as u32,
                    layer as u32,
                    (level.width as u32, level.height as u32),
                    &layer_rgba(&level, layer),
                );
            }
        }
        let view = tex.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..Default::default()
        });
        self.methods.insert(
            id,
            MethodPyramid {
                texture: view,
                levels,
                channels,
                color_channels: baked.method.color_channels(),
                linear: baked.method.linear(),
            },
        );
    }
}
