//! **Filament's roughness rule** (google/filament `tools/roughness-prefilter`).
//!
//! Stores and evaluates as every engine rule does (see `rule.rs`): a linear normal MIP and
//! a roughness MIP (GGX), the lobe at n_A = normalize(R_k n) widened by the rule of
//! r = min(1, |R_k n|).
//!
//! The rule: p'^2 = p^2 + 2 / kappa on the map's perceptual roughness p (alpha = p^2), so
//! alpha' = min(1, alpha + 2 / kappa), kappa = r (3 - r^2) / (1 - r^2).
//!
//! Source: google/filament `tools/roughness-prefilter/src/main.cpp`, `solveVMF`, lines 199-209
//! at commit f8a8098 (2018): `kappa = (3.0f * r - r * r * r) / (1.0f - r * r)` (line 202),
//! `return std::sqrt(roughness * roughness + (2.0f / kappa))` (line 209), `roughness` the
//! map's value, read by Filament's materials as perceptual roughness.
//!
//! Engine defaults and clamps: kappa = 10000 where r >= 1 in the tool (adds 2e-4 to p^2 of a flat footprint;
//! left out here so a flat footprint keeps its roughness); no clamp in the tool (we clamp
//! to 1, what the UNORM map stores); level 0 copied unchanged.
//!
//! Gets wrong: the comment cites Karis's alpha'^2 = alpha^2 + 2 / kappa, but the tool adds the term to
//! p^2, which widens a smooth material far more than a rough one would need. Like every single-lobe map it cannot show two facets or an
//! anisotropic footprint; `fit` is the floor such a map can reach.

use super::rule::{self, RuleMethod};
use super::{MethodEntry, MethodInfo, MethodSettings};
use crate::engine_rules::Rule;

pub static INFO: MethodInfo = rule::info(
    "filament",
    "Filament roughness-prefilter (engine rule)",
    include_str!("filament.rs"),
    concat!(include_str!("rule.wgsl"), include_str!("filament.wgsl")),
);

pub const ENTRY: MethodEntry = MethodEntry {
    info: &INFO,
    make: |_s: &MethodSettings| RuleMethod::new(&INFO, Rule::Filament),
};
