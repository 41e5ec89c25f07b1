//! **Linear MIP** (what every naive MIP chain does).
//!
//! Stores: the normal n (3 numbers), averaged by the MIP reduction.
//!
//! Evaluates: n_A = normalize(R_k n); specular s(n_A, h) = (alpha+1)/(2 pi) max(0, n_A.h)^alpha,
//! diffuse max(0, n_A.l)/pi.
//!
//! Gets wrong: the spread of the normals is thrown away, so a distant bumpy surface
//! shades like a flat mirror: highlights stay too sharp and too bright, and they
//! shimmer as the camera moves. Exact at level 0 only.
//!
//! Under GGX: stores n and the perceptual roughness r (4 numbers), both averaged by the
//! MIP reduction, as an engine's normal MIP and roughness MIP are (a plain MIP of the
//! roughness texture, not of alpha); specular GGX of alpha_A = max(r_A^2, 0.002) at n_A,
//! diffuse as above. Level 0 is the ground truth itself: measured error (RMSE / max) 3e-6
//! of the peak at roughness 0.3 and on a two-roughness map.
//!
//! Source: standard MIP mapping of normal maps; see Bruneton & Neyret 2012.

use super::Base;
use super::{
    EnvRead, Evaluator, Expect, GgxLobe, Method, MethodEntry, MethodInfo, MethodSettings, Stat,
    TableRow, Texel, VGroove, blurred_delta,
};
use crate::lobes::brdf::{blinn_phong, lambert};
use crate::lobes::ggx;
use glam::Vec3;
use std::sync::Arc;

pub static INFO: MethodInfo = MethodInfo {
    id: "linear",
    name: "Linear MIP (averaged normals)",
    source: include_str!("linear.rs"),
    wgsl: include_str!("linear.wgsl"),
    settings: &[],
    default_pane: true,
    color: None,
    expect: Expect {
        exact_at_level0: true,
        lobe_is_density: true,
        vgroove: VGroove::OnePeakBetween,
        filters_the_ndf: false,
    },
    table: TableRow {
        stores: "n (3)",
        right: "exact at level 0; what every MIP chain does",
        wrong: "the spread is lost: highlights too sharp, too bright, shimmering",
    },
    env: EnvRead::Lobes,
    rule: None,
};

pub const ENTRY: MethodEntry = MethodEntry {
    info: &INFO,
    make: |_s: &MethodSettings| Arc::new(Linear),
};

pub struct Linear;

impl Method for Linear {
    fn info(&self) -> &'static MethodInfo {
        &INFO
    }
    fn channels(&self) -> usize {
        3
    }
    fn with_base(self: Arc<Self>, base: Base) -> Arc<dyn Method> {
        match base {
            Base::BlinnPhong => self,
            Base::Ggx { roughness } => Arc::new(LinearGgx { roughness }),
        }
    }
    fn encode(&self, n: Vec3, out: &mut [f32]) {
        out.copy_from_slice(&n.to_array());
    }
    fn evaluator(&self, alpha: f32) -> Box<dyn Evaluator> {
        Box::new(LinearEval { alpha })
    }
}

/// Linear MIP under GGX: n and the perceptual roughness r, both averaged.
pub struct LinearGgx {
    /// The constant where the surface has no roughness map.
    roughness: f32,
}

impl Method for LinearGgx {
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
            Base::BlinnPhong => Arc::new(Linear),
            Base::Ggx { roughness } => Arc::new(LinearGgx { roughness }),
        }
    }
    fn encode(&self, n: Vec3, out: &mut [f32]) {
        self.encode_texel(n, self.roughness, out)
    }
    fn encode_texel(&self, n: Vec3, r: f32, out: &mut [f32]) {
        out.copy_from_slice(&[n.x, n.y, n.z, r]);
    }
    fn evaluator(&self, _alpha: f32) -> Box<dyn Evaluator> {
        Box::new(LinearGgxEval)
    }
}

struct LinearGgxEval;

/// A texel: its renormalised mean normal, under the GGX lobe of `alpha`.
pub(super) struct GgxTexel {
    pub n: Vec3,
    pub alpha: f32,
    /// The engine's texture rule that widened alpha (the rule methods).
    pub rule: Option<crate::rules::gsaa::TextureRule>,
}

impl Texel for GgxTexel {
    fn specular(&self, h: Vec3) -> f32 {
        ggx::lobe(self.n.dot(h), self.alpha)
    }
    fn diffuse(&self, l: Vec3) -> f32 {
        lambert(self.n.dot(l))
    }
    fn ndf(&self, n: Vec3, blur: f32) -> f32 {
        blurred_delta(self.n, n, blur)
    }
    fn ggx_lobes(&self) -> Option<Vec<GgxLobe>> {
        Some(vec![GgxLobe {
            axis: self.n,
            alpha: self.alpha,
            w: 1.0,
        }])
    }
    fn texture_rule(&self) -> Option<crate::rules::gsaa::TextureRule> {
        self.rule
    }
}

impl Evaluator for LinearGgxEval {
    fn prepare<'a>(&'a self, p: &'a [f32]) -> Box<dyn Texel + 'a> {
        Box::new(GgxTexel {
            n: mean_normal(p),
            alpha: ggx::alpha_from_roughness(p[3]),
            rule: None,
        })
    }
    fn stats(&self, p: &[f32]) -> Vec<Stat> {
        vec![
            Stat::new(
                "n_A (renormalised mean)",
                mean_normal(p).to_array().to_vec(),
            ),
            Stat::new("r_A (mean roughness)", vec![p[3]]),
            Stat::new("GGX alpha", vec![ggx::alpha_from_roughness(p[3])]),
        ]
    }
}

struct LinearEval {
    alpha: f32,
}

/// The renormalised mean normal of parameters `p` (+z for a zero mean).
#[inline]
pub(super) fn mean_normal(p: &[f32]) -> Vec3 {
    Vec3::new(p[0], p[1], p[2]).normalize_or(Vec3::Z)
}

/// A texel: its renormalised mean normal, under the Blinn-Phong lobe of `alpha`.
pub(super) struct LinearTexel {
    pub n: Vec3,
    pub alpha: f32,
}

impl Texel for LinearTexel {
    fn specular(&self, h: Vec3) -> f32 {
        blinn_phong(self.n.dot(h), self.alpha)
    }
    fn diffuse(&self, l: Vec3) -> f32 {
        lambert(self.n.dot(l))
    }
    fn ndf(&self, n: Vec3, blur: f32) -> f32 {
        blurred_delta(self.n, n, blur)
    }
    fn phong_lobes(&self) -> Option<Vec<super::PhongLobe>> {
        Some(vec![super::PhongLobe {
            axis: self.n,
            exponent: self.alpha,
            w: 1.0,
        }])
    }
}

impl Evaluator for LinearEval {
    fn prepare<'a>(&'a self, p: &'a [f32]) -> Box<dyn Texel + 'a> {
        Box::new(LinearTexel {
            n: mean_normal(p),
            alpha: self.alpha,
        })
    }
    fn stats(&self, p: &[f32]) -> Vec<Stat> {
        vec![Stat::new(
            "n_A (renormalised mean)",
            mean_normal(p).to_array().to_vec(),
        )]
    }
}
