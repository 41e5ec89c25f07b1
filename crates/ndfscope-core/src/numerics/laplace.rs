//! The integral over the unit sphere of a 3D Gaussian G(x) = exp(-1/2 (x - m)^T Sigma^-1
//! (x - m)), as the Gaussian method's normalisation Z needs it (MATH.md, "3D Gaussian").
//!
//! Where Sigma = s I exactly, Z = 2 pi s/d (exp(-(1-d)^2/(2s)) - exp(-(1+d)^2/(2s))),
//! d = |m|. Otherwise Z is the density of |x| at 1 for x ~ N(m, Sigma), times
//! (2 pi)^(3/2) sqrt(det Sigma): a one-dimensional quantity, whatever the shape of G on
//! the sphere. That density is the inverse Laplace transform of the closed-form
//! transform E[exp(-t |x|^2)] = prod_i (1 + 2 s_i t)^(-1/2) exp(-m_i^2 t / (1 + 2 s_i t))
//! (s_i, m_i: eigenvalues of Sigma and m in its eigenframe), taken by a trapezoid rule on
//! a contour through the saddle point that bends like the path of steepest descent: at
//! most 64 nodes, each one complex square root (its branch told by the signs of
//! Re(1 + 2 s_i t), no complex logarithm), one real log, one exp and one sin_cos, after a
//! Newton search for the saddle (no exp). The accuracy is measured in the Gaussian method's tests against
//! a brute-force sphere quadrature.

use super::complex::C64;
use std::f64::consts::PI;

/// ln Z for Sigma = diag(var) in a frame where the centre is mu: the closed form when Sigma is
/// isotropic, else the inverse Laplace transform of [`laplace_ln_f`].
pub fn ln_z(var: [f64; 3], mu: [f64; 3]) -> f64 {
    let vmax = var[0].max(var[1]).max(var[2]);
    let vmin = var[0].min(var[1]).min(var[2]);
    if vmax - vmin <= 1e-12 * vmax {
        let s = (var[0] + var[1] + var[2]) / 3.0;
        let d = (mu[0] * mu[0] + mu[1] * mu[1] + mu[2] * mu[2]).sqrt();
        return ln_z_isotropic(s, d);
    }
    // Z = (2 pi)^(3/2) sqrt(det Sigma) f_R(1), f_R(1) = 2 f_S(1), S = |x|^2.
    1.5 * (2.0 * PI).ln()
        + 0.5 * (var[0] * var[1] * var[2]).ln()
        + std::f64::consts::LN_2
        + laplace_ln_f(var, mu)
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
/// Nodes where |exp(phi - phi0)| < exp(-CONTOUR_CUT) add nothing the sum can hold (the
/// sum is at least the saddle's 0.5 b, the nodes beyond decay double exponentially).
const CONTOUR_CUT: f64 = 30.0;

/// A square root of u given r = |u| (the principal one when Im u >= 0), without
/// cancellation on either side of the imaginary axis.
#[inline]
fn sqrt_of(u: C64, r: f64) -> C64 {
    if u.re >= 0.0 {
        let a = (0.5 * (r + u.re)).sqrt();
        C64::new(a, u.im / (2.0 * a))
    } else {
        let b = (0.5 * (r - u.re)).sqrt();
        C64::new(u.im / (2.0 * b), b)
    }
}

/// Directions (cos, sin) of 3 pi/8 + k pi/4, k = 0..3: the middle of the interval where
/// half the argument of u_0 u_1 u_2 lies when k of the u_i have Re u_i < 0.
const HALF_ARG_MID: [[f64; 2]; 4] = [
    [0.382_683_432_365_089_8, 0.923_879_532_511_286_7],
    [-0.382_683_432_365_089_8, 0.923_879_532_511_286_7],
    [-0.923_879_532_511_286_7, 0.382_683_432_365_089_8],
    [-0.923_879_532_511_286_7, -0.382_683_432_365_089_8],
];

/// exp(phi(z) - phi0), phi(z) = z + ln E[exp(-z S)], S = |x|^2, x ~ N(mu, diag(var)),
/// for Im z > 0, where E[exp(-z S)] = P^(-1/2) exp(-z sum_i m_i^2 / u_i),
/// u_i = 1 + 2 var_i z, P = u_0 u_1 u_2. Every u_i lies in the upper half plane, its
/// argument in (0, pi/2] or (pi/2, pi) by the sign of Re u_i, so with k of them left of
/// the imaginary axis half the argument of P (the branch continuous from the real axis)
/// lies within 3 pi/8 of 3 pi/8 + k pi/4: of the two square roots of P, the one on that
/// side. No complex logarithm: one real log (of |P|), one exp and one sin_cos. Also
/// gives Re(phi(z) - phi0), which decides where the contour is cut.
#[inline]
fn node(z: C64, var: [f64; 3], m2: [f64; 3], phi0: f64) -> (C64, f64) {
    let u = var.map(|v| C64::new(1.0 + 2.0 * v * z.re, 2.0 * v * z.im));
    let left = u.iter().filter(|x| x.re < 0.0).count();
    let u01 = u[0].mul(u[1]);
    let p = u01.mul(u[2]);
    // sum_i m_i^2 / u_i = (m_0^2 u_1 u_2 + m_1^2 u_0 u_2 + m_2^2 u_0 u_1) / P.
    let (u12, u02) = (u[1].mul(u[2]), u[0].mul(u[2]));
    let num = C64::new(
        m2[0] * u12.re + m2[1] * u02.re + m2[2] * u01.re,
        m2[0] * u12.im + m2[1] * u02.im + m2[2] * u01.im,
    );
    let n = p.re * p.re + p.im * p.im;
    let inv = 1.0 / n;
    let zn = z.mul(num);
    let q = C64::new(
        (zn.re * p.re + zn.im * p.im) * inv,
        (zn.im * p.re - zn.re * p.im) * inv,
    );
    let r = n.sqrt();
    let mut root = sqrt_of(p, r);
    let mid = HALF_ARG_MID[left];
    if root.re * mid[0] + root.im * mid[1] < 0.0 {
        root = C64::new(-root.re, -root.im);
    }
    // phi - phi0 = x - ln(root), x = z - q - phi0; exp of it = exp(x) conj(root) / |P|.
    let ln_r = r.ln();
    let e_re = z.re - q.re - phi0 - 0.5 * ln_r;
    let mag = (e_re - 0.5 * ln_r).exp();
    let (sn, cs) = (z.im - q.im).sin_cos();
    let w = C64::new(mag * cs, mag * sn).mul(C64::new(root.re, -root.im));
    (w, e_re)
}

/// ln of the density of S = |x|^2 at 1 for x ~ N(mu, diag(var)), by the Bromwich
/// integral f_S(1) = 1/(2 pi i) int exp(phi(t)) dt on a contour through the real saddle
/// t0 of phi (found by Newton), trapezoid rule in the contour parameter: at most
/// [`CONTOUR_NODES`] nodes, each evaluated by [`node`].
pub fn laplace_ln_f(var: [f64; 3], mu: [f64; 3]) -> f64 {
    laplace(var, mu).0
}

/// [`laplace_ln_f`] and the number of contour nodes it evaluated.
pub fn laplace(var: [f64; 3], mu: [f64; 3]) -> (f64, usize) {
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
    // phi' rises from -inf (t -> -1/(2 vmax)) to 1 and is concave, so Newton from a
    // point left of the root climbs to it monotonically.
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
        let step = -d[0] / d[1];
        if !(step > 0.0) || !step.is_finite() {
            break;
        }
        t += step;
        if step <= 1e-14 * (1.0 + t.abs()) {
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
    // phi at the real saddle, where every u_i > 0: one log of the product.
    let mut phi0 = t;
    let mut prod = 1.0;
    for i in 0..3 {
        let u = 1.0 + 2.0 * var[i] * t;
        prod *= u;
        phi0 -= m2[i] * t / u;
    }
    phi0 -= 0.5 * prod.ln();
    // f = 1/pi int_0^inf Re[exp(phi(t(u))) t'(u) / i] du, scaled by exp(-phi0). sinh and
    // cosh of the nodes u_j = j h by the addition formulas from those of h.
    let (sh_h, ch_h) = (CONTOUR_STEP.sinh(), CONTOUR_STEP.cosh());
    let (mut sh, mut ch) = (0.0f64, 1.0f64);
    let mut sum = 0.5 * b;
    let mut nodes = 0;
    for j in 1..=CONTOUR_NODES {
        let u = j as f64 * CONTOUR_STEP;
        (sh, ch) = (sh * ch_h + ch * sh_h, ch * ch_h + sh * sh_h);
        let z = C64::new(t - c * (ch - 1.0), b * sh);
        let (e, e_re) = node(z, var, m2, phi0);
        nodes = j;
        if e_re < -CONTOUR_CUT {
            if u > 2.0 {
                break;
            }
            continue;
        }
        let w = e.mul(C64::new(b * ch, c * sh));
        sum += w.re;
    }
    let h = CONTOUR_STEP;
    let integral = sum * h / PI;
    let ln_f = if integral > 0.0 && integral.is_finite() {
        phi0 + integral.ln()
    } else {
        // The saddle-point approximation, should the quadrature ever fail.
        phi0 - 0.5 * (2.0 * PI * c2).ln()
    };
    (ln_f, nodes)
}

#[cfg(test)]
mod tests {
    use super::*;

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
