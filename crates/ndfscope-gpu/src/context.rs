//! The device: what the renderer needs from an adapter (features, limits), and a
//! headless device of its own for tests and exports.

/// Array layers asked for: SH at order 12 needs 43 (169 channels), vmf 10 (5 K = 40
/// channels); wgpu's default is 256, lavapipe offers 2048; more leaves room for methods
/// with more parameters.
const MAX_ARRAY_LAYERS: u32 = 2048;
/// Largest 2D texture asked for: maps up to `map::MAX_SIDE` texels wide.
const MAX_SIDE: u32 = 16384;
/// Largest storage buffer asked for: an environment's prefilter ladder (1 GiB holds
/// that of a 4096 x 2048 environment; wgpu's default, 128 MiB, of about 1024 x 512).
const MAX_STORAGE: u64 = 1 << 30;

/// Errors of the GPU renderer.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    #[error(
        "no Vulkan adapter found: install a Vulkan driver (on Debian/Ubuntu: `apt-get install mesa-vulkan-drivers libvulkan1` for the lavapipe software rasteriser)"
    )]
    NoAdapter,
    #[error("the Vulkan adapter '{name}' lacks {what}")]
    Unsupported { name: String, what: String },
    #[error("could not create the device: {0}")]
    Device(#[from] wgpu::RequestDeviceError),
}

/// Features the renderer needs (compute and storage textures are core).
pub fn required_features() -> wgpu::Features {
    wgpu::Features::FLOAT32_FILTERABLE
}

/// Limits the renderer needs from `adapter`: the defaults, with as many texture array
/// layers (up to 2048), as large 2D textures (up to 16384) and storage buffers (up to
/// 1 GiB, not below the defaults) as the adapter offers.
pub fn required_limits(adapter: &wgpu::Adapter) -> wgpu::Limits {
    let a = adapter.limits();
    let d = wgpu::Limits::default();
    let storage = a.max_storage_buffer_binding_size.min(MAX_STORAGE);
    wgpu::Limits {
        max_texture_array_layers: a.max_texture_array_layers.min(MAX_ARRAY_LAYERS),
        max_texture_dimension_2d: a.max_texture_dimension_2d.min(MAX_SIDE),
        max_storage_buffer_binding_size: storage.max(d.max_storage_buffer_binding_size),
        max_buffer_size: a.max_buffer_size.min(MAX_STORAGE).max(d.max_buffer_size),
        ..d
    }
}

/// A device of its own, without a window.
pub struct GpuContext {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
}

impl GpuContext {
    /// A Vulkan device (real GPU or lavapipe), never GL: llvmpipe's GL does not filter
    /// 32-bit float textures, so a test there could pass on a degraded path.
    pub fn headless() -> Result<GpuContext, GpuError> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = wgpu::Backends::VULKAN;
        let instance = wgpu::Instance::new(desc);
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: None,
            ..Default::default()
        }))
        .map_err(|_| GpuError::NoAdapter)?;
        let info = adapter.get_info();
        if info.backend != wgpu::Backend::Vulkan {
            return Err(GpuError::NoAdapter);
        }
        if !adapter.features().contains(required_features()) {
            return Err(GpuError::Unsupported {
                name: info.name.clone(),
                what: "filtering of 32-bit float textures".into(),
            });
        }
        let (device, queue) =
            pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
                label: Some("ndfscope"),
                required_features: required_features()
                    | (crate::timing::timing_features() & adapter.features()),
                required_limits: required_limits(&adapter),
                ..Default::default()
            }))?;
        Ok(GpuContext {
            device,
            queue,
            info,
        })
    }
}
