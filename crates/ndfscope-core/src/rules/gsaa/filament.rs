//! **Filament's specular antialiasing** (`gsaa-filament`).
//!
//! alpha'^2 = sat(alpha^2 + min(2 * 0.15 S, 0.2^2)), S = |dN/dx|^2 + |dN/dy|^2 of the
//! world geometric normal: Filament's `normalFiltering`, with the material's variance
//! 0.15 and threshold 0.2 (its uniform holds threshold^2 = 0.04). Then alpha' >= 0.002.
//!
//! Source: google/filament `shaders/src/surface_shading_lit.fs` (`normalFiltering`:
//! `variance = _specularAntiAliasingVariance * (dot(du, du) + dot(dv, dv))`,
//! `kernelRoughness = min(2.0 * variance, _specularAntiAliasingThreshold)`,
//! `saturate(roughness * roughness + kernelRoughness)` on alpha), the defaults in
//! `libs/filamat/include/filamat/MaterialBuilder.h` (variance 0.15, threshold 0.2) and
//! `MaterialInstance.cpp` (threshold squared into the uniform).
//!
//! Engine default: off; a material asks for it (`specularAntiAliasing: true`). It pairs
//! with Filament's own texture rule, whose roughness MIP it widens.
//!
//! Gets wrong: the NDF of a GGX lobe turned over a pixel is not a wider GGX, and the
//! Gaussian-kernel variance 0.15 is a tuning, not the pixel's; S adds the two screen axes,
//! so a footprint stretched along one axis widens the lobe in every direction; the cap
//! 0.04 on alpha^2 binds from S > 0.133 (0.26 rad per pixel along both axes), past
//! which a silhouette's highlight stays too sharp. It sees the interpolated normal only,
//! so a normal map is filtered by the texture rule alone, in turn (two clamps). A GPU's
//! ddx is a one-pixel difference, coarse per 2 x 2 quad, and Filament scales it by
//! `derivativesScale` (1 unless the resolution is scaled); here S is analytic.

use super::{GsaaInput, GsaaRule, on_alpha2};
use crate::rules::engine_rules::Param;
use crate::rules::engine_rules::Rule;

/// MaterialBuilder's default `specularAntiAliasingVariance`.
pub const VARIANCE: f32 = 0.15;

/// MaterialBuilder's default `specularAntiAliasingThreshold` (the cap on the added
/// alpha^2 is its square).
pub const THRESHOLD: f32 = 0.2;

fn apply(input: &GsaaInput) -> f32 {
    let t = f64::from(THRESHOLD);
    on_alpha2(input, 2.0 * f64::from(VARIANCE), t * t)
}

pub static RULE: GsaaRule = GsaaRule {
    id: "gsaa-filament",
    name: "Filament specular antialiasing (normalFiltering)",
    source: "google/filament shaders/src/surface_shading_lit.fs (normalFiltering); \
             libs/filamat/include/filamat/MaterialBuilder.h (variance 0.15, threshold 0.2); \
             MaterialInstance.cpp (threshold^2 in the uniform)",
    formula: "alpha'^2 = sat(alpha^2 + min(2 variance S, threshold^2)), S = |dN/dx|^2 + |dN/dy|^2",
    defaults: &[
        Param {
            name: "variance",
            value: VARIANCE,
            what: "screen-space variance: the added alpha^2 is 2 variance S",
        },
        Param {
            name: "threshold",
            value: THRESHOLD,
            what: "cap on the added alpha^2 is threshold^2 = 0.04",
        },
    ],
    pairs_with: Some(Rule::Filament),
    apply,
    wgsl: include_str!("filament.wgsl"),
};
