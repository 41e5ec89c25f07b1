//! What a pane is lit with besides the shading's light, on the GPU: the shadows (the
//! true visibility V_x of every level-0 texel, and visibility methods' V^ pyramids by
//! id, as `render::shadowed::Shadowing` holds them, or a horizon-map method's stored
//! values for every light, src/vis_store.rs) and an environment (the clipped
//! texels, the SH coefficients and the prefilter ladder of a `lighting::Lighting`, in
//! storage buffers read by env.wgsl). Each upload takes a fresh generation, which the
//! ground truth's kept levels are keyed by.

use crate::pipelines::{read_storage_entry, texture_entry, uniform_entry};
use crate::shaders::LightKind;
use crate::uniforms::{EnvPass, EnvUniforms};
use crate::vis_store::GpuVisStore;
use ndfscope_core::lighting::Lighting;
use ndfscope_core::planes::Planes;
use std::collections::HashMap;
use wgpu::util::DeviceExt;

/// A fresh number for each upload.
fn fresh() -> u64 {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
    NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

/// A one-channel `r32float` texture of `w` x `h` with `mips` levels.
fn r32_texture(device: &wgpu::Device, label: &str, (w, h): (u32, u32), mips: u32) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        },
        mip_level_count: mips,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::R32Float,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    })
}

fn write_r32(queue: &wgpu::Queue, tex: &wgpu::Texture, mip: u32, (w, h): (u32, u32), v: &[f32]) {
    queue.write_texture(
        wgpu::TexelCopyTextureInfo {
            texture: tex,
            mip_level: mip,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        bytemuck::cast_slice(v),
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(w * 4),
            rows_per_image: Some(h),
        },
        wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        },
    );
}

/// The shadows of the surface under the shading's light (the truth and the V^
/// pyramids), and the horizon-map methods' stored values for every light.
#[derive(Default)]
pub(crate) struct GpuShadows {
    /// V_x of every level-0 texel (the ground truth's).
    pub truth: Option<wgpu::TextureView>,
    /// Each visibility method's V^ pyramid: mip k is level k.
    pub vis: HashMap<&'static str, wgpu::TextureView>,
    /// Horizon-map methods' stored values, for every light (src/vis_store.rs): a pane
    /// shadowed by one of these evaluates its V^ itself, before any pyramid of `vis`.
    pub stores: HashMap<&'static str, GpuVisStore>,
    /// Of the truth: the ground truth's kept levels are keyed by it.
    pub generation: u64,
}

impl GpuShadows {
    /// Upload V_x (`truth`, row-major, of the map's `size`).
    pub fn set_truth(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        size: (u32, u32),
        truth: &[f32],
    ) {
        assert_eq!(
            truth.len(),
            (size.0 * size.1) as usize,
            "V_x of the map's size"
        );
        let tex = r32_texture(device, "visibility truth", size, 1);
        write_r32(queue, &tex, 0, size, truth);
        self.truth = Some(tex.create_view(&Default::default()));
        self.generation = fresh();
    }

    /// Upload visibility method `id`'s V^: `levels[i]` is level `first + i` of a map of
    /// `size` with `mips` levels (the others read 0).
    #[allow(clippy::too_many_arguments)]
    pub fn set_vis(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        id: &'static str,
        size: (u32, u32),
        mips: u32,
        first: usize,
        levels: &[Planes],
    ) {
        let tex = r32_texture(device, id, size, mips);
        for (i, p) in levels.iter().enumerate() {
            let k = (first + i) as u32;
            if k >= mips {
                break;
            }
            let want =
                ndfscope_core::pyramid::level_size(size.0 as usize, size.1 as usize, k as usize);
            assert_eq!(
                (p.width, p.height, p.channels),
                (want.0, want.1, 1),
                "{id}: level {k} of V^ is one channel of the level's size"
            );
            write_r32(queue, &tex, k, (p.width as u32, p.height as u32), &p.data);
        }
        self.vis.insert(id, tex.create_view(&Default::default()));
    }
}

/// An environment in storage buffers (env.wgsl's bindings 10 to 14).
pub(crate) struct GpuEnvironment {
    uniforms: wgpu::Buffer,
    texels: wgpu::Buffer,
    coeffs: wgpu::Buffer,
    ladder: wgpu::Buffer,
    levels: wgpu::Buffer,
    texel_count: u32,
    pub generation: u64,
}

/// The layout entries of env.wgsl's bindings: the environment's (10 to 14), the pass's
/// uniforms (15, at a dynamic offset) and the sums (16).
pub(crate) fn env_entries() -> [wgpu::BindGroupLayoutEntry; 7] {
    [
        uniform_entry(10),
        read_storage_entry(11),
        read_storage_entry(12),
        read_storage_entry(13),
        read_storage_entry(14),
        wgpu::BindGroupLayoutEntry {
            binding: 15,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: true,
                min_binding_size: wgpu::BufferSize::new(std::mem::size_of::<EnvPass>() as u64),
            },
            count: None,
        },
        wgpu::BindGroupLayoutEntry {
            binding: 16,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only: false },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        },
    ]
}

/// What a pass is lit with: the light, its data's generation (the ground truth's kept
/// levels are keyed by it), its bindings, and the environment when it is one.
pub(crate) struct Lit<'a> {
    pub kind: LightKind,
    pub generation: u64,
    pub resources: Vec<(u32, wgpu::BindingResource<'a>)>,
    pub env: Option<&'a GpuEnvironment>,
    /// A method pane's horizon-map visibility method evaluated in the pass (its
    /// bindings are in `resources`).
    pub store: Option<&'a GpuVisStore>,
}

/// The passes of one environment pass over `texels` texels (a pane's pixels or the map's
/// texels) in chunks of `chunk` of the environment's texels: their uniforms at the
/// device's offset alignment, the offsets, and the sums.
pub(crate) struct EnvPasses {
    uniforms: wgpu::Buffer,
    sums: wgpu::Buffer,
    pub offsets: Vec<u32>,
}

impl EnvPasses {
    /// Bindings 15 and 16.
    pub fn resources(&self) -> [(u32, wgpu::BindingResource<'_>); 2] {
        [
            (
                15,
                wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &self.uniforms,
                    offset: 0,
                    size: wgpu::BufferSize::new(std::mem::size_of::<EnvPass>() as u64),
                }),
            ),
            (16, self.sums.as_entire_binding()),
        ]
    }
}

/// The layout entry of pane_vis_texture.wgsl's V^ (binding 5) or gt_shadowed.wgsl's
/// V_x (binding 6).
pub(crate) fn vis_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    texture_entry(binding, wgpu::TextureViewDimension::D2)
}

/// The layout entries of pane_vis_eval.wgsl's stored values (5) and table (6).
pub(crate) fn vis_store_entries() -> [wgpu::BindGroupLayoutEntry; 2] {
    [read_storage_entry(5), read_storage_entry(6)]
}

impl GpuEnvironment {
    /// Upload `env`; an error when a buffer would be larger than the device binds.
    pub fn new(device: &wgpu::Device, env: &Lighting) -> Result<GpuEnvironment, String> {
        let v4 = |v: glam::Vec3| [v.x, v.y, v.z, 0.0f32];
        let mut texels: Vec<[f32; 4]> = env
            .texels()
            .iter()
            .flat_map(|t| [v4(t.dir), v4(t.power)])
            .collect();
        let count = env.texels().len();
        if texels.is_empty() {
            texels.push([0.0; 4]);
        }
        let coeffs: Vec<[f32; 4]> = env.sh().iter().map(|c| v4(*c)).collect();
        let ladder = env.ladder();
        let mut images: Vec<&ndfscope_core::lighting::Environment> =
            ladder.levels.iter().map(|l| &l.image).collect();
        images.push(&ladder.sharp);
        let mut data: Vec<[f32; 4]> = Vec::new();
        let mut table: Vec<[u32; 4]> = Vec::new();
        for im in &images {
            table.push([data.len() as u32, im.width as u32, im.height as u32, 0]);
            data.extend(im.texels.iter().map(|t| v4(*t)));
        }
        let limit = device.limits().max_storage_buffer_binding_size;
        let bytes = (data.len() * 16) as u64;
        if bytes > limit || (texels.len() * 16) as u64 > limit {
            return Err(format!(
                "the environment's prefiltered ladder takes {} MiB, more than the {} MiB a storage buffer may bind here",
                bytes >> 20,
                limit >> 20
            ));
        }
        let storage = |label: &str, contents: &[u8]| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage: wgpu::BufferUsages::STORAGE,
            })
        };
        let u = EnvUniforms {
            texels: count as u32,
            levels: ladder.levels.len() as u32,
            top_kappa: ladder.top_kappa(),
            pad0: 0,
        };
        Ok(GpuEnvironment {
            uniforms: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("env uniforms"),
                contents: bytemuck::bytes_of(&u),
                usage: wgpu::BufferUsages::UNIFORM,
            }),
            texels: storage("env texels", bytemuck::cast_slice(&texels)),
            coeffs: storage("env sh", bytemuck::cast_slice(&coeffs)),
            ladder: storage("env ladder", bytemuck::cast_slice(&data)),
            levels: storage("env levels", bytemuck::cast_slice(&table)),
            texel_count: count as u32,
            generation: fresh(),
        })
    }

    /// The passes over `texels` pixels or texels, `chunk` of the environment's texels
    /// each (at least one pass).
    pub fn passes(&self, device: &wgpu::Device, texels: u32, chunk: u32) -> EnvPasses {
        let chunk = chunk.max(1);
        let n = self.texel_count.div_ceil(chunk).max(1);
        let stride = device
            .limits()
            .min_uniform_buffer_offset_alignment
            .max(std::mem::size_of::<EnvPass>() as u32);
        let mut bytes = vec![0u8; (stride * n) as usize];
        for c in 0..n {
            let p = EnvPass {
                first: c * chunk,
                end: ((c + 1) * chunk).min(self.texel_count),
                chunk: c,
                last: (c + 1 == n) as u32,
            };
            let at = (c * stride) as usize;
            bytes[at..at + std::mem::size_of::<EnvPass>()].copy_from_slice(bytemuck::bytes_of(&p));
        }
        let uniforms = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("env passes"),
            contents: &bytes,
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let sums = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("env sums"),
            size: (texels.max(1) as u64) * 32,
            usage: wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        EnvPasses {
            uniforms,
            sums,
            offsets: (0..n).map(|c| c * stride).collect(),
        }
    }

    /// The bind group entries of the environment's own bindings (10 to 14).
    pub fn resources(&self) -> [(u32, wgpu::BindingResource<'_>); 5] {
        [
            (10, self.uniforms.as_entire_binding()),
            (11, self.texels.as_entire_binding()),
            (12, self.coeffs.as_entire_binding()),
            (13, self.ladder.as_entire_binding()),
            (14, self.levels.as_entire_binding()),
        ]
    }
}
