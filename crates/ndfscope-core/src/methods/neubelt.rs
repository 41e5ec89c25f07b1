//! **Neubelt & Pettineo's roughness rule** (The Order: 1886; EA TextureSets).
//!
//! Stores and evaluates as every engine rule does (see `rule.rs`): a linear normal MIP and
//! a roughness MIP (GGX), the lobe at n_A = normalize(R_k n) widened by the rule of
//! r = min(1, |R_k n|).
//!
//! The rule: alpha'^2 = alpha^2 + 1 / kappa, kappa = r (3 - r^2) / (1 - r^2).
//!
//! Source: the SIGGRAPH 2013 course notes' `ComputeRoughness` listing
//! (`sqrt(roughness * roughness + (1.0f / kappa))`, roughness the GGX alpha), and
//! electronicarts/texturesets `Source/TextureSetsStandardModules/Private/PBRSurface/
//! TextureOperatorNormalToRoughness.cpp` lines 95-102 at edaad82:
//! `Roughness = FMath::Pow(FMath::Pow(Roughness, 4) + kappa, 0.25f)` with `kappa` holding
//! 1 / kappa and Roughness perceptual: the same rule.
//!
//! Engine defaults and clamps: kappa = 10000 where r >= 1 in the notes (EA adds 0; we add 0); no clamp (we clamp
//! to 1); mips > 0 only.
//!
//! Gets wrong: half of Karis's 2 / kappa, so rough footprints stay a little too sharp. Like every single-lobe map it cannot show two facets or an
//! anisotropic footprint; `fit` is the floor such a map can reach.

use super::rule::{self, RuleMethod};
use super::{MethodEntry, MethodInfo, MethodSettings};
use crate::rules::engine_rules::{self, Param, Rule, RuleInfo, Space};

/// The rule as its source computes it, with the engine's defaults.
pub static RULE: RuleInfo = RuleInfo {
    rule: Rule::Neubelt,
    source: "The Order: 1886 course notes (SIGGRAPH 2013), ComputeRoughness listing; \
             electronicarts/texturesets TextureOperatorNormalToRoughness.cpp lines \
             95-102 at edaad82",
    space: Space::Alpha,
    formula: "alpha'^2 = alpha^2 + 1 / kappa",
    defaults: &[Param {
        name: "kappa_at_unit_length",
        value: engine_rules::SOURCE_KAPPA_AT_UNIT_LENGTH,
        what: "kappa where r >= 1 in the course notes (EA TextureSets adds 0; infinite here)",
    }],
};

pub static INFO: MethodInfo = rule::info(
    "neubelt",
    "Neubelt & Pettineo / EA TextureSets (engine rule)",
    include_str!("neubelt.rs"),
    concat!(include_str!("rule.wgsl"), include_str!("neubelt.wgsl")),
    &RULE,
);

pub const ENTRY: MethodEntry = MethodEntry {
    info: &INFO,
    make: |_s: &MethodSettings| RuleMethod::new(&INFO, Rule::Neubelt),
};
