//! One normal's shading: the BRDFs, GGX, spherical harmonics, quadrature, the shading settings and the weighted lobes methods evaluate. Uses: error, parse, numerics.

pub mod brdf;
pub mod ggx;
pub mod quadrature;
pub mod sh;
pub mod shading;
pub mod weighted;

pub use shading::{DEFAULT_ROUGHNESS, Lobe, Shading};
pub use weighted::{GgxLobe, PhongLobe};
