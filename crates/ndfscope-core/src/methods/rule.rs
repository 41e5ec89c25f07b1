//! What the engines' roughness rules share (MATH.md, "The engines' roughness rules"): one
//! linear normal MIP and a roughness MIP widened by a rule of the mean normal's length.
//! Each engine's method is its own file (filament, neubelt, hdrp, godot, unreal) naming
//! its [`Rule`]; the rule itself, with its source's lines and defaults, is
//! [`crate::rules::engine_rules`], which the engine export reads too.
//!
//! Under GGX the parameters are n and the perceptual roughness p (4 numbers), both
//! averaged by the MIP reduction as an engine's normal MIP and roughness MIP are; the
//! evaluator gives the GGX lobe of alpha' = rule(max(p_A^2, 0.002), r) at
//! n_A = normalize(R_k n), r = min(1, |R_k n|), and the diffuse term at n_A. At level 0
//! r = 1 and every rule leaves alpha as it is: the ground truth.
//!
//! Under Blinn-Phong (n only, 3 numbers) the exponent is carried through GGX by the usual
//! correspondence alpha_GGX^2 = 2 / (power + 2) (Walter et al. 2007; Unreal's
//! `RoughnessToSpecularPower` is its inverse), widened by the rule and brought back,
//! power' = 2 / alpha'^2 - 2: the rule as an engine would apply it to a Blinn-Phong
//! material. Exact at level 0 up to f32 rounding of the round trip.
//!
//! Between texels the parameters are interpolated and the rule applied to the result
//! (an engine interpolates its stored roughness instead; at texel centres the two agree).

use super::linear::{GgxTexel, LinearTexel, mean_normal};
use super::{Base, EnvRead, Evaluator, Expect, Method, MethodInfo, Stat, TableRow, Texel, VGroove};
use crate::lobes::ggx;
use crate::rules::engine_rules::{Rule, RuleInfo, inv_kappa_from_length};
use crate::rules::gsaa::TextureRule;
use glam::Vec3;
use std::sync::Arc;

/// The declaration every engine rule shares: no settings, off at start, exact at level 0,
/// a density, one peak between a V-groove's facets, and it filters the NDF.
pub const fn info(
    id: &'static str,
    name: &'static str,
    source: &'static str,
    wgsl: &'static str,
    rule: &'static RuleInfo,
) -> MethodInfo {
    MethodInfo {
        id,
        name,
        source,
        wgsl,
        rule: Some(rule),
        table: TableRow {
            stores: "n (3), and under GGX the perceptual roughness (4): one linear normal MIP and a roughness MIP widened by the engine's rule of r = |R n|",
            right: "what the engines ship, exactly as their sources compute it (cited by file and line in each method's file)",
            wrong: "one round lobe at the mean normal, widened by a rule of thumb; see docs/engine-rules.md",
        },
        env: EnvRead::Lobes,

        settings: &[],
        default_pane: false,
        color: None,
        expect: Expect {
            exact_at_level0: true,
            lobe_is_density: true,
            vgroove: VGroove::OnePeakBetween,
            filters_the_ndf: true,
        },
    }
}

/// GGX alpha of a Blinn-Phong exponent: sqrt(2 / (power + 2)).
pub fn ggx_of_power(power: f32) -> f32 {
    (2.0 / (power.max(0.0) + 2.0)).sqrt()
}

/// Blinn-Phong exponent of a GGX alpha: 2 / alpha^2 - 2 (alpha floored at 0.002).
pub fn power_of_ggx(alpha: f32) -> f32 {
    let a = alpha.max(ggx::ALPHA_MIN);
    (2.0 / (a * a) - 2.0).max(0.0)
}

/// An engine's rule as a method, for one base lobe.
pub struct RuleMethod {
    pub info: &'static MethodInfo,
    pub rule: Rule,
    pub base: Base,
}

impl RuleMethod {
    pub fn new(info: &'static MethodInfo, rule: Rule) -> Arc<dyn Method> {
        Arc::new(RuleMethod {
            info,
            rule,
            base: Base::BlinnPhong,
        })
    }
}

impl Method for RuleMethod {
    fn info(&self) -> &'static MethodInfo {
        self.info
    }
    fn channels(&self) -> usize {
        if self.base.is_ggx() { 4 } else { 3 }
    }
    fn ggx_roughness(&self) -> Option<f32> {
        match self.base {
            Base::Ggx { roughness } => Some(roughness),
            Base::BlinnPhong => None,
        }
    }
    fn with_base(self: Arc<Self>, base: Base) -> Arc<dyn Method> {
        Arc::new(RuleMethod {
            info: self.info,
            rule: self.rule,
            base,
        })
    }
    fn encode(&self, n: Vec3, out: &mut [f32]) {
        match self.base {
            Base::BlinnPhong => out.copy_from_slice(&n.to_array()),
            Base::Ggx { roughness } => self.encode_texel(n, roughness, out),
        }
    }
    fn encode_texel(&self, n: Vec3, r: f32, out: &mut [f32]) {
        match self.base {
            Base::BlinnPhong => out.copy_from_slice(&n.to_array()),
            Base::Ggx { .. } => out.copy_from_slice(&[n.x, n.y, n.z, r]),
        }
    }
    fn evaluator(&self, alpha: f32) -> Box<dyn Evaluator> {
        Box::new(RuleEval {
            rule: self.rule,
            power: (!self.base.is_ggx()).then_some(alpha),
        })
    }
}

struct RuleEval {
    rule: Rule,
    /// The Blinn-Phong exponent (None under GGX: the roughness is in the parameters).
    power: Option<f32>,
}

impl RuleEval {
    /// (n_A, r, alpha before the rule, alpha' after it).
    fn lobe(&self, p: &[f32]) -> (Vec3, f32, f32, f32) {
        let r = Vec3::new(p[0], p[1], p[2]).length().min(1.0);
        let a = match self.power {
            Some(power) => ggx_of_power(power),
            None => ggx::alpha_from_roughness(p[3]),
        };
        (mean_normal(p), r, a, self.rule.alpha_prime(a, r))
    }
}

impl Evaluator for RuleEval {
    fn prepare<'a>(&'a self, p: &'a [f32]) -> Box<dyn Texel + 'a> {
        let (n, r, a0, a) = self.lobe(p);
        match self.power {
            Some(_) => Box::new(LinearTexel {
                n,
                alpha: power_of_ggx(a),
            }),
            None => Box::new(GgxTexel {
                n,
                alpha: a,
                rule: Some(TextureRule {
                    rule: self.rule,
                    alpha_mip: a0,
                    r,
                }),
            }),
        }
    }
    fn stats(&self, p: &[f32]) -> Vec<Stat> {
        let (n, r, a, a2) = self.lobe(p);
        let mut out = vec![
            Stat::new("n_A (renormalised mean)", n.to_array().to_vec()),
            Stat::new("r = |R_k n|", vec![r]),
            Stat::new("1 / kappa", vec![inv_kappa_from_length(r)]),
            Stat::new("GGX alpha before / after the rule", vec![a, a2]),
        ];
        if self.power.is_some() {
            out.push(Stat::new(
                "Blinn-Phong exponent after",
                vec![power_of_ggx(a2)],
            ));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The exponent's round trip through GGX is the identity (f32 rounding: 1e-5
    /// relative up to exponent 10^4).
    #[test]
    fn power_round_trip() {
        for p in [1.0f32, 8.0, 64.0, 512.0, 10_000.0] {
            let back = power_of_ggx(ggx_of_power(p));
            assert!((back / p - 1.0).abs() < 1e-5, "{p}: {back}");
        }
    }
}
