//! The CPU reference renderer (rayon): every method, in the texel-aligned view and in
//! the perspective view of the tiled plane, and the sampling kernel of a pixel. The
//! ground truth lives in [`crate::render::ground_truth`] and the prepared surface in
//! [`crate::render::prepared`]; both are re-exported here.
//!
//! Output images are `Planes` of 3 channels holding the linear radiance
//! `I = kd * albedo * D(l) + ks * f(h)` (MATH.md), light intensity 1.
//!
//! Perspective view: the level of detail is `log2` of the pixel footprint in level-0
//! texels (the larger of the two screen-axis derivatives, as GPUs do), clamped to the
//! pyramid; methods whose parameters filter linearly are sampled trilinearly (bilinear
//! within a level, linear between the two nearest levels, wrapping at the borders) and
//! then evaluated; vmf evaluates the 8 texels and blends the results. With anisotropic
//! filtering ([`crate::render::aniso`]) the kernel is N such probes along the footprint's major
//! axis; with EWA lookups ([`crate::render::ewa`]) an elliptical Gaussian over the pyramid.

use crate::lobes::brdf::half_vector;
use crate::methods::{Baked, Evaluator, Texel};
use crate::planes::Planes;
use crate::pyramid;
use crate::{lobes::Shading, render::Lookup, render::Perspective};
use glam::{Vec2, Vec3};
use rayon::prelude::*;

pub use crate::render::ground_truth::{
    Rng, ground_truth_texel_aligned, shade_normal, shade_rough_normal, shade_texel,
    stratified_samples, supersampled_perspective,
};
pub(crate) use crate::render::ground_truth::{pixel_hash, supersample_pixel};
pub use crate::render::prepared::Prepared;

/// One method in the texel-aligned view at level k (times its visibility method's V^_k
/// on a shadowed surface).
pub fn method_texel_aligned(p: &Prepared, baked: &Baked, s: &Shading, k: usize) -> Planes {
    let (l, h, v) = (s.l(), s.h(), s.v());
    per_texel(p, baked, s, k, |t, albedo| {
        lit_radiance(p, t, albedo, l, h, v, s)
    })
}

/// [`texel_radiance`] towards the light `l` and half vector `h`, or, on a surface lit by
/// an environment, [`Texel::env_radiance`] for the viewer `v`.
#[inline]
fn lit_radiance(
    p: &Prepared,
    t: &dyn Texel,
    albedo: Vec3,
    l: Vec3,
    h: Vec3,
    v: Vec3,
    s: &Shading,
) -> Vec3 {
    match &p.environment {
        Some(env) => t.env_radiance(env, v, albedo, s.kd, s.ks),
        None => texel_radiance(t, albedo, l, h, s),
    }
}

/// An image of level k of `baked` whose texel is `f` of its parameters made ready and
/// its filtered albedo, times its visibility method's V^_k on a shadowed surface.
pub fn per_texel(
    p: &Prepared,
    baked: &Baked,
    s: &Shading,
    k: usize,
    f: impl Fn(&dyn Texel, Vec3) -> Vec3 + Sync,
) -> Planes {
    let eval = baked.method.evaluator(s.alpha);
    let (w, hh) = p.level_size(k);
    let c = baked.channels();
    let mut out = Planes::new(w, hh, 3);
    out.data
        .par_chunks_mut(w * 3)
        .enumerate()
        .for_each(|(y, row)| {
            let mut par = vec![0.0f32; c];
            for x in 0..w {
                baked.params(k, x, y, &mut par);
                let mut v = f(eval.prepare(&par).as_ref(), p.albedo_at(k, x, y));
                if let Some(sh) = &p.shadowing {
                    v *= sh.at_level(k, x, y);
                }
                row[x * 3..x * 3 + 3].copy_from_slice(&v.to_array());
            }
        });
    out
}

/// `kd * albedo * D_A(l) + ks * f_A(h)` for one set of parameters.
#[inline]
pub fn radiance(
    e: &dyn Evaluator,
    par: &[f32],
    albedo: Vec3,
    l: Vec3,
    h: Vec3,
    s: &Shading,
) -> Vec3 {
    // One preparation of the texel serves both terms.
    texel_radiance(e.prepare(par).as_ref(), albedo, l, h, s)
}

/// [`radiance`] of a texel made ready.
#[inline]
pub fn texel_radiance(t: &dyn Texel, albedo: Vec3, l: Vec3, h: Vec3, s: &Shading) -> Vec3 {
    let mut v = Vec3::ZERO;
    if s.kd != 0.0 {
        v += s.kd * t.diffuse_albedo(l, albedo);
    }
    if s.ks != 0.0 {
        v += Vec3::splat(s.ks * t.specular(h));
    }
    v
}

/// Up to 8 trilinear taps (level, x, y, weight) at level-0 texel coordinates `t` and
/// level of detail `lod`, wrapping.
pub fn trilinear_taps(
    map_w: usize,
    map_h: usize,
    levels: usize,
    t: Vec2,
    lod: f32,
) -> ([(usize, usize, usize, f32); 8], usize) {
    let lod = lod.clamp(0.0, (levels - 1) as f32);
    let k0 = lod.floor() as usize;
    let k1 = (k0 + 1).min(levels - 1);
    let f = lod - k0 as f32;
    let mut taps = [(0, 0, 0, 0.0f32); 8];
    let mut n = 0;
    for (k, wk) in [(k0, 1.0 - f), (k1, f)] {
        if wk <= 0.0 {
            continue;
        }
        let (w, h) = pyramid::level_size(map_w, map_h, k);
        let x = t.x * w as f32 / map_w as f32 - 0.5;
        let y = t.y * h as f32 / map_h as f32 - 0.5;
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        for (dy, wy) in [(0, 1.0 - fy), (1, fy)] {
            for (dx, wx) in [(0, 1.0 - fx), (1, fx)] {
                let wt = wk * wx * wy;
                if wt <= 0.0 {
                    continue;
                }
                let xi = (x0 as i64 + dx).rem_euclid(w as i64) as usize;
                let yi = (y0 as i64 + dy).rem_euclid(h as i64) as usize;
                taps[n] = (k, xi, yi, wt);
                n += 1;
            }
        }
    }
    (taps, n)
}

/// Level of detail at pixel (px, py): log2 of the larger screen-axis derivative of the
/// level-0 texel coordinates (one-pixel differences).
pub fn lod_at(
    cam: &Perspective,
    px: f32,
    py: f32,
    map_w: usize,
    map_h: usize,
) -> Option<(Vec2, Vec3, f32)> {
    let c = cam.hit(px, py, map_w, map_h)?;
    let dx = cam.hit(px + 1.0, py, map_w, map_h);
    let dy = cam.hit(px, py + 1.0, map_w, map_h);
    let rx = dx
        .map(|d| (d.texel - c.texel).length())
        .unwrap_or(f32::INFINITY);
    let ry = dy
        .map(|d| (d.texel - c.texel).length())
        .unwrap_or(f32::INFINITY);
    let rho = rx.max(ry).max(1e-6);
    Some((c.texel, c.to_eye, rho.log2()))
}

/// Whether the kernel at pixel centre (px, py) is bounded: the pixel's ray and both
/// neighbouring pixels' rays hit the plane (what [`Kernel::bounded`] says, without
/// computing the taps).
pub fn kernel_bounded(cam: &Perspective, px: f32, py: f32, map_w: usize, map_h: usize) -> bool {
    [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)]
        .iter()
        .all(|(dx, dy)| cam.hit(px + dx, py + dy, map_w, map_h).is_some())
}

pub use crate::pyramid::Tap;

/// The kernel a method reads at one pixel.
#[derive(Clone, Debug)]
pub struct Kernel {
    pub taps: Vec<Tap>,
    /// Level-0 texel coordinates of the pixel centre's hit.
    pub texel: Vec2,
    /// Unit direction from the hit to the eye.
    pub to_eye: Vec3,
    /// The kernel is bounded: both neighbouring pixels' rays hit the plane.
    pub bounded: bool,
}

/// The sampling kernel at pixel centre (px, py) with anisotropy up to `max_aniso`, of
/// the camera's lookup: anisotropic probes ([`crate::render::aniso::probes`]) from the
/// one-pixel differences of the hits, each the trilinear taps at the probes' level of
/// detail, with weight 1/N (at `max_aniso` 1 the isotropic trilinear rule); or the EWA
/// taps of those differences ([`crate::render::ewa`]), eccentricity up to `max_aniso`. None
/// above the horizon.
pub fn pixel_kernel(
    cam: &Perspective,
    px: f32,
    py: f32,
    map_w: usize,
    map_h: usize,
    levels: usize,
    max_aniso: u32,
) -> Option<Kernel> {
    let c = cam.hit(px, py, map_w, map_h)?;
    let diff = |h: Option<crate::render::Hit>| {
        h.map(|d| d.texel - c.texel)
            .unwrap_or(Vec2::splat(f32::INFINITY))
    };
    let dx = diff(cam.hit(px + 1.0, py, map_w, map_h));
    let dy = diff(cam.hit(px, py + 1.0, map_w, map_h));
    let bounded = dx.is_finite() && dy.is_finite();
    let mut taps = Vec::new();
    kernel_taps(
        cam.lookup,
        (map_w, map_h, levels),
        c.texel,
        dx,
        dy,
        max_aniso,
        &mut taps,
    );
    Some(Kernel {
        taps,
        texel: c.texel,
        to_eye: c.to_eye,
        bounded,
    })
}

/// The taps of `lookup` at level-0 texel coordinates `texel` with one-pixel differences
/// `dx`, `dy` (in level-0 texels; infinite where a neighbour's ray misses: one probe at
/// the pyramid's top), anisotropy up to `max_aniso`, over a map of `map_w` x `map_h`
/// with `levels` levels, appended to `taps`.
pub fn kernel_taps(
    lookup: Lookup,
    (map_w, map_h, levels): (usize, usize, usize),
    texel: Vec2,
    dx: Vec2,
    dy: Vec2,
    max_aniso: u32,
    taps: &mut Vec<Tap>,
) {
    match lookup {
        Lookup::Ewa => {
            crate::render::ewa::taps(map_w, map_h, levels, texel, dx, dy, max_aniso, taps)
        }
        // The hardware's taps are its own: the rule it approximates stands for them.
        Lookup::Probes | Lookup::Hardware => {
            let probes = crate::render::aniso::probes(dx, dy, max_aniso);
            taps.reserve(8 * probes.count as usize);
            let share = 1.0 / probes.count as f32;
            for i in 0..probes.count {
                let (t, n) =
                    trilinear_taps(map_w, map_h, levels, texel + probes.offset(i), probes.lod);
                taps.extend(t[..n].iter().map(|&(k, x, y, w)| (k, x, y, w * share)));
            }
        }
    }
}

/// An RGB image of `cam` whose pixel is `f` of its kernel (anisotropy up to
/// `max_aniso`, over a map of `map_w` x `map_h` with `levels` levels); black above the
/// horizon.
pub fn per_kernel(
    cam: &Perspective,
    (map_w, map_h): (usize, usize),
    levels: usize,
    max_aniso: u32,
    f: impl Fn(&Kernel) -> Vec3 + Sync,
) -> Planes {
    let mut out = Planes::new(cam.width, cam.height, 3);
    out.data
        .par_chunks_mut(cam.width * 3)
        .enumerate()
        .for_each(|(py, row)| {
            for px in 0..cam.width {
                let (x, y) = (px as f32 + 0.5, py as f32 + 0.5);
                if let Some(k) = pixel_kernel(cam, x, y, map_w, map_h, levels, max_aniso) {
                    row[px * 3..px * 3 + 3].copy_from_slice(&f(&k).to_array());
                }
            }
        });
    out
}

/// One method in the perspective view (times its visibility method's V^ at the same
/// taps on a shadowed surface).
pub fn method_perspective(p: &Prepared, baked: &Baked, s: &Shading, cam: &Perspective) -> Planes {
    let eval = baked.method.evaluator(s.alpha);
    let l = s.l();
    let (mw, mh) = (p.map.width, p.map.height);
    let levels = baked.level_count();
    let c = baked.channels();
    let mut out = Planes::new(cam.width, cam.height, 3);
    out.data
        .par_chunks_mut(cam.width * 3)
        .enumerate()
        .for_each(|(py, row)| {
            let mut par = vec![0.0f32; c];
            let mut acc = vec![0.0f32; c];
            for px in 0..cam.width {
                let Some(kern) = pixel_kernel(
                    cam,
                    px as f32 + 0.5,
                    py as f32 + 0.5,
                    mw,
                    mh,
                    levels,
                    cam.aniso,
                ) else {
                    continue;
                };
                let v = radiance_at_taps(
                    p,
                    baked,
                    eval.as_ref(),
                    s,
                    &kern.taps,
                    (l, kern.to_eye),
                    (&mut par, &mut acc),
                );
                let v = match &p.shadowing {
                    Some(sh) => v * sh.at_taps(&kern.taps),
                    None => v,
                };
                row[px * 3..px * 3 + 3].copy_from_slice(&v.to_array());
            }
        });
    out
}

/// A method's radiance read through `taps` towards the light `l` from the viewer `v`
/// (unit, from the surface to the eye), before shadows: the taps' parameters filtered
/// and evaluated once where they filter linearly, else each tap evaluated and the
/// results blended (shading is linear in the NDF); the albedo filtered on its own.
/// `scratch` holds two buffers of the method's channel count.
pub fn radiance_at_taps(
    p: &Prepared,
    baked: &Baked,
    eval: &dyn Evaluator,
    s: &Shading,
    taps: &[Tap],
    (l, v): (Vec3, Vec3),
    (par, acc): (&mut [f32], &mut [f32]),
) -> Vec3 {
    let h = half_vector(l, v);
    let mut albedo = Vec3::ZERO;
    for &(k, x, y, w) in taps {
        albedo += p.albedo_at(k, x, y) * w;
    }
    if baked.method.linear() {
        acc.iter_mut().for_each(|a| *a = 0.0);
        for &(k, x, y, w) in taps {
            baked.params(k, x, y, par);
            for (a, q) in acc.iter_mut().zip(par.iter()) {
                *a += w * q;
            }
        }
        let t = eval.prepare(acc);
        lit_radiance(p, t.as_ref(), albedo, l, h, v, s)
    } else {
        let mut out = Vec3::ZERO;
        for &(k, x, y, w) in taps {
            baked.params(k, x, y, par);
            let t = eval.prepare(par);
            out += lit_radiance(p, t.as_ref(), albedo, l, h, v, s) * w;
        }
        out
    }
}
