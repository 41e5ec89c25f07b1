//! How single-lobe engines widen roughness: the engines' rules, the fitted floor (fit) and the geometric specular antialiasing rules (gsaa). Uses: error, planes, pyramid, numerics, lobes, map.

pub mod engine_rules;
pub mod ggx_fit;
pub mod gsaa;
