//! The app's background work and what it produced: the loaded map and its bakes, the
//! CPU renders of the panes, the error curves and the inspection of one texel. Each kind
//! of job has its worker thread (jobs.rs); a job is submitted again only when what it
//! depends on changes, which typed keys tell (the identities of the map and its bakes and
//! the settings the result reads), and the panels notice new results by generation.

use super::compute::{
    self, BakeRequest, DataKey, ErrorCurves, InspectRequest, Inspected, Loaded, PlotRequest,
    Progress, RenderCache, RenderRequest, Rendered, Source, ViewKey,
};
use super::converge::{self, ConvergeRequest, Look, RefKey, Shown};
use super::jobs::Worker;
use super::settings::Settings;
use ndfscope_core::map::MapSpec;
use ndfscope_core::methods::Base;
use ndfscope_core::methods::MethodSettings;
use ndfscope_core::scene::Shading;
use std::sync::Arc;
use std::time::Instant;

type BakeResult = Result<Loaded, String>;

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
    data: DataKey,
    shading: Shading,
    level: usize,
    texel: [usize; 2],
}

/// A load or re-bake that finished.
pub enum BakeOutcome {
    /// The map and its bakes are in place (`Work::loaded`).
    Ready {
        /// Another map than the one shown before (not a re-bake of it).
        new_map: bool,
        /// A map was shown before this one.
        had_map: bool,
        /// Why some methods have no bake.
        failed: Vec<String>,
    },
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
    /// Level and texel at that level.
    pub inspect: Option<(usize, [usize; 2])>,
}

pub struct Work {
    progress: Arc<Progress>,
    baker: Worker<BakeRequest, BakeResult>,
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
    pub loading: Option<MapSpec>,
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
            progress: Arc::new(Progress::default()),
            baker: Worker::new("bake", compute::bake, wake(ctx)),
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
        }
    }

    /// Start loading a map; the current map stays until it is ready, and stays for good
    /// if the new one is refused.
    pub fn open(&mut self, spec: MapSpec, methods: &MethodSettings, base: Base) {
        self.loading = Some(spec.clone());
        self.baker.submit(BakeRequest {
            spec,
            settings: methods.clone(),
            base,
            reuse: None,
            keep: Vec::new(),
            progress: self.progress.clone(),
        });
    }

    /// Re-bake the loaded map after a change of method settings or of the base lobe.
    pub fn rebake(&mut self, methods: &MethodSettings, base: Base) {
        let Some(l) = &self.loaded else { return };
        if let Some(spec) = self.loading.clone() {
            // A load runs: it will bake with the new settings.
            self.open(spec, methods, base);
            return;
        }
        self.loading = Some(l.spec.clone());
        self.baker.submit(BakeRequest {
            spec: l.spec.clone(),
            settings: methods.clone(),
            base,
            reuse: Some((l.prepared.clone(), l.thumb.clone(), l.map_id)),
            keep: l.kept_bakes(),
            progress: self.progress.clone(),
        });
    }

    pub fn level_count(&self) -> usize {
        self.loaded
            .as_ref()
            .map(|l| l.prepared.level_count())
            .unwrap_or(1)
    }

    /// The running load's progress: (what it does, fraction done).
    pub fn progress(&self) -> (String, f32) {
        self.progress.get()
    }

    pub fn rendering(&self) -> bool {
        self.painter.busy()
    }

    pub fn plotting(&self) -> bool {
        self.plotter.busy()
    }

    /// The perspective view's reference is refining (or about to restart).
    pub fn converging(&self) -> bool {
        self.converging || self.converger.busy()
    }

    /// The perspective view's reference and figures, when they are of this view.
    pub fn shown_for(&self, key: &RefKey) -> Option<&Shown> {
        self.shown.as_ref().filter(|s| s.accum.key == *key)
    }

    /// True while any background job runs or a wanted render has not been submitted.
    pub fn busy(&self) -> bool {
        self.loading.is_some()
            || self.painter.busy()
            || self.plotter.busy()
            || self.inspecting.busy()
            || self.converging()
            || self.render_key.is_none()
            || self.render_wait.as_ref().map(|w| &w.0) != self.render_key.as_ref()
    }

    /// Collect finished work; a finished load or bake is returned for the app to act on.
    pub fn poll(&mut self) -> Option<BakeOutcome> {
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
        let r = self.baker.poll()?;
        let spec = self.loading.take();
        Some(match r {
            Ok(loaded) => {
                let had_map = self.loaded.is_some();
                let new_map = self
                    .loaded
                    .as_ref()
                    .is_none_or(|l| l.map_id != loaded.map_id);
                if new_map {
                    self.inspection = None;
                    self.curves = None;
                }
                let failed = loaded
                    .bakes
                    .iter()
                    .filter_map(|b| b.clone().err())
                    .collect();
                self.loaded = Some(loaded);
                BakeOutcome::Ready {
                    new_map,
                    had_map,
                    failed,
                }
            }
            Err(error) => BakeOutcome::Refused { spec, error },
        })
    }

    /// Submit whatever is wanted and not computed or running yet.
    pub fn submit(&mut self, s: &Settings, want: Wanted) {
        self.submit_reference(s, &want.view);
        let Some(l) = &self.loaded else { return };
        let data = l.data_key();
        let key = RenderKey {
            data: data.clone(),
            panes: want.panes.clone(),
            shading: s.shading,
            view: want.view,
            spp: s.spp,
            exposure: s.exposure,
            heat_scale: s.heat_scale,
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
            self.painter.submit(RenderRequest {
                prepared: l.prepared.clone(),
                bakes: l.bakes.clone(),
                data: data.clone(),
                panes: want.panes,
                shading: s.shading,
                view: want.view,
                spp: s.spp,
                exposure: s.exposure,
                heat_scale: s.heat_scale,
            });
        }
        if want.plot {
            let key = PlotKey {
                data: data.clone(),
                shading: s.shading,
            };
            if self.plot_key.as_ref() != Some(&key) {
                self.plot_key = Some(key);
                self.plotter.submit(PlotRequest {
                    prepared: l.prepared.clone(),
                    bakes: l.bakes.clone(),
                    shading: s.shading,
                });
            }
        }
        if let Some((level, texel)) = want.inspect {
            let key = InspectKey {
                data,
                shading: s.shading,
                level,
                texel,
            };
            if self.inspect_key.as_ref() != Some(&key) {
                self.inspect_key = Some(key);
                self.inspecting.submit(InspectRequest {
                    prepared: l.prepared.clone(),
                    bakes: l.bakes.clone(),
                    shading: s.shading,
                    level,
                    texel,
                    grid: 48,
                });
            }
        }
    }
}

impl Work {
    /// Perspective view: the next batch of the reference, or its figures measured again
    /// (new method images, exposure or heatmap scale), or nothing when it is done or a
    /// request runs. A restart waits until the view has rested for a moment.
    fn submit_reference(&mut self, s: &Settings, view: &ViewKey) {
        let (Some(l), ViewKey::Perspective(cam)) = (&self.loaded, view) else {
            self.converging = false;
            return;
        };
        let key = RefKey::new(l.map_id, s.shading, *cam);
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
            key,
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
                    self.converge_wait = Some((key, now));
                    false
                }
            };
            if !rested {
                return;
            }
        }
        self.converge_key = Some(want);
        self.converger.submit(ConvergeRequest {
            prepared: l.prepared.clone(),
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
        let (ViewKey::Perspective(cam), Some(l)) = (view, &self.loaded) else {
            return Some(r.clone());
        };
        if r.view != *view {
            return Some(r.clone());
        }
        let mut out = r.clone();
        let shown = self.shown_for(&RefKey::new(l.map_id, s.shading, *cam));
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
                            super::settings::HeatKind::Total => h.1.clone(),
                            super::settings::HeatKind::Ndf => h.2.clone(),
                        });
                }
                (_, None) => {}
            }
        }
        Some(out)
    }
}
