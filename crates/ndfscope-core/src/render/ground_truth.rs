//! The ground truth (MATH.md, "Ground truth"): exact in the texel-aligned view (R_k of
//! the shaded level-0 texels), and supersampling in the perspective view (N stratified
//! jittered samples per pixel, each shading the level-0 texel it lands on, weighted by the
//! pixel filter: a box, or a Gaussian).
//! Under GGX each texel is shaded with its own alpha = max(r^2, 0.002) (MATH.md, "GGX
//! base lobe and roughness maps"), r from the roughness map or the shading's constant.

use crate::lobes::Lobe;
use crate::lobes::brdf::{blinn_phong, half_vector, lambert};
use crate::planes::Planes;
use crate::pyramid;
use crate::render::Prepared;
use crate::{lobes::Shading, render::Perspective};
use glam::{Vec2, Vec3};
use rayon::prelude::*;

/// Radiance of one normal with one albedo (the ground truth's per-texel value).
#[inline]
pub fn shade_normal(n: Vec3, albedo: Vec3, l: Vec3, h: Vec3, s: &Shading) -> Vec3 {
    albedo * (s.kd * lambert(n.dot(l))) + Vec3::splat(s.ks * blinn_phong(n.dot(h), s.alpha))
}

/// Radiance of one normal of perceptual roughness `r` (read under GGX only) with one
/// albedo: [`shade_normal`] under Blinn-Phong, the GGX lobe of alpha = max(r^2, 0.002)
/// under GGX.
#[inline]
pub fn shade_rough_normal(n: Vec3, r: f32, albedo: Vec3, l: Vec3, h: Vec3, s: &Shading) -> Vec3 {
    match s.lobe {
        Lobe::BlinnPhong => shade_normal(n, albedo, l, h, s),
        Lobe::Ggx => {
            let a = crate::lobes::ggx::alpha_from_roughness(r);
            albedo * (s.kd * lambert(n.dot(l)))
                + Vec3::splat(s.ks * crate::lobes::ggx::lobe(n.dot(h), a))
        }
    }
}

/// Radiance of level-0 texel (x, y) of `p`: its normal, its albedo and its roughness;
/// times its true visibility V_x when the surface is shadowed (or V_x alone, as grey,
/// for a visibility-only surface). Lit by an environment ([`Prepared::environment`]),
/// the sum over its clipped texels of E_j dOmega_j times the same shading towards
/// omega_j, for the viewer v = 2 (h . l) h - l that `l` and `h` stand for.
#[inline]
pub fn shade_texel(p: &Prepared, x: usize, y: usize, l: Vec3, h: Vec3, s: &Shading) -> Vec3 {
    let v = match &p.shadowing {
        Some(sh) if sh.visibility_only => return Vec3::splat(sh.at(p.map.width, x, y)),
        Some(sh) => sh.at(p.map.width, x, y),
        None => 1.0,
    };
    match &p.environment {
        None => shade_lit(p, x, y, [(l, h, Vec3::ONE)], s) * v,
        Some(env) => {
            let eye = (2.0 * h.dot(l) * h - l).normalize();
            let dirs = env
                .texels()
                .iter()
                .map(|t| (t.dir, half_vector(t.dir, eye), t.power));
            shade_lit(p, x, y, dirs, s) * v
        }
    }
}

/// The unshadowed radiance of level-0 texel (x, y) summed over lights (direction l,
/// half vector h, power): its normal, albedo and roughness read once.
#[inline]
pub(crate) fn shade_lit(
    p: &Prepared,
    x: usize,
    y: usize,
    lights: impl IntoIterator<Item = (Vec3, Vec3, Vec3)>,
    s: &Shading,
) -> Vec3 {
    let r = p.roughness_at(x, y, s.roughness);
    let (n, albedo) = (p.map.at(x, y), p.albedo_at(0, x, y));
    lights
        .into_iter()
        .map(|(l, h, e)| e * shade_rough_normal(n, r, albedo, l, h, s))
        .sum()
}

/// Ground truth of the texel-aligned view at level k: R_k of the shaded level-0 texels.
/// The first reduction step shades on the fly, so level 0 is never stored.
pub fn ground_truth_texel_aligned(p: &Prepared, s: &Shading, k: usize) -> Planes {
    let (l, h) = (s.l(), s.h());
    let map = &p.map;
    let fetch = |x: usize, y: usize, out: &mut [f32]| {
        let c = shade_texel(p, x, y, l, h, s);
        out.copy_from_slice(&c.to_array());
    };
    pyramid::level_of((map.width, map.height), k, 3, fetch)
}

/// The jitter's generator (the project's one SplitMix64, `Rng::new(seed)` streams).
pub use crate::numerics::rng::Rng;

/// N stratified jittered sample positions in the unit square: an N-rooks (Latin
/// hypercube) pattern, one sample in each of N columns and each of N rows, jittered
/// within its cell. Deterministic for a given generator state.
pub fn stratified_samples(n: usize, rng: &mut Rng, out: &mut Vec<Vec2>) {
    out.clear();
    let mut rows: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        let j = (rng.next_u64() % (i as u64 + 1)) as usize;
        rows.swap(i, j);
    }
    for (i, &r) in rows.iter().enumerate() {
        out.push(Vec2::new(
            (i as f32 + rng.next_f32()) / n as f32,
            (r as f32 + rng.next_f32()) / n as f32,
        ));
    }
}

/// The per-pixel part of a jitter seed.
#[inline]
pub(crate) fn pixel_hash(px: usize, py: usize) -> u64 {
    ((py as u64) << 32 | px as u64).wrapping_mul(0x2545_F491_4F6C_DD1D)
}

/// The average over pixel (px, py), weighted by the camera's pixel filter, of `n`
/// stratified jittered samples drawn from `rng` (moved to the filter's distribution,
/// [`crate::render::PixelFilter::warp`]), each shading the level-0 texel it lands on with its own view direction, and
/// whether a sample missed the plane (it counts 0). `frame` is `cam.frame()`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn supersample_pixel(
    p: &Prepared,
    s: &Shading,
    cam: &Perspective,
    frame: &(Vec3, Vec3, Vec3, Vec3),
    px: usize,
    py: usize,
    n: usize,
    rng: &mut Rng,
    pts: &mut Vec<Vec2>,
) -> (Vec3, bool) {
    let l = s.l();
    let (mw, mh) = (p.map.width, p.map.height);
    let (eye, right, up, forward) = *frame;
    stratified_samples(n, rng, pts);
    let mut acc = Vec3::ZERO;
    let mut missed = false;
    for q in pts.iter() {
        let q = cam.pixel_filter.warp(*q);
        let Some(hit) = cam.hit_with(
            eye,
            right,
            up,
            forward,
            px as f32 + q.x,
            py as f32 + q.y,
            mw,
            mh,
        ) else {
            missed = true;
            continue;
        };
        let x = (hit.texel.x.floor() as i64).rem_euclid(mw as i64) as usize;
        let y = (hit.texel.y.floor() as i64).rem_euclid(mh as i64) as usize;
        let h = half_vector(l, hit.to_eye);
        acc += shade_texel(p, x, y, l, h, s);
    }
    (acc / n as f32, missed)
}

/// The supersampled ground truth of the perspective view: `spp` stratified jittered
/// samples per pixel, each shading the level-0 texel it lands on with its own view
/// direction, averaged with the camera's pixel filter (a box over the pixel, or the
/// Gaussian). `seed` fixes the jitter.
pub fn supersampled_perspective(
    p: &Prepared,
    s: &Shading,
    cam: &Perspective,
    spp: usize,
    seed: u64,
) -> Planes {
    let spp = spp.max(1);
    let frame = cam.frame();
    let mut out = Planes::new(cam.width, cam.height, 3);
    out.data
        .par_chunks_mut(cam.width * 3)
        .enumerate()
        .for_each(|(py, row)| {
            let mut pts = Vec::with_capacity(spp);
            for px in 0..cam.width {
                let mut rng = Rng::new(seed ^ pixel_hash(px, py));
                let (v, _) = supersample_pixel(p, s, cam, &frame, px, py, spp, &mut rng, &mut pts);
                row[px * 3..px * 3 + 3].copy_from_slice(&v.to_array());
            }
        });
    out
}
