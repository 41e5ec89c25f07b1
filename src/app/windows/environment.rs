//! The Environment window: light from an environment instead of one direction (MATH.md,
//! "Light from an environment"). Open an environment (the builtin sky, the shipped park,
//! or an equirectangular OpenEXR / Radiance .hdr file), turn it, pick the resolution the
//! truth integrates at; the window shows it as a strip, the quadrature ground truth at
//! the panes' level, every method's environment path beside it and a table of their
//! errors. Computed in the background on the CPU renderer; a file that cannot be read
//! is named with the reason, and the last environment stays. Before the truth starts,
//! the job estimates its time from probes under two small versions of the environment
//! (widgets/budget.rs): past the app's budget the window asks first, and Cancel puts the
//! environment shown back.

use crate::app::jobs::compute::Loaded;
use crate::app::jobs::data::{DataId, Progress};
use crate::app::jobs::{Token, Worker, guarded};
use crate::app::widgets::budget::{self, Answer, Estimate, Gated};
use crate::app::widgets::pictures::{Picture, Textures, auto_exposure};
use egui::RichText;
use ndfscope_core::lighting::{Environment, Lighting};
use ndfscope_core::lobes::Shading;
use ndfscope_core::measure::budget::{
    EnvProbes, env_probes, prefilter_seconds, seconds_per_env_texel,
};
use ndfscope_core::measure::metrics;
use ndfscope_core::methods::{Base, EnvRead, METHODS, MethodSettings};
use ndfscope_core::render::Prepared;
use ndfscope_core::render::{ground_truth_env_texel_aligned, method_env_texel_aligned};
use std::sync::Arc;

/// The shipped environment (Poly Haven's Rooitou Park, CC0; assets/env/SOURCES.md).
#[cfg(not(target_arch = "wasm32"))]
pub const PARK: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/env/rooitou_park.exr");
/// The web build holds the same file in memory (src/app/platform/web.rs).
#[cfg(target_arch = "wasm32")]
pub const PARK: &str = "assets/env/rooitou_park.exr";

/// The resolutions offered for the truth's quadrature (the larger ones take minutes to
/// hours: the window asks before they start).
const SIZES: [(usize, usize); 8] = [
    (32, 16),
    (64, 32),
    (128, 64),
    (256, 128),
    (512, 256),
    (1024, 512),
    (2048, 1024),
    (4096, 2048),
];

/// What the window teaches; which method reads the light which way is read from each
/// method's declaration ([`EnvRead`]).
fn teaching() -> String {
    let ids = |e: EnvRead| e.ids().join(", ");
    format!(
        "The light is the environment above the surface's horizon, not one direction. The \
ground truth sums each texel's exact shading over every texel of the environment (its cost \
is map texels times environment texels: the reason engines prefilter). The methods read it \
their own way, in one lookup or a few: a method whose lobe is one or more Blinn-Phong or \
GGX lobes ({}) moves each lobe to the reflection direction and reads the environment \
prefiltered at its concentration: right for round lobes seen from above, wrong for a lobe \
stretched at grazing views (the warp is exact only for a delta) and for lobes near the \
horizon, where the clip cuts them. {} multiply their coefficients with the environment's \
(Han et al. 2007): exact for what they store, limited by the order as under one light. {} \
have no one-lookup form: their own lobe is summed over the environment. The diffuse term of \
every method is its own D_A summed over the environment ({}: one SH product).",
        ids(EnvRead::Lobes),
        ids(EnvRead::ShProduct),
        ids(EnvRead::Quadrature),
        ids(EnvRead::ShProduct),
    )
}

/// What the figures depend on.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvKey {
    pub map: DataId,
    pub shading: Shading,
    pub level: usize,
    pub settings: MethodSettings,
    pub env: EnvChoice,
}

/// Which environment, turned how, at which resolution.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvChoice {
    /// A file path or `builtin:sky`.
    pub spec: String,
    pub rotate: f32,
    pub size: (usize, usize),
}

impl Default for EnvChoice {
    fn default() -> Self {
        EnvChoice {
            spec: "builtin:sky".into(),
            rotate: 0.0,
            size: (64, 32),
        }
    }
}

pub struct EnvRequest {
    key: EnvKey,
    prepared: Arc<Prepared>,
    progress: Arc<Progress>,
    /// Past this many seconds (estimated) the job does not start but says so (None: the
    /// user said start anyway).
    budget: Option<f64>,
}

pub struct EnvOutcome {
    pub key: EnvKey,
    pub id: DataId,
    /// Where the light came from, in words.
    pub source: String,
    /// The environment as it lights the surface (turned and resampled).
    pub strip: Picture,
    /// The truth, then every method (METHODS order).
    pub pictures: Vec<Picture>,
    /// Per method (METHODS order): relative RMSE against the truth.
    pub errors: Vec<(&'static str, f64)>,
    pub truth_seconds: f64,
}

/// The job's state: the last environment made ready, the last one read, and the probes
/// of its cost.
#[derive(Default)]
struct JobCache {
    lit: Option<(EnvChoice, Arc<Lighting>, Picture)>,
    /// The environment read and turned, before it is resampled, of (spec, turn).
    read: Option<((String, f32), Environment)>,
    /// Small versions of it prefiltered, of its spec (turned, it costs the same).
    probes: Option<(String, EnvProbes)>,
}

impl JobCache {
    /// The environment of `c` read and turned (once per file and turn).
    fn read(&mut self, c: &EnvChoice) -> Result<&Environment, String> {
        let want = (c.spec.clone(), c.rotate);
        if self.read.as_ref().map(|s| &s.0) != Some(&want) {
            let made = guarded("environment", || {
                Ok::<_, ndfscope_core::Error>(
                    Environment::from_spec(&c.spec)?.rotated(c.rotate as f64),
                )
            });
            self.read = Some((want, made?.map_err(|e| e.to_string())?));
        }
        Ok(&self.read.as_ref().expect("read above").1)
    }

    /// The probes of `c`'s cost (once per file).
    fn probes(&mut self, c: &EnvChoice) -> Result<&EnvProbes, String> {
        if self.probes.as_ref().map(|p| &p.0) != Some(&c.spec) {
            let env = self.read(c)?;
            let made = guarded("environment", || env_probes(env))?.map_err(|e| e.to_string())?;
            self.probes = Some((c.spec.clone(), made));
        }
        Ok(&self.probes.as_ref().expect("made above").1)
    }
}

/// What the job would cost: the prefilter of the environment unless it is made, and the
/// truth, which sums every environment texel for every level-0 texel (as does each
/// method that reads the environment by quadrature, at its level).
fn estimate(p: &Prepared, key: &EnvKey, probes: &EnvProbes, made: bool) -> (String, f64) {
    let (ew, eh) = key.env.size;
    let per_texel = seconds_per_env_texel(&key.shading, &probes.lit, (ew, eh));
    let prefilter = if made {
        0.0
    } else {
        prefilter_seconds(probes, (ew, eh))
    };
    let (w, h) = p.level_size(key.level.min(p.level_count() - 1));
    let quadrature = METHODS
        .iter()
        .filter(|m| m.info.env == EnvRead::Quadrature)
        .count();
    let texels = p.map.width * p.map.height + quadrature * w * h;
    (
        format!(
            "the truth and the methods under a {ew}x{eh} environment ({}x{} texels)",
            p.map.width, p.map.height
        ),
        prefilter + per_texel * texels as f64,
    )
}

fn run(
    q: EnvRequest,
    cache: &mut JobCache,
    token: &Token,
) -> Option<Gated<Result<EnvOutcome, String>>> {
    let p = &*q.prepared;
    let key = &q.key;
    if q.budget.is_some() {
        q.progress.set("reading the environment", 0.0);
        let made = cache.lit.as_ref().is_some_and(|c| c.0 == key.env);
        let probes = match cache.probes(&key.env) {
            Ok(s) => s,
            Err(e) => return Some(Gated::Done(Err(e))),
        };
        q.progress.set("estimating the cost", 0.02);
        if let Some(e) = budget::over_budget(q.budget, || estimate(p, key, probes, made)) {
            return Some(Gated::Over(e));
        }
    }
    Some(Gated::Done(measure(&q, cache, token)?))
}

fn measure(
    q: &EnvRequest,
    cache: &mut JobCache,
    token: &Token,
) -> Option<Result<EnvOutcome, String>> {
    let p = &*q.prepared;
    let key = &q.key;
    if cache.lit.as_ref().map(|c| &c.0) != Some(&key.env) {
        let made = match cache.read(&key.env) {
            Ok(env) => guarded("environment", || {
                env.resized(key.env.size.0, key.env.size.1)
            }),
            Err(e) => return Some(Err(e)),
        };
        let env = match made {
            Ok(Ok(e)) => e,
            Ok(Err(e)) => return Some(Err(e.to_string())),
            Err(e) => return Some(Err(e)),
        };
        let planes = env.to_planes();
        let strip = Picture::radiance(
            &planes,
            auto_exposure(&planes),
            &env.source,
            "the environment as it lights the surface: row 0 the zenith, the middle row \
             the horizon (the lower half is below the surface and clipped)",
        );
        q.progress.set("prefiltering the environment", 0.05);
        let lit = match guarded("prefilter", || Lighting::new(&env, &|_| {})) {
            Ok(l) => Arc::new(l),
            Err(e) => return Some(Err(e)),
        };
        cache.lit = Some((key.env.clone(), lit, strip));
    }
    let (_, lit, strip) = cache.lit.as_ref().expect("made above");
    let k = key.level.min(p.level_count() - 1);
    q.progress.set("the quadrature ground truth", 0.1);
    let t = web_time::Instant::now();
    let gt = match guarded("truth", || {
        ground_truth_env_texel_aligned(p, &key.shading, lit, k, &|_| {})
    }) {
        Ok(g) => g,
        Err(e) => return Some(Err(e)),
    };
    let truth_seconds = t.elapsed().as_secs_f64();
    let exposure = auto_exposure(&gt);
    let mut pictures = vec![Picture::radiance(
        &gt,
        exposure,
        "ground truth",
        "the quadrature over the environment's texels of each texel's exact shading, R_k",
    )];
    let mut errors = Vec::new();
    for (i, m) in METHODS.iter().enumerate() {
        if token.superseded() {
            return None;
        }
        q.progress.set(
            &format!("{} under the environment", m.id()),
            0.2 + 0.8 * i as f32 / METHODS.len() as f32,
        );
        let made = guarded(m.id(), || {
            let b = p.bake_levels(
                m.build_for(&key.settings, Base::of(&key.shading)),
                k..=k,
                &|_| {},
            );
            method_env_texel_aligned(p, &b, &key.shading, lit, k)
        });
        match made {
            Ok(img) => {
                let e = metrics::compare(&gt, &img).rel_rmse;
                pictures.push(Picture::radiance(
                    &img,
                    exposure,
                    &format!("{} · {e:.3}", m.id()),
                    m.info.name,
                ));
                errors.push((m.id(), e));
            }
            Err(e) => return Some(Err(e)),
        }
    }
    q.progress.set("done", 1.0);
    Some(Ok(EnvOutcome {
        key: q.key.clone(),
        id: DataId::fresh(),
        source: lit.source.clone(),
        strip: strip.clone(),
        pictures,
        errors,
        truth_seconds,
    }))
}

/// The window's state and its background job.
#[derive(Default)]
pub struct EnvState {
    pub open: bool,
    pub choice: EnvChoice,
    /// The path typed in the window.
    typed: String,
    worker: Option<Worker<EnvRequest, Gated<Result<EnvOutcome, String>>>>,
    submitted: Option<EnvKey>,
    /// A request past the budget, not started: the dialog asks (its key with it).
    pub asking: Option<(Estimate, EnvKey)>,
    /// The user said Start anyway to this one.
    forced: Option<EnvKey>,
    /// The user said Cancel: the next request is taken as done without running (the
    /// environment shown stays, and the dialog does not come back at once).
    hold: bool,
    /// The last request the user declined (said in the window until the next).
    declined: Option<Estimate>,
    /// The last environment that could be made, and the last error (a file that could
    /// not be read: the last good one stays).
    pub result: Option<EnvOutcome>,
    pub error: Option<String>,
    progress: Arc<Progress>,
    textures: Textures,
    strip: Textures,
}

impl EnvState {
    pub fn busy(&self) -> bool {
        self.worker.as_ref().is_some_and(|w| w.busy())
    }

    /// Take a measurement that came; a closed window stops the one running (at its next
    /// stage) and measures again when it opens.
    pub fn poll(&mut self) {
        if crate::app::jobs::stop_unwanted(self.open, &mut self.worker, &mut self.submitted) {
            return;
        }
        if !self.open && self.asking.is_some() {
            // Closed while it asked: as Cancel.
            self.answer(Answer::Cancel);
        }
        match self.worker.as_mut().and_then(|w| w.poll()) {
            Some(Gated::Over(e)) => {
                self.asking = self.submitted.clone().map(|k| (e, k));
            }
            Some(Gated::Done(Ok(o))) => {
                self.result = Some(o);
                self.error = None;
            }
            Some(Gated::Done(Err(e))) => {
                // Back to the environment shown, so that the same bad file is not read
                // again and again.
                self.error = Some(e);
                if let Some(o) = &self.result {
                    self.choice = o.key.env.clone();
                    self.submitted = Some(o.key.clone());
                }
            }
            None => {}
        }
    }

    /// The dialog's answer: Start anyway runs the request asked about; Cancel puts the
    /// environment shown back in the controls and starts nothing.
    fn answer(&mut self, a: Answer) {
        let Some((e, key)) = self.asking.take() else {
            return;
        };
        self.declined = (a == Answer::Cancel).then_some(e);
        match a {
            Answer::Start => {
                self.forced = Some(key);
                self.submitted = None;
            }
            Answer::Cancel => {
                if let Some(o) = &self.result {
                    self.choice = o.key.env.clone();
                }
                self.hold = true;
            }
        }
    }

    /// Ask for the figures of the loaded map at the app's shading and level while the
    /// window is open; past `budget` seconds (estimated) the window asks first.
    pub fn request(
        &mut self,
        ctx: &egui::Context,
        l: &Loaded,
        shading: &Shading,
        level: usize,
        settings: &MethodSettings,
        budget: f64,
    ) {
        let key = EnvKey {
            map: l.map_id,
            shading: *shading,
            level: level.min(l.prepared.level_count() - 1),
            settings: settings.clone(),
            env: self.choice.clone(),
        };
        if !self.open || self.asking.is_some() || self.submitted.as_ref() == Some(&key) {
            return;
        }
        if std::mem::take(&mut self.hold) {
            self.submitted = Some(key);
            return;
        }
        let budget = match self.forced.take() {
            Some(f) if f == key => None,
            _ => Some(budget),
        };
        let worker = self.worker.get_or_insert_with(|| {
            let c = ctx.clone();
            let mut cache = JobCache::default();
            Worker::new(
                "environment",
                move |q, t| run(q, &mut cache, t),
                move || c.request_repaint(),
            )
        });
        self.progress.set("starting", 0.0);
        self.submitted = Some(key.clone());
        self.declined = None;
        worker.submit(EnvRequest {
            key,
            prepared: l.prepared.clone(),
            progress: self.progress.clone(),
            budget,
        });
    }

    /// The window's contents (in the dock, while open). `timings`: show how long the
    /// truth took (off in snapshots).
    pub fn ui(&mut self, ui: &mut egui::Ui, timings: bool) {
        if let Some((e, _)) = &self.asking
            && let Some(a) = budget::dialog(ui.ctx(), "environment", e)
        {
            self.answer(a);
        }
        self.contents(ui, timings);
    }

    fn contents(&mut self, ui: &mut egui::Ui, timings: bool) {
        ui.label(RichText::new(teaching()).small());
        ui.horizontal(|ui| {
            if ui.button("builtin sky").clicked() {
                self.choice.spec = "builtin:sky".into();
            }
            if ui.button("park (assets/env)").clicked() {
                self.choice.spec = PARK.into();
            }
            // The web build: the browser's picker, its file back in a later frame.
            #[cfg(target_arch = "wasm32")]
            {
                use crate::app::platform::web::{Pick, pick, take_opened};
                if ui.button("Open…").clicked() {
                    pick(Pick::Environment);
                }
                if let Some(p) = take_opened(Pick::Environment).pop() {
                    self.choice.spec = p.display().to_string();
                }
            }
            #[cfg(not(target_arch = "wasm32"))]
            if ui.button("Open…").clicked()
                && let Some(p) = crate::app::platform::dialog::pick_for(
                    crate::app::platform::dialog::Pick::Environment,
                )
            {
                self.choice.spec = p.display().to_string();
            }
            let edit = ui.add(
                egui::TextEdit::singleline(&mut self.typed)
                    .hint_text("or a path, Enter")
                    .desired_width(200.0),
            );
            if edit.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter)) {
                self.choice.spec = self.typed.trim().to_string();
            }
        });
        ui.horizontal(|ui| {
            ui.add(egui::Slider::new(&mut self.choice.rotate, -180.0..=180.0).text("turned (°)"));
            egui::ComboBox::from_label("resolution of the truth")
                .selected_text(format!("{}x{}", self.choice.size.0, self.choice.size.1))
                .show_ui(ui, |ui| {
                    for s in SIZES {
                        ui.selectable_value(&mut self.choice.size, s, format!("{}x{}", s.0, s.1));
                    }
                });
            if self.busy() {
                ui.spinner();
                let (t, f) = self.progress.get();
                ui.weak(format!("{t} ({:.0}%)", f * 100.0));
            }
        });
        if let Some(e) = &self.error {
            ui.colored_label(egui::Color32::RED, e);
        }
        if let Some(e) = &self.declined {
            ui.weak(format!("Not computed: {}", e.line()));
        }
        let Some(o) = &self.result else {
            if self.declined.is_none() {
                ui.label("computing…");
            }
            return;
        };
        ui.label(format!("{}; level {}", o.source, o.key.level));
        self.strip.row(
            ui,
            "environment-strip",
            o.id,
            std::slice::from_ref(&o.strip),
            1,
            2.0,
        );
        ui.strong("The ground truth and every method under it (rel. RMSE against the truth)");
        self.textures
            .row(ui, "environment", o.id, &o.pictures, 6, 1.0);
        ui.collapsing("The methods from the closest to the truth", |ui| {
            let mut by = o.errors.clone();
            by.sort_by(|a, b| a.1.total_cmp(&b.1));
            egui::Grid::new("environment-errors")
                .striped(true)
                .show(ui, |ui| {
                    for (id, e) in by {
                        ui.label(id);
                        ui.label(RichText::new(format!("{e:.4}")).monospace());
                        ui.end_row();
                    }
                });
        });
        if timings {
            ui.weak(format!("the truth took {:.2} s", o.truth_seconds));
        }
    }
}
