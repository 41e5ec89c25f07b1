//! The perspective pixel reference with parallax and masking, as MATH.md's "Parallax and
//! masking towards the viewer", "Perspective" defines it: P*_p is the pixel reference P_p
//! with each sample's ray marched from the eye ([`march()`]) instead of stopped at z = 0:
//! the same samples, pixel filter, halves and horizon rule, each sample shading the
//! level-0 texel holding its visible point x* instead of the one under y. P* - P is
//! estimated per sample (shade at x* minus shade at y, the same positions), so that its
//! halves give its own variance, much smaller than either's where few samples move.
//!
//! The camera, its samples and the shading live below the parallax in lib.rs's order,
//! so [`eye_halves`] takes them as a [`PixelSamples`] (the measures implement it with
//! the pixel reference's own sampling, and combine the halves into their noisy images);
//! it sums the samples exactly as that reference does, so that its P halves are the
//! pixel reference's bit for bit, and at strength 0 (x* = y) so are P*'s.
//!
//! Units ([`TexelUnits`]): the camera's world has the tile L world units on a side, the
//! map W x H texels on it (a world point (X, Y) is texel point (X W / L, -Y H / L), the
//! camera's hit), and the heights are in level-0 texel units. With square texels (W =
//! H) world coordinates times W / L are texel coordinates, z too, and a direction keeps
//! its angles. With non-square texels (W != H) the choice here: x scales by W / L, y by
//! H / L (so that the ray's ground track is the camera's), and z by sqrt(W H) / L, the
//! side of the square of a texel's area (a height in texel units has no one length
//! when the texel is not square; the geometric mean treats the two sides alike).
//! Horizon pixels (an unbounded kernel: left out of every figure) are not marched: P*
//! is P there, and P* - P is 0.

use glam::{DVec2, DVec3, Vec2, Vec3};
use rayon::prelude::*;

use super::{HeightField, MarchSettings, Ray, march};
use crate::planes::Planes;

/// Level-0 texels per world unit along x, y and z for a map of W x H texels on a tile of
/// L world units (see the module's doc for non-square texels).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TexelUnits {
    /// The map's W x H texels.
    pub size: (usize, usize),
    /// W / L.
    pub x: f64,
    /// H / L.
    pub y: f64,
    /// sqrt(W H) / L (W / L for square texels).
    pub z: f64,
}

impl TexelUnits {
    /// The units of a `map_w` x `map_h` map on a tile of `tile` world units.
    ///
    /// Panics unless the sizes are positive and the tile positive and finite.
    pub fn new(map_w: usize, map_h: usize, tile: f32) -> TexelUnits {
        assert!(
            map_w > 0 && map_h > 0 && tile > 0.0 && tile.is_finite(),
            "a {map_w}x{map_h} map on a tile of {tile}"
        );
        let l = tile as f64;
        TexelUnits {
            size: (map_w, map_h),
            x: map_w as f64 / l,
            y: map_h as f64 / l,
            z: (map_w as f64 * map_h as f64).sqrt() / l,
        }
    }

    /// Whether the texels are square (W = H): then a direction is the same in texel
    /// units as in the world.
    pub fn is_square(&self) -> bool {
        self.x == self.y
    }

    /// The world direction `to_eye` (tangent frame: x right, y up, z out of the plane)
    /// in texel units, normalised: (x W / L, y H / L, z sqrt(W H) / L).
    pub fn view(&self, to_eye: Vec3) -> Vec3 {
        let d = to_eye.as_dvec3() * DVec3::new(self.x, self.y, self.z);
        d.normalize().as_vec3()
    }

    /// The ray of a camera sample: through base-plane point `texel` (level-0 texel
    /// coordinates, continuous: the camera's hit at z = 0) towards the eye, `to_eye`
    /// its world direction.
    pub fn ray(&self, texel: Vec2, to_eye: Vec3) -> Ray {
        Ray::new(texel.as_dvec2(), self.view(to_eye))
    }
}

/// One sample of a pixel: where its ray meets the base plane z = 0 and its direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EyeSample {
    /// Level-0 texel coordinates (column, row), continuous and not wrapped.
    pub texel: Vec2,
    /// Unit direction towards the eye, world (tangent frame).
    pub to_eye: Vec3,
}

/// A perspective view's samples and shading, as the pixel reference takes them.
pub trait PixelSamples: Sync {
    /// Whether pixel (px, py)'s kernel is bounded; if not it is a horizon pixel.
    fn bounded(&self, px: usize, py: usize) -> bool;
    /// The `n` samples of half `part` (0 or 1) of pixel (px, py) into `out` (cleared
    /// first), in the order they are summed: None where a sample's ray misses the plane
    /// (it counts 0, and the pixel is a horizon pixel).
    fn samples(&self, px: usize, py: usize, part: u64, n: usize, out: &mut Vec<Option<EyeSample>>);
    /// The shading of level-0 texel (x, y) seen from `to_eye` (world).
    fn shade(&self, x: usize, y: usize, to_eye: Vec3) -> Vec3;
}

/// The two halves of P, of P* and of the per-sample P* - P, with the horizon.
#[derive(Clone, Debug)]
pub struct EyeHalves {
    /// P's halves: each sample shades the texel under y (the pixel reference's halves).
    pub plain: [Planes; 2],
    /// P*'s halves: each sample shades the texel holding x*.
    pub star: [Planes; 2],
    /// The halves of the per-sample difference (shade at x* minus shade at y) / N.
    pub difference: [Planes; 2],
    /// True where the pixel is left out of the figures (the pixel reference's rule).
    pub horizon: Vec<bool>,
    /// Samples per pixel, both halves.
    pub spp: usize,
    /// Samples marched, those whose landing texel is not the one under y, and the
    /// march's samples of g over them (its cost).
    pub marched: usize,
    pub moved: usize,
    pub steps: usize,
}

/// One pixel's three halves' values and counts.
struct PixelOut {
    values: [[Vec3; 2]; 3],
    missed: bool,
    marched: usize,
    moved: usize,
    steps: usize,
}

/// P and P* of an image of `width` x `height` pixels with `spp` samples per pixel
/// (rounded up to an even number, at least 2, in two halves) from `pixels`, each sample's
/// ray marched over `field` (the map's size) with `settings` in `units`. Each half sums
/// its samples in order from 0 and divides by its N / 2 (missed samples count 0), as
/// the pixel reference does. Parallel by image rows.
///
/// Panics if `field` is not of the size `units` was made for.
pub fn eye_halves(
    (width, height): (usize, usize),
    spp: usize,
    field: &HeightField,
    units: &TexelUnits,
    settings: &MarchSettings,
    pixels: &impl PixelSamples,
) -> EyeHalves {
    assert_eq!(
        (field.width, field.height),
        units.size,
        "the height field's size against the map's"
    );
    let half = spp.div_ceil(2).max(1);
    let rows: Vec<Vec<PixelOut>> = (0..height)
        .into_par_iter()
        .map(|py| {
            let mut buf = Vec::with_capacity(half);
            (0..width)
                .map(|px| pixel(px, py, half, field, units, settings, pixels, &mut buf))
                .collect()
        })
        .collect();
    let new = || Planes::new(width, height, 3);
    let mut out = EyeHalves {
        plain: [new(), new()],
        star: [new(), new()],
        difference: [new(), new()],
        horizon: vec![false; width * height],
        spp: 2 * half,
        marched: 0,
        moved: 0,
        steps: 0,
    };
    for (py, row) in rows.into_iter().enumerate() {
        for (px, p) in row.into_iter().enumerate() {
            let i = py * width + px;
            let planes = [&mut out.plain, &mut out.star, &mut out.difference];
            for (pair, values) in planes.into_iter().zip(p.values) {
                for (plane, v) in pair.iter_mut().zip(values) {
                    plane.data[i * 3..i * 3 + 3].copy_from_slice(&v.to_array());
                }
            }
            out.horizon[i] = p.missed;
            out.marched += p.marched;
            out.moved += p.moved;
            out.steps += p.steps;
        }
    }
    out
}

/// Pixel (px, py)'s halves of P, P* and P* - P.
#[allow(clippy::too_many_arguments)]
fn pixel(
    px: usize,
    py: usize,
    half: usize,
    field: &HeightField,
    units: &TexelUnits,
    settings: &MarchSettings,
    pixels: &impl PixelSamples,
    buf: &mut Vec<Option<EyeSample>>,
) -> PixelOut {
    let bounded = pixels.bounded(px, py);
    let mut out = PixelOut {
        values: [[Vec3::ZERO; 2]; 3],
        missed: !bounded,
        marched: 0,
        moved: 0,
        steps: 0,
    };
    for part in 0..2u64 {
        buf.clear();
        pixels.samples(px, py, part, half, buf);
        let (mut plain, mut star, mut diff) = (Vec3::ZERO, Vec3::ZERO, Vec3::ZERO);
        for s in buf.iter() {
            let Some(s) = s else {
                out.missed = true;
                continue;
            };
            let (x, y) = field.texel_of(DVec2::new(s.texel.x as f64, s.texel.y as f64));
            let at_y = pixels.shade(x, y, s.to_eye);
            let mut at_star = at_y;
            if bounded {
                let hit = march(field, &units.ray(s.texel, s.to_eye), settings);
                let (xs, ys) = hit.texel(field);
                out.marched += 1;
                out.steps += hit.steps;
                if (xs, ys) != (x, y) {
                    at_star = pixels.shade(xs, ys, s.to_eye);
                    out.moved += 1;
                }
            }
            plain += at_y;
            star += at_star;
            diff += at_star - at_y;
        }
        let n = half as f32;
        let p = part as usize;
        out.values[0][p] = plain / n;
        out.values[1][p] = star / n;
        out.values[2][p] = diff / n;
    }
    out
}
