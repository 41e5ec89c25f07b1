//! Frame time of the GPU renderer: four 512x512 perspective panes of the default builtin
//! surface at 512x512, rendered and waited for, averaged over a few frames; each pane
//! alone; then a 512x512 supersampled ground truth pane.
//!
//! `cargo run --example gpu_frame [-- ids]` (needs a Vulkan device; lavapipe works):
//! `ids` is a comma-separated list of methods (default: the first four of the list).

use ndfscope_core::methods::{METHODS, MethodSettings};
use ndfscope_core::render::Prepared;
use ndfscope_core::{lobes::Shading, render::Perspective};
use ndfscope_gpu::{Display, GpuContext, GpuRenderer, Light, PaneDesc, PaneSource, View};
use std::time::Instant;

fn main() -> anyhow::Result<()> {
    let ctx = GpuContext::headless()?;
    println!("device: {} ({:?})", ctx.info.name, ctx.info.device_type);
    let surface = ndfscope_core::map::builtin(ndfscope_core::map::DEFAULT_BUILTIN, 512, 512)?;
    let p = Prepared::new(surface);
    let mut r = GpuRenderer::new(&ctx.device, wgpu::TextureFormat::Rgba8UnormSrgb);
    r.set_surface(&ctx.device, &ctx.queue, &p);
    let cam = Perspective::default();
    let shading = Shading {
        kd: 0.3,
        ..Shading::default()
    };
    let mut panes = Vec::new();
    let list = std::env::args().nth(1).unwrap_or_default();
    let entries: Vec<_> = if list.is_empty() {
        METHODS.iter().take(4).collect()
    } else {
        ndfscope_core::methods::parse_list(&list)?
    };
    for entry in entries {
        let baked = p.bake((entry.make)(&MethodSettings::default()), &|_| {});
        r.set_bake(&ctx.device, &ctx.queue, &p, &baked);
        panes.push(PaneDesc {
            source: PaneSource::Method(entry.id()),
            view: View::Perspective(cam),
            shading,
            spp: 64,
            seed: 1,
            exposure: 0.0,
            display: Display::Radiance,
            width: 512,
            height: 512,
            light: Light::Direction,
        });
    }
    let names: Vec<_> = panes.iter().map(|d| format!("{:?}", d.source)).collect();
    let frame = |r: &mut GpuRenderer, panes: &[PaneDesc]| {
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        for (i, d) in panes.iter().enumerate() {
            r.render(&ctx.device, &ctx.queue, &mut enc, i, d);
        }
        ctx.queue.submit([enc.finish()]);
        let _ = ctx.device.poll(wgpu::PollType::wait_indefinitely());
    };
    frame(&mut r, &panes);
    let n = 5;
    let t = Instant::now();
    for _ in 0..n {
        frame(&mut r, &panes);
    }
    let ms = t.elapsed().as_secs_f64() * 1e3 / n as f64;
    println!(
        "{} panes 512x512 ({}): {ms:.1} ms/frame",
        panes.len(),
        names.join(", ")
    );
    for (i, d) in panes.iter().enumerate() {
        frame(&mut r, std::slice::from_ref(d));
        let t = Instant::now();
        for _ in 0..n {
            frame(&mut r, std::slice::from_ref(d));
        }
        let ms = t.elapsed().as_secs_f64() * 1e3 / n as f64;
        println!("  pane {i} {:?}: {ms:.1} ms", d.source);
    }
    let gt = PaneDesc {
        source: PaneSource::GroundTruth,
        ..panes[0].clone()
    };
    frame(&mut r, std::slice::from_ref(&gt));
    let t = Instant::now();
    frame(&mut r, std::slice::from_ref(&gt));
    println!(
        "ground truth 512x512 at {} spp: {:.1} ms",
        gt.spp,
        t.elapsed().as_secs_f64() * 1e3
    );
    Ok(())
}
