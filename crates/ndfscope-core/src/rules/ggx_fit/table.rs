//! The overlap table: ln O(a, b, theta) for every pair of 32 alpha nodes (log-spaced over
//! [ALPHA_MIN, 1]), first on each pair's own 96 angles (the quadrature's nodes, crowded
//! towards 0 in sqrt(w)), then read at the 801 angles of u that every pair shares (see the
//! module notes of `ggx_fit`).
//!
//! The table is made a piece at a time, on first use: each pair's quadrature row, and each
//! alpha node's row on the shared angles (which needs that node's pairs with every node).
//! A lookup O(a, b, theta) reads a's rows and b's place among the nodes, so a footprint of
//! one roughness needs the rows of the two nodes around its alpha: 63 of the 528 pairs'
//! quadratures, an eighth of the whole table's cost. [`warm_up_for`] makes the rows for a
//! range of alphas on every core before a bake (made inside the bake's parallel loop, a
//! row is made on one thread while the others that need it wait). Each piece is the same
//! computation whoever makes it and whenever, so the values do not depend on the order of
//! use or the number of threads. ln O at theta = 0 of every pair (what |g|^2 = O(a', a', 0)
//! reads, for any alpha') is made with the table: 528 quadratures.

use super::{ALPHA_MIN, TAN_HALF_GAP, THETA_GAP, overlap_direct, theta_of, w_max};
use rayon::prelude::*;
use std::f64::consts::PI;
use std::sync::OnceLock;

/// Table nodes: alphas, log-spaced over [ALPHA_MIN, 1].
pub(super) const NA: usize = 32;
/// Angle nodes per pair at w = span (k / (NW - 1))^2: ln O is even in theta, flat at 0,
/// so the nodes crowd there.
const NW: usize = 96;
/// ln O below this reads as 0.
pub(super) const LN_FLOOR: f32 = -80.0;

/// Nodes of the angle coordinate every node pair shares, u = asinh(tan(theta / 2) / U_SCALE),
/// uniform on [0, asinh(TAN_HALF_GAP / U_SCALE)] (steps of 0.02).
pub(super) const NU: usize = 801;
/// The joint width of the sharpest pair, 2 ALPHA_MIN: u is that pair's own w.
const U_SCALE: f64 = 2.0 * ALPHA_MIN as f64;

pub(super) struct Table {
    pub(super) ln_a: Vec<f64>,
    /// The node alphas, exp(ln_a).
    a: Vec<f64>,
    /// 1 / w_span of each node pair [ia][ib].
    inv_span: Vec<f64>,
    /// The step of u, and its inverse.
    du: f64,
    inv_du: f64,
    /// ln O of pair (i, j), i <= j, on the pair's quadrature nodes, at [pair_index].
    pairs: Vec<OnceLock<Box<[f32]>>>,
    /// ln O at [iu][ib] of alpha node ia, at [ia]: the pairs' rows read at the shared nodes
    /// of u, so that a lookup finds its angle's place once for all four pairs of alpha
    /// nodes (and a footprint texel once for every alpha', see `footprint`).
    rows: Vec<OnceLock<Box<[f32]>>>,
    /// ln O at theta = 0 of every node pair, [ia][ib] (the rows' first entries).
    at0: Vec<f32>,
}

fn w_span(a: f64, b: f64) -> f64 {
    w_max(a + b)
}

/// The index of node pair (i, j), i <= j, among those pairs.
fn pair_index(i: usize, j: usize) -> usize {
    i * NA - i * (i + 1) / 2 + j
}

/// ln O by the quadrature, at the table's floor where O vanishes.
fn ln_direct(a: f64, b: f64, theta: f64) -> f32 {
    let o = overlap_direct(a, b, theta);
    if o > 0.0 {
        (o.ln() as f32).max(LN_FLOOR)
    } else {
        LN_FLOOR
    }
}

/// Make the rows of every alpha node now, on every core.
pub fn warm_up() {
    warm_up_for(ALPHA_MIN, 1.0);
}

/// Make the rows that lookups of footprint alphas in [lo, hi] read (the nodes around
/// them), on every core: what a bake calls before its parallel loop.
pub fn warm_up_for(lo: f32, hi: f32) {
    let t = table();
    let (lo, hi) = (lo.min(hi), lo.max(hi));
    let first = alpha_index(t, f64::from(lo)).0;
    let last = (alpha_index(t, f64::from(hi)).0 + 1).min(NA - 1);
    // Each pair once: (i, j) with j >= i, or j below the range.
    let need: Vec<(usize, usize)> = (first..=last)
        .flat_map(|i| {
            (0..NA)
                .filter(move |&j| j >= i || j < first)
                .map(move |j| (i, j))
        })
        .collect();
    need.par_iter().for_each(|&(i, j)| {
        t.pair(i, j);
    });
    (first..=last).into_par_iter().for_each(|i| {
        t.row(i);
    });
}

pub(super) fn table() -> &'static Table {
    static T: OnceLock<Table> = OnceLock::new();
    T.get_or_init(|| {
        let lo = (ALPHA_MIN as f64).ln();
        let ln_a: Vec<f64> = (0..NA)
            .map(|i| lo * (1.0 - i as f64 / (NA - 1) as f64))
            .collect();
        let a: Vec<f64> = ln_a.iter().map(|l| l.exp()).collect();
        let inv_span = (0..NA * NA)
            .map(|ij| 1.0 / w_span(a[ij / NA], a[ij % NA]))
            .collect();
        let du = (TAN_HALF_GAP / U_SCALE).asinh() / (NU - 1) as f64;
        let pair_list: Vec<(usize, usize)> =
            (0..NA).flat_map(|i| (i..NA).map(move |j| (i, j))).collect();
        // theta = 0 is the first node of every pair's row (w = 0).
        let zero: Vec<f32> = pair_list
            .par_iter()
            .map(|&(i, j)| ln_direct(a[i], a[j], 0.0))
            .collect();
        let mut at0 = vec![LN_FLOOR; NA * NA];
        for (&(i, j), v) in pair_list.iter().zip(&zero) {
            at0[i * NA + j] = *v;
            at0[j * NA + i] = *v;
        }
        Table {
            ln_a,
            a,
            inv_span,
            du,
            inv_du: 1.0 / du,
            pairs: (0..pair_list.len()).map(|_| OnceLock::new()).collect(),
            rows: (0..NA).map(|_| OnceLock::new()).collect(),
            at0,
        }
    })
}

impl Table {
    /// The quadrature row of node pair (i, j), either order (made on first use).
    fn pair(&self, i: usize, j: usize) -> &[f32] {
        let (i, j) = (i.min(j), i.max(j));
        self.pairs[pair_index(i, j)].get_or_init(|| {
            let (a, b) = (self.a[i], self.a[j]);
            let span = w_span(a, b);
            (0..NW)
                .map(|k| {
                    let w = span * (k as f64 / (NW - 1) as f64).powi(2);
                    ln_direct(a, b, theta_of(w, a + b).min(PI - THETA_GAP))
                })
                .collect()
        })
    }

    /// The row of alpha node i on the shared angles, [iu][ib] (made on first use).
    fn row(&self, i: usize) -> &[f32] {
        self.rows[i].get_or_init(|| {
            (0..NU)
                .flat_map(|k| {
                    let tan_half = (U_SCALE * (k as f64 * self.du).sinh()).min(TAN_HALF_GAP);
                    (0..NA).map(move |j| self.row_ln(i, j, tan_half) as f32)
                })
                .collect()
        })
    }

    /// ln O of node pair (i, j) at tan(theta / 2), linear in sqrt(w) on the pair's own
    /// quadrature nodes (what the rows are read from).
    pub(super) fn row_ln(&self, i: usize, j: usize, tan_half: f64) -> f64 {
        let w = (tan_half / (self.a[i] + self.a[j])).asinh();
        let f =
            ((w * self.inv_span[i * NA + j]).sqrt() * (NW - 1) as f64).clamp(0.0, (NW - 1) as f64);
        let k = (f.floor() as usize).min(NW - 2);
        let fk = f - k as f64;
        let row = self.pair(i, j);
        f64::from(row[k]) * (1.0 - fk) + f64::from(row[k + 1]) * fk
    }

    /// The place of tan(theta / 2) on the nodes of u: (node, fraction).
    pub(super) fn u_index(&self, tan_half: f64) -> (usize, f64) {
        // asinh(x) = ln(x + sqrt(x^2 + 1)) for x >= 0 (what u needs is absolute accuracy).
        let x = tan_half / U_SCALE;
        let f = ((x + (x * x + 1.0).sqrt()).ln() * self.inv_du).clamp(0.0, (NU - 1) as f64);
        // f >= 0: truncation is the floor.
        let k = (f as usize).min(NU - 2);
        (k, f - k as f64)
    }

    /// ln O at alpha node i, angle place (k, fu), for every alpha node j: [ln O(i, j)].
    pub(super) fn ln_row(&self, i: usize, (k, fu): (usize, f64)) -> (&[f32], &[f32], f64) {
        let r = &self.row(i)[k * NA..][..2 * NA];
        (&r[..NA], &r[NA..], fu)
    }

    /// ln O(a, b, 0) from the alphas' table coordinates, bilinear in the nodes' first
    /// entries (for any pair, without making the rows).
    #[inline]
    pub(super) fn ln_o_at0(&self, (ia, fa): (usize, f64), (ib, fb): (usize, f64)) -> f64 {
        let at = |i: usize, j: usize| f64::from(self.at0[i * NA + j]);
        (1.0 - fa) * ((1.0 - fb) * at(ia, ib) + fb * at(ia, ib + 1))
            + fa * ((1.0 - fb) * at(ia + 1, ib) + fb * at(ia + 1, ib + 1))
    }
}

/// Fractional index of alpha on the table's nodes, clamped.
pub(super) fn alpha_index(t: &Table, a: f64) -> (usize, f64) {
    ln_alpha_index(t, a.max(ALPHA_MIN as f64).min(1.0).ln())
}

/// Fractional index of ln alpha on the table's nodes, clamped.
pub(super) fn ln_alpha_index(t: &Table, ln_a: f64) -> (usize, f64) {
    let lo = t.ln_a[0];
    let step = t.ln_a[1] - t.ln_a[0];
    let f = ((ln_a - lo) / step).clamp(0.0, (NA - 1) as f64);
    let i = (f as usize).min(NA - 2);
    (i, f - i as f64)
}
