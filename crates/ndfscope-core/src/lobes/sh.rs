//! Real orthonormal spherical harmonics Y_lm, bands l = 0..=12 (MATH.md, method 5).
//!
//! Convention (the usual one in graphics, no Condon-Shortley phase):
//! with z = cos(theta), x + i y = sin(theta) e^(i phi),
//!
//! - `Y_l0  = K_l0 P_l(z)`
//! - `Y_lm  = sqrt(2) K_lm P_l^m(z) cos(m phi)`, m > 0
//! - `Y_l-m = sqrt(2) K_lm P_l^m(z) sin(m phi)`, m > 0
//!
//! with `K_lm = sqrt((2l + 1) / (4 pi) (l - m)! / (l + m)!)` and `P_l^m` the associated
//! Legendre function WITHOUT the factor (-1)^m, so every function is positive where its
//! leading monomial is: `Y_11 = sqrt(3 / (4 pi)) x`, `Y_1-1 = sqrt(3 / (4 pi)) y`,
//! `Y_10 = sqrt(3 / (4 pi)) z`. The basis is orthonormal over the unit sphere:
//! `int Y_lm Y_l'm' = delta_ll' delta_mm'`.
//!
//! Layout: coefficient (l, m) lives at index `l * l + l + m` (m = -l..=l), so order L
//! (bands 0..=L) has `(L + 1)^2` coefficients.
//!
//! Evaluation is Cartesian: `sin^m(theta) cos(m phi)` and `sin^m(theta) sin(m phi)` are
//! the real and imaginary parts of `(x + i y)^m`, built by complex multiplication, and the
//! remaining polynomial in z by the three-term recurrence of the normalised associated
//! Legendre functions, with constants tabulated once. No trigonometry, no allocation per
//! call; the arithmetic is f64 (the f32 entry point rounds only the outputs).

use glam::Vec3;
use std::sync::OnceLock;

/// Highest band supported.
pub const MAX_ORDER: usize = 12;
/// Coefficients of the highest order, `(MAX_ORDER + 1)^2`: the size of a stack buffer
/// that holds any evaluation.
pub const MAX_COEFFS: usize = (MAX_ORDER + 1) * (MAX_ORDER + 1);

/// `Y_00 = 1 / (2 sqrt(pi))`, the constant function.
pub const Y00: f64 = 0.282_094_791_773_878_14;

/// Number of coefficients of order `order` (bands 0..=order): `(order + 1)^2`.
#[inline]
pub const fn coeff_count(order: usize) -> usize {
    (order + 1) * (order + 1)
}

/// Index of coefficient (l, m), `|m| <= l`.
#[inline]
pub const fn index(l: usize, m: i32) -> usize {
    (l * l + l).wrapping_add_signed(m as isize)
}

/// Band l of coefficient index `i`.
#[inline]
pub fn band_of(i: usize) -> usize {
    (i as f64).sqrt().floor() as usize
}

/// Legendre polynomial `P_l(t)` by Bonnet's recurrence.
pub fn legendre(l: usize, t: f64) -> f64 {
    if l == 0 {
        return 1.0;
    }
    let (mut p0, mut p1) = (1.0, t);
    for k in 1..l {
        let p2 = ((2 * k + 1) as f64 * t * p1 - k as f64 * p0) / (k + 1) as f64;
        p0 = p1;
        p1 = p2;
    }
    p1
}

/// `P_0(t) ..= P_order(t)` into `out[..=order]`.
pub fn legendre_all(order: usize, t: f64, out: &mut [f64]) {
    out[0] = 1.0;
    if order == 0 {
        return;
    }
    out[1] = t;
    for k in 1..order {
        out[k + 1] = ((2 * k + 1) as f64 * t * out[k] - k as f64 * out[k - 1]) / (k + 1) as f64;
    }
}

const N: usize = MAX_ORDER + 1;

/// Constants of the recurrence: `diag[m]` is the normalised `Y_mm / Re((x + i y)^m)`;
/// for l > m, `Qbar_l^m = a[l][m] z Qbar_(l-1)^m + b[l][m] Qbar_(l-2)^m`.
struct Tables {
    diag: [f64; N],
    a: [[f64; N]; N],
    b: [[f64; N]; N],
}

fn tables() -> &'static Tables {
    static T: OnceLock<Tables> = OnceLock::new();
    T.get_or_init(|| {
        let mut t = Tables {
            diag: [0.0; N],
            a: [[0.0; N]; N],
            b: [[0.0; N]; N],
        };
        let fact = |n: usize| (1..=n).fold(1.0f64, |p, k| p * k as f64);
        for m in 0..N {
            // K_mm (2m - 1)!!, times sqrt(2) for m > 0.
            let k = ((2 * m + 1) as f64 / (4.0 * std::f64::consts::PI) / fact(2 * m)).sqrt();
            let dfact = (1..=m).fold(1.0f64, |p, j| p * (2 * j - 1) as f64);
            t.diag[m] = k * dfact * if m > 0 { std::f64::consts::SQRT_2 } else { 1.0 };
            for l in m + 1..N {
                let (lf, mf) = (l as f64, m as f64);
                let d = lf * lf - mf * mf;
                t.a[l][m] = ((4.0 * lf * lf - 1.0) / d).sqrt();
                t.b[l][m] = if l >= m + 2 {
                    -(((lf - 1.0) * (lf - 1.0) - mf * mf) * (2.0 * lf + 1.0)
                        / ((2.0 * lf - 3.0) * d))
                        .sqrt()
                } else {
                    0.0
                };
            }
        }
        t
    })
}

/// The core: calls `put(index, value)` for every coefficient of `order` at the unit
/// vector (x, y, z).
#[inline(always)]
fn eval_with(order: usize, x: f64, y: f64, z: f64, mut put: impl FnMut(usize, f64)) {
    assert!(order <= MAX_ORDER, "sh order {order} > {MAX_ORDER}");
    let t = tables();
    // (c, s) = (x + i y)^m
    let (mut c, mut s) = (1.0f64, 0.0f64);
    for m in 0..=order {
        let mut q2 = 0.0;
        let mut q1 = t.diag[m];
        let mut l = m;
        loop {
            let base = l * l + l;
            if m == 0 {
                put(base, q1);
            } else {
                put(base + m, q1 * c);
                put(base - m, q1 * s);
            }
            l += 1;
            if l > order {
                break;
            }
            let q = t.a[l][m] * z * q1 + t.b[l][m] * q2;
            q2 = q1;
            q1 = q;
        }
        let nc = x * c - y * s;
        s = x * s + y * c;
        c = nc;
    }
}

fn unit(d: [f64; 3]) -> [f64; 3] {
    let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    if len > 0.0 && len.is_finite() {
        [d[0] / len, d[1] / len, d[2] / len]
    } else {
        [0.0, 0.0, 1.0]
    }
}

/// All `coeff_count(order)` values `Y_lm(d)` into `out[..coeff_count(order)]`.
/// `d` is normalised first (a zero or non-finite vector counts as +z).
#[inline]
pub fn eval(order: usize, d: Vec3, out: &mut [f32]) {
    let [x, y, z] = unit([d.x as f64, d.y as f64, d.z as f64]);
    let out = &mut out[..coeff_count(order)];
    eval_with(order, x, y, z, |i, v| out[i] = v as f32);
}

/// [`eval`] with f64 output (for references and quadrature).
pub fn eval_f64(order: usize, d: [f64; 3], out: &mut [f64]) {
    let [x, y, z] = unit(d);
    let out = &mut out[..coeff_count(order)];
    eval_with(order, x, y, z, |i, v| out[i] = v);
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Gauss-Legendre nodes and weights on [-1, 1] (Newton on P_n).
    pub(crate) fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
        let mut out = Vec::with_capacity(n);
        for i in 0..n {
            let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 1.0;
            for _ in 0..100 {
                let p = legendre(n, x);
                let p1 = legendre(n - 1, x);
                dp = n as f64 * (x * p - p1) / (x * x - 1.0);
                let dx = p / dp;
                x -= dx;
                if dx.abs() < 1e-15 {
                    break;
                }
            }
            out.push((x, 2.0 / ((1.0 - x * x) * dp * dp)));
        }
        out
    }

    /// Directions and weights of a product rule over the sphere: `nz` Gauss-Legendre
    /// nodes in z times `nphi` equally spaced azimuths. Exact for polynomials of degree
    /// < min(2 nz, nphi) in (x, y, z).
    pub(crate) fn sphere_rule(nz: usize, nphi: usize) -> Vec<([f64; 3], f64)> {
        let mut out = Vec::with_capacity(nz * nphi);
        for (z, w) in gauss_legendre(nz) {
            let r = (1.0 - z * z).max(0.0).sqrt();
            for j in 0..nphi {
                let phi = 2.0 * PI * (j as f64 + 0.5) / nphi as f64;
                out.push((
                    [r * phi.cos(), r * phi.sin(), z],
                    w * 2.0 * PI / nphi as f64,
                ));
            }
        }
        out
    }

    #[test]
    fn counts_and_indices() {
        assert_eq!(coeff_count(0), 1);
        assert_eq!(coeff_count(7), 64);
        assert_eq!(coeff_count(12), MAX_COEFFS);
        assert_eq!(index(0, 0), 0);
        assert_eq!(index(1, -1), 1);
        assert_eq!(index(2, 2), 8);
        for i in 0..MAX_COEFFS {
            let l = band_of(i);
            assert!(l * l <= i && i < (l + 1) * (l + 1));
        }
    }

    #[test]
    fn low_bands_closed_form() {
        // Known closed forms of bands 0..=2 in this sign convention.
        let d = [0.3f64, -0.5, 0.8];
        let [x, y, z] = unit(d);
        let mut out = [0.0; MAX_COEFFS];
        eval_f64(2, d, &mut out);
        let c1 = (3.0 / (4.0 * PI)).sqrt();
        let c2 = 0.5 * (15.0 / PI).sqrt();
        let want = [
            0.5 / PI.sqrt(),
            c1 * y,
            c1 * z,
            c1 * x,
            c2 * x * y,
            c2 * y * z,
            0.25 * (5.0 / PI).sqrt() * (3.0 * z * z - 1.0),
            c2 * x * z,
            0.5 * c2 * (x * x - y * y),
        ];
        assert!((Y00 - 0.5 / PI.sqrt()).abs() < 1e-16);
        for (i, (a, b)) in out.iter().zip(want).enumerate() {
            assert!((a - b).abs() < 1e-14, "index {i}: {a} vs {b}");
        }
    }

    #[test]
    fn orthonormal_by_quadrature() {
        // 32 Gauss-Legendre nodes in z x 64 azimuths: exact for degree < 64, products of
        // two band-12 functions have degree 24, so the Gram matrix is the identity up to
        // rounding: 1e-12 in f64, 2e-6 with the f32 outputs.
        let rule = sphere_rule(32, 64);
        let n = MAX_COEFFS;
        let mut g64 = vec![0.0f64; n * n];
        let mut g32 = vec![0.0f64; n * n];
        let mut y = [0.0f64; MAX_COEFFS];
        let mut yf = [0.0f32; MAX_COEFFS];
        for (d, w) in &rule {
            eval_f64(MAX_ORDER, *d, &mut y);
            eval(
                MAX_ORDER,
                Vec3::new(d[0] as f32, d[1] as f32, d[2] as f32),
                &mut yf,
            );
            for i in 0..n {
                for j in 0..n {
                    g64[i * n + j] += w * y[i] * y[j];
                    g32[i * n + j] += w * yf[i] as f64 * yf[j] as f64;
                }
            }
        }
        for i in 0..n {
            for j in 0..n {
                let want = if i == j { 1.0 } else { 0.0 };
                let (a, b) = (g64[i * n + j], g32[i * n + j]);
                assert!((a - want).abs() < 1e-12, "f64 <{i},{j}> = {a}");
                assert!((b - want).abs() < 2e-6, "f32 <{i},{j}> = {b}");
            }
        }
    }

    #[test]
    fn addition_theorem() {
        // sum_m Y_lm(a) Y_lm(b) = (2l + 1)/(4 pi) P_l(a.b), l = 0..=12, at random pairs;
        // tolerance 1e-12 (f64) and 1e-5 absolute (f32; the values are at most 1.03).
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut ya = [0.0f64; MAX_COEFFS];
        let mut yb = [0.0f64; MAX_COEFFS];
        let mut fa = [0.0f32; MAX_COEFFS];
        let mut fb = [0.0f32; MAX_COEFFS];
        for _ in 0..200 {
            let a = unit([rnd(), rnd(), rnd()]);
            let b = unit([rnd(), rnd(), rnd()]);
            eval_f64(MAX_ORDER, a, &mut ya);
            eval_f64(MAX_ORDER, b, &mut yb);
            let v = |d: [f64; 3]| Vec3::new(d[0] as f32, d[1] as f32, d[2] as f32);
            eval(MAX_ORDER, v(a), &mut fa);
            eval(MAX_ORDER, v(b), &mut fb);
            let t = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
            for l in 0..=MAX_ORDER {
                let want = (2 * l + 1) as f64 / (4.0 * PI) * legendre(l, t);
                let r = l * l..(l + 1) * (l + 1);
                let s: f64 = r.clone().map(|i| ya[i] * yb[i]).sum();
                let sf: f64 = r.map(|i| fa[i] as f64 * fb[i] as f64).sum();
                assert!((s - want).abs() < 1e-12, "l {l}: {s} vs {want}");
                assert!((sf - want).abs() < 1e-5, "f32 l {l}: {sf} vs {want}");
            }
        }
        // The poles and the equator (the recurrence's edge cases).
        for d in [
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
            [1.0, 0.0, 0.0],
            [0.0, -1.0, 0.0],
        ] {
            eval_f64(MAX_ORDER, d, &mut ya);
            for l in 0..=MAX_ORDER {
                let s: f64 = (l * l..(l + 1) * (l + 1)).map(|i| ya[i] * ya[i]).sum();
                let want = (2 * l + 1) as f64 / (4.0 * PI);
                assert!((s - want).abs() < 1e-12, "{d:?} l {l}: {s}");
            }
        }
    }

    #[test]
    fn legendre_all_matches_legendre() {
        let mut out = [0.0; 13];
        for &t in &[-1.0, -0.3, 0.0, 0.7, 1.0] {
            legendre_all(12, t, &mut out);
            for (l, v) in out.iter().enumerate() {
                assert!((v - legendre(l, t)).abs() < 1e-14);
            }
            assert!((legendre(12, 1.0) - 1.0).abs() < 1e-14);
        }
    }
}
