//! The cost-curve window (MATH.md, "Supersampling's cost curve and the equivalent spp"):
//! for the perspective view's camera, supersampling's debiased error e(N) and render
//! time t(N) for N = 1, 2, 4, ... up to a cap, against the converged pixel reference the
//! core computes, drawn as error against time on log-log axes, with every method as a
//! point (its total error and its render time) and, per method, its equivalent spp and
//! speedup. Everything is measured in a background job on the renderer that draws the
//! panes: the CPU renderer, or, when the GPU draws them, the GPU renderer on the same
//! device (its passes timed by timestamp queries where they are plausible, else by the
//! wall time of submitted-and-waited passes; the same renderer and clock time
//! supersampling and the methods); the window only draws the result. Before it starts,
//! the job estimates its time from a probe of the view (widgets/budget.rs): past the
//! app's budget the window asks first.

use crate::app::jobs::compute::{DataKey, Loaded};
use crate::app::jobs::data::Progress;
use crate::app::jobs::{Token, Worker, guarded};
use crate::app::panes::gpu::GpuDevice;
use crate::app::widgets::budget::{self, Answer, Estimate, Gated};
use egui::Color32;
use egui_plot::{GridInput, GridMark, HoverPosition, Line, LineStyle, Plot, Points, Text};
use ndfscope_core::measure::budget::seconds_per_sample;
use ndfscope_core::measure::cost_curve::CostPoint;
use ndfscope_core::measure::noisy::debiased_rel_rmse;
use ndfscope_core::measure::reference;
use ndfscope_core::measure::split::{self, MethodFigures, SplitOptions};
use ndfscope_core::methods::{Baked, METHODS};
use ndfscope_core::render::{self, Prepared};
use ndfscope_core::{lobes::Shading, render::Perspective};
use ndfscope_gpu::GpuMeasure;
use std::ops::RangeInclusive;
use std::sync::Arc;
use web_time::Instant;

/// Largest N of the curve the user can pick (the reference then has 2 N samples).
pub const CAPS: [usize; 7] = [16, 32, 64, 128, 256, 512, 1024];
/// Stop refining the reference once its relative standard error is this (the figures
/// are debiased for its noise; a quieter reference only makes them less noisy).
const CONVERGE: f64 = 0.01;
/// Samples per pixel of the footprint-matched reference (for the NDF error).
const FOOTPRINT_SPP: usize = 256;
const SEED: u64 = 1;

/// What a measurement depends on.
#[derive(Clone, Debug, PartialEq)]
pub struct CostKey {
    pub data: DataKey,
    pub shading: Shading,
    pub camera: Perspective,
    pub cap: usize,
    /// The GPU adapter that draws the panes and is timed (None: the CPU renderer).
    pub gpu: Option<String>,
}

pub struct CostRequest {
    key: CostKey,
    prepared: Arc<Prepared>,
    /// METHODS index and bake of every method that has one.
    bakes: Vec<(usize, Arc<Baked>)>,
    progress: Arc<Progress>,
    gpu: Option<GpuDevice>,
    /// Past this many seconds (estimated) the job does not start but says so (None: the
    /// user said start anyway).
    budget: Option<f64>,
}

/// Everything one measurement found.
#[derive(Clone, Debug)]
pub struct Measured {
    pub key: CostKey,
    pub reference_spp: usize,
    pub reference_rel_std_error: f64,
    pub footprint_rel_rmse: f64,
    pub horizon_pixels: usize,
    pub curve: Vec<CostPoint>,
    /// METHODS index and figures; methods whose render failed are in `failed`.
    pub methods: Vec<(usize, MethodFigures)>,
    pub failed: Vec<String>,
    pub seconds: f64,
    /// What timed the renders, in words (the renderer, its adapter, the clock).
    pub timed_on: String,
}

/// What the plot draws, in log10 units (x: seconds, y: relative RMSE). Points whose
/// time or error is not positive cannot be drawn on log axes and are counted instead.
#[derive(Clone, Debug, Default)]
pub struct PlotData {
    /// Supersampling: (N, [log10 t, log10 e]).
    pub curve: Vec<(usize, [f64; 2])>,
    /// Per method: METHODS index, its point, and the point of the curve at the same
    /// error (at t(N_eq) = speedup * t_m), when it has an equivalent.
    pub methods: Vec<(usize, [f64; 2], Option<[f64; 2]>)>,
    pub left_out: usize,
}

fn log_point(seconds: f64, error: f64) -> Option<[f64; 2]> {
    let p = [seconds.log10(), error.log10()];
    (p[0].is_finite() && p[1].is_finite()).then_some(p)
}

impl Measured {
    pub fn plot_data(&self) -> PlotData {
        let mut d = PlotData::default();
        for c in &self.curve {
            match log_point(c.seconds, c.rel_rmse) {
                Some(p) => d.curve.push((c.spp, p)),
                None => d.left_out += 1,
            }
        }
        for (i, f) in &self.methods {
            let Some(p) = log_point(f.seconds, f.rel_rmse) else {
                d.left_out += 1;
                continue;
            };
            let same_error = f
                .equivalent
                .and_then(|q| log_point(q.speedup * f.seconds, f.rel_rmse));
            d.methods.push((*i, p, same_error));
        }
        d
    }
}

/// Run one measurement; None when a newer request superseded it.
fn measure(q: CostRequest, token: &Token) -> Option<Gated<Result<Measured, String>>> {
    let (p, s, cam, cap) = (&*q.prepared, &q.key.shading, &q.key.camera, q.key.cap);
    q.progress.set("estimating the cost", 0.0);
    if let Some(e) = budget::over_budget(q.budget, || {
        // In samples a pixel on the CPU: the reference (at most 2 cap), the
        // footprint-matched one, supersampling's curve (1 + 2 + ... below 2 cap: on the
        // GPU when it draws the panes, not counted), and about one a method.
        let curve = if q.gpu.is_some() { 0 } else { 2 * cap };
        let samples = (2 * cap + FOOTPRINT_SPP + curve + q.bakes.len()) as f64;
        (
            format!(
                "the cost curve ({}x{} pixels, up to {} spp)",
                cam.width, cam.height, cap
            ),
            seconds_per_sample(p, s, cam) * (cam.width * cam.height) as f64 * samples,
        )
    }) {
        return Some(Gated::Over(e));
    }
    Some(Gated::Done(
        match guarded("cost curve", || measure_in(&q, token)) {
            Ok(r) => r?,
            Err(e) => Err(e),
        },
    ))
}

fn measure_in(q: &CostRequest, token: &Token) -> Option<Result<Measured, String>> {
    let start = Instant::now();
    let (p, s, cam, cap) = (&*q.prepared, &q.key.shading, &q.key.camera, q.key.cap);
    // Work in units of one sample per pixel: the reference 2 cap, the curve about 2 cap,
    // the footprint-matched reference and the methods about cap / 2 together.
    let total = 4.5 * cap as f32;
    let set = |text: &str, done: f32| q.progress.set(text, (done / total).clamp(0.0, 1.0));
    let o = SplitOptions {
        spp: 2 * cap,
        converge: Some(CONVERGE),
        footprint_spp: FOOTPRINT_SPP,
        seed: SEED,
        cost_curve: true,
    };
    set("reference", 0.0);
    let pixel = split::converged_reference(p, s, cam, &o, &|spp, e| {
        set(
            &format!("reference {spp} spp, relative standard error {e:.3}"),
            spp as f32,
        )
    });
    if token.superseded() {
        return None;
    }
    let mask = pixel.mask();
    let base = 2.0 * cap as f32;
    let mut gpu = q.gpu.as_ref().map(|g| {
        set("building the GPU renderer's pipelines", base);
        GpuMeasure::new(g.device.clone(), g.queue.clone(), g.info.clone(), p)
    });
    let calls = std::cell::Cell::new(0u32);
    let progress = |m: &str| {
        // The k-th call starts N = 2^k; the N before it took 2^k - 1 in all.
        let k = calls.get();
        calls.set(k + 1);
        set(m, base + ((1u64 << k) - 1) as f32);
    };
    let (mut curve, curve_times) = match &mut gpu {
        Some(g) => match g.supersampling_curve(s, cam, &pixel, SEED, &progress) {
            Ok(c) => c.into_iter().unzip(),
            Err(e) => return Some(Err(e.to_string())),
        },
        None => (
            split::supersampling_curve(p, s, cam, &pixel, SEED, &progress),
            Vec::new(),
        ),
    };
    if token.superseded() {
        return None;
    }
    set("footprint-matched reference", base + 2.0 * cap as f32);
    let fp = reference::footprint_reference(p, s, cam, cam.aniso, FOOTPRINT_SPP, SEED ^ 0xF00D);
    let footprint = debiased_rel_rmse(&fp, &pixel.image, Some(&mask));
    let mut rendered = Vec::new();
    let mut failed = Vec::new();
    for (n, (i, b)) in q.bakes.iter().enumerate() {
        if token.superseded() {
            return None;
        }
        let info = &METHODS[*i].info;
        set(
            &format!("rendering {}", info.name),
            4.0 * cap as f32 + 0.5 * cap as f32 * n as f32 / q.bakes.len().max(1) as f32,
        );
        let t = Instant::now();
        let out = match &mut gpu {
            Some(g) => g
                .method(p, b, s, cam)
                .map(|pane| (pane.image, pane.time.seconds, Some(pane.time)))
                .map_err(|e| format!("{}: {e}", info.id)),
            None => guarded(info.id, || render::method_perspective(p, b, s, cam))
                .map(|img| (img, t.elapsed().as_secs_f64(), None)),
        };
        match out {
            Ok(r) => rendered.push((*i, r)),
            Err(e) => failed.push(e),
        }
    }
    let mut secs: Vec<f64> = rendered.iter().map(|r| r.1.1).collect();
    let times: Vec<_> = rendered.iter().filter_map(|r| r.1.2).collect();
    let timed_on = match &gpu {
        Some(g) => g.describe(ndfscope_gpu::one_clock(
            &mut curve,
            &curve_times,
            &mut secs,
            &times,
        )),
        None => "the CPU renderer".to_string(),
    };
    let methods = rendered
        .iter()
        .zip(&secs)
        .map(|((i, (img, _, _)), secs)| {
            let id = METHODS[*i].info.id;
            let f = split::method_figures(id, img, *secs, &pixel.image, &fp, &mask, &curve);
            (*i, f)
        })
        .collect();
    set("done", total);
    Some(Ok(Measured {
        key: q.key.clone(),
        reference_spp: pixel.spp,
        reference_rel_std_error: pixel.image.rel_std_error(Some(&mask)),
        footprint_rel_rmse: footprint.rel_rmse,
        horizon_pixels: pixel.horizon_pixels(),
        curve,
        methods,
        failed,
        seconds: start.elapsed().as_secs_f64(),
        timed_on,
    }))
}

/// The window, its background job and the last measurement.
pub struct CostCurveWindow {
    pub open: bool,
    /// Largest N of the curve.
    pub cap: usize,
    worker: Option<Worker<CostRequest, Gated<Result<Measured, String>>>>,
    progress: Arc<Progress>,
    /// The key of the running or last submitted measurement.
    submitted: Option<CostKey>,
    pub result: Option<Result<Measured, String>>,
    /// A measurement past the budget, not started: the dialog asks (its key with it).
    pub asking: Option<(Estimate, CostKey)>,
    /// The last one the user declined (said under the button until the next).
    declined: Option<Estimate>,
    /// The shape the perspective view shows, when not the plane (the curve stays the
    /// plane's, and the window says so).
    pub on_shape: Option<&'static str>,
}

impl Default for CostCurveWindow {
    fn default() -> Self {
        CostCurveWindow {
            open: false,
            cap: 256,
            worker: None,
            progress: Arc::new(Progress::default()),
            submitted: None,
            result: None,
            asking: None,
            declined: None,
            on_shape: None,
        }
    }
}

const CURVE: Color32 = Color32::from_rgb(150, 150, 150);

/// The colour of a method's point (by METHODS index).
fn method_color(i: usize) -> Color32 {
    crate::app::widgets::series_color(i)
}

/// 10^v for a label, in plain decimals where they are short.
pub fn pow10(v: f64) -> String {
    let x = 10f64.powf(v);
    if (1e-3..1e4).contains(&x) {
        let digits = (-v.floor()).max(0.0) as usize;
        format!("{x:.digits$}")
    } else {
        format!("{x:.0e}")
    }
}

/// Grid marks of a log10 axis: every decade, and 2 and 5 times it when few decades show.
pub fn log_marks(input: GridInput) -> Vec<GridMark> {
    let (lo, hi) = input.bounds;
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return Vec::new();
    }
    let mut marks = Vec::new();
    let few = hi - lo < 3.0;
    for d in (lo.floor() as i64)..=(hi.ceil() as i64) {
        let d = d as f64;
        marks.push(GridMark {
            value: d,
            step_size: 1.0,
        });
        if few {
            for m in [2f64, 5.0] {
                marks.push(GridMark {
                    value: d + m.log10(),
                    step_size: 0.1,
                });
            }
        }
    }
    marks.retain(|m| m.value >= lo && m.value <= hi);
    marks
}

/// A log10 axis's mark as its value.
pub fn axis_label(m: GridMark, _: &RangeInclusive<f64>) -> String {
    pow10(m.value)
}

impl CostCurveWindow {
    /// A measurement of `key` is running or waiting.
    pub fn busy(&self) -> bool {
        self.worker.as_ref().is_some_and(|w| w.busy())
    }

    /// Start measuring `key` (a running measurement of another key is superseded); past
    /// `budget` (estimated) it asks first (None: it starts).
    fn submit(
        &mut self,
        ctx: &egui::Context,
        key: CostKey,
        l: &Loaded,
        gpu: Option<GpuDevice>,
        budget: Option<f64>,
    ) {
        let worker = self.worker.get_or_insert_with(|| {
            let c = ctx.clone();
            Worker::new("cost-curve", measure, move || c.request_repaint())
        });
        let bakes = l
            .bakes
            .iter()
            .enumerate()
            .filter_map(|(i, b)| Some((i, b.as_ref()?.as_ref().ok()?.clone())))
            .collect();
        self.progress.set("starting", 0.0);
        self.submitted = Some(key.clone());
        self.declined = None;
        worker.submit(CostRequest {
            key,
            prepared: l.prepared.clone(),
            bakes,
            progress: self.progress.clone(),
            gpu,
            budget,
        });
    }

    /// Take a measurement that came (whether or not the window is open).
    pub fn poll(&mut self) {
        match self.worker.as_mut().and_then(|w| w.poll()) {
            Some(Gated::Done(r)) => self.result = Some(r),
            Some(Gated::Over(e)) => self.asking = self.submitted.clone().map(|k| (e, k)),
            None => {}
        }
        if !self.open
            && let Some((e, _)) = self.asking.take()
        {
            // Closed while it asked: as Cancel.
            self.declined = Some(e);
        }
    }

    /// The window's contents (in the dock, while open). `camera`: the perspective
    /// view's camera at its render size; `budget`: the app's, seconds (a measurement
    /// estimated past it asks first).
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        loaded: Option<&Loaded>,
        shading: Shading,
        camera: Perspective,
        gpu: Option<GpuDevice>,
        budget: f64,
    ) {
        let ctx = ui.ctx().clone();
        let key = loaded.map(|l| CostKey {
            data: l.data_key(),
            shading,
            camera,
            cap: self.cap,
            gpu: gpu.as_ref().map(|g| g.info.name.clone()),
        });
        // Measured once when the window opens (and every method is baked); again only
        // when asked (a measurement takes seconds of every core, so dragging the camera
        // must not restart it).
        let ready = loaded.filter(|l| l.bakes.iter().all(Option::is_some));
        if let (Some(k), Some(l)) = (&key, ready)
            && self.submitted.is_none()
        {
            self.submit(&ctx, k.clone(), l, gpu.clone(), Some(budget));
        }
        // Past the budget: Start anyway measures what was asked, Cancel keeps what shows.
        if let Some((e, k)) = self.asking.clone() {
            match budget::dialog(&ctx, "cost-curve", &e) {
                Some(Answer::Start) => {
                    self.asking = None;
                    if let Some(l) = ready {
                        self.submit(&ctx, k, l, gpu.clone(), None);
                    }
                }
                Some(Answer::Cancel) => {
                    self.asking = None;
                    self.declined = Some(e);
                }
                None => {}
            }
        }
        let again = self.contents(ui, key.as_ref());
        if again && let (Some(k), Some(l)) = (key, ready) {
            self.submit(&ctx, k, l, gpu, Some(budget));
        }
        if self.busy() {
            // Only the progress bar moves: a slow redraw leaves the cores to the
            // measurement (a software GPU draws the panes on them too).
            ctx.request_repaint_after(std::time::Duration::from_millis(500));
        }
    }

    /// The window's contents; true when the user asks for a new measurement.
    fn contents(&mut self, ui: &mut egui::Ui, key: Option<&CostKey>) -> bool {
        let mut again = false;
        ui.strong("Relative RMSE (debiased) vs. render time, s");
        ui.weak(
            "Supersampling at N = 1, 2, 4, ... samples per pixel (the curve) and every \
             method (a point), on the perspective view's camera, against the converged \
             pixel reference; all timed on the renderer that draws the panes (the CPU's, \
             or the GPU's when it draws them), in this job (the bakes are not counted; \
             the app's other work shares the machine).",
        );
        if let Some(shape) = self.on_shape {
            ui.colored_label(
                ui.visuals().warn_fg_color,
                format!(
                    "Measured on the plane, not on the {}: the perspective camera's \
                     settings over the tiled plane (the shapes' figures are \
                     `render --shape` or `render --mesh`'s, docs/curved.md).",
                    shape.to_lowercase()
                ),
            );
        }
        ui.horizontal(|ui| {
            egui::ComboBox::from_label("largest N")
                .selected_text(format!("{} spp", self.cap))
                .show_ui(ui, |ui| {
                    for c in CAPS {
                        ui.selectable_value(&mut self.cap, c, format!("{c} spp"));
                    }
                });
            again = ui
                .add_enabled(!self.busy() && key.is_some(), egui::Button::new("Measure"))
                .on_hover_text("measure again at the current view, shading and largest N")
                .clicked();
            if self.busy() {
                let (text, f) = self.progress.get();
                ui.spinner();
                ui.add(egui::ProgressBar::new(f).desired_width(200.0).text(text));
            }
        });
        if let Some(e) = &self.declined {
            ui.weak(format!("Not measured: {} Measure asks again.", e.line()));
        }
        let Some(result) = &self.result else {
            if self.declined.is_none() {
                ui.label(if key.is_some() {
                    "measuring…"
                } else {
                    "no map loaded"
                });
            }
            return again;
        };
        let m = match result {
            Ok(m) => m,
            Err(e) => {
                ui.colored_label(ui.visuals().error_fg_color, e);
                return again;
            }
        };
        if key.is_some_and(|k| *k != m.key) && !self.busy() {
            ui.colored_label(
                ui.visuals().warn_fg_color,
                "The view, map, shading or largest N changed since this measurement: \
                 press Measure for the current one.",
            );
        }
        let c = &m.key.camera;
        ui.label(format!(
            "{}x{} pixels, elevation {:.0}°, lookup {}, pixel filter {}; reference {} spp \
             (relative standard error {:.3}), {} horizon pixels left out; footprint error \
             {:.3}; measured in {:.1} s; timed on {}",
            c.width,
            c.height,
            c.elevation_deg,
            c.lookup.describe(c.aniso),
            c.pixel_filter.name(),
            m.reference_spp,
            m.reference_rel_std_error,
            m.horizon_pixels,
            m.footprint_rel_rmse,
            m.seconds,
            m.timed_on
        ));
        let data = m.plot_data();
        plot(ui, &data);
        if data.left_out > 0 {
            ui.weak(format!(
                "{} points with a zero error or time cannot be drawn on log axes",
                data.left_out
            ));
        }
        method_lines(ui, m);
        again
    }
}

fn plot(ui: &mut egui::Ui, d: &PlotData) {
    let fmt = |h: &HoverPosition<'_>| {
        let p = match h {
            HoverPosition::NearDataPoint { position, .. } => position,
            HoverPosition::Elsewhere { position } => position,
        };
        Some(format!("{} s\nrel. RMSE {}", pow10(p.x), pow10(p.y)))
    };
    Plot::new("cost-curve")
        .height(320.0)
        .legend(egui_plot::Legend::default().position(egui_plot::Corner::LeftBottom))
        .x_axis_label("render time, s (log scale)")
        .y_axis_label("relative RMSE, debiased (log scale)")
        .x_grid_spacer(log_marks)
        .y_grid_spacer(log_marks)
        .x_axis_formatter(axis_label)
        .y_axis_formatter(axis_label)
        .label_formatter(fmt)
        .allow_scroll(false)
        .show(ui, |p| {
            let pts: Vec<[f64; 2]> = d.curve.iter().map(|c| c.1).collect();
            let name = "supersampling e(N)";
            p.line(Line::new(name, pts.clone()).color(CURVE).width(2.0));
            p.points(Points::new(name, pts).color(CURVE).radius(3.0));
            for (n, q) in &d.curve {
                // Unnamed: only the line and the methods' points are in the legend.
                p.text(
                    Text::new("", (*q).into(), format!("{n}"))
                        .color(CURVE)
                        .anchor(egui::Align2::LEFT_BOTTOM),
                );
            }
            for (i, q, same) in &d.methods {
                let info = &METHODS[*i].info;
                let col = method_color(*i);
                if let Some(s) = same {
                    // At the method's error: where supersampling reaches it.
                    p.line(
                        Line::new("", vec![*q, *s])
                            .color(col.gamma_multiply(0.6))
                            .style(LineStyle::dashed_loose()),
                    );
                }
                p.points(
                    Points::new(info.name, vec![*q])
                        .color(col)
                        .radius(6.0)
                        .filled(true),
                );
                p.text(
                    Text::new("", (*q).into(), format!("  {}", info.id))
                        .color(col)
                        .anchor(egui::Align2::LEFT_CENTER),
                );
            }
        });
}

/// One line per method: its errors and time, equivalent spp and speedup.
fn method_lines(ui: &mut egui::Ui, m: &Measured) {
    let last = m.curve.last().map(|c| c.spp).unwrap_or(0);
    for (i, f) in &m.methods {
        let info = &METHODS[*i].info;
        let head = format!(
            "{}: error {:.3} (NDF {:.3}) in {:.1} ms",
            info.name,
            f.rel_rmse,
            f.rel_rmse_ndf,
            f.seconds * 1e3
        );
        let tail = match f.equivalent {
            Some(q) => format!(
                "equivalent to {:.1} spp supersampling{}, speedup {:.1}x (timed on {})",
                q.equivalent_spp,
                if q.extrapolated {
                    format!(" (extrapolated beyond {last} spp)")
                } else {
                    String::new()
                },
                q.speedup,
                if m.key.gpu.is_some() {
                    "the GPU"
                } else {
                    "the CPU"
                }
            ),
            None => "no equivalent spp (no positive error to place on the curve)".into(),
        };
        ui.colored_label(method_color(*i), format!("{head}: {tail}"));
    }
    for e in &m.failed {
        ui.colored_label(ui.visuals().error_fg_color, format!("not rendered: {e}"));
    }
}

#[cfg(test)]
#[path = "../tests/cost_curve.rs"]
mod tests;
