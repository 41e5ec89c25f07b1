//! **Filament's roughness rule** (google/filament `tools/roughness-prefilter`).
//!
//! Stores and evaluates as every engine rule does (see `rule.rs`): a linear normal MIP and
//! a roughness MIP (GGX), the lobe at n_A = normalize(R_k n) widened by the rule of
//! r = min(1, |R_k n|).
//!
//! The rule: variance = 0.25 / kappa, p'^2 = p^2 + min(2 variance, 0.2^2) on the map's
//! perceptual roughness p (alpha = p^2), so alpha' = min(1, alpha + min(1 / (2 kappa),
//! 0.04)), kappa = r (3 - r^2) / (1 - r^2).
//!
//! Source: google/filament `tools/roughness-prefilter/src/main.cpp` at commit 28fc69f:
//! `normalFiltering`, lines 193-195: `return std::sqrt(roughness * roughness +
//! std::min(2.0f * variance, threshold * threshold))`; `solveVMF`, lines 216-229: `float r
//! = length(averageNormal)` (216), `float variance = 0.0f` (217), `if (r < 1.0f)` (219),
//! `kappa = (3.0f * r - r * r2) / (1.0f - r2)` (221), `variance = 0.25f / kappa` (222),
//! `return normalFiltering(roughness, variance, 0.2f)` (229). `roughness` is the map's
//! value (its box-filtered mip), read by Filament's materials as perceptual roughness.
//! This is the rule of commit 841f76f ("Update roughness-prefilter", May 2019). From
//! August 2018 to then the tool returned `std::sqrt(roughness * roughness + (2.0f /
//! kappa))` with kappa = 10000 where r >= 1 (lines 199-209 at f8a8098); see
//! docs/engine-rules.md.
//!
//! Engine defaults and clamps: threshold 0.2 (a constant in the tool); variance 0 where
//! r >= 1, as here; no clamp in the tool (p' reaches sqrt(1 + 0.04) at p = 1; we clamp to
//! 1, what the UNORM map stores); level 0 copied unchanged.
//!
//! Gets wrong: the comment still cites Karis's alpha'^2 = alpha^2 + 2 / kappa, but the
//! tool adds a quarter of that, capped at 0.04, to p^2: HDRP's term in the other space.
//! Added to p^2 = alpha rather than alpha^2 it widens a smooth material far less, and
//! never by more than 0.04 in alpha (the cap binds from r below 0.9174, kappa 12.5), so
//! smooth materials with a wide spread stay much too sharp: the furthest of the rules in
//! the README's table. Like every single-lobe map it cannot show two facets or an
//! anisotropic footprint; `fit` is the floor such a map can reach.

use super::rule::{self, RuleMethod};
use super::{MethodEntry, MethodInfo, MethodSettings};
use crate::rules::engine_rules::{self, Param, Rule, RuleInfo, Space};

/// The rule as its source computes it, with the engine's defaults.
pub static RULE: RuleInfo = RuleInfo {
    rule: Rule::Filament,
    source: "google/filament tools/roughness-prefilter/src/main.cpp normalFiltering \
             and solveVMF, lines 193-195 and 216-229 at 28fc69f (the rule of 841f76f, \
             May 2019)",
    space: Space::Perceptual,
    formula: "v = 0.25 / kappa; p'^2 = p^2 + min(2 v, 0.2^2)",
    defaults: &[Param {
        name: "threshold",
        value: engine_rules::FILAMENT_THRESHOLD,
        what: "cap on the added p^2 is threshold^2",
    }],
};

pub static INFO: MethodInfo = rule::info(
    "filament",
    "Filament roughness-prefilter (engine rule)",
    include_str!("filament.rs"),
    concat!(include_str!("rule.wgsl"), include_str!("filament.wgsl")),
    &RULE,
);

pub const ENTRY: MethodEntry = MethodEntry {
    info: &INFO,
    make: |_s: &MethodSettings| RuleMethod::new(&INFO, Rule::Filament),
};
