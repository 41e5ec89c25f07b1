//! **vMF mixtures** (Han et al. 2007, fitted by the EM of Banerjee et al. 2005).
//!
//! Stores: per texel K lobes (K = 1..8, default 6), each a von Mises-Fisher distribution
//! of normals with weight a_j, mean direction mu_j and concentration kappa_j: 5 numbers per
//! lobe (a, mu x, mu y, mu z, kappa), 5K in all, heaviest lobe first, unused lobes all zero.
//! Level 0 is one lobe (1, n, 10^6) per texel: a delta at the texel's normal (every kappa
//! is capped at 10^6).
//!
//! Bakes: these parameters do not filter linearly, so every level-k texel is fitted anew to
//! the level-0 normals under it, each weighted as the MIP reduction R_k weights it, by
//! maximum-likelihood EM:
//! - E-step: normal n belongs to lobe j in proportion to a_j vMF(n; mu_j, kappa_j), with
//!   log vMF = log(kappa / (2 pi (1 - exp(-2 kappa)))) - kappa |mu_j - n|^2 / 2, in log space
//!   (stable from kappa = 0 to 10^6).
//! - M-step: a_j = the weighted sum of the memberships; r_j = the same sum of the normals;
//!   mu_j = r_j / |r_j|; mean resultant length rbar = |r_j| / a_j; Banerjee's estimate
//!   kappa_j = rbar (3 - rbar^2) / (1 - rbar^2), capped at 10^6 (rbar = 1 gives the cap).
//!   A lobe left with less than 10^-6 of the weight is dropped.
//! - Exact fits: a footprint of at most K distinct normals gets one lobe per normal (its
//!   total weight, kappa 10^6), without EM. So identical normals give the level-0 form.
//! - Start (deterministic): the lobes of the texel's children at level k-1, weighted by the
//!   reduction step, merged down to K. The heaviest is chosen first, then again and again
//!   the one with the largest weight x distance to those chosen (farthest point); every
//!   child lobe joins its nearest chosen one, and each group becomes one lobe with the same
//!   total weight and mean vector (a A(kappa) mu summed). A one-off fit of a list of
//!   normals seeds the same way from the normals themselves.
//! - Budget: at most 8 EM iterations; it stops as soon as the weighted log-likelihood per
//!   unit weight changes by less than 10^-4 between iterations. K = 1 takes one iteration:
//!   its fit is the footprint's mean direction and Banerjee's kappa of its length.
//! - K = 6 by default (30 numbers a texel). Measured on the five shared real maps at
//!   alpha 128 against the exact ground truth (relative RMSE of the texel-aligned view,
//!   median and worst of the maps): K = 4 with 16 iterations gave levels 2, 4, 6 median
//!   0.020, 0.021, 0.019 and worst 0.096, 0.137, 0.127 (a brick needs a lobe for its face
//!   and one for each side of its groove); K = 6 with 8 iterations gives 0.010, 0.010,
//!   0.014 and worst 0.063, 0.031, 0.025, for about the E-step work of K = 4 with 16
//!   iterations (lobe evaluations: 1.9 G on the 2048^2 brick) and 60% of K = 6 with 16
//!   iterations (whose accuracy is barely better: worst 0.063, 0.029, 0.019). What did
//!   not pay, at K = 6 (worst at level 6): a fresh start from farthest-point seeds on the
//!   normals (0.065 at 8 iterations), EM over the children's lobes first (0.100 at 6,
//!   where this start gives 0.029), EM over groups of normals (the level k - 3 texels of
//!   the linear MIP: 0.43 at 16), and a split-and-merge move in place of 4 of the 8
//!   iterations (0.031, and 0.075 at level 2).
//!
//! Evaluates: each lobe convolved with the Blinn-Phong lobe of exponent alpha (both are
//! close to Gaussians of variance 1/kappa and 1/alpha, and variances add):
//! alpha_j' = kappa_j alpha / (kappa_j + alpha);
//! specular f_A(h) = sum_j a_j (alpha_j' + 1) / (2 pi) max(0, mu_j.h)^alpha_j';
//! diffuse D_A(l) = sum_j a_j A(kappa_j) max(0, mu_j.l) / pi, with A(kappa) =
//! coth(kappa) - 1/kappa the mean length of a vMF lobe. Between texels and levels the
//! evaluated lobes are blended, never the parameters (lobe j of one texel has nothing to
//! do with lobe j of its neighbour; shading is linear in the distribution, so blending
//! evaluations is exact).
//!
//! Gets right: several facet directions at once. A V-groove gives two lobes, where the
//! moment methods give one lobe between the facets.
//!
//! Gets wrong: each lobe is round, so a continuous anisotropic spread (scratches) is cut
//! into a few round blobs; with more distinct directions than K, EM finds a local optimum
//! and neighbouring texels may split their normals differently; Banerjee's estimate is an
//! approximation (normals drawn from kappa 10 give 10.37); maximum likelihood on a few
//! normals pulls lobes onto single normals (kappa at the cap), and EM converges slowly, so
//! on bumpy maps many texels stop at the 8-iteration budget; the convolution rule for
//! alpha' is exact only for Gaussians, and the diffuse term only for the unclamped cosine
//! (off near the horizon of a broad lobe); the fit costs far more to bake than a MIP chain,
//! and the parameters cannot be filtered by texture hardware.
//!
//! Under GGX: stores the K lobes and then the footprint's mean alpha^2 (R_k alpha^2,
//! one number: 5K + 1), and lobe j is the GGX lobe of alpha_j'^2 = mean alpha^2 +
//! 2 / kappa_j (clamped to [0.002^2, 1]) at mu_j: a vMF of concentration kappa has
//! per-axis variance about 1/kappa, and the Gaussian of per-axis variance v peaks as the
//! GGX of alpha^2 = 2v (the stand-in for GGX's infinite slope variance). MATH.md's rule
//! takes the mean alpha^2 of each lobe's own texels; this bake takes the footprint's
//! (the same for a constant roughness, and where a footprint's roughness is uniform),
//! because the E-step does not carry alpha. Level 0 adds 2/10^6 to each texel's alpha^2:
//! measured 1.9e-5 of the peak (RMSE / max) against the ground truth at
//! roughness 0.3.
//!
//! Source: C. Han, B. Sun, R. Ramamoorthi and E. Grinspun, "Frequency domain normal map
//! filtering", SIGGRAPH 2007; A. Banerjee, I. Dhillon, J. Ghosh and S. Sra, "Clustering on
//! the unit hypersphere using von Mises-Fisher distributions", JMLR 2005.

use super::{
    BakeKey, Base, EnvRead, Evaluator, Expect, KAPPA_CAP, Method, MethodEntry, MethodInfo,
    MethodSettings, Setting, Stat, TableRow, Texel, VGroove,
};
use crate::lobes::brdf::{blinn_phong, vmf_density};
use crate::lobes::ggx;
use crate::planes::Planes;
use crate::pyramid::Footprints;
use glam::Vec3;
use std::f32::consts::PI;
use std::sync::Arc;

pub(crate) mod bake;
pub(crate) mod estep;
pub(crate) mod fit;

pub use bake::{BakeStats, bake, bake_range};
pub use fit::fit;

pub static INFO: MethodInfo = MethodInfo {
    id: "vmf",
    name: "vMF mixture (Han et al., EM fit)",
    source: include_str!("vmf.rs"),
    wgsl: concat!("const MAX_LAYERS: u32 = 11u;\n", include_str!("vmf.wgsl")),
    settings: &[&VMF_LOBES],
    default_pane: false,
    color: None,
    expect: EXPECT,
    table: TableRow {
        stores: "K vMF lobes (5K: 30 at the default K = 6) fitted by EM per level",
        right: "several facet directions (V-grooves give two lobes); best energy on the real maps here",
        wrong: "round lobes; EM is a local optimum; baking is the slowest; parameters don't filter linearly (evaluated lobes are blended instead)",
    },
    env: EnvRead::Lobes,
    rule: None,
};

/// What the shared tests hold vmf to (its colour carrier shares it).
pub const EXPECT: Expect = Expect {
    exact_at_level0: false,
    lobe_is_density: true,
    vgroove: VGroove::TwoPeaks,
    filters_the_ndf: true,
};

pub const ENTRY: MethodEntry = MethodEntry {
    info: &INFO,
    make: |s: &MethodSettings| Arc::new(Vmf::new(s.get(&VMF_LOBES))),
};

/// Lobes K per texel.
pub static VMF_LOBES: Setting = Setting {
    key: "vmf_lobes",
    label: "vMF lobes K",
    help: "vMF lobes K per texel",
    min: 1,
    max: MAX_LOBES,
    default: DEFAULT_LOBES,
};

/// Most lobes per texel.
pub const MAX_LOBES: usize = 8;
/// Lobes per texel by default.
pub const DEFAULT_LOBES: usize = 6;
/// Numbers per lobe: weight, mean x, y, z, kappa.
pub const LOBE_CHANNELS: usize = 5;
/// Most EM iterations per texel.
pub const EM_MAX_ITERS: usize = 8;
/// EM stops when the log-likelihood per unit weight changes by less than this.
pub const EM_TOL: f64 = 1e-4;
/// A lobe with less than this fraction of the weight is dropped.
pub const MIN_LOBE_WEIGHT: f64 = 1e-6;

/// One vMF lobe.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lobe {
    pub weight: f32,
    pub mean: Vec3,
    pub kappa: f32,
}

/// The vMF-mixture method with K lobes per texel.
pub struct Vmf {
    k: usize,
    /// Some(constant roughness): built for GGX (one more channel, the mean alpha^2).
    ggx: Option<f32>,
}

impl Vmf {
    /// K lobes, clamped to 1..=8.
    pub fn new(k: usize) -> Self {
        Vmf {
            k: VMF_LOBES.clamp(k),
            ggx: None,
        }
    }

    pub fn lobes(&self) -> usize {
        self.k
    }
}

impl Method for Vmf {
    fn info(&self) -> &'static MethodInfo {
        &INFO
    }
    fn channels(&self) -> usize {
        LOBE_CHANNELS * self.k + self.ggx.is_some() as usize
    }
    fn base(&self) -> Base {
        match self.ggx {
            Some(roughness) => Base::Ggx { roughness },
            None => Base::BlinnPhong,
        }
    }
    fn with_base(self: Arc<Self>, base: Base) -> Arc<dyn Method> {
        Arc::new(Vmf {
            k: self.k,
            ggx: match base {
                Base::Ggx { roughness } => Some(roughness),
                Base::BlinnPhong => None,
            },
        })
    }
    fn bake_key(&self) -> BakeKey {
        match self.ggx {
            Some(r) => super::base::ggx_key(INFO.id, vec![self.k], r),
            None => BakeKey {
                id: INFO.id,
                values: vec![self.k],
            },
        }
    }
    fn encode(&self, n: Vec3, out: &mut [f32]) {
        self.encode_texel(n, self.ggx.unwrap_or(0.0), out)
    }
    fn encode_texel(&self, n: Vec3, r: f32, out: &mut [f32]) {
        out.fill(0.0);
        out[..LOBE_CHANNELS].copy_from_slice(&[1.0, n.x, n.y, n.z, KAPPA_CAP]);
        if self.ggx.is_some() {
            let a = ggx::alpha_from_roughness(r);
            out[LOBE_CHANNELS * self.k] = a * a;
        }
    }
    fn linear(&self) -> bool {
        false
    }
    fn bake_levels(
        &self,
        src: &super::Source,
        footprints: &Footprints,
        levels: std::ops::RangeInclusive<usize>,
        progress: &(dyn Fn(f32) + Sync),
    ) -> Vec<Planes> {
        let lobes = bake_range(src.map, footprints, self.k, levels.clone(), progress).0;
        if self.ggx.is_none() {
            return lobes;
        }
        super::base::with_mean_alpha2(lobes, src, footprints, levels)
    }
    fn evaluator(&self, alpha: f32) -> Box<dyn Evaluator> {
        Box::new(VmfEval {
            alpha,
            ggx: self.ggx.is_some(),
        })
    }
}

/// Lobe j's GGX alpha under GGX: sqrt(mean alpha^2 + 2 / kappa), clamped to [0.002, 1].
#[inline]
pub fn ggx_lobe_alpha(alpha2: f32, kappa: f32) -> f32 {
    let a2 = if kappa > 0.0 {
        alpha2.max(0.0) + 2.0 / kappa
    } else {
        1.0
    };
    a2.sqrt().clamp(ggx::ALPHA_MIN, 1.0)
}

/// The lobes stored in one texel's parameters (unused, zero-weight lobes skipped).
pub fn lobes(p: &[f32]) -> impl Iterator<Item = Lobe> + '_ {
    p.chunks_exact(LOBE_CHANNELS)
        .filter(|c| c[0] > 0.0)
        .map(|c| Lobe {
            weight: c[0],
            mean: Vec3::new(c[1], c[2], c[3]),
            kappa: c[4],
        })
}

/// Mean length of a vMF lobe, A(kappa) = coth(kappa) - 1/kappa = E[mu.n]: 0 at kappa = 0,
/// kappa/3 for small kappa, 1 - 1/kappa for large kappa.
pub fn mean_length(kappa: f32) -> f32 {
    mean_length_f64(kappa as f64) as f32
}

fn mean_length_f64(k: f64) -> f64 {
    if k.is_nan() || k <= 0.0 {
        return 0.0;
    }
    if k < 1e-3 {
        // Series: k/3 - k^3/45 + 2 k^5/945.
        let k2 = k * k;
        return k * (1.0 / 3.0 - k2 * (1.0 / 45.0 - k2 * (2.0 / 945.0)));
    }
    // coth k = (1 + e) / (1 - e) with e = exp(-2k), 1 - e = -expm1(-2k).
    let e = (-2.0 * k).exp();
    (1.0 + e) / (-(-2.0 * k).exp_m1()) - 1.0 / k
}

/// Banerjee's concentration estimate from the mean resultant length `r`,
/// r (3 - r^2) / (1 - r^2), capped at [`KAPPA_CAP`] (r >= 1 gives the cap, r <= 0 gives 0).
pub fn banerjee_kappa(r: f64) -> f32 {
    if r.is_nan() || r <= 0.0 {
        return 0.0;
    }
    if r >= 1.0 {
        return KAPPA_CAP;
    }
    let d = (1.0 - r) * (1.0 + r);
    let k = r * (3.0 - r * r) / d;
    k.min(KAPPA_CAP as f64) as f32
}

/// log of the vMF normaliser on the sphere, log(kappa / (2 pi (1 - exp(-2 kappa)))), so that
/// log vMF(n) = this + kappa (mu.n - 1).
pub fn log_norm(kappa: f64) -> f64 {
    if kappa < 1e-6 {
        // kappa / (1 - exp(-2 kappa)) = (1 + kappa + O(kappa^2)) / 2.
        return -(4.0 * std::f64::consts::PI).ln() + kappa.max(0.0);
    }
    kappa.ln() - (2.0 * std::f64::consts::PI).ln() - (-(-2.0 * kappa).exp_m1()).ln()
}

// ---------------------------------------------------------------------------------------
// Evaluation.

/// Each lobe's exponent after convolution with the Blinn-Phong lobe of exponent `alpha`.
#[inline]
pub fn convolved_alpha(kappa: f32, alpha: f32) -> f32 {
    let d = kappa + alpha;
    if d > 0.0 { kappa * alpha / d } else { 0.0 }
}

struct VmfEval {
    alpha: f32,
    /// Built for GGX: each lobe is a GGX lobe, the mean alpha^2 the last parameter.
    ggx: bool,
}

/// One lobe made ready: its weight, mean, concentration, alpha_j' and a_j A(kappa_j).
#[derive(Clone, Copy, Default)]
struct ReadyLobe {
    weight: f32,
    mean: Vec3,
    kappa: f32,
    alpha: f32,
    diffuse: f32,
}

/// A texel: its used lobes, in stored order, and whether they are GGX lobes (their
/// `alpha` a GGX alpha) or Blinn-Phong lobes (an exponent).
struct VmfTexel {
    lobes: [ReadyLobe; MAX_LOBES],
    n: usize,
    ggx: bool,
}

impl VmfTexel {
    fn used(&self) -> &[ReadyLobe] {
        &self.lobes[..self.n]
    }
}

impl Texel for VmfTexel {
    fn specular(&self, h: Vec3) -> f32 {
        if self.ggx {
            return self
                .used()
                .iter()
                .map(|l| l.weight * ggx::lobe(l.mean.dot(h), l.alpha))
                .sum();
        }
        self.used()
            .iter()
            .map(|l| l.weight * blinn_phong(l.mean.dot(h), l.alpha))
            .sum()
    }
    fn diffuse(&self, l: Vec3) -> f32 {
        self.used()
            .iter()
            .map(|o| o.diffuse * o.mean.dot(l).max(0.0))
            .sum::<f32>()
            / PI
    }
    fn ndf(&self, n: Vec3, blur: f32) -> f32 {
        self.used()
            .iter()
            .map(|l| {
                let k = l.kappa / (1.0 + l.kappa * blur.max(0.0));
                l.weight * vmf_density(l.mean.dot(n), k)
            })
            .sum()
    }
    fn phong_lobes(&self) -> Option<Vec<super::PhongLobe>> {
        (!self.ggx).then(|| {
            self.used()
                .iter()
                .map(|l| super::PhongLobe {
                    axis: l.mean,
                    exponent: l.alpha,
                    w: l.weight,
                })
                .collect()
        })
    }
    fn ggx_lobes(&self) -> Option<Vec<super::GgxLobe>> {
        self.ggx.then(|| {
            self.used()
                .iter()
                .map(|l| super::GgxLobe {
                    axis: l.mean,
                    alpha: l.alpha,
                    w: l.weight,
                })
                .collect()
        })
    }
}

impl Evaluator for VmfEval {
    fn prepare<'a>(&'a self, p: &'a [f32]) -> Box<dyn Texel + 'a> {
        let mut t = VmfTexel {
            lobes: [ReadyLobe::default(); MAX_LOBES],
            n: 0,
            ggx: self.ggx,
        };
        let a2 = if self.ggx {
            p.len()
                .checked_sub(1)
                .filter(|&i| i % LOBE_CHANNELS == 0)
                .map_or(1.0, |i| p[i])
        } else {
            0.0
        };
        // No method makes more than MAX_LOBES lobes; longer parameters keep their first ones.
        for (slot, l) in t.lobes.iter_mut().zip(lobes(p)) {
            *slot = ReadyLobe {
                weight: l.weight,
                mean: l.mean,
                kappa: l.kappa,
                alpha: if self.ggx {
                    ggx_lobe_alpha(a2, l.kappa)
                } else {
                    convolved_alpha(l.kappa, self.alpha)
                },
                diffuse: l.weight * mean_length(l.kappa),
            };
            t.n += 1;
        }
        Box::new(t)
    }
    fn stats(&self, p: &[f32]) -> Vec<Stat> {
        let mut v: Vec<Stat> = lobes(p)
            .enumerate()
            .map(|(j, l)| {
                Stat::new(
                    &format!("lobe {} (weight, mean x y z, kappa)", j + 1),
                    vec![l.weight, l.mean.x, l.mean.y, l.mean.z, l.kappa],
                )
            })
            .collect();
        v.push(Stat::new(
            "alpha' per lobe",
            lobes(p)
                .map(|l| {
                    if self.ggx {
                        ggx_lobe_alpha(p[p.len() - 1], l.kappa)
                    } else {
                        convolved_alpha(l.kappa, self.alpha)
                    }
                })
                .collect(),
        ));
        v
    }
}
