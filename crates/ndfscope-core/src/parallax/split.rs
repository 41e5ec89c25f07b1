//! The split of the texel-aligned truth with parallax and masking into where a footprint
//! looks and which of its texels it sees, from A, as MATH.md's "Parallax and masking
//! towards the viewer", "The split (texel-aligned, from A)" defines it.
//!
//! - where only, GT^shift_k(T): T's footprint translated rigidly by o_T = u zbar*_T,
//!   zbar*_T the R_k-weighted mean of z* over T's rays (x* - y = z* u: o_T is the shift
//!   of the landing points' centroid), each shifted base square shading the level-0
//!   texels it overlaps, by area (the four texels of a unit square moved by o, with
//!   weights (1 - f_x or f_x) (1 - f_y or f_y), f the fractional part of o), with its
//!   R_k weight; wrapping.
//! - which only, GT^vis_k(T) = sum_x w_x a(x) shade_x / sum_x w_x a(x) =
//!   `R_k[a shade]` / `R_k[a]`: T's own texels, each as much as it is seen; where all of
//!   T's texels are hidden (`R_k[a]` = 0), GT_k(T), and counted ([`Split::all_hidden`]).
//! - The figures per level ([`SplitFigures`]): where = rel_rmse(GT vs GT^shift), which =
//!   rel_rmse(GT vs GT^vis), the base-plane floor rel_rmse(GT vs GT*), and beside them
//!   rel_rmse(GT^shift vs GT*) (perfect rigid offset, unmasked) and rel_rmse(GT^vis vs
//!   GT*) (perfect masking, no offset); "a vs b" is a's error against b as the reference
//!   (b's RMS the denominator), MATH.md's reading of "m vs GT".
//!
//! `R_k[a shade]`, `R_k[a]` and the mean heights go through [`pyramid::level_of`], the
//! steps of today's GT_k: at strength 0 (a = 1) GT^vis_k is GT_k bit for bit where the
//! map's sides halve exactly (`R_k[1]` = 1), and within rounding elsewhere. GT^shift_k
//! sums the composite footprints ([`Footprints`]) in f64: GT_k to within f32 rounding
//! at strength 0 (o_T = 0).

use glam::{DVec2, Vec3};
use rayon::prelude::*;

use super::Ray;
use super::truth::{Landing, truth_level};
use crate::planes::Planes;
use crate::pyramid::{self, Footprints};

/// Level k of the truth and of its two partial truths.
#[derive(Clone, Debug)]
pub struct Split {
    pub level: usize,
    /// GT*_k: the truth with parallax and masking ([`truth_level`]).
    pub truth: Planes,
    /// GT^shift_k: the footprint moved by o_T, unmasked.
    pub shift: Planes,
    /// GT^vis_k: the footprint's own texels weighted by their seen area.
    pub vis: Planes,
    /// o_T = u zbar*_T per level-k texel (row-major), on the image in level-0 texels.
    pub offsets: Vec<DVec2>,
    /// The level-k texels all of whose texels are hidden (GT^vis = GT there).
    pub all_hidden: usize,
}

/// The figures of one level's split (MATH.md, "The split (texel-aligned, from A)").
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct SplitFigures {
    pub level: usize,
    /// where = rel_rmse(GT vs GT^shift).
    pub where_only: f64,
    /// which = rel_rmse(GT vs GT^vis).
    pub which_only: f64,
    /// The base-plane floor rel_rmse(GT vs GT*).
    pub floor: f64,
    /// rel_rmse(GT^shift vs GT*): a perfect rigid offset without masking.
    pub shift_vs_truth: f64,
    /// rel_rmse(GT^vis vs GT*): perfect masking without an offset.
    pub vis_vs_truth: f64,
    /// RMS |o_T| over the level's texels, level-0 texels.
    pub rms_offset: f64,
    /// Level-k texels all hidden, and the level's texels.
    pub all_hidden: usize,
    pub texels: usize,
}

/// Level `k` of the split: GT*_k, GT^shift_k and GT^vis_k of the view of `landing`, the
/// level-0 shading `shade` (row-major, each texel with its own normal: the shading that
/// today's GT_k reduces), `gt` today's GT_k (for the all-hidden texels of GT^vis), `fp`
/// the map's footprints.
///
/// Panics unless `shade`, `fp` and `gt` have the landing's size (level k's for `gt`).
pub fn split(landing: &Landing, fp: &Footprints, shade: &[Vec3], gt: &Planes, k: usize) -> Split {
    let (w, h) = (landing.width, landing.height);
    assert_eq!((fp.width, fp.height), (w, h), "footprints' size");
    assert_eq!(shade.len(), w * h, "shading size");
    let (kw, kh) = pyramid::level_size(w, h, k);
    assert_eq!(
        (gt.width, gt.height, gt.channels),
        (kw, kh, 3),
        "GT_k's size"
    );
    let truth = truth_level(landing, shade, k);
    let a = landing.seen_area();
    // R_k of [a shade, a, zbar*]: the numerator and denominator of GT^vis, and the
    // R_k-weighted mean height (the weights sum to 1).
    let moments = pyramid::level_of((w, h), k, 5, |x, y, out| {
        let i = y * w + x;
        let ai = a[i] as f32;
        let s = shade[i] * ai;
        out.copy_from_slice(&[s.x, s.y, s.z, ai, landing.mean_height(i)]);
    });
    let u = Ray::new(DVec2::ZERO, landing.view).u;
    let offsets: Vec<DVec2> = moments
        .data
        .chunks_exact(5)
        .map(|m| u * m[4] as f64)
        .collect();
    let mut shift = Planes::new(kw, kh, 3);
    shift
        .data
        .par_chunks_mut(kw * 3)
        .enumerate()
        .for_each(|(j, row)| {
            for (i, dst) in row.chunks_exact_mut(3).enumerate() {
                let v = shifted(fp, shade, k, i, j, offsets[j * kw + i]);
                dst.copy_from_slice(&v.as_vec3().to_array());
            }
        });
    let mut vis = Planes::new(kw, kh, 3);
    let mut all_hidden = 0;
    for (t, (dst, m)) in vis
        .data
        .chunks_exact_mut(3)
        .zip(moments.data.chunks_exact(5))
        .enumerate()
    {
        if m[3] > 0.0 {
            for (d, v) in dst.iter_mut().zip(m) {
                *d = v / m[3];
            }
        } else {
            dst.copy_from_slice(&gt.data[t * 3..t * 3 + 3]);
            all_hidden += 1;
        }
    }
    Split {
        level: k,
        truth,
        shift,
        vis,
        offsets,
        all_hidden,
    }
}

/// GT^shift_k at level-k texel (i, j): its footprint's base squares moved by `o`, each
/// shading the four level-0 texels it overlaps by area, in f64.
fn shifted(fp: &Footprints, shade: &[Vec3], k: usize, i: usize, j: usize, o: DVec2) -> glam::DVec3 {
    let (w, h) = (fp.width as i64, fp.height as i64);
    let (ox, oy) = (o.x.floor(), o.y.floor());
    let (fx, fy) = (o.x - ox, o.y - oy);
    let (ox, oy) = (ox as i64, oy as i64);
    let cols = [(0i64, 1.0 - fx), (1, fx)];
    let rows = [(0i64, 1.0 - fy), (1, fy)];
    let mut acc = glam::DVec3::ZERO;
    for (x0, y0, w0) in fp.texels(k, i, j) {
        for &(dy, wy) in &rows {
            if wy == 0.0 {
                continue;
            }
            let r = (y0 as i64 + oy + dy).rem_euclid(h);
            for &(dx, wx) in &cols {
                if wx == 0.0 {
                    continue;
                }
                let c = (x0 as i64 + ox + dx).rem_euclid(w);
                let s = shade[(r * w + c) as usize].as_dvec3();
                acc += s * (w0 as f64 * wx * wy);
            }
        }
    }
    acc
}

impl Split {
    /// The level's figures against today's `gt` (GT_k), `rel_rmse(a, b)` a's relative
    /// RMSE against the reference b: `measure::metrics::compare(b, a).rel_rmse`, passed
    /// in because the parallax sits above the measures in lib.rs's order.
    pub fn figures(&self, gt: &Planes, rel_rmse: impl Fn(&Planes, &Planes) -> f64) -> SplitFigures {
        let n = self.offsets.len().max(1) as f64;
        SplitFigures {
            level: self.level,
            where_only: rel_rmse(gt, &self.shift),
            which_only: rel_rmse(gt, &self.vis),
            floor: rel_rmse(gt, &self.truth),
            shift_vs_truth: rel_rmse(&self.shift, &self.truth),
            vis_vs_truth: rel_rmse(&self.vis, &self.truth),
            rms_offset: (self.offsets.iter().map(|o| o.length_squared()).sum::<f64>() / n).sqrt(),
            all_hidden: self.all_hidden,
            texels: self.offsets.len(),
        }
    }
}
