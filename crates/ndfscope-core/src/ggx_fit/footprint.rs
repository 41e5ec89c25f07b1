//! A footprint made ready for the search of alpha' on a fixed axis: every term (a texel,
//! or a bin of texels) holds ln O(alpha_x, b_j, theta_x) for each of the table's alpha
//! nodes b_j, so that E at any alpha' costs one exp per term.
//!
//! Up to `BIN_ABOVE` texels every texel is a term and E is the table's objective to
//! rounding. A larger footprint is binned: each texel's weight is shared linearly between
//! the two nearest nodes of u (the table's own angle nodes, 0.02 apart) and the two
//! nearest points of a grid of ln alpha 1/16 of a table step apart (0.0125), and each bin
//! is one term. What the bins change is E with ln O interpolated linearly in O instead of
//! in ln O across one bin: second order in the bin's width, a relative error in O of
//! about (0.02 d ln O / du)^2 / 8 (d ln O / du is at most about 4, the lobes' tails, so
//! about 1e-3 at worst and far less near the lobes' peaks). The fit's test holds the
//! binned search to the direct one on real footprints.

use super::{
    NA, NU, Sample, TAN_HALF_GAP, Table, alpha_index, ln_to_o, overlap_idx, table, tan_half,
};
use glam::Vec3;
use rayon::prelude::*;
use std::cell::RefCell;

/// Footprints of more texels than this are binned.
pub(super) const BIN_ABOVE: usize = 1024;
/// Points of the binning grid of ln alpha per table step.
const ALPHA_SUB: usize = 8;
/// Binning is kept where it makes at most 1 term of this many texels.
const MIN_SHARE: usize = 4;
/// Points of that grid.
const NQ: usize = (NA - 1) * ALPHA_SUB + 1;
/// Texels per chunk of a parallel binning of a large footprint.
const CHUNK: usize = 1 << 16;

/// The terms of E on one axis: [ln O(alpha_x, b_j, theta_x)]_j and the weight, per term.
pub(super) struct Nodes {
    rows: Vec<[f64; NA]>,
    w: Vec<f64>,
}

/// The place of a texel: its alpha's on the table's nodes, its angle's on u's, its weight.
type Place = ((usize, f64), (usize, f64), f64);

impl Nodes {
    pub(super) fn new(footprint: &[Sample], axis: Vec3) -> Self {
        let t = table();
        if footprint.len() <= BIN_ABOVE {
            return Self::direct(t, footprint, axis);
        }
        // One alpha in the whole footprint (a constant roughness): kept exact.
        let first = footprint[0].alpha;
        let one = footprint
            .iter()
            .all(|s| s.alpha.to_bits() == first.to_bits());
        let grid = one.then(|| alpha_index(t, f64::from(first)));
        let bins = if footprint.len() > 2 * CHUNK {
            let parts: Vec<Vec<(u32, f64)>> = footprint
                .par_chunks(CHUNK)
                .map(|c| bin(t, c, axis, grid))
                .collect();
            merge(parts.into_iter().flatten())
        } else {
            bin(t, footprint, axis, grid)
        };
        if bins.len() > footprint.len() / MIN_SHARE {
            return Self::direct(t, footprint, axis);
        }
        let places = bins.into_iter().map(|(key, w)| {
            let (q, k) = (key as usize / NU, key as usize % NU);
            let a = grid.unwrap_or_else(|| {
                let f = q as f64 / ALPHA_SUB as f64;
                let ia = (f.floor() as usize).min(NA - 2);
                (ia, f - ia as f64)
            });
            // The last node of u is the end of the one before.
            let u = if k == NU - 1 { (NU - 2, 1.0) } else { (k, 0.0) };
            (a, u, w)
        });
        Self::of_places(t, places)
    }

    /// Every texel a term.
    fn direct(t: &Table, footprint: &[Sample], axis: Vec3) -> Self {
        let m = axis.as_dvec3();
        let mut memo = (f32::NAN, (0, 0.0));
        let places = footprint.iter().filter_map(|s| {
            let th = tan_half(s.n.as_dvec3(), m).filter(|&th| th < TAN_HALF_GAP)?;
            if s.alpha.to_bits() != memo.0.to_bits() {
                memo = (s.alpha, alpha_index(t, f64::from(s.alpha)));
            }
            Some((memo.1, t.u_index(th), f64::from(s.w)))
        });
        Self::of_places(t, places)
    }

    fn of_places(t: &Table, places: impl Iterator<Item = Place>) -> Self {
        let mut rows = Vec::new();
        let mut w = Vec::new();
        for ((ia, fa), u, wx) in places {
            let mut row = [0.0f64; NA];
            for (da, wa) in [(0, 1.0 - fa), (1, fa)] {
                if wa == 0.0 {
                    continue;
                }
                let (r0, r1, fu) = t.ln_row(ia + da, u);
                for ((o, a), b) in row.iter_mut().zip(r0).zip(r1) {
                    *o += wa * (f64::from(*a) * (1.0 - fu) + f64::from(*b) * fu);
                }
            }
            rows.push(row);
            w.push(wx);
        }
        Nodes { rows, w }
    }

    #[cfg(test)]
    pub(super) fn len(&self) -> usize {
        self.w.len()
    }

    /// E less |f|^2 at alpha' (as `objective`, from the terms).
    pub(super) fn objective(&self, alpha: f32) -> f64 {
        let t = table();
        let (ib, fb) = alpha_index(t, f64::from(alpha));
        let mut cross = 0.0;
        for (row, w) in self.rows.iter().zip(&self.w) {
            cross += w * ln_to_o(row[ib] * (1.0 - fb) + row[ib + 1] * fb);
        }
        overlap_idx(t, (ib, fb), (ib, fb), 0.0) - 2.0 * cross
    }
}

thread_local! {
    /// A dense grid of bins [q][u] (zero between uses) and the bins in use, in the order
    /// first used.
    static GRID: RefCell<(Vec<f64>, Vec<u32>)> = const { RefCell::new((Vec::new(), Vec::new())) };
}

/// Accumulate (key, weight) pairs on the thread's grid and hand back the bins in use (in
/// the order first used: the same for the same input on any number of threads).
fn accumulate(pairs: impl FnOnce(&mut dyn FnMut(usize, f64))) -> Vec<(u32, f64)> {
    GRID.with(|g| {
        let (grid, used) = &mut *g.borrow_mut();
        if grid.is_empty() {
            grid.resize(NQ * NU, 0.0);
        }
        pairs(&mut |key, w| {
            if grid[key] == 0.0 {
                used.push(key as u32);
            }
            grid[key] += w;
        });
        let out = used
            .iter()
            .map(|&key| (key, std::mem::take(&mut grid[key as usize])))
            .filter(|&(_, w)| w != 0.0)
            .collect();
        used.clear();
        out
    })
}

/// The bins of `footprint` on `axis`: on the grid of ln alpha, or where `one` gives the
/// footprint's one alpha, on angle alone.
fn bin(t: &Table, footprint: &[Sample], axis: Vec3, one: Option<(usize, f64)>) -> Vec<(u32, f64)> {
    let m = axis.as_dvec3();
    let (lo, step) = (t.ln_a[0], t.ln_a[1] - t.ln_a[0]);
    let mut memo = (f32::NAN, (0usize, 0.0f64));
    accumulate(|add| {
        for s in footprint {
            let Some(th) = tan_half(s.n.as_dvec3(), m).filter(|&th| th < TAN_HALF_GAP) else {
                continue;
            };
            if one.is_none() && s.alpha.to_bits() != memo.0.to_bits() {
                let a = f64::from(s.alpha).clamp(f64::from(super::ALPHA_MIN), 1.0);
                let f = ((a.ln() - lo) / step * ALPHA_SUB as f64).clamp(0.0, (NQ - 1) as f64);
                let q = (f.floor() as usize).min(NQ - 2);
                memo = (s.alpha, (q, f - q as f64));
            }
            let (q, fq) = memo.1;
            let (k, fu) = t.u_index(th);
            let w = f64::from(s.w);
            for (dq, wq) in [(0, 1.0 - fq), (1, fq)] {
                for (dk, wk) in [(0, 1.0 - fu), (1, fu)] {
                    let ww = w * wq * wk;
                    if ww != 0.0 {
                        add((q + dq) * NU + k + dk, ww);
                    }
                }
            }
        }
    })
}

/// The chunks' bins summed, in order.
fn merge(parts: impl Iterator<Item = (u32, f64)>) -> Vec<(u32, f64)> {
    accumulate(|add| {
        for (key, w) in parts {
            add(key as usize, w);
        }
    })
}
