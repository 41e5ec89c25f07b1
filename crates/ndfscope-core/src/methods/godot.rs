//! **Godot's roughness mipmaps** (`Image::generate_mipmap_roughness`).
//!
//! Stores and evaluates as every engine rule does (see `rule.rs`): a linear normal MIP and
//! a roughness MIP (GGX), the lobe at n_A = normalize(R_k n) widened by the rule of
//! r = min(1, |R_k n|).
//!
//! The rule: on perceptual roughness, p'^2 = p^2 + min(3 * 0.25 / kappa, 0.4^2), so
//! alpha' = min(1, alpha + min(0.75 / kappa, 0.16)).
//!
//! Source: godotengine/godot `core/io/image.cpp`, `Image::generate_mipmap_roughness`, lines
//! 2093-2101 (4.x tree, November 2025): `variance = 0.25f / kappa` (line 2097),
//! `threshold = 0.4` (line 2100), `roughness = Math::sqrt(roughness * roughness +
//! MIN(3.0f * variance, threshold * threshold))` (line 2101).
//!
//! Engine defaults and clamps: threshold 0.4; no final clamp in the source (the 8-bit channel saturates; we clamp
//! to 1); mips > 0 only. Godot's r rebuilds z from x, y without renormalising; we use
//! |R_k n| of the unit normals.
//!
//! Gets wrong: the cap 0.16 on p^2 (alpha + 0.16 at most) keeps rough footprints too sharp. Like every single-lobe map it cannot show two facets or an
//! anisotropic footprint; `fit` is the floor such a map can reach.

use super::rule::{self, RuleMethod};
use super::{MethodEntry, MethodInfo, MethodSettings};
use crate::rules::engine_rules::{self, Param, Rule, RuleInfo, Space};

/// The rule as its source computes it, with the engine's defaults.
pub static RULE: RuleInfo = RuleInfo {
    rule: Rule::Godot,
    source: "godotengine/godot core/io/image.cpp generate_mipmap_roughness, lines \
             2093-2101 (4.x, November 2025)",
    space: Space::Perceptual,
    formula: "p'^2 = p^2 + min(3 * 0.25 / kappa, 0.4^2)",
    defaults: &[Param {
        name: "threshold",
        value: engine_rules::GODOT_THRESHOLD,
        what: "cap on the added p^2 is threshold^2",
    }],
};

pub static INFO: MethodInfo = rule::info(
    "godot",
    "Godot generate_mipmap_roughness (engine rule)",
    include_str!("godot.rs"),
    concat!(include_str!("rule.wgsl"), include_str!("godot.wgsl")),
    &RULE,
);

pub const ENTRY: MethodEntry = MethodEntry {
    info: &INFO,
    make: |_s: &MethodSettings| RuleMethod::new(&INFO, Rule::Godot),
};
