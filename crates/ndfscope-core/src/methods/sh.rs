//! **Spherical harmonics** (Han, Sun, Ramamoorthi & Grinspun 2007).
//!
//! Stores: p_lm = Y_lm(n), the real orthonormal spherical harmonics of the normal up to
//! order L (bands 0..=L, (L+1)^2 numbers: 64 at the default L = 7, Han et al.'s choice;
//! L is a setting, 1..=12), all averaged by the MIP reduction. The averaged p_lm are
//! exactly the SH coefficients of the footprint's distribution of normals, cut off at
//! band L: nothing is lost to the averaging, only to the truncation.
//!
//! Evaluates: the shading is the distribution convolved with a lobe that depends only on
//! n.h, so by the Funk-Hecke theorem each band is just scaled:
//! f_A(h) = max(0, sum_l lambda_l sum_m p_lm Y_lm(h)) with
//! lambda_l = 2 pi int_{-1}^{1} k(t) P_l(t) dt, exact for each band. For the specular
//! lobe k(t) = (alpha+1)/(2 pi) max(0, t)^alpha; for the diffuse term k(t) = max(0, t)/pi
//! (lambda = 1, 2/3, 1/4, 0, -1/24, 0, 1/64, ...). lambda_0 = 1, so f_A before the clamp
//! integrates to exactly 1. Its NDF is sum_l g_l sum_m p_lm Y_lm(n), clamped at 0, with
//! g_l = exp(-l(l+1) blur/2) (the heat kernel on the sphere, variance `blur`); with no
//! blur it is the truncated series of the normals themselves, rings and all.
//!
//! Gets right: any shape of distribution, as long as it is smooth. Two facet directions
//! (a V-groove) give two lobes, scratches give elongated ones, and all of it filters
//! linearly, exactly as MIP hardware filters.
//!
//! Gets wrong: sharp lobes. Band l of the lobe falls off roughly as
//! exp(-l^2 / (2 alpha)), so L must grow like sqrt(alpha) and the storage like alpha.
//! Cut off at band L, even a single normal's lobe comes out blurred (a lower, wider
//! peak) and ringing (side rings, and negative values that the clamp hides). Relative L2
//! error of one normal's lobe, (truncated - exact) / exact over the sphere, at L = 7:
//! 4% at alpha = 10, 21% at alpha = 20, 53% at alpha = 50 (peak at 96%, 79%, 47% of the
//! true one); at L = 12: 0.003%, 1.3%, 19%. Shiny materials (alpha in the hundreds) are
//! out of reach of any affordable L. The diffuse kernel has a kink at the horizon and is
//! 2.8% off in L2 at L = 7, 1.1% at L = 12. And it is the most expensive method here:
//! 64 floats per texel at L = 7, 169 at L = 12.
//!
//! Under GGX ([`ggx`]): stores q_lm = lambda_l(alpha_x) Y_lm(n_x), the Funk-Hecke
//! factors of each texel's own GGX lobe folded into its coefficients (so R_k stays
//! exact with a varying roughness), then the unweighted bands 0..2 for the diffuse term
//! and the mean roughness: (L+1)^2 + 10 numbers. f_A(h) = max(0, sum q_lm Y_lm(h)).
//! Measured at level 0 against the ground truth at roughness 0.3 (alpha 0.09, a sharp
//! lobe for SH), RMSE / max: 1.1e-1 at L = 7.
//!
//! Under an environment (Han et al.'s own use, with Ramamoorthi & Hanrahan's frequency-
//! space rendering): the diffuse term is one SH product, sum_lm lambda_l e_lm p_lm with
//! e_lm the SH of the clipped environment E' (exact for the bands kept); the specular
//! term is sum_lm lambda_l(alpha) p_lm g_lm(v) with g_lm(v) = int E'(l)
//! Y_lm(normalize(l + v)) dl, the environment projected in the half-vector terms in which
//! the lobe is zonal (Parseval's inner product, no reflection warp), clamped at 0 at the
//! end. Exact for the truncated lobe; its error is the order, as under one light. It
//! costs one projection g_lm per view direction.
//!
//! Source: C. Han, B. Sun, R. Ramamoorthi and E. Grinspun, "Frequency domain normal map
//! filtering", SIGGRAPH 2007.

pub mod ggx;

use super::{
    BakeKey, Base, EnvRead, Evaluator, Expect, Method, MethodEntry, MethodInfo, MethodSettings,
    Setting, Stat, TableRow, Texel, VGroove,
};
use crate::lobes::brdf::{diffuse_lambdas, specular_lambdas};
use crate::lobes::sh::{self, MAX_COEFFS, coeff_count};
use glam::Vec3;
use std::cell::Cell;
use std::sync::Arc;

pub static INFO: MethodInfo = MethodInfo {
    id: "sh",
    name: "Spherical harmonics (Han et al. 2007)",
    source: include_str!("sh.rs"),
    wgsl: concat!("const MAX_LAYERS: u32 = 45u;\n", include_str!("sh.wgsl")),
    settings: &[&SH_ORDER],
    default_pane: true,
    color: None,
    expect: EXPECT,
    table: TableRow {
        stores: "Y_lm(n), (L+1)^2 (64 at L = 7)",
        right: "any smooth distribution, exactly filtered; multi-modal",
        wrong: "sharp lobes: at L = 7 the lobe's L2 error is 4% at alpha 10, 21% at 20, 53% at 50; ringing",
    },
    env: EnvRead::ShProduct,
    rule: None,
};

/// What the shared tests hold sh to (its colour carrier shares it).
pub const EXPECT: Expect = Expect {
    exact_at_level0: false,
    lobe_is_density: false,
    vgroove: VGroove::Symmetric,
    filters_the_ndf: true,
};

pub const ENTRY: MethodEntry = MethodEntry {
    info: &INFO,
    make: |s: &MethodSettings| Arc::new(Sh::new(s.get(&SH_ORDER))),
};

/// The order L: bands 0..=L, (L+1)^2 coefficients (Han et al. used 7).
pub static SH_ORDER: Setting = Setting {
    key: "sh_order",
    label: "SH order L",
    help: "SH order L: bands 0..=L, (L+1)^2 coefficients",
    min: 1,
    max: sh::MAX_ORDER,
    default: 7,
};

/// The SH method of order L (bands 0..=L).
pub struct Sh {
    order: usize,
}

impl Sh {
    /// Order clamped to 1..=12.
    pub fn new(order: usize) -> Self {
        Sh {
            order: SH_ORDER.clamp(order),
        }
    }

    pub fn order(&self) -> usize {
        self.order
    }
}

impl Method for Sh {
    fn info(&self) -> &'static MethodInfo {
        &INFO
    }
    fn channels(&self) -> usize {
        coeff_count(self.order)
    }
    fn bake_key(&self) -> BakeKey {
        BakeKey {
            id: INFO.id,
            values: vec![self.order],
        }
    }
    fn with_base(self: Arc<Self>, base: Base) -> Arc<dyn Method> {
        match base {
            Base::BlinnPhong => self,
            Base::Ggx { roughness } => Arc::new(ggx::ShGgx::new(self.order, roughness)),
        }
    }
    fn encode(&self, n: Vec3, out: &mut [f32]) {
        sh::eval(self.order, n, out);
    }
    fn evaluator(&self, alpha: f32) -> Box<dyn Evaluator> {
        Box::new(ShEval::new(self.order, alpha))
    }
}

/// Evaluation of order-L coefficients for one exponent: the Funk-Hecke factors, spread
/// over each band's 2l+1 coefficients.
pub struct ShEval {
    order: usize,
    spec: [f32; MAX_COEFFS],
    diff: [f32; MAX_COEFFS],
}

/// `lam[l]` repeated 2l+1 times.
fn per_coeff(lam: &[f64]) -> [f32; MAX_COEFFS] {
    let mut out = [0.0f32; MAX_COEFFS];
    for (l, v) in lam.iter().enumerate() {
        out[l * l..(l + 1) * (l + 1)].fill(*v as f32);
    }
    out
}

impl ShEval {
    pub fn new(order: usize, alpha: f32) -> Self {
        let order = order.min(sh::MAX_ORDER);
        ShEval {
            order,
            spec: per_coeff(&specular_lambdas(alpha, order)),
            diff: per_coeff(&diffuse_lambdas(order)),
        }
    }

    /// Number of coefficients used: `min(p.len(), (L+1)^2)`.
    #[inline]
    fn n(&self, p: &[f32]) -> usize {
        p.len().min(coeff_count(self.order))
    }

    /// sum_i w_i p_i Y_i(d).
    #[inline]
    fn series(&self, w: &[f32; MAX_COEFFS], p: &[f32], d: Vec3) -> f32 {
        let n = self.n(p);
        let mut y = [0.0f32; MAX_COEFFS];
        sh::eval(self.order, d, &mut y);
        let mut s = 0.0f32;
        for i in 0..n {
            s += w[i] * p[i] * y[i];
        }
        s
    }

    /// sum_i w_i p_i c_i over the coefficients used: a texel's series against an
    /// environment's coefficients (see the header, "Under an environment").
    pub fn env_series(&self, w: &[f32; MAX_COEFFS], p: &[f32], c: &[Vec3]) -> Vec3 {
        (0..self.n(p)).map(|i| c[i] * (w[i] * p[i])).sum()
    }

    /// The specular series before the clamp (it integrates to 1 over the sphere).
    pub fn specular_unclamped(&self, p: &[f32], h: Vec3) -> f32 {
        self.series(&self.spec, p, h)
    }

    /// The diffuse series before the clamp.
    pub fn diffuse_unclamped(&self, p: &[f32], l: Vec3) -> f32 {
        self.series(&self.diff, p, l)
    }

    /// The NDF series before the clamp, bands damped by exp(-l(l+1) blur / 2).
    pub fn ndf_unclamped(&self, p: &[f32], n: Vec3, blur: f32) -> f32 {
        self.series(&self.blur_factors(blur), p, n)
    }

    /// exp(-l(l+1) blur / 2) per coefficient (blur below 0 reads as 0).
    fn blur_factors(&self, blur: f32) -> [f32; MAX_COEFFS] {
        let mut g = [0.0f32; MAX_COEFFS];
        let blur = blur.max(0.0);
        for l in 0..=self.order {
            let v = (-((l * (l + 1)) as f32) * blur * 0.5).exp();
            g[l * l..(l + 1) * (l + 1)].fill(v);
        }
        g
    }
}

/// A texel: its coefficients (each direction evaluates the basis anew) and the NDF's
/// band factors at the last blur asked for.
struct ShTexel<'a> {
    e: &'a ShEval,
    p: &'a [f32],
    blur: Cell<Option<(u32, [f32; MAX_COEFFS])>>,
}

impl Texel for ShTexel<'_> {
    fn specular(&self, h: Vec3) -> f32 {
        self.e.specular_unclamped(self.p, h).max(0.0)
    }
    fn diffuse(&self, l: Vec3) -> f32 {
        self.e.diffuse_unclamped(self.p, l).max(0.0)
    }
    fn ndf(&self, n: Vec3, blur: f32) -> f32 {
        let g = match self.blur.get() {
            Some((b, g)) if b == blur.to_bits() => g,
            _ => {
                let g = self.e.blur_factors(blur);
                self.blur.set(Some((blur.to_bits(), g)));
                g
            }
        };
        self.e.series(&g, self.p, n).max(0.0)
    }
    fn env_diffuse(&self, env: &crate::lighting::Lighting) -> Vec3 {
        self.e
            .env_series(&self.e.diff, self.p, env.sh())
            .max(Vec3::ZERO)
    }
    fn env_specular(&self, env: &crate::lighting::Lighting, v: Vec3) -> Vec3 {
        self.e
            .env_series(&self.e.spec, self.p, &env.half_sh(v))
            .max(Vec3::ZERO)
    }
}

impl Evaluator for ShEval {
    fn prepare<'a>(&'a self, p: &'a [f32]) -> Box<dyn Texel + 'a> {
        Box::new(ShTexel {
            e: self,
            p,
            blur: Cell::new(None),
        })
    }
    fn stats(&self, p: &[f32]) -> Vec<Stat> {
        let n = self.n(p);
        let bands = (0..=self.order)
            .map(|l| {
                let r = (l * l).min(n)..((l + 1) * (l + 1)).min(n);
                p[r].iter().map(|v| v * v).sum()
            })
            .collect();
        vec![
            Stat::new("band energies (sum_m p_lm^2, l = 0..L)", bands),
            Stat::new("order", vec![self.order as f32]),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lobes::brdf::{blinn_phong, lambert};
    use crate::lobes::sh::tests::sphere_rule;
    use crate::map::NormalMap;
    use crate::pyramid;

    fn v3(d: [f64; 3]) -> Vec3 {
        Vec3::new(d[0] as f32, d[1] as f32, d[2] as f32)
    }

    fn enc(m: &Sh, n: Vec3) -> Vec<f32> {
        let mut p = vec![0.0; m.channels()];
        m.encode(n, &mut p);
        p
    }

    /// Weighted average of encodings (a footprint).
    fn footprint(m: &Sh, normals: &[(Vec3, f32)]) -> Vec<f32> {
        let mut p = vec![0.0; m.channels()];
        for (n, w) in normals {
            for (a, b) in p.iter_mut().zip(enc(m, n.normalize())) {
                *a += w * b;
            }
        }
        p
    }

    /// Relative L2 error over the sphere of `f` against `g`, and the integral of `f`.
    fn rel_l2(
        rule: &[([f64; 3], f64)],
        f: impl Fn(Vec3) -> f32,
        g: impl Fn(Vec3) -> f32,
    ) -> (f64, f64) {
        let (mut e, mut n, mut int) = (0.0, 0.0, 0.0);
        for (d, w) in rule {
            let (a, b) = (f(v3(*d)) as f64, g(v3(*d)) as f64);
            e += w * (a - b) * (a - b);
            n += w * b * b;
            int += w * a;
        }
        ((e / n).sqrt(), int)
    }

    /// Same relative error from the lambdas alone (Parseval, zonal lobe).
    fn parseval(alpha: f64, order: usize) -> f64 {
        let lam = crate::lobes::brdf::cosine_power_lambdas(alpha, order);
        let kept: f64 = (0..=order)
            .map(|l| (2 * l + 1) as f64 / (4.0 * std::f64::consts::PI) * lam[l] * lam[l])
            .sum();
        let total = (alpha + 1.0).powi(2) / (2.0 * std::f64::consts::PI * (2.0 * alpha + 1.0));
        (1.0 - kept / total).max(0.0).sqrt()
    }

    // Product rule: 200 Gauss-Legendre nodes in z x 400 azimuths (80,000 directions).
    // The sharpest lobe tested (alpha = 50) is about 0.14 rad wide; nodes are < 0.016 rad
    // apart, so its integrals come out to better than 1e-4.
    fn fine_rule() -> Vec<([f64; 3], f64)> {
        sphere_rule(200, 400)
    }

    fn tilted() -> Vec3 {
        Vec3::new(0.3, -0.2, 1.0).normalize()
    }

    #[test]
    fn known_l2_errors_at_order_7() {
        // MATH.md: at L = 7, about 4% at alpha 10, 21% at 20, 53% at 50. Checked on the
        // code path (encode + unclamped specular, a tilted normal, quadrature) to within
        // 2 points of the stated numbers and 0.1 point of the exact Parseval value.
        let rule = fine_rule();
        let m = Sh::new(7);
        let n = tilted();
        let p = enc(&m, n);
        for (alpha, want) in [(10.0f32, 0.04), (20.0, 0.21), (50.0, 0.53)] {
            let e = ShEval::new(7, alpha);
            let (err, _) = rel_l2(
                &rule,
                |h| e.specular_unclamped(&p, h),
                |h| blinn_phong(n.dot(h), alpha),
            );
            let exact = parseval(alpha as f64, 7);
            println!("alpha {alpha}: L2 {err:.4} (Parseval {exact:.4})");
            assert!((err - want).abs() < 0.02, "alpha {alpha}: {err} vs {want}");
            assert!(
                (err - exact).abs() < 1e-3,
                "alpha {alpha}: {err} vs {exact}"
            );
            // The clamp only removes negative values where the truth is >= 0: never worse.
            let (clamped, _) = rel_l2(
                &rule,
                |h| e.specular(&p, h),
                |h| blinn_phong(n.dot(h), alpha),
            );
            assert!(clamped <= err + 1e-6, "alpha {alpha}: {clamped} > {err}");
        }
        // Peaks stated in the documentation: 96%, 79%, 47% of the true peak (+-1 point).
        for (alpha, want) in [(10.0f32, 0.964), (20.0, 0.794), (50.0, 0.469)] {
            let e = ShEval::new(7, alpha);
            let r = e.specular_unclamped(&p, n) / blinn_phong(1.0, alpha);
            assert!((r - want).abs() < 0.01, "alpha {alpha}: peak ratio {r}");
        }
    }

    #[test]
    fn documented_errors_at_order_12_and_diffuse() {
        // Documentation: L = 12 gives 0.003%, 1.3%, 19% at alpha 10, 20, 50 (Parseval,
        // +-0.1 point); the diffuse kernel is 2.8% off at L = 7 and 1.1% at L = 12
        // (quadrature on the code path, +-0.1 point).
        for (alpha, want) in [(10.0, 0.00003), (20.0, 0.013), (50.0, 0.19)] {
            let e = parseval(alpha, 12);
            assert!((e - want).abs() < 1e-3 + 0.05 * want, "alpha {alpha}: {e}");
        }
        let rule = fine_rule();
        let n = tilted();
        for (order, want) in [(7usize, 0.028), (12, 0.011)] {
            let m = Sh::new(order);
            let p = enc(&m, n);
            let e = ShEval::new(order, 10.0);
            let (err, int) = rel_l2(&rule, |l| e.diffuse_unclamped(&p, l), |l| lambert(n.dot(l)));
            assert!((err - want).abs() < 1e-3, "L {order}: diffuse L2 {err}");
            // lambda_0 = 1: the diffuse series also integrates to 1.
            assert!((int - 1.0).abs() < 1e-4, "L {order}: {int}");
        }
    }

    #[test]
    fn converges_to_blinn_phong_as_order_grows() {
        // Level 0, alpha = 8: the relative L2 error falls with every order, and at L = 12
        // it is below 1e-4 (Parseval says 2.3e-5); the clamped lobe too.
        let rule = sphere_rule(120, 240);
        let n = tilted();
        let alpha = 8.0;
        let mut errs = vec![f64::INFINITY, f64::INFINITY];
        for order in 1..=12 {
            let m = Sh::new(order);
            let p = enc(&m, n);
            let e = ShEval::new(order, alpha);
            let (err, _) = rel_l2(
                &rule,
                |h| e.specular_unclamped(&p, h),
                |h| blinn_phong(n.dot(h), alpha),
            );
            // Never worse than one order less; strictly better than two orders less
            // (for an even integer alpha the even bands above alpha vanish, so one step
            // can leave the error as it was: lambda_10 = lambda_12 = 0 at alpha = 8).
            let (prev2, prev1) = (errs[errs.len() - 2], errs[errs.len() - 1]);
            assert!(err <= prev1 + 1e-9, "order {order}: {err} > {prev1}");
            assert!(err < prev2, "order {order}: {err} >= {prev2}");
            assert!((err - parseval(alpha as f64, order)).abs() < 1e-4);
            errs.push(err);
        }
        let last = errs[errs.len() - 1];
        assert!(last < 1e-4, "L 12: {last}");
        let e = ShEval::new(12, alpha);
        let p = enc(&Sh::new(12), n);
        let (clamped, _) = rel_l2(
            &rule,
            |h| e.specular(&p, h),
            |h| blinn_phong(n.dot(h), alpha),
        );
        assert!(clamped < 1e-4, "{clamped}");
    }

    #[test]
    fn specular_integrates_to_one() {
        // Before the clamp f_A integrates to lambda_0 p_00 Y_00 4 pi = 1 for any footprint
        // (p_00 = Y_00 for every normal). Tolerance 1e-4 (f32 sums, quadrature).
        let rule = fine_rule();
        let m = Sh::new(7);
        let fp = footprint(
            &m,
            &[
                (Vec3::new(0.5, 0.0, 1.0), 0.5),
                (Vec3::new(-0.5, 0.2, 1.0), 0.3),
                (Vec3::new(0.0, -0.7, 0.4), 0.2),
            ],
        );
        for p in [enc(&m, tilted()), enc(&m, Vec3::Z), fp] {
            assert!((p[0] - sh::Y00 as f32).abs() < 1e-6);
            for alpha in [1.0f32, 10.0, 50.0, 512.0] {
                let e = ShEval::new(7, alpha);
                let int: f64 = rule
                    .iter()
                    .map(|(d, w)| w * e.specular_unclamped(&p, v3(*d)) as f64)
                    .sum();
                assert!((int - 1.0).abs() < 1e-4, "alpha {alpha}: {int}");
            }
        }
    }

    #[test]
    fn identical_normals_reduce_to_level_0() {
        // A 7x5 map (fractional box weights) of one normal: every level of R_k holds the
        // level-0 encoding (1e-6), and evaluates to the same (relative 1e-5).
        let n = tilted();
        let m = Sh::new(7);
        let map = NormalMap::constant(7, 5, n);
        let levels = pyramid::build_implicit(
            (7, 5),
            m.channels(),
            usize::MAX,
            |x, y, out| m.encode(map.at(x, y), out),
            &|_| {},
        );
        assert_eq!(levels.len(), pyramid::level_count(7, 5) - 1);
        let p0 = enc(&m, map.at(0, 0));
        let e = m.evaluator(20.0);
        let h = Vec3::new(0.1, 0.0, 1.0).normalize();
        for lv in &levels {
            for y in 0..lv.height {
                for x in 0..lv.width {
                    let p = lv.texel(x, y);
                    for (a, b) in p.iter().zip(&p0) {
                        assert!((a - b).abs() < 1e-6, "{a} vs {b}");
                    }
                    let (a, b) = (e.specular(p, h), e.specular(&p0, h));
                    assert!((a - b).abs() <= 1e-5 * b.abs().max(1.0));
                    let (a, b) = (e.diffuse(p, h), e.diffuse(&p0, h));
                    assert!((a - b).abs() <= 1e-5 * b.abs().max(1.0));
                }
            }
        }
    }

    #[test]
    fn green_flip_mirrors() {
        // Mirroring every normal and h (or l, or the NDF direction) in y leaves the value
        // unchanged: relative 1e-5.
        let flip = |v: Vec3| Vec3::new(v.x, -v.y, v.z);
        let normals = [
            (Vec3::new(0.5, 0.3, 1.0), 0.5),
            (Vec3::new(-0.4, 0.6, 0.7), 0.3),
            (Vec3::new(0.1, -0.8, 0.5), 0.2),
        ];
        let mirrored: Vec<_> = normals.iter().map(|(n, w)| (flip(*n), *w)).collect();
        for order in [1usize, 7, 12] {
            let m = Sh::new(order);
            let p = footprint(&m, &normals);
            let q = footprint(&m, &mirrored);
            let e = m.evaluator(30.0);
            let close = |a: f32, b: f32| (a - b).abs() <= 1e-5 * a.abs().max(b.abs()).max(1e-2);
            for d in [
                Vec3::new(0.2, 0.3, 1.0),
                Vec3::new(-0.5, 0.5, 0.7),
                Vec3::new(0.0, -0.9, 0.4),
            ] {
                let d = d.normalize();
                assert!(close(e.specular(&p, d), e.specular(&q, flip(d))));
                assert!(close(e.diffuse(&p, d), e.diffuse(&q, flip(d))));
                assert!(close(e.ndf(&p, d, 0.01), e.ndf(&q, flip(d), 0.01)));
            }
            assert_eq!(
                e.stats(&p)[1].values,
                e.stats(&q)[1].values,
                "order is isotropic"
            );
            for (a, b) in e.stats(&p)[0].values.iter().zip(&e.stats(&q)[0].values) {
                assert!((a - b).abs() < 1e-6, "band energies are isotropic");
            }
        }
    }

    #[test]
    fn ndf_blur_and_stats() {
        // A single normal: band energies are (2l+1)/(4 pi) (addition theorem at a = b);
        // the NDF at blur 0 peaks at n with the truncated delta sum_l (2l+1)/(4 pi);
        // with blur its integral stays 1 (g_0 = 1) and its peak falls.
        let m = Sh::new(7);
        let n = tilted();
        let p = enc(&m, n);
        let e = ShEval::new(7, 10.0);
        let st = e.stats(&p);
        assert_eq!(st[1].values, vec![7.0]);
        for (l, v) in st[0].values.iter().enumerate() {
            let want = (2 * l + 1) as f32 / (4.0 * std::f32::consts::PI);
            assert!((v - want).abs() < 1e-5, "band {l}: {v}");
        }
        let peak0 = e.ndf(&p, n, 0.0);
        let want = 64.0 / (4.0 * std::f32::consts::PI);
        assert!((peak0 - want).abs() < 1e-4 * want, "{peak0} vs {want}");
        let rule = sphere_rule(64, 128);
        let mut last = peak0;
        for blur in [0.01f32, 0.05, 0.2] {
            let int: f64 = rule
                .iter()
                .map(|(d, w)| w * e.ndf_unclamped(&p, v3(*d), blur) as f64)
                .sum();
            assert!((int - 1.0).abs() < 1e-5, "blur {blur}: {int}");
            let pk = e.ndf(&p, n, blur);
            assert!(pk < last);
            last = pk;
        }
        // At L = 12 the blurred series is close to the vMF of kappa = 1 / blur (the
        // blurred delta of the other methods): peaks within 6% at blur 0.05, 0.1, 0.3
        // (measured 0.6%, 1.7%, 5.0%; the heat kernel is not exactly a vMF).
        let m12 = Sh::new(12);
        let p12 = enc(&m12, n);
        let e12 = ShEval::new(12, 10.0);
        for blur in [0.05f32, 0.1, 0.3] {
            let vmf = super::super::blurred_delta(n, n, blur);
            let pk = e12.ndf(&p12, n, blur);
            assert!((pk - vmf).abs() < 0.06 * vmf, "blur {blur}: {pk} vs {vmf}");
        }
    }

    #[test]
    fn entry_uses_the_order_setting() {
        for order in [1usize, 7, 12] {
            let s = MethodSettings::with(&SH_ORDER, order);
            let m = (ENTRY.make)(&s);
            assert_eq!(m.channels(), (order + 1) * (order + 1));
            assert!(m.linear());
        }
        let doc = INFO.doc();
        assert!(doc.starts_with("**Spherical harmonics**"));
        assert!(doc.contains("53%"));
    }
}
