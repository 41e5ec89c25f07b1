//! Errors against a noisy reference, corrected for its noise (MATH.md, "Perspective view:
//! the references and the split of the error").
//!
//! A supersampled reference G estimates the pixel reference P with noise. Its N samples
//! are split into two independent stratified halves a and b; G = (a + b) / 2 and the
//! variance of G_p is estimated by V_p = (a_p - b_p)^2 / 4 (unbiased for stratified
//! sampling, unlike s^2 / N). Since E[(m - G)^2] = (m - P)^2 + Var G, the debiased error
//!   MSE = max(0, mean_p[(m_p - G_p)^2 - V_p - W_p]),  RMS^2 = mean_p[G_p^2 - V_p]
//! is unbiased however few samples G has (W_p is the variance of m when m is itself a
//! Monte Carlo estimate, as a footprint-matched reference may be; 0 otherwise).
//! Pixels outside `mask` (the horizon) are left out of every sum.

use crate::planes::Planes;

/// A Monte Carlo image with its per-pixel, per-channel variance estimate.
#[derive(Clone, Debug)]
pub struct Noisy {
    /// G = (a + b) / 2.
    pub mean: Planes,
    /// V = (a - b)^2 / 4, per pixel and channel.
    pub variance: Planes,
}

impl Noisy {
    /// From two independent halves of the samples (equal counts).
    pub fn from_halves(a: &Planes, b: &Planes) -> Noisy {
        assert_eq!(
            (a.width, a.height, a.channels),
            (b.width, b.height, b.channels)
        );
        let mut mean = a.clone();
        let mut variance = a.clone();
        for ((m, v), (&x, &y)) in mean
            .data
            .iter_mut()
            .zip(variance.data.iter_mut())
            .zip(a.data.iter().zip(&b.data))
        {
            *m = 0.5 * (x + y);
            *v = 0.25 * (x - y) * (x - y);
        }
        Noisy { mean, variance }
    }

    /// An exact image (no noise).
    pub fn exact(img: Planes) -> Noisy {
        let variance = Planes::new(img.width, img.height, img.channels);
        Noisy {
            mean: img,
            variance,
        }
    }

    /// The reference's relative standard error, sqrt(mean V) / RMS(G), over `mask`.
    pub fn rel_std_error(&self, mask: Option<&[bool]>) -> f64 {
        let (mut sv, mut sg2) = (0.0f64, 0.0f64);
        for_each(&self.mean, mask, |i| {
            sv += self.variance.data[i] as f64;
            let g = self.mean.data[i] as f64;
            sg2 += g * g;
        });
        if sg2 > 0.0 { (sv / sg2).sqrt() } else { 0.0 }
    }
}

/// Visit every value index of `img` whose pixel is in `mask` (all when None).
fn for_each(img: &Planes, mask: Option<&[bool]>, mut f: impl FnMut(usize)) {
    let c = img.channels;
    for p in 0..img.width * img.height {
        if mask.is_none_or(|m| m[p]) {
            for i in p * c..(p + 1) * c {
                f(i);
            }
        }
    }
}

/// A debiased error figure.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Debiased {
    /// sqrt(max(0, mean[(m - G)^2 - V - W]) / mean[G^2 - V]).
    pub rel_rmse: f64,
    /// The same without the correction, for comparison: sqrt(mean (m - G)^2 / mean G^2).
    pub rel_rmse_raw: f64,
    /// Pixels counted.
    pub pixels: usize,
}

/// The debiased relative RMSE of `m` against the noisy reference `g`, over `mask`.
pub fn debiased_rel_rmse(m: &Noisy, g: &Noisy, mask: Option<&[bool]>) -> Debiased {
    assert_eq!(
        (m.mean.width, m.mean.height, m.mean.channels),
        (g.mean.width, g.mean.height, g.mean.channels)
    );
    // Sums of (m - G)^2, Var m, G^2 and Var G.
    let (mut se, mut smv, mut sg2, mut sgv) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let mut values = 0usize;
    for_each(&g.mean, mask, |i| {
        let (x, y) = (m.mean.data[i] as f64, g.mean.data[i] as f64);
        se += (x - y) * (x - y);
        smv += m.variance.data[i] as f64;
        sg2 += y * y;
        sgv += g.variance.data[i] as f64;
        values += 1;
    });
    let pixels = values / g.mean.channels.max(1);
    let rms2 = (sg2 - sgv).max(0.0);
    let mse = (se - sgv - smv).max(0.0);
    let ratio = |a: f64, b: f64| {
        if b > 0.0 {
            (a / b).sqrt()
        } else if a == 0.0 {
            0.0
        } else {
            f64::INFINITY
        }
    };
    Debiased {
        rel_rmse: ratio(mse, rms2),
        rel_rmse_raw: ratio(se, sg2),
        pixels,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::Rng;

    /// A smooth image P, an image m = P (1 + e) with a known relative error, and noisy
    /// references of few and many samples made of two halves.
    fn setup(samples: usize, seed: u64) -> (Planes, Planes, Noisy) {
        let (w, h) = (64, 48);
        let mut p = Planes::new(w, h, 3);
        for (i, v) in p.data.iter_mut().enumerate() {
            *v = 1.0 + 0.5 * ((i as f32) * 0.01).sin();
        }
        let mut m = p.clone();
        for (i, v) in m.data.iter_mut().enumerate() {
            *v *= 1.0 + if i % 2 == 0 { 0.1 } else { -0.1 };
        }
        // Each half: the mean of samples/2 draws of P (1 + u), u uniform in [-1, 1]:
        // per-sample relative standard deviation 1/sqrt(3).
        let mut rng = Rng::new(seed);
        let mut half = || {
            let mut img = p.clone();
            for v in img.data.iter_mut() {
                let mut s = 0.0;
                for _ in 0..samples / 2 {
                    s += *v * (1.0 + 2.0 * rng.next_f32() - 1.0);
                }
                *v = s / (samples / 2) as f32;
            }
            img
        };
        let (a, b) = (half(), half());
        (p, m, Noisy::from_halves(&a, &b))
    }

    /// The true relative error of m is 0.1. With 8 samples per pixel the raw figure is
    /// far off (the reference's noise, relative 1/sqrt(24) = 0.2, dominates it); the
    /// debiased one is within 0.01 of 0.1 for 8 and 512 samples alike (3072 pixels x 3
    /// channels average the noise of the correction to about 0.003).
    #[test]
    fn debiasing_removes_the_reference_noise() {
        for (n, seed) in [(8, 1), (512, 2)] {
            let (_, m, g) = setup(n, seed);
            let d = debiased_rel_rmse(&Noisy::exact(m), &g, None);
            assert!((d.rel_rmse - 0.1).abs() < 0.01, "{n} spp: {d:?}");
            if n == 8 {
                assert!(d.rel_rmse_raw > 0.2, "{d:?}");
            }
            let want_se = (1.0f64 / 3.0 / n as f64).sqrt();
            let se = g.rel_std_error(None);
            assert!(
                (se / want_se - 1.0).abs() < 0.05,
                "{n} spp: {se} vs {want_se}"
            );
        }
    }

    #[test]
    fn an_exact_reference_gives_the_plain_figure() {
        let (p, m, _) = setup(2, 3);
        let d = debiased_rel_rmse(&Noisy::exact(m.clone()), &Noisy::exact(p.clone()), None);
        let plain = crate::measure::metrics::compare(&p, &m).rel_rmse;
        assert!((d.rel_rmse - plain).abs() < 1e-12 && (d.rel_rmse_raw - plain).abs() < 1e-12);
        assert_eq!(d.pixels, 64 * 48);
    }

    /// Masked pixels count nowhere: an error put only into them changes nothing.
    #[test]
    fn the_mask_leaves_pixels_out() {
        let (p, m, g) = setup(64, 4);
        let mut mask = vec![true; 64 * 48];
        let mut m2 = m.clone();
        for px in 0..64 {
            mask[px] = false;
            for c in 0..3 {
                m2.data[px * 3 + c] += 100.0;
            }
        }
        let a = debiased_rel_rmse(&Noisy::exact(m), &g, Some(&mask));
        let b = debiased_rel_rmse(&Noisy::exact(m2), &g, Some(&mask));
        assert_eq!(a, b);
        assert_eq!(a.pixels, 64 * 47);
        let _ = p;
    }
}
