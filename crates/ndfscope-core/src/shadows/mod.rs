//! Shadows: the surface shadowing itself under a directional light (MATH.md, "Shadows:
//! horizon maps and shadow maps"). The heights (from a height map, or integrated from
//! the normals), the horizon angles and the true visibility V_x(l), and its lit fraction
//! R_k[V_x] at every level: the truth the visibility methods are measured against; and
//! the visibility methods themselves ([`vis`]).

pub mod fft;
pub mod figures;
pub mod heights;
pub mod horizon;
pub mod inspect;
pub mod moments;
pub mod shadow_map;
pub mod vis;

pub use heights::{HeightSource, Heights};
pub use horizon::{
    DEFAULT_RADIUS, horizon_angle, horizon_angles, light_angles, lit_fraction_pyramid, visibility,
};
