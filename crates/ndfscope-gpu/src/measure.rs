//! The perspective view's cost curve on this renderer: supersampling and the methods'
//! panes drawn and timed as GPU passes ([`crate::timing`]), their errors against the
//! CPU's references (`render --renderer gpu` and the app's cost-curve window).

use crate::timing::{PassTime, clock_of};
use crate::{Display, GpuRenderer, Light, PaneDesc, PaneSource, View};
use ndfscope_core::measure::cost_curve::CostPoint;
use ndfscope_core::measure::noisy::{Noisy, debiased_rel_rmse};
use ndfscope_core::measure::reference::PixelReference;
use ndfscope_core::methods::Baked;
use ndfscope_core::planes::Planes;
use ndfscope_core::render::Prepared;
use ndfscope_core::{lobes::Shading, render::Lookup, render::Perspective};

/// A renderer of its own on a device, with the surface uploaded, lit as the surface
/// is: with its shadows (`Prepared::shadowing`, the panes' visibility method on every
/// method) or its environment (`Prepared::environment`).
pub struct GpuMeasure {
    device: wgpu::Device,
    queue: wgpu::Queue,
    info: wgpu::AdapterInfo,
    r: GpuRenderer,
    light: Light,
    /// Why the surface cannot be drawn as the CPU draws it, if it cannot.
    refused: Option<String>,
}

/// The GPU renderer drew nothing (it has no pipeline for the method).
#[derive(Debug, thiserror::Error)]
#[error("the GPU renderer drew nothing for {0}")]
pub struct NotDrawn(pub String);

/// One method's pane on the GPU: its image, its time, and with the hardware lookup the
/// same pane by the software rule (probes) for the departure between the two.
pub struct GpuPane {
    pub image: Planes,
    pub time: PassTime,
    pub rule_image: Option<Planes>,
}

impl GpuMeasure {
    /// Pipelines on `device` (seconds on a software rasteriser) and the surface uploaded.
    pub fn new(
        device: wgpu::Device,
        queue: wgpu::Queue,
        info: wgpu::AdapterInfo,
        prepared: &Prepared,
    ) -> GpuMeasure {
        let mut r = GpuRenderer::new(&device, wgpu::TextureFormat::Rgba8Unorm);
        r.set_surface(&device, &queue, prepared);
        let mut light = Light::Direction;
        let mut refused = None;
        if let Some(sh) = &prepared.shadowing {
            match r.set_shadowing(&device, &queue, sh) {
                Some(vis) if !sh.visibility_only => light = Light::Shadowed { vis },
                _ => {
                    refused =
                        Some("a shadowed surface without a visibility method on its panes".into())
                }
            }
        }
        if let Some(env) = &prepared.environment {
            match r.set_environment(&device, env) {
                Ok(()) => light = Light::Environment,
                Err(e) => refused = Some(e),
            }
        }
        GpuMeasure {
            device,
            queue,
            info,
            r,
            light,
            refused,
        }
    }

    pub fn info(&self) -> &wgpu::AdapterInfo {
        &self.info
    }

    /// Whether the adapter is a software rasteriser running on the CPU (lavapipe).
    pub fn on_cpu(&self) -> bool {
        self.info.device_type == wgpu::DeviceType::Cpu
    }

    /// What times the passes.
    pub fn clock(&self) -> crate::Clock {
        clock_of(&self.device)
    }

    /// What times the passes, in words: "the GPU renderer on ADAPTER[, a software
    /// rasteriser on the CPU], by CLOCK".
    pub fn describe(&self, clock: crate::Clock) -> String {
        let cpu = if self.on_cpu() {
            ", a software rasteriser on the CPU"
        } else {
            ""
        };
        format!(
            "the GPU renderer on {}{cpu}, by {}",
            self.info.name,
            clock.name()
        )
    }

    fn desc(
        &self,
        source: PaneSource,
        s: &Shading,
        cam: &Perspective,
        spp: usize,
        seed: u64,
    ) -> PaneDesc {
        PaneDesc {
            source,
            view: View::Perspective(*cam),
            shading: *s,
            spp: spp as u32,
            seed: seed as u32,
            exposure: 0.0,
            display: Display::Radiance,
            width: cam.width as u32,
            height: cam.height as u32,
            light: self.light,
        }
    }

    /// Draw pane 0 as `d` once and read it back (not timed).
    fn draw(&mut self, d: &PaneDesc) -> Result<Planes, NotDrawn> {
        if let Some(why) = &self.refused {
            return Err(NotDrawn(why.clone()));
        }
        let (dev, q) = (&self.device, &self.queue);
        let mut enc = dev.create_command_encoder(&Default::default());
        if !self.r.render_radiance(dev, q, &mut enc, 0, d, None) {
            return Err(NotDrawn(format!("{:?}", d.source)));
        }
        q.submit([enc.finish()]);
        Ok(self.r.read_radiance(dev, q, 0))
    }

    /// Draw pane 0 as `d`, time its radiance pass, and read it back.
    fn draw_timed(&mut self, d: &PaneDesc) -> Result<(Planes, PassTime), NotDrawn> {
        if let Some(why) = &self.refused {
            return Err(NotDrawn(why.clone()));
        }
        let (dev, q) = (&self.device, &self.queue);
        let time = self
            .r
            .time_radiance(dev, q, 0, d)
            .ok_or_else(|| NotDrawn(format!("{:?}", d.source)))?;
        Ok((self.r.read_radiance(dev, q, 0), time))
    }

    /// Supersampling's cost curve on the GPU against the pixel reference: N = 1, 2, 4,
    /// ... below its sample count, each with a seed of its own, timed as GPU passes.
    pub fn supersampling_curve(
        &mut self,
        s: &Shading,
        cam: &Perspective,
        pixel: &PixelReference,
        seed: u64,
        progress: &dyn Fn(&str),
    ) -> Result<Vec<(CostPoint, PassTime)>, NotDrawn> {
        let mask = pixel.mask();
        let mut curve = Vec::new();
        let mut n = 1;
        while n < pixel.spp {
            progress(&format!("GPU supersampling at {n} spp"));
            let d = self.desc(
                PaneSource::GroundTruth,
                s,
                cam,
                n,
                seed ^ (0xC0FFEE + n as u64),
            );
            let (img, time) = self.draw_timed(&d)?;
            let e = debiased_rel_rmse(&Noisy::exact(img), &pixel.image, Some(&mask));
            curve.push((
                CostPoint {
                    spp: n,
                    rel_rmse: e.rel_rmse,
                    seconds: time.seconds,
                },
                time,
            ));
            n *= 2;
        }
        Ok(curve)
    }

    /// One method's pane: uploaded, drawn, timed and read back; with the hardware
    /// lookup and parameters that filter linearly, also the software rule's pane.
    pub fn method(
        &mut self,
        prepared: &Prepared,
        baked: &Baked,
        s: &Shading,
        cam: &Perspective,
    ) -> Result<GpuPane, NotDrawn> {
        let (dev, q) = (&self.device, &self.queue);
        self.r.set_bake(dev, q, prepared, baked);
        let id = baked.method.info().id;
        let d = self.desc(PaneSource::Method(id), s, cam, 1, 1);
        let (image, time) = self.draw_timed(&d)?;
        let rule_image = if cam.lookup == Lookup::Hardware && baked.method.linear() {
            let rule = Perspective {
                lookup: Lookup::Probes,
                ..*cam
            };
            let d = self.desc(PaneSource::Method(id), s, &rule, 1, 1);
            Some(self.draw(&d)?)
        } else {
            None
        };
        Ok(GpuPane {
            image,
            time,
            rule_image,
        })
    }
}

/// Relative RMSE of `a` against `b` over `mask` (both exact images).
pub fn departure(a: &Planes, b: &Planes, mask: &[bool]) -> f64 {
    debiased_rel_rmse(
        &Noisy::exact(a.clone()),
        &Noisy::exact(b.clone()),
        Some(mask),
    )
    .rel_rmse
}

/// One clock for a whole cost curve: where a pass could not be timed by its stamps,
/// every pass takes its wall time (a submission's overhead then counts for all), so
/// supersampling and the methods are timed alike. Rewrites the curve's and the methods'
/// seconds accordingly and returns the clock used.
pub fn one_clock(
    curve: &mut [CostPoint],
    curve_times: &[PassTime],
    method_seconds: &mut [f64],
    method_times: &[PassTime],
) -> crate::Clock {
    let wall = curve_times
        .iter()
        .chain(method_times)
        .any(|t| t.clock == crate::Clock::WallClock);
    if !wall {
        return crate::Clock::Timestamps;
    }
    for (c, t) in curve.iter_mut().zip(curve_times) {
        c.seconds = t.wall_seconds;
    }
    for (s, t) in method_seconds.iter_mut().zip(method_times) {
        *s = t.wall_seconds;
    }
    crate::Clock::WallClock
}
