//! Measuring methods against the truth: metrics, the supersampled reference and its noise, the footprint/NDF split, the cost curve, lobe errors, colour correlation, one texel inspected, the shadow figures and shimmer (temporal), parallax and masking (the truth with relief and every parallax method: parallax*), and what long work will cost (budget). Uses: every folder above it (error .. render).

pub mod budget;
pub mod correlation;
pub mod cost_curve;
pub mod curved;
pub mod inspect;
pub mod lobe_error;
pub mod metrics;
pub mod noisy;
pub mod parallax;
#[cfg(test)]
mod parallax_fixtures;
pub mod parallax_masks;
pub mod parallax_methods;
pub mod parallax_perspective;
pub mod parallax_shadows;
pub mod reference;
pub mod shadow_figures;
pub mod shadow_inspect;
pub mod split;
pub mod temporal;
