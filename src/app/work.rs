//! The app's background work and what it produced: the loaded map and its bakes, the
//! CPU renders of the panes, the error curves and the inspection of one texel. Each kind
//! of job has its worker thread (jobs.rs); a job is submitted again only when what it
//! depends on changes, which typed keys tell (the identities of the map and its bakes and
//! the settings the result reads), and the panels notice new results by generation.

use crate::app::jobs::Worker;
use crate::app::jobs::compute::{
    self, BakeDone, BakeRequest, DataKey, ErrorCurves, InspectRequest, Inspected, LoadRequest,
    Loaded, LoadedMap, PlotRequest, RenderCache, RenderRequest, Rendered, ViewKey,
};
use crate::app::jobs::converge::{self, ConvergeRequest, Look, RefKey, Shown};
use crate::app::jobs::data::{DataId, Progress, Source};
use crate::app::settings::Settings;
use ndfscope_core::lobes::Shading;
use ndfscope_core::map::MapSpec;
use ndfscope_core::methods::MethodSettings;
use ndfscope_core::methods::{BakeKey, Base, METHODS};
use ndfscope_core::render::Prepared;
use std::sync::Arc;
use web_time::Instant;

/// What the pane renders depend on.
#[derive(Clone, Debug, PartialEq)]
struct RenderKey {
    data: DataKey,
    panes: Vec<Source>,
    shading: Shading,
    view: ViewKey,
    spp: u32,
    exposure: f32,
    heat_scale: f32,
    flip: bool,
    base: bool,
    /// The shadows the panes show (their figures' identity).
    shadows: Option<DataId>,
    /// The camera path plays: the reference pane's spp and seed of the frame.
    play: Option<(u32, u64)>,
    /// On a shape: each method's geometric AA rule.
    gsaa: Vec<Option<&'static str>>,
}

/// What a request to the converging job was made for (not sent again while it runs or
/// once it is done).
#[derive(Clone, Debug, PartialEq)]
struct ConvergeKey {
    key: RefKey,
    /// Batches of the reference it starts from.
    batches: u32,
    base_generation: Option<u64>,
    look: Look,
}

/// What the error curves depend on.
#[derive(Clone, Debug, PartialEq)]
struct PlotKey {
    data: DataKey,
    shading: Shading,
}

/// What an inspection depends on.
#[derive(Clone, Debug, PartialEq)]
struct InspectKey {
    /// The map and the bakes of the methods inspected.
    data: DataKey,
    shading: Shading,
    level: usize,
    texel: [usize; 2],
}

/// A load or a bake that finished.
pub enum BakeOutcome {
    /// A new map is in place (`Work::loaded`); its methods bake as they are needed.
    Loaded {
        /// A map was shown before this one.
        had_map: bool,
    },
    /// A method's bake is in place; `Err` says why it has none.
    Baked(Result<(), String>),
    /// The map could not be read or baked; what was shown stays.
    Refused {
        /// The spec that was being loaded.
        spec: Option<MapSpec>,
        error: String,
    },
}

/// What the panes want rendered, inspected and plotted this frame.
pub struct Wanted {
    pub view: ViewKey,
    pub panes: Vec<Source>,
    /// Panes are drawn on the GPU: the CPU render only feeds the labels.
    pub gpu_drawn: bool,
    pub plot: bool,
    /// Level and texel at that level, and the methods inspected (METHODS indices).
    pub inspect: Option<(usize, [usize; 2], Vec<usize>)>,
    /// Every method is needed besides (the cost curve, an export of every pane).
    pub all: bool,
    /// Every pane has its first picture: the work that only feeds the figures (the
    /// perspective view's footprint-matched reference) may start.
    pub pictures: bool,
    /// The texel-aligned panes show these shadows.
    pub shadows: Option<Arc<crate::app::jobs::data::PaneShadows>>,
    /// The perspective view's camera path plays: the reference pane is supersampled
    /// with these samples per pixel and this seed in each frame (rendered with the
    /// methods), and the converging reference and the figures wait for a pause.
    pub play: Option<(u32, u64)>,
}

impl Wanted {
    /// The bakes needed, most urgent first: the panes' methods in pane order, then
    /// the inspector's, then (for the plot or the cost curve) every other.
    pub fn bakes(&self) -> Vec<usize> {
        let mut v: Vec<usize> = self.panes.iter().filter_map(|s| s.method()).collect();
        if let Some((_, _, m)) = &self.inspect {
            v.extend(m);
        }
        if self.plot || self.all {
            v.extend(0..METHODS.len());
        }
        let mut seen = vec![false; METHODS.len()];
        v.retain(|&i| !std::mem::replace(&mut seen[i], true));
        v
    }
}

/// The map that is being read, and what its methods will be baked for.
struct Loading {
    spec: MapSpec,
    settings: MethodSettings,
    base: Base,
}

pub struct Work {
    load_progress: Arc<Progress>,
    bake_progress: Arc<Progress>,
    loader: Worker<LoadRequest, Result<LoadedMap, String>>,
    baker: Worker<BakeRequest, BakeDone>,
    /// The bake running: its map, METHODS index and key.
    baking: Option<(DataId, usize, BakeKey)>,
    /// A bake that something needs is not made yet.
    bakes_wanted: bool,
    /// METHODS indices in the order their bakes came in, since the map was loaded.
    pub bake_order: Vec<usize>,
    painter: Worker<RenderRequest, Rendered>,
    plotter: Worker<PlotRequest, ErrorCurves>,
    inspecting: Worker<InspectRequest, Result<Inspected, String>>,
    converger: Worker<ConvergeRequest, Result<Shown, String>>,
    /// The perspective view's reference and figures (the latest state received).
    pub shown: Option<Shown>,
    /// Counts the states received.
    pub shown_generation: u64,
    /// Why the reference could not be computed, if it could not.
    pub reference_error: Option<String>,
    converge_key: Option<ConvergeKey>,
    /// The latest wanted reference and since when (a restart waits for the view to rest).
    converge_wait: Option<(RefKey, Instant)>,
    /// The perspective view's reference is wanted and not finished.
    converging: bool,
    pub loaded: Option<Loaded>,
    /// The map being loaded (None when no load runs).
    loading: Option<Loading>,
    pub rendered: Option<Rendered>,
    /// Counts the renders received (a panel remakes its textures when it changes).
    pub rendered_generation: u64,
    pub curves: Option<ErrorCurves>,
    pub inspection: Option<Result<Inspected, String>>,
    /// Counts the inspections received.
    pub inspection_generation: u64,
    render_key: Option<RenderKey>,
    /// The latest wanted render and since when it has been wanted.
    render_wait: Option<(RenderKey, Instant)>,
    plot_key: Option<PlotKey>,
    inspect_key: Option<InspectKey>,
    /// The shadowed surface the perspective view renders, while shadows are on.
    shadowed: Option<(DataId, Arc<Prepared>)>,
}

impl Work {
    /// The workers; each wakes the UI when it has a result.
    pub fn new(ctx: &egui::Context) -> Self {
        let wake = |ctx: &egui::Context| {
            let c = ctx.clone();
            move || c.request_repaint()
        };
        let mut cache = RenderCache::default();
        Work {
            load_progress: Arc::new(Progress::default()),
            bake_progress: Arc::new(Progress::default()),
            loader: Worker::new("load", compute::load, wake(ctx)),
            baker: Worker::new("bake", compute::bake, wake(ctx)),
            baking: None,
            bakes_wanted: false,
            bake_order: Vec::new(),
            painter: Worker::new(
                "render",
                move |q, t| compute::render_panes(q, &mut cache, t),
                wake(ctx),
            ),
            plotter: Worker::new("plot", compute::error_curves, wake(ctx)),
            inspecting: Worker::new("inspect", compute::inspect, wake(ctx)),
            converger: Worker::new("reference", converge::converge, wake(ctx)),
            shown: None,
            shown_generation: 0,
            reference_error: None,
            converge_key: None,
            converge_wait: None,
            converging: false,
            loaded: None,
            loading: None,
            rendered: None,
            rendered_generation: 0,
            curves: None,
            inspection: None,
            inspection_generation: 0,
            render_key: None,
            render_wait: None,
            plot_key: None,
            inspect_key: None,
            shadowed: None,
        }
    }

    /// Start loading a map; the current map stays until it is read, and stays for good
    /// if the new one is refused. Its methods bake once it is there, as they are needed.
    /// `mesh`: the shape's mesh, whose own normal texture the spec may name.
    pub fn open(
        &mut self,
        spec: MapSpec,
        mesh: Option<Arc<ndfscope_core::shapes::mesh::Mesh>>,
        methods: &MethodSettings,
        base: Base,
    ) {
        self.loading = Some(Loading {
            spec: spec.clone(),
            settings: methods.clone(),
            base,
        });
        self.loader.submit(LoadRequest {
            spec,
            mesh,
            progress: self.load_progress.clone(),
        });
    }

    /// The method settings or the base lobe changed: the bakes that depend on them are
    /// made again when needed (the others are kept).
    pub fn rebake(&mut self, methods: &MethodSettings, base: Base) {
        if let Some(l) = &mut self.loading {
            l.settings = methods.clone();
            l.base = base;
        }
        if let Some(l) = &mut self.loaded {
            l.retarget(methods, base);
        }
    }

    /// The map being loaded, if a load runs.
    pub fn loading(&self) -> Option<&MapSpec> {
        self.loading.as_ref().map(|l| &l.spec)
    }

    /// The running bake's method (METHODS index), if a bake runs.
    pub fn baking(&self) -> Option<usize> {
        self.baking
            .as_ref()
            .filter(|_| self.baker.busy())
            .map(|b| b.1)
    }

    pub fn level_count(&self) -> usize {
        self.loaded
            .as_ref()
            .map(|l| l.prepared.level_count())
            .unwrap_or(1)
    }

    /// The running load's progress: (what it does, fraction done).
    pub fn progress(&self) -> (String, f32) {
        self.load_progress.get()
    }

    /// The running bake's progress: (what it does, fraction done).
    pub fn bake_progress(&self) -> (String, f32) {
        self.bake_progress.get()
    }

    pub fn rendering(&self) -> bool {
        self.painter.busy()
    }

    /// The perspective view's reference is refining (or about to restart).
    pub fn converging(&self) -> bool {
        self.converging || self.converger.busy()
    }

    /// The perspective view's reference and figures, when they are of this view.
    pub fn shown_for(&self, key: &RefKey) -> Option<&Shown> {
        self.shown.as_ref().filter(|s| s.accum.key == *key)
    }

    /// True while any background job runs or a wanted render or bake has not been
    /// submitted.
    pub fn busy(&self) -> bool {
        self.loading.is_some()
            || self.baker.busy()
            || self.bakes_wanted
            || self.painter.busy()
            || self.plotter.busy()
            || self.inspecting.busy()
            || self.converging()
            || self.render_key.is_none()
            || self.render_wait.as_ref().map(|w| &w.0) != self.render_key.as_ref()
    }

    /// Collect finished work; finished loads and bakes are returned for the app to act
    /// on.
    pub fn poll(&mut self) -> Vec<BakeOutcome> {
        if let Some(r) = self.painter.poll() {
            self.rendered = Some(r);
            self.rendered_generation += 1;
        }
        if let Some(c) = self.plotter.poll() {
            self.curves = Some(c);
        }
        if let Some(i) = self.inspecting.poll() {
            self.inspection = Some(i);
            self.inspection_generation += 1;
        }
        match self.converger.poll() {
            Some(Ok(s)) => {
                self.shown = Some(s);
                self.shown_generation += 1;
                self.reference_error = None;
            }
            Some(Err(e)) => self.reference_error = Some(e),
            None => {}
        }
        let mut out = Vec::new();
        if let Some(done) = self.baker.poll() {
            self.baking = None;
            if let Some(r) = self.place(done) {
                out.push(BakeOutcome::Baked(r));
            }
        }
        if let Some(r) = self.loader.poll()
            && let Some(loading) = self.loading.take()
        {
            out.push(match r {
                Ok(map) => {
                    let had_map = self.loaded.is_some();
                    self.inspection = None;
                    self.curves = None;
                    self.bake_order.clear();
                    self.loaded = Some(Loaded::new(
                        map,
                        loading.spec,
                        loading.settings,
                        loading.base,
                    ));
                    BakeOutcome::Loaded { had_map }
                }
                Err(error) => BakeOutcome::Refused {
                    spec: Some(loading.spec),
                    error,
                },
            });
        }
        out
    }

    /// Put a finished bake in its slot, if it is of the loaded map and of the method's
    /// current settings (else it is dropped: the map or the settings changed meanwhile).
    fn place(&mut self, done: BakeDone) -> Option<Result<(), String>> {
        let l = self.loaded.as_mut()?;
        let i = done.index;
        let current = METHODS[i].build_for(&l.settings, l.base).bake_key();
        if l.map_id != done.map_id || current != done.key || l.bakes[i].is_some() {
            return None;
        }
        let r = done.result.as_ref().map(|_| ()).map_err(Clone::clone);
        l.bake_ids[i] = done.result.is_ok().then(DataId::fresh);
        l.bakes[i] = Some(done.result);
        self.bake_order.push(i);
        Some(r)
    }

    /// Start the most urgent bake that is wanted and not made, unless one runs.
    fn submit_bakes(&mut self, wanted: &[usize]) {
        let Some(l) = &self.loaded else {
            self.bakes_wanted = false;
            return;
        };
        let missing: Vec<usize> = wanted
            .iter()
            .copied()
            .filter(|&i| l.bakes[i].is_none())
            .collect();
        self.bakes_wanted = !missing.is_empty();
        let keys: Vec<(usize, BakeKey)> = missing
            .iter()
            .map(|&i| (i, METHODS[i].build_for(&l.settings, l.base).bake_key()))
            .collect();
        // A running bake that is still wanted is waited for; one that is not (another
        // map, changed settings) cannot be stopped, but its result is dropped and the
        // next waits in the queue behind it.
        let running_wanted = self.baker.busy()
            && self.baking.as_ref().is_some_and(|(m, i, k)| {
                *m == l.map_id && keys.iter().any(|(j, kj)| j == i && kj == k)
            });
        if running_wanted {
            return;
        }
        let Some((i, key)) = keys.into_iter().next() else {
            return;
        };
        self.baking = Some((l.map_id, i, key));
        self.baker.submit(BakeRequest {
            map_id: l.map_id,
            prepared: l.prepared.clone(),
            index: i,
            settings: l.settings.clone(),
            base: l.base,
            progress: self.bake_progress.clone(),
        });
    }

    /// Submit whatever is wanted and not computed or running yet.
    pub fn submit(&mut self, s: &Settings, want: Wanted) {
        let on_shape = matches!(want.view, ViewKey::Shape(_));
        // Shadows are the plane's: a shape's panes and reference are unshadowed, and its
        // panes are the CPU's.
        let want = if on_shape {
            Wanted {
                shadows: None,
                gpu_drawn: false,
                play: None,
                ..want
            }
        } else {
            want
        };
        self.shadowed = want.shadows.as_ref().and_then(|p| p.perspective.clone());
        self.submit_reference(s, &want.view, want.play.is_some());
        self.submit_bakes(&want.bakes());
        let Some(l) = &self.loaded else { return };
        let data = l.data_key();
        // What the panes' render depends on: the map and the bakes of their methods
        // (a bake for the plot or the inspector does not render the panes again).
        let only = |methods: &[usize]| DataKey {
            map: data.map,
            bakes: (0..METHODS.len())
                .map(|i| data.bakes[i].filter(|_| methods.contains(&i)))
                .collect(),
        };
        let pane_methods: Vec<usize> = want.panes.iter().filter_map(|p| p.method()).collect();
        let pane_data = only(&pane_methods);
        let gsaa: Vec<Option<&'static str>> = (0..METHODS.len())
            .map(|i| s.gsaa_of(i).map(|r| r.id))
            .collect();
        let key = RenderKey {
            data: pane_data.clone(),
            panes: want.panes.clone(),
            shading: s.shading,
            view: want.view.clone(),
            spp: s.spp,
            exposure: s.exposure,
            heat_scale: s.heat_scale,
            flip: s.flip,
            base: want.pictures && want.play.is_none(),
            shadows: want.shadows.as_ref().map(|p| p.id),
            play: want.play,
            gsaa: gsaa.clone(),
        };
        // With GPU panes the CPU render only feeds the labels' errors: wait until the
        // settings rest for a moment, so that it does not take the cores from the
        // GPU (a software one shares them) while something is dragged.
        let now = Instant::now();
        let settled = match &self.render_wait {
            Some((k, t)) if *k == key => now.duration_since(*t).as_millis() >= 150,
            _ => {
                self.render_wait = Some((key.clone(), now));
                false
            }
        };
        if self.render_key.as_ref() != Some(&key)
            && (settled || !want.gpu_drawn || self.rendered.is_none())
        {
            self.render_key = Some(key);
            let bakes = (0..METHODS.len())
                .map(|i| l.bakes[i].clone().filter(|_| pane_methods.contains(&i)))
                .collect();
            // The perspective view renders the shadowed surface while shadows are on.
            let prepared = match (&want.view, &self.shadowed) {
                (ViewKey::Perspective(_), Some((_, p))) => p.clone(),
                _ => l.prepared.clone(),
            };
            self.painter.submit(RenderRequest {
                prepared,
                bakes,
                data: pane_data,
                panes: want.panes,
                shading: s.shading,
                view: want.view,
                spp: s.spp,
                exposure: s.exposure,
                heat_scale: s.heat_scale,
                flip: s.flip,
                base: want.pictures && want.play.is_none(),
                shadows: want.shadows,
                play: want.play,
                gsaa,
            });
        }
        // The plot has a curve for every method: it waits for every bake.
        let every: Vec<usize> = (0..METHODS.len()).collect();
        if want.plot && l.all_made(&every) {
            let key = PlotKey {
                data: data.clone(),
                shading: s.shading,
            };
            if self.plot_key.as_ref() != Some(&key) {
                self.plot_key = Some(key);
                self.plotter.submit(PlotRequest {
                    prepared: l.prepared.clone(),
                    bakes: l.bakes.iter().flatten().cloned().collect(),
                    shading: s.shading,
                });
            }
        }
        // The inspector shows the methods baked so far, and again as more come.
        if let Some((level, texel, methods)) = want.inspect {
            let key = InspectKey {
                data: only(&methods),
                shading: s.shading,
                level,
                texel,
            };
            if self.inspect_key.as_ref() != Some(&key) {
                self.inspect_key = Some(key);
                self.inspecting.submit(InspectRequest {
                    prepared: l.prepared.clone(),
                    bakes: methods
                        .iter()
                        .filter_map(|&i| Some((i, l.baked(i)?.clone())))
                        .collect(),
                    shading: s.shading,
                    level,
                    texel,
                    grid: 48,
                });
            }
        }
    }

    /// The surface the perspective view renders and its identity: the shadowed one while
    /// shadows are on, else the loaded map's.
    pub fn surface(&self) -> Option<(DataId, Arc<Prepared>)> {
        match (&self.shadowed, &self.loaded) {
            (Some(s), Some(_)) => Some(s.clone()),
            (None, Some(l)) => Some((l.map_id, l.prepared.clone())),
            _ => None,
        }
    }

    /// [`Work::surface`]'s identity (what the perspective view's reference is keyed by).
    pub fn surface_id(&self) -> Option<DataId> {
        self.surface().map(|s| s.0)
    }

    /// The plot waits for bakes (or computes).
    pub fn plot_pending(&self) -> bool {
        self.plotter.busy()
            || self
                .loaded
                .as_ref()
                .is_some_and(|l| l.bakes.iter().any(Option::is_none))
    }
}

impl Work {
    /// Perspective view: the next batch of the reference, or its figures measured again
    /// (new method images, exposure or heatmap scale), or nothing when it is done or a
    /// request runs. A restart waits until the view has rested for a moment; nothing
    /// while the camera path plays (`playing`).
    fn submit_reference(&mut self, s: &Settings, view: &ViewKey, playing: bool) {
        let (Some(_), Some(_), false) = (&self.loaded, view.camera(), playing) else {
            self.converging = false;
            return;
        };
        let (surface, prepared) = self.surface().expect("a map is loaded");
        let key = view
            .ref_key(surface, s.shading)
            .expect("a perspective view");
        let look = Look {
            exposure: s.exposure,
            heat_scale: s.heat_scale,
        };
        // The methods' images and the footprint-matched reference, if of this view.
        let base = self
            .rendered
            .as_ref()
            .filter(|r| r.view == *view)
            .and_then(|r| {
                let b = r.base.clone()?;
                let images = r
                    .panes
                    .iter()
                    .filter_map(|p| Some((p.source, p.planes.clone()?)))
                    .collect();
                Some((self.rendered_generation, b, images))
            });
        let current = self.shown.as_ref().filter(|sh| sh.accum.key == key);
        let (cap, target) = (s.reference_cap, s.reference_target);
        let add = current.is_none_or(|sh| !sh.accum.done(target, cap));
        self.converging = add;
        let want = ConvergeKey {
            key: key.clone(),
            batches: current.map_or(0, |sh| sh.accum.batches),
            base_generation: base.as_ref().map(|b| b.0),
            look,
        };
        if self.converge_key.as_ref() == Some(&want) {
            return;
        }
        if self.reference_error.is_some()
            && self.converge_key.as_ref().is_some_and(|k| k.key == key)
        {
            // It failed for this view (the status says why): not again until it changes.
            self.converging = false;
            return;
        }
        let running_same_view =
            self.converger.busy() && self.converge_key.as_ref().is_some_and(|k| k.key == key);
        if running_same_view {
            // Let the running batch finish; the next one takes whatever changed.
            return;
        }
        if let Some(sh) = current
            && !add
            && sh.base_generation == want.base_generation
            && sh.look == look
        {
            return;
        }
        if current.is_none() {
            let now = Instant::now();
            let rested = match &self.converge_wait {
                Some((k, t)) if *k == key => now.duration_since(*t).as_millis() >= 150,
                _ => {
                    self.converge_wait = Some((key.clone(), now));
                    false
                }
            };
            if !rested {
                return;
            }
        }
        self.converge_key = Some(want);
        self.converger.submit(ConvergeRequest {
            prepared,
            key,
            prev: current.map(|sh| sh.accum.clone()),
            add,
            cap,
            base,
            look,
        });
    }
}

impl Work {
    /// What the panes show, for saving. In the perspective view the supersampled pane
    /// is the converging reference (as far as it got) and the heatmaps show the error
    /// chosen; the texel-aligned view's render as it is.
    pub fn for_export(&self, s: &Settings, view: &ViewKey) -> Option<Rendered> {
        let r = self.rendered.as_ref()?;
        let (Some(_), Some(_)) = (view.camera(), &self.loaded) else {
            return Some(r.clone());
        };
        if r.view != *view {
            return Some(r.clone());
        }
        let mut out = r.clone();
        let shown = self.shown_for(&view.ref_key(self.surface_id()?, s.shading)?);
        for p in &mut out.panes {
            match (p.source, shown) {
                (Source::GroundTruth, Some(sh)) => {
                    p.radiance = Some(sh.radiance.clone());
                    p.planes = Some(Arc::new(sh.accum.image.mean.clone()));
                }
                (src, Some(sh)) => {
                    p.heat = sh
                        .heat
                        .iter()
                        .find(|h| h.0 == src)
                        .map(|h| match s.heat_kind {
                            crate::app::settings::HeatKind::Total => h.1.clone(),
                            crate::app::settings::HeatKind::Ndf => h.2.clone(),
                        });
                }
                (_, None) => {}
            }
        }
        Some(out)
    }
}
