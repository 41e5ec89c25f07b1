//! The texel-aligned view under an environment: the quadrature ground truth and every
//! method's image.

use crate::lighting::Lighting;
use crate::lobes::Shading;
use crate::lobes::brdf::half_vector;
use crate::methods::Baked;
use crate::planes::Planes;
use crate::pyramid;
use crate::render::ground_truth::shade_lit;
use crate::render::prepared::Prepared;
use glam::Vec3;
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Radiance of level-0 texel (x, y) under the environment:
/// sum_j E'_j dOmega_j times its shading towards omega_j, h = normalize(omega_j + v),
/// over the precomputed (direction, half vector, power) of the clipped texels, times
/// its true visibility on a shadowed surface (as [`crate::render::ground_truth::shade_texel`]).
#[inline]
fn shade_env_texel(
    p: &Prepared,
    x: usize,
    y: usize,
    dirs: &[(Vec3, Vec3, Vec3)],
    s: &Shading,
) -> Vec3 {
    let v = match &p.shadowing {
        Some(sh) if sh.visibility_only => {
            let power: Vec3 = dirs.iter().map(|d| d.2).sum();
            return power * sh.at(p.map.width, x, y);
        }
        Some(sh) => sh.at(p.map.width, x, y),
        None => 1.0,
    };
    shade_lit(p, x, y, dirs.iter().copied(), s) * v
}

/// The ground truth of the texel-aligned view at level k under the environment, for
/// the one distant viewer `s.v()`: GT_k(v) = sum_j E'_j dOmega_j GT_k(v, omega_j) over
/// the clipped texels, each GT_k(v, l) the directional truth
/// ([`crate::render::ground_truth::shade_texel`]: albedo, roughness and shadowing as there),
/// reduced by R_k. Its cost is (map texels) x (clipped environment texels): the
/// lesson of this truth. `progress` goes from 0 to 1 with the level-0 texels shaded.
pub fn ground_truth_env_texel_aligned(
    p: &Prepared,
    s: &Shading,
    env: &Lighting,
    k: usize,
    progress: &(dyn Fn(f32) + Sync),
) -> Planes {
    let v = s.v();
    let dirs: Vec<(Vec3, Vec3, Vec3)> = env
        .texels()
        .iter()
        .map(|t| (t.dir, half_vector(t.dir, v), t.power))
        .collect();
    let (w, h) = (p.map.width, p.map.height);
    let total = (w * h).max(1);
    let done = AtomicUsize::new(0);
    let step = w.max(1);
    let tick = || {
        let d = done.fetch_add(1, Ordering::Relaxed) + 1;
        if d.is_multiple_of(step) {
            progress(d as f32 / total as f32);
        }
    };
    let out = if k == 0 {
        let mut out = Planes::new(w, h, 3);
        out.data
            .par_chunks_mut(w * 3)
            .enumerate()
            .for_each(|(y, row)| {
                for x in 0..w {
                    let c = shade_env_texel(p, x, y, &dirs, s);
                    row[x * 3..x * 3 + 3].copy_from_slice(&c.to_array());
                    tick();
                }
            });
        out
    } else {
        pyramid::level_of((w, h), k, 3, |x, y, out| {
            out.copy_from_slice(&shade_env_texel(p, x, y, &dirs, s).to_array());
            tick();
        })
    };
    progress(1.0);
    out
}

/// One method in the texel-aligned view at level k under the environment: each texel's
/// [`crate::methods::Texel::env_radiance`] for the viewer `s.v()` with the filtered
/// albedo `p.albedo_at(k, x, y)`, times its visibility method's V^_k on a shadowed
/// surface (as [`crate::render::method_texel_aligned`]).
pub fn method_env_texel_aligned(
    p: &Prepared,
    baked: &Baked,
    s: &Shading,
    env: &Lighting,
    k: usize,
) -> Planes {
    let v = s.v();
    // The half-vector projection of this view, made once before the texels ask for it.
    let _ = env.half_sh(v);
    crate::render::per_texel(p, baked, s, k, |t, albedo| {
        t.env_radiance(env, v, albedo, s.kd, s.ks)
    })
}
