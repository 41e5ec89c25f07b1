//! **Tokuyoshi & Kaplanyan 2021, the authors' isotropic NDF filtering**
//! (`gsaa-tokuyoshi21`).
//!
//! alpha'^2 = sat(alpha^2 + min(SIGMA2 S, KAPPA)), SIGMA2 = 1 / (2 pi) (0.15915494, the
//! pixel kernel's variance), KAPPA = 0.18, S = |dN/dx|^2 + |dN/dy|^2; no factor 2 (Eq. 14
//! of the paper). Then alpha' >= 0.002.
//!
//! Source: Y. Tokuyoshi and A. S. Kaplanyan, "Stable Geometric Specular Antialiasing with
//! Projected-Space NDF Filtering", JCGT 10(2), 2021, Listing 5; yusuketokuyoshi/VSGL
//! `VSGL/Shaders/NDFFiltering.hlsli` (`IsotropicNDFFiltering`,
//! `kernelRoughness2 = SIGMA2 * (dot(dndu, dndu) + dot(dndv, dndv))`). Some ports write
//! `2.0 * SIGMA2`; the authors' file does not.
//!
//! Engine default: a paper, no engine's default; it pairs with fit, so that its figure is
//! the rule's alone.
//!
//! Gets wrong: the listing adds the kernel to alpha^2 directly, with no mapping to the
//! projected space (compare gsaa-hdrp-projected), so a large alpha is widened as a small
//! one is; isotropic (both screen axes summed); the cap 0.18 binds from
//! S > 1.13. It sees the interpolated normal only.

use super::{GsaaInput, GsaaRule, on_alpha2};
use crate::rules::engine_rules::Param;

/// The pixel kernel's variance 1 / (2 pi), as the listing writes it.
pub const SIGMA2: f32 = 0.15915494;

/// The clamp on the added alpha^2.
pub const KAPPA: f32 = 0.18;

fn apply(input: &GsaaInput) -> f32 {
    on_alpha2(input, f64::from(SIGMA2), f64::from(KAPPA))
}

pub static RULE: GsaaRule = GsaaRule {
    id: "gsaa-tokuyoshi21",
    name: "Tokuyoshi & Kaplanyan 2021 (JCGT, IsotropicNDFFiltering)",
    source: "Tokuyoshi & Kaplanyan, Stable Geometric Specular Antialiasing with \
             Projected-Space NDF Filtering, JCGT 10(2) 2021, Listing 5; yusuketokuyoshi/VSGL \
             VSGL/Shaders/NDFFiltering.hlsli (IsotropicNDFFiltering)",
    formula: "alpha'^2 = sat(alpha^2 + min(SIGMA2 S, KAPPA)), SIGMA2 = 1/(2 pi), \
              S = |dN/dx|^2 + |dN/dy|^2",
    defaults: &[
        Param {
            name: "sigma2",
            value: SIGMA2,
            what: "pixel kernel variance 1/(2 pi) (pixel^2)",
        },
        Param {
            name: "kappa",
            value: KAPPA,
            what: "clamp on the added alpha^2 (not a vMF kappa)",
        },
    ],
    pairs_with: None,
    apply,
    wgsl: include_str!("tokuyoshi21.wgsl"),
};
