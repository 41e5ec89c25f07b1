//! A footprint made ready for the search of alpha' on a fixed axis: every term (a texel,
//! or a bin of texels) holds ln O(alpha_x, b_j, theta_x) for each of the table's alpha
//! nodes b_j, so that E at any alpha' costs one exp per term.
//!
//! Up to `BIN_ABOVE` texels every texel is a term and E is the table's objective to
//! rounding. A larger footprint is binned: each texel's weight is shared linearly between
//! the two nearest nodes of u (the table's own angle nodes, 0.02 apart) and, unless the
//! footprint has one alpha, the two nearest points of a grid of ln alpha 1/8 of a table
//! step apart (0.025); each bin is one term. Where that makes more than one term of
//! `MIN_SHARE` texels (alphas spread over many bins in a small footprint) every texel is a
//! term after all. What the bins change is O interpolated linearly in O instead of in
//! ln O across one bin: second order in the bin's width, a relative error in O of at most
//! (0.02 d ln O / du)^2 / 8 + (0.025 d ln O / d ln a)^2 / 8 (|d ln O / du| is at most about
//! 4, in the lobes' tails, |d ln O / d ln a| about 2: under 1e-3, and far less near the
//! lobes' peaks, where the sums live). The fit's test holds the result to the search as
//! it was on real footprints.

use super::table::{LN_FLOOR, NA, NU, Table, alpha_index, ln_alpha_index, table};
use super::{Sample, TAN_HALF_GAP, tan_half};
use glam::Vec3;
use rayon::prelude::*;
use std::cell::RefCell;

/// Footprints of more texels than this are binned.
pub(super) const BIN_ABOVE: usize = 256;
/// Points of the binning grid of ln alpha per table step.
const ALPHA_SUB: usize = 8;
/// Binning is kept where it makes at most 1 term of this many texels.
const MIN_SHARE: usize = 2;
/// Points of that grid.
const NQ: usize = (NA - 1) * ALPHA_SUB + 1;
/// Texels per chunk of a parallel binning of a large footprint.
const CHUNK: usize = 1 << 16;

/// The terms of E on one axis: ln O(alpha_x, b_j, theta_x) at [j][x] (each node's column
/// contiguous, as an evaluation reads two of them), and the weights.
pub(super) struct Nodes {
    cols: Vec<f64>,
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

    /// Each term's row over the alpha nodes made whole first, then written into the
    /// columns: summing into the columns directly (a stride of the term count) is slower
    /// where a footprint has hundreds of terms (measured: 0.9 s against 0.55 s at the
    /// brick's level 4).
    fn of_places(t: &Table, places: impl Iterator<Item = Place>) -> Self {
        let mut rows: Vec<[f64; NA]> = Vec::new();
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
        let n = w.len();
        let mut cols = vec![0.0; NA * n];
        for (x, row) in rows.iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                cols[j * n + x] = *v;
            }
        }
        Nodes { cols, w }
    }

    #[cfg(test)]
    pub(super) fn len(&self) -> usize {
        self.w.len()
    }

    /// E less |f|^2 at alpha' = exp(ln_alpha) (clamped to the table's range), as
    /// `objective` gives it, from the terms.
    pub(super) fn objective_ln(&self, ln_alpha: f64) -> f64 {
        let t = table();
        self.objective_at(t, ln_alpha_index(t, ln_alpha))
    }

    fn objective_at(&self, t: &Table, (ib, fb): (usize, f64)) -> f64 {
        let n = self.w.len();
        let (c0, c1) = (&self.cols[ib * n..][..n], &self.cols[(ib + 1) * n..][..n]);
        let cross = cross_sum(c0, c1, &self.w, fb);
        // |g|^2 = O(alpha', alpha', 0).
        o_of_ln(t.ln_o_at0((ib, fb), (ib, fb))) - 2.0 * cross
    }
}

/// sum_x w_x O_x, O_x = exp of ln O interpolated between two alpha nodes' columns at `fb`
/// (each exp by [`o_of_ln`]'s operations in order), term x summed in lane x mod 4 and the
/// four lanes in a fixed order. Four f64 lanes wide where the CPU has AVX2: the same
/// operations, so the same bits, on either path.
pub(super) fn cross_sum(c0: &[f64], c1: &[f64], w: &[f64], fb: f64) -> f64 {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, checked just above.
        return unsafe { cross_sum_avx2(c0, c1, w, fb) };
    }
    cross_body(c0, c1, w, fb)
}

/// [`cross_body`] by AVX2 instructions: the same operations on the same lanes (a multiply
/// and an add where the scalar path has them, never fused), so the same bits.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn cross_sum_avx2(c0: &[f64], c1: &[f64], w: &[f64], fb: f64) -> f64 {
    use std::arch::x86_64::*;
    let n = w.len().min(c0.len()).min(c1.len());
    let full = n / 4 * 4;
    let floor_s = f64::from(LN_FLOOR) + 1.0;
    let (ga, gb) = (_mm256_set1_pd(1.0 - fb), _mm256_set1_pd(fb));
    let floor = _mm256_set1_pd(floor_s);
    let (log2e, shift) = (_mm256_set1_pd(EXP_LOG2E), _mm256_set1_pd(EXP_SHIFT));
    let (hi, lo) = (_mm256_set1_pd(EXP_LN2_HI), _mm256_set1_pd(EXP_LN2_LO));
    let bias = _mm256_set1_epi64x(1023);
    let mut acc = _mm256_setzero_pd();
    let mut x = 0;
    while x < full {
        // SAFETY: x + 4 <= full <= the length of each slice.
        let (a, b, ww) = unsafe {
            (
                _mm256_loadu_pd(c0.as_ptr().add(x)),
                _mm256_loadu_pd(c1.as_ptr().add(x)),
                _mm256_loadu_pd(w.as_ptr().add(x)),
            )
        };
        let v = _mm256_add_pd(_mm256_mul_pd(a, ga), _mm256_mul_pd(b, gb));
        // f64::max(v, floor): floor where v is NaN (maxpd returns its second operand then).
        let xv = _mm256_max_pd(v, floor);
        let shifted = _mm256_add_pd(_mm256_mul_pd(xv, log2e), shift);
        let k = _mm256_sub_pd(shifted, shift);
        let r = _mm256_sub_pd(
            _mm256_sub_pd(xv, _mm256_mul_pd(k, hi)),
            _mm256_mul_pd(k, lo),
        );
        // exp_poly's tree.
        let c = |i: usize| _mm256_set1_pd(EXP_C[i]);
        let lin = |i: usize| _mm256_add_pd(c(i), _mm256_mul_pd(c(i + 1), r));
        let r2 = _mm256_mul_pd(r, r);
        let r4 = _mm256_mul_pd(r2, r2);
        let r8 = _mm256_mul_pd(r4, r4);
        let s0 = _mm256_add_pd(lin(0), _mm256_mul_pd(lin(2), r2));
        let s1 = _mm256_add_pd(lin(4), _mm256_mul_pd(lin(6), r2));
        let s2 = _mm256_add_pd(lin(8), _mm256_mul_pd(c(10), r2));
        let t0 = _mm256_add_pd(s0, _mm256_mul_pd(s1, r4));
        let p = _mm256_add_pd(t0, _mm256_mul_pd(s2, r8));
        let bits = _mm256_slli_epi64::<52>(_mm256_add_epi64(_mm256_castpd_si256(shifted), bias));
        let e = _mm256_mul_pd(p, _mm256_castsi256_pd(bits));
        // 0 where v <= floor (ordered: a NaN v keeps e, as the scalar path's `if` does).
        let low = _mm256_cmp_pd::<_CMP_LE_OQ>(v, floor);
        let e = _mm256_andnot_pd(low, e);
        acc = _mm256_add_pd(acc, _mm256_mul_pd(ww, e));
        x += 4;
    }
    let mut lanes = [0.0f64; 4];
    // SAFETY: lanes holds four f64.
    unsafe { _mm256_storeu_pd(lanes.as_mut_ptr(), acc) };
    for (l, i) in (full..n).enumerate() {
        lanes[l] += w[i] * o_of_ln(c0[i] * (1.0 - fb) + c1[i] * fb);
    }
    (lanes[0] + lanes[1]) + (lanes[2] + lanes[3])
}

/// [`cross_sum`] without AVX2: term x in lane x mod 4, the lanes summed in a fixed order.
pub(super) fn cross_body(c0: &[f64], c1: &[f64], w: &[f64], fb: f64) -> f64 {
    let n = w.len().min(c0.len()).min(c1.len());
    let mut lanes = [0.0f64; 4];
    for i in 0..n {
        lanes[i % 4] += w[i] * o_of_ln(c0[i] * (1.0 - fb) + c1[i] * fb);
    }
    (lanes[0] + lanes[1]) + (lanes[2] + lanes[3])
}

const EXP_LOG2E: f64 = std::f64::consts::LOG2_E;
const EXP_LN2_HI: f64 = 6.931_471_803_691_238e-1;
const EXP_LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
/// Round to nearest by the 1.5 * 2^52 shift (|v| is far below 2^51 here).
const EXP_SHIFT: f64 = 6_755_399_441_055_744.0;
/// Taylor coefficients of exp, 1/i! for i = 0 to 10.
const EXP_C: [f64; 11] = [
    1.0,
    1.0,
    0.5,
    1.0 / 6.0,
    1.0 / 24.0,
    1.0 / 120.0,
    1.0 / 720.0,
    1.0 / 5040.0,
    1.0 / 40_320.0,
    1.0 / 362_880.0,
    1.0 / 3_628_800.0,
];

/// sum_i EXP_C[i] r^i by Estrin's tree (pairs, then r^2, r^4 and r^8): eight operations
/// deep where Horner's rule is twenty, so four lanes' exps overlap in the pipeline.
#[inline(always)]
fn exp_poly(r: f64) -> f64 {
    let lin = |i: usize| EXP_C[i] + EXP_C[i + 1] * r;
    let r2 = r * r;
    let r4 = r2 * r2;
    let r8 = r4 * r4;
    let s0 = lin(0) + lin(2) * r2;
    let s1 = lin(4) + lin(6) * r2;
    let s2 = lin(8) + EXP_C[10] * r2;
    let t0 = s0 + s1 * r4;
    t0 + s2 * r8
}

/// O from an interpolated ln O, as `ln_to_o` (0 at the table's floor), with exp by a
/// polynomial: exp(x) = 2^k exp(r), |r| <= ln 2 / 2, Taylor to r^10 (relative error under
/// 3e-13, smooth in x; inlined, with no call to the library's exp).
pub(super) fn o_of_ln(v: f64) -> f64 {
    let floor = f64::from(LN_FLOOR) + 1.0;
    let x = v.max(floor);
    let shifted = x * EXP_LOG2E + EXP_SHIFT;
    let k = shifted - EXP_SHIFT;
    let r = (x - k * EXP_LN2_HI) - k * EXP_LN2_LO;
    let p = exp_poly(r);
    // 2^k: k is the low bits of the shifted value (its low 12 bits hold k mod 4096).
    let scale = f64::from_bits(shifted.to_bits().wrapping_add(1023) << 52);
    if v <= floor { 0.0 } else { p * scale }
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
