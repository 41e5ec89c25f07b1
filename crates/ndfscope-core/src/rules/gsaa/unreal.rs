//! **Unreal's normal curvature to roughness** (`gsaa-unreal`).
//!
//! rho' = max(rho, sat(scale * max(|dN/dx|^2, |dN/dy|^2)^exponent + bias)), rho =
//! sqrt(alpha) Unreal's roughness, with r.NormalCurvatureToRoughnessScale 1, Bias 0,
//! Exponent 0.333; alpha' = rho'^2, then alpha' >= 0.002. N is the interpolated vertex
//! normal (`WorldVertexNormal_Center`).
//!
//! Source: Unreal Engine 4.26 `Engine/Shaders/Private/BasePassPixelShader.usf`
//! (`NormalCurvatureToRoughness`: `pow(max(x, y), NormalCurvatureToRoughnessScaleBias.z)`,
//! `saturate(CurvatureApprox * ScaleBias.x + ScaleBias.y)`, then `GBuffer.Roughness =
//! max(GBuffer.Roughness, GeometricAARoughness)`); the console variables'
//! defaults r.NormalCurvatureToRoughnessScale 1, Bias 0, Exponent 0.333.
//!
//! Engine default: off; a material asks for it (`bNormalCurvatureToRoughness`,
//! `MATERIAL_NORMAL_CURVATURE_TO_ROUGHNESS`). Pairs with the unreal texture method.
//!
//! Gets wrong: a floor, not a sum: a rough enough surface gains nothing however fast it
//! turns, and a smooth one jumps to the curvature's roughness, not to its own widened
//! by it (at alpha = 0.3, S = 0.1 it adds nothing; at alpha = 0.01 it gives rho' = 0.392);
//! the cube root of the larger axis is a tuning curve, not a variance (it rises steeply at
//! small curvature: max = 1e-3 gives rho' = 0.1, alpha' = 0.01); it keeps only the larger
//! screen axis.

use super::{GsaaInput, GsaaRule, floored, sat, spread, unit_alpha};
use crate::rules::engine_rules::Param;
use crate::rules::engine_rules::Rule;

/// r.NormalCurvatureToRoughnessScale's default.
pub const SCALE: f32 = 1.0;

/// r.NormalCurvatureToRoughnessBias's default.
pub const BIAS: f32 = 0.0;

/// r.NormalCurvatureToRoughnessExponent's default.
pub const EXPONENT: f32 = 0.333;

fn apply(input: &GsaaInput) -> f32 {
    let rho = unit_alpha(input.alpha).sqrt();
    let m = spread(input.dndx2).max(spread(input.dndy2));
    let curvature = m.powf(f64::from(EXPONENT));
    let rho2 = rho.max(sat(f64::from(SCALE) * curvature + f64::from(BIAS)));
    floored(rho2 * rho2)
}

pub static RULE: GsaaRule = GsaaRule {
    id: "gsaa-unreal",
    name: "Unreal normal curvature to roughness",
    source: "Unreal Engine 4.26 Engine/Shaders/Private/BasePassPixelShader.usf \
             (NormalCurvatureToRoughness); r.NormalCurvatureToRoughnessScale 1, Bias 0, \
             Exponent 0.333",
    formula: "rho' = max(rho, sat(scale max(|dN/dx|^2, |dN/dy|^2)^exponent + bias)), \
              rho = sqrt(alpha), alpha' = rho'^2",
    defaults: &[
        Param {
            name: "scale",
            value: SCALE,
            what: "r.NormalCurvatureToRoughnessScale",
        },
        Param {
            name: "bias",
            value: BIAS,
            what: "r.NormalCurvatureToRoughnessBias",
        },
        Param {
            name: "exponent",
            value: EXPONENT,
            what: "r.NormalCurvatureToRoughnessExponent",
        },
    ],
    pairs_with: Some(Rule::Unreal),
    apply,
    wgsl: include_str!("unreal.wgsl"),
};
