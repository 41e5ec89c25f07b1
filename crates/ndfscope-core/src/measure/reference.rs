//! The perspective view's references (MATH.md, "Perspective view: the references and the
//! split of the error"), each with its noise estimate so that errors against it can be
//! debiased ([`crate::measure::noisy`]).
//!
//! - The pixel reference P_p: the average over pixel p, weighted by the camera's pixel
//!   filter (a box, or a Gaussian: [`crate::render::PixelFilter`]), of the shading of the level-0
//!   texel under each point. Supersampling estimates it from N stratified (N-rooks)
//!   samples, drawn as two independent stratified halves of N/2 so that the variance of
//!   their mean is (a - b)^2 / 4.
//! - The footprint-matched reference F_p of a sampling kernel (the taps a method reads
//!   at p: trilinear, or anisotropic probes of trilinear taps): F_p = sum w GT_k(x, y;
//!   l, h_p), with GT_k = R_k of the per-texel shading at pixel p's own light and half
//!   vector. What a method with a perfect NDF would give with that kernel. Exact (every
//!   level-0 texel under every tap: for small maps and tests), or sampled: small taps
//!   exactly, the large ones by picking a tap with probability w, then a level-0 texel
//!   under it with its R_k weight, in two halves.
//! - The horizon: a pixel is left out of every figure when one of its samples misses the
//!   plane or when its kernel does (a neighbouring pixel's ray misses, so the level of
//!   detail is unbounded). [`PixelReference::horizon`] marks them.

use crate::lobes::brdf::half_vector;
use crate::measure::noisy::Noisy;
use crate::planes::Planes;
use crate::render::{Prepared, Rng, pixel_hash, shade_texel, supersample_pixel};
use crate::{lobes::Shading, render::Perspective};
use glam::Vec3;
use rayon::prelude::*;

pub use crate::render::{Kernel, Tap, pixel_kernel};

/// The pixel reference with its noise, and the horizon pixels.
#[derive(Clone, Debug)]
pub struct PixelReference {
    pub image: Noisy,
    /// True where the pixel is left out of the figures (see the module's doc).
    pub horizon: Vec<bool>,
    /// Samples per pixel (both halves).
    pub spp: usize,
}

impl PixelReference {
    /// The pixels counted in the figures.
    pub fn mask(&self) -> Vec<bool> {
        self.horizon.iter().map(|h| !h).collect()
    }

    pub fn horizon_pixels(&self) -> usize {
        self.horizon.iter().filter(|h| **h).count()
    }
}

/// Supersample the perspective view with `spp` samples per pixel (rounded up to an even
/// number, at least 2) in two independent stratified halves.
pub fn pixel_reference(
    p: &Prepared,
    s: &Shading,
    cam: &Perspective,
    spp: usize,
    seed: u64,
) -> PixelReference {
    let h = pixel_reference_halves(p, s, cam, spp, seed);
    PixelReference {
        image: Noisy::from_halves(&h.a, &h.b),
        horizon: h.horizon,
        spp: h.spp,
    }
}

/// The two independent stratified halves of a pixel reference (what the temporal figures'
/// standard error needs: [`crate::measure::temporal`]).
#[derive(Clone, Debug)]
pub struct Halves {
    pub a: Planes,
    pub b: Planes,
    pub horizon: Vec<bool>,
    /// Samples per pixel, both halves.
    pub spp: usize,
}

/// [`pixel_reference`]'s halves, before they are combined.
pub fn pixel_reference_halves(
    p: &Prepared,
    s: &Shading,
    cam: &Perspective,
    spp: usize,
    seed: u64,
) -> Halves {
    let half = spp.div_ceil(2).max(1);
    let (mw, mh) = (p.map.width, p.map.height);
    let frame = cam.frame();
    let n = cam.width * cam.height;
    let mut a = Planes::new(cam.width, cam.height, 3);
    let mut b = Planes::new(cam.width, cam.height, 3);
    let mut horizon = vec![false; n];
    a.data
        .par_chunks_mut(cam.width * 3)
        .zip(b.data.par_chunks_mut(cam.width * 3))
        .zip(horizon.par_chunks_mut(cam.width))
        .enumerate()
        .for_each(|(py, ((ra, rb), rh))| {
            let mut pts = Vec::with_capacity(half);
            for px in 0..cam.width {
                let (fx, fy) = (px as f32 + 0.5, py as f32 + 0.5);
                let mut missed = !crate::render::kernel_bounded(cam, fx, fy, mw, mh);
                for (part, row) in [(0u64, &mut *ra), (1u64, &mut *rb)] {
                    let mut rng = Rng::new(
                        seed ^ part.wrapping_mul(0xD1B5_4A32_D192_ED03) ^ pixel_hash(px, py),
                    );
                    let (v, m) =
                        supersample_pixel(p, s, cam, &frame, px, py, half, &mut rng, &mut pts);
                    missed |= m;
                    row[px * 3..px * 3 + 3].copy_from_slice(&v.to_array());
                }
                rh[px] = missed;
            }
        });
    Halves {
        a,
        b,
        horizon,
        spp: 2 * half,
    }
}

/// w GT_k(x, y; l, h) of one tap, exactly: every level-0 texel under it, shaded at the
/// pixel's light `l` and half vector `h`, with its R_k weight.
fn tap_exact(p: &Prepared, s: &Shading, l: Vec3, h: Vec3, &(k, x, y, w): &Tap) -> Vec3 {
    p.footprints
        .texels(k, x, y)
        .map(|(x0, y0, w0)| shade_texel(p, x0, y0, l, h, s) * (w * w0))
        .sum()
}

/// The footprint-matched reference of the kernel with anisotropy `max_aniso`, exactly:
/// every level-0 texel under every tap. Its cost per pixel is the kernel's footprint in
/// level-0 texels: for small maps and tests.
pub fn footprint_reference_exact(
    p: &Prepared,
    s: &Shading,
    cam: &Perspective,
    max_aniso: u32,
) -> Planes {
    let l = s.l();
    let size = (p.map.width, p.map.height);
    crate::render::per_kernel(cam, size, p.level_count(), max_aniso, |kern| {
        let h = half_vector(l, kern.to_eye);
        kern.taps.iter().map(|t| tap_exact(p, s, l, h, t)).sum()
    })
}

/// Index drawn from weights `w` (summing to `total`) by a uniform `u` in [0, 1).
fn pick(weights: impl Iterator<Item = f32>, total: f32, u: f32) -> usize {
    let target = u * total;
    let mut acc = 0.0;
    let mut last = 0;
    for (i, w) in weights.enumerate() {
        acc += w;
        last = i;
        if target < acc {
            return i;
        }
    }
    last
}

/// A level-0 index under parent `i` of `taps`, drawn with its weight.
fn pick_axis(taps: &crate::pyramid::AxisTaps, i: usize, u: f32) -> usize {
    let (a, b) = (taps.start[i] as usize, taps.start[i + 1] as usize);
    taps.idx[a + pick(taps.w[a..b].iter().copied(), 1.0, u)] as usize
}

/// Taps whose footprint holds at most this many level-0 texels are summed exactly by
/// [`footprint_reference`]; only the larger ones are sampled.
pub const EXACT_FOOTPRINT: usize = 64;

/// The footprint-matched reference, sampled where it must be: taps of small footprints
/// (at most [`EXACT_FOOTPRINT`] texels) are summed exactly, and the others by `spp`
/// samples per pixel (rounded up to even) in two independent halves: each sample picks
/// one of them with probability proportional to w, then a level-0 column and row under
/// it with their R_k weights. The exact part has no noise, so only the sampled taps'
/// variance is estimated.
pub fn footprint_reference(
    p: &Prepared,
    s: &Shading,
    cam: &Perspective,
    max_aniso: u32,
    spp: usize,
    seed: u64,
) -> Noisy {
    let l = s.l();
    let (mw, mh) = (p.map.width, p.map.height);
    let levels = p.level_count();
    footprint_reference_with(p, s, (cam.width, cam.height), spp, seed, |px, py| {
        let kern = pixel_kernel(
            cam,
            px as f32 + 0.5,
            py as f32 + 0.5,
            mw,
            mh,
            levels,
            max_aniso,
        )?;
        Some((kern.taps, l, half_vector(l, kern.to_eye)))
    })
}

/// [`footprint_reference`] of any kernel: `kernel(px, py)` gives pixel (px, py)'s taps
/// with the light and half vector its texels are shaded at (None: black, as a pixel
/// whose ray misses), on an image of `width` x `height`.
pub fn footprint_reference_with(
    p: &Prepared,
    s: &Shading,
    (width, height): (usize, usize),
    spp: usize,
    seed: u64,
    kernel: impl Fn(usize, usize) -> Option<(Vec<Tap>, Vec3, Vec3)> + Sync,
) -> Noisy {
    let half = spp.div_ceil(2).max(1);
    let fp = &p.footprints;
    let mut a = Planes::new(width, height, 3);
    let mut b = Planes::new(width, height, 3);
    a.data
        .par_chunks_mut(width * 3)
        .zip(b.data.par_chunks_mut(width * 3))
        .enumerate()
        .for_each(|(py, (ra, rb))| {
            let mut sampled: Vec<Tap> = Vec::new();
            for px in 0..width {
                let Some((taps, l, h)) = kernel(px, py) else {
                    continue;
                };
                let mut exact = Vec3::ZERO;
                sampled.clear();
                for &(k, x, y, w) in &taps {
                    if fp.count(k, x, y) <= EXACT_FOOTPRINT {
                        exact += tap_exact(p, s, l, h, &(k, x, y, w));
                    } else {
                        sampled.push((k, x, y, w));
                    }
                }
                let total: f32 = sampled.iter().map(|t| t.3).sum();
                for (part, row) in [(0u64, &mut *ra), (1u64, &mut *rb)] {
                    let mut acc = Vec3::ZERO;
                    if !sampled.is_empty() {
                        let mut rng = Rng::new(
                            seed ^ (part + 2).wrapping_mul(0xD1B5_4A32_D192_ED03)
                                ^ pixel_hash(px, py),
                        );
                        for _ in 0..half {
                            let (k, x, y, _) =
                                sampled[pick(sampled.iter().map(|t| t.3), total, rng.next_f32())];
                            let x0 = pick_axis(&fp.x[k], x, rng.next_f32());
                            let y0 = pick_axis(&fp.y[k], y, rng.next_f32());
                            acc += shade_texel(p, x0, y0, l, h, s);
                        }
                        acc *= total / half as f32;
                    }
                    let v = exact + acc;
                    row[px * 3..px * 3 + 3].copy_from_slice(&v.to_array());
                }
            }
        });
    Noisy::from_halves(&a, &b)
}

#[cfg(test)]
mod tests;
