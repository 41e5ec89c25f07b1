//! The single GGX lobe closest to a footprint's exact lobe (MATH.md, "The engines'
//! roughness rules", `fit`): the floor of any single-lobe roughness map.
//!
//! A level-k texel's exact specular lobe is f(h) = sum_x w_x k_{alpha_x}(n_x . h) over the
//! level-0 texels x of its footprint (weights of R_k, summing to 1). The fit is the lobe
//! g(h) = k_{alpha'}(n' . h) that minimises the L2 distance over the sphere
//!
//!   E(n', alpha') = |f|^2 - 2 <f, g> + |g|^2,
//!   <f, g> = sum_x w_x O(alpha_x, alpha', n_x . n'),   |g|^2 = O(alpha', alpha', 1),
//!
//! with O(a, b, c) the overlap integral of two GGX lobes whose axes have cosine c. |f|^2
//! does not depend on the fit and is left out of the search. O depends on three numbers
//! only, so it is tabulated (`table`: a row of alpha nodes at a time, on first use; the
//! whole table is about a second on two cores, the rows a map of one roughness reads an
//! eighth of that): for each
//! pair of 32 alpha nodes (log-spaced over [0.002, 1]) on 96 angles crowded towards 0 in
//! sqrt(w), w = asinh(tan(theta / 2) / (a + b)), the angle scaled by the lobes' joint width
//! (GGX near its peak falls off as a^2 / (a^2 + theta^2)^2, Cauchy-like, so widths add).
//! Those rows are then read (linearly in sqrt(w)) at 801 angles shared by every pair,
//! u = asinh(tan(theta / 2) / 0.004) from 0 to the antipode in steps of 0.02, and O is read
//! by trilinear interpolation of ln O in ln a, ln b and u: an angle finds its place once
//! for all four pairs of nodes. The table's accuracy against a direct quadrature is tested
//! (under 2% relative where O is above 1e-3 of its peak).
//!
//! Each table entry is a quadrature on two polar grids, one around each lobe's axis, graded
//! by that lobe's alpha; a smooth partition of unity (each lobe's share of k_a + k_b) hands
//! every direction to the grid that resolves it, so a sharp lobe far from the other one is
//! integrated where it is sharp.
//!
//! By default the axis is the mean normal, n' = n_A = normalize(R_k n): every engine keeps
//! the linear normal MIP and writes only a roughness MIP, so this is the floor of that
//! roughness map, the number each rule is measured against. [`refine_axis`] frees the
//! axis too (MATH.md's (n', alpha'), the floor of any single GGX lobe): it lowers the L2
//! error on skewed footprints, but the objective is then multimodal (a lobe per facet),
//! and the fitted axis can jump between a map and its green-flipped copy, whose normals
//! differ by an f32 rounding: a choice the user makes (`fit_axis`).
//!
//! On the mean normal alpha' is searched in ln alpha: the best of the candidates (the
//! texel's alphas widened by 0, 1/2, 1 and 2 times 1/kappa, the rules' results the caller
//! passes, and a log grid of 12 alphas over [0.002, 1]; each distinct value once), then
//! 16 golden sections on one grid step either side (ln alpha to 5e-4): about 37
//! evaluations of E. (Brent's parabolas take half as many steps but, where the bracket
//! holds two minima, may end in the other one: 0.1% of a map's texels, up to 15% apart.) The axis being fixed, each footprint texel's ln O
//! at every alpha node is found once (`footprint`), and each evaluation is then one exp per
//! term (a polynomial, four terms at a time on AVX2 lanes, the same bits as one at a
//! time). A term is a texel; a footprint of more than 256 texels is binned in angle on the
//! table's nodes of u (and, where its alphas differ, on a grid of ln alpha 0.025 apart),
//! the binning kept where it makes at most one term of two texels: a few hundred terms
//! for any footprint at one roughness. The test holds the result to the search as it was
//! (20 golden sections, direct sums over every texel, the table read on each pair's own
//! angles) on real footprints of the 2048² brick, levels 1 to 8: alpha' within 0.5%, the
//! L2 error |f - g|^2 within 0.1% of the old search's. Over every texel of levels 1 to 9
//! of the brick's top-left 512² (at roughness 0.3, and under a roughness map) alpha'
//! differs from the old search's by 0.07% at the 99th percentile and 0.37% at worst.

use crate::lobes::ggx::ALPHA_MIN;
use crate::lobes::quadrature::gauss_legendre;
use crate::rules::engine_rules::inv_kappa_from_length;
use glam::{DVec3, Vec3};
use rayon::prelude::*;
use std::f64::consts::PI;
use std::sync::OnceLock;

mod footprint;
mod table;
use footprint::Nodes;
use table::{LN_FLOOR, Table, alpha_index, table};
pub use table::{warm_up, warm_up_for};

/// k_a(t) = D_a(t) t for t > 0 (MATH.md), in f64.
fn lobe(t: f64, a: f64) -> f64 {
    if t <= 0.0 {
        return 0.0;
    }
    let a2 = a * a;
    let q = (a2 - 1.0) * t * t + 1.0;
    a2 / (PI * q * q) * t
}

/// Angles beyond pi - THETA_GAP are treated as opposite (O = 0 there to the table).
const THETA_GAP: f64 = 1e-4;
/// tan((pi - THETA_GAP) / 2).
const TAN_HALF_GAP: f64 = 1.0 / (0.5 * THETA_GAP);

/// The polar angle of grid coordinate w around a lobe of scale s: theta = 2 atan(s sinh w).
fn theta_of(w: f64, s: f64) -> f64 {
    2.0 * (s * w.sinh()).atan()
}

fn w_max(s: f64) -> f64 {
    ((0.5 * (PI - THETA_GAP)).tan() / s).asinh()
}

/// Quadrature of `f(h)` over the hemisphere around +z (f must vanish beyond it, as every
/// integrand here carries the centred lobe, zero past its horizon) on a polar grid graded
/// by `s`, using the symmetry f(x, y, z) = f(x, -y, z) (the other axis lies in the xz
/// plane). Ending at the horizon keeps the lobe's kink there off the nodes' interiors.
fn polar_grid_integral(
    s: f64,
    segs: usize,
    nodes: usize,
    phis: usize,
    f: impl Fn(DVec3) -> f64,
) -> f64 {
    let (gx, gw) = gauss_legendre(nodes);
    // The ring's directions (the same on every ring), each with its trapezoid weight.
    let ring_dirs: Vec<(f64, f64, f64)> = (0..=phis)
        .map(|j| {
            let phi = PI * j as f64 / phis as f64;
            let wt = if j == 0 || j == phis { 0.5 } else { 1.0 };
            (phi.cos(), phi.sin(), wt)
        })
        .collect();
    // theta = pi / 2 where s sinh w = 1.
    let wm = (1.0 / s).asinh();
    let dw = wm / segs as f64;
    let mut total = 0.0;
    for seg in 0..segs {
        let mid = (seg as f64 + 0.5) * dw;
        for (xi, wi) in gx.iter().zip(&gw) {
            let w = mid + 0.5 * dw * xi;
            let th = theta_of(w, s);
            // dtheta/dw = 2 s cosh w / (1 + s^2 sinh^2 w)
            let sw = s * w.sinh();
            let dth = 2.0 * s * w.cosh() / (1.0 + sw * sw);
            let (st, ct) = th.sin_cos();
            let mut ring = 0.0;
            // Trapezoid on [0, pi] with half-weight ends (the periodic rule, halved).
            for &(cp, sp, wt) in &ring_dirs {
                ring += wt * f(DVec3::new(st * cp, st * sp, ct));
            }
            ring *= 2.0 * PI / phis as f64;
            total += ring * st * dth * 0.5 * dw * wi;
        }
    }
    total
}

/// O(a, b, theta) = int k_a(n1 . h) k_b(n2 . h) dh, the axes theta apart, by quadrature
/// (two grids and a partition of unity; see the module notes).
pub fn overlap_direct(a: f64, b: f64, theta: f64) -> f64 {
    let (segs, nodes, phis) = TABLE_GRID;
    overlap_direct_with(a, b, theta, segs, nodes, phis)
}

fn overlap_direct_with(a: f64, b: f64, theta: f64, segs: usize, nodes: usize, phis: usize) -> f64 {
    let (st, ct) = theta.sin_cos();
    // Grid 1 around n1 = z; n2 = (sin theta, 0, cos theta).
    let n2 = DVec3::new(st, 0.0, ct);
    let part = |ka: f64, kb: f64, mine: f64| {
        let s = ka + kb;
        if s > 0.0 { ka * kb * mine / s } else { 0.0 }
    };
    let g1 = polar_grid_integral(a, segs, nodes, phis, |h| {
        let ka = lobe(h.z, a);
        let kb = lobe(n2.dot(h), b);
        part(ka, kb, ka)
    });
    // Grid 2 around n2, written in a frame where n2 = z and n1 = (-sin theta, 0, cos theta).
    let n1 = DVec3::new(-st, 0.0, ct);
    let g2 = polar_grid_integral(b, segs, nodes, phis, |h| {
        let kb = lobe(h.z, b);
        let ka = lobe(n1.dot(h), a);
        part(ka, kb, kb)
    });
    g1 + g2
}

/// The quadrature of the table's entries (segments in w, nodes per segment, angles over
/// half a turn): within 1e-4 relative of a grid twice as fine (tested).
const TABLE_GRID: (usize, usize, usize) = (16, 6, 32);

/// The angle between two unit vectors, accurate near 0 (atan2 of the cross and dot
/// products in f64; acos of an f32 dot product loses small angles).
fn angle(p: Vec3, q: Vec3) -> f64 {
    let (p, q) = (p.as_dvec3(), q.as_dvec3());
    p.cross(q).length().atan2(p.dot(q))
}

/// O(a, b, theta) of lobes with unit axes p and q, by the table.
pub fn overlap(a: f32, b: f32, p: Vec3, q: Vec3) -> f64 {
    overlap_at(a, b, angle(p, q))
}

/// O(a, b, theta) by the table (trilinear in ln a, ln b, w; ln O interpolated).
pub fn overlap_at(a: f32, b: f32, theta: f64) -> f64 {
    if theta >= PI - THETA_GAP {
        return 0.0;
    }
    overlap_tan(f64::from(a), f64::from(b), (0.5 * theta).tan())
}

/// O by the table from tan(theta / 2) (theta below pi - THETA_GAP).
fn overlap_tan(a: f64, b: f64, tan_half: f64) -> f64 {
    let t = table();
    overlap_idx(t, alpha_index(t, a), alpha_index(t, b), tan_half)
}

/// O by the table from the alphas' table coordinates and tan(theta / 2): bilinear in the
/// alphas' nodes, each node pair's ln O linear in u.
fn overlap_idx(t: &Table, (ia, fa): (usize, f64), (ib, fb): (usize, f64), tan_half: f64) -> f64 {
    if tan_half >= TAN_HALF_GAP {
        return 0.0;
    }
    if tan_half == 0.0 {
        return ln_to_o(t.ln_o_at0((ia, fa), (ib, fb)));
    }
    let u = t.u_index(tan_half);
    let mut acc = 0.0f64;
    for (da, wa) in [(0, 1.0 - fa), (1, fa)] {
        if wa == 0.0 {
            continue;
        }
        let (r0, r1, fu) = t.ln_row(ia + da, u);
        for (db, wb) in [(0, 1.0 - fb), (1, fb)] {
            if wb == 0.0 {
                continue;
            }
            let j = ib + db;
            acc += wa * wb * (f64::from(r0[j]) * (1.0 - fu) + f64::from(r1[j]) * fu);
        }
    }
    ln_to_o(acc)
}

/// O from an interpolated ln O (0 at the floor).
fn ln_to_o(v: f64) -> f64 {
    if v <= f64::from(LN_FLOOR) + 1.0 {
        0.0
    } else {
        v.exp()
    }
}

/// One level-0 texel of a footprint: its unit normal, its GGX alpha, its weight.
#[derive(Clone, Copy, Debug)]
pub struct Sample {
    pub n: Vec3,
    pub alpha: f32,
    pub w: f32,
}

/// E(n', alpha') less |f|^2: |g|^2 - 2 <f, g>.
pub fn objective(footprint: &[Sample], n: Vec3, alpha: f32) -> f64 {
    let mut cross = 0.0;
    for s in footprint {
        cross += f64::from(s.w) * overlap(s.alpha, alpha, s.n, n);
    }
    overlap_at(alpha, alpha, 0.0) - 2.0 * cross
}

/// Texels per chunk of a parallel sum over a large footprint.
const CHUNK: usize = 4096;

/// The sum of `part` over 0..len: large footprints (the top levels) in fixed chunks on
/// every core, summed in order, so that the result does not depend on the number of
/// threads.
fn chunked_sum(len: usize, part: impl Fn(std::ops::Range<usize>) -> f64 + Sync) -> f64 {
    if len > 2 * CHUNK {
        let parts: Vec<f64> = (0..len.div_ceil(CHUNK))
            .into_par_iter()
            .map(|c| part(c * CHUNK..((c + 1) * CHUNK).min(len)))
            .collect();
        parts.iter().sum()
    } else {
        part(0..len)
    }
}

/// tan(theta / 2) of two unit vectors, |p x q| / (1 + p . q); None for opposite ones
/// (which do not overlap).
fn tan_half(p: DVec3, q: DVec3) -> Option<f64> {
    let c = 1.0 + p.dot(q);
    (c > 1e-12).then(|| p.cross(q).length() / c)
}

/// |f|^2 = sum_x sum_y w_x w_y O(alpha_x, alpha_y, n_x . n_y): quadratic in the footprint
/// (each pair once; the table's alpha coordinates of each texel once).
pub fn self_norm(footprint: &[Sample]) -> f64 {
    let t = table();
    let f = Free::new(footprint);
    let mut total = 0.0;
    for i in 0..f.n.len() {
        let mut row = 0.0;
        for j in i + 1..f.n.len() {
            if let Some(th) = tan_half(f.n[i], f.n[j]) {
                row += f.w[j] * overlap_idx(t, f.idx[i], f.idx[j], th);
            }
        }
        total += f.w[i] * (2.0 * row + f.w[i] * overlap_idx(t, f.idx[i], f.idx[i], 0.0));
    }
    total
}

/// The fitted lobe of a footprint (weights summing to 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fit {
    pub n: Vec3,
    pub alpha: f32,
}

/// The single GGX lobe nearest the footprint's lobe in L2 (a local search around the
/// mean normal; see the module notes). `extra` are more candidates to start from (e.g.
/// the engines' rules at the mean normal): the result is never worse than any of them.
pub fn fit(footprint: &[Sample], extra: &[f32]) -> Fit {
    let mean: Vec3 = footprint.iter().map(|s| s.n * s.w).sum();
    let total: f32 = footprint.iter().map(|s| s.w).sum();
    let r = (mean.length() / total.max(1e-30)).min(1.0);
    let n_a = mean.normalize_or(Vec3::Z);
    let mean_a2: f32 = footprint
        .iter()
        .map(|s| s.w * s.alpha * s.alpha)
        .sum::<f32>()
        / total.max(1e-30);
    let ik = inv_kappa_from_length(r).min(1e6);
    let clamp_a = |a: f32| a.clamp(ALPHA_MIN, 1.0);
    // Each candidate clamped, with its ln alpha.
    let with_ln = |a: f32| {
        let a = clamp_a(a);
        (a, f64::from(a).ln())
    };
    let mut cands: Vec<(f32, f64)> = [
        mean_a2.sqrt(),
        (mean_a2 + ik).sqrt(),
        (mean_a2 + 2.0 * ik).sqrt(),
        (mean_a2 + 0.5 * ik).sqrt(),
    ]
    .into_iter()
    .chain(extra.iter().copied())
    .map(with_ln)
    .collect();
    // The axis is fixed: each texel's part of E at every alpha node once.
    let nodes = Nodes::new(footprint, n_a);
    // A log grid of alphas as well, so the search starts in the right basin.
    static GRID: OnceLock<Vec<(f32, f64)>> = OnceLock::new();
    let grid = GRID.get_or_init(|| {
        (0..12)
            .map(|i| with_ln(ALPHA_MIN.powf(1.0 - i as f32 / 11.0)))
            .collect()
    });
    cands.extend_from_slice(grid);
    let (mut best_a, mut best_ln) = cands[0];
    let mut best_e = f64::INFINITY;
    for (n, &(a, ln_a)) in cands.iter().enumerate() {
        if cands[..n].iter().any(|&(b, _)| b == a) {
            continue;
        }
        let v = nodes.objective_ln(ln_a);
        if v < best_e {
            (best_e, best_a, best_ln) = (v, a, ln_a);
        }
    }
    // ln alpha by golden sections on a bracket of one grid step either side.
    let e = |t: f64| nodes.objective_ln(t);
    let step = (1.0 / f64::from(ALPHA_MIN)).ln() / 11.0;
    let (t, ft) = golden(&e, best_ln, step, GOLDEN_STEPS);
    let alpha = if ft <= best_e {
        clamp_a(t.exp() as f32)
    } else {
        best_a
    };
    Fit { n: n_a, alpha }
}

/// Golden sections of ln alpha' on the mean normal: the bracket of 1.13 shrinks to 5e-4
/// (the 20 the search once took, to 8e-5, change alpha' by under 3e-4; fewer can pick
/// another minimum where the bracket holds two).
const GOLDEN_STEPS: usize = 16;

/// A footprint made ready for objectives on any axis: f64 normals, each texel's table
/// coordinates of its alpha, tan(theta / 2) from the cross and dot products.
struct Free {
    n: Vec<DVec3>,
    idx: Vec<(usize, f64)>,
    w: Vec<f64>,
}

impl Free {
    fn new(footprint: &[Sample]) -> Self {
        let t = table();
        Free {
            n: footprint.iter().map(|s| s.n.as_dvec3()).collect(),
            idx: footprint
                .iter()
                .map(|s| alpha_index(t, f64::from(s.alpha)))
                .collect(),
            w: footprint.iter().map(|s| f64::from(s.w)).collect(),
        }
    }

    /// [`objective`] (to rounding).
    fn objective(&self, axis: Vec3, alpha: f32) -> f64 {
        let t = table();
        let ia = alpha_index(t, f64::from(alpha));
        let m = axis.as_dvec3();
        let cross = chunked_sum(self.n.len(), |r| {
            r.filter_map(|i| {
                tan_half(self.n[i], m).map(|th| self.w[i] * overlap_idx(t, self.idx[i], ia, th))
            })
            .sum()
        });
        overlap_idx(t, ia, ia, 0.0) - 2.0 * cross
    }
}

/// Rounds of [`refine_axis`], and golden-section steps per coordinate and round.
const AXIS_ROUNDS: usize = 3;
const AXIS_STEPS: usize = 10;

/// The free-axis fit: from `start` (the fit on a fixed axis), coordinate golden sections
/// of the axis in its tangent plane (two coordinates) and of ln alpha, the brackets halved
/// each round. A step is kept only where it lowers E, so the result is never worse than
/// `start`. The first bracket of the axis is the footprint's angular spread about the
/// start (at least alpha'): a local search, which finds the basin the mean normal lies
/// in (where the facets are far apart and sharp the best lobe may sit on one of them: a
/// minimum this search may or may not reach; either way it is at most `start`'s error).
/// About 3 x 3 x 12 evaluations of E, on at most about `AXIS_SEARCH` of the footprint's
/// texels (then 12 on the whole footprint).
pub fn refine_axis(footprint: &[Sample], start: Fit) -> Fit {
    let sub = search_subset(footprint);
    let found = search_axis(&sub, start);
    if sub.len() == footprint.len() {
        return found;
    }
    // Searched on a subset: alpha' polished on the whole footprint at the axis found, and
    // kept only where the whole footprint's error is below the start's.
    let full = Free::new(footprint);
    let clamp_a = |t: f64| (t.exp() as f32).clamp(ALPHA_MIN, 1.0);
    let e_start = full.objective(start.n, start.alpha);
    let (la, e) = golden(
        &|x| full.objective(found.n, clamp_a(x)),
        f64::from(found.alpha).ln(),
        0.25,
        AXIS_STEPS,
    );
    if e < e_start {
        Fit {
            n: found.n,
            alpha: clamp_a(la),
        }
    } else {
        start
    }
}

/// Footprint texels the free axis searches on: a larger footprint is searched on an even
/// subset of about this many (then checked and polished on the whole).
const AXIS_SEARCH: usize = 64;

/// The footprint, or above `AXIS_SEARCH` texels every s-th of them chosen by a hash of
/// the index (no stripes along a footprint's rows; the same texels for a mirrored map),
/// weights scaled to the same sum.
fn search_subset(footprint: &[Sample]) -> std::borrow::Cow<'_, [Sample]> {
    if footprint.len() <= AXIS_SEARCH {
        return std::borrow::Cow::Borrowed(footprint);
    }
    let s = footprint.len().div_ceil(AXIS_SEARCH) as u64;
    let mix = |i: u64| {
        let mut z = i.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    };
    let mut sub: Vec<Sample> = footprint
        .iter()
        .enumerate()
        .filter(|(i, _)| mix(*i as u64) % s == 0)
        .map(|(_, x)| *x)
        .collect();
    if sub.is_empty() {
        return std::borrow::Cow::Borrowed(footprint);
    }
    let total: f32 = footprint.iter().map(|x| x.w).sum();
    let part: f32 = sub.iter().map(|x| x.w).sum::<f32>().max(1e-30);
    for x in &mut sub {
        x.w *= total / part;
    }
    std::borrow::Cow::Owned(sub)
}

/// The search of [`refine_axis`] on one footprint.
fn search_axis(footprint: &[Sample], start: Fit) -> Fit {
    let n0 = start.n;
    // A tangent frame of n0: x made orthogonal (y if n0 is near x), then n0 x t1; a
    // mirror in y maps the frame of n0 to that of its mirror with t2's sign flipped,
    // and the brackets are centred, so a mirrored footprint takes mirrored steps.
    let seed = if n0.x.abs() < 0.9 { Vec3::X } else { Vec3::Y };
    let t1 = (seed - n0 * n0.dot(seed)).normalize();
    let t2 = n0.cross(t1);
    let axis = |u: f64, v: f64| (n0 + t1 * u as f32 + t2 * v as f32).normalize();
    let clamp_a = |t: f64| (t.exp() as f32).clamp(ALPHA_MIN, 1.0);
    let fp = Free::new(footprint);
    let total: f32 = footprint.iter().map(|s| s.w).sum::<f32>().max(1e-30);
    let spread = (footprint
        .iter()
        .map(|s| f64::from(s.w) * angle(s.n, n0).powi(2))
        .sum::<f64>()
        / f64::from(total))
    .sqrt();
    // Coordinates (u, v, ln alpha), one golden section each per round.
    let e = |x: &[f64; 3]| fp.objective(axis(x[0], x[1]), clamp_a(x[2]));
    let mut x = [0.0, 0.0, f64::from(start.alpha).ln()];
    let mut best = e(&x);
    let s_axis = spread.max(f64::from(start.alpha)).min(0.5);
    let mut steps = [s_axis, s_axis, 0.5];
    for _ in 0..AXIS_ROUNDS {
        for c in 0..3 {
            let along = |t: f64| {
                let mut y = x;
                y[c] = t;
                e(&y)
            };
            let (t, ft) = golden(&along, x[c], steps[c], AXIS_STEPS);
            if ft < best {
                (x[c], best) = (t, ft);
            }
        }
        steps = steps.map(|s| 0.5 * s);
    }
    Fit {
        n: axis(x[0], x[1]),
        alpha: clamp_a(x[2]),
    }
}

/// Golden-section minimisation of `f` on [c - s, c + s] (the bracket centred on the
/// current value, so a mirrored problem takes the mirrored steps).
fn golden(f: &impl Fn(f64) -> f64, c: f64, s: f64, iters: usize) -> (f64, f64) {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (c - s, c + s);
    let (mut x1, mut x2) = (b - g * (b - a), a + g * (b - a));
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..iters {
        if f1 == f2 {
            // A tie (a footprint symmetric about the bracket's centre): the minimum lies
            // between the two points; keep both sides alike so that a mirror stays one.
            a = x1;
            b = x2;
            x1 = b - g * (b - a);
            x2 = a + g * (b - a);
            f1 = f(x1);
            f2 = f(x2);
        } else if f1 < f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - g * (b - a);
            f1 = f(x1);
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + g * (b - a);
            f2 = f(x2);
        }
    }
    if f1 == f2 {
        let m = 0.5 * (x1 + x2);
        (m, f(m))
    } else if f1 < f2 {
        (x1, f1)
    } else {
        (x2, f2)
    }
}

#[cfg(test)]
mod tests;
