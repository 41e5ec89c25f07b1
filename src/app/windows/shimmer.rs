//! The Shimmer window (MATH.md, "Motion: shimmer, measured"): the perspective view's
//! camera path, every frame rendered at the window's own small size, measured in a
//! background job on the CPU renderer: each frame's supersampled reference in two
//! independent halves, every shown method's frames, each method's temporal-difference
//! error (TDE, debiased for the reference's noise) with its standard error, and
//! supersampling's temporal curve TDE(N) with fresh and with fixed sample positions,
//! drawn as TDE against spp on log-log axes with each method a horizontal line; below,
//! the flicker map of one method. The core computes every figure
//! (`ndfscope_core::measure::temporal`, as `ndfscope render --path` does); the window
//! only draws the result. Before it starts, the job estimates its time from a probe of
//! the view (widgets/budget.rs): past the app's budget the window asks first.

use crate::app::jobs::compute::{DataKey, Loaded};
use crate::app::jobs::data::{DataId, Progress};
use crate::app::jobs::{Token, Worker, guarded};
use crate::app::widgets::budget::{self, Answer, Estimate, Gated};
use ndfscope_core::export::color::sequential;
use ndfscope_core::measure::budget::{duration, seconds_per_sample};
use ndfscope_core::measure::cost_curve::Equivalent;
use ndfscope_core::measure::temporal::{
    self, MethodFrames, Pattern, ReferenceFrames, TemporalFigures, TemporalPoint,
};
use ndfscope_core::methods::{Baked, METHODS};
use ndfscope_core::planes::Planes;
use ndfscope_core::render::paths::CameraPath;
use ndfscope_core::render::{self, Prepared};
use ndfscope_core::{lobes::Shading, render::Perspective};
use plot::{method_lines, plot};
use std::sync::Arc;
use web_time::Instant;

mod plot;

/// The widths the window renders at (the height follows from the panes' aspect).
pub const WIDTHS: [usize; 5] = [64, 96, 128, 192, 256];
/// The reference's samples per pixel a frame the user can pick (the curve runs N = 1,
/// 2, 4, ... below it).
pub const SPPS: [usize; 5] = [8, 16, 32, 64, 128];
const SEED: u64 = 0x5417_3EED;
/// A method frame counted as this many samples per pixel of supersampling, for the
/// progress bar.
const METHOD_UNITS: f64 = 2.0;

/// What a measurement depends on.
#[derive(Clone, Debug, PartialEq)]
pub struct ShimmerKey {
    /// The map and the bakes of the methods measured.
    pub data: DataKey,
    pub shading: Shading,
    /// The perspective view's camera (the path's frame 0) at the window's size.
    pub camera: Perspective,
    pub path: CameraPath,
    /// The reference's samples per pixel a frame.
    pub spp: usize,
    /// The METHODS indices measured: the panes' methods.
    pub methods: Vec<usize>,
}

pub struct ShimmerRequest {
    key: ShimmerKey,
    prepared: Arc<Prepared>,
    bakes: Vec<(usize, Arc<Baked>)>,
    progress: Arc<Progress>,
    /// Past this many seconds (estimated) the job does not start but says so (None: the
    /// user said start anyway).
    budget: Option<f64>,
}

/// One method's figures over the path.
#[derive(Clone, Debug)]
pub struct MethodShimmer {
    /// METHODS index.
    pub index: usize,
    pub figures: TemporalFigures,
    pub seconds_per_frame: f64,
    /// Its temporal equivalent spp on supersampling's fresh and fixed curves.
    pub fresh: Option<Equivalent>,
    pub fixed: Option<Equivalent>,
    /// phi_p / RMS(R) per pixel (0 outside Omega).
    pub flicker: Vec<f32>,
}

/// Everything one measurement found.
#[derive(Clone, Debug)]
pub struct Measured {
    pub key: ShimmerKey,
    /// Fresh for every measurement (the pictures' textures are keyed by it).
    pub id: DataId,
    pub reference_rel_std_error: f64,
    pub temporal_noise: f64,
    pub loops: bool,
    /// The pixels counted in every frame (Omega).
    pub omega: Vec<bool>,
    pub curve: Vec<TemporalPoint>,
    pub methods: Vec<MethodShimmer>,
    /// The reference's own temporal noise per pixel over RMS(R), the flicker map's
    /// floor.
    pub noise: Vec<f32>,
    /// The flicker maps' full colour: the 99th percentile of every method's map.
    pub scale: f32,
    pub failed: Vec<String>,
    pub seconds: f64,
}

fn measure(q: ShimmerRequest, token: &Token) -> Option<Gated<Result<Measured, String>>> {
    match guarded("shimmer", || measure_in(&q, token)) {
        Ok(r) => r,
        Err(e) => Some(Gated::Done(Err(e))),
    }
}

/// The measurement's work in samples per pixel of one frame: the reference's frames, the
/// methods' (each frame counted as [`METHOD_UNITS`]) and supersampling's curve with fresh
/// and fixed samples (each N = 1, 2, 4, ... below the reference's spp, every frame).
fn work_units(key: &ShimmerKey, methods: usize) -> f64 {
    let f = key.path.frames as f64;
    let curve: f64 = curve_spps(key.spp).iter().map(|&n| n as f64).sum();
    f * (key.spp as f64 + METHOD_UNITS * methods as f64 + 2.0 * curve)
}

/// The curve's sample counts: N = 1, 2, 4, ... below `spp` (as the core runs them).
fn curve_spps(spp: usize) -> Vec<usize> {
    std::iter::successors(Some(1usize), |n| Some(n * 2))
        .take_while(|&n| n < spp)
        .collect()
}

fn measure_in(q: &ShimmerRequest, token: &Token) -> Option<Gated<Result<Measured, String>>> {
    let start = Instant::now();
    let (p, s, key) = (&*q.prepared, &q.key.shading, &q.key);
    let cams = key.path.cameras(&key.camera);
    for c in &cams {
        if let Err(e) = c.validate() {
            return Some(Gated::Done(Err(format!("a frame's camera: {e}"))));
        }
    }
    let f = cams.len() as f64;
    // Work in samples per pixel of one frame: the reference, the methods, the curve.
    let reference = f * key.spp as f64;
    let methods_units = f * METHOD_UNITS * q.bakes.len() as f64;
    let ns = curve_spps(key.spp);
    let per_pattern: f64 = ns.iter().map(|&n| n as f64 * f).sum();
    let total = work_units(key, q.bakes.len());
    let set = |text: &str, done: f64| {
        q.progress
            .set(text, (done / total.max(1.0)).clamp(0.0, 1.0) as f32)
    };
    set("estimating the cost", 0.0);
    let (w, h) = (key.camera.width, key.camera.height);
    if let Some(e) = budget::over_budget(q.budget, || {
        let per_pixel_sample = seconds_per_sample(p, s, &key.camera);
        (
            format!(
                "the shimmer measurement ({} frames of {w}x{h} pixels, {} spp a frame)",
                cams.len(),
                key.spp
            ),
            per_pixel_sample * (w * h) as f64 * total,
        )
    }) {
        return Some(Gated::Over(e));
    }
    set("reference frames", 0.0);
    let refs = ReferenceFrames::render(p, s, &cams, key.spp, SEED, key.path.loops(), &|t| {
        set(
            &format!("reference frame {} of {}", t + 1, cams.len()),
            (t + 1) as f64 * key.spp as f64,
        )
    });
    if token.superseded() {
        return None;
    }
    let fixed = key.path.fixed_geometry();
    let mut rendered: Vec<(usize, Vec<Planes>, f64)> = Vec::new();
    let mut failed = Vec::new();
    for (n, (i, b)) in q.bakes.iter().enumerate() {
        if token.superseded() {
            return None;
        }
        let info = &METHODS[*i].info;
        set(
            &format!("{}: every frame", info.name),
            reference + n as f64 * f * METHOD_UNITS,
        );
        let t = Instant::now();
        match guarded(info.id, || {
            cams.iter()
                .map(|c| render::method_perspective(p, b, s, c))
                .collect::<Vec<Planes>>()
        }) {
            Ok(frames) => rendered.push((*i, frames, t.elapsed().as_secs_f64() / f)),
            Err(e) => failed.push(e),
        }
    }
    let done_before = reference + methods_units;
    let calls = std::cell::Cell::new(0usize);
    let curve = temporal::supersampling_curve(p, s, &cams, &refs, SEED, &|m: &str| {
        // The k-th call starts pattern k / |ns| at N = ns[k % |ns|].
        let k = calls.get();
        calls.set(k + 1);
        let (pat, j) = (k / ns.len().max(1), k % ns.len().max(1));
        let before: f64 = ns[..j].iter().map(|&n| n as f64 * f).sum();
        set(m, done_before + pat as f64 * per_pattern + before);
    });
    if token.superseded() {
        return None;
    }
    let mut methods = Vec::new();
    for (i, frames, secs) in &rendered {
        let mf = MethodFrames::Exact(frames);
        let figures = temporal::figures(&refs, &mf, fixed);
        let (flicker, _) = temporal::flicker_map(&refs, &mf);
        methods.push(MethodShimmer {
            index: *i,
            fresh: temporal::temporal_equivalent(&curve, Pattern::Fresh, figures.tde, *secs),
            fixed: temporal::temporal_equivalent(&curve, Pattern::Fixed, figures.tde, *secs),
            figures,
            seconds_per_frame: *secs,
            flicker,
        });
    }
    // The reference's own noise map (the same for every method).
    let noise = rendered
        .first()
        .map(|(_, frames, _)| temporal::flicker_map(&refs, &MethodFrames::Exact(frames)).1)
        .unwrap_or_else(|| vec![0.0; refs.omega.len()]);
    let mut all: Vec<f32> = methods
        .iter()
        .flat_map(|m| {
            m.flicker
                .iter()
                .zip(&refs.omega)
                .filter(|(_, k)| **k)
                .map(|(v, _)| *v)
        })
        .collect();
    all.sort_by(f32::total_cmp);
    let scale = all
        .get((all.len() as f64 * 0.99) as usize)
        .or(all.last())
        .copied()
        .unwrap_or(1.0)
        .max(1e-6);
    set("done", total);
    Some(Gated::Done(Ok(Measured {
        key: key.clone(),
        id: DataId::fresh(),
        reference_rel_std_error: refs.rel_std_error(),
        temporal_noise: refs.temporal_noise(),
        loops: refs.loops,
        omega: refs.omega.clone(),
        curve,
        methods,
        noise,
        scale,
        failed,
        seconds: start.elapsed().as_secs_f64(),
    })))
}

/// The window, its background job and the last measurement.
pub struct ShimmerWindow {
    pub open: bool,
    /// The width the frames are rendered at.
    pub width: usize,
    /// The reference's samples per pixel a frame.
    pub spp: usize,
    /// The method whose flicker map shows (METHODS index).
    pub selected: Option<usize>,
    worker: Option<Worker<ShimmerRequest, Gated<Result<Measured, String>>>>,
    progress: Arc<Progress>,
    /// The key of the running or last submitted measurement, and when it started.
    submitted: Option<(ShimmerKey, Instant)>,
    pub result: Option<Result<Arc<Measured>, String>>,
    /// A measurement past the budget, not started: the dialog asks (its key with it).
    pub asking: Option<(Estimate, ShimmerKey)>,
    /// The last one the user declined (said under the button until the next).
    declined: Option<Estimate>,
    /// The flicker map's and the noise map's textures, of (measurement, method).
    textures: Option<((DataId, usize), [egui::TextureHandle; 2])>,
}

impl Default for ShimmerWindow {
    fn default() -> Self {
        ShimmerWindow {
            open: false,
            width: 128,
            spp: 32,
            selected: None,
            worker: None,
            progress: Arc::new(Progress::default()),
            submitted: None,
            result: None,
            asking: None,
            declined: None,
            textures: None,
        }
    }
}

/// What the window reads of the app.
pub struct ShimmerInputs<'a> {
    pub loaded: Option<&'a Loaded>,
    pub shading: Shading,
    /// The perspective view's camera (its path's frame 0) at the window's size.
    pub camera: Perspective,
    pub path: CameraPath,
    /// The panes' methods (METHODS indices).
    pub methods: Vec<usize>,
    /// Show the times (off for reproducible pictures).
    pub timings: bool,
    /// The app's budget, seconds: a measurement estimated past it asks first.
    pub budget: f64,
}

impl ShimmerWindow {
    /// A measurement is running or waiting.
    pub fn busy(&self) -> bool {
        self.worker.as_ref().is_some_and(|w| w.busy())
    }

    /// Take a measurement that came; a closed window stops the one running (at its
    /// next stage: it takes every core) and measures again when it opens.
    pub fn poll(&mut self) {
        if crate::app::jobs::stop_unwanted(self.open, &mut self.worker, &mut self.submitted) {
            return;
        }
        if !self.open
            && let Some((e, _)) = self.asking.take()
        {
            // Closed while it asked: as Cancel.
            self.declined = Some(e);
        }
        let r = match self.worker.as_mut().and_then(|w| w.poll()) {
            Some(Gated::Over(e)) => {
                let key = self.submitted.as_ref().map(|s| s.0.clone());
                self.asking = key.map(|k| (e, k));
                None
            }
            Some(Gated::Done(r)) => Some(r),
            None => None,
        };
        if let Some(r) = r {
            if let Ok(m) = &r
                && !self
                    .selected
                    .is_some_and(|s| m.methods.iter().any(|x| x.index == s))
            {
                self.selected = m.methods.first().map(|x| x.index);
            }
            self.result = Some(r.map(Arc::new));
        }
    }

    /// The key of what the window would measure now (None: no map, or a method of the
    /// panes not baked yet).
    fn key(&self, inp: &ShimmerInputs) -> Option<ShimmerKey> {
        let l = inp.loaded?;
        if !l.all_made(&inp.methods) {
            return None;
        }
        let methods: Vec<usize> = inp
            .methods
            .iter()
            .copied()
            .filter(|&i| l.baked(i).is_some())
            .collect();
        let data = DataKey {
            map: l.map_id,
            bakes: (0..METHODS.len())
                .map(|i| l.bake_ids[i].filter(|_| methods.contains(&i)))
                .collect(),
        };
        Some(ShimmerKey {
            data,
            shading: inp.shading,
            camera: inp.camera,
            path: inp.path,
            spp: self.spp,
            methods,
        })
    }

    /// Start measuring `key`; past `budget` (estimated) it asks first (None: it starts).
    fn submit(&mut self, ctx: &egui::Context, key: ShimmerKey, l: &Loaded, budget: Option<f64>) {
        let worker = self.worker.get_or_insert_with(|| {
            let c = ctx.clone();
            Worker::new("shimmer", measure, move || c.request_repaint())
        });
        let bakes = key
            .methods
            .iter()
            .filter_map(|&i| Some((i, l.baked(i)?.clone())))
            .collect();
        self.progress.set("starting", 0.0);
        self.submitted = Some((key.clone(), Instant::now()));
        self.declined = None;
        worker.submit(ShimmerRequest {
            key,
            prepared: l.prepared.clone(),
            bakes,
            progress: self.progress.clone(),
            budget,
        });
    }

    /// The window's contents (in the dock, while open).
    pub fn ui(&mut self, ui: &mut egui::Ui, inp: ShimmerInputs) {
        let ctx = ui.ctx().clone();
        let key = self.key(&inp);
        // Measured once when the window opens (and the panes' methods are baked); again
        // only when asked: it takes seconds of every core.
        let budget = Some(inp.budget);
        if let (Some(k), Some(l), None) = (&key, inp.loaded, &self.submitted) {
            self.submit(&ctx, k.clone(), l, budget);
        }
        // Past the budget: Start anyway measures what was asked, Cancel keeps what shows.
        if let Some((e, k)) = self.asking.clone() {
            match budget::dialog(&ctx, "shimmer", &e) {
                Some(Answer::Start) => {
                    self.asking = None;
                    if let Some(l) = inp.loaded {
                        self.submit(&ctx, k, l, None);
                    }
                }
                Some(Answer::Cancel) => {
                    self.asking = None;
                    self.declined = Some(e);
                }
                None => {}
            }
        }
        let again = self.contents(ui, key.as_ref(), inp.timings);
        if again && let (Some(k), Some(l)) = (key, inp.loaded) {
            self.submit(&ctx, k, l, budget);
        }
        if self.busy() {
            // Only the progress bar moves: a slow redraw leaves the cores to the job.
            ctx.request_repaint_after(std::time::Duration::from_millis(500));
        }
    }

    /// The progress bar with the time left (estimated from the work done so far).
    fn progress_bar(&self, ui: &mut egui::Ui) {
        let (text, f) = self.progress.get();
        let left = match &self.submitted {
            Some((_, t)) if f > 0.02 => {
                let el = t.elapsed().as_secs_f64();
                format!(
                    " · about {} left",
                    duration(el / f as f64 * (1.0 - f as f64))
                )
            }
            _ => String::new(),
        };
        ui.spinner();
        ui.add(
            egui::ProgressBar::new(f)
                .desired_width(ui.available_width())
                .text(format!("{text}{left}")),
        );
    }

    /// The window's contents; true when the user asks for a new measurement.
    fn contents(&mut self, ui: &mut egui::Ui, key: Option<&ShimmerKey>, timings: bool) -> bool {
        let mut again = false;
        ui.strong("Temporal-difference error (TDE) vs. samples per pixel");
        ui.weak(
            "TDE is the change of the error from frame to frame, relative to the picture, \
             debiased for the reference's noise; ± is its standard error (how sure the \
             figure is); a method whose line lies below supersampling's curve at N spp \
             shimmers less than N-spp supersampling.",
        );
        ui.horizontal_wrapped(|ui| {
            egui::ComboBox::from_id_salt("shimmer size")
                .selected_text(match key {
                    Some(k) => format!("{}x{} pixels", k.camera.width, k.camera.height),
                    None => format!("{} wide", self.width),
                })
                .show_ui(ui, |ui| {
                    for w in WIDTHS {
                        ui.selectable_value(&mut self.width, w, format!("{w} wide"));
                    }
                })
                .response
                .on_hover_text(
                    "the size every frame is rendered and measured at: the window's own, \
                     small so that the loop is measured in seconds",
                );
            egui::ComboBox::from_id_salt("shimmer spp")
                .selected_text(format!("reference {} spp a frame", self.spp))
                .show_ui(ui, |ui| {
                    for n in SPPS {
                        ui.selectable_value(&mut self.spp, n, format!("{n} spp a frame"));
                    }
                })
                .response
                .on_hover_text(
                    "the reference's samples per pixel in each frame (two independent \
                     halves, so its noise is known and taken out); supersampling's curve \
                     runs N = 1, 2, 4, ... below it",
                );
            again = ui
                .add_enabled(!self.busy() && key.is_some(), egui::Button::new("Measure"))
                .on_hover_text("measure again at the current path, view, shading and size")
                .clicked();
        });
        if self.busy() {
            // On a line of its own: the stage and the time left are whole.
            ui.horizontal(|ui| self.progress_bar(ui));
        }
        if let Some(e) = &self.declined {
            ui.weak(format!("Not measured: {} Measure asks again.", e.line()));
        }
        let Some(result) = &self.result else {
            if self.declined.is_none() {
                ui.label(if key.is_some() || self.busy() {
                    "measuring…"
                } else {
                    "waiting for the map and the panes' methods"
                });
            }
            return again;
        };
        // (An Arc: the window draws it while it changes its own state.)
        let m = match result {
            Ok(m) => m.clone(),
            Err(e) => {
                ui.colored_label(ui.visuals().error_fg_color, e);
                return again;
            }
        };
        if key.is_some_and(|k| *k != m.key) && !self.busy() {
            ui.colored_label(
                ui.visuals().warn_fg_color,
                "The path, view, map, shading, size or panes changed since this \
                 measurement: press Measure for the current one.",
            );
        }
        let (k, c) = (&m.key, &m.key.camera);
        let counted = m.omega.iter().filter(|o| **o).count();
        let time = if timings {
            format!("; measured in {:.1} s on the CPU renderer", m.seconds)
        } else {
            "; measured on the CPU renderer".to_string()
        };
        ui.label(format!(
            "{} path, {} frames{}, speed {}: {}x{} pixels (the window's size), {} counted \
             in every frame; reference {} spp a frame (relative standard error {:.3}, \
             temporal noise {:.3}){time}.",
            k.path.kind.name(),
            k.path.frames,
            if m.loops { " (a loop)" } else { " (open)" },
            k.path.speed,
            c.width,
            c.height,
            counted,
            k.spp,
            m.reference_rel_std_error,
            m.temporal_noise,
        ));
        let left_out = plot(ui, &m);
        if left_out > 0 {
            ui.weak(format!(
                "{left_out} points with a TDE of 0 cannot be drawn on log axes"
            ));
        }
        method_lines(ui, &m, timings);
        self.flicker(ui, &m);
        again
    }

    /// The flicker map of the selected method, beside the reference's own noise.
    fn flicker(&mut self, ui: &mut egui::Ui, m: &Measured) {
        if m.methods.is_empty() {
            return;
        }
        ui.separator();
        ui.horizontal_wrapped(|ui| {
            ui.label("flicker map of");
            for x in &m.methods {
                ui.selectable_value(&mut self.selected, Some(x.index), METHODS[x.index].info.id)
                    .on_hover_text(METHODS[x.index].info.name);
            }
        });
        let Some(x) = m
            .methods
            .iter()
            .find(|x| Some(x.index) == self.selected)
            .or(m.methods.first())
        else {
            return;
        };
        let (w, h) = (m.key.camera.width, m.key.camera.height);
        let want = (m.id, x.index);
        if self.textures.as_ref().is_none_or(|(k, _)| *k != want) {
            let image = |v: &[f32]| {
                let rgb: Vec<u8> = v
                    .iter()
                    .zip(&m.omega)
                    .flat_map(|(&v, &k)| {
                        if k {
                            sequential((v / m.scale).clamp(0.0, 1.0))
                        } else {
                            [40, 40, 40]
                        }
                    })
                    .collect();
                egui::ColorImage::from_rgb([w, h], &rgb)
            };
            let opts = egui::TextureOptions::NEAREST;
            let ctx = ui.ctx();
            self.textures = Some((
                want,
                [
                    ctx.load_texture("shimmer-flicker", image(&x.flicker), opts),
                    ctx.load_texture("shimmer-noise", image(&m.noise), opts),
                ],
            ));
        }
        let Some((_, [flicker, noise])) = &self.textures else {
            return;
        };
        let side = ((ui.available_width() - 16.0) / 2.0).clamp(80.0, 300.0);
        let size = egui::vec2(side, side * h as f32 / w as f32);
        let name = METHODS[x.index].info.name;
        ui.horizontal(|ui| {
            ui.vertical(|ui| {
                ui.add(egui::Image::new(flicker).fit_to_exact_size(size))
                    .on_hover_text(
                        "phi_p: the change of the error from frame to frame at each pixel, \
                         debiased for the reference's noise and clamped at 0 (so biased up \
                         where the reference is noisy: the TDE comes from the sums, never \
                         this map), over the picture's RMS",
                    );
                ui.label(egui::RichText::new(format!("{name}: flicker")).small());
            });
            ui.vertical(|ui| {
                ui.add(egui::Image::new(noise).fit_to_exact_size(size))
                    .on_hover_text(
                        "the reference's own change from frame to frame at each pixel (its \
                         noise), on the same scale: where the flicker map is no brighter, \
                         it is the reference's noise",
                    );
                ui.label(egui::RichText::new("reference noise").small());
            });
        });
        ui.weak(format!(
            "Full colour at {:.3} of the picture's RMS (the 99th percentile of every \
             method's map); grey: pixels not counted (the horizon).",
            m.scale
        ));
    }
}
