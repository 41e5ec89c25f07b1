//! How single-lobe engines widen roughness: the engines' rules and the fitted floor (fit). Uses: error, planes, pyramid, numerics, lobes, map.

pub mod engine_rules;
pub mod ggx_fit;
