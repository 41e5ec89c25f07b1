//! The integral over the unit sphere of a 3D Gaussian G(x) = exp(-1/2 (x - m)^T Sigma^-1
//! (x - m)), as the Gaussian method's normalisation Z needs it (MATH.md, "3D Gaussian").
//!
//! Where Sigma = s I exactly, Z = 2 pi s/d (exp(-(1-d)^2/(2s)) - exp(-(1+d)^2/(2s))),
//! d = |m|. Otherwise Z is the density of |x| at 1 for x ~ N(m, Sigma), times
//! (2 pi)^(3/2) sqrt(det Sigma): a one-dimensional quantity, whatever the shape of G on
//! the sphere. That density is the inverse Laplace transform of the closed-form
//! transform E[exp(-t |x|^2)] = prod_i (1 + 2 s_i t)^(-1/2) exp(-m_i^2 t / (1 + 2 s_i t))
//! (s_i, m_i: eigenvalues of Sigma and m in its eigenframe), taken by a trapezoid rule on
//! a contour through the saddle point that bends like the path of steepest descent.
//!
//! How: a Newton search in f64 for the saddle t0 (on g^(-1/2) - 1, about 6 steps, no
//! exp), then at most 64 nodes (12 to 16 on average over the brick's pyramid) evaluated
//! eight at a time in f32 lanes, in the saddle's frame z = t0 + dz, where every term of phi(z) - phi(t0) is
//! the size of its own contribution (no cancellation however large t0 and phi(t0)):
//! per node one complex square root (its branch told by the signs of Re(1 + 2 s_i z), no
//! complex logarithm), one lane log, exp and sin_cos (polynomials of
//! [`super::fast_math`]), built for AVX2 where the CPU has it and with the same
//! operations, so the same bits, where it has not. The nodes' sum is kept in f64; one
//! log at the end.
//!
//! Accuracy: against a brute-force sphere quadrature (the Gaussian method's
//! `z_against_brute_force`: round, elongated, ring-shaped, two-peaked and nearly
//! uniform lobes, alpha 1 to 1024, GGX roughness 0.2 to 1) the worst relative error of Z
//! is 9.7e-6, as with the f64 nodes before: the trapezoid rule's own error, not f32's
//! (the lanes' rounding, about 1e-6 relative per node, stays below it); the test asserts
//! 1e-4. Where the isotropic closed form is known the general path is within 9.1e-6 of
//! it in ln Z.

use super::lanes::{F8, LANES};
use std::f64::consts::PI;

/// ln Z for Sigma = diag(var) in a frame where the centre is mu: the closed form when Sigma is
/// isotropic, else the inverse Laplace transform of [`laplace_ln_f`].
pub fn ln_z(var: [f64; 3], mu: [f64; 3]) -> f64 {
    if isotropic(var) {
        let s = (var[0] + var[1] + var[2]) / 3.0;
        let d = (mu[0] * mu[0] + mu[1] * mu[1] + mu[2] * mu[2]).sqrt();
        return ln_z_isotropic(s, d);
    }
    // Z = (2 pi)^(3/2) sqrt(det Sigma) f_R(1), f_R(1) = 2 f_S(1), S = |x|^2, with
    // f_S(1) = exp(e) x: one log for both factors.
    let (e, x, _) = saddle_contour(var, mu);
    1.5 * (2.0 * PI).ln()
        + std::f64::consts::LN_2
        + e
        + (x * (var[0] * var[1] * var[2]).sqrt()).ln()
}

/// Whether [`ln_z`] takes Sigma = diag(var) as isotropic (its variances equal to 1e-12):
/// the closed form, no contour.
pub fn isotropic(var: [f64; 3]) -> bool {
    let vmax = var[0].max(var[1]).max(var[2]);
    let vmin = var[0].min(var[1]).min(var[2]);
    vmax - vmin <= 1e-12 * vmax
}

/// ln Z for Sigma = s I and a centre at distance d from the origin, exactly:
/// Z = 2 pi s/d (exp(-(1-d)^2/(2s)) - exp(-(1+d)^2/(2s))), 4 pi exp(-1/(2s)) at d = 0.
pub fn ln_z_isotropic(s: f64, d: f64) -> f64 {
    let x = 2.0 * d / s;
    // (1 - exp(-2d/s)) / d, with its limit 2/s at d = 0.
    let ratio = if x < 1e-10 {
        2.0 / s * (1.0 - 0.5 * x)
    } else {
        -(-x).exp_m1() / d
    };
    (2.0 * PI * s).ln() + ratio.ln() - (1.0 - d) * (1.0 - d) / (2.0 * s)
}

/// Most trapezoid nodes on the contour (beyond the saddle) and their spacing in the
/// contour parameter u (the step in Im t is CONTOUR_STEP times the saddle's width there).
const CONTOUR_NODES: usize = 64;
const CONTOUR_STEP: f64 = 0.25;
/// Asymptotic slope of the contour (leftwards per unit upwards).
const RAY_SLOPE: f64 = 0.5;
/// Nodes where |exp(phi - phi0)| < exp(-CONTOUR_CUT) = 2e-9 add less than the f32 nodes'
/// own rounding (about 1e-7 of each; the sum is at least the saddle's 0.5 b, and the
/// nodes beyond decay double exponentially). A cut at 30 took 1.5 more nodes a lobe at
/// alpha 8 (18 against 16.0 on the brick's pyramid); the brute-force test's worst error
/// moved from 9.72e-6 to 9.73e-6.
const CONTOUR_CUT: f32 = 20.0;

/// sinh(u_j) and cosh(u_j) - 1 at the nodes u_j = j CONTOUR_STEP, j = 1..=CONTOUR_NODES,
/// by the addition formulas from those of the step (cosh - 1 carried as itself, so it
/// keeps its digits near the saddle), rounded to f32.
const NODE_TABLE: ([f32; CONTOUR_NODES], [f32; CONTOUR_NODES]) = {
    // sinh(1/4), cosh(1/4) - 1.
    let (sh_h, cm_h) = (0.252_612_316_808_168_3, 0.031_413_099_879_573_19);
    let (mut sh, mut cm) = (0.0f64, 0.0f64);
    let mut out = ([0f32; CONTOUR_NODES], [0f32; CONTOUR_NODES]);
    let mut j = 0;
    while j < CONTOUR_NODES {
        // cosh(u + h) - 1 = (cosh u - 1) cosh h + (cosh h - 1) + sinh u sinh h.
        (sh, cm) = (
            sh * (1.0 + cm_h) + (1.0 + cm) * sh_h,
            cm * (1.0 + cm_h) + cm_h + sh * sh_h,
        );
        out.0[j] = sh as f32;
        out.1[j] = cm as f32;
        j += 1;
    }
    out
};

/// The unit directions 3 pi/8 + k pi/4, k = 0..3 (the middle of the side of the branch
/// with k factors left of the imaginary axis; see [`nodes8`]).
const MIDS: [(f32, f32); 4] = [
    (0.382_683_43, 0.923_879_5),
    (-0.382_683_43, 0.923_879_5),
    (-0.923_879_5, 0.382_683_43),
    (-0.923_879_5, -0.382_683_43),
];

/// A complex number on eight lanes.
#[derive(Clone, Copy)]
struct C8 {
    re: F8,
    im: F8,
}

impl C8 {
    #[inline(always)]
    fn mul(self, o: C8) -> C8 {
        C8 {
            re: self.re * o.re - self.im * o.im,
            im: self.re * o.im + self.im * o.re,
        }
    }
}

/// What the nodes of one contour need, in f32: the saddle's frame.
struct Contour {
    /// a_i = 2 var_i / u_i(t0), so that u_i(t0 + dz) = u_i(t0) w_i, w_i = 1 + a_i dz.
    a: [f32; 3],
    /// g_i a_i, g_i = m_i^2 / u_i(t0)^2.
    ga: [f32; 3],
    /// 1 - sum g_i.
    lin: f32,
    /// The contour's width b and bend c: dz(u) = i b sinh(u) - c (cosh(u) - 1).
    b: f32,
    c: f32,
}

impl Contour {
    /// The contour of width b and bend c through t (on the real axis, every u_i > 0) in
    /// t's frame, with phi(t) but for its log term -1/2 ln(prod), and prod = prod_i u_i(t).
    fn at(var: [f64; 3], m2: [f64; 3], t: f64, b: f32, c: f32) -> (Contour, f64, f64) {
        let mut e = t;
        let mut prod = 1.0;
        let (mut a, mut ga, mut g_sum) = ([0f32; 3], [0f32; 3], 0.0f64);
        for i in 0..3 {
            let u = 1.0 + 2.0 * var[i] * t;
            prod *= u;
            e -= m2[i] * t / u;
            let (ai, gi) = (2.0 * var[i] / u, m2[i] / (u * u));
            a[i] = ai as f32;
            ga[i] = (gi * ai) as f32;
            g_sum += gi;
        }
        let lin = (1.0 - g_sum) as f32;
        (Contour { a, ga, lin, b, c }, e, prod)
    }
}

/// Eight nodes, j = first + 1 ..= first + 8: Re[exp(phi(z) - phi0) t'(u) / i] and
/// Re(phi(z) - phi0), z = t0 + dz. In the saddle's frame
/// phi(z) - phi0 = lin dz + dz^2 sum_i g_i a_i / w_i - 1/2 sum_i ln w_i
/// (from z/u_i(z) - t0/u_i(t0) = dz / (u_i(t0) u_i(z)) and 1/w = 1 - a dz/w): every
/// term is the size of its own contribution, so f32 loses no digits to cancellation
/// near the saddle, however large t0 and phi0 are. Every w_i lies in the upper half
/// plane, its argument in (0, pi/2] or (pi/2, pi) by the sign of Re w_i, so with k of
/// them left of the imaginary axis half the argument of P = w_0 w_1 w_2 (the branch
/// continuous from the real axis) lies within 3 pi/8 of 3 pi/8 + k pi/4: of the two
/// square roots of P, the one on that side, and exp(-1/2 sum ln w_i) = conj(root) / |P|.
#[inline(always)]
fn nodes8(k: &Contour, first: usize) -> (F8, F8) {
    let mut sh = [0f32; LANES];
    let mut cm = [0f32; LANES];
    sh.copy_from_slice(&NODE_TABLE.0[first..first + LANES]);
    cm.copy_from_slice(&NODE_TABLE.1[first..first + LANES]);
    let (sh, cm) = (F8(sh), F8(cm));
    let one = F8::splat(1.0);
    let dz = C8 {
        re: F8::splat(-k.c) * cm,
        im: F8::splat(k.b) * sh,
    };
    let w = k.a.map(|a| C8 {
        re: one + F8::splat(a) * dz.re,
        im: F8::splat(a) * dz.im,
    });
    let w01 = w[0].mul(w[1]);
    let p = w01.mul(w[2]);
    // sum_i ga_i / w_i = (ga_0 w_1 w_2 + ga_1 w_0 w_2 + ga_2 w_0 w_1) / P.
    let (w12, w02) = (w[1].mul(w[2]), w[0].mul(w[2]));
    let g = k.ga.map(F8::splat);
    let num = C8 {
        re: g[0] * w12.re + g[1] * w02.re + g[2] * w01.re,
        im: g[0] * w12.im + g[1] * w02.im + g[2] * w01.im,
    };
    let n = p.re * p.re + p.im * p.im;
    let inv = one / n;
    let q = C8 {
        re: (num.re * p.re + num.im * p.im) * inv,
        im: (num.im * p.re - num.re * p.im) * inv,
    };
    let e = C8 {
        re: dz.re * dz.re - dz.im * dz.im,
        im: F8::splat(2.0) * dz.re * dz.im,
    }
    .mul(q);
    let lin = F8::splat(k.lin);
    let x = lin * dz.re + e.re;
    let theta = lin * dz.im + e.im;
    // The square root of P on the side of its branch: s = sqrt((|P| + |Re P|) / 2) is
    // the larger part, Im P / (2 s) the other.
    let r = n.map(f32::sqrt);
    let s = r.map2(p.re, |r, pr| (0.5 * (r + pr.abs())).sqrt());
    let o = p.im.map2(s, |pi, s| pi / (2.0 * s));
    let mut rr = [0f32; LANES];
    let mut ri = [0f32; LANES];
    for t in 0..LANES {
        let (a, b) = if p.re.0[t] >= 0.0 {
            (s.0[t], o.0[t])
        } else {
            (o.0[t], s.0[t])
        };
        let left = (w[0].re.0[t] < 0.0) as usize
            + (w[1].re.0[t] < 0.0) as usize
            + (w[2].re.0[t] < 0.0) as usize;
        let (mx, my) = MIDS[left];
        let flip = a * mx + b * my < 0.0;
        rr[t] = if flip { -a } else { a };
        ri[t] = if flip { -b } else { b };
    }
    let (rr, ri) = (F8(rr), F8(ri));
    let half_ln_r = F8::splat(0.5) * r.ln_pos();
    let e_re = x - half_ln_r;
    let mag = (e_re - half_ln_r)
        .map(|v| if v > 80.0 { 80.0 } else { v })
        .exp();
    let (sn, cs) = theta.sin_cos();
    let (wr, wi) = (mag * cs, mag * sn);
    // (wr + i wi) conj(root), times t'(u) / i = b cosh(u) + i c sinh(u); the real part.
    let er = wr * rr + wi * ri;
    let ei = wi * rr - wr * ri;
    let term = er * (F8::splat(k.b) * (cm + one)) - ei * (F8::splat(k.c) * sh);
    (term, e_re)
}

/// The trapezoid sum over the nodes beyond the saddle, up to the first node past u = 2
/// below the cut (nodes before u = 2 below it are skipped), and the index of the last
/// node evaluated.
#[inline(always)]
fn contour_body(k: &Contour) -> (f64, usize) {
    let mut sum = 0.0f64;
    let mut first = 0;
    while first < CONTOUR_NODES {
        let (term, e_re) = nodes8(k, first);
        for t in 0..LANES {
            let j = first + t + 1;
            if e_re.0[t] < -CONTOUR_CUT {
                if j as f64 * CONTOUR_STEP > 2.0 {
                    return (sum, j);
                }
                continue;
            }
            sum += term.0[t] as f64;
        }
        first += LANES;
    }
    (sum, CONTOUR_NODES)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn contour_avx2(k: &Contour) -> (f64, usize) {
    contour_body(k)
}

/// [`contour_body`], 8 lanes wide where the CPU has AVX2 (the same operations, so the
/// same results, on either path).
fn contour(k: &Contour) -> (f64, usize) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, checked just above.
        return unsafe { contour_avx2(k) };
    }
    contour_body(k)
}

/// ln of the density of S = |x|^2 at 1 for x ~ N(mu, diag(var)), by the Bromwich
/// integral f_S(1) = 1/(2 pi i) int exp(phi(t)) dt on a contour through the real saddle
/// t0 of phi (found by Newton), trapezoid rule in the contour parameter: at most
/// [`CONTOUR_NODES`] nodes, evaluated eight at a time by [`nodes8`].
pub fn laplace_ln_f(var: [f64; 3], mu: [f64; 3]) -> f64 {
    laplace(var, mu).0
}

/// [`laplace_ln_f`] and the number of contour nodes it evaluated.
pub fn laplace(var: [f64; 3], mu: [f64; 3]) -> (f64, usize) {
    let (e, x, nodes) = saddle_contour(var, mu);
    (e + x.ln(), nodes)
}

/// The density of S = |x|^2 at 1 as exp(e) x (e = phi0 but for its log term, which is
/// in x), and the number of contour nodes evaluated.
fn saddle_contour(var: [f64; 3], mu: [f64; 3]) -> (f64, f64, usize) {
    let m2 = mu.map(|x| x * x);
    // phi', phi'' and phi''' on the real axis (u_i = 1 + 2 var_i t > 0), one division
    // per factor: with a_i = var_i / u_i and w_i = m_i^2 / u_i^2, phi' = 1 - sum(a + w),
    // phi'' = sum(2 a^2 + 4 a w), phi''' = -sum(8 a^3 + 24 a^2 w).
    let derivs = |t: f64| {
        let mut d = [1.0, 0.0, 0.0];
        for i in 0..3 {
            let r = 1.0 / (1.0 + 2.0 * var[i] * t);
            let (a, w) = (var[i] * r, m2[i] * r * r);
            d[0] -= a + w;
            d[1] += 2.0 * a * a + 4.0 * a * w;
            d[2] -= 8.0 * a * a * a + 24.0 * a * a * w;
        }
        d
    };
    // The saddle: phi'(t) = 0, i.e. g(t) = 1, g = 1 - phi' = sum_i var_i/u_i + m_i^2/u_i^2.
    // Newton on h = g^(-1/2) - 1 rather than on phi': h is linear in t where the var_i
    // are negligible (g = |m|^2/u^2), and concave (F(x) = (sum_k x_k^-2)^(-1/2) is
    // concave and increasing, here of sqrt(u_i / var_i) and u_i / |m_i|, concave in t), so
    // Newton from a point left of the root climbs to it monotonically, in about half
    // the steps Newton on phi' takes (6 against 13 on average over random lobes). Its
    // step is -h/h' = 2 g (sqrt(g) - 1) / phi''. It stops at a step of 1e-10 (1 + |t|),
    // far below the saddle's width: the contour below is exact for any t0 near the
    // saddle (its linear term comes from t0 itself), only its nodes' spacing is tuned
    // to it.
    let vmax = var[0].max(var[1]).max(var[2]);
    let mut t = if derivs(0.0)[0] <= 0.0 {
        0.0
    } else {
        // At u_max = vmax, phi' <= 1 - vmax/u_max = 0 (and this lies right of the pole).
        let lo = -1.0 / (2.0 * vmax);
        ((vmax - 1.0) / (2.0 * vmax)).max(lo * (1.0 - 1e-12))
    };
    for _ in 0..100 {
        let d = derivs(t);
        let g = 1.0 - d[0];
        let step = 2.0 * g * (g.sqrt() - 1.0) / d[1];
        if !step.is_finite() || step <= 0.0 {
            break;
        }
        t += step;
        if step <= 1e-10 * (1.0 + t.abs()) {
            break;
        }
    }
    let [_, c2, c3] = derivs(t);
    let sigma = 1.0 / c2.sqrt();
    // The contour: t(u) = t0 + i b sinh(u) - c (cosh(u) - 1), vertical at the saddle with
    // width b = sigma and curvature k = c / (2 b^2), the curvature of the path of steepest
    // descent, then asymptotically a ray of slope c / b <= RAY_SLOPE to the left: steep
    // enough to pass the essential singularities exp(-mu_i^2 t / u_i) on the side where
    // they are small, bent enough for exp(t) to decay.
    let b = sigma;
    let k = (-c3 / (6.0 * c2)).max(0.0).min(RAY_SLOPE / (2.0 * b));
    let c = (2.0 * b * b * k).max(1e-300);
    // f = 1/pi int_0^inf Re[exp(phi(t(u))) t'(u) / i] du, scaled by exp(-phi0): the
    // saddle's node 0.5 b, then the others in f32 lanes.
    let (k, e, prod) = Contour::at(var, m2, t, b as f32, c as f32);
    let (rest, nodes) = contour(&k);
    let sum = 0.5 * b + rest;
    let h = CONTOUR_STEP;
    let integral = sum * h / PI;
    // phi0 = e - 1/2 ln(prod): f = exp(phi0) integral = exp(e) integral / sqrt(prod).
    let x = if integral > 0.0 && integral.is_finite() {
        integral / prod.sqrt()
    } else {
        // The saddle-point approximation, should the quadrature ever fail.
        1.0 / (2.0 * PI * c2 * prod).sqrt()
    };
    (e, x, nodes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lane_paths_give_the_same_bits() {
        // The AVX2 build of the nodes (where the CPU has it) against the baseline build:
        // the same operations, so the same sums, over the nodes of lobes from tight to
        // wide (contours through a point off the saddle: only the bits are compared).
        let mut checked = 0;
        for v0 in [1e-6f64, 1e-3, 0.1, 2.0] {
            for r in [1.0f64, 3.0, 1000.0] {
                for d in [0.0f64, 0.5, 0.95, 1.0] {
                    let var = [v0, v0 * r, v0 * r.sqrt()];
                    let mu = [0.1 * d, -0.2 * d, 0.97 * d];
                    let m2 = mu.map(|x| x * x);
                    let (b, c) = (v0.sqrt() as f32, (0.2 * v0.sqrt()) as f32);
                    let k = Contour::at(var, m2, 0.3 / v0, b, c).0;
                    let (a, na) = contour(&k);
                    let (b, nb) = contour_body(&k);
                    assert!(a.is_finite() && na > 0, "{var:?} {mu:?}: {a} {na}");
                    assert_eq!((a.to_bits(), na), (b.to_bits(), nb), "{var:?} {mu:?}");
                    checked += 1;
                }
            }
        }
        assert_eq!(checked, 48);
    }

    #[test]
    fn laplace_inversion_matches_isotropic_closed_form() {
        // The general path on the one family where Z is known exactly.
        let mut worst = 0.0f64;
        for s in [
            1.0f64,
            1.0 / 8.0,
            1.0 / 64.0,
            1.0 / 512.0,
            1.0 / 1024.0,
            1e-6,
        ] {
            for d in [0.0f64, 0.05, 0.3, 0.7, 0.9, 0.99, 1.0] {
                let general = 1.5 * (2.0 * PI).ln()
                    + 1.5 * s.ln()
                    + std::f64::consts::LN_2
                    + laplace_ln_f([s; 3], [0.0, 0.0, d]);
                let exact = ln_z_isotropic(s, d);
                let err = (general - exact).abs();
                worst = worst.max(err);
                assert!(err < 1e-4, "s {s} d {d}: ln Z {general} vs {exact}");
            }
        }
        println!("worst |ln Z error| {worst:.2e}");
    }
}
