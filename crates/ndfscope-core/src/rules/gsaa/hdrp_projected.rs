//! **Unity's projected-space normal filtering** (`gsaa-hdrp-projected`).
//!
//! zeta = alpha^2 / (1 - alpha^2), f = sat(zeta + min(2 (v_t + v_g), 0.2^2)),
//! alpha'^2 = f / (f + 1), then alpha' >= 0.002; v_g = 0.1 S and v_t, alpha as in
//! gsaa-hdrp (v_t and the roughness MIP's alpha on HDRP's texture rule, else 0 and the
//! input's alpha).
//!
//! As written it saturates the projected roughness zeta, not alpha^2: every alpha^2 > 1/2
//! (zeta > 1) comes out as 1/2, alpha' = 0.7071, even on the plane with nothing to add.
//! Kept as the source has it: a rough material is made smoother.
//!
//! Source: Unity-Technologies/Graphics `com.unity.render-pipelines.core/ShaderLibrary/
//! CommonMaterial.hlsl` (`ProjectedSpaceNormalFiltering`: `projRoughness2 =
//! squaredRoughness / (1.0 - squaredRoughness)`, `saturate(projRoughness2 + min(2.0 *
//! variance, threshold * threshold))`, `filteredProjRoughness2 / (filteredProjRoughness2
//! + 1.0f)`), after Tokuyoshi & Kaplanyan, JCGT 10(2) 2021; the defaults of HDRP's
//! `Lit.shader` as in gsaa-hdrp.
//!
//! Engine default: off; HDRP Lit uses NormalFiltering (gsaa-hdrp), not this. Pairs with
//! the hdrp texture method.
//!
//! Gets wrong: besides alpha^2 > 1/2 going to 1/2 (above), the projected form adds the
//! kernel where the paper does, but the cap 0.04 and the screen-space variance 0.1 are
//! HDRP's tunings; isotropic; interpolated normal only.

use super::hdrp::{THRESHOLD, alpha_and_texture_variance, geometric_variance};
use super::{GsaaInput, GsaaRule, floored, sat};
use crate::rules::engine_rules::Rule;
use crate::rules::engine_rules::{self, Param};

fn apply(input: &GsaaInput) -> f32 {
    let (a, v_t) = alpha_and_texture_variance(input);
    let v_g = geometric_variance(input);
    let t = f64::from(THRESHOLD);
    let a2 = a * a;
    // alpha = 1 gives zeta = +infinity, which sat takes to 1.
    let zeta = a2 / (1.0 - a2);
    let f = sat(zeta + (2.0 * (v_t + v_g)).min(t * t));
    floored((f / (f + 1.0)).sqrt())
}

pub static RULE: GsaaRule = GsaaRule {
    id: "gsaa-hdrp-projected",
    name: "Unity projected-space normal filtering (ProjectedSpaceNormalFiltering)",
    source: "Unity-Technologies/Graphics com.unity.render-pipelines.core/ShaderLibrary/\
             CommonMaterial.hlsl (ProjectedSpaceNormalFiltering, GeometricNormalVariance, \
             TextureNormalVariance), after Tokuyoshi & Kaplanyan JCGT 10(2) 2021; HDRP \
             Lit.shader defaults",
    formula: "zeta = alpha^2 / (1 - alpha^2), f = sat(zeta + min(2 (v_t + v_g), threshold^2)), \
              alpha'^2 = f / (f + 1) (alpha^2 > 1/2 gives 1/2)",
    defaults: &[
        Param {
            name: "screen_space_variance",
            value: super::hdrp::SCREEN_SPACE_VARIANCE,
            what: "v_g = screen_space_variance S",
        },
        Param {
            name: "threshold",
            value: THRESHOLD,
            what: "cap on the added projected roughness is threshold^2 = 0.04",
        },
        Param {
            name: "highest_variance",
            value: engine_rules::HDRP_HIGHEST_VARIANCE,
            what: "importer cap on the stored texture variance v_t",
        },
    ],
    pairs_with: Some(Rule::Hdrp),
    apply,
    wgsl: include_str!("hdrp_projected.wgsl"),
};
