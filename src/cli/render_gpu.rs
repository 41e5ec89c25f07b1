//! `ndfscope render --renderer gpu`: the headless device, and what report.json says of
//! it (the measuring itself is the GPU crate's `GpuMeasure`).

use anyhow::{Context, Result};
use ndfscope_core::render::Prepared;
use ndfscope_gpu::{GpuContext, GpuMeasure};
use serde_json::{Value, json};

/// A headless device's measurer, the surface uploaded.
pub fn gpu_measure(prepared: &Prepared) -> Result<GpuMeasure> {
    let ctx = GpuContext::headless().context("--renderer gpu")?;
    Ok(GpuMeasure::new(ctx.device, ctx.queue, ctx.info, prepared))
}

/// The adapter and the clock, for report.json.
pub fn gpu_json(g: &GpuMeasure) -> Value {
    let i = g.info();
    json!({
        "adapter": i.name,
        "device_type": format!("{:?}", i.device_type),
        "driver": format!("{} {}", i.driver, i.driver_info),
        "software_rasteriser_on_the_cpu": g.on_cpu(),
        "clock": g.clock(),
        "clock_description": g.clock().name(),
    })
}
