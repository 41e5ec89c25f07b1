//! **Unity HDRP's geometric specular antialiasing** (`gsaa-hdrp`).
//!
//! v_g = 0.1 S (GeometricNormalVariance with Lit's `_SpecularAAScreenSpaceVariance` 0.1),
//! alpha'^2 = sat(alpha^2 + min(2 (v_t + v_g), 0.2^2)) (NormalFiltering,
//! `_SpecularAAThreshold` 0.2), then alpha' >= 0.002. S = |dN/dx|^2 + |dN/dy|^2 of the
//! interpolated normal (HDRP's `tangentToWorld[2]`).
//!
//! With HDRP's own texture rule under it (`texture` Some with `Rule::Hdrp`) the two
//! variances share the one clamp, as NormalFiltering's comment asks
//! ("GeometricNormalVariance + TextureNormalVariance"): alpha is then the roughness MIP's
//! (`alpha_mip`), v_t = TextureNormalVariance(r) = 0.25 / kappa (Banerjee's kappa of r,
//! 0 where r >= 1), capped at 0.03125 as the importer stores it, and the texture rule is
//! not applied again (two filters in turn would clamp twice). With S = 0 this is the
//! texture rule alone. On any other texture rule (or none) v_t = 0 and alpha is the
//! input's, already widened by that rule.
//!
//! Source: Unity-Technologies/Graphics `com.unity.render-pipelines.core/ShaderLibrary/
//! CommonMaterial.hlsl` (`NormalFiltering`: `saturate(roughness * roughness + min(2.0 *
//! variance, threshold * threshold))`; `GeometricNormalVariance`: `screenSpaceVariance *
//! (dot(deltaU, deltaU) + dot(deltaV, deltaV))`; `TextureNormalVariance`: `0.25 / kappa`;
//! `NORMALMAP_HIGHEST_VARIANCE` 0.03125), and HDRP's `Lit.shader` defaults
//! (`_EnableGeometricSpecularAA` 0, `_SpecularAAScreenSpaceVariance` 0.1,
//! `_SpecularAAThreshold` 0.2).
//!
//! Engine default: off (a Lit material's "Geometric Specular AA" toggle). Pairs with the
//! hdrp texture method.
//!
//! Gets wrong: the screen-space variance 0.1 is a tuning (the code's comment bounds it by
//! 0.5^2 = 0.25, a Gaussian kernel of half a pixel): c = 0.2 in alpha^2 + c S, against
//! gsaa-tokuyoshi19's 0.5 and gsaa-tokuyoshi21's 0.159; isotropic (both axes summed); the
//! cap 0.04 binds from 2 (v_t + v_g) = 0.04, i.e. S = 0.2 with a flat map, and then covers
//! texture and geometry together, so a bumpy map on a curved silhouette stays too sharp. It
//! sees the interpolated normal only.

use super::{GsaaInput, GsaaRule, floored, sat, spread, unit_alpha};
use crate::rules::engine_rules::{self, Param, Rule};

/// Lit.shader's `_SpecularAAScreenSpaceVariance` default.
pub const SCREEN_SPACE_VARIANCE: f32 = 0.1;

/// Lit.shader's `_SpecularAAThreshold` default (the cap on the added alpha^2 is its
/// square).
pub const THRESHOLD: f32 = engine_rules::HDRP_THRESHOLD;

/// The alpha to widen and the texture's variance v_t: (alpha_mip, TextureNormalVariance(r)
/// capped at the importer's 0.03125) on HDRP's texture rule, (alpha, 0) on any other or
/// none. Shared with gsaa-hdrp-projected.
pub(super) fn alpha_and_texture_variance(input: &GsaaInput) -> (f64, f64) {
    match input.texture {
        Some(t) if t.rule == Rule::Hdrp => {
            let v_t = f64::from(engine_rules::inv_kappa_from_length(t.r) * 0.25)
                .min(f64::from(engine_rules::HDRP_HIGHEST_VARIANCE));
            (unit_alpha(t.alpha_mip), v_t)
        }
        _ => (unit_alpha(input.alpha), 0.0),
    }
}

/// v_g = screenSpaceVariance S.
pub(super) fn geometric_variance(input: &GsaaInput) -> f64 {
    f64::from(SCREEN_SPACE_VARIANCE) * (spread(input.dndx2) + spread(input.dndy2))
}

fn apply(input: &GsaaInput) -> f32 {
    let (a, v_t) = alpha_and_texture_variance(input);
    let v_g = geometric_variance(input);
    let t = f64::from(THRESHOLD);
    floored(sat(a * a + (2.0 * (v_t + v_g)).min(t * t)).sqrt())
}

pub static RULE: GsaaRule = GsaaRule {
    id: "gsaa-hdrp",
    name: "Unity HDRP geometric specular AA (NormalFiltering)",
    source: "Unity-Technologies/Graphics com.unity.render-pipelines.core/ShaderLibrary/\
             CommonMaterial.hlsl (NormalFiltering, GeometricNormalVariance, \
             TextureNormalVariance); HDRP Lit.shader (_SpecularAAScreenSpaceVariance 0.1, \
             _SpecularAAThreshold 0.2)",
    formula: "v_g = screenSpaceVariance S; alpha'^2 = sat(alpha^2 + min(2 (v_t + v_g), \
              threshold^2)), v_t = min(0.25 / kappa(r), 0.03125) on the hdrp texture rule \
              (alpha the MIP's), else 0",
    defaults: &[
        Param {
            name: "screen_space_variance",
            value: SCREEN_SPACE_VARIANCE,
            what: "v_g = screen_space_variance S",
        },
        Param {
            name: "threshold",
            value: THRESHOLD,
            what: "cap on the added alpha^2 is threshold^2 = 0.04",
        },
        Param {
            name: "highest_variance",
            value: engine_rules::HDRP_HIGHEST_VARIANCE,
            what: "importer cap on the stored texture variance v_t",
        },
    ],
    pairs_with: Some(Rule::Hdrp),
    apply,
    wgsl: include_str!("hdrp.wgsl"),
};
