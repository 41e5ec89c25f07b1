//! Parallax and masking towards the viewer: the height field a ray from the eye sees,
//! its visible point (marched and exact), the march's texel changes, the texel-aligned
//! truth with parallax and masking (A, the seen area, GT*), its split (GT^shift,
//! GT^vis) and the perspective reference marched from the eye (P*). Uses: planes,
//! pyramid, shadows.
//!
//! MATH.md, "Parallax and masking towards the viewer", "The surface and the truth": the
//! heights H of "Shadows" (a height map's s h, or integrated from the normals:
//! [`Heights`]) minus their mean over the tile, so that the base plane z = 0, the one
//! every method shades today, is the surface's mean plane; tiled, bilinear and wrapping
//! ([`HeightField`]). A ray with direction -v is labelled by y, where its line meets
//! z = 0 ([`Ray`]); its visible point, the first crossing from the eye, is found by
//! [`march()`] (samples Delta = 1/2 texel of travel apart, then bisection)
//! and exactly by [`exact`] (the cells its ground track crosses, the
//! first root of each cell's quadratic), the reference the march is tested against.
//! From them, "Texel-aligned view, distant viewer" and "Seen area of texel": A(x, x'),
//! the seen area and GT*_k = `R_k[q]` ([`truth`]); "The split (texel-aligned, from
//! A)": GT^shift_k, GT^vis_k and their figures ([`split`](mod@split)); "Perspective":
//! P* beside P, and P* - P per sample ([`perspective`]).
//!
//! Coordinates: a point of the tile is written in level-0 texels on the image, (column,
//! row), texel (c, r) the square [c, c + 1) x [r, r + 1) with its height at its centre
//! (c + 1/2, r + 1/2) (the uv of the renderers times the map's size); rows grow down the
//! image while the tangent frame's y grows up, so a tangent direction (d.x, d.y) is
//! (d.x, -d.y) on the image. Heights are in the same texel units.

pub mod march;
// Gaussian-slope masking towards the viewer: G, Lambda, Z_v, F_v, lean+mask's rho_v.
pub mod masking;
// The parallax methods' list: where each reads and how it masks.
pub mod methods;
// Where a method reads its NDF under parallax: offset, offset-limited, pom.
pub mod offset;
pub mod perspective;
pub mod split;
pub mod truth;

#[cfg(test)]
mod perspective_tests;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod truth_tests;

use glam::{DVec2, DVec3, Vec3};

use crate::shadows::Heights;

pub use march::{
    DEFAULT_BISECTIONS, DEFAULT_DELTA, FINE_DELTA, Hit, MarchSettings, exact, march, min_clearance,
    ray_origins, texel_change_fraction,
};
pub use perspective::{EyeHalves, EyeSample, PixelSamples, TexelUnits, eye_halves};
pub use split::{Split, SplitFigures, split};
pub use truth::{CHECK_RAYS_PER_SIDE, DEFAULT_RAYS_PER_SIDE, Landing, truth_level};

/// A tiled height field as the parallax reads it: heights in level-0 texel units with
/// their mean over the tile removed (the base plane z = 0 is the mean plane), bilinear
/// between texel centres and wrapping at the borders.
#[derive(Clone, Debug)]
pub struct HeightField {
    pub width: usize,
    pub height: usize,
    /// H minus its mean, row-major, row 0 at the top: texel (c, r)'s height at its
    /// centre (c + 1/2, r + 1/2).
    pub h: Vec<f32>,
    /// The mean that was removed, in texel units (the base plane's height over the
    /// heights as given).
    pub mean: f64,
    /// H_lo, H_hi: the tile's lowest and highest heights (after the mean is removed).
    pub lo: f32,
    pub hi: f32,
    /// Dx, Dy: the largest |H| difference of two neighbouring texels along x (the row)
    /// and along y (the column), wrapping. The bilinear H's slope along x is a blend of
    /// its cell's two differences along x, so |dH/dx| <= Dx, |dH/dy| <= Dy, and the
    /// slope along any horizontal direction is at most sqrt(Dx^2 + Dy^2).
    pub dx: f32,
    pub dy: f32,
}

impl HeightField {
    /// The field of `width` x `height` heights `h` (texel units, row-major, row 0 at the
    /// top), their mean removed.
    ///
    /// Panics if `h.len() != width * height`, if the field is empty or if a height is
    /// not finite (a caller's mistake: the loaders repair non-finite heights, see
    /// [`scaled_heights`](crate::map::scaled_heights)).
    pub fn new(width: usize, height: usize, h: &[f32]) -> HeightField {
        assert_eq!(h.len(), width * height, "height field size");
        assert!(!h.is_empty(), "an empty height field");
        assert!(
            h.iter().all(|v| v.is_finite()),
            "non-finite heights in a height field"
        );
        // A plain sum in f64: exact for a constant field (so that it becomes 0 exactly).
        let mean = h.iter().map(|&v| v as f64).sum::<f64>() / h.len() as f64;
        let h: Vec<f32> = h.iter().map(|&v| (v as f64 - mean) as f32).collect();
        HeightField::with_mean(width, height, h, mean)
    }

    /// The field of heights `h` as given (row-major; already centred, or not), `mean`
    /// recorded as the mean removed: their extremes and the largest neighbouring
    /// differences along x and y (wrapping) computed.
    pub(crate) fn with_mean(width: usize, height: usize, h: Vec<f32>, mean: f64) -> HeightField {
        let lo = h.iter().copied().fold(f32::INFINITY, f32::min);
        let hi = h.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        let (mut dx, mut dy) = (0.0f32, 0.0f32);
        for r in 0..height {
            for c in 0..width {
                let v = h[r * width + c];
                dx = dx.max((h[r * width + (c + 1) % width] - v).abs());
                dy = dy.max((h[((r + 1) % height) * width + c] - v).abs());
            }
        }
        HeightField {
            width,
            height,
            h,
            mean,
            lo,
            hi,
            dx,
            dy,
        }
    }

    /// The field of the heights the shadows use (a height map's, or integrated from the
    /// normals: [`Heights::of_map`]).
    pub fn from_heights(heights: &Heights) -> HeightField {
        HeightField::new(heights.width, heights.height, &heights.h)
    }

    /// This field with every height times `s` (a relief strength: s = 0 is the base
    /// plane, where every ray lands at its own y and every method's image is today's);
    /// its mean is s times this one's.
    pub fn scaled(&self, s: f32) -> HeightField {
        let h: Vec<f32> = self.h.iter().map(|&v| v * s).collect();
        let mut f = HeightField::new(self.width, self.height, &h);
        f.mean += s as f64 * self.mean;
        f
    }

    /// H at texel (column `c`, row `r`), wrapping.
    #[inline]
    pub fn at(&self, c: i64, r: i64) -> f32 {
        let (w, h) = (self.width as i64, self.height as i64);
        self.h[(r.rem_euclid(h) * w + c.rem_euclid(w)) as usize]
    }

    /// The four heights of the bilinear cell whose corner (0, 0) is texel (c, r)'s
    /// centre: [H(c, r), H(c + 1, r), H(c, r + 1), H(c + 1, r + 1)].
    #[inline]
    pub fn cell(&self, c: i64, r: i64) -> [f64; 4] {
        [
            self.at(c, r) as f64,
            self.at(c + 1, r) as f64,
            self.at(c, r + 1) as f64,
            self.at(c + 1, r + 1) as f64,
        ]
    }

    /// H bilinear at image point `p` (column, row), wrapping.
    #[inline]
    pub fn sample(&self, p: DVec2) -> f64 {
        let q = p - DVec2::splat(0.5);
        let (c, r) = (q.x.floor(), q.y.floor());
        let (a, b) = (q.x - c, q.y - r);
        let [h00, h10, h01, h11] = self.cell(c as i64, r as i64);
        let top = h00 + (h10 - h00) * a;
        let bottom = h01 + (h11 - h01) * a;
        top + (bottom - top) * b
    }

    /// The level-0 texel (column, row) holding image point `p`, wrapping.
    #[inline]
    pub fn texel_of(&self, p: DVec2) -> (usize, usize) {
        (
            (p.x.floor() as i64).rem_euclid(self.width as i64) as usize,
            (p.y.floor() as i64).rem_euclid(self.height as i64) as usize,
        )
    }

    /// sqrt(Dx^2 + Dy^2): the bilinear H's largest slope along any horizontal direction.
    pub fn slope_bound(&self) -> f64 {
        (self.dx as f64).hypot(self.dy as f64)
    }

    /// MATH.md's bound on what a march with samples `delta` texels of travel apart can
    /// miss towards `v`: K delta / 2, K = tan e_v + sqrt(Dx^2 + Dy^2) the Lipschitz
    /// constant of g(z) = z - H(y + z u) in the travel. A crossing the march misses is a
    /// sliver entered and left between two samples, at most this deep under the surface
    /// (texel units); infinite for v.z = 1, where the march does not step.
    pub fn sliver_bound(&self, v: Vec3, delta: f64) -> f64 {
        let ray = Ray::new(DVec2::ZERO, v);
        (ray.tan_e + self.slope_bound()) * delta / 2.0
    }
}

/// A ray with direction -v (v towards the eye, v.z > 0) over a [`HeightField`],
/// labelled by y, the image point where its line meets z = 0: at height z it is over
/// y + z u.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// y: where the ray's line meets the base plane z = 0, on the image (column, row).
    pub y: DVec2,
    /// u = v.xy / v.z on the image: (v.x / v.z, -v.y / v.z), |u| = cot e_v.
    pub u: DVec2,
    /// tan e_v = v.z / |v.xy|, e_v = asin v.z the view's elevation: the height the ray
    /// falls per texel of horizontal travel (infinite for v.z = 1).
    pub tan_e: f64,
}

impl Ray {
    /// The ray through base-plane point `y` (image coordinates) towards `v` (tangent
    /// frame, x right, y up; normalised here).
    ///
    /// Panics unless v.z > 0 (the eye above the plane).
    pub fn new(y: DVec2, v: Vec3) -> Ray {
        let v = DVec3::new(v.x as f64, v.y as f64, v.z as f64).normalize();
        assert!(v.z > 0.0, "a view from below the plane: {v}");
        let horizontal = v.x.hypot(v.y);
        Ray {
            y,
            u: DVec2::new(v.x / v.z, -v.y / v.z),
            tan_e: if horizontal > 0.0 {
                v.z / horizontal
            } else {
                f64::INFINITY
            },
        }
    }

    /// The image point the ray is over at height z: y + z u.
    #[inline]
    pub fn at(&self, z: f64) -> DVec2 {
        self.y + z * self.u
    }

    /// g(z) = z - H(y + z u): the ray's height over the surface at height z (<= 0 under
    /// it).
    #[inline]
    pub fn clearance(&self, field: &HeightField, z: f64) -> f64 {
        z - field.sample(self.at(z))
    }

    /// Looking straight down (u = 0): the march does not step, z* = H(y).
    #[inline]
    pub fn is_vertical(&self) -> bool {
        !self.tan_e.is_finite()
    }
}
