//! The base lobes of the shading model (MATH.md, "One normal's shading") and their
//! Funk-Hecke coefficients.

use glam::Vec3;
use std::f32::consts::PI;

/// Normalised Blinn-Phong specular lobe, a density over h:
/// `s(n, h) = (alpha + 1) / (2 pi) * max(0, n.h)^alpha`.
#[inline]
pub fn blinn_phong(n_dot_h: f32, alpha: f32) -> f32 {
    if n_dot_h <= 0.0 {
        0.0
    } else {
        (alpha + 1.0) / (2.0 * PI) * n_dot_h.powf(alpha)
    }
}

/// Lambertian term `d(n, l) = max(0, n.l) / pi`.
#[inline]
pub fn lambert(n_dot_l: f32) -> f32 {
    n_dot_l.max(0.0) / PI
}

/// Half vector of a light and a view direction.
#[inline]
pub fn half_vector(l: Vec3, v: Vec3) -> Vec3 {
    (l + v).normalize_or(Vec3::Z)
}

/// Funk-Hecke coefficients `lambda_l = 2 pi int_{-1}^{1} k(t) P_l(t) dt`, l = 0..=order,
/// of the clamped cosine-power kernel `k(t) = (a + 1)/(2 pi) max(0, t)^a`.
///
/// Exact, by the recurrence `lambda_l = lambda_(l-2) (a - l + 2) / (a + l + 1)` with
/// `lambda_0 = 1`, `lambda_1 = (a + 1)/(a + 2)` (from `int_0^1 t^a P_l(t) dt`).
/// With `a = 1` the kernel is `max(0, t)/pi`, the diffuse term: 1, 2/3, 1/4, 0, -1/24, ...
pub fn cosine_power_lambdas(a: f64, order: usize) -> Vec<f64> {
    let mut out = Vec::with_capacity(order + 1);
    for l in 0..=order {
        let v = match l {
            0 => 1.0,
            1 => (a + 1.0) / (a + 2.0),
            _ => out[l - 2] * (a - l as f64 + 2.0) / (a + l as f64 + 1.0),
        };
        out.push(v);
    }
    out
}

/// Funk-Hecke coefficients of the specular lobe of exponent `alpha`.
pub fn specular_lambdas(alpha: f32, order: usize) -> Vec<f64> {
    cosine_power_lambdas(alpha as f64, order)
}

/// Funk-Hecke coefficients of the diffuse term `max(0, t) / pi`.
pub fn diffuse_lambdas(order: usize) -> Vec<f64> {
    cosine_power_lambdas(1.0, order)
}

/// Normalised vMF density `kappa / (4 pi sinh kappa) exp(kappa mu.n)`, written stably as
/// `kappa / (2 pi (1 - exp(-2 kappa))) exp(kappa (mu.n - 1))`.
#[inline]
pub fn vmf_density(mu_dot_n: f32, kappa: f32) -> f32 {
    if kappa < 1e-4 {
        return 1.0 / (4.0 * PI);
    }
    let k = kappa as f64;
    let norm = k / (2.0 * std::f64::consts::PI * (-(-2.0 * k).exp_m1()));
    (norm * (k * (mu_dot_n as f64 - 1.0)).exp()) as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_lambdas_alpha_10() {
        // MATH.md: lambda_1 = 0.9167, lambda_2 = 0.7692, lambda_4 = 0.4103 at alpha = 10.
        let l = specular_lambdas(10.0, 4);
        assert!((l[1] - 0.9167).abs() < 5e-5);
        assert!((l[2] - 0.7692).abs() < 5e-5);
        assert!((l[4] - 0.4103).abs() < 5e-5);
    }

    #[test]
    fn diffuse_lambdas_known() {
        let l = diffuse_lambdas(6);
        let want = [1.0, 2.0 / 3.0, 0.25, 0.0, -1.0 / 24.0, 0.0, 1.0 / 64.0];
        for (a, b) in l.iter().zip(want) {
            assert!((a - b).abs() < 1e-12, "{a} vs {b}");
        }
    }

    #[test]
    fn lambdas_match_quadrature() {
        // Independent check of the recurrence: 2 pi int k(t) P_l(t) dt by a fine midpoint rule.
        for &a in &[3.0f64, 20.0, 77.5] {
            let lam = cosine_power_lambdas(a, 8);
            let n = 400_000;
            for (l, want) in lam.iter().enumerate() {
                let mut s = 0.0;
                for i in 0..n {
                    let t = (i as f64 + 0.5) / n as f64;
                    s += (a + 1.0) * t.powf(a) * legendre(l, t);
                }
                s /= n as f64;
                assert!((s - want).abs() < 1e-6, "a {a} l {l}: {s} vs {want}");
            }
        }
    }

    fn legendre(l: usize, x: f64) -> f64 {
        let (mut p0, mut p1) = (1.0, x);
        if l == 0 {
            return 1.0;
        }
        for k in 1..l {
            let p2 = ((2 * k + 1) as f64 * x * p1 - k as f64 * p0) / (k + 1) as f64;
            p0 = p1;
            p1 = p2;
        }
        p1
    }

    #[test]
    fn vmf_density_integrates_to_one() {
        for &k in &[0.5f32, 10.0, 300.0] {
            // int over sphere = 2 pi int_{-1}^{1} f(t) dt
            let n = 200_000;
            let mut s = 0.0f64;
            for i in 0..n {
                let t = -1.0 + 2.0 * (i as f64 + 0.5) / n as f64;
                s += vmf_density(t as f32, k) as f64;
            }
            s *= 2.0 * std::f64::consts::PI * 2.0 / n as f64;
            assert!((s - 1.0).abs() < 2e-3, "kappa {k}: {s}");
        }
    }
}
