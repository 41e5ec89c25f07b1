//! The lobes a method evaluates: one Blinn-Phong or GGX lobe with its weight.

use glam::Vec3;

/// One Blinn-Phong lobe of weight `w`: w (a + 1)/(2 pi) max(0, axis . h)^a, a = `exponent`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhongLobe {
    pub axis: Vec3,
    pub exponent: f32,
    pub w: f32,
}

/// One GGX lobe of weight `w`: w k_alpha(axis . h).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GgxLobe {
    pub axis: Vec3,
    pub alpha: f32,
    pub w: f32,
}
