//! The perspective view's converging reference and its figures (MATH.md, "Perspective
//! view: the references and the split of the error").
//!
//! While the view rests, the pixel reference accumulates batches of supersampling in the
//! background, each batch two independent stratified halves, so that the variance of
//! the mean is known at every step ([`ndfscope_core::measure::noisy`]). Batch sizes follow a
//! fixed schedule (doubling from 2 x 4 samples up to about [`BATCH_SAMPLES`] samples a
//! batch), so a batch stays short and the same view always gives the same reference.
//! It stops at a target relative standard error or a cap, and restarts from nothing
//! when the map, the shading or the camera changes (the lookup and anisotropy are not
//! part of the pixel reference and do not restart it).
//!
//! The figures of every method pane (total and NDF error, both debiased, over the
//! pixels off the horizon) are computed with each batch from the methods' CPU images
//! and the footprint-matched reference of their kernel ([`ViewBase`], made by the
//! render job at the same camera). Everything is at the view's own render size.
//!
//! On a shape (docs/curved.md) the batches are the shape's reference (jobs/shape.rs) on
//! the same schedule, P and P0 (the same samples shaded in the frame at the pixel's
//! centre) together, so that the geometric part, curvature's share, is known at every
//! step; its edge pixels (background, silhouettes, poles) are left out as the plane's
//! horizon is, the union over the batches.

use crate::app::jobs::data::{DataId, Source};
use crate::app::jobs::{Token, guarded};
use egui::ColorImage;
use ndfscope_core::measure::noisy::{Noisy, debiased_rel_rmse};
use ndfscope_core::planes::Planes;
use ndfscope_core::render::curved::{NormalDerivative, POLE_DEG, ShapeView};
use ndfscope_core::render::{self, Prepared, kernel_bounded};
use ndfscope_core::shapes::Shape;
use ndfscope_core::{export::color, measure::metrics, measure::split};
use ndfscope_core::{lobes::Shading, render::Perspective};
use std::sync::Arc;
use web_time::Instant;

/// Samples (both halves) a batch may take at most. Measured on two shared cores with the
/// dev profile (the project's crates at opt-level 1), 256x192 pixels of the brick map at
/// elevation 15: 2^21 samples took 0.45 to 0.63 s, so 2^20 keeps a batch (and the wait
/// before a changed view restarts) near a quarter of a second.
#[cfg(not(target_arch = "wasm32"))]
pub const BATCH_SAMPLES: usize = 1 << 20;
/// The web build runs a batch in the UI's frame, on one thread (jobs/mod.rs,
/// `FRAME_JOBS`): a batch a quarter of the desktop's keeps the page responsive
/// (docs/web.md has the frame interval it gives).
#[cfg(target_arch = "wasm32")]
pub const BATCH_SAMPLES: usize = 1 << 18;
/// The reference is not called converged below this many samples per pixel (unless
/// the cap is lower): its noise estimate must rest on a few batches.
pub const MIN_SPP: usize = 64;
/// Samples per pixel of the sampled footprint-matched reference's large taps.
pub const FOOTPRINT_SPP: usize = 256;
const SEED: u64 = 0x5eed_2026;

/// What the pixel reference depends on.
#[derive(Clone, Debug, PartialEq)]
pub struct RefKey {
    pub map: DataId,
    pub shading: Shading,
    /// The render camera without its lookup and anisotropy (they do not change the
    /// reference: `Perspective::reference_camera`).
    pub cam: Perspective,
    /// The shape the map is on; None on the plane (today's reference).
    pub shape: Option<Shape>,
}

impl RefKey {
    /// The plane's reference.
    pub fn new(map: DataId, shading: Shading, cam: Perspective) -> RefKey {
        RefKey {
            map,
            shading,
            cam: cam.reference_camera(),
            shape: None,
        }
    }

    /// The same camera on `shape` (None or the plane: the plane's reference).
    pub fn on(self, shape: Option<Shape>) -> RefKey {
        RefKey {
            shape: shape.filter(|s| !s.is_plane()),
            ..self
        }
    }

    /// The view of the shape the reference is of, None on the plane (the normal
    /// derivative does not change the reference).
    pub fn view(&self) -> Option<ShapeView> {
        Some(ShapeView {
            shape: self.shape.clone()?,
            cam: self.cam,
            pole_deg: POLE_DEG,
            dn: NormalDerivative::Analytic,
        })
    }
}

/// Pixels left out of every figure: a corner of the pixel sees past the horizon (so
/// some of its samples may miss the plane), or its kernel is unbounded (a neighbouring
/// pixel's ray misses). Fixed by the camera, not by the samples drawn, so that the set
/// of pixels counted does not change as the reference refines.
pub fn horizon(cam: &Perspective, p: &Prepared) -> Vec<bool> {
    use rayon::prelude::*;
    let (mw, mh) = (p.map.width, p.map.height);
    let mut out = vec![false; cam.width * cam.height];
    out.par_chunks_mut(cam.width.max(1))
        .enumerate()
        .for_each(|(py, row)| {
            for (px, o) in row.iter_mut().enumerate() {
                let (x, y) = (px as f32, py as f32);
                // The corners of the pixel filter's support (the plane's horizon is a
                // line in the image: inside them every sample hits).
                let (lo, hi) = cam.pixel_filter.support();
                let corner_misses = [(lo, lo), (hi, lo), (lo, hi), (hi, hi)]
                    .iter()
                    .any(|(dx, dy)| cam.hit(x + dx, y + dy, mw, mh).is_none());
                let unbounded = !kernel_bounded(cam, x + 0.5, y + 0.5, mw, mh);
                *o = corner_misses || unbounded;
            }
        });
    out
}

/// The pixel reference so far.
#[derive(Clone)]
pub struct Accum {
    pub key: RefKey,
    /// Per half: the sum over batches of the batch's half-mean times its samples.
    sum_a: Planes,
    sum_b: Planes,
    /// Samples per pixel in each half.
    half: usize,
    pub batches: u32,
    /// G = (a + b) / 2 with V = (a - b)^2 / 4.
    pub image: Noisy,
    pub horizon: Vec<bool>,
    pub mask: Vec<bool>,
    /// Relative standard error of G over the pixels off the horizon.
    pub rel_std_error: f64,
    /// On a shape: the sums of P0's halves, as `sum_a` and `sum_b`.
    sum0: Option<(Planes, Planes)>,
    /// On a shape: the geometric part, rel_rmse(P0 vs P) debiased, over the pixels
    /// counted.
    pub geometric: Option<f64>,
    /// Time spent on the batches so far.
    pub seconds: f64,
    pub last_batch_seconds: f64,
}

impl Accum {
    /// Samples per pixel (both halves).
    pub fn spp(&self) -> usize {
        2 * self.half
    }

    /// Whether to stop: the target reached (after [`MIN_SPP`]) or the cap.
    pub fn done(&self, target: f64, cap: usize) -> bool {
        self.spp() >= cap || (self.spp() >= MIN_SPP && self.rel_std_error <= target)
    }

    /// Where it stands towards stopping, 0..=1: the samples so far over those the target
    /// needs (the error falls as 1/sqrt(spp)), or the cap if that comes first.
    pub fn progress(&self, target: f64, cap: usize) -> f32 {
        if self.done(target, cap) {
            return 1.0;
        }
        let spp = self.spp() as f64;
        let needed = if target > 0.0 {
            spp * (self.rel_std_error / target).powi(2)
        } else {
            f64::INFINITY
        };
        (spp / needed.max(MIN_SPP as f64).min(cap as f64)).clamp(0.0, 1.0) as f32
    }
}

/// Samples per half of batch `k` for `pixels` pixels, `done` samples per half already
/// taken, at most `cap` per pixel in all.
fn batch_half(k: u32, pixels: usize, done: usize, cap: usize) -> usize {
    let grow = 4usize << k.min(16);
    let budget = (BATCH_SAMPLES / (2 * pixels.max(1))).max(1);
    let left = (cap / 2).saturating_sub(done).max(1);
    grow.min(budget).min(left)
}

/// The reference after one more batch (the first when `prev` is None).
pub fn add_batch(prev: Option<&Accum>, p: &Prepared, key: &RefKey, cap: usize) -> Accum {
    let t = Instant::now();
    let cam = &key.cam;
    let k = prev.map_or(0, |a| a.batches);
    let done = prev.map_or(0, |a| a.half);
    let mut h = batch_half(k, cam.width * cam.height, done, cap);
    let seed = |part: u64| {
        SEED ^ (u64::from(k) + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15)
            ^ (part + 1).wrapping_mul(0xD1B5_4A32_D192_ED03)
    };
    let (a, b, centred, edge) = match key.view() {
        None => (
            render::supersampled_perspective(p, &key.shading, cam, h, seed(0)),
            render::supersampled_perspective(p, &key.shading, cam, h, seed(1)),
            None,
            None,
        ),
        Some(view) => {
            h = crate::app::jobs::shape::batch_samples(h);
            let s = crate::app::jobs::shape::batch(p, &key.shading, &view, h, (seed(0), seed(1)));
            (s.a, s.b, Some((s.a0, s.b0)), Some(s.edge))
        }
    };
    let add = |sum: Option<&Planes>, x: &Planes| {
        let mut s = sum
            .cloned()
            .unwrap_or_else(|| Planes::new(x.width, x.height, 3));
        for (s, v) in s.data.iter_mut().zip(&x.data) {
            *s += v * h as f32;
        }
        s
    };
    let sum_a = add(prev.map(|a| &a.sum_a), &a);
    let sum_b = add(prev.map(|a| &a.sum_b), &b);
    let half = done + h;
    let mean = |s: &Planes| {
        let mut m = s.clone();
        m.data.iter_mut().for_each(|v| *v /= half as f32);
        m
    };
    let image = Noisy::from_halves(&mean(&sum_a), &mean(&sum_b));
    let horizon = match (prev, edge) {
        // On a shape: an edge pixel in any batch stays one.
        (Some(a), Some(e)) => a.horizon.iter().zip(&e).map(|(x, y)| *x || *y).collect(),
        (None, Some(e)) => e,
        (Some(a), None) => a.horizon.clone(),
        (None, None) => horizon(cam, p),
    };
    let mask: Vec<bool> = horizon.iter().map(|h| !h).collect();
    let rel_std_error = image.rel_std_error(Some(&mask));
    let sum0 = centred.map(|(a0, b0)| {
        let prev0 = prev.and_then(|a| a.sum0.as_ref());
        (add(prev0.map(|s| &s.0), &a0), add(prev0.map(|s| &s.1), &b0))
    });
    let geometric = sum0.as_ref().map(|(s0a, s0b)| {
        crate::app::jobs::shape::geometric_part(
            &mean(&sum_a),
            &mean(&sum_b),
            &mean(s0a),
            &mean(s0b),
            &mask,
        )
    });
    let secs = t.elapsed().as_secs_f64();
    Accum {
        key: key.clone(),
        sum_a,
        sum_b,
        half,
        batches: k + 1,
        image,
        horizon,
        mask,
        rel_std_error,
        sum0,
        geometric,
        seconds: prev.map_or(0.0, |a| a.seconds) + secs,
        last_batch_seconds: secs,
    }
}

/// What the methods' figures are measured against besides the pixel reference, made
/// once per view by the render job: the footprint-matched reference of the kernel.
pub struct ViewBase {
    /// The render camera, with its anisotropy.
    pub cam: Perspective,
    /// The shape it is of (None: the plane).
    pub shape: Option<Shape>,
    pub footprint: Noisy,
    pub seconds: f64,
}

pub fn view_base(p: &Prepared, s: &Shading, cam: &Perspective) -> ViewBase {
    let t = Instant::now();
    let footprint = ndfscope_core::measure::reference::footprint_reference(
        p,
        s,
        cam,
        cam.aniso,
        FOOTPRINT_SPP,
        SEED,
    );
    ViewBase {
        cam: *cam,
        shape: None,
        footprint,
        seconds: t.elapsed().as_secs_f64(),
    }
}

/// [`view_base`] on a shape: the footprint-matched reference of the methods' kernel at
/// each pixel's centre hit, in the frame there.
pub fn shape_view_base(p: &Prepared, s: &Shading, view: &ShapeView) -> ViewBase {
    let t = Instant::now();
    let footprint =
        ndfscope_core::measure::curved::shape_footprint_reference(p, s, view, FOOTPRINT_SPP, SEED);
    ViewBase {
        cam: view.cam,
        shape: Some(view.shape.clone()),
        footprint,
        seconds: t.elapsed().as_secs_f64(),
    }
}

/// One method pane's figures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaneFigures {
    pub source: Source,
    /// Debiased relative RMSE against the pixel reference.
    pub total: f64,
    /// Debiased relative RMSE against the footprint-matched reference of its kernel.
    pub ndf: f64,
}

/// The figures of the view at one state of the reference.
#[derive(Clone, Debug, PartialEq)]
pub struct Figures {
    /// The kernel's anisotropy and lookup.
    pub aniso: u32,
    pub lookup: ndfscope_core::render::Lookup,
    /// Debiased error of the footprint-matched reference against the pixel reference:
    /// what the kernel alone costs.
    pub footprint: f64,
    pub footprint_rel_std_error: f64,
    /// Time the footprint-matched reference took.
    pub footprint_seconds: f64,
    pub horizon_pixels: usize,
    pub methods: Vec<PaneFigures>,
}

impl Figures {
    pub fn of(&self, src: Source) -> Option<PaneFigures> {
        self.methods.iter().find(|m| m.source == src).copied()
    }
}

/// What the pane display reads besides the figures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Look {
    pub exposure: f32,
    pub heat_scale: f32,
}

/// The methods' CPU images at the view's camera.
pub type MethodImages = Vec<(Source, Arc<Planes>)>;

pub struct ConvergeRequest {
    pub prepared: Arc<Prepared>,
    pub key: RefKey,
    pub prev: Option<Arc<Accum>>,
    /// Add a batch (else only measure again, e.g. for new method images).
    pub add: bool,
    pub cap: usize,
    /// The methods' images and the footprint-matched reference at the same camera,
    /// with the generation of the render they came from.
    pub base: Option<(u64, Arc<ViewBase>, MethodImages)>,
    pub look: Look,
}

/// One state of the converging reference, measured and ready to show.
pub struct Shown {
    pub accum: Arc<Accum>,
    pub figures: Option<Figures>,
    /// The render generation the figures came from.
    pub base_generation: Option<u64>,
    pub look: Look,
    pub radiance: ColorImage,
    /// Per method: the heatmaps of the total and the NDF error.
    pub heat: Vec<(Source, ColorImage, ColorImage)>,
}

fn heat_image(reference: &Planes, img: &Planes, scale: f32) -> ColorImage {
    let err = metrics::signed_error(reference, img);
    let rgb = color::error_heatmap(&err, scale);
    ColorImage::from_rgb([img.width, img.height], &rgb)
}

/// The converging job: one more batch (if asked) and the figures.
pub fn converge(q: ConvergeRequest, token: &Token) -> Option<Result<Shown, String>> {
    let accum = match (&q.prev, q.add) {
        (Some(a), false) => a.clone(),
        (prev, _) => {
            match guarded("reference", || {
                add_batch(prev.as_deref(), &q.prepared, &q.key, q.cap)
            }) {
                Ok(a) => Arc::new(a),
                Err(e) => return Some(Err(e)),
            }
        }
    };
    if token.superseded() {
        return None;
    }
    let g = &accum.image.mean;
    let peak = g.data.iter().fold(0.0f32, |m, &v| m.max(v)).max(1e-12);
    let scale = q.look.heat_scale * peak;
    let cam = &q.key.cam;
    let mut figures = None;
    let mut heat = Vec::new();
    let mut base_generation = None;
    if let Some((generation, base, images)) = &q.base
        && base.cam.width == cam.width
        && base.cam.height == cam.height
        && base.cam.reference_camera() == *cam
        && base.shape == q.key.shape
    {
        let mask = &accum.mask;
        let fp = &base.footprint;
        let footprint = debiased_rel_rmse(fp, &accum.image, Some(mask));
        let mut methods = Vec::new();
        for (src, img) in images {
            if (img.width, img.height) != (cam.width, cam.height) {
                continue;
            }
            let f = split::method_figures("", img, 0.0, &accum.image, fp, mask, &[]);
            methods.push(PaneFigures {
                source: *src,
                total: f.rel_rmse,
                ndf: f.rel_rmse_ndf,
            });
            heat.push((
                *src,
                heat_image(g, img, scale),
                heat_image(&fp.mean, img, scale),
            ));
        }
        figures = Some(Figures {
            aniso: base.cam.aniso,
            lookup: base.cam.lookup,
            footprint: footprint.rel_rmse,
            footprint_rel_std_error: fp.rel_std_error(Some(mask)),
            footprint_seconds: base.seconds,
            horizon_pixels: accum.horizon.iter().filter(|h| **h).count(),
            methods,
        });
        base_generation = Some(*generation);
    }
    let rgb = color::tonemap_rgb(&g.data, q.look.exposure);
    Some(Ok(Shown {
        radiance: ColorImage::from_rgb([g.width, g.height], &rgb),
        accum,
        figures,
        base_generation,
        look: q.look,
        heat,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn setup() -> (Prepared, RefKey) {
        let p = Prepared::new(
            ndfscope_core::map::open("builtin:bumps@64x64", &Default::default()).unwrap(),
        );
        let cam = Perspective {
            width: 48,
            height: 32,
            elevation_deg: 15.0,
            ..Perspective::default()
        };
        (p, RefKey::new(DataId::fresh(), Shading::default(), cam))
    }

    /// The accumulated halves are unbiased: the mean of the batches equals a reference
    /// computed by the core at the same total of samples within its standard error, and
    /// the standard error falls as 1/sqrt(spp) (from 8 to 8 + 16 + 32 = 56 samples per
    /// pixel it should drop by sqrt(56 / 8) = 2.65; allowed 1.8 to 3.6: the estimate
    /// (a - b)^2 / 4 from 4 samples a half misses some of the rare bright samples of a
    /// sharp highlight, and a stratified estimate need not follow 1/sqrt(N) exactly).
    #[test]
    fn batches_accumulate_and_the_error_falls() {
        let (p, key) = setup();
        let a1 = add_batch(None, &p, &key, 16384);
        assert_eq!(a1.spp(), 8);
        let a2 = add_batch(Some(&a1), &p, &key, 16384);
        let a3 = add_batch(Some(&a2), &p, &key, 16384);
        assert_eq!((a2.spp(), a3.spp()), (24, 56));
        let ratio = a1.rel_std_error / a3.rel_std_error;
        assert!(ratio > 1.8 && ratio < 3.6, "{ratio}");
        // Against an independent 4096-spp supersampling, the debiased error of the
        // 56-spp mean is zero within its noise: at most 3 times its standard error.
        let fine = render::supersampled_perspective(&p, &key.shading, &key.cam, 4096, 99);
        let d = debiased_rel_rmse(&Noisy::exact(fine), &a3.image, Some(&a3.mask));
        assert!(
            d.rel_rmse < 3.0 * a3.rel_std_error,
            "{d:?} {}",
            a3.rel_std_error
        );
        // The cap holds, and the horizon is the top rows only.
        let capped = add_batch(Some(&a3), &p, &key, 60);
        assert_eq!(capped.spp(), 60);
        assert!(capped.done(0.0, 60));
        assert!(a3.horizon.iter().any(|h| *h) && !a3.horizon[a3.horizon.len() - 1]);
    }

    /// The schedule is fixed: the same view gives the same reference.
    #[test]
    fn the_same_view_gives_the_same_reference() {
        let (p, key) = setup();
        let a = add_batch(Some(&add_batch(None, &p, &key, 100)), &p, &key, 100);
        let b = add_batch(Some(&add_batch(None, &p, &key, 100)), &p, &key, 100);
        assert_eq!(a.image.mean.data, b.image.mean.data);
        assert_eq!(a.rel_std_error, b.rel_std_error);
    }

    #[test]
    fn batches_stay_within_the_budget() {
        assert_eq!(batch_half(0, 1000, 0, 16384), 4);
        assert_eq!(batch_half(3, 1000, 0, 16384), 32);
        let big = batch_half(20, 256 * 192, 0, 16384);
        assert!(2 * big * 256 * 192 <= BATCH_SAMPLES && big >= 8);
        assert_eq!(batch_half(20, 10, 8190, 16384), 2);
    }
}
