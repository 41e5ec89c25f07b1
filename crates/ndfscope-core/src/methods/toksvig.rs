//! **Toksvig** (Toksvig 2005).
//!
//! Stores: the normal n (3 numbers), averaged by the MIP reduction; the shortening of
//! the average, r = min(1, |R_k n|), measures the spread of the normals.
//!
//! Evaluates: alpha' = alpha r / (r + alpha (1 - r)); specular
//! (alpha'+1)/(2 pi) max(0, n_A.h)^alpha' with n_A = normalize(R_k n); diffuse
//! max(0, (R_k n).l)/pi (the un-normalised mean is exact for the unclamped cosine).
//! Its NDF is the lobe of exponent r / (1 - r): variances add, 1/alpha' = 1/alpha + (1-r)/r.
//!
//! Gets wrong: the lobe stays round (isotropic) and centred on the mean normal, so
//! anisotropic footprints (scratches, grooves) and multi-modal ones (a V-groove) come out
//! as one blurry round lobe. Cheap and robust.
//!
//! Under GGX: stores n and alpha^2 (4 numbers), both averaged. GGX has no finite slope
//! variance, so the stand-in is the Gaussian of the same peak: a GGX lobe of alpha peaks
//! at 1/(pi alpha^2), a Gaussian (vMF) lobe of per-axis variance v at 1/(2 pi v), so
//! alpha^2 stands for 2v and variances add as alpha'^2 = R_k alpha^2 + 2 (1 - r)/r
//! (Toksvig's NDF variance (1 - r)/r), clamped to [0.002^2, 1]; specular GGX of alpha'
//! at n_A, diffuse as above. At level 0 r = 1 and alpha' is the texel's alpha: measured
//! error against the ground truth 3e-6 of the peak (RMSE / max) at roughness 0.3 (r = |n| in f32 is
//! 1 - 6e-8, which adds 1.2e-7 to alpha^2).
//!
//! Source: M. Toksvig, "Mipmapping normal maps", JGT 2005.

use super::Base;
use super::{
    EnvRead, Evaluator, Expect, Method, MethodEntry, MethodInfo, MethodSettings, Stat, TableRow,
    Texel, VGroove, blurred_delta,
};
use crate::lobes::brdf::blinn_phong;
use crate::lobes::ggx;
use glam::Vec3;
use std::f32::consts::PI;
use std::sync::Arc;

pub static INFO: MethodInfo = MethodInfo {
    id: "toksvig",
    name: "Toksvig (shortened mean normal)",
    source: include_str!("toksvig.rs"),
    wgsl: include_str!("toksvig.wgsl"),
    settings: &[],
    default_pane: false,
    color: None,
    expect: Expect {
        exact_at_level0: true,
        lobe_is_density: true,
        vgroove: VGroove::OnePeakBetween,
        filters_the_ndf: true,
    },
    table: TableRow {
        stores: "n (3): the shortening r = |R n| gives alpha' = alpha r/(r + alpha(1-r))",
        right: "energy of round, unimodal footprints; cheap",
        wrong: "round lobe only: no anisotropy, one lobe for a V-groove; heavy tails (a few bumps on a flat field) come out far too bright at grazing angles",
    },
    env: EnvRead::Lobes,
    rule: None,
};

pub const ENTRY: MethodEntry = MethodEntry {
    info: &INFO,
    make: |_s: &MethodSettings| Arc::new(Toksvig),
};

pub struct Toksvig;

impl Method for Toksvig {
    fn info(&self) -> &'static MethodInfo {
        &INFO
    }
    fn channels(&self) -> usize {
        3
    }
    fn with_base(self: Arc<Self>, base: Base) -> Arc<dyn Method> {
        match base {
            Base::BlinnPhong => self,
            Base::Ggx { roughness } => Arc::new(ToksvigGgx { roughness }),
        }
    }
    fn encode(&self, n: Vec3, out: &mut [f32]) {
        out.copy_from_slice(&n.to_array());
    }
    fn evaluator(&self, alpha: f32) -> Box<dyn Evaluator> {
        Box::new(ToksvigEval { alpha })
    }
}

/// Toksvig under GGX: n and alpha^2, both averaged.
pub struct ToksvigGgx {
    roughness: f32,
}

impl Method for ToksvigGgx {
    fn info(&self) -> &'static MethodInfo {
        &INFO
    }
    fn channels(&self) -> usize {
        4
    }
    fn ggx_roughness(&self) -> Option<f32> {
        Some(self.roughness)
    }
    fn with_base(self: Arc<Self>, base: Base) -> Arc<dyn Method> {
        match base {
            Base::BlinnPhong => Arc::new(Toksvig),
            Base::Ggx { roughness } => Arc::new(ToksvigGgx { roughness }),
        }
    }
    fn encode(&self, n: Vec3, out: &mut [f32]) {
        self.encode_texel(n, self.roughness, out)
    }
    fn encode_texel(&self, n: Vec3, r: f32, out: &mut [f32]) {
        let a = ggx::alpha_from_roughness(r);
        out.copy_from_slice(&[n.x, n.y, n.z, a * a]);
    }
    fn evaluator(&self, _alpha: f32) -> Box<dyn Evaluator> {
        Box::new(ToksvigGgxEval)
    }
}

/// Toksvig's alpha' under GGX: sqrt(alpha2 + 2 (1 - r)/r), clamped to [0.002, 1]
/// (r <= 0 gives 1).
pub fn toksvig_ggx_alpha(alpha2: f32, r: f32) -> f32 {
    let r = r.clamp(0.0, 1.0);
    let a2 = if r > 0.0 {
        alpha2.max(0.0) + 2.0 * (1.0 - r) / r
    } else {
        1.0
    };
    a2.sqrt().clamp(ggx::ALPHA_MIN, 1.0)
}

struct ToksvigGgxEval;

/// A texel under GGX: its mean normal M, the direction of M, alpha' and the variance of
/// its NDF.
struct ToksvigGgxTexel {
    t: ToksvigTexel,
}

impl Texel for ToksvigGgxTexel {
    fn specular(&self, h: Vec3) -> f32 {
        ggx::lobe(self.t.mu.dot(h), self.t.alpha)
    }
    fn diffuse(&self, l: Vec3) -> f32 {
        self.t.diffuse(l)
    }
    fn ndf(&self, n: Vec3, blur: f32) -> f32 {
        self.t.ndf(n, blur)
    }
    fn ggx_lobes(&self) -> Option<Vec<super::GgxLobe>> {
        Some(vec![super::GgxLobe {
            axis: self.t.mu,
            alpha: self.t.alpha,
            w: 1.0,
        }])
    }
}

impl Evaluator for ToksvigGgxEval {
    fn prepare<'a>(&'a self, p: &'a [f32]) -> Box<dyn Texel + 'a> {
        let m = Vec3::new(p[0], p[1], p[2]);
        let r = m.length().min(1.0);
        Box::new(ToksvigGgxTexel {
            t: ToksvigTexel {
                m,
                mu: m.normalize_or(Vec3::Z),
                alpha: toksvig_ggx_alpha(p[3], r),
                var: if r > 0.0 {
                    (1.0 - r) / r
                } else {
                    f32::INFINITY
                },
            },
        })
    }
    fn stats(&self, p: &[f32]) -> Vec<Stat> {
        let m = Vec3::new(p[0], p[1], p[2]);
        let r = m.length().min(1.0);
        vec![
            Stat::new("r (mean length)", vec![r]),
            Stat::new("mean alpha^2", vec![p[3]]),
            Stat::new("GGX alpha'", vec![toksvig_ggx_alpha(p[3], r)]),
        ]
    }
}

/// Toksvig's effective exponent for mean length `r` (clamped to [0, 1]).
pub fn toksvig_alpha(alpha: f32, r: f32) -> f32 {
    let r = r.clamp(0.0, 1.0);
    let d = r + alpha * (1.0 - r);
    if d <= 0.0 { 0.0 } else { alpha * r / d }
}

struct ToksvigEval {
    alpha: f32,
}

/// A texel: its mean normal M, the direction of M, alpha' and the variance of its NDF.
struct ToksvigTexel {
    m: Vec3,
    mu: Vec3,
    alpha: f32,
    /// Variance of the NDF lobe, (1 - r) / r (infinite at r = 0).
    var: f32,
}

impl Texel for ToksvigTexel {
    fn specular(&self, h: Vec3) -> f32 {
        blinn_phong(self.mu.dot(h), self.alpha)
    }
    fn diffuse(&self, l: Vec3) -> f32 {
        self.m.dot(l).max(0.0) / PI
    }
    fn ndf(&self, n: Vec3, blur: f32) -> f32 {
        // The lobe's variance plus the blur; a lobe of exponent 1/var.
        let var = self.var + blur;
        if var <= 1.0 / super::KAPPA_CAP {
            return blurred_delta(self.mu, n, blur);
        }
        blinn_phong(self.mu.dot(n), 1.0 / var)
    }
    fn phong_lobes(&self) -> Option<Vec<super::PhongLobe>> {
        Some(vec![super::PhongLobe {
            axis: self.mu,
            exponent: self.alpha,
            w: 1.0,
        }])
    }
}

impl Evaluator for ToksvigEval {
    fn prepare<'a>(&'a self, p: &'a [f32]) -> Box<dyn Texel + 'a> {
        let m = Vec3::new(p[0], p[1], p[2]);
        let r = m.length().min(1.0);
        Box::new(ToksvigTexel {
            m,
            mu: m.normalize_or(Vec3::Z),
            alpha: toksvig_alpha(self.alpha, r),
            var: if r > 0.0 {
                (1.0 - r) / r
            } else {
                f32::INFINITY
            },
        })
    }
    fn stats(&self, p: &[f32]) -> Vec<Stat> {
        let m = Vec3::new(p[0], p[1], p[2]);
        let r = m.length().min(1.0);
        vec![
            Stat::new("r (mean length)", vec![r]),
            Stat::new("alpha'", vec![toksvig_alpha(self.alpha, r)]),
        ]
    }
}
