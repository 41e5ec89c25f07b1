//! **Unreal's composite roughness** (Toksvig on the Blinn-Phong power).
//!
//! Stores and evaluates as every engine rule does (see `rule.rs`): a linear normal MIP and
//! a roughness MIP (GGX), the lobe at n_A = normalize(R_k n) widened by the rule of
//! r = min(1, |R_k n|).
//!
//! The rule: V = max(0, (1 - r) / r - 0.00004) * CompositePower, power = 2 / alpha^2 - 2,
//! power' = power / (1 + V power), i.e. alpha'^2 = (alpha^2 + 2 V (1 - alpha^2)) /
//! (1 + 2 V (1 - alpha^2)).
//!
//! Source: EpicGames UnrealEngine
//! `Engine/Source/Developer/TextureCompressor/Private/TextureCompressorModule.cpp`,
//! `ApplyCompositeTexture` / `CompositeNormalLengthToRoughness` (read in public copies of
//! the source, which carry no line numbers we could trust; docs/engine-rules.md quotes the
//! lines): `Variance = (1.0f - LengthN) / LengthN; Variance = Variance - 0.00004f;`,
//! `B = 2.0f * Variance * (a2 - 1.0f); a2 = (B - a2) / (B - 1.0f)`.
//!
//! Engine defaults and clamps: CompositePower 1 (the texture's default), variance bias 0.00004; alpha' stays in
//! [0, 1] by itself; r <= 0 gives 1. Unreal's |N| is the length of its own blurred normal
//! mip chain (MipSharpening -3.5, kernel 6); we use |R_k n|.
//!
//! Gets wrong: Toksvig's variance (1 - r) / r is Blinn-Phong's, not GGX's; with CompositePower 1 it
//! widens close to Karis's rule for small spreads. Like every single-lobe map it cannot show two facets or an
//! anisotropic footprint; `fit` is the floor such a map can reach.

use super::rule::{self, RuleMethod};
use super::{MethodEntry, MethodInfo, MethodSettings};
use crate::rules::engine_rules::{self, Param, Rule, RuleInfo, Space};

/// The rule as its source computes it, with the engine's defaults.
pub static RULE: RuleInfo = RuleInfo {
    rule: Rule::Unreal,
    source: "EpicGames UnrealEngine Engine/Source/Developer/TextureCompressor/Private/\
             TextureCompressorModule.cpp ApplyCompositeTexture (public copies)",
    space: Space::Perceptual,
    formula: "V = max(0, (1 - r) / r - 0.00004) * power; \
              alpha'^2 = (alpha^2 + 2 V (1 - alpha^2)) / (1 + 2 V (1 - alpha^2))",
    defaults: &[
        Param {
            name: "composite_power",
            value: engine_rules::UNREAL_COMPOSITE_POWER,
            what: "CompositePower: scales the variance",
        },
        Param {
            name: "variance_bias",
            value: engine_rules::UNREAL_VARIANCE_BIAS,
            what: "subtracted from the Toksvig variance",
        },
    ],
};

pub static INFO: MethodInfo = rule::info(
    "unreal",
    "Unreal composite roughness (engine rule)",
    include_str!("unreal.rs"),
    concat!(include_str!("rule.wgsl"), include_str!("unreal.wgsl")),
    &RULE,
);

pub const ENTRY: MethodEntry = MethodEntry {
    info: &INFO,
    make: |_s: &MethodSettings| RuleMethod::new(&INFO, Rule::Unreal),
};
