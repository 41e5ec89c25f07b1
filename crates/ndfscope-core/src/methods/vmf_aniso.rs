//! **Anisotropic lobes** (vmf's successor: elliptical lobes fitted by EM, after the
//! anisotropic spherical Gaussians of Xu et al. 2013).
//!
//! Stores: per texel K = 6 lobes, each a weight a_j, a mean mu_j and an elliptical
//! Gaussian in the lobe's tangent plane (variances v1, v2 along axes e1, e2 = mu x e1):
//! 5 numbers a lobe, 30 a texel, as vmf at K = 6, heaviest lobe first, unused lobes all
//! zero. A lobe's numbers: (1) the weight and the major axis' angle as one integer,
//! 1024 round(16383 a) + round(1024 phi / pi) mod 1024 (below 2^24, so exact in an f32;
//! the weight in steps of 1/16383, the angle of e1 in [0, pi) in steps of pi/1024, in
//! the frame `any_orthonormal_pair` makes from the decoded mean, coded so that a mirrored
//! axis gets the mirrored step bit for bit; a round lobe stores 0);
//! (2, 3) the mean as two octahedral numbers; (4, 5) v1 and v2 (at least 10^-6). Level 0
//! is one lobe per texel: a delta at the texel's normal (v1 = v2 = 10^-6, vmf's kappa cap).
//! The stored numbers need f32: a half-float export cannot hold the packed integer.
//!
//! The lobe: a Gaussian in the Lambert azimuthal (equal-area) chart at mu, whose
//! coordinates are t = (n.e1, n.e2) sqrt(2 / (1 + n.mu)), so that
//! ln p(n) = ln(sqrt(k1 k2) / (2 pi (1 - exp(-(k1 + k2))))) - (k1 u^2 + k2 v^2) / (1 + c),
//! with u = n.e1, v = n.e2, c = n.mu, k_i = 1 / v_i: a vMF exactly when v1 = v2 (a vMF is
//! that chart's isotropic Gaussian, cut at its edge).
//!
//! Bakes: as vmf, every level-k texel fitted anew to the level-0 normals under it, each
//! weighted as R_k weights it, by EM:
//! - E-step: that log-density per lobe, eight normals in f32 lanes, sums flushed to f64
//!   every 512 normals; per lobe seven sums (weight, weighted normal, and u^2, uv, v^2
//!   over 1 + c).
//! - M-step: the weight and the mean as vmf's (the mean the normalised weighted sum of the
//!   normals); the covariance of t about the new mean (the second moments in the old
//!   chart less the new mean's own coordinates); its eigenvectors the axes, its
//!   eigenvalues the variances, scaled so that v1 + v2 = 2 / kappa with kappa vmf's
//!   Banerjee estimate (so a round lobe is vmf's lobe), each in [10^-6, 10^3].
//! - Exact fits: a footprint of at most 6 distinct normals gets one delta lobe per normal.
//! - Start: the children's stored lobes weighted by the reduction step, merged down to 6
//!   as vmf merges (the heaviest, then farthest-point seeds, each child to its nearest
//!   seed), each group moment-matched: its mean the normalised sum of a A(kappa) mu, its
//!   covariance each child's variance taken round plus the spread of their means in the
//!   group's chart.
//! - Budget: at most 6 EM iterations a texel, stopped when the log-likelihood per unit
//!   weight changes by less than 10^-4 (vmf allows 8; 6 was as accurate here and is what
//!   keeps the 2048^2 bake near vmf's time).
//!
//! Evaluates: each lobe convolved with the Blinn-Phong lobe of exponent alpha (variances
//! add): exponents a_i' = 1 / (v_i + 1/alpha), in the Ashikhmin-Shirley form
//! f_j(h) = sqrt((a1' + 1)(a2' + 1)) / (2 pi) (mu.h)^(a1' cos^2 phi + a2' sin^2 phi), with
//! cos^2 phi = u^2 / (u^2 + v^2) for u = h.e1, v = h.e2. It integrates to 1 over the
//! hemisphere (the integral over phi of 1 / (A cos^2 + B sin^2) is 2 pi / sqrt(A B)) and is
//! vmf's lobe when v1 = v2. Specular f_A(h) = sum_j a_j f_j(h); diffuse
//! D_A(l) = sum_j a_j A(kappa_j) max(0, mu_j.l) / pi with kappa_j = 2 / (v1 + v2) (vmf's).
//! Evaluated lobes are blended between texels and levels, never the parameters.
//! Under an environment: the quadrature of its own lobe (no prefiltered lookup reads an
//! elliptical lobe).
//!
//! Under GGX: the 30 numbers and then the footprint's mean alpha^2 (31), and lobe j is
//! the anisotropic GGX lobe D(h) (mu.h) with alpha_i^2 = mean alpha^2 + 2 v_i (clamped to
//! [0.002^2, 1]) along e_i: vmf's rule on each axis.
//!
//! Gets right: bands and arcs of normals (brushed grain, the walls of rings and stripes),
//! which round lobes cut into blobs, and several facets at once, as vmf. Measured on maps
//! it was not tuned on (docs/accuracy.md), within 2% median and 10% worst relative RMSE at
//! every level 1 to 8, where vmf reaches 0.111 on the relief builtins.
//!
//! Gets wrong: EM is a local optimum; maximum likelihood on a few normals pulls lobes onto
//! single normals; the convolution rule is exact only for Gaussians, the diffuse term only
//! for the unclamped cosine; an elliptical lobe has no one-lookup form under an
//! environment; the bake costs about vmf's, far more than a MIP chain.
//!
//! Source: K. Xu, W.-L. Sun, Z. Dong, D.-Y. Zhao, R.-D. Wu and S.-M. Hu, "Anisotropic
//! spherical Gaussians", SIGGRAPH Asia 2013; M. Ashikhmin and P. Shirley, "An anisotropic
//! Phong BRDF model", 2000; C. Han et al., "Frequency domain normal map filtering", 2007.

use super::{
    BakeKey, Base, EnvRead, Evaluator, Expect, Method, MethodEntry, MethodInfo, MethodSettings,
    Stat, TableRow, Texel, VGroove,
};
use crate::lobes::ggx;
use crate::methods::vmf::mean_length;
use crate::planes::Planes;
use crate::pyramid::Footprints;
use glam::Vec3;
use std::f32::consts::PI;
use std::sync::Arc;

mod bake;
mod estep;
mod fit;
mod lobe;

pub use bake::{BakeStats, bake_range};
pub use lobe::{Lobe, lobes, oct_dec, oct_enc};

pub static INFO: MethodInfo = MethodInfo {
    id: "vmf-aniso",
    name: "Anisotropic lobes (EM fit)",
    source: include_str!("vmf_aniso.rs"),
    wgsl: concat!(
        "const MAX_LAYERS: u32 = 8u;\n",
        include_str!("vmf_aniso.wgsl")
    ),
    settings: &[],
    default_pane: false,
    color: None,
    expect: Expect {
        exact_at_level0: false,
        lobe_is_density: true,
        vgroove: VGroove::TwoPeaks,
        filters_the_ndf: true,
    },
    table: TableRow {
        stores: "6 elliptical lobes (30: weight and axis angle, octahedral mean, two variances) fitted by EM per level",
        right: "bands and arcs of normals as well as several facets; within 2% median on maps it was not tuned on",
        wrong: "EM is a local optimum; no one-lookup form under an environment; parameters don't filter linearly",
    },
    env: EnvRead::Quadrature,
    rule: None,
};

pub const ENTRY: MethodEntry = MethodEntry {
    info: &INFO,
    make: |_: &MethodSettings| Arc::new(Aniso { ggx: None }),
};

/// Lobes per texel.
pub const K: usize = 6;
/// Numbers per stored lobe: weight and angle, two octahedral numbers, v1, v2.
pub const LOBE_CHANNELS: usize = 5;
/// Most EM iterations per texel.
pub const EM_MAX_ITERS: usize = 6;
/// The variances' range (10^-6 is vmf's kappa cap).
pub const VMIN: f32 = 1e-6;
pub const VMAX: f32 = 1e3;
/// Steps of the stored weight in [0, 1] and of the stored angle in [0, pi).
pub const WEIGHT_STEPS: u32 = 16383;
pub const ANGLE_STEPS: u32 = 1024;

/// The method: 6 anisotropic lobes a texel.
pub struct Aniso {
    /// Some(constant roughness): built for GGX (one more channel, the mean alpha^2).
    ggx: Option<f32>,
}

impl Method for Aniso {
    fn info(&self) -> &'static MethodInfo {
        &INFO
    }
    fn ggx_roughness(&self) -> Option<f32> {
        self.ggx
    }
    fn with_base(self: Arc<Self>, base: Base) -> Arc<dyn Method> {
        Arc::new(Aniso {
            ggx: match base {
                Base::Ggx { roughness } => Some(roughness),
                Base::BlinnPhong => None,
            },
        })
    }
    fn channels(&self) -> usize {
        LOBE_CHANNELS * K + self.ggx.is_some() as usize
    }
    fn bake_key(&self) -> BakeKey {
        match self.ggx {
            Some(r) => super::base::ggx_key(INFO.id, Vec::new(), r),
            None => BakeKey {
                id: INFO.id,
                values: Vec::new(),
            },
        }
    }
    fn channel_names(&self) -> Vec<String> {
        let mut v = Vec::new();
        for j in 1..=K {
            for n in ["weight_angle", "oct_x", "oct_y", "v1", "v2"] {
                v.push(format!("lobe{j}_{n}"));
            }
        }
        if self.ggx.is_some() {
            v.push("mean_alpha2".to_string());
        }
        v
    }
    fn encode(&self, n: Vec3, out: &mut [f32]) {
        self.encode_texel(n, self.ggx.unwrap_or(0.0), out)
    }
    fn encode_texel(&self, n: Vec3, r: f32, out: &mut [f32]) {
        out.fill(0.0);
        Lobe::delta(1.0, n).store(&mut out[..LOBE_CHANNELS]);
        if self.ggx.is_some() {
            let a = ggx::alpha_from_roughness(r);
            out[LOBE_CHANNELS * K] = a * a;
        }
    }
    fn linear(&self) -> bool {
        false
    }
    fn half_floats_hold_it(&self) -> bool {
        false
    }
    fn bake_levels(
        &self,
        src: &super::Source,
        footprints: &Footprints,
        levels: std::ops::RangeInclusive<usize>,
        progress: &(dyn Fn(f32) + Sync),
    ) -> Vec<Planes> {
        let lobes = bake_range(src.map, footprints, levels.clone(), progress).0;
        if self.ggx.is_none() {
            return lobes;
        }
        super::base::with_mean_alpha2(lobes, src, footprints, levels)
    }
    fn evaluator(&self, alpha: f32) -> Box<dyn Evaluator> {
        Box::new(AnisoEval {
            alpha,
            ggx: self.ggx.is_some(),
        })
    }
}

// ---------------------------------------------------------------------------------------
// Evaluation.

/// Lobe i's exponent (Blinn-Phong `alpha`) or GGX alpha (mean `alpha2`) for variance `v`.
#[inline]
pub fn lobe_sharpness(v: f32, alpha: f32, ggx_alpha2: Option<f32>) -> f32 {
    match ggx_alpha2 {
        Some(a2) => (a2.max(0.0) + 2.0 * v).sqrt().clamp(ggx::ALPHA_MIN, 1.0),
        None => 1.0 / (v + 1.0 / alpha),
    }
}

/// The Ashikhmin-Shirley lobe of exponents `a1`, `a2` along the frame (e1, e2) at `mu`.
pub fn ashikhmin_shirley(h: Vec3, mu: Vec3, e1: Vec3, e2: Vec3, a1: f32, a2: f32) -> f32 {
    let c = mu.dot(h);
    if c <= 0.0 {
        return 0.0;
    }
    let (u, v) = (h.dot(e1), h.dot(e2));
    let t = u * u + v * v;
    let e = if t > 0.0 {
        (a1 * u * u + a2 * v * v) / t
    } else {
        a1
    };
    ((a1 + 1.0) * (a2 + 1.0)).sqrt() / (2.0 * PI) * c.powf(e)
}

/// The anisotropic GGX lobe D(h) (mu.h) of alphas `ax`, `ay` along (e1, e2) at `mu`.
pub fn ggx_aniso(h: Vec3, mu: Vec3, e1: Vec3, e2: Vec3, ax: f32, ay: f32) -> f32 {
    let c = mu.dot(h);
    if c <= 0.0 {
        return 0.0;
    }
    let (u, v) = (h.dot(e1) / ax, h.dot(e2) / ay);
    let q = u * u + v * v + c * c;
    c / (PI * ax * ay * q * q)
}

struct AnisoEval {
    alpha: f32,
    /// Built for GGX: each lobe is an anisotropic GGX lobe, the mean alpha^2 the last
    /// parameter.
    ggx: bool,
}

/// One lobe made ready.
#[derive(Clone, Copy, Default)]
struct Ready {
    lobe: Lobe,
    e2: Vec3,
    s1: f32,
    s2: f32,
    diffuse: f32,
}

struct AnisoTexel {
    lobes: [Ready; K],
    n: usize,
    ggx: bool,
}

impl AnisoTexel {
    fn used(&self) -> &[Ready] {
        &self.lobes[..self.n]
    }
}

impl Texel for AnisoTexel {
    fn specular(&self, h: Vec3) -> f32 {
        let f = if self.ggx {
            ggx_aniso
        } else {
            ashikhmin_shirley
        };
        self.used()
            .iter()
            .map(|r| r.lobe.a * f(h, r.lobe.mu, r.lobe.e1, r.e2, r.s1, r.s2))
            .sum()
    }
    fn diffuse(&self, l: Vec3) -> f32 {
        self.used()
            .iter()
            .map(|r| r.diffuse * r.lobe.mu.dot(l).max(0.0))
            .sum::<f32>()
            / PI
    }
    fn ndf(&self, n: Vec3, blur: f32) -> f32 {
        let n = n.as_dvec3();
        self.used()
            .iter()
            .map(|r| r.lobe.a as f64 * r.lobe.log_density(n, blur as f64).exp())
            .sum::<f64>() as f32
    }
}

impl AnisoEval {
    fn mean_alpha2(&self, p: &[f32]) -> Option<f32> {
        self.ggx.then(|| {
            p.len()
                .checked_sub(1)
                .filter(|&i| i % LOBE_CHANNELS == 0 && i > 0)
                .map_or(1.0, |i| p[i])
        })
    }
}

impl Evaluator for AnisoEval {
    fn prepare<'a>(&'a self, p: &'a [f32]) -> Box<dyn Texel + 'a> {
        let mut t = AnisoTexel {
            lobes: [Ready::default(); K],
            n: 0,
            ggx: self.ggx,
        };
        let a2 = self.mean_alpha2(p);
        // Longer parameters keep their first K lobes.
        for (slot, l) in t.lobes.iter_mut().zip(lobes(p)) {
            *slot = Ready {
                lobe: l,
                e2: l.e2(),
                s1: lobe_sharpness(l.v1, self.alpha, a2),
                s2: lobe_sharpness(l.v2, self.alpha, a2),
                diffuse: l.a * mean_length(l.kappa()),
            };
            t.n += 1;
        }
        Box::new(t)
    }
    fn stats(&self, p: &[f32]) -> Vec<Stat> {
        let a2 = self.mean_alpha2(p);
        let mut v: Vec<Stat> = lobes(p)
            .enumerate()
            .map(|(j, l)| {
                Stat::new(
                    &format!("lobe {} (weight, mean x y z, v1, v2)", j + 1),
                    vec![l.a, l.mu.x, l.mu.y, l.mu.z, l.v1, l.v2],
                )
            })
            .collect();
        let what = if a2.is_some() {
            "GGX alpha per lobe (major, minor axis)"
        } else {
            "alpha' per lobe (major, minor axis)"
        };
        v.push(Stat::new(
            what,
            lobes(p)
                .flat_map(|l| {
                    [
                        lobe_sharpness(l.v1, self.alpha, a2),
                        lobe_sharpness(l.v2, self.alpha, a2),
                    ]
                })
                .collect(),
        ));
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stored_lobes_round_trip() {
        // A round lobe and an elongated one at several means: the packed weight within
        // half a step (1 / 32766), the mean within 1e-6 (f32 octahedral numbers), the
        // axis within half an angle step (pi / 2048) up to its sign.
        for (i, mu) in [
            Vec3::Z,
            Vec3::new(0.3, -0.5, 0.8),
            Vec3::new(-0.6, 0.1, -0.79),
        ]
        .into_iter()
        .enumerate()
        {
            let mu = mu.normalize();
            let (t, b) = mu.any_orthonormal_pair();
            let phi = 0.4 + i as f32;
            let e1 = phi.cos() * t + phi.sin() * b;
            let l = Lobe {
                a: 0.37,
                mu,
                e1,
                v1: 0.02,
                v2: if i == 0 { 0.02 } else { 0.001 },
            };
            let mut p = [0.0; LOBE_CHANNELS];
            l.store(&mut p);
            assert_eq!(p[0], p[0].round(), "the packed number is an integer");
            assert!(p[0] < (1 << 24) as f32);
            let r = Lobe::load(&p);
            assert!(
                (r.a - 0.37).abs() <= 0.5 / WEIGHT_STEPS as f32 + 1e-7,
                "{r:?}"
            );
            assert!((r.mu - mu).length() < 1e-6, "{r:?}");
            assert_eq!((r.v1, r.v2), (l.v1, l.v2));
            if l.v1 != l.v2 {
                let d = r.e1.dot(e1).abs();
                assert!(d > (PI / 2048.0 + 1e-4).cos(), "{r:?} {d}");
            }
        }
        // Unused lobes are all zero and load as weight 0.
        let mut p = [1.0; LOBE_CHANNELS];
        Lobe::default().store(&mut p);
        assert_eq!(p, [0.0; LOBE_CHANNELS]);
        assert_eq!(lobes(&p).count(), 0);
    }

    #[test]
    fn angle_steps_mirror_exactly() {
        // Every step and its mirror (x, -y): steps s and (ANGLE_STEPS - s) mod
        // ANGLE_STEPS, and (cos, sin) of the one the (cos, -sin) of the other, bit for
        // bit; each decoded axis encodes to its own step.
        use lobe::{angle_of_step, angle_step};
        for s in 0..ANGLE_STEPS {
            let m = (ANGLE_STEPS - s) % ANGLE_STEPS;
            let (c, sn) = angle_of_step(s);
            let (cm, snm) = angle_of_step(m);
            if s != 0 && s != ANGLE_STEPS / 2 {
                assert_eq!(
                    (c.to_bits(), (-sn).to_bits()),
                    (cm.to_bits(), snm.to_bits())
                );
            }
            assert_eq!(angle_step(c, sn), s, "step {s}");
            assert_eq!(angle_step(c, -sn), m, "mirror of step {s}");
            assert_eq!(angle_step(-c, -sn), s, "the axis' other sign, step {s}");
        }
    }

    #[test]
    fn a_round_lobe_is_vmfs_lobe() {
        // v1 = v2 = 1 / kappa: the same specular as vmf's lobe of that kappa at several
        // half vectors, within 5e-5 relative: the stored mean is two f32 octahedral
        // numbers (about 1e-7 rad off), and c^a' with a' near 90 turns a change of 1e-7
        // in c = mu.h into 1e-5 (measured 1.1e-5 at h = mu).
        let kappa = 300.0f32;
        let mu = Vec3::new(0.2, 0.1, 1.0).normalize();
        let l = Lobe {
            a: 1.0,
            mu,
            e1: mu.any_orthonormal_vector(),
            v1: 1.0 / kappa,
            v2: 1.0 / kappa,
        };
        let mut p = [0.0; LOBE_CHANNELS * K];
        l.store(&mut p[..LOBE_CHANNELS]);
        let ev = ENTRY.build(&MethodSettings::default()).evaluator(128.0);
        let ex = crate::methods::vmf::convolved_alpha(kappa, 128.0);
        for h in [mu, Vec3::new(0.25, 0.0, 1.0), Vec3::new(0.1, 0.2, 1.0)] {
            let h = h.normalize();
            let want = crate::lobes::brdf::blinn_phong(mu.dot(h), ex);
            let got = ev.specular(&p, h);
            assert!((got - want).abs() <= 5e-5 * want.max(1e-3), "{got} {want}");
        }
    }
}
