//! The Colour window: the seed's limitation slide ("maps are assumed uncorrelated"),
//! made live (MATH.md, "Colour that follows the normals"). For a map with a colour map,
//! at the chosen level: the coupled ground truth, the independent floor (R_k albedo
//! times the exact uncoloured shading), every method that carries colour beside the
//! method it extends (which filters the albedo on its own), and a heatmap of the
//! colour-shading covariance; and a table of their errors at every level. Computed in
//! the background on the CPU renderer.

use crate::app::jobs::compute::Loaded;
use crate::app::jobs::data::{DataId, Progress};
use crate::app::jobs::{Token, Worker, guarded};
use crate::app::widgets::pictures::{Picture, Textures, auto_exposure};
use egui::{ColorImage, RichText};
use ndfscope_core::export::color::error_heatmap;
use ndfscope_core::lobes::Shading;
use ndfscope_core::measure::correlation::{covariance, covariance_grey, independent_floor};
use ndfscope_core::measure::metrics;
use ndfscope_core::methods::{Base, METHODS, MethodEntry, MethodSettings, by_id};
use ndfscope_core::render::{self, Prepared};
use std::sync::Arc;

/// The shipped brick map and its grey base colour (the slide's map).
pub const BRICK_NORMAL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/assets/maps/materialx_brick_normal_2k.jpg"
);
pub const BRICK_COLOR: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/assets/maps/materialx_brick_base_gray_2k.jpg"
);

/// What no method that filters colour on its own can remove; how the colour carriers keep
/// the colour is read from their declarations ([`ColorInfo::carries`]).
fn limitation() -> String {
    let carriers: Vec<String> = METHODS
        .iter()
        .filter_map(|e| {
            e.info
                .color
                .map(|c| format!("{} ({})", c.carries, e.info.id))
        })
        .collect();
    format!(
        "Every method filters the albedo on its own (R_k albedo) and the shading on its own, \
then multiplies them. Where colour follows the relief (a mortar darker or lighter than the \
bricks, on the walls of the joints) the mean of the product is not the product of the means: \
the difference is the footprint's covariance of colour and shading, and no method that \
filters colour separately can remove it, however exact its shading (the independent floor). \
The methods that carry colour with the normals keep it {}.",
        join_or(&carriers)
    )
}

/// "a", "a or b", "a, b or c".
fn join_or(items: &[String]) -> String {
    match items {
        [] => String::new(),
        [one] => one.clone(),
        [rest @ .., last] => format!("{} or {last}", rest.join(", ")),
    }
}

/// What the figures depend on.
#[derive(Clone, Debug, PartialEq)]
pub struct ColourKey {
    pub map: DataId,
    pub shading: Shading,
    pub level: usize,
    pub settings: MethodSettings,
    pub base: Base,
}

pub struct ColourRequest {
    key: ColourKey,
    prepared: Arc<Prepared>,
    progress: Arc<Progress>,
}

/// One row of the table: relative RMSE against the coupled truth per level.
pub struct Row {
    pub label: String,
    pub errors: Vec<f64>,
}
pub struct ColourOutcome {
    pub key: ColourKey,
    pub id: DataId,
    pub pictures: Vec<Picture>,
    pub rows: Vec<Row>,
    pub covariance_max: f32,
    pub seconds: f64,
}

/// The methods of the slide: each carrier after the method it extends.
pub fn slide_methods() -> Vec<&'static MethodEntry> {
    let mut v = Vec::new();
    for m in METHODS.iter().filter(|m| m.info.color.is_some()) {
        if let Some(b) = m.info.color.and_then(|c| by_id(c.base.id)) {
            v.push(b);
        }
        v.push(m);
    }
    v
}

/// The diffuse term alone at the app's light (colour multiplies nothing else), unless
/// `full`: the app's shading as it is.
pub fn slide_shading(s: &Shading, full: bool) -> Shading {
    if full {
        *s
    } else {
        Shading {
            kd: 1.0,
            ks: 0.0,
            ..*s
        }
    }
}

fn run(q: ColourRequest, token: &Token) -> Option<Result<ColourOutcome, String>> {
    let t = web_time::Instant::now();
    let p = &*q.prepared;
    let (s, k) = (&q.key.shading, q.key.level.min(p.level_count() - 1));
    let methods = slide_methods();
    let mut bakes = Vec::new();
    for (i, m) in methods.iter().enumerate() {
        q.progress.set(
            &format!("baking {}", m.id()),
            0.6 * i as f32 / methods.len() as f32,
        );
        let b = guarded(m.id(), || {
            p.bake(m.build_for(&q.key.settings, q.key.base), &|_| {})
        });
        if token.superseded() {
            return None;
        }
        bakes.push(b.map(Arc::new));
    }
    let mut rows: Vec<Row> = std::iter::once("independent floor")
        .chain(methods.iter().map(|m| m.id()))
        .map(|label| Row {
            label: label.to_string(),
            errors: Vec::new(),
        })
        .collect();
    let mut pictures = Vec::new();
    let mut covariance_max = 0.0;
    for level in 0..p.level_count() {
        q.progress.set(
            &format!("level {level}"),
            0.6 + 0.4 * level as f32 / p.level_count() as f32,
        );
        let gt = render::ground_truth_texel_aligned(p, s, level);
        let floor = independent_floor(p, s, level);
        rows[0].errors.push(metrics::compare(&gt, &floor).rel_rmse);
        let exposure = auto_exposure(&gt);
        if level == k {
            pictures.push(Picture::radiance(
                &gt,
                exposure,
                "ground truth",
                "the coupled ground truth \
                R_k[kd albedo d(n, l) + ks s(n, h)]: each texel's colour with its normal",
            ));
            pictures.push(Picture::radiance(
                &floor,
                exposure,
                "independent floor",
                limitation(),
            ));
        }
        for ((m, b), row) in methods.iter().zip(&bakes).zip(&mut rows[1..]) {
            if token.superseded() {
                return None;
            }
            let Ok(b) = b else {
                row.errors.push(f64::NAN);
                continue;
            };
            let img = render::method_texel_aligned(p, b, s, level);
            let e = metrics::compare(&gt, &img).rel_rmse;
            row.errors.push(e);
            if level == k {
                let tip = match m.info.color {
                    Some(_) => format!(
                        "{}: carries colour with the normals ({} floats of colour a texel)",
                        m.info.name,
                        b.method.color_channels()
                    ),
                    None => format!(
                        "{}: the albedo filtered on its own (R_k albedo)",
                        m.info.name
                    ),
                };
                pictures.push(Picture::radiance(
                    &img,
                    exposure,
                    &format!("{} · {e:.4}", m.id()),
                    tip,
                ));
            }
        }
        if level == k {
            let cov = covariance_grey(&covariance(&gt, &floor));
            covariance_max = cov.iter().fold(0.0f32, |m, c| m.max(c.abs()));
            pictures.push(Picture {
                label: "covariance".into(),
                tip: "the coupled truth minus the independent floor, the mean of r, g, b: kd \
                      times the footprint's covariance of colour and diffuse shading, the \
                      error no independent method can remove (red: independence too dark, \
                      blue: too bright)"
                    .into(),
                image: ColorImage::from_rgb(
                    [gt.width, gt.height],
                    &error_heatmap(&cov, covariance_max),
                ),
            });
        }
    }
    if let Err(e) = bakes
        .iter()
        .find_map(|b| b.as_ref().err())
        .map_or(Ok(()), Err)
    {
        return Some(Err(e.clone()));
    }
    q.progress.set("done", 1.0);
    Some(Ok(ColourOutcome {
        key: q.key,
        id: DataId::fresh(),
        pictures,
        rows,
        covariance_max,
        seconds: t.elapsed().as_secs_f64(),
    }))
}

/// The window's state and its background job.
#[derive(Default)]
pub struct ColourState {
    pub open: bool,
    /// The app's shading as it is, instead of the diffuse term alone.
    pub full_shading: bool,
    /// The level shown (None: the panes' level).
    pub level: Option<usize>,
    worker: Option<Worker<ColourRequest, Result<ColourOutcome, String>>>,
    submitted: Option<ColourKey>,
    pub result: Option<Result<ColourOutcome, String>>,
    progress: Arc<Progress>,
    textures: Textures,
}

impl ColourState {
    pub fn busy(&self) -> bool {
        self.worker.as_ref().is_some_and(|w| w.busy())
    }

    /// Take a result that came; a closed window stops the one running (at its next
    /// stage) and measures again when it opens.
    pub fn poll(&mut self) {
        if crate::app::jobs::stop_unwanted(self.open, &mut self.worker, &mut self.submitted) {
            return;
        }
        if let Some(r) = self.worker.as_mut().and_then(|w| w.poll()) {
            self.result = Some(r);
        }
    }

    /// The key for the loaded map at the app's shading and level.
    pub fn key(
        &self,
        l: &Loaded,
        shading: &Shading,
        level: usize,
        settings: &MethodSettings,
    ) -> ColourKey {
        let shading = slide_shading(shading, self.full_shading);
        ColourKey {
            map: l.map_id,
            level: self
                .level
                .unwrap_or(level)
                .min(l.prepared.level_count() - 1),
            base: Base::of(&shading),
            shading,
            settings: settings.clone(),
        }
    }

    /// Ask for `key` while the window is open, on a map with colour.
    pub fn request(&mut self, ctx: &egui::Context, key: ColourKey, l: &Loaded) {
        if !self.open || l.prepared.albedo.is_none() || self.submitted.as_ref() == Some(&key) {
            return;
        }
        let worker = self.worker.get_or_insert_with(|| {
            let c = ctx.clone();
            Worker::new("colour", run, move || c.request_repaint())
        });
        self.progress.set("starting", 0.0);
        self.submitted = Some(key.clone());
        worker.submit(ColourRequest {
            key,
            prepared: l.prepared.clone(),
            progress: self.progress.clone(),
        });
    }

    /// The window's contents (in the dock, while open); returns a map to open (the
    /// brick map with its colour) when asked. `timings`: show how long the figures took
    /// (off in snapshots).
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        loaded: Option<&Loaded>,
        levels: usize,
        timings: bool,
    ) -> Option<ndfscope_core::map::MapSpec> {
        let mut want = None;
        let has_colour = loaded.is_some_and(|l| l.prepared.albedo.is_some());
        if !has_colour {
            // The offer first, where it is seen: the one click this window needs here.
            if ui
                .button("Open the brick map with its grey base colour")
                .clicked()
            {
                let mut spec = ndfscope_core::map::MapSpec::new(BRICK_NORMAL);
                spec.color = Some(BRICK_COLOR.into());
                // A DirectX (-Y) map, as its source says.
                spec.options.directx = true;
                want = Some(spec);
            }
            ui.label(
                "This map has no colour map: open one with its colour (the \
                      Map section's colour map), or the shipped brick map with its \
                      grey base colour, whose mortar is lighter than its bricks.",
            );
        }
        ui.label(RichText::new(limitation()).small());
        if !has_colour {
            return want;
        }
        ui.horizontal(|ui| {
            ui.checkbox(
                &mut self.full_shading,
                "the app's shading (with its specular)",
            )
            .on_hover_text(
                "off: the diffuse term alone, kd 1 and ks 0 at the app's \
                                    light, where colour acts",
            );
            let mut lv = self.level.is_some();
            if ui.checkbox(&mut lv, "own level").changed() {
                self.level = lv.then_some(1);
            }
            if let Some(k) = &mut self.level {
                ui.add(egui::Slider::new(k, 0..=levels.saturating_sub(1)).text("level"));
            }
            if self.busy() {
                ui.spinner();
                let (t, f) = self.progress.get();
                ui.weak(format!("{t} ({:.0}%)", f * 100.0));
            }
        });
        match &self.result {
            None => {
                ui.label("computing…");
            }
            Some(Err(e)) => {
                ui.colored_label(egui::Color32::RED, e);
            }
            Some(Ok(o)) => outcome(ui, &mut self.textures, o, timings),
        }
        want
    }
}

fn outcome(ui: &mut egui::Ui, textures: &mut Textures, o: &ColourOutcome, timings: bool) {
    ui.strong(format!(
        "Level {}: {} (rel. RMSE against the ground truth under each method's name)",
        o.key.level,
        if o.key.shading.ks == 0.0 {
            "the diffuse term alone"
        } else {
            "the app's shading"
        }
    ));
    // One row: the truth, the floor, every method and the covariance.
    textures.row(ui, "colour", o.id, &o.pictures, o.pictures.len(), 1.0);
    ui.weak(format!(
        "covariance: full colour at {:.4}",
        o.covariance_max
    ));
    ui.separator();
    ui.strong("Relative RMSE against the coupled ground truth, per level");
    egui::ScrollArea::horizontal().show(ui, |ui| {
        egui::Grid::new("colour-table")
            .striped(true)
            .show(ui, |ui| {
                ui.label("level");
                for r in &o.rows {
                    ui.label(RichText::new(&r.label).small().strong());
                }
                ui.end_row();
                let n = o.rows.first().map_or(0, |r| r.errors.len());
                for k in 0..n {
                    ui.label(k.to_string());
                    for r in &o.rows {
                        ui.label(
                            RichText::new(format!("{:.4}", r.errors[k]))
                                .small()
                                .monospace(),
                        );
                    }
                    ui.end_row();
                }
            });
    });
    if timings {
        ui.weak(format!("computed in {:.1} s", o.seconds));
    }
}
