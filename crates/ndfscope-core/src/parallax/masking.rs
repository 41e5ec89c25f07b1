//! Masking of a prefiltered NDF towards the viewer, for Gaussian slopes: the closed forms
//! of MATH.md's "Parallax and masking towards the viewer", "Masking of a prefiltered NDF"
//! (the math only, as a library; the methods that shade with it come later).
//!
//! Slopes are lean's: B = n.xy / n.z in the tangent frame (x right, y up; not the
//! image's rows), of mean Bbar and covariance Sigma_n = M - Bbar Bbar^T
//! ([`slope_gaussian`], lean's moments and clamps), v the unit direction towards the eye
//! (v.z > 0). v.n / n.z = v.z + v.xy . B is the area of a facet seen per base area.
//!
//! - [`g_pos`]: G(c, s) = c Phi(c / s) + s phi(c / s) = E[max(0, X)], X ~ N(c, s^2),
//!   G(c, 0) = max(0, c) (Phi, phi the standard normal's cdf and density).
//! - [`lambda_nu`]: Beckmann's Lambda(nu) = (erf(nu) - 1) / 2 + exp(-nu^2) / (2 nu
//!   sqrt(pi)), +infinity for nu <= 0 (the view at or below the sheared mean plane: G1 =
//!   1 / (1 + Lambda) = 0, its limit at nu -> 0+; smith's V^ = 0 there).
//! - [`ViewMasking`]: along d = v.xy / |v.xy|, mu = tan e_v, m = -Bbar . d, sigma^2 =
//!   d^T Sigma_n d, nu = (mu - m) / (sqrt(2) sigma); with c_0 = v.z + v.xy . Bbar and
//!   s_0 = |v.xy| sigma (so nu = c_0 / (sqrt(2) s_0)): Z_v = E[max(0, v.z + v.xy . B)] =
//!   G(c_0, s_0), equal to c_0 (1 + Lambda(nu)) where mu > m
//!   ([`ViewMasking::z_lambda_form`]); the seen base-area fraction F_v = Phi((mu - m) /
//!   sigma) / (1 + Lambda(nu)) (smith's V^ with l replaced by v); the seen mean slope
//!   Bbar_v = E[B max(0, v.z + v.xy . B)] / Z_v = Bbar + Sigma_n v.xy Phi(c_0 / s_0) / Z_v
//!   (Stein's lemma: E[(B - Bbar) f(X)] = Cov(B, X) E[f'(X)], X = v.z + v.xy . B,
//!   Cov(B, X) = Sigma_n v.xy, f' the step) ([`ViewMasking::bbar_v`]).
//! - [`g2_lit_share`]: Smith's height-correlated G2 = 1 / (1 + Lambda(v) + Lambda(l))
//!   as the lit share of what is seen, (1 + Lambda(v)) / (1 + Lambda(v) + Lambda(l)).
//! - [`LeanMask`], lean+mask's conditional pieces: lean's half-vector slopes t_h = B +
//!   base-lobe noise, jointly Gaussian with B, of covariance Sigma = Sigma_n + I / alpha
//!   (lean's, [`slope_gaussian`] with extra 1 / alpha), t = t_h - Bbar: B | t ~ N(B_c,
//!   Sigma_c), B_c = Bbar + Sigma_n Sigma^-1 t, Sigma_c = Sigma_n - Sigma_n Sigma^-1
//!   Sigma_n, and the factor rho_v(h) = G(v.z + v.xy . B_c, (v.xy^T Sigma_c v.xy)^(1/2))
//!   / Z_v, whose mean over t ~ N(0, Sigma) is 1 (the mean over t of E[max(0, v.z + v.xy
//!   . B) | t] is Z_v): lean+mask's lobe is f_A(h) rho_v(h), the other methods' f_A
//!   rho_v. rho_v = 1 where Sigma_n = 0 (level 0, identical normals) and v.n > 0.
//!
//! The guard where Z_v = 0 (s_0 = 0 and c_0 <= 0: every normal of the footprint faces
//! away from the eye, or Z_v below f64's range): masking is undefined, [`LeanMask::rho`]
//! and [`ViewMasking::bbar_v`] return None and the caller keeps the unmasked lobe (rho_v
//! = 1, Bbar) and counts it (MATH.md: "keep f_A, counted"); [`ViewMasking::faces_away`]
//! says so.
//!
//! Sources (MATH.md's "Sources" of the section): Heitz 2014 (D_v, Smith's G1 and the
//! height-correlated G2, through secondary sources); Beckmann's Lambda as pbrt-v3
//! src/core/microfacet.cpp has it (its rational fit is the tests' comparison) and the
//! erf form of public renderers; LEADR (Dupuy et al. 2013) for the non-centred Gaussian
//! slopes; standard: E[max(0, X)] for a Gaussian, Gaussian conditioning, Stein's lemma;
//! derived in MATH.md, checked by hand and by quadrature here: Z_v = c_0 (1 + Lambda),
//! lean+mask, rho_v, Bbar_v.

use glam::{DMat2, DVec2, DVec3};

// The tests sit beside this file (parallax/masking_tests.rs).
#[cfg(test)]
#[path = "masking_tests.rs"]
mod tests;

/// sqrt(pi).
const SQRT_PI: f64 = 1.772_453_850_905_516;
/// 1 / sqrt(2 pi).
const INV_SQRT_TAU: f64 = 0.398_942_280_401_432_7;
/// Below this t = c / s, [`g_pos`] uses Laplace's continued fraction (no cancellation).
const G_TAIL: f64 = -3.0;
/// Depth of that continued fraction: relative error below 1e-13 from |t| = 3 on
/// (checked against 40-digit arithmetic).
const G_TAIL_TERMS: usize = 40;
/// lean's smallest determinant of a slope covariance (methods/lean.rs `MIN_DET`): below
/// it Sigma is widened isotropically by its square root before it is inverted.
pub const MIN_DET: f64 = 1e-14;

/// The complementary error function, Numerical Recipes' erfcc (fractional error below
/// 1.2e-7 everywhere): the smith shadowing method's own (shadows/vis/smith.rs), so that
/// masking towards v and smith's shadowing towards l share one approximation.
pub fn erfc(x: f64) -> f64 {
    crate::shadows::vis::erfc(x)
}

/// Phi(x), the standard normal's cdf: erfc(-x / sqrt(2)) / 2 (0 and 1 at -+infinity).
pub fn std_normal_cdf(x: f64) -> f64 {
    if x == f64::INFINITY {
        return 1.0;
    }
    if x == f64::NEG_INFINITY {
        return 0.0;
    }
    0.5 * erfc(-x * std::f64::consts::FRAC_1_SQRT_2)
}

/// phi(x), the standard normal's density.
pub fn std_normal_pdf(x: f64) -> f64 {
    INV_SQRT_TAU * (-0.5 * x * x).exp()
}

/// G(c, s) = E[max(0, X)], X ~ N(c, s^2): c Phi(c / s) + s phi(c / s) for s > 0, and
/// max(0, c) for s = 0 (or s < 0, taken as 0). Below c / s = -3 (where c Phi and s phi
/// nearly cancel) Laplace's continued fraction of Mills' ratio: with x = -c / s,
/// Phi(-x) = phi(x) / T_0, T_0 = x + 1 / T_1, T_k = x + (k + 1) / T_(k+1), and
/// G = s phi(x) / (T_0 T_1), without cancellation. Never negative.
pub fn g_pos(c: f64, s: f64) -> f64 {
    if !(s > 0.0) {
        return c.max(0.0);
    }
    let t = c / s;
    if t >= G_TAIL {
        return (c * std_normal_cdf(t) + s * std_normal_pdf(t)).max(0.0);
    }
    let x = -t;
    let mut tk = x;
    for k in (1..G_TAIL_TERMS).rev() {
        tk = x + (k + 1) as f64 / tk;
    }
    let t0 = x + 1.0 / tk;
    s * std_normal_pdf(x) / (t0 * tk)
}

/// Beckmann's Lambda in MATH.md's nu: (erf(nu) - 1) / 2 + exp(-nu^2) / (2 nu sqrt(pi)),
/// computed as (exp(-nu^2) / (nu sqrt(pi)) - erfc(nu)) / 2 as smith does (clamped at 0
/// against rounding). Decreasing (dLambda / dnu = -exp(-nu^2) / (2 sqrt(pi) nu^2)), 0 at
/// nu = +infinity. Limits chosen: nu <= 0 gives +infinity, the limit at nu -> 0+: the
/// view at or below the sheared mean plane sees nothing (G1 = 1 / (1 + Lambda) = 0, as
/// smith's V^ = 0 for mu <= m); NaN stays NaN.
pub fn lambda_nu(nu: f64) -> f64 {
    if nu.is_nan() {
        return f64::NAN;
    }
    if nu <= 0.0 {
        return f64::INFINITY;
    }
    if nu == f64::INFINITY {
        return 0.0;
    }
    (((-nu * nu).exp() / (nu * SQRT_PI) - erfc(nu)) / 2.0).max(0.0)
}

/// Smith's G1 of the distribution, 1 / (1 + Lambda(nu)): 0 for nu <= 0, 1 at +infinity.
pub fn g1_nu(nu: f64) -> f64 {
    1.0 / (1.0 + lambda_nu(nu))
}

/// nu = c / (sqrt(2) s), with its limits at s = 0: +infinity for c > 0, -infinity for
/// c <= 0 (the facet or mean plane faces away: [`lambda_nu`] is infinite).
pub fn nu_of(c: f64, s: f64) -> f64 {
    if s > 0.0 {
        c / (std::f64::consts::SQRT_2 * s)
    } else if c > 0.0 {
        f64::INFINITY
    } else {
        f64::NEG_INFINITY
    }
}

/// The symmetric 2x2 matrix [[xx, xy], [xy, yy]].
pub fn cov(xx: f64, yy: f64, xy: f64) -> DMat2 {
    DMat2::from_cols(DVec2::new(xx, xy), DVec2::new(xy, yy))
}

/// lean's slope Gaussian's covariance (methods/lean.rs `slope_gaussian`, in f64) from
/// its mean slope `bbar` and second moments `moments` = (Bx^2, By^2, Bx By) averaged,
/// plus `extra` on the diagonal: the diagonal M - Bbar Bbar^T clamped at 0 before the
/// extra is added, the off-diagonal clamped to 0.999999 sqrt(xx yy) (positive
/// semi-definite under rounding). `extra` = 0 gives Sigma_n; 1 / alpha gives lean's
/// Sigma (its base lobe adds variance 1 / alpha).
pub fn slope_gaussian(bbar: DVec2, moments: [f64; 3], extra: f64) -> DMat2 {
    let sxx = (moments[0] - bbar.x * bbar.x).max(0.0) + extra;
    let syy = (moments[1] - bbar.y * bbar.y).max(0.0) + extra;
    let lim = (sxx * syy).sqrt() * 0.999_999;
    let sxy = (moments[2] - bbar.x * bbar.y).clamp(-lim, lim);
    cov(sxx, syy, sxy)
}

/// a^T S a.
#[inline]
fn quad(s: &DMat2, a: DVec2) -> f64 {
    a.dot(*s * a)
}

/// The masking of Gaussian slopes B ~ N(Bbar, Sigma_n) towards v, MATH.md's
/// "Gaussian slopes" (see the module header for the formulas).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViewMasking {
    /// v, normalised (tangent frame).
    pub v: DVec3,
    pub bbar: DVec2,
    pub sigma_n: DMat2,
    /// mu = tan e_v (+infinity for v.z = 1).
    pub mu: f64,
    /// m = -Bbar . d, the mean height slope along d = v.xy / |v.xy| (0 for v.z = 1,
    /// where d is undefined and unused).
    pub m: f64,
    /// sigma = (d^T Sigma_n d)^(1/2) (0 for v.z = 1).
    pub sigma: f64,
    /// nu = (mu - m) / (sqrt(2) sigma) = c_0 / (sqrt(2) s_0), [`nu_of`]'s limits.
    pub nu: f64,
    /// Lambda(nu) ([`lambda_nu`]).
    pub lambda: f64,
    /// c_0 = v.z + v.xy . Bbar = |v.xy| (mu - m) (v.z for v.z = 1): the mean plane's
    /// area seen per base area.
    pub c0: f64,
    /// s_0 = (v.xy^T Sigma_n v.xy)^(1/2) = |v.xy| sigma.
    pub s0: f64,
    /// Z_v = E[max(0, v.z + v.xy . B)] = G(c_0, s_0): the normals' area seen per base
    /// area, p_v's normaliser.
    pub z: f64,
    /// F_v = Phi((mu - m) / sigma) / (1 + Lambda(nu)): the seen base-area fraction
    /// (front-facing, times Smith's G1 = c_0 / Z_v).
    pub seen: f64,
}

impl ViewMasking {
    /// The masking towards `v` (normalised here) of slopes of mean `bbar` and
    /// covariance `sigma_n` (positive semi-definite: [`slope_gaussian`]).
    ///
    /// Panics unless v.z > 0.
    pub fn new(v: DVec3, bbar: DVec2, sigma_n: DMat2) -> ViewMasking {
        let v = v.normalize();
        assert!(v.z > 0.0, "a view from below the plane: {v}");
        let vxy = DVec2::new(v.x, v.y);
        let horizontal = vxy.length();
        let (mu, m, sigma) = if horizontal > 0.0 {
            let d = vxy / horizontal;
            (
                v.z / horizontal,
                -bbar.dot(d),
                quad(&sigma_n, d).max(0.0).sqrt(),
            )
        } else {
            (f64::INFINITY, 0.0, 0.0)
        };
        let c0 = v.z + vxy.dot(bbar);
        let s0 = quad(&sigma_n, vxy).max(0.0).sqrt();
        let nu = nu_of(c0, s0);
        let lambda = lambda_nu(nu);
        let front = if s0 > 0.0 {
            std_normal_cdf(c0 / s0)
        } else {
            f64::from(c0 > 0.0)
        };
        ViewMasking {
            v,
            bbar,
            sigma_n,
            mu,
            m,
            sigma,
            nu,
            lambda,
            c0,
            s0,
            z: g_pos(c0, s0),
            seen: front / (1.0 + lambda),
        }
    }

    /// Z_v's other form c_0 (1 + Lambda(nu)), where mu > m (c_0 > 0); None elsewhere
    /// (Z_v = G(c_0, s_0) holds for any mu - m).
    pub fn z_lambda_form(&self) -> Option<f64> {
        (self.c0 > 0.0).then(|| self.c0 * (1.0 + self.lambda))
    }

    /// P(v.n > 0) = Phi(c_0 / s_0): the front-facing share of the base area.
    pub fn front_facing(&self) -> f64 {
        if self.s0 > 0.0 {
            std_normal_cdf(self.c0 / self.s0)
        } else {
            f64::from(self.c0 > 0.0)
        }
    }

    /// Z_v = 0: every normal faces away from the eye (s_0 = 0, c_0 <= 0) or Z_v is below
    /// f64's range; masking is undefined and the caller keeps the unmasked lobe, counted.
    pub fn faces_away(&self) -> bool {
        !(self.z > 0.0)
    }

    /// The seen mean slope Bbar_v = Bbar + Sigma_n v.xy Phi(c_0 / s_0) / Z_v (Stein's
    /// lemma; Bbar where s_0 = 0, Sigma_n v.xy being 0 there); None where Z_v = 0
    /// ([`ViewMasking::faces_away`]: keep Bbar, counted).
    pub fn bbar_v(&self) -> Option<DVec2> {
        if self.faces_away() {
            return None;
        }
        if !(self.s0 > 0.0) {
            return Some(self.bbar);
        }
        let vxy = DVec2::new(self.v.x, self.v.y);
        let share = std_normal_cdf(self.c0 / self.s0) / self.z;
        Some(self.bbar + (self.sigma_n * vxy) * share)
    }
}

/// The lit share of what is seen under Smith's height-correlated G2 = 1 / (1 +
/// Lambda(v) + Lambda(l)) (Heitz 2014): (1 + Lambda(v)) / (1 + Lambda(v) + Lambda(l)),
/// each Lambda with its own nu ([`ViewMasking::lambda`] of v and of l). Limits: 0 where
/// Lambda(l) is infinite (the light at or below the sheared mean plane: nothing lit),
/// else 1 where Lambda(v) is (its limit).
pub fn g2_lit_share(lambda_v: f64, lambda_l: f64) -> f64 {
    if lambda_l == f64::INFINITY {
        return 0.0;
    }
    if lambda_v == f64::INFINITY {
        return 1.0;
    }
    (1.0 + lambda_v) / (1.0 + lambda_v + lambda_l)
}

/// lean+mask's conditional pieces for one footprint and view: B | t ~ N(B_c, Sigma_c)
/// with t = t_h - Bbar, and the masking factor rho_v(h) (module header).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LeanMask {
    /// The view's masking of the footprint's slopes.
    pub view: ViewMasking,
    /// lean's Sigma, the half-vector slopes' covariance (Sigma_n + I / alpha), as given.
    pub sigma: DMat2,
    /// K = Sigma_n Sigma^-1: B_c = Bbar + K t (0 where Sigma_n = 0). Sigma is inverted
    /// as lean's density does: widened by sqrt([`MIN_DET`]) on the diagonal where its
    /// determinant is below [`MIN_DET`].
    pub gain: DMat2,
    /// Sigma_c = Sigma_n - Sigma_n Sigma^-1 Sigma_n (symmetrised, its diagonal clamped
    /// at 0 against rounding): independent of t.
    pub sigma_c: DMat2,
    /// s_c = (v.xy^T Sigma_c v.xy)^(1/2).
    pub s_c: f64,
    /// K^T v.xy: v.xy . B_c = v.xy . Bbar + (K^T v.xy) . t.
    pub kv: DVec2,
}

impl LeanMask {
    /// The pieces for `view` and lean's Sigma `sigma` (positive definite in the model;
    /// [`slope_gaussian`] with extra 1 / alpha forms it from the moments).
    pub fn new(view: &ViewMasking, sigma: DMat2) -> LeanMask {
        let sn = view.sigma_n;
        let (gain, sigma_c) = if sn == DMat2::ZERO {
            (DMat2::ZERO, DMat2::ZERO)
        } else {
            let mut s = sigma;
            if s.determinant() < MIN_DET {
                s += DMat2::IDENTITY * MIN_DET.sqrt();
            }
            let gain = sn * s.inverse();
            let c = sn - gain * sn;
            let xy = 0.5 * (c.x_axis.y + c.y_axis.x);
            (gain, cov(c.x_axis.x.max(0.0), c.y_axis.y.max(0.0), xy))
        };
        let vxy = DVec2::new(view.v.x, view.v.y);
        LeanMask {
            view: *view,
            sigma,
            gain,
            sigma_c,
            s_c: quad(&sigma_c, vxy).max(0.0).sqrt(),
            kv: gain.transpose() * vxy,
        }
    }

    /// B_c = Bbar + Sigma_n Sigma^-1 t: the mean of the normals' slopes given the
    /// half-vector slope t_h = Bbar + t.
    pub fn conditional_mean(&self, t: DVec2) -> DVec2 {
        self.view.bbar + self.gain * t
    }

    /// E[max(0, v.z + v.xy . B) | t] = G(v.z + v.xy . B_c, s_c): the seen area per base
    /// area of the normals behind half-vector slope Bbar + t (its mean over t is Z_v).
    pub fn seen_given(&self, t: DVec2) -> f64 {
        g_pos(self.view.c0 + self.kv.dot(t), self.s_c)
    }

    /// rho_v at half-vector slope t_h = Bbar + t (t = (h.x, h.y) / h.z - Bbar):
    /// G(v.z + v.xy . B_c, s_c) / Z_v, the factor masking puts on f_A(h). None where
    /// Z_v = 0 ([`ViewMasking::faces_away`]): keep f_A (rho_v = 1), counted.
    pub fn rho(&self, t: DVec2) -> Option<f64> {
        (!self.view.faces_away()).then(|| self.seen_given(t) / self.view.z)
    }

    /// rho_v at half vector `h` (tangent frame, h.z > 0): [`LeanMask::rho`] at
    /// t = (h.x, h.y) / h.z - Bbar. Panics unless h.z > 0.
    pub fn rho_at(&self, h: DVec3) -> Option<f64> {
        assert!(h.z > 0.0, "a half vector below the plane: {h}");
        self.rho(DVec2::new(h.x / h.z, h.y / h.z) - self.view.bbar)
    }
}
