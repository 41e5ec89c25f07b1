//! Where a method reads its NDF under parallax: the texture point uv' (level-0 texels,
//! on the image as parallax/mod.rs has it) of MATH.md's "Parallax and masking towards
//! the viewer", "The methods", from the mean heights H_k = R_k H read bilinearly at level
//! k ([`LevelHeights`]).
//!
//! With y the base point (texel-aligned: T's centre) and u = v.xy / v.z on the image
//! ([`Ray::u`]: (v.x / v.z, -v.y / v.z), rows growing down):
//! - `none`: uv' = y (today's methods).
//! - [`offset()`] (Kaneko et al. 2001): uv' = y + H_k(y) u, exact for a flat surface at
//!   height H_k(y).
//! - [`offset_limited`] (Welsh 2004): uv' = y + H_k(y) v.xy (on the image), the division
//!   by v.z dropped so the shift never exceeds the height: steady at grazing angles,
//!   under-shifting by v.z.
//! - [`pom`] (Tatarchuk 2006): J = round(n_max + (n_min - n_max) v.z) steps (defaults
//!   n_min 8, n_max 32: [`ParallaxSettings`]), z_j = H_hi - j (H_hi - H_lo) / J,
//!   p_j = y + z_j u, g_j = z_j - H_k(p_j), j = 0..J (g_0 >= 0 >= g_J); at the first
//!   j >= 1 with g_j <= 0 her refinement, the crossing of the ray's and the sampled
//!   profile's segments: uv' = p_(j-1) + g_(j-1) / (g_(j-1) - g_j) (p_j - p_(j-1)).
//!   Choices: H_lo, H_hi are the extremes of the heights read (H_k's own, H's at level
//!   0: every value read lies between them, so g_0 >= 0 >= g_J still holds, with finer
//!   steps than the tile's level-0 range would give); where g_(j-1) = g_j = 0 (only
//!   possible at j = 1, the ray touching the top, e.g. a flat field) uv' = p_(j-1).
//!   Bound, derived here: uv' = y + z' u with z' in the bracket [z_j, z_(j-1)], so where
//!   the exact crossing z* lies in that bracket (g has no root above it that the samples
//!   missed, e.g. a monotone crossing), |uv' - x*| = |z' - z*| |u| <= |u| (H_hi - H_lo)
//!   / J ([`PomHit::bound`]).
//!
//! The family's list, with the masking methods, is parallax/methods.rs's
//! [`PARALLAX_METHODS`](super::methods::PARALLAX_METHODS).
//!
//! Sources (MATH.md's, of the section): T. Kaneko et al., ICAT 2001 (uv + h v.xy / v.z
//! as secondary sources give it); T. Welsh, Infiscape 2004; N. Tatarchuk, I3D 2006 (the
//! step count lerp(n_max, n_min, v.z), the march from the top and the segment crossing,
//! read in a public port of the D3D9 SDK sample; 8 and 32 are MATH.md's choice).

use glam::{DVec2, DVec3, Vec3};

use super::{HeightField, Ray};
use crate::pyramid;

// The tests sit beside this file (parallax/offset_tests.rs).
#[cfg(test)]
#[path = "offset_tests.rs"]
mod tests;

/// pom's default n_min: the steps looking straight down.
pub const DEFAULT_POM_MIN_STEPS: u32 = 8;
/// pom's default n_max: the steps at grazing angles.
pub const DEFAULT_POM_MAX_STEPS: u32 = 32;

/// What the parallax methods read besides the heights and the ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParallaxSettings {
    /// pom's n_min (v.z = 1) and n_max (v.z -> 0); J is their blend by v.z, at least 1.
    pub pom_min_steps: u32,
    pub pom_max_steps: u32,
}

impl Default for ParallaxSettings {
    fn default() -> Self {
        ParallaxSettings {
            pom_min_steps: DEFAULT_POM_MIN_STEPS,
            pom_max_steps: DEFAULT_POM_MAX_STEPS,
        }
    }
}

/// H_k = R_k H, the level-k mean heights (in level-0 texel units), read bilinearly and
/// wrapping at level k: level-k texel i covers [i s, (i + 1) s) of level 0 along an
/// axis, s = W / W_k (the pyramid's composite footprint), its height at its centre.
#[derive(Clone, Debug)]
pub struct LevelHeights {
    pub level: usize,
    /// The W_k x H_k heights as a [`HeightField`] in level-k texels, the heights as R_k
    /// gives them (no mean removed again: R_k keeps level 0's mean, 0, up to rounding);
    /// its `lo`, `hi` are H_k's extremes, its `dx`, `dy` per level-k texel.
    pub field: HeightField,
    /// (W_k / W, H_k / H): level-k texels per level-0 texel.
    pub scale: DVec2,
}

impl LevelHeights {
    /// Level `k` of `field`'s heights: level 0 is `field` itself; above it R_k by
    /// [`pyramid::level_of`], the steps every method and the truth reduce by
    /// (area-weighted boxes, the plain 2x2 box where a side halves exactly).
    pub fn new(field: &HeightField, k: usize) -> LevelHeights {
        if k == 0 {
            return LevelHeights {
                level: 0,
                field: field.clone(),
                scale: DVec2::ONE,
            };
        }
        let (w, h) = (field.width, field.height);
        let level = pyramid::level_of((w, h), k, 1, |x, y, out| out[0] = field.h[y * w + x]);
        LevelHeights {
            level: k,
            field: as_given(level.width, level.height, level.data),
            scale: DVec2::new(
                level.width as f64 / w as f64,
                level.height as f64 / h as f64,
            ),
        }
    }

    /// H_k at level-0 image point `p` (column, row): bilinear between level-k texel
    /// centres, wrapping.
    #[inline]
    pub fn sample(&self, p: DVec2) -> f64 {
        self.field.sample(p * self.scale)
    }

    /// H_lo, H_hi of the heights read: H_k's extremes.
    pub fn range(&self) -> (f64, f64) {
        (self.field.lo as f64, self.field.hi as f64)
    }
}

/// The heights `h` (row-major) as a [`HeightField`] without removing their mean.
fn as_given(width: usize, height: usize, h: Vec<f32>) -> HeightField {
    HeightField::with_mean(width, height, h, 0.0)
}

/// v normalised in f64 (as [`Ray::new`] does).
fn unit(v: Vec3) -> DVec3 {
    DVec3::new(v.x as f64, v.y as f64, v.z as f64).normalize()
}

/// `none`: uv' = y, the base point every method reads today.
pub fn none(_: &LevelHeights, y: DVec2, _: Vec3, _: &ParallaxSettings) -> DVec2 {
    y
}

/// offset (Kaneko et al. 2001): uv' = y + H_k(y) u, u = v.xy / v.z on the image.
///
/// Panics unless v.z > 0.
pub fn offset(heights: &LevelHeights, y: DVec2, v: Vec3, _: &ParallaxSettings) -> DVec2 {
    let ray = Ray::new(y, v);
    y + heights.sample(y) * ray.u
}

/// offset-limited (Welsh 2004): uv' = y + H_k(y) v.xy, v.xy on the image (v.x, -v.y),
/// v unit: offset's shift times v.z.
///
/// Panics unless v.z > 0.
pub fn offset_limited(heights: &LevelHeights, y: DVec2, v: Vec3, _: &ParallaxSettings) -> DVec2 {
    let v = unit(v);
    assert!(v.z > 0.0, "a view from below the plane: {v}");
    y + heights.sample(y) * DVec2::new(v.x, -v.y)
}

/// pom's J = round(n_max + (n_min - n_max) v.z), at least 1, for unit `v`.
pub fn pom_steps(v: Vec3, settings: &ParallaxSettings) -> usize {
    let vz = unit(v).z;
    let (lo, hi) = (settings.pom_min_steps as f64, settings.pom_max_steps as f64);
    ((hi + (lo - hi) * vz).round() as usize).max(1)
}

/// What [`pom_hit`] found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PomHit {
    /// uv' = y + z u.
    pub uv: DVec2,
    /// z', the crossing's height: z_(j-1) - g_(j-1) / (g_(j-1) - g_j) (z_(j-1) - z_j).
    pub z: f64,
    /// The bracket [z_j, z_(j-1)] holding z' (its ends, lower first).
    pub bracket: (f64, f64),
    /// j, the step that ended the march (1..=J).
    pub step: usize,
    /// J, the steps the view gives ([`pom_steps`]).
    pub steps: usize,
    /// |u| (H_hi - H_lo) / J: the bound on |uv' - x*| where x*'s height lies in the
    /// bracket.
    pub bound: f64,
}

/// pom (Tatarchuk 2006), with its bracket and bound (module header).
///
/// Panics unless v.z > 0.
pub fn pom_hit(heights: &LevelHeights, y: DVec2, v: Vec3, settings: &ParallaxSettings) -> PomHit {
    let ray = Ray::new(y, v);
    let (lo, hi) = heights.range();
    let steps = pom_steps(v, settings);
    let dz = (hi - lo) / steps as f64;
    let (mut z_prev, mut g_prev) = (hi, hi - heights.sample(ray.at(hi)));
    for j in 1..=steps {
        // The last height is H_lo exactly, where g <= 0 whatever the rounding.
        let z = if j == steps { lo } else { hi - j as f64 * dz };
        let g = z - heights.sample(ray.at(z));
        if g <= 0.0 || j == steps {
            let f = if g_prev > g {
                (g_prev / (g_prev - g)).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let zc = z_prev - f * (z_prev - z);
            return PomHit {
                uv: ray.at(zc),
                z: zc,
                bracket: (z, z_prev),
                step: j,
                steps,
                bound: ray.u.length() * dz,
            };
        }
        (z_prev, g_prev) = (z, g);
    }
    unreachable!("pom ends at its last step")
}

/// pom (Tatarchuk 2006): [`pom_hit`]'s uv'.
///
/// Panics unless v.z > 0.
pub fn pom(heights: &LevelHeights, y: DVec2, v: Vec3, settings: &ParallaxSettings) -> DVec2 {
    pom_hit(heights, y, v, settings).uv
}
