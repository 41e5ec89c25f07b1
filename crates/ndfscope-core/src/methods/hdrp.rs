//! **Unity HDRP's normal map filtering**.
//!
//! Stores and evaluates as every engine rule does (see `rule.rs`): a linear normal MIP and
//! a roughness MIP (GGX), the lobe at n_A = normalize(R_k n) widened by the rule of
//! r = min(1, |R_k n|).
//!
//! The rule: variance v = min(1 / (4 kappa), 0.03125) stored by the importer; the shader's
//! `NormalFiltering` gives alpha'^2 = min(1, alpha^2 + min(2 v, t^2)), threshold t = 0.2.
//!
//! Source: Unity-Technologies/Graphics
//! `com.unity.render-pipelines.high-definition/Editor/AssetProcessors/NormalMapFilteringTexturePostprocessor.cs`
//! lines 106 (`highestVarianceAllowed = 0.03125f`), 138-144 (`variance = 1.0f / (4.0f *
//! kappa)`), 179 (the cap) in HDRP 17.1.0, and
//! `com.unity.render-pipelines.core/ShaderLibrary/CommonMaterial.hlsl` lines 175-190
//! (`saturate(roughness * roughness + min(2.0 * variance, threshold * threshold))`) in
//! core 12.1.6; t's default `_SpecularAAThreshold` = 0.2 (Lit.shader line 177).
//!
//! Engine defaults and clamps: threshold 0.2 (a material property), the importer's variance cap 0.03125, saturate;
//! the stored variance is exact here (HDRP keeps it 8-bit in BC7).
//!
//! Gets wrong: the cap t^2 = 0.04 on the added alpha^2 binds from r below 0.92: a rough footprint gets
//! at most alpha' = 0.2 added in quadrature, so distant bumpy maps stay too sharp. Like every single-lobe map it cannot show two facets or an
//! anisotropic footprint; `fit` is the floor such a map can reach.

use super::rule::{self, RuleMethod};
use super::{MethodEntry, MethodInfo, MethodSettings};
use crate::rules::engine_rules::{self, Param, Rule, RuleInfo, Space};

/// The rule as its source computes it, with the engine's defaults.
pub static RULE: RuleInfo = RuleInfo {
    rule: Rule::Hdrp,
    source: "Unity-Technologies/Graphics HDRP Editor/AssetProcessors/\
             NormalMapFilteringTexturePostprocessor.cs lines 106-179 (17.1.0); core \
             ShaderLibrary/CommonMaterial.hlsl lines 175-190 (12.1.6)",
    space: Space::Alpha,
    formula: "v = min(1 / (4 kappa), 0.03125); alpha'^2 = min(1, alpha^2 + min(2 v, t^2))",
    defaults: &[
        Param {
            name: "threshold",
            value: engine_rules::HDRP_THRESHOLD,
            what: "t: cap on the added alpha^2 is t^2 (material property, default 0.2)",
        },
        Param {
            name: "highest_variance",
            value: engine_rules::HDRP_HIGHEST_VARIANCE,
            what: "importer cap on the stored variance (0.25^2 / 2)",
        },
    ],
};

pub static INFO: MethodInfo = rule::info(
    "hdrp",
    "Unity HDRP normal map filtering (engine rule)",
    include_str!("hdrp.rs"),
    concat!(include_str!("rule.wgsl"), include_str!("hdrp.wgsl")),
    &RULE,
);

pub const ENTRY: MethodEntry = MethodEntry {
    info: &INFO,
    make: |_s: &MethodSettings| RuleMethod::new(&INFO, Rule::Hdrp),
};
