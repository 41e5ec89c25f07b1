//! **Tokuyoshi & Kaplanyan 2019, improved geometric specular antialiasing**
//! (`gsaa-tokuyoshi19`).
//!
//! alpha'^2 = sat(alpha^2 + min(2 sigma^2 S, KAPPA)), sigma^2 = 0.25 pixel^2, KAPPA =
//! 0.18 (a clamp, not a vMF kappa), S = |dN/dx|^2 + |dN/dy|^2: the paper's deferred,
//! isotropic form (the one HDRP's GeometricNormalVariance cites, "at most 0.5^2 = 0.25").
//! Then alpha' >= 0.002.
//!
//! Source: Y. Tokuyoshi and A. S. Kaplanyan, "Improved Geometric Specular Antialiasing",
//! I3D 2019 (the deferred isotropic approximation, sigma^2 = 0.25, kappa = 0.18).
//!
//! Engine default: a paper, no engine's default; it pairs with fit, so that its figure is
//! the rule's alone.
//!
//! Gets wrong: the isotropic form adds both screen axes, widening the lobe across the
//! direction the normal does not turn; the added alpha^2 is the variance of the normal's
//! slope under a Gaussian pixel kernel, a first-order estimate that the GGX tail and the
//! cap 0.18 (binding from S > 0.36) leave approximate; sigma^2 = 0.25 is a Gaussian
//! kernel of 0.5 pixel standard deviation, against a box pixel's variance 1/12 per axis,
//! so under a box-filtered reference it adds more than the spread of a normal turning
//! linearly over the pixel (the floor of the family says how much that costs). It sees
//! the interpolated normal only.

use super::{GsaaInput, GsaaRule, on_alpha2};
use crate::rules::engine_rules::Param;

/// The pixel kernel's variance, in pixel^2.
pub const SIGMA2: f32 = 0.25;

/// The clamp on the added alpha^2.
pub const KAPPA: f32 = 0.18;

fn apply(input: &GsaaInput) -> f32 {
    on_alpha2(input, 2.0 * f64::from(SIGMA2), f64::from(KAPPA))
}

pub static RULE: GsaaRule = GsaaRule {
    id: "gsaa-tokuyoshi19",
    name: "Tokuyoshi & Kaplanyan 2019 (I3D, deferred isotropic)",
    source: "Tokuyoshi & Kaplanyan, Improved Geometric Specular Antialiasing, I3D 2019 \
             (deferred isotropic approximation)",
    formula: "alpha'^2 = sat(alpha^2 + min(2 sigma^2 S, KAPPA)), S = |dN/dx|^2 + |dN/dy|^2",
    defaults: &[
        Param {
            name: "sigma2",
            value: SIGMA2,
            what: "pixel kernel variance (pixel^2)",
        },
        Param {
            name: "kappa",
            value: KAPPA,
            what: "clamp on the added alpha^2 (not a vMF kappa)",
        },
    ],
    pairs_with: None,
    apply,
    wgsl: include_str!("tokuyoshi19.wgsl"),
};
