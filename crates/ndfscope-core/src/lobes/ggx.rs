//! The GGX base lobe in the glTF convention (MATH.md, "GGX base lobe and roughness
//! maps"): perceptual roughness r in [0, 1], alpha = max(r^2, 0.002) (Filament's
//! minimum), D(t) = alpha^2 / (pi ((alpha^2 - 1) t^2 + 1)^2), and the specular lobe
//! k_alpha(t) = D(t) t for t = n.h > 0 (else 0), a density of microfacet normals per
//! steradian that integrates to 1 over the hemisphere. Its Funk-Hecke coefficients
//! lambda_l(alpha) = 2 pi int_0^1 k_alpha(t) P_l(t) dt are computed by quadrature.

use crate::lobes::sh::legendre_all;
use std::f64::consts::PI;

/// The smallest alpha used (Filament's minimum).
pub const ALPHA_MIN: f32 = 0.002;

/// alpha = max(r^2, 0.002) of perceptual roughness r (clamped to [0, 1]).
pub fn alpha_from_roughness(r: f32) -> f32 {
    let r = if r.is_finite() {
        r.clamp(0.0, 1.0)
    } else {
        1.0
    };
    (r * r).max(ALPHA_MIN)
}

/// GGX distribution D(t) of t = n.h (0 for t <= 0).
pub fn d(t: f32, alpha: f32) -> f32 {
    if t <= 0.0 {
        return 0.0;
    }
    let a2 = alpha * alpha;
    let q = (a2 - 1.0) * t * t + 1.0;
    a2 / (std::f32::consts::PI * q * q)
}

/// The specular lobe k_alpha(t) = D(t) t.
pub fn lobe(t: f32, alpha: f32) -> f32 {
    d(t, alpha) * t.max(0.0)
}

fn lobe_f64(t: f64, alpha: f64) -> f64 {
    if t <= 0.0 {
        return 0.0;
    }
    let a2 = alpha * alpha;
    let q = (a2 - 1.0) * t * t + 1.0;
    a2 / (PI * q * q) * t
}

/// lambda_0..=lambda_order of the GGX lobe of `alpha`. The lobe's width in u = 1 - t is
/// about alpha^2, so [0, 1] in u is cut into intervals growing geometrically from
/// alpha^2 / 64 (and [0, alpha^2 / 64] itself), each integrated by 16-point
/// Gauss-Legendre: lambda_0 comes out 1 to 1e-9 from alpha 0.002 to 1 (tested).
pub fn lambdas(alpha: f32, order: usize) -> Vec<f64> {
    let alpha = (alpha as f64).clamp(ALPHA_MIN as f64, 1.0);
    let (x, w) = crate::lobes::quadrature::gauss_legendre(16);
    let mut cuts = vec![0.0f64];
    let mut u = (alpha * alpha / 64.0).min(0.5);
    while u < 1.0 {
        cuts.push(u);
        u *= 1.5;
    }
    cuts.push(1.0);
    let mut out = vec![0.0; order + 1];
    let mut p = vec![0.0; order + 1];
    for seg in cuts.windows(2) {
        let (a, b) = (seg[0], seg[1]);
        let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
        for (xi, wi) in x.iter().zip(&w) {
            let t = 1.0 - (mid + half * xi);
            let k = lobe_f64(t, alpha) * wi * half;
            legendre_all(order, t, &mut p);
            for (o, pl) in out.iter_mut().zip(&p) {
                *o += 2.0 * PI * k * pl;
            }
        }
    }
    out
}

/// Intervals of [`LambdaTable`] over perceptual roughness [0, 1].
pub const TABLE_STEPS: usize = 2048;

/// lambda_0..=lambda_order of the GGX lobe tabulated over perceptual roughness r in
/// [0, 1] ([`TABLE_STEPS`] intervals, alpha = max(r^2, 0.002) at each node, linear
/// interpolation between nodes): what a bake reads for every texel of a roughness map.
/// The node at the clamp's corner (r = sqrt 0.002) is not a node, so the interval across
/// it interpolates a kink; measured against [`lambdas`] the worst error is below 2e-5
/// up to band 12 (tested).
#[derive(Clone, Debug)]
pub struct LambdaTable {
    order: usize,
    /// (order + 1) values per node.
    values: Vec<f32>,
}

impl LambdaTable {
    pub fn new(order: usize) -> Self {
        let mut values = Vec::with_capacity((TABLE_STEPS + 1) * (order + 1));
        for i in 0..=TABLE_STEPS {
            let r = i as f32 / TABLE_STEPS as f32;
            values.extend(
                lambdas(alpha_from_roughness(r), order)
                    .iter()
                    .map(|&v| v as f32),
            );
        }
        LambdaTable { order, values }
    }

    pub fn order(&self) -> usize {
        self.order
    }

    /// lambda_0..=lambda_order at perceptual roughness `r` (clamped to [0, 1]) into `out`.
    #[inline]
    pub fn at(&self, r: f32, out: &mut [f32]) {
        let n = self.order + 1;
        let t = if r.is_finite() {
            r.clamp(0.0, 1.0)
        } else {
            1.0
        } * TABLE_STEPS as f32;
        let i = (t.floor() as usize).min(TABLE_STEPS - 1);
        let f = t - i as f32;
        let (a, b) = (
            &self.values[i * n..(i + 1) * n],
            &self.values[(i + 1) * n..(i + 2) * n],
        );
        for ((o, x), y) in out.iter_mut().zip(a).zip(b) {
            *o = x + f * (y - x);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lobe_is_a_density_for_every_roughness() {
        for a in [0.002f32, 0.01, 0.09, 0.3, 0.7, 1.0] {
            let l = lambdas(a, 4);
            assert!((l[0] - 1.0).abs() < 1e-9, "alpha {a}: lambda_0 = {}", l[0]);
        }
    }

    /// At alpha = 1, D = 1/pi and the lobe is the clamped cosine over pi: MATH.md's
    /// diffuse coefficients 1, 2/3, 1/4, 0, -1/24, 0, 1/64.
    #[test]
    fn alpha_one_is_the_clamped_cosine() {
        let l = lambdas(1.0, 6);
        let want = [1.0, 2.0 / 3.0, 0.25, 0.0, -1.0 / 24.0, 0.0, 1.0 / 64.0];
        for (i, (a, b)) in l.iter().zip(want).enumerate() {
            assert!((a - b).abs() < 1e-9, "lambda_{i}: {a} vs {b}");
        }
    }

    /// A sharp lobe is nearly a delta: lambda_l(alpha) -> P_l(1) = 1. GGX's long tails
    /// keep it from a Gaussian's l(l+1) alpha^2 / 2: measured 1 - lambda_12 = 1.3e-3 at
    /// alpha 0.002, so 2e-3 is allowed up to band 12. The coefficients fall with l.
    #[test]
    fn sharp_lobes_keep_every_band() {
        let l = lambdas(0.002, 12);
        assert!(l.iter().all(|v| (1.0 - v).abs() < 2e-3), "{l:?}");
        let l = lambdas(0.3, 12);
        assert!(l.windows(2).all(|w| w[1] < w[0]), "{l:?}");
    }

    #[test]
    fn the_table_follows_the_quadrature() {
        let t = LambdaTable::new(12);
        let mut got = [0.0f32; 13];
        let mut worst = 0.0f64;
        for i in 0..=400 {
            let r = i as f32 / 400.0 + 0.000_37 * (i % 7) as f32;
            t.at(r, &mut got);
            let want = lambdas(alpha_from_roughness(r.min(1.0)), 12);
            for (g, w) in got.iter().zip(&want) {
                worst = worst.max((*g as f64 - w).abs());
            }
        }
        assert!(worst < 2e-5, "worst table error {worst:.2e}");
    }

    #[test]
    fn roughness_maps_to_alpha() {
        assert_eq!(alpha_from_roughness(0.5), 0.25);
        assert_eq!(alpha_from_roughness(0.0), ALPHA_MIN);
        assert_eq!(alpha_from_roughness(2.0), 1.0);
        assert_eq!(alpha_from_roughness(f32::NAN), 1.0);
        // D at the peak is 1 / (pi alpha^2).
        let a = 0.3f32;
        assert!((d(1.0, a) - 1.0 / (std::f32::consts::PI * a * a)).abs() < 1e-4);
        assert_eq!(lobe(-0.2, a), 0.0);
    }
}
