//! The closed forms of masking.rs (MATH.md, "Masking of a prefiltered NDF") against
//! quadrature over the slope Gaussian, and Lambda against exact values and pbrt-v3's
//! rational fit.
//!
//! The quadrature ([`expect`]) is composite Gauss-Legendre (32 panels of 8 points a side,
//! over +-12 standard deviations) on the joint Gaussian density itself, in the slopes'
//! own coordinates: the inner variable is the one along which the integrand's kink (the
//! line v.z + v.xy . B = 0, where max(0, .) bends or the front-facing step jumps) moves
//! least, its interval centred on the conditional mean and split at the kink, so every
//! piece is smooth and the rule converges far below the tolerances.

use glam::{DMat2, DVec2, DVec3};

use super::*;
use crate::lobes::quadrature::gauss_legendre;

/// Half-width of the quadrature's box, in standard deviations.
const SPAN: f64 = 12.0;
/// Panels a side, and Gauss-Legendre points a panel.
const PANELS: usize = 32;
const POINTS: usize = 8;

/// The unit view of elevation `e_deg` degrees and azimuth `phi` radians.
fn view(e_deg: f64, phi: f64) -> DVec3 {
    let e = e_deg.to_radians();
    DVec3::new(e.cos() * phi.cos(), e.cos() * phi.sin(), e.sin())
}

/// The nodes and weights of composite Gauss-Legendre on [a, b] ([`PANELS`] panels of
/// [`POINTS`] points), the interval also split at `split` when it lies inside.
fn rule(a: f64, b: f64, split: Option<f64>, gl: &(Vec<f64>, Vec<f64>)) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut cuts: Vec<f64> = (0..=PANELS)
        .map(|k| a + (b - a) * k as f64 / PANELS as f64)
        .collect();
    if let Some(s) = split.filter(|s| *s > a && *s < b) {
        cuts.push(s);
        cuts.sort_by(f64::total_cmp);
    }
    for w in cuts.windows(2) {
        let (mid, half) = (0.5 * (w[0] + w[1]), 0.5 * (w[1] - w[0]));
        for (x, wt) in gl.0.iter().zip(&gl.1) {
            out.push((mid + half * x, half * wt));
        }
    }
    out
}

/// E[f(B)], B ~ N(`mean`, `s`) (s positive definite), by quadrature of f times the
/// joint density; `kink` = (a_0, a): the line a_0 + a . B = 0 where f may bend or jump.
fn expect<const N: usize>(
    mean: DVec2,
    s: DMat2,
    kink: Option<(f64, DVec2)>,
    f: impl Fn(DVec2) -> [f64; N],
) -> [f64; N] {
    let gl = gauss_legendre(POINTS);
    let (sxx, syy, sxy) = (s.x_axis.x, s.y_axis.y, s.x_axis.y);
    let det = sxx * syy - sxy * sxy;
    assert!(det > 0.0, "not positive definite: {s}");
    let inv = s.inverse();
    let norm = 1.0 / (std::f64::consts::TAU * det.sqrt());
    // Inner axis i: the kink's line moves least along the other (outer) axis j.
    let i = match kink {
        Some((_, a)) if a.y.abs() > a.x.abs() => 1,
        _ => 0,
    };
    let j = 1 - i;
    let (sii, sjj) = (s.col(i)[i], s.col(j)[j]);
    let cond_sd = (sii - sxy * sxy / sjj).sqrt();
    let mut acc = [0.0; N];
    let outer = rule(
        mean[j] - SPAN * sjj.sqrt(),
        mean[j] + SPAN * sjj.sqrt(),
        None,
        &gl,
    );
    for (bj, wj) in outer {
        let cm = mean[i] + sxy / sjj * (bj - mean[j]);
        let split = kink.and_then(|(a0, a)| (a[i] != 0.0).then(|| -(a0 + a[j] * bj) / a[i]));
        for (bi, wi) in rule(cm - SPAN * cond_sd, cm + SPAN * cond_sd, split, &gl) {
            let mut b = DVec2::ZERO;
            b[i] = bi;
            b[j] = bj;
            let d = b - mean;
            let p = norm * (-0.5 * d.dot(inv * d)).exp();
            for (a, v) in acc.iter_mut().zip(f(b)) {
                *a += wi * wj * p * v;
            }
        }
    }
    acc
}

fn covariances() -> [DMat2; 4] {
    [
        cov(0.05, 0.2, 0.04),
        cov(0.5, 0.02, -0.05),
        cov(0.01, 0.012, 0.002),
        cov(1.5, 0.8, 0.6),
    ]
}

const MEANS: [DVec2; 3] = [DVec2::ZERO, DVec2::new(0.3, -0.2), DVec2::new(-0.6, 0.45)];
const ELEVATIONS: [f64; 10] = [2.0, 5.0, 10.0, 20.0, 30.0, 45.0, 60.0, 75.0, 85.0, 89.0];
const AZIMUTHS: [f64; 3] = [0.3, 2.0, 4.1];

/// The sweep: every elevation, azimuth, mean slope and covariance.
fn sweep() -> Vec<(DVec3, DVec2, DMat2)> {
    let mut out = Vec::new();
    for e in ELEVATIONS {
        for phi in AZIMUTHS {
            for b in MEANS {
                for s in covariances() {
                    out.push((view(e, phi), b, s));
                }
            }
        }
    }
    out
}

#[test]
fn the_two_sided_erfc_and_the_normal_cdf() {
    // erfc(x) = 1 - erf(x) at exact erf values (Numerical Recipes' 1.2e-7 fractional).
    for (x, erf) in [
        (0.1, 0.112_462_916_018_284_9),
        (0.5, 0.520_499_877_813_046_5),
        (1.0, 0.842_700_792_949_714_9),
        (2.0, 0.995_322_265_018_952_7),
    ] {
        for (got, want) in [(erfc(x), 1.0 - erf), (erfc(-x), 1.0 + erf)] {
            assert!(
                ((got - want) / want).abs() < 1.2e-7,
                "erfc({x}) {got} vs {want}"
            );
        }
    }
    assert_eq!(std_normal_cdf(f64::INFINITY), 1.0);
    assert_eq!(std_normal_cdf(f64::NEG_INFINITY), 0.0);
    assert!((std_normal_cdf(0.0) - 0.5).abs() < 1e-7);
}

/// G(c, s) = E[max(0, X)]: high-precision values (40 digits, both branches and deep in
/// the tail), G(c, 0) = max(0, c), G(0, s) = s phi(0), G(c, s) - G(-c, s) = c, and
/// continuity where the continued fraction takes over (c / s = -3).
#[test]
fn g_pos_is_the_mean_of_the_positive_part() {
    for (c, s, want, tol) in [
        (-2.9, 1.0, 5.416_738_486_621_439e-4, 3e-6),
        (0.7, 0.3, 0.700_995_836_688_061_1, 3e-7),
        (2.0, 0.5, 2.000_003_572_629_216, 3e-7),
        (-3.1, 1.0, 2.672_490_952_230_140_2e-4, 1e-12),
        (-5.0, 1.0, 5.346_165_533_832_815e-8, 1e-12),
        (-10.0, 1.0, 7.474_560_254_589_328e-25, 1e-12),
        (-1.5, 0.05, 8.159_783_670_457_415e-201, 1e-12),
    ] {
        let got = g_pos(c, s);
        assert!(
            ((got - want) / want).abs() < tol,
            "G({c}, {s}) = {got}, not {want}"
        );
    }
    for c in [-1.0, 0.0, 0.3] {
        assert_eq!(g_pos(c, 0.0), c.max(0.0));
    }
    assert!((g_pos(0.0, 0.4) - 0.4 * std_normal_pdf(0.0)).abs() < 1e-9);
    for (c, s) in [(0.2, 0.1), (1.3, 0.7), (0.05, 2.0)] {
        assert!((g_pos(c, s) - g_pos(-c, s) - c).abs() < 1e-7 * (1.0 + c));
    }
    let (below, above) = (g_pos(-3.0 - 1e-12, 1.0), g_pos(-3.0 + 1e-12, 1.0));
    assert!(((below - above) / above).abs() < 2e-6, "{below} {above}");
}

/// Lambda(nu): exact values from erf's (to NR erfc's 1.2e-7), pbrt-v3's rational fit
/// of Beckmann's Lambda (in a = nu: its own error, measured with exact erf, is up to
/// 3.0e-3 in G1 = 1 / (1 + Lambda), at a = 1.4), decreasing with the derivative
/// -exp(-nu^2) / (2 sqrt(pi) nu^2), and the chosen limits.
#[test]
fn lambda_nu_is_beckmanns_lambda() {
    let sqrt_pi = std::f64::consts::PI.sqrt();
    let exact = |nu: f64, erf: f64| (erf - 1.0) / 2.0 + (-nu * nu).exp() / (2.0 * nu * sqrt_pi);
    for (nu, erf) in [
        (0.1, 0.112_462_916_018_284_9),
        (0.5, 0.520_499_877_813_046_5),
        (1.0, 0.842_700_792_949_714_9),
        (2.0, 0.995_322_265_018_952_7),
    ] {
        let (got, want) = (lambda_nu(nu), exact(nu, erf));
        assert!((got - want).abs() < 1.2e-7, "Lambda({nu}) {got} vs {want}");
    }
    assert!((lambda_nu(1.0) - 0.025_127_270_830_006_14).abs() < 1e-7);
    // pbrt-v3 BeckmannDistribution::Lambda with a = 1 / (alpha tan theta) = nu.
    let pbrt = |a: f64| {
        if a >= 1.6 {
            0.0
        } else {
            (1.0 - 1.259 * a + 0.396 * a * a) / (3.535 * a + 2.181 * a * a)
        }
    };
    let mut worst: f64 = 0.0;
    for a in [
        0.05, 0.1, 0.2, 0.3, 0.5, 0.6, 0.8, 1.0, 1.2, 1.4, 1.59, 1.6, 2.0, 3.0,
    ] {
        let d = (g1_nu(a) - 1.0 / (1.0 + pbrt(a))).abs();
        worst = worst.max(d);
        assert!(
            d < 3.5e-3,
            "G1 at nu = {a}: {} vs pbrt {}",
            g1_nu(a),
            pbrt(a)
        );
    }
    println!("lambda_nu: largest |G1 - G1_pbrt| over the points: {worst:.2e}");
    let mut prev = f64::INFINITY;
    for k in 1..=600 {
        let nu = k as f64 * 0.01;
        let l = lambda_nu(nu);
        assert!(
            l < prev && l >= 0.0,
            "not decreasing at {nu}: {l} after {prev}"
        );
        prev = l;
    }
    for nu in [0.2, 0.7, 1.5] {
        let h = 1e-4;
        let slope = (lambda_nu(nu + h) - lambda_nu(nu - h)) / (2.0 * h);
        let want = -(-nu * nu).exp() / (2.0 * sqrt_pi * nu * nu);
        assert!(
            ((slope - want) / want).abs() < 1e-3,
            "dLambda at {nu}: {slope} vs {want}"
        );
    }
    assert_eq!(lambda_nu(0.0), f64::INFINITY);
    assert_eq!(lambda_nu(-0.5), f64::INFINITY);
    assert_eq!(lambda_nu(f64::NEG_INFINITY), f64::INFINITY);
    assert_eq!(lambda_nu(f64::INFINITY), 0.0);
    assert!(lambda_nu(1e-12) > 1e10 && lambda_nu(f64::NAN).is_nan());
    assert_eq!((g1_nu(0.0), g1_nu(f64::INFINITY)), (0.0, 1.0));
    assert_eq!(nu_of(0.3, 0.0), f64::INFINITY);
    assert_eq!(nu_of(0.0, 0.0), f64::NEG_INFINITY);
}

/// Over the sweep (elevations 2 to 89 degrees, three azimuths, three mean slopes, four
/// anisotropic covariances), by quadrature over B ~ N(Bbar, Sigma_n):
/// - Z_v = E[max(0, v.z + v.xy . B)] equals G(c_0, s_0), and c_0 (1 + Lambda(nu)) where
///   mu > m, to 1e-5 relative;
/// - F_v: what the quadrature gives is P(v.z + v.xy . B > 0) c_0 / Z_v, the front-facing
///   share times Smith's G1 = (the mean plane's seen area c_0) / (the normals' seen area
///   Z_v); it equals Phi((mu - m) / sigma) / (1 + Lambda(nu)) to 1e-5 relative where
///   mu > m (the closed form's domain; F_v = 0 elsewhere, checked). This checks the closed
///   form of Smith's seen fraction, not Smith's model itself;
/// - Bbar_v equals E[B max(0, v.z + v.xy . B)] / Z_v to 1e-5 (1 + |Bbar_v|).
#[test]
fn z_v_f_v_and_the_seen_mean_slope_match_quadrature() {
    let (mut n, mut lambda_form, mut worst_z, mut worst_f, mut worst_b) =
        (0, 0, 0.0f64, 0.0f64, 0.0f64);
    for (v, bbar, sn) in sweep() {
        let mk = ViewMasking::new(v, bbar, sn);
        let vxy = DVec2::new(v.x, v.y);
        let [z, front, bx, by] = expect(bbar, sn, Some((v.z, vxy)), |b| {
            let x = v.z + vxy.dot(b);
            let pos = x.max(0.0);
            [pos, f64::from(x > 0.0), b.x * pos, b.y * pos]
        });
        let ctx = format!("v {v:?} bbar {bbar} sigma_n {sn}: mu {} m {}", mk.mu, mk.m);
        let rel = |a: f64, b: f64| ((a - b) / b).abs();
        assert!(rel(mk.z, z) < 1e-5, "Z_v {} vs quadrature {z}: {ctx}", mk.z);
        worst_z = worst_z.max(rel(mk.z, z));
        if let Some(zl) = mk.z_lambda_form() {
            assert!(mk.mu > mk.m);
            assert!(rel(zl, z) < 1e-5, "c0 (1 + Lambda) {zl} vs {z}: {ctx}");
            let fq = front * mk.c0 / z;
            assert!(rel(mk.seen, fq) < 1e-5, "F_v {} vs {fq}: {ctx}", mk.seen);
            worst_f = worst_f.max(rel(mk.seen, fq));
            lambda_form += 1;
        } else {
            assert!(mk.mu <= mk.m && mk.seen == 0.0, "{ctx}");
        }
        assert!(
            (mk.front_facing() - front).abs() < 1e-6,
            "P(v.n > 0): {ctx}"
        );
        let bv = mk.bbar_v().expect("Z_v > 0");
        let bq = DVec2::new(bx, by) / z;
        let d = (bv - bq).length() / (1.0 + bv.length());
        assert!(d < 1e-5, "Bbar_v {bv} vs {bq}: {ctx}");
        worst_b = worst_b.max(d);
        n += 1;
    }
    println!(
        "masking over {n} cases ({lambda_form} with mu > m): largest relative error of Z_v \
         {worst_z:.1e}, of F_v {worst_f:.1e}, of Bbar_v {worst_b:.1e}"
    );
    assert!(
        lambda_form > n / 2 && lambda_form < n,
        "the sweep covers both sides of mu = m"
    );
}

/// Looking straight down: mu infinite, Lambda 0, Z_v = c_0 = 1, everything seen.
#[test]
fn looking_straight_down_masks_nothing_on_the_mean_plane() {
    let mk = ViewMasking::new(DVec3::Z, DVec2::new(0.4, -0.1), cov(0.1, 0.2, 0.05));
    assert_eq!(
        (mk.mu, mk.lambda, mk.z, mk.seen),
        (f64::INFINITY, 0.0, 1.0, 1.0)
    );
    assert_eq!(mk.bbar_v(), Some(DVec2::new(0.4, -0.1)));
}

/// The height-correlated G2's lit share: (1 + Lambda_v) / (1 + Lambda_v + Lambda_l) in
/// [0, 1], 1 with the light overhead, 1 / (1 + Lambda_l) = G1(l) when v masks nothing,
/// at least G1(l) (correlation lights more of the seen than independence), and the
/// chosen limits.
#[test]
fn the_lit_share_of_what_is_seen() {
    let (bbar, sn) = (DVec2::new(0.1, 0.2), cov(0.08, 0.05, 0.01));
    for ev in [5.0, 30.0, 70.0] {
        for el in [3.0, 20.0, 60.0, 90.0] {
            let mv = ViewMasking::new(view(ev, 0.5), bbar, sn);
            let ml = ViewMasking::new(view(el, 2.5), bbar, sn);
            let share = g2_lit_share(mv.lambda, ml.lambda);
            let want = (1.0 + mv.lambda) / (1.0 + mv.lambda + ml.lambda);
            assert_eq!(share, want);
            assert!((0.0..=1.0).contains(&share));
            assert!(share >= 1.0 / (1.0 + ml.lambda) - 1e-15);
            if el == 90.0 {
                assert_eq!(share, 1.0);
            }
        }
    }
    assert_eq!(g2_lit_share(0.0, 0.7), 1.0 / 1.7);
    assert_eq!(g2_lit_share(0.3, f64::INFINITY), 0.0);
    assert_eq!(g2_lit_share(f64::INFINITY, 0.3), 1.0);
    assert_eq!(g2_lit_share(f64::INFINITY, f64::INFINITY), 0.0);
}

/// lean+mask: by quadrature over t ~ N(0, Sigma), Sigma = Sigma_n + I / alpha (lean's),
/// the mean of rho_v is 1 to 1e-6 (the mean over t of E[max(0, v.z + v.xy . B) | t] is
/// Z_v), over the sweep's elevations with the first azimuth and alpha = 2, 20, 200; and
/// the conditional pieces satisfy the law of total variance Sigma_c + K Sigma K^T =
/// Sigma_n.
#[test]
fn rho_v_has_mean_one_over_the_half_vector_slopes() {
    let mut worst: f64 = 0.0;
    for e in ELEVATIONS {
        for bbar in MEANS {
            for sn in covariances() {
                for alpha in [2.0, 20.0, 200.0] {
                    let v = view(e, AZIMUTHS[0]);
                    let mk = ViewMasking::new(v, bbar, sn);
                    let sigma = sn + DMat2::IDENTITY / alpha;
                    let lm = LeanMask::new(&mk, sigma);
                    let total = lm.sigma_c + lm.gain * sigma * lm.gain.transpose();
                    assert!(
                        (total - sn)
                            .abs()
                            .to_cols_array()
                            .iter()
                            .all(|d| *d < 1e-12)
                    );
                    let [mean] = expect(DVec2::ZERO, sigma, Some((mk.c0, lm.kv)), |t| {
                        [lm.rho(t).unwrap()]
                    });
                    worst = worst.max((mean - 1.0).abs());
                    assert!(
                        (mean - 1.0).abs() < 1e-6,
                        "E_t[rho_v] = {mean}: e {e} bbar {bbar} sigma_n {sn} alpha {alpha}"
                    );
                }
            }
        }
    }
    println!("lean+mask: largest |E_t[rho_v] - 1| {worst:.1e}");
}

/// Level 0 (Sigma_n = 0, lean's Sigma = I / alpha): rho_v = 1 for every t where v.n > 0,
/// Z_v = v.n / n.z, F_v = 1 and Bbar_v = Bbar; where v.n <= 0, Z_v = 0 and the guard
/// answers None (keep f_A, counted). slope_gaussian gives Sigma_n = 0 from one texel's
/// moments.
#[test]
fn at_level_0_masking_keeps_a_front_facing_lobe() {
    let n = DVec3::new(0.3, -0.5, 0.8).normalize();
    let bbar = DVec2::new(n.x / n.z, n.y / n.z);
    let sn = slope_gaussian(
        bbar,
        [bbar.x * bbar.x, bbar.y * bbar.y, bbar.x * bbar.y],
        0.0,
    );
    assert_eq!(sn, DMat2::ZERO);
    let sigma = slope_gaussian(
        bbar,
        [bbar.x * bbar.x, bbar.y * bbar.y, bbar.x * bbar.y],
        0.05,
    );
    assert_eq!(sigma, cov(0.05, 0.05, 0.0));
    let (mut front, mut away) = (0, 0);
    for e in ELEVATIONS {
        for phi in [0.0, 1.0, 2.0, 3.0, 4.0, 5.0] {
            let v = view(e, phi);
            let mk = ViewMasking::new(v, bbar, sn);
            let lm = LeanMask::new(&mk, sigma);
            if v.dot(n) > 0.0 {
                assert!((mk.z - v.dot(n) / n.z).abs() < 1e-12);
                assert_eq!((mk.lambda, mk.seen, mk.bbar_v()), (0.0, 1.0, Some(bbar)));
                for t in [DVec2::ZERO, DVec2::new(0.3, -0.7), DVec2::new(-2.0, 1.0)] {
                    assert_eq!(lm.conditional_mean(t), bbar);
                    assert_eq!(lm.rho(t), Some(1.0));
                }
                front += 1;
            } else {
                assert!(mk.faces_away() && mk.seen == 0.0 && mk.z_lambda_form().is_none());
                assert_eq!((lm.rho(DVec2::ZERO), mk.bbar_v()), (None, None));
                away += 1;
            }
        }
    }
    assert!(front > 0 && away > 0, "{front} {away}");
}

/// rho_v moves weight towards the half-vectors whose normals face the eye: with the
/// eye towards +x, a half-vector slope t along +x (normals tilted towards the eye) gets
/// rho_v > 1, one along -x rho_v < 1.
#[test]
fn rho_v_favours_the_normals_facing_the_eye() {
    let sn = cov(0.2, 0.1, 0.0);
    let mk = ViewMasking::new(view(20.0, 0.0), DVec2::ZERO, sn);
    let lm = LeanMask::new(&mk, sn + DMat2::IDENTITY * 0.05);
    let (towards, away) = (
        lm.rho(DVec2::new(0.5, 0.0)).unwrap(),
        lm.rho(DVec2::new(-0.5, 0.0)).unwrap(),
    );
    assert!(towards > 1.0 && away < 1.0, "{towards} {away}");
    let h = DVec3::new(0.5, 0.0, 1.0).normalize();
    assert_eq!(lm.rho_at(h), Some(towards));
    let bv = mk.bbar_v().unwrap();
    assert!(bv.x > 0.0 && bv.y.abs() < 1e-15, "{bv}");
}
