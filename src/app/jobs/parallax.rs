//! Parallax in the app (MATH.md, "Parallax and masking towards the viewer"): the
//! Parallax window's state and its background job. For the map shown, at the panes'
//! level and the shading's view v (the texel-aligned view's, tangent frame), the job
//! reads the heights as the Shadows window does ([`Heights::of_map`], once per map),
//! times the window's relief factor ([`Relief`]), marches A by S x S rays a texel and
//! makes the truth with parallax and masking GT*_k with its split
//! ([`texel_aligned`]), then reads each pane's method (its bake, the one the pane
//! draws) under each parallax method of [`PARALLAX_METHODS`] and puts it against
//! GT*_k. The window (windows/parallax.rs) draws the result.
//!
//! The reads are made once per truth ([`ParallaxReads`]: every parallax method's
//! texture points, the footprints' slope moments, horizon-mask's weights) and applied to
//! each pane's bake ([`ParallaxReads::image`]), for every method of the list.
//!
//! Before A is marched the job estimates its cost ([`march_seconds`]) and says it in
//! the progress line; past the app's budget it answers with the estimate instead
//! (widgets/budget.rs), and the window asks.
//!
//! The result depends on the map, the level, the whole shading (view, light, exponent,
//! lobe), the relief factor, S and the panes' methods with their bakes
//! ([`ParallaxKey`]), never on the window's size.

use crate::app::jobs::compute::Loaded;
use crate::app::jobs::data::{DataId, Progress};
use crate::app::jobs::{Token, Worker, guarded};
use crate::app::widgets::budget::{self, Answer, Estimate, Gated};
use ndfscope_core::lobes::Shading;
use ndfscope_core::map::MapSpec;
use ndfscope_core::measure::parallax::{
    Relief, SeenArea, TexelAligned, march_seconds, straight_down, texel_aligned,
};
use ndfscope_core::measure::parallax_methods::ParallaxReads;
use ndfscope_core::methods::Baked;
use ndfscope_core::parallax::methods::{PARALLAX_METHODS, ParallaxMethod};
use ndfscope_core::parallax::offset::ParallaxSettings;
use ndfscope_core::parallax::{DEFAULT_RAYS_PER_SIDE, MarchSettings, SplitFigures};
use ndfscope_core::planes::Planes;
use ndfscope_core::render::Prepared;
use ndfscope_core::shadows::Heights;
use std::sync::Arc;
use web_time::Instant;

/// What the truth depends on: the map, the shading (its view and light), the level,
/// the relief factor and the rays per side of a texel.
#[derive(Clone, Debug, PartialEq)]
pub struct TruthKey {
    pub map: DataId,
    pub shading: Shading,
    pub level: usize,
    pub relief: f32,
    pub rays: usize,
}

/// What one result depends on: the truth's inputs and the panes' methods (METHODS
/// index, the identity of its bake), in pane order.
#[derive(Clone, Debug, PartialEq)]
pub struct ParallaxKey {
    pub truth: TruthKey,
    pub methods: Vec<(usize, DataId)>,
}

pub struct ParallaxRequest {
    key: ParallaxKey,
    spec: MapSpec,
    prepared: Arc<Prepared>,
    /// The bakes of `key.methods`, in its order.
    bakes: Vec<Arc<Baked>>,
    progress: Arc<Progress>,
    /// Past this many seconds (estimated) the march does not start but says so (None:
    /// the user said start anyway).
    budget: Option<f64>,
}

/// One parallax method: its coordinate error.
#[derive(Clone, Debug)]
pub struct Column {
    pub method: &'static ParallaxMethod,
    /// RMS over the level's texels of |uv' - (y + o_T)|, level-0 texels.
    pub coordinate_error: f64,
}

/// One pane's method under every parallax method.
#[derive(Clone, Debug)]
pub struct Row {
    /// Its METHODS index.
    pub method: usize,
    /// rel_rmse(m + p vs GT*_k), per column.
    pub rel_rmse: Vec<f64>,
    /// rel_rmse(m vs GT_k): today's figure (the method at the base point, against
    /// today's truth).
    pub vs_gt: f64,
    /// Its level-k image per column.
    pub images: Vec<Arc<Planes>>,
}

/// One measurement.
pub struct ParallaxOutcome {
    pub key: ParallaxKey,
    /// Fresh for every result (the pictures' textures are keyed by it).
    pub id: DataId,
    /// Where the heights came from, in a sentence.
    pub heights: String,
    /// H_lo, H_hi of the relief (level-0 texels, the mean removed, times the factor).
    pub lo: f32,
    pub hi: f32,
    /// The view looks straight down: GT* = GT.
    pub straight_down: bool,
    /// The split's figures (the floor, where, which) at the level.
    pub figures: SplitFigures,
    pub seen: SeenArea,
    /// Every parallax method, in PARALLAX_METHODS' order (`none` first).
    pub columns: Vec<Column>,
    pub rows: Vec<Row>,
    /// GT_k (today's truth) and GT*_k.
    pub gt: Arc<Planes>,
    pub truth: Arc<Planes>,
    /// The march's estimate, and what building A and the whole truth took, seconds.
    pub estimate: f64,
    pub landing_seconds: f64,
    pub truth_seconds: f64,
}

/// The truth of one [`TruthKey`], with the texture points of every parallax method.
struct TruthMade {
    key: TruthKey,
    t: Arc<TexelAligned>,
    /// Every parallax method's reads (its points in PARALLAX_METHODS' order).
    reads: Arc<ParallaxReads>,
    lo: f32,
    hi: f32,
    estimate: f64,
    seconds: f64,
}

/// The job's state: the last map's heights and the last truth.
#[derive(Default)]
struct JobCache {
    heights: Option<(DataId, Arc<Heights>)>,
    truth: Option<TruthMade>,
}

/// The estimate's words: the rays marched.
fn what(p: &Prepared, rays: usize) -> String {
    format!(
        "marching the parallax's rays ({rays} x {rays} a texel of {}x{})",
        p.map.width, p.map.height
    )
}

fn run(
    q: ParallaxRequest,
    cache: &mut JobCache,
    token: &Token,
) -> Option<Gated<Result<ParallaxOutcome, String>>> {
    let p = &*q.prepared;
    let tk = &q.key.truth;
    let done = |r: Result<ParallaxOutcome, String>| Some(Gated::Done(r));
    if cache.heights.as_ref().map(|h| h.0) != Some(tk.map) {
        cache.truth = None;
        q.progress.set("reading the heights", 0.0);
        let h = match guarded("heights", || {
            Heights::of_map(&q.spec.spec, &q.spec.options, &p.map)
        }) {
            Ok(Ok(h)) => h,
            Ok(Err(e)) => return done(Err(e.to_string())),
            Err(e) => return done(Err(e)),
        };
        cache.heights = Some((tk.map, Arc::new(h)));
    }
    let heights = cache.heights.as_ref().expect("read above").1.clone();
    if token.superseded() {
        return None;
    }
    let v = tk.shading.v();
    if v.z.is_nan() || v.z <= 0.0 {
        return done(Err(
            "the view is not above the surface: parallax needs v.z > 0".into(),
        ));
    }
    if cache.truth.as_ref().map(|t| &t.key) != Some(tk) {
        let relief = Relief::new((*heights).clone(), tk.relief);
        let down = straight_down(v);
        let estimate = if down {
            0.0
        } else {
            march_seconds(&relief.field, v, tk.rays, &MarchSettings::default())
        };
        if let Some(e) = budget::over_budget(q.budget, || (what(p, tk.rays), estimate)) {
            return Some(Gated::Over(e));
        }
        if token.superseded() {
            return None;
        }
        q.progress.set(
            &format!(
                "{} (estimated {})",
                what(p, tk.rays),
                ndfscope_core::measure::budget::duration(estimate)
            ),
            0.1,
        );
        let started = Instant::now();
        let k = tk.level;
        let made = guarded("the truth with parallax", || {
            let t = texel_aligned(p, &tk.shading, &relief.field, k, tk.rays);
            let reads = ParallaxReads::new(
                p,
                &relief,
                &tk.shading,
                k,
                &t.split.offsets,
                &ParallaxSettings::default(),
            );
            (t, reads)
        });
        let (t, reads) = match made {
            Ok(m) => m,
            Err(e) => return done(Err(e)),
        };
        cache.truth = Some(TruthMade {
            key: tk.clone(),
            t: Arc::new(t),
            reads: Arc::new(reads),
            lo: relief.field.lo,
            hi: relief.field.hi,
            estimate,
            seconds: started.elapsed().as_secs_f64(),
        });
    }
    if token.superseded() {
        return None;
    }
    let tm = cache.truth.as_ref().expect("made above");
    let t = &tm.t;
    let mut rows = Vec::new();
    for (n, ((i, _), b)) in q.key.methods.iter().zip(&q.bakes).enumerate() {
        q.progress.set(
            &format!(
                "{} under every parallax method",
                ndfscope_core::methods::METHODS[*i].id()
            ),
            0.8 + 0.2 * n as f32 / q.bakes.len().max(1) as f32,
        );
        let made = guarded("a method under parallax", || {
            tm.reads.images(PARALLAX_METHODS, p, b, &tk.shading)
        });
        let images = match made {
            Ok(v) => v,
            Err(e) => return done(Err(e)),
        };
        if token.superseded() {
            return None;
        }
        let vs_gt = t.method(&images[0]).rel_rmse_vs_gt;
        rows.push(Row {
            method: *i,
            rel_rmse: images.iter().map(|m| t.method(m).rel_rmse).collect(),
            vs_gt,
            images: images.into_iter().map(Arc::new).collect(),
        });
    }
    q.progress.set("done", 1.0);
    done(Ok(ParallaxOutcome {
        key: q.key.clone(),
        id: DataId::fresh(),
        heights: heights
            .describe_with(|f| crate::app::settings::shown_path(&f.display().to_string())),
        lo: tm.lo,
        hi: tm.hi,
        straight_down: straight_down(v),
        figures: t.figures,
        seen: t.seen,
        columns: PARALLAX_METHODS
            .iter()
            .map(|m| Column {
                method: m,
                coordinate_error: tm.reads.points_of(m).coordinate_error,
            })
            .collect(),
        rows,
        gt: Arc::new(t.gt.clone()),
        truth: Arc::new(t.truth().clone()),
        estimate: tm.estimate,
        landing_seconds: t.landing_seconds,
        truth_seconds: tm.seconds,
    }))
}

/// The relief factor the window starts at: the heights as read.
pub const DEFAULT_RELIEF: f32 = 1.0;

/// The Parallax window's state and job.
pub struct ParallaxState {
    pub open: bool,
    /// The factor the heights are multiplied by (0: the base plane, today's figures).
    pub relief: f32,
    /// S, the rays per side of a level-0 texel.
    pub rays: usize,
    worker: Option<Worker<ParallaxRequest, Gated<Result<ParallaxOutcome, String>>>>,
    progress: Arc<Progress>,
    submitted: Option<ParallaxKey>,
    /// The last result, or why there is none.
    pub result: Option<Result<ParallaxOutcome, String>>,
    /// A request past the budget, not started: the dialog asks (its key with it).
    pub asking: Option<(Estimate, ParallaxKey)>,
    /// The user said Start anyway to this one.
    forced: Option<ParallaxKey>,
    /// The last request the user declined (said in the window until the next).
    pub declined: Option<Estimate>,
    /// The pictures' choice: the method (METHODS index) and the parallax method (index
    /// into the result's columns, `none` excluded) shown beside GT*_k.
    pub picked: Option<usize>,
    pub chosen: usize,
    /// The pictures of (result, method, column), and their textures.
    pub pictures: Option<(
        (DataId, usize, usize),
        DataId,
        Vec<crate::app::widgets::pictures::Picture>,
    )>,
    pub textures: crate::app::widgets::pictures::Textures,
}

impl Default for ParallaxState {
    fn default() -> Self {
        ParallaxState {
            open: false,
            relief: DEFAULT_RELIEF,
            rays: DEFAULT_RAYS_PER_SIDE,
            worker: None,
            progress: Arc::new(Progress::default()),
            submitted: None,
            result: None,
            asking: None,
            forced: None,
            declined: None,
            picked: None,
            chosen: 1,
            pictures: None,
            textures: Default::default(),
        }
    }
}

impl ParallaxState {
    pub fn busy(&self) -> bool {
        self.worker.as_ref().is_some_and(|w| w.busy())
    }

    pub fn progress(&self) -> (String, f32) {
        self.progress.get()
    }

    /// What the figures of loaded map `l` at `shading` and `level` depend on, the panes'
    /// methods `panes` (METHODS indices) with a bake.
    pub fn key(&self, l: &Loaded, shading: &Shading, level: usize, panes: &[usize]) -> ParallaxKey {
        ParallaxKey {
            truth: TruthKey {
                map: l.map_id,
                shading: *shading,
                level: level.min(l.prepared.level_count() - 1),
                relief: self.relief,
                rays: self.rays,
            },
            methods: panes
                .iter()
                .filter_map(|&i| Some((i, l.bake_ids.get(i).copied().flatten()?)))
                .collect(),
        }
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
            Some(Gated::Over(e)) => self.asking = self.submitted.clone().map(|k| (e, k)),
            Some(Gated::Done(r)) => self.result = Some(r),
            None => {}
        }
    }

    /// The dialog's answer: Start anyway runs the request asked about; Cancel starts
    /// nothing (the figures shown stay).
    pub fn answer(&mut self, a: Answer) {
        let Some((e, key)) = self.asking.take() else {
            return;
        };
        match a {
            Answer::Start => {
                self.forced = Some(key);
                self.submitted = None;
                self.declined = None;
            }
            // The request asked about stays the one submitted: not asked again until
            // what it depends on changes.
            Answer::Cancel => self.declined = Some(e),
        }
    }

    /// Ask for the figures of `l` at `shading` and `level` with the panes' methods
    /// `panes` while the window is open; past `budget` seconds (estimated) the window
    /// asks first.
    pub fn request(
        &mut self,
        ctx: &egui::Context,
        l: &Loaded,
        shading: &Shading,
        level: usize,
        panes: &[usize],
        budget: f64,
    ) {
        let key = self.key(l, shading, level, panes);
        if !self.open || self.asking.is_some() || self.submitted.as_ref() == Some(&key) {
            return;
        }
        let budget = match self.forced.take() {
            Some(f) if f == key => None,
            _ => Some(budget),
        };
        let bakes = key
            .methods
            .iter()
            .filter_map(|(i, _)| l.baked(*i).cloned())
            .collect::<Vec<_>>();
        if bakes.len() != key.methods.len() {
            return;
        }
        let worker = self.worker.get_or_insert_with(|| {
            let c = ctx.clone();
            let mut cache = JobCache::default();
            Worker::new(
                "parallax",
                move |q, t| run(q, &mut cache, t),
                move || c.request_repaint(),
            )
        });
        self.progress.set("starting", 0.0);
        self.submitted = Some(key.clone());
        self.declined = None;
        worker.submit(ParallaxRequest {
            key,
            spec: l.spec.clone(),
            prepared: l.prepared.clone(),
            bakes,
            progress: self.progress.clone(),
            budget,
        });
    }
}
