//! The perspective view's figures (MATH.md, "Perspective view: the references and the
//! split of the error", "Supersampling's cost curve and the equivalent spp"): a pixel
//! reference converged as far as asked, the footprint-matched reference of the methods'
//! kernel, and per method its total error (against the pixel reference) and NDF error
//! (against the footprint-matched reference), all debiased for the references' noise
//! and over the pixels off the horizon; then supersampling's cost curve and each
//! method's equivalent spp and speedup, on the CPU renderer.

use crate::measure::cost_curve::{self, CostPoint, Equivalent};
use crate::measure::noisy::{Noisy, debiased_rel_rmse};
use crate::measure::reference::{self, PixelReference};
use crate::methods::Baked;
use crate::planes::Planes;
use crate::render::{self, Prepared};
use crate::{lobes::Shading, render::Perspective};
use web_time::Instant;

/// What to compute.
#[derive(Clone, Copy, Debug)]
pub struct SplitOptions {
    /// Samples per pixel of the pixel reference (at most; see `converge`).
    pub spp: usize,
    /// Stop refining the reference once its relative standard error is at most this
    /// (the reference starts at 64 spp and doubles up to `spp`). None: `spp` at once.
    pub converge: Option<f64>,
    /// Samples per pixel of the sampled footprint-matched reference.
    pub footprint_spp: usize,
    pub seed: u64,
    /// Measure supersampling's cost curve (N = 1, 2, 4, ... < the reference's spp).
    pub cost_curve: bool,
}

/// The reference's own figures.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct ReferenceFigures {
    pub spp: usize,
    pub rel_std_error: f64,
    pub seconds: f64,
}

/// One method's figures.
#[derive(Clone, Debug, serde::Serialize)]
pub struct MethodFigures {
    pub id: &'static str,
    /// Debiased total error against the pixel reference.
    pub rel_rmse: f64,
    /// Debiased error against the footprint-matched reference of its own kernel.
    pub rel_rmse_ndf: f64,
    /// Render time of the method's image (the bake is not counted: it is done once).
    pub seconds: f64,
    pub equivalent: Option<Equivalent>,
}

/// Everything [`split`] measures.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Figures {
    pub reference: ReferenceFigures,
    /// Debiased error of the footprint-matched reference against the pixel reference.
    pub footprint_rel_rmse: f64,
    pub footprint_rel_std_error: f64,
    pub horizon_pixels: usize,
    pub methods: Vec<MethodFigures>,
    pub supersampling: Vec<CostPoint>,
}

/// One method's figures from its image and render time: the debiased total error
/// against the pixel reference `pixel`, the NDF error against the footprint-matched
/// reference `fp`, both over `mask`, and its place on the cost curve.
pub fn method_figures(
    id: &'static str,
    img: &Planes,
    seconds: f64,
    pixel: &Noisy,
    fp: &Noisy,
    mask: &[bool],
    curve: &[CostPoint],
) -> MethodFigures {
    let m = Noisy::exact(img.clone());
    let total = debiased_rel_rmse(&m, pixel, Some(mask)).rel_rmse;
    let ndf = debiased_rel_rmse(&m, fp, Some(mask)).rel_rmse;
    MethodFigures {
        id,
        rel_rmse: total,
        rel_rmse_ndf: ndf,
        seconds,
        equivalent: cost_curve::equivalent(curve, total, seconds),
    }
}

/// Supersampling's cost curve against the pixel reference: N = 1, 2, 4, ... below its
/// sample count, each a fresh render (other seeds) timed on this renderer.
pub fn supersampling_curve(
    p: &Prepared,
    s: &Shading,
    cam: &Perspective,
    pixel: &PixelReference,
    seed: u64,
    progress: &dyn Fn(&str),
) -> Vec<CostPoint> {
    let mask = pixel.mask();
    let mut curve = Vec::new();
    let mut n = 1;
    while n < pixel.spp {
        progress(&format!("supersampling at {n} spp"));
        let t = Instant::now();
        let img = render::supersampled_perspective(p, s, cam, n, seed ^ (0xC0FFEE + n as u64));
        let seconds = t.elapsed().as_secs_f64();
        let e = debiased_rel_rmse(&Noisy::exact(img), &pixel.image, Some(&mask));
        curve.push(CostPoint {
            spp: n,
            rel_rmse: e.rel_rmse,
            seconds,
        });
        n *= 2;
    }
    curve
}

/// The pixel reference, refined by doubling until `converge` or `spp` is reached: each
/// round adds an independent run of as many samples as it has (another seed), halves
/// combined with halves, so the noise estimate stays unbiased.
pub fn converged_reference(
    p: &Prepared,
    s: &Shading,
    cam: &Perspective,
    o: &SplitOptions,
    progress: &dyn Fn(usize, f64),
) -> PixelReference {
    let cap = o.spp.max(2);
    let start = if o.converge.is_some() {
        cap.min(64)
    } else {
        cap
    };
    let mut r = reference::pixel_reference(p, s, cam, start, o.seed);
    let mut round = 1u64;
    while let Some(target) = o.converge {
        let mask = r.mask();
        let e = r.image.rel_std_error(Some(&mask));
        progress(r.spp, e);
        if e <= target || r.spp * 2 > cap {
            break;
        }
        let more = reference::pixel_reference(p, s, cam, r.spp, o.seed.wrapping_add(round * 7919));
        round += 1;
        // Two equal runs: the mean of their means; each half is the mean of two halves.
        let mut mean = r.image.mean.clone();
        let mut var = r.image.variance.clone();
        for i in 0..mean.data.len() {
            mean.data[i] = 0.5 * (r.image.mean.data[i] + more.image.mean.data[i]);
            var.data[i] = 0.25 * (r.image.variance.data[i] + more.image.variance.data[i]);
        }
        let horizon = r
            .horizon
            .iter()
            .zip(&more.horizon)
            .map(|(a, b)| *a || *b)
            .collect();
        r = PixelReference {
            image: Noisy {
                mean,
                variance: var,
            },
            horizon,
            spp: r.spp * 2,
        };
    }
    r
}

#[allow(clippy::too_many_arguments)]
/// The figures of every bake in `bakes` on the perspective view `cam` with anisotropy
/// `aniso` (the kernel of the footprint-matched reference; the methods' images are
/// rendered by `render_method`, which must use the same kernel).
pub fn split(
    p: &Prepared,
    s: &Shading,
    cam: &Perspective,
    aniso: u32,
    bakes: &[&Baked],
    render_method: &dyn Fn(&Baked) -> Planes,
    o: &SplitOptions,
    progress: &dyn Fn(&str),
) -> (Figures, Noisy, Vec<Planes>) {
    let t = Instant::now();
    let pixel = converged_reference(p, s, cam, o, &|spp, e| {
        progress(&format!(
            "reference {spp} spp, relative standard error {e:.4}"
        ))
    });
    let ref_secs = t.elapsed().as_secs_f64();
    let mask = pixel.mask();
    progress("footprint-matched reference");
    let fp = reference::footprint_reference(p, s, cam, aniso, o.footprint_spp, o.seed ^ 0xF00D);
    let footprint = debiased_rel_rmse(&fp, &pixel.image, Some(&mask));
    let curve = if o.cost_curve {
        supersampling_curve(p, s, cam, &pixel, o.seed, progress)
    } else {
        Vec::new()
    };
    let mut methods = Vec::new();
    let mut images = Vec::new();
    for b in bakes {
        let id = b.method.info().id;
        progress(&format!("rendering {id}"));
        let t = Instant::now();
        let img = render_method(b);
        let seconds = t.elapsed().as_secs_f64();
        methods.push(method_figures(
            id,
            &img,
            seconds,
            &pixel.image,
            &fp,
            &mask,
            &curve,
        ));
        images.push(img);
    }
    let figures = Figures {
        reference: ReferenceFigures {
            spp: pixel.spp,
            rel_std_error: pixel.image.rel_std_error(Some(&mask)),
            seconds: ref_secs,
        },
        footprint_rel_rmse: footprint.rel_rmse,
        footprint_rel_std_error: fp.rel_std_error(Some(&mask)),
        horizon_pixels: pixel.horizon_pixels(),
        methods,
        supersampling: curve,
    };
    (figures, pixel.image, images)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::methods::{METHODS, MethodSettings};

    /// The figures do not depend on the reference's sample count: at a grazing angle
    /// (elevation 15, alpha 128, where a 64-spp reference alone is tens of percent off),
    /// runs at 64 and 1024 spp with other seeds (and footprint-matched references of
    /// 1024 samples, other seeds) agree on every method's NDF error and on the footprint
    /// error within 0.02, and on every method's total error within 0.025.
    #[test]
    fn figures_agree_at_64_and_1024_spp() {
        let p =
            Prepared::new(crate::map::open("builtin:bumps@128x128", &Default::default()).unwrap());
        let s = Shading {
            alpha: 128.0,
            ..Shading::default()
        };
        let cam = Perspective {
            width: 64,
            height: 40,
            elevation_deg: 15.0,
            distance: 3.0,
            ..Perspective::default()
        };
        let bakes: Vec<Baked> = METHODS
            .iter()
            .map(|e| p.bake(e.build(&MethodSettings::default()), &|_| {}))
            .collect();
        let refs: Vec<&Baked> = bakes.iter().collect();
        let run = |spp: usize, seed: u64| {
            let o = SplitOptions {
                spp,
                converge: None,
                footprint_spp: 1024,
                seed,
                cost_curve: false,
            };
            split(
                &p,
                &s,
                &cam,
                1,
                &refs,
                &|b| render::method_perspective(&p, b, &s, &cam),
                &o,
                &|_| {},
            )
            .0
        };
        let (lo, hi) = (run(64, 1), run(1024, 2));
        assert!(lo.reference.rel_std_error > 4.0 * hi.reference.rel_std_error * 0.85);
        assert!(
            (lo.footprint_rel_rmse - hi.footprint_rel_rmse).abs() < 0.02,
            "{lo:?} {hi:?}"
        );
        // A method whose NDF error is small (vmf, vmf-aniso) has the footprint's error as
        // its total, so its totals differ as the footprint figures do (0.019 here, held
        // to 0.02 above) and a little more: measured 0.0199 (vmf) and 0.0209 (vmf-aniso)
        // at these seeds, every other method within 0.016. The totals get 0.025.
        for (a, b) in lo.methods.iter().zip(&hi.methods) {
            assert!(
                (a.rel_rmse - b.rel_rmse).abs() < 0.025,
                "{}: {a:?} {b:?}",
                a.id
            );
            assert!(
                (a.rel_rmse_ndf - b.rel_rmse_ndf).abs() < 0.02,
                "{}: {a:?} {b:?}",
                a.id
            );
        }
        println!("{hi:#?}");
    }
}
