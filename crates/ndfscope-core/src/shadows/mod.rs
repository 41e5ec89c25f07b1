//! Heights, horizons, shadow maps, moments and the visibility methods with VIS_METHODS. Uses: error, planes, pyramid, numerics, lobes, map.
//!
//! Shadows: the surface shadowing itself under a directional light (MATH.md, "Shadows:
//! horizon maps and shadow maps"). The heights (from a height map, or integrated from
//! the normals), the horizon angles and the true visibility V_x(l), and its lit fraction
//! R_k[V_x] at every level: the truth the visibility methods are measured against; and
//! the visibility methods themselves ([`vis`]).

pub mod fft;
pub mod heights;
pub mod horizon;
pub mod moments;
pub mod shadow_map;
pub mod vis;

pub use heights::{HeightSource, Heights};
pub use horizon::{
    DEFAULT_RADIUS, horizon_angle, horizon_angles, light_angles, lit_fraction_pyramid, visibility,
};

/// A bumpy periodic field for the tests, 64x64, heights up to about 6 texels.
#[cfg(test)]
pub(crate) fn test_field() -> Heights {
    let (w, h) = (64usize, 64usize);
    let tau = std::f32::consts::TAU;
    let raw: Vec<f32> = (0..w * h)
        .map(|i| {
            let (x, r) = ((i % w) as f32, (i / w) as f32);
            ((tau * 3.0 * x / w as f32).sin() * (tau * 2.0 * r / h as f32).cos()).max(0.0)
                + 0.3 * (tau * (5.0 * x / w as f32 + 4.0 * r / h as f32)).sin()
        })
        .collect();
    Heights::from_height_map(w, h, &raw, 6.0, false)
}
