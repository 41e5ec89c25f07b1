//! The texel-aligned truth with parallax and masking for a distant viewer, as MATH.md's
//! "Parallax and masking towards the viewer" defines it ("Texel-aligned view, distant
//! viewer" and "Seen area of texel").
//!
//! - [`Landing`]: the matrix A(x, x'), the fraction of the rays towards v through base
//!   texel x's unit square that land in texel x', by S x S rays at the midpoints of the
//!   square's cells ([`ray_origins`], S = [`DEFAULT_RAYS_PER_SIDE`] = 4 by default), each
//!   marched ([`march()`]); stored sparsely, per base texel the texels its rays land in
//!   with their shares (sum_x' A(x, x') = 1). It depends on v only: once per view.
//! - q_x = sum_x' A(x, x') shade_x' ([`Landing::mean_shading`]): the mean shading of the
//!   rays through texel x, each ray shading the level-0 texel it lands in with that
//!   texel's own normal (and albedo, roughness, visibility: the callers' shade, the
//!   ground truth's per-texel shading at the view's l and h).
//! - GT*_k = `R_k[q]` ([`truth_level`]): the same reduction, by the same steps, as
//!   today's GT_k = `R_k[shade]`, so that at strength 0 (A the identity, q = shade bit
//!   for bit) GT*_k is GT_k bit for bit.
//! - The seen area a(x') = sum_x A(x, x') ([`Landing::seen_area`]): the base-plane area
//!   of the rays landing in x' (mean 1 over the tile; 0 where x' is hidden; (v.n_g) /
//!   (n_g.z v.z) for a fully seen facet of geometric normal n_g).
//!
//! Level-0 texels are indexed row-major, x = r W + c, (column c, row r) as in
//! [`HeightField`]; the view v is in the tangent frame (x right, y up), as
//! [`Ray::new`] takes it.

use glam::{DVec2, Vec3};
use rayon::prelude::*;

use super::{HeightField, MarchSettings, Ray, march, ray_origins};
use crate::planes::Planes;
use crate::pyramid;

/// MATH.md's default S: S x S rays per base texel (16 rays).
pub const DEFAULT_RAYS_PER_SIDE: usize = 4;

/// The S that MATH.md reports the default against.
pub const CHECK_RAYS_PER_SIDE: usize = 8;

/// The matrix A(x, x') of one view over one height field, sparse by rows: for base texel
/// x (row-major) the level-0 texels x' its S x S rays land in, with the fraction of them
/// that land there, and the mean height z* at which they land.
#[derive(Clone, Debug)]
pub struct Landing {
    pub width: usize,
    pub height: usize,
    /// S: rays per side of a base texel.
    pub rays_per_side: usize,
    /// The view v towards the eye, as given (tangent frame; [`Ray::new`] normalises it).
    pub view: Vec3,
    /// Row x of A is `to[start[x]..start[x + 1]]` with `weight[..]`.
    start: Vec<u32>,
    /// x', row-major, ascending within a row.
    to: Vec<u32>,
    /// A(x, x') = (rays of x landing in x') / S^2, in f32: exact for S a power of two.
    weight: Vec<f32>,
    /// zbar*_x: the mean of z* over x's rays (texel units).
    mean_z: Vec<f32>,
}

impl Landing {
    /// A(x, x') of the view `v` (tangent frame, v.z > 0) over `field` by S^2 rays per
    /// base texel (S = `rays_per_side`) at [`ray_origins`], each marched with
    /// `settings`. Parallel by rows of base texels; the result does not depend on the
    /// machine.
    ///
    /// Panics unless v.z > 0 and `rays_per_side` >= 1.
    pub fn new(
        field: &HeightField,
        v: Vec3,
        rays_per_side: usize,
        settings: &MarchSettings,
    ) -> Landing {
        assert!(rays_per_side >= 1, "no rays per texel");
        let (w, h, s) = (field.width, field.height, rays_per_side);
        let base = Ray::new(DVec2::ZERO, v);
        let inv = 1.0 / (s * s) as f64;
        let rows: Vec<Row> = (0..h)
            .into_par_iter()
            .map(|r| {
                let (mut counts, mut pairs, mut mean_z) =
                    (Vec::with_capacity(w), Vec::new(), Vec::with_capacity(w));
                let mut landed: Vec<u32> = Vec::with_capacity(s * s);
                for c in 0..w {
                    landed.clear();
                    let mut z = 0.0f64;
                    for y in ray_origins(c, r, s) {
                        let hit = march(field, &Ray { y, ..base }, settings);
                        let (tc, tr) = hit.texel(field);
                        landed.push((tr * w + tc) as u32);
                        z += hit.z;
                    }
                    landed.sort_unstable();
                    let before = pairs.len();
                    for run in landed.chunk_by(|a, b| a == b) {
                        pairs.push((run[0], (run.len() as f64 * inv) as f32));
                    }
                    counts.push((pairs.len() - before) as u32);
                    mean_z.push((z * inv) as f32);
                }
                Row {
                    counts,
                    pairs,
                    mean_z,
                }
            })
            .collect();
        let mut landing = Landing {
            width: w,
            height: h,
            rays_per_side: s,
            view: v,
            start: Vec::with_capacity(w * h + 1),
            to: Vec::new(),
            weight: Vec::new(),
            mean_z: Vec::with_capacity(w * h),
        };
        landing.start.push(0);
        for Row {
            counts,
            pairs,
            mean_z,
        } in rows
        {
            let mut at = 0usize;
            for n in counts {
                for &(x, a) in &pairs[at..at + n as usize] {
                    landing.to.push(x);
                    landing.weight.push(a);
                }
                at += n as usize;
                landing.start.push(landing.to.len() as u32);
            }
            landing.mean_z.extend(mean_z);
        }
        landing
    }

    /// Row x of A: the level-0 texels (row-major index) that the rays through base texel
    /// x (row-major index) land in, with A(x, x').
    pub fn row(&self, x: usize) -> impl Iterator<Item = (usize, f32)> + '_ {
        let r = self.start[x] as usize..self.start[x + 1] as usize;
        self.to[r.clone()]
            .iter()
            .map(|&t| t as usize)
            .zip(self.weight[r].iter().copied())
    }

    /// zbar*_x: the mean of z* over the rays through base texel x (row-major), in texel
    /// units (0 at strength 0).
    pub fn mean_height(&self, x: usize) -> f32 {
        self.mean_z[x]
    }

    /// The stored entries (x, x') of A, over all rows: W H at strength 0, and its cost
    /// beside the W H S^2 rays.
    pub fn entries(&self) -> usize {
        self.to.len()
    }

    /// Whether A is the identity (every ray lands in its own texel), as at strength 0.
    pub fn is_identity(&self) -> bool {
        (0..self.width * self.height).all(|x| {
            let mut row = self.row(x);
            row.next() == Some((x, 1.0)) && row.next().is_none()
        })
    }

    /// The seen area a(x') = sum_x A(x, x') of every level-0 texel x' (row-major, in
    /// units of one texel's base area): the base-plane area of the rays landing in it,
    /// 0 where it is hidden, mean 1 over the tile (up to rounding).
    pub fn seen_area(&self) -> Vec<f64> {
        let mut a = vec![0.0f64; self.width * self.height];
        for (&t, &w) in self.to.iter().zip(&self.weight) {
            a[t as usize] += w as f64;
        }
        a
    }

    /// q_x = sum_x' A(x, x') shade_x' for every base texel x: the mean shading of the
    /// rays through it, `shade` the level-0 texels' shading (row-major, each with its own
    /// normal). The sum starts from its first term, so a row of A that is (x, 1) alone
    /// gives shade_x bit for bit.
    ///
    /// Panics unless `shade` holds W H values.
    pub fn mean_shading(&self, shade: &[Vec3]) -> Vec<Vec3> {
        assert_eq!(shade.len(), self.width * self.height, "shading size");
        (0..self.width * self.height)
            .into_par_iter()
            .map(|x| {
                let mut row = self.row(x).map(|(t, w)| shade[t] * w);
                let first = row.next().unwrap_or(Vec3::ZERO);
                row.fold(first, |acc, v| acc + v)
            })
            .collect()
    }
}

/// One base row of A as it is built: per texel the number of texels its rays land in,
/// those (x', share) pairs one texel after another, and per texel its mean z*.
struct Row {
    counts: Vec<u32>,
    pairs: Vec<(u32, f32)>,
    mean_z: Vec<f32>,
}

/// GT*_k = `R_k[q]`: level `k` of the texel-aligned truth with parallax and masking, q =
/// [`Landing::mean_shading`] of the level-0 shading `shade` (row-major), reduced by the
/// same steps ([`pyramid::level_of`]) as today's GT_k reduces `shade`
/// ([`ground_truth_texel_aligned`](crate::render::ground_truth_texel_aligned) is
/// `R_k[shade]` by them), so that GT*_k = GT_k bit for bit where A is the identity.
pub fn truth_level(landing: &Landing, shade: &[Vec3], k: usize) -> Planes {
    let q = landing.mean_shading(shade);
    reduce(landing.width, landing.height, &q, k)
}

/// Level `k` of the level-0 colours `q` (row-major) by [`pyramid::level_of`].
pub(super) fn reduce(width: usize, height: usize, q: &[Vec3], k: usize) -> Planes {
    pyramid::level_of((width, height), k, 3, |x, y, out| {
        out.copy_from_slice(&q[y * width + x].to_array())
    })
}
