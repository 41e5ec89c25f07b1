//! The work the background threads do: load and bake a map, render the panes at the
//! current view (CPU reference renderer), the error-versus-level curves, the inspection
//! of one texel. Everything here is plain data in, plain data out; no UI.

use crate::app::jobs::converge::RefKey;
use crate::app::jobs::data::{DataId, Progress, Source};
use crate::app::jobs::{Token, guarded};
use egui::ColorImage;
use ndfscope_core::map::MapSpec;
use ndfscope_core::measure::metrics::{self, Metrics};
use ndfscope_core::methods::Base;
use ndfscope_core::methods::{BakeKey, Baked, METHODS, MethodSettings};
use ndfscope_core::planes::Planes;
use ndfscope_core::render::curved::ShapeView;
use ndfscope_core::render::{self, Prepared};
use ndfscope_core::{lobes::Shading, render::Perspective};
use std::collections::HashMap;
use std::sync::Arc;

/// What every computation from a loaded map depends on: the map and its bakes (None for
/// a method whose bake failed).
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct DataKey {
    pub map: DataId,
    pub bakes: Vec<Option<DataId>>,
}

/// A method's bake in the app: `None` while it has not been made (a bake is made only
/// when something needs it: its pane, the inspector, the plot or the cost curve), else
/// the bake or why there is none.
pub type BakeSlot = Option<Result<Arc<Baked>, String>>;

/// A loaded map and its methods' bakes, each made when first needed.
pub struct Loaded {
    pub spec: MapSpec,
    pub prepared: Arc<Prepared>,
    /// The map's identity: kept across re-bakes, fresh for every load.
    pub map_id: DataId,
    /// A small picture of the normal map ((n + 1) / 2 as RGB), for the inspector.
    pub thumb: ColorImage,
    /// Per entry of METHODS: its bake, why it has none, or None while not made.
    pub bakes: Vec<BakeSlot>,
    /// Per entry of METHODS: the identity of its bake (None where not made or failed).
    pub bake_ids: Vec<Option<DataId>>,
    /// The method settings and the base lobe the bakes are made for.
    pub settings: MethodSettings,
    pub base: Base,
}

impl Loaded {
    /// A map just read: no method baked yet.
    pub fn new(map: LoadedMap, spec: MapSpec, settings: MethodSettings, base: Base) -> Self {
        Loaded {
            spec,
            prepared: map.prepared,
            map_id: DataId::fresh(),
            thumb: map.thumb,
            bakes: vec![None; METHODS.len()],
            bake_ids: vec![None; METHODS.len()],
            settings,
            base,
        }
    }

    pub fn data_key(&self) -> DataKey {
        DataKey {
            map: self.map_id,
            bakes: self.bake_ids.clone(),
        }
    }

    /// The bake of METHODS[i], if it is made.
    pub fn baked(&self, i: usize) -> Option<&Arc<Baked>> {
        self.bakes.get(i)?.as_ref()?.as_ref().ok()
    }

    /// Every slot is made (baked or failed).
    pub fn all_made(&self, which: &[usize]) -> bool {
        which.iter().all(|&i| self.bakes[i].is_some())
    }

    /// The method settings changed: the bakes whose key changed (and the failed ones)
    /// are to be made again; the others are kept.
    pub fn retarget(&mut self, settings: &MethodSettings, base: Base) {
        self.settings = settings.clone();
        self.base = base;
        for (i, m) in METHODS.iter().enumerate() {
            let key = m.build_for(settings, base).bake_key();
            let keep = matches!(&self.bakes[i], Some(Ok(b)) if b.method.bake_key() == key);
            if !keep {
                self.bakes[i] = None;
                self.bake_ids[i] = None;
            }
        }
    }
}

/// A map read and prepared, before any bake.
pub struct LoadedMap {
    pub prepared: Arc<Prepared>,
    pub thumb: ColorImage,
}

pub struct LoadRequest {
    pub spec: MapSpec,
    /// The mesh read for the shape: where the spec names its own normal texture, the
    /// texture is taken from it rather than from the file read again.
    pub mesh: Option<Arc<ndfscope_core::shapes::mesh::Mesh>>,
    pub progress: Arc<Progress>,
}

/// Read and prepare a map. Err names the file and the reason.
pub fn load(q: LoadRequest, _token: &Token) -> Option<Result<LoadedMap, String>> {
    q.progress.set(&format!("loading {}", q.spec.spec), 0.0);
    let open = || crate::app::jobs::mesh::open_map(&q.spec, q.mesh.as_ref());
    let surface = match guarded("loading", open) {
        Ok(Ok(s)) => s,
        Ok(Err(e)) => return Some(Err(e.to_string())),
        Err(e) => return Some(Err(e)),
    };
    let prepared = Arc::new(Prepared::new(surface));
    let thumb = thumbnail(&prepared, 256);
    q.progress.set("loaded", 1.0);
    Some(Ok(LoadedMap { prepared, thumb }))
}

/// Bake one method over a loaded map.
pub struct BakeRequest {
    pub map_id: DataId,
    pub prepared: Arc<Prepared>,
    /// Index into METHODS.
    pub index: usize,
    pub settings: MethodSettings,
    /// The base lobe the method is built for (Blinn-Phong, or GGX with its constant
    /// roughness): a GGX bake carries each texel's roughness.
    pub base: Base,
    pub progress: Arc<Progress>,
}

/// A bake that finished, and what it was made for.
pub struct BakeDone {
    pub map_id: DataId,
    pub index: usize,
    pub key: BakeKey,
    pub result: Result<Arc<Baked>, String>,
}

pub fn bake(q: BakeRequest, _token: &Token) -> Option<BakeDone> {
    let m = &METHODS[q.index];
    let name = m.info.name;
    let progress = &q.progress;
    progress.set(&format!("baking {name}"), 0.0);
    let method = m.build_for(&q.settings, q.base);
    let key = method.bake_key();
    let result = guarded(m.info.id, || {
        Arc::new(
            q.prepared
                .bake(method, &|f| progress.set(&format!("baking {name}"), f)),
        )
    });
    progress.set(&format!("baked {name}"), 1.0);
    Some(BakeDone {
        map_id: q.map_id,
        index: q.index,
        key,
        result,
    })
}

/// The normal map as a colour picture, box-downsampled to at most `max` per side.
pub fn thumbnail(p: &Prepared, max: usize) -> ColorImage {
    let m = &p.map;
    let step = m.width.max(m.height).div_ceil(max).max(1);
    let (w, h) = (m.width.div_ceil(step), m.height.div_ceil(step));
    let mut rgb = Vec::with_capacity(w * h * 3);
    for y in 0..h {
        for x in 0..w {
            let n = m.at((x * step).min(m.width - 1), (y * step).min(m.height - 1));
            for c in n.to_array() {
                rgb.push(((c * 0.5 + 0.5) * 255.0).round().clamp(0.0, 255.0) as u8);
            }
        }
    }
    ColorImage::from_rgb([w, h], &rgb)
}

#[derive(Clone, Debug, PartialEq)]
pub enum ViewKey {
    TexelAligned {
        level: usize,
    },
    Perspective(Perspective),
    /// The perspective view of the map on a shape that is not the plane (docs/curved.md):
    /// its camera is the render camera, as `Perspective`'s.
    Shape(ShapeView),
}

impl ViewKey {
    /// The perspective camera of the perspective view, on the plane or on a shape.
    pub fn camera(&self) -> Option<Perspective> {
        match self {
            ViewKey::TexelAligned { .. } => None,
            ViewKey::Perspective(c) => Some(*c),
            ViewKey::Shape(v) => Some(v.cam),
        }
    }

    /// The key of the perspective view's pixel reference of the surface `map` (None in
    /// the texel-aligned view).
    pub fn ref_key(&self, map: DataId, shading: Shading) -> Option<RefKey> {
        let key = RefKey::new(map, shading, self.camera()?);
        Some(match self {
            ViewKey::Shape(v) => key.on(Some(v.shape.clone())),
            _ => key,
        })
    }
}

#[derive(Clone)]
pub struct RenderRequest {
    pub prepared: Arc<Prepared>,
    pub bakes: Vec<BakeSlot>,
    /// Identities of the map and the bakes (what the render cache is keyed by).
    pub data: DataKey,
    pub panes: Vec<Source>,
    pub shading: Shading,
    pub view: ViewKey,
    pub spp: u32,
    pub exposure: f32,
    /// Heatmap colour scale as a fraction of the ground truth's peak.
    pub heat_scale: f32,
    /// Texel-aligned view: each method pane's FLIP against the ground truth, both
    /// tone-mapped at `exposure` as the panes show them. (Not read by the web build,
    /// which has no FLIP: its C++ does not build for wasm32.)
    #[cfg_attr(target_arch = "wasm32", allow(dead_code))]
    pub flip: bool,
    /// Perspective view: make the footprint-matched reference too (once the first
    /// pictures are drawn).
    pub base: bool,
    /// Texel-aligned view at the shadows' level: each method's radiance times its
    /// visibility, the reference the shadowed ground truth.
    pub shadows: Option<Arc<crate::app::jobs::data::PaneShadows>>,
    /// Perspective view while its camera path plays: the reference pane is rendered
    /// here too, supersampled with these samples per pixel and this seed (the frame's).
    pub play: Option<(u32, u64)>,
    /// On a shape: per entry of METHODS, the id of the geometric AA rule its pane takes
    /// (None: none; GGX only, as the settings give it).
    pub gsaa: Vec<Option<&'static str>>,
}

#[derive(Clone)]
pub struct PaneImage {
    pub source: Source,
    pub radiance: Option<ColorImage>,
    pub heat: Option<ColorImage>,
    pub planes: Option<Arc<Planes>>,
    pub metrics: Option<Metrics>,
    /// The mean FLIP against the ground truth (texel-aligned view, when asked for).
    pub flip: Option<f64>,
    pub error: Option<String>,
    /// On a shape: the geometric AA rule its image has (None: none, or one asked for
    /// that does not apply: its texels declare no GGX lobes).
    pub gsaa: Option<&'static str>,
}

#[derive(Clone)]
pub struct Rendered {
    pub view: ViewKey,
    pub panes: Vec<PaneImage>,
    /// Perspective view: the footprint-matched reference at the same camera (the
    /// figures are measured by the converging reference's job, converge.rs).
    pub base: Option<Arc<crate::app::jobs::converge::ViewBase>>,
    pub seconds: f32,
    /// Largest value of the ground truth (the heatmaps' scale is relative to it).
    pub peak: f32,
    /// The shadows the panes show, if they show them.
    pub shadows: Option<Arc<crate::app::jobs::data::PaneShadows>>,
}

/// What a cached float image depends on besides its pane's bake (not the exposure).
#[derive(Clone, Debug, PartialEq)]
struct CacheKey {
    map: DataId,
    shading: Shading,
    view: ViewKey,
    spp: u32,
    shadows: Option<DataId>,
    play: Option<(u32, u64)>,
    gsaa: Vec<Option<&'static str>>,
}

/// Cached float images: radiance depends on the content key, not on exposure.
#[derive(Default)]
pub struct RenderCache {
    key: Option<CacheKey>,
    /// Per pane and the identity of the bake it was rendered from (None: ground truth).
    planes: HashMap<(Source, Option<DataId>), Arc<Planes>>,
    base: Option<Arc<crate::app::jobs::converge::ViewBase>>,
}

/// [`render_one_unshadowed`], with the shadows where the request has them for its
/// level: the shadowed ground truth, or a method's radiance times its visibility.
fn render_one(q: &RenderRequest, src: Source) -> Result<Planes, String> {
    let shadows = match (&q.shadows, &q.view) {
        (Some(s), ViewKey::TexelAligned { level }) if s.level == *level => Some(s),
        _ => None,
    };
    match (shadows, src) {
        (Some(s), Source::GroundTruth) => Ok((*s.truth).clone()),
        (Some(s), Source::Method(i)) => {
            let mut img = render_one_unshadowed(q, src)?;
            let v = &s.vis[i];
            if (v.width, v.height) != (img.width, img.height) {
                return Err("the visibility is of another level".into());
            }
            let c = img.channels;
            for (px, &vis) in img.data.chunks_mut(c).zip(&v.data) {
                px.iter_mut().for_each(|x| *x *= vis);
            }
            Ok(img)
        }
        (None, _) => render_one_unshadowed(q, src),
    }
}

fn render_one_unshadowed(q: &RenderRequest, src: Source) -> Result<Planes, String> {
    let p = &q.prepared;
    match (src, q.view.clone()) {
        (Source::GroundTruth, ViewKey::TexelAligned { level }) => {
            Ok(render::ground_truth_texel_aligned(p, &q.shading, level))
        }
        (Source::GroundTruth, ViewKey::Shape(view)) => {
            let (spp, seed) = q.play.unwrap_or((q.spp, 0x5eed));
            Ok(ndfscope_core::measure::curved::shape_reference(
                p,
                &q.shading,
                &view,
                spp as usize,
                seed,
            )
            .image
            .mean)
        }
        (Source::GroundTruth, ViewKey::Perspective(cam)) => {
            let (spp, seed) = q.play.unwrap_or((q.spp, 0x5eed));
            Ok(render::supersampled_perspective(
                p,
                &q.shading,
                &cam,
                spp as usize,
                seed,
            ))
        }
        (Source::Method(i), view) => {
            let b = match &q.bakes[i] {
                Some(b) => b.as_ref().map_err(Clone::clone)?,
                None => return Err("not baked yet".into()),
            };
            guarded(METHODS[i].info.id, || match view {
                ViewKey::TexelAligned { level } => {
                    render::method_texel_aligned(p, b, &q.shading, level)
                }
                ViewKey::Perspective(cam) => {
                    // A shadowed surface: the one of the pane's own visibility method.
                    let own = q.shadows.as_ref().and_then(|s| s.surface_of(i));
                    let p = own.filter(|_| p.shadowing.is_some()).unwrap_or(p);
                    render::method_perspective(p, b, &q.shading, &cam)
                }
                ViewKey::Shape(view) => {
                    let rule = q.gsaa.get(i).copied().flatten();
                    crate::app::jobs::shape::method_image(p, b, &q.shading, &view, rule)
                }
            })
        }
    }
}

fn bake_id(q: &RenderRequest, src: Source) -> Option<DataId> {
    match src {
        Source::Method(i) => q.data.bakes.get(i).copied().flatten(),
        Source::GroundTruth => None,
    }
}

/// Render every pane (the ground truth first: the metrics need it). In the perspective
/// view the supersampled pane is the converging reference (converge.rs), not rendered
/// here; the footprint-matched reference is made instead.
pub fn render_panes(q: RenderRequest, cache: &mut RenderCache, token: &Token) -> Option<Rendered> {
    let start = web_time::Instant::now();
    let key = CacheKey {
        map: q.data.map,
        shading: q.shading,
        view: q.view.clone(),
        spp: q.spp,
        shadows: q.shadows.as_ref().map(|s| s.id),
        play: q.play,
        gsaa: q.gsaa.clone(),
    };
    if cache.key.as_ref() != Some(&key) {
        cache.key = Some(key);
        cache.planes.clear();
        cache.base = None;
    }
    let perspective = q.view.camera();
    // (While the camera path plays the perspective view's reference pane is a frame's
    // supersampling, rendered here with the methods.)
    let mut order = if perspective.is_some() && q.play.is_none() {
        Vec::new()
    } else {
        vec![Source::GroundTruth]
    };
    // A method not baked yet has no picture until its bake comes (the pane says so).
    order.extend(q.panes.iter().copied().filter(|s| match s {
        Source::GroundTruth => false,
        Source::Method(i) => q.bakes[*i].is_some(),
    }));
    let mut floats: HashMap<Source, Result<Arc<Planes>, String>> = HashMap::new();
    for &src in &order {
        if token.superseded() {
            return None;
        }
        let ck = (src, bake_id(&q, src));
        let r = match cache.planes.get(&ck) {
            Some(p) => Ok(p.clone()),
            None => render_one(&q, src).map(Arc::new),
        };
        if let Ok(p) = &r {
            cache.planes.insert(ck, p.clone());
        }
        floats.insert(src, r);
    }
    let base = match perspective {
        // The footprint-matched reference (seconds of every core) waits until the
        // first pictures are there: it only feeds the figures.
        Some(_) if !q.base => cache.base.clone(),
        Some(cam) => {
            if cache.base.is_none() {
                let b = guarded("footprint-matched reference", || match &q.view {
                    ViewKey::Shape(view) => {
                        crate::app::jobs::converge::shape_view_base(&q.prepared, &q.shading, view)
                    }
                    _ => crate::app::jobs::converge::view_base(&q.prepared, &q.shading, &cam),
                });
                cache.base = b.ok().map(Arc::new);
            }
            if token.superseded() {
                return None;
            }
            cache.base.clone()
        }
        None => None,
    };
    let gt = floats
        .get(&Source::GroundTruth)
        .and_then(|r| r.as_ref().ok().cloned());
    let peak = gt
        .as_ref()
        .map(|g| g.data.iter().fold(0.0f32, |m, &v| m.max(v)))
        .unwrap_or(1.0)
        .max(1e-12);
    // The ground truth as the pane shows it, for the method panes' FLIP (none in the
    // web build).
    #[cfg(not(target_arch = "wasm32"))]
    let flip_reference = gt
        .as_ref()
        .filter(|_| q.flip && perspective.is_none())
        .map(|g| ndfscope_core::export::color::tonemap_rgb(&g.data, q.exposure));
    let mut panes = Vec::new();
    for &src in &q.panes {
        let Some(r) = floats.get(&src) else {
            // The perspective view's reference pane (drawn from the converging job), or a
            // method whose bake has not come yet.
            panes.push(PaneImage {
                source: src,
                radiance: None,
                heat: None,
                planes: None,
                metrics: None,
                flip: None,
                error: None,
                gsaa: None,
            });
            continue;
        };
        let mut pane = PaneImage {
            source: src,
            radiance: None,
            heat: None,
            planes: None,
            metrics: None,
            flip: None,
            error: None,
            gsaa: None,
        };
        if let (ViewKey::Shape(_), Source::Method(i)) = (&q.view, src)
            && let Some(Ok(b)) = &q.bakes[i]
        {
            let takes = guarded("rule", || {
                crate::app::jobs::shape::takes_rules(b, &q.shading)
            });
            pane.gsaa = q.gsaa[i].filter(|_| takes == Ok(true));
        }
        match r {
            Err(e) => pane.error = Some(e.clone()),
            Ok(img) => {
                let rgb = ndfscope_core::export::color::tonemap_rgb(&img.data, q.exposure);
                pane.radiance = Some(ColorImage::from_rgb([img.width, img.height], &rgb));
                if let Some(g) = &gt {
                    pane.metrics = Some(metrics::compare(g, img));
                    // FLIP is C++ (nv-flip), which the web build cannot build: no FLIP
                    // figure there.
                    #[cfg(not(target_arch = "wasm32"))]
                    if let (Some(r), Source::Method(_)) = (&flip_reference, src) {
                        let map = crate::cli::flip::error_map(r, &rgb, img.width, img.height);
                        pane.flip = Some(crate::cli::flip::mean(&map, None));
                    }
                    let err = metrics::signed_error(g, img);
                    let heat =
                        ndfscope_core::export::color::error_heatmap(&err, q.heat_scale * peak);
                    pane.heat = Some(ColorImage::from_rgb([img.width, img.height], &heat));
                }
                pane.planes = Some(img.clone());
            }
        }
        panes.push(pane);
    }
    Some(Rendered {
        view: q.view.clone(),
        panes,
        base,
        seconds: start.elapsed().as_secs_f32(),
        peak,
        shadows: match (&q.shadows, &q.view) {
            (Some(s), ViewKey::TexelAligned { level }) if s.level == *level => Some(s.clone()),
            _ => None,
        },
    })
}

pub struct PlotRequest {
    pub prepared: Arc<Prepared>,
    /// Every method's bake (the plot is asked for once all are made).
    pub bakes: Vec<Result<Arc<Baked>, String>>,
    pub shading: Shading,
}

/// Per method (index into METHODS): relative RMSE per level, texel-aligned view; and,
/// on a surface with colour, the independent floor's (R_k albedo times the exact
/// uncoloured shading).
pub struct ErrorCurves {
    pub curves: Vec<(usize, Vec<[f64; 2]>)>,
    pub floor: Option<Vec<[f64; 2]>>,
}

pub fn error_curves(q: PlotRequest, token: &Token) -> Option<ErrorCurves> {
    let levels = q.prepared.level_count();
    let mut curves: Vec<(usize, Vec<[f64; 2]>)> = q
        .bakes
        .iter()
        .enumerate()
        .filter(|(_, b)| b.is_ok())
        .map(|(i, _)| (i, Vec::new()))
        .collect();
    let mut floor = q.prepared.albedo.as_ref().map(|_| Vec::new());
    for k in 0..levels {
        if token.superseded() {
            return None;
        }
        let gt = render::ground_truth_texel_aligned(&q.prepared, &q.shading, k);
        if let Some(f) = &mut floor {
            let img =
                ndfscope_core::measure::correlation::independent_floor(&q.prepared, &q.shading, k);
            f.push([k as f64, metrics::compare(&gt, &img).rel_rmse]);
        }
        for (i, pts) in curves.iter_mut() {
            let Ok(b) = &q.bakes[*i] else { continue };
            if token.superseded() {
                return None;
            }
            if let Ok(img) = guarded("plot", || {
                render::method_texel_aligned(&q.prepared, b, &q.shading, k)
            }) {
                let m = metrics::compare(&gt, &img);
                if m.rel_rmse.is_finite() {
                    pts.push([k as f64, m.rel_rmse]);
                }
            }
        }
    }
    Some(ErrorCurves { curves, floor })
}

pub struct InspectRequest {
    pub prepared: Arc<Prepared>,
    /// The bakes of the methods inspected (METHODS index and bake); the others are left
    /// out.
    pub bakes: Vec<(usize, Arc<Baked>)>,
    pub shading: Shading,
    pub level: usize,
    /// Texel at that level.
    pub texel: [usize; 2],
    pub grid: usize,
}

pub struct Inspected {
    pub inspection: ndfscope_core::measure::inspect::Inspection,
    /// METHODS index of each entry of inspection.methods.
    pub method_index: Vec<usize>,
}

pub fn inspect(q: InspectRequest, _token: &Token) -> Option<Result<Inspected, String>> {
    let mut bakes = Vec::new();
    let mut idx = Vec::new();
    for (i, b) in &q.bakes {
        // A method that cannot evaluate is left out of the inspection.
        let ok = guarded("inspection", || {
            let _ = b.method.evaluator(q.shading.alpha);
        })
        .is_ok();
        if ok {
            bakes.push(b.as_ref());
            idx.push(*i);
        }
    }
    let r = guarded("inspect", || {
        ndfscope_core::measure::inspect::inspect(
            &q.prepared,
            &bakes,
            &q.shading,
            q.level,
            q.texel[0],
            q.texel[1],
            ndfscope_core::measure::inspect::HemiGrid::new(q.grid),
        )
    });
    Some(match r {
        Ok(Ok(i)) => Ok(Inspected {
            inspection: i,
            method_index: idx,
        }),
        Ok(Err(e)) => Err(e.to_string()),
        Err(e) => Err(e),
    })
}
