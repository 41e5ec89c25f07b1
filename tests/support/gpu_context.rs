//! The GPU tests' device (tests/gpu.rs, tests/gpu_parallax.rs): lavapipe or another Vulkan
//! device, or a counted skip where NDFSCOPE_SKIP_GPU=1 says there is none.

use ndfscope_gpu::GpuContext;

/// A Vulkan device, or None (skip, written to the skip log) with NDFSCOPE_SKIP_GPU=1;
/// fails otherwise.
pub fn context() -> Option<GpuContext> {
    let skip = std::env::var("NDFSCOPE_SKIP_GPU").is_ok_and(|v| v == "1");
    match GpuContext::headless() {
        Ok(c) => {
            assert_eq!(c.info.backend, wgpu::Backend::Vulkan);
            println!(
                "GPU: {} ({:?}, driver {} {})",
                c.info.name, c.info.device_type, c.info.driver, c.info.driver_info
            );
            Some(c)
        }
        Err(e) if skip => {
            ndfscope_core::skip::skip(&format!("NDFSCOPE_SKIP_GPU=1 and no device: {e}"));
            None
        }
        Err(e) => panic!(
            "{e}\nThe GPU tests need a Vulkan device: install mesa-vulkan-drivers (lavapipe) \
             and libvulkan1, or set NDFSCOPE_SKIP_GPU=1 to skip them."
        ),
    }
}
