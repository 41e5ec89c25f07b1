//! Shadows in the app (MATH.md, "Shadows"): the Shadows window's state and its
//! background job. The job reads the map's heights (its height map, the one beside it,
//! or integrated from the normals), makes their horizon map once per map, and for the
//! current light and level measures every visibility method against the true lit
//! fraction (`shadows::figures`), and inspects the selected texel
//! (`shadows::inspect`). The window (shadows_view.rs) draws the result; with shadows
//! on, the texel-aligned panes show each method's shading times its visibility and the
//! reference the shadowed ground truth, and the perspective view renders the shadowed
//! surface of each pane's visibility method ([`PaneShadows`]), on the CPU or the GPU.

use crate::app::jobs::compute::Loaded;
use crate::app::jobs::data::PaneShadows;
use crate::app::jobs::data::{DataId, Progress};
use crate::app::jobs::{Token, Worker, guarded};
use egui::ColorImage;
use ndfscope_core::lobes::Shading;
use ndfscope_core::map::MapSpec;
use ndfscope_core::measure::shadow_figures::{ShadowFigures, shadow_figures};
use ndfscope_core::measure::shadow_inspect::{TexelShadows, texel_shadows};
use ndfscope_core::methods::METHODS;
use ndfscope_core::planes::Planes;
use ndfscope_core::render::Prepared;
use ndfscope_core::render::ground_truth_texel_aligned;
use ndfscope_core::render::shadowed::{Shadowing, visibility_pyramid};
use ndfscope_core::shadows::Heights;
use ndfscope_core::shadows::vis::{
    HorizonSettings, ShadowMapSettings, VIS_METHODS, horizon_map, vis_by_id,
};
use std::collections::BTreeMap;
use std::sync::Arc;
use web_time::Instant;

/// What the figures depend on.
#[derive(Clone, Debug, PartialEq)]
pub struct FigureKey {
    pub map: DataId,
    pub shading: Shading,
    pub level: usize,
}

/// What one request asks for: the figures, the texel inspected (level, texel), and the
/// shadowed surfaces of the perspective view with these visibility methods on its panes
/// (the every-pane one first).
#[derive(Clone, Debug, PartialEq)]
pub struct ShadowKey {
    pub figures: FigureKey,
    pub texel: Option<(usize, [usize; 2])>,
    pub perspective: Option<Vec<&'static str>>,
}

pub struct ShadowRequest {
    key: ShadowKey,
    spec: MapSpec,
    prepared: Arc<Prepared>,
    progress: Arc<Progress>,
}

/// The heights and horizon map of one map (light-independent: made once per map).
struct MapShadows {
    map: DataId,
    heights: Arc<Heights>,
    horizon: Arc<Planes>,
}

/// One measurement.
pub struct ShadowOutcome {
    pub key: ShadowKey,
    /// Fresh for every set of figures (the panes' render cache is keyed by it).
    pub id: DataId,
    /// Where the heights came from, in a sentence.
    pub heights: String,
    pub figures: Arc<ShadowFigures>,
    /// V_k and each method's V^_k as grey pictures (index 0: the truth; then the
    /// methods in `figures.methods` order).
    pub images: Vec<ColorImage>,
    pub texel: Option<Result<TexelShadows, String>>,
    /// The figures' measurement (the truth, the ground truth and every method).
    pub seconds: f64,
    /// The perspective view's shadowed surface (V_x on its references' texels, the
    /// every-pane visibility method's V^ on its panes) and its identity, when asked for.
    pub perspective: Option<(DataId, Arc<Prepared>)>,
    /// The shadowed surface of each visibility method asked for (the every-pane one
    /// first), with its identity.
    pub surfaces: Vec<(&'static str, DataId, Arc<Prepared>)>,
    /// V_x of every level-0 texel under the light (row-major).
    pub visibility: Arc<Vec<f32>>,
}

/// A one-channel plane in [0, 1] as a grey picture.
fn grey(v: &Planes) -> ColorImage {
    ColorImage::from_gray(
        [v.width, v.height],
        &ndfscope_core::export::color::grey8(&v.data),
    )
}

/// What V_x and a shadowed surface are of: the map and the shading (the light).
type LitKey = (DataId, Shading);

/// A shadowed surface kept: for (map, shading, visibility method), its identity.
type KeptSurface = ((DataId, Shading, &'static str), DataId, Arc<Prepared>);

/// The job's state: the last map's heights and horizon map, and the last figures.
#[derive(Default)]
struct JobCache {
    map: Option<MapShadows>,
    /// The figures, their identity, pictures and the seconds they took.
    figures: Option<(FigureKey, DataId, Arc<ShadowFigures>, Vec<ColorImage>, f64)>,
    /// V_x under the light: for (map, shading).
    visibility: Option<(LitKey, Arc<Vec<f32>>)>,
    /// The perspective view's shadowed surfaces: for (map, shading, method).
    shadowed: Vec<KeptSurface>,
}

fn run(
    q: ShadowRequest,
    cache: &mut JobCache,
    token: &Token,
) -> Option<Result<ShadowOutcome, String>> {
    let p = &*q.prepared;
    let fk = &q.key.figures;
    let hs = HorizonSettings::default();
    if cache.map.as_ref().map(|m| m.map) != Some(fk.map) {
        cache.figures = None;
        q.progress.set("reading the heights", 0.0);
        let heights = match guarded("heights", || {
            Heights::of_map(&q.spec.spec, &q.spec.options, &p.map)
        }) {
            Ok(Ok(h)) => Arc::new(h),
            Ok(Err(e)) => return Some(Err(e.to_string())),
            Err(e) => return Some(Err(e)),
        };
        if token.superseded() {
            return None;
        }
        q.progress
            .set("the horizon map (16 azimuths, radius 32)", 0.2);
        let horizon = match guarded("horizon map", || horizon_map(&heights, &hs)) {
            Ok(h) => Arc::new(h),
            Err(e) => return Some(Err(e)),
        };
        cache.map = Some(MapShadows {
            map: fk.map,
            heights,
            horizon,
        });
    }
    let ms = cache.map.as_ref().expect("made above");
    if token.superseded() {
        return None;
    }
    if cache.figures.as_ref().map(|f| &f.0) != Some(fk) {
        let t = Instant::now();
        q.progress
            .set("the figures of every visibility method", 0.6);
        let made = guarded("shadows", || {
            let unshadowed = ground_truth_texel_aligned(p, &fk.shading, fk.level);
            shadow_figures(
                p,
                &ms.heights,
                &fk.shading,
                fk.level,
                &unshadowed,
                &hs,
                &ShadowMapSettings::default(),
                VIS_METHODS,
                Some(&ms.horizon),
            )
        });
        let f = match made {
            Ok(Ok(f)) => Arc::new(f),
            Ok(Err(e)) => return Some(Err(e.to_string())),
            Err(e) => return Some(Err(e)),
        };
        let mut images = vec![grey(&f.truth)];
        images.extend(f.methods.iter().map(|m| grey(&m.visibility)));
        let took = t.elapsed().as_secs_f64();
        cache.figures = Some((fk.clone(), DataId::fresh(), f, images, took));
    }
    let (_, id, figures, images, took) = cache.figures.as_ref().expect("made above");
    let lit = (fk.map, fk.shading);
    if cache.visibility.as_ref().map(|v| &v.0) != Some(&lit) {
        let made = guarded("visibility", || {
            ndfscope_core::shadows::horizon::visibility(&ms.heights, fk.shading.l(), hs.radius).data
        });
        match made {
            Ok(v) => cache.visibility = Some((lit, Arc::new(v))),
            Err(e) => return Some(Err(e)),
        }
    }
    let visibility = cache.visibility.as_ref().expect("made above").1.clone();
    let texel = q.key.texel.map(|(k, [i, j])| {
        guarded("texel shadows", || {
            texel_shadows(
                p,
                &ms.heights,
                &ms.horizon,
                &hs,
                fk.shading.l(),
                k,
                i,
                j,
                VIS_METHODS,
            )
        })
        .and_then(|r| r.map_err(|e| e.to_string()))
    });
    // The surfaces asked for, kept (or made) in the order asked.
    let mut surfaces = Vec::new();
    for &vis in q.key.perspective.iter().flatten() {
        let want = (fk.map, fk.shading, vis);
        if let Some(c) = cache.shadowed.iter().find(|c| c.0 == want) {
            surfaces.push((vis, c.1, c.2.clone()));
            continue;
        }
        q.progress
            .set("the perspective view's shadowed surface", 0.9);
        let made = guarded("shadowed surface", || {
            shadowed_surface(p, ms, &hs, &visibility, &fk.shading, vis)
        });
        match made {
            Ok(Ok(sp)) => surfaces.push((vis, DataId::fresh(), Arc::new(sp))),
            Ok(Err(e)) => return Some(Err(e.to_string())),
            Err(e) => return Some(Err(e)),
        }
    }
    cache.shadowed = surfaces
        .iter()
        .map(|(v, i, sp)| ((fk.map, fk.shading, *v), *i, sp.clone()))
        .collect();
    let perspective = surfaces.first().map(|(_, i, sp)| (*i, sp.clone()));
    q.progress.set("done", 1.0);
    Some(Ok(ShadowOutcome {
        key: q.key.clone(),
        id: *id,
        heights: ms
            .heights
            .describe_with(|f| crate::app::settings::shown_path(&f.display().to_string())),
        figures: figures.clone(),
        images: images.clone(),
        texel,
        seconds: *took,
        perspective,
        surfaces,
        visibility,
    }))
}

/// The surface `p` shadowed under the shading's light: V_x (`truth`) on every
/// reference's texel, visibility method `id`'s V^ pyramid on the methods' renders.
fn shadowed_surface(
    p: &Prepared,
    ms: &MapShadows,
    hs: &HorizonSettings,
    truth: &[f32],
    s: &Shading,
    id: &'static str,
) -> ndfscope_core::Result<Prepared> {
    let m = vis_by_id(id).expect("a listed method");
    let pyramid = visibility_pyramid(
        m,
        hs,
        &ShadowMapSettings::default(),
        &ms.heights,
        &p.map.normals,
        Some(&ms.horizon),
        s.l(),
    )?;
    let sh = Shadowing {
        truth: truth.to_vec(),
        panes: Some((m.id, pyramid)),
        visibility_only: false,
    };
    Ok(p.without_shadowing().with_shadowing(sh))
}

/// The Shadows window's state and job.
pub struct ShadowsState {
    pub open: bool,
    /// The texel-aligned panes show the shadows.
    pub on: bool,
    /// The visibility method of every pane (VIS_METHODS id) ...
    pub method: &'static str,
    /// ... but these panes' own (METHODS id -> VIS_METHODS id).
    pub per_pane: BTreeMap<String, &'static str>,
    worker: Option<Worker<ShadowRequest, Result<ShadowOutcome, String>>>,
    progress: Arc<Progress>,
    submitted: Option<ShadowKey>,
    pub result: Option<Result<ShadowOutcome, String>>,
    /// The panes' multipliers for the last figures (remade when they or the choice of
    /// methods change).
    panes: Option<(DataId, Vec<&'static str>, Arc<PaneShadows>)>,
    /// The grey pictures' textures, for the figures of this id.
    pub textures: Option<(DataId, Vec<egui::TextureHandle>)>,
    /// The light's elevation (degrees) the window opens at when the light is still
    /// the default one (which is too high to shadow anything).
    pub start_elevation: f32,
    /// The window has been shown (the start elevation is set once a session).
    pub started: bool,
    /// The light before the window lowered it, to go back to.
    pub lowered_from: Option<glam::Vec3>,
    /// The perspective view's shape while it is not the plane (its name): shadows are
    /// the plane's, and the window says so.
    pub on_shape: Option<&'static str>,
}

/// The light's elevation the Shadows window opens at: grazing enough that the relief
/// shadows itself. On the default map (assets/maps/adsk_bricks_10_normal_256.exr, its
/// height map beside it) at the default level 2, shading and light azimuth, this
/// measures lit fraction 0.881 and independence floor 0.201, with the visibility
/// methods' shaded errors from 0.14 to 0.46 around it (at 60 degrees, the default
/// shading's light: 1.000 and 0.000, every picture white; at 20: 0.933 and 0.122; at
/// 10: 0.820 and 0.317).
pub const START_ELEVATION: f32 = 15.0;

impl Default for ShadowsState {
    fn default() -> Self {
        ShadowsState {
            open: false,
            on: false,
            method: ndfscope_core::shadows::vis::DEFAULT_VIS.id,
            per_pane: BTreeMap::new(),
            worker: None,
            progress: Arc::new(Progress::default()),
            submitted: None,
            result: None,
            panes: None,
            textures: None,
            start_elevation: START_ELEVATION,
            started: false,
            lowered_from: None,
            on_shape: None,
        }
    }
}

impl ShadowsState {
    /// Something needs the figures: the window, or the panes' shadows.
    pub fn wanted(&self) -> bool {
        self.open || self.on
    }

    pub fn busy(&self) -> bool {
        self.worker.as_ref().is_some_and(|w| w.busy())
    }

    pub fn progress(&self) -> (String, f32) {
        self.progress.get()
    }

    /// The visibility method of the pane of METHODS index `i`.
    pub fn method_of(&self, i: usize) -> &'static str {
        self.per_pane
            .get(METHODS[i].id())
            .copied()
            .unwrap_or(self.method)
    }

    /// The visibility methods of the panes of METHODS indices `panes`, the every-pane
    /// one first, each once: the perspective view's shadowed surfaces.
    pub fn methods_of(&self, panes: impl IntoIterator<Item = usize>) -> Vec<&'static str> {
        let mut out = vec![self.method];
        for i in panes {
            let m = self.method_of(i);
            if !out.contains(&m) {
                out.push(m);
            }
        }
        out
    }

    /// Take a result that came; when nothing wants the figures any more (the window
    /// closed, the panes' shadows off) the running job stops (at its next stage) and
    /// they are measured again when wanted.
    pub fn poll(&mut self) {
        if crate::app::jobs::stop_unwanted(self.wanted(), &mut self.worker, &mut self.submitted) {
            return;
        }
        if let Some(r) = self.worker.as_mut().and_then(|w| w.poll()) {
            self.result = Some(r);
        }
    }

    /// Ask for `key` when it is not what was asked last (and something wants it).
    pub fn request(
        &mut self,
        ctx: &egui::Context,
        key: Option<ShadowKey>,
        loaded: Option<&Loaded>,
    ) {
        let (Some(key), Some(l)) = (key, loaded) else {
            return;
        };
        if !self.wanted() || self.submitted.as_ref() == Some(&key) {
            return;
        }
        let worker = self.worker.get_or_insert_with(|| {
            let c = ctx.clone();
            let mut cache = JobCache::default();
            Worker::new(
                "shadows",
                move |q, t| run(q, &mut cache, t),
                move || c.request_repaint(),
            )
        });
        self.progress.set("starting", 0.0);
        self.submitted = Some(key.clone());
        worker.submit(ShadowRequest {
            key,
            spec: l.spec.clone(),
            prepared: l.prepared.clone(),
            progress: self.progress.clone(),
        });
    }

    /// The result for these figures, if it is there.
    pub fn outcome_for(&self, fk: &FigureKey) -> Option<&ShadowOutcome> {
        match &self.result {
            Some(Ok(o)) if o.key.figures == *fk => Some(o),
            _ => None,
        }
    }

    /// What the texel-aligned panes multiply by at `fk`, when shadows are on and the
    /// figures are there.
    pub fn pane_shadows(&mut self, fk: &FigureKey) -> Option<Arc<PaneShadows>> {
        if !self.on {
            return None;
        }
        let ids: Vec<&'static str> = (0..METHODS.len()).map(|i| self.method_of(i)).collect();
        let o = self.outcome_for(fk)?;
        let surfaces: Vec<DataId> = o.surfaces.iter().map(|s| s.1).collect();
        if let Some((id, chosen, p)) = &self.panes
            && *id == o.id
            && *chosen == ids
            && p.surfaces.iter().map(|s| s.1).eq(surfaces.iter().copied())
        {
            return Some(p.clone());
        }
        let f = &o.figures;
        let plane = |id: &str| {
            let i = f.methods.iter().position(|m| m.id == id).unwrap_or(0);
            Arc::new(f.methods[i].visibility.clone())
        };
        let mut by_id: BTreeMap<&str, Arc<Planes>> = BTreeMap::new();
        let vis = ids
            .iter()
            .map(|id| by_id.entry(id).or_insert_with(|| plane(id)).clone())
            .collect();
        let p = Arc::new(PaneShadows {
            id: DataId::fresh(),
            level: fk.level,
            truth: Arc::new(f.shaded_truth.clone()),
            vis,
            vis_ids: ids.clone(),
            perspective: o.perspective.clone(),
            visibility: o.visibility.clone(),
            surfaces: o.surfaces.clone(),
        });
        self.panes = Some((o.id, ids, p.clone()));
        Some(p)
    }

    /// Every visibility method id the user can pick.
    pub fn choices() -> impl Iterator<Item = &'static str> {
        VIS_METHODS.iter().map(|m| m.id)
    }
}
