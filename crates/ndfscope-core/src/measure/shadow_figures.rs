//! The shadows' figures in the texel-aligned view at level k (MATH.md, "Shadows"):
//! the truth V_k = R_k[V_x], the shadowed ground truth GT_k = R_k[V_x shade_x], and per
//! visibility method (a) its visibility error, rel RMSE of V^_k against V_k, and (b) its
//! shaded error, V^_k R_k[shade_x] against GT_k; and once (c) the independence floor,
//! V_k R_k[shade_x] against GT_k: the error of filtering visibility and shading apart
//! even when each is exact. The shadow-map methods also report the part a bumpy
//! receiver makes (their filtered map tested at each texel's own depth against at the
//! footprint's mean depth), and the shadow map's own level-0 error against V_x.

use web_time::Instant;

use crate::Result;
use crate::error::Error;
use crate::lobes::Shading;
use crate::measure::metrics;
use crate::planes::Planes;
use crate::pyramid;
use crate::render::Prepared;
#[cfg(doc)]
use crate::render::ground_truth::ground_truth_texel_aligned;
use crate::render::ground_truth::shade_texel;
use crate::shadows::heights::Heights;
use crate::shadows::horizon::visibility;
use crate::shadows::shadow_map::{ShadowMap, evaluate_level};
use crate::shadows::vis::{
    HorizonSettings, ShadowMapSettings, VisKind, VisMethod, evaluate, horizon_fetch,
    horizon_or_make,
};

/// One visibility method's figures at the level.
pub struct VisFigures {
    pub id: &'static str,
    pub floats: usize,
    /// V^_k, one channel.
    pub visibility: Planes,
    /// (a) rel RMSE of V^_k against V_k.
    pub rel_rmse: f64,
    /// (b) rel RMSE of V^_k R_k[shade_x] against GT_k.
    pub shaded_rel_rmse: f64,
    /// Its encoding, reduction and evaluation (the shared horizon map or shadow map
    /// apart).
    pub seconds: f64,
    /// A filtered shadow-map method's bumpy-receiver part: rel RMSE of V^_k (tested at
    /// the footprint's mean depth) against the same filtered map tested at each
    /// level-0 texel's own position and depth, then reduced.
    pub bumpy_receiver: Option<f64>,
}

/// The shadow map's own figures, when a shadow-map method is asked for.
pub struct ShadowMapFigures {
    /// Rel RMSE of the level-0 test (shadow-pcf at level 0) against V_x.
    pub level0_rel_rmse: f64,
    /// The fraction of level-0 texels whose test is off V_x by more than 1/2.
    pub level0_mismatch: f64,
    /// Rasterising it.
    pub seconds: f64,
}

/// Everything the shadows report at level k.
pub struct ShadowFigures {
    /// V_k, one channel.
    pub truth: Planes,
    /// The mean of V_k.
    pub lit_fraction: f64,
    /// GT_k, the shadowed ground truth (RGB).
    pub shaded_truth: Planes,
    /// (c) rel RMSE of V_k R_k[shade_x] against GT_k.
    pub independence_floor: f64,
    /// The K horizon angles of every texel, once for every horizon-map method (0 when
    /// none is asked for).
    pub horizon_seconds: f64,
    /// None when no shadow-map method is asked for.
    pub shadow_map: Option<ShadowMapFigures>,
    pub methods: Vec<VisFigures>,
}

/// Each texel of a one-channel `v` times the RGB of `rgb`.
fn times(v: &Planes, rgb: &Planes) -> Planes {
    let mut out = rgb.clone();
    for (o, &s) in out.data.chunks_mut(3).zip(&v.data) {
        o.iter_mut().for_each(|c| *c *= s);
    }
    out
}

/// The figures of `methods` at level `k` of `p` under the shading's light, with the
/// heights `heights` (of the map's size), their horizon map when it is made already
/// (`horizon`, of `hs`; made here when a horizon-map method needs it and it is None),
/// and `unshadowed`, the ground truth R_k[shade_x] of that level ([`ground_truth_texel_aligned`](crate::render::ground_truth::ground_truth_texel_aligned), which the caller has made already).
pub fn shadow_figures(
    p: &Prepared,
    heights: &Heights,
    s: &Shading,
    k: usize,
    unshadowed: &Planes,
    hs: &HorizonSettings,
    ss: &ShadowMapSettings,
    methods: &[&'static VisMethod],
    horizon: Option<&Planes>,
) -> Result<ShadowFigures> {
    let (w, h) = (p.map.width, p.map.height);
    if (heights.width, heights.height) != (w, h) {
        return Err(Error::invalid(format!(
            "the heights are {}x{}, the map {w}x{h}",
            heights.width, heights.height
        )));
    }
    let l = s.l();
    if l.z <= 0.0 {
        return Err(Error::invalid(
            "shadows need a light above the surface (l.z > 0)".to_string(),
        ));
    }
    let hh = s.h();
    let v0 = visibility(heights, l, hs.radius);
    let truth = pyramid::level_of((w, h), k, 1, |x, y, o| o[0] = v0.data[y * w + x]);
    let shaded_truth = pyramid::level_of((w, h), k, 3, |x, y, o| {
        let c = shade_texel(p, x, y, l, hh, s) * v0.data[y * w + x];
        o.copy_from_slice(&c.to_array());
    });
    let independence_floor = metrics::compare(&shaded_truth, &times(&truth, unshadowed)).rel_rmse;
    let lit_fraction =
        truth.data.iter().map(|&v| v as f64).sum::<f64>() / truth.data.len().max(1) as f64;
    let normals = &p.map.normals;
    let t = Instant::now();
    let horizon = methods
        .iter()
        .any(|m| m.horizon().is_some())
        .then(|| horizon_or_make(horizon, heights, hs));
    let horizon_seconds = t.elapsed().as_secs_f64();
    let mut shadow_map = None;
    let mut map_figures = None;
    // The receivers' normals for the shadow map's bias: the heights' own.
    let height_normals = methods
        .iter()
        .any(|m| m.shadow_map().is_some())
        .then(|| heights.normals());
    if let Some(hn) = &height_normals {
        let t = Instant::now();
        let sm = ShadowMap::new(heights, l)?;
        let seconds = t.elapsed().as_secs_f64();
        let test = sm.test_plane(heights, hn);
        let mismatch = test
            .data
            .iter()
            .zip(&v0.data)
            .filter(|(a, b)| (*a - *b).abs() > 0.5)
            .count();
        map_figures = Some(ShadowMapFigures {
            level0_rel_rmse: metrics::compare(&v0, &test).rel_rmse,
            level0_mismatch: mismatch as f64 / v0.data.len().max(1) as f64,
            seconds,
        });
        shadow_map = Some(sm);
    }
    let mut out = Vec::with_capacity(methods.len());
    for m in methods {
        let t = Instant::now();
        let floats = m.floats(hs);
        let (v, own) = match (&m.kind, &horizon, &shadow_map, &height_normals) {
            (VisKind::Horizon(hm), Some(horizon), _, _) => {
                let fetch = horizon_fetch(hm, hs, horizon, normals);
                let stored = pyramid::level_of((w, h), k, floats, fetch);
                (evaluate(hm, hs, &stored, l), None)
            }
            (VisKind::ShadowMap(sm_m), _, Some(sm), Some(hn)) => {
                let lv = evaluate_level(sm_m, ss, sm, heights, hn, k);
                (lv.visibility, lv.own_depth)
            }
            _ => unreachable!("the horizon map and shadow map are made for their methods"),
        };
        let seconds = t.elapsed().as_secs_f64();
        out.push(VisFigures {
            id: m.id,
            floats,
            rel_rmse: metrics::compare(&truth, &v).rel_rmse,
            shaded_rel_rmse: metrics::compare(&shaded_truth, &times(&v, unshadowed)).rel_rmse,
            bumpy_receiver: own.map(|o| metrics::compare(&o, &v).rel_rmse),
            visibility: v,
            seconds,
        });
    }
    Ok(ShadowFigures {
        truth,
        lit_fraction,
        shaded_truth,
        independence_floor,
        horizon_seconds,
        shadow_map: map_figures,
        methods: out,
    })
}
