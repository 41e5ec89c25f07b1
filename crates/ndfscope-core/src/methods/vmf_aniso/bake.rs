//! The bake: every texel of levels 1..n fitted to the level-0 normals under it, started
//! from its children's stored lobes, rows in parallel (rayon), large footprints split into
//! fixed chunks of rows so that the result does not depend on the thread count (as vmf's).

use super::estep::{Acc, EP, run};
use super::fit::{em, exact_union, merge};
use super::lobe::{Lobe, lobes};
use super::{K, LOBE_CHANNELS};
use crate::map::NormalMap;
use crate::methods::vmf::estep::Soa;
use crate::planes::Planes;
use crate::pyramid::{AxisTaps, Footprints, level_size};
use rayon::prelude::*;

/// Footprints with at least this many normals run their E-step in parallel chunks.
const PAR_FOOTPRINT: usize = 1 << 16;
/// Normals per parallel chunk of one E-step.
const CHUNK_NORMALS: usize = 1 << 14;

/// What a bake did.
#[derive(Clone, Copy, Debug, Default)]
pub struct BakeStats {
    /// Texels fitted exactly (at most K distinct normals).
    pub exact: usize,
    /// Texels fitted by EM.
    pub em: usize,
    /// EM iterations over all EM texels.
    pub iterations: usize,
    /// Level-0 normals visited by E-steps.
    pub visits: u64,
}

impl BakeStats {
    fn add(mut self, o: BakeStats) -> Self {
        self.exact += o.exact;
        self.em += o.em;
        self.iterations += o.iterations;
        self.visits += o.visits;
        self
    }
}

#[derive(Default)]
struct Scratch {
    cands: Vec<Lobe>,
    out: Vec<Lobe>,
    mind: Vec<f32>,
    group: Vec<usize>,
    soa: Soa,
}

struct Ctx<'a> {
    map: &'a NormalMap,
    soa: &'a Soa,
    fp: &'a Footprints,
    k: usize,
    sx: &'a AxisTaps,
    sy: &'a AxisTaps,
    prev: Option<&'a Planes>,
    prev_exact: &'a [bool],
    cw: usize,
}

/// Only the levels `keep` (clamped to 1..=the top level) of the pyramid of `map`: every
/// level below is fitted too (a level starts from the lobes of the one below) and dropped
/// once the next one is made.
pub fn bake_range(
    map: &NormalMap,
    fp: &Footprints,
    keep: std::ops::RangeInclusive<usize>,
    progress: &(dyn Fn(f32) + Sync),
) -> (Vec<Planes>, BakeStats) {
    let (w, h) = (map.width, map.height);
    assert_eq!((fp.width, fp.height), (w, h), "footprints of another map");
    let n = fp.levels().min(keep.end().saturating_add(1));
    let c = LOBE_CHANNELS * K;
    let mut levels: Vec<Planes> = Vec::with_capacity(n.saturating_sub(1));
    let mut stats = BakeStats::default();
    let mut prev_exact = vec![true; w * h];
    if n <= 1 {
        progress(1.0);
        return (levels, stats);
    }
    let mut soa = Soa::default();
    for &nn in &map.normals {
        soa.push(nn, 0.0);
    }
    soa.w = Vec::new();
    for k in 1..n {
        let (cw, ch) = level_size(w, h, k - 1);
        let (pw, ph) = level_size(w, h, k);
        let (sx, sy) = (AxisTaps::step(cw, pw), AxisTaps::step(ch, ph));
        let mut out = Planes::new(pw, ph, c);
        let mut exact = vec![false; pw * ph];
        let level_stats = {
            let ctx = Ctx {
                map,
                soa: &soa,
                fp,
                k,
                sx: &sx,
                sy: &sy,
                prev: levels.last(),
                prev_exact: &prev_exact,
                cw,
            };
            out.data
                .par_chunks_mut(pw * c)
                .zip(exact.par_chunks_mut(pw))
                .enumerate()
                .map_init(Scratch::default, |sc, (j, (row, ex))| {
                    let mut st = BakeStats::default();
                    for i in 0..pw {
                        let mut lobes = fit_texel(&ctx, i, j, sc, &mut ex[i], &mut st);
                        // Heaviest first; ties keep their order.
                        lobes.sort_by(|a, b| b.a.total_cmp(&a.a));
                        let o = &mut row[i * c..(i + 1) * c];
                        for (l, p) in lobes.iter().zip(o.chunks_exact_mut(LOBE_CHANNELS)) {
                            l.store(p);
                        }
                    }
                    st
                })
                .reduce(BakeStats::default, BakeStats::add)
        };
        stats = stats.add(level_stats);
        levels.push(out);
        if k >= 2 && k - 1 < *keep.start() {
            levels[k - 2] = Planes::new(0, 0, 0);
        }
        prev_exact = exact;
        progress(k as f32 / (n - 1) as f32);
    }
    levels.drain(..keep.start().saturating_sub(1).min(levels.len()));
    (levels, stats)
}

/// The lobes of level-k texel (i, j); `exact` tells whether it has at most K normals.
fn fit_texel(
    ctx: &Ctx,
    i: usize,
    j: usize,
    sc: &mut Scratch,
    exact: &mut bool,
    st: &mut BakeStats,
) -> [Lobe; K] {
    // Candidates: the children's lobes, weighted by the reduction step.
    sc.cands.clear();
    let mut all_exact = true;
    for (cy, wy) in ctx.sy.taps(j) {
        for (cx, wx) in ctx.sx.taps(i) {
            let (cx, cy) = (cx as usize, cy as usize);
            let wc = wx * wy;
            all_exact &= ctx.prev_exact[cy * ctx.cw + cx];
            match ctx.prev {
                None => sc.cands.push(Lobe::delta(wc, ctx.map.at(cx, cy))),
                Some(p) => sc
                    .cands
                    .extend(lobes(p.texel(cx, cy)).map(|l| Lobe { a: wc * l.a, ..l })),
            }
        }
    }
    let mut res = [Lobe::default(); K];
    if all_exact && exact_union::<K>(&sc.cands, &mut sc.out) {
        res[..sc.out.len()].copy_from_slice(&sc.out);
        *exact = true;
        st.exact += 1;
        return res;
    }
    *exact = false;
    let start = merge::<K>(&sc.cands, &mut sc.mind, &mut sc.group);

    // EM over the level-0 normals of the footprint, with the weights of R_k.
    let (soa, width) = (ctx.soa, ctx.map.width);
    let (xt, yt) = (&ctx.fp.x[ctx.k], &ctx.fp.y[ctx.k]);
    let xr = xt.start[i] as usize..xt.start[i + 1] as usize;
    let yr = yt.start[j] as usize..yt.start[j + 1] as usize;
    let (xi, xw) = (&xt.idx[xr.clone()], &xt.w[xr]);
    let (yi, yw) = (&yt.idx[yr.clone()], &yt.w[yr]);
    let x0 = xi[0] as usize;
    let contiguous = xi[xi.len() - 1] as usize - x0 + 1 == xi.len();
    let (mix, iters, visits) = if contiguous && xi.len() * yi.len() >= PAR_FOOTPRINT {
        // Large footprints: rows straight from the map, in fixed chunks of rows summed in
        // order (the same result on any number of threads).
        let nx = xi.len();
        let rows = |p: &EP<K>, yi: &[u32], yw: &[f32]| {
            let mut acc = Acc::zero();
            for (&y, &wy) in yi.iter().zip(yw) {
                let o = y as usize * width + x0;
                let r = o..o + nx;
                let s = [&soa.x[r.clone()], &soa.y[r.clone()], &soa.z[r], xw];
                run(p, s, wy, &mut acc);
            }
            acc
        };
        let per = (CHUNK_NORMALS / nx).max(1);
        em(start, |p: &EP<K>| {
            yi.par_chunks(per)
                .zip(yw.par_chunks(per))
                .map(|(a, b)| rows(p, a, b))
                .collect::<Vec<_>>()
                .into_iter()
                .fold(Acc::zero(), Acc::add)
        })
    } else {
        // Small footprints: gathered once, then every iteration runs over one array.
        let g = &mut sc.soa;
        g.clear();
        for (&y, &wy) in yi.iter().zip(yw) {
            for (&x, &wx) in xi.iter().zip(xw) {
                let o = y as usize * width + x as usize;
                g.x.push(soa.x[o]);
                g.y.push(soa.y[o]);
                g.z.push(soa.z[o]);
                g.w.push(wx * wy);
            }
        }
        let g = &sc.soa;
        em(start, |p: &EP<K>| {
            let mut acc = Acc::zero();
            run(p, [&g.x, &g.y, &g.z, &g.w], 1.0, &mut acc);
            acc
        })
    };
    st.em += 1;
    st.iterations += iters as usize;
    st.visits += visits;
    mix
}
