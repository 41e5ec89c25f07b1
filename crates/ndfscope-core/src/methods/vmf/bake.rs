//! The vMF bake: every texel of levels 1..n fitted to the level-0 normals under it,
//! started from its children's lobes, rows in parallel (rayon), large footprints split
//! into fixed chunks of rows so that the result does not depend on the thread count.

use super::estep::{Acc, EParams, Soa, run};
use super::fit::{em, exact_union, merge, write_lobes};
use super::{EM_MAX_ITERS, LOBE_CHANNELS, Lobe, lobes};
use crate::map::NormalMap;
use crate::methods::KAPPA_CAP;
use crate::planes::Planes;
use crate::pyramid::{AxisTaps, Footprints, level_size};
use rayon::prelude::*;

/// Footprints with at least this many normals run their E-step in parallel chunks.
const PAR_FOOTPRINT: usize = 1 << 16;
/// Normals per parallel chunk of one E-step.
const CHUNK_NORMALS: usize = 1 << 14;

/// Statistics of a bake.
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
    /// Texels by EM iterations run (index = iterations, 0..=EM_MAX_ITERS).
    pub histogram: [usize; EM_MAX_ITERS + 1],
}

impl BakeStats {
    fn add(mut self, o: BakeStats) -> Self {
        self.exact += o.exact;
        self.em += o.em;
        self.iterations += o.iterations;
        self.visits += o.visits;
        for (a, b) in self.histogram.iter_mut().zip(o.histogram) {
            *a += b;
        }
        self
    }
}

/// Levels 1..n of the vMF pyramid of `map` with `k` lobes (1..=8), and what it cost.
pub fn bake(
    map: &NormalMap,
    fp: &Footprints,
    k: usize,
    max_level: usize,
    progress: &(dyn Fn(f32) + Sync),
) -> (Vec<Planes>, BakeStats) {
    bake_range(map, fp, k, 1..=max_level, progress)
}

/// Only the levels `keep` (clamped to 1..=the top level) of the vMF pyramid: every level
/// below is fitted too (a level starts from the lobes of the one below), but is dropped
/// once the next one is made.
pub fn bake_range(
    map: &NormalMap,
    fp: &Footprints,
    k: usize,
    keep: std::ops::RangeInclusive<usize>,
    progress: &(dyn Fn(f32) + Sync),
) -> (Vec<Planes>, BakeStats) {
    match k {
        1 => bake_k::<1>(map, fp, keep, progress),
        2 => bake_k::<2>(map, fp, keep, progress),
        3 => bake_k::<3>(map, fp, keep, progress),
        4 => bake_k::<4>(map, fp, keep, progress),
        5 => bake_k::<5>(map, fp, keep, progress),
        6 => bake_k::<6>(map, fp, keep, progress),
        7 => bake_k::<7>(map, fp, keep, progress),
        8 => bake_k::<8>(map, fp, keep, progress),
        _ => panic!("vmf lobes {k} is out of range 1..=8"),
    }
}

/// Scratch space reused across the texels of one thread.
#[derive(Default)]
pub(super) struct Scratch {
    pub(super) cands: Vec<Lobe>,
    pub(super) mind: Vec<f32>,
    pub(super) lobes: Vec<Lobe>,
    pub(super) soa: Soa,
}

fn bake_k<const K: usize>(
    map: &NormalMap,
    fp: &Footprints,
    keep: std::ops::RangeInclusive<usize>,
    progress: &(dyn Fn(f32) + Sync),
) -> (Vec<Planes>, BakeStats) {
    bake_levels(
        map,
        fp,
        LOBE_CHANNELS * K,
        keep,
        progress,
        BakeStats::add,
        |ctx: &Ctx, i, j, sc: &mut Scratch, out, exact, st| {
            fit_texel::<K>(ctx, i, j, sc, out, exact, st)
        },
    )
}

/// Only the levels `keep` (clamped to 1..=the top level) of a pyramid of fitted lobes,
/// `channels` numbers a texel: every level below is fitted too (a level starts from the
/// lobes of the one below), but dropped once the next one is made. `fit(ctx, i, j,
/// scratch, out, exact, stats)` fits level `ctx.k`'s texel (i, j) into `out` and says
/// whether it was fitted exactly; rows run in parallel, each thread with its scratch.
/// vmf's bake and vmf-aniso's.
pub(crate) fn bake_levels<S: Default + Send, St: Default + Send>(
    map: &NormalMap,
    fp: &Footprints,
    channels: usize,
    keep: std::ops::RangeInclusive<usize>,
    progress: &(dyn Fn(f32) + Sync),
    add: fn(St, St) -> St,
    fit: impl Fn(&Ctx, usize, usize, &mut S, &mut [f32], &mut bool, &mut St) + Sync,
) -> (Vec<Planes>, St) {
    let (w, h) = (map.width, map.height);
    assert_eq!((fp.width, fp.height), (w, h), "footprints of another map");
    let n = fp.levels().min(keep.end().saturating_add(1));
    let c = channels;
    let mut levels: Vec<Planes> = Vec::with_capacity(n.saturating_sub(1));
    let mut stats = St::default();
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
        let sx = AxisTaps::step(cw, pw);
        let sy = AxisTaps::step(ch, ph);
        let mut out = Planes::new(pw, ph, c);
        let mut exact = vec![false; pw * ph];
        let level_stats = {
            let prev = levels.last();
            let ctx = Ctx {
                map,
                soa: &soa,
                fp,
                k,
                sx: &sx,
                sy: &sy,
                prev,
                prev_exact: &prev_exact,
                cw,
            };
            out.data
                .par_chunks_mut(pw * c)
                .zip(exact.par_chunks_mut(pw))
                .enumerate()
                .map_init(S::default, |sc, (j, (row, ex))| {
                    let mut st = St::default();
                    for i in 0..pw {
                        fit(
                            &ctx,
                            i,
                            j,
                            sc,
                            &mut row[i * c..(i + 1) * c],
                            &mut ex[i],
                            &mut st,
                        );
                    }
                    st
                })
                .reduce(St::default, add)
        };
        stats = add(stats, level_stats);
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

/// What a level's fit of one texel reads: the map (and its normals as a struct of
/// arrays), the footprints, the level k, the reduction step's taps, and the level below
/// (None at level 1, whose children are level-0 normals) with which of its texels were
/// fitted exactly.
pub(crate) struct Ctx<'a> {
    pub(crate) map: &'a NormalMap,
    pub(crate) soa: &'a Soa,
    pub(crate) fp: &'a Footprints,
    pub(crate) k: usize,
    pub(crate) sx: &'a AxisTaps,
    pub(crate) sy: &'a AxisTaps,
    pub(crate) prev: Option<&'a Planes>,
    pub(crate) prev_exact: &'a [bool],
    pub(crate) cw: usize,
}

impl Ctx<'_> {
    /// The children of texel (i, j): level k - 1's texels (x, y) under it, each with its
    /// weight in the reduction step, and whether all of them were fitted exactly.
    pub(crate) fn children(
        &self,
        i: usize,
        j: usize,
        mut each: impl FnMut(usize, usize, f32),
    ) -> bool {
        let mut all_exact = true;
        for (cy, wy) in self.sy.taps(j) {
            for (cx, wx) in self.sx.taps(i) {
                let (cx, cy) = (cx as usize, cy as usize);
                all_exact &= self.prev_exact[cy * self.cw + cx];
                each(cx, cy, wx * wy);
            }
        }
        all_exact
    }

    /// EM over the level-0 normals of texel (i, j)'s footprint, each weighted as R_k
    /// weights it: `em` is handed the E-step, which runs `run(p, x, y, z, w, scale, acc)`
    /// over rows straight from the map in fixed chunks of rows summed in order (footprints
    /// of 2^16 normals or more: the same result on any number of threads), else over the
    /// normals gathered once into `gather`.
    pub(crate) fn footprint_em<P: Sync, A: Send, R>(
        &self,
        i: usize,
        j: usize,
        gather: &mut Soa,
        zero: impl Fn() -> A + Sync,
        add: impl Fn(A, A) -> A,
        run: impl Fn(&P, &[f32], &[f32], &[f32], &[f32], f32, &mut A) + Sync,
        em: impl FnOnce(&dyn Fn(&P) -> A) -> R,
    ) -> R {
        let (soa, width) = (self.soa, self.map.width);
        let (xt, yt) = (&self.fp.x[self.k], &self.fp.y[self.k]);
        let xr = xt.start[i] as usize..xt.start[i + 1] as usize;
        let yr = yt.start[j] as usize..yt.start[j + 1] as usize;
        let (xi, xw) = (&xt.idx[xr.clone()], &xt.w[xr]);
        let (yi, yw) = (&yt.idx[yr.clone()], &yt.w[yr]);
        let x0 = xi[0] as usize;
        let contiguous = xi[xi.len() - 1] as usize - x0 + 1 == xi.len();
        if contiguous && xi.len() * yi.len() >= PAR_FOOTPRINT {
            // Large footprints: rows straight from the map, in fixed chunks of rows summed
            // in order (the same result on any number of threads).
            let nx = xi.len();
            let rows = |p: &P, yi: &[u32], yw: &[f32]| {
                let mut acc = zero();
                for (&y, &wy) in yi.iter().zip(yw) {
                    let o = y as usize * width + x0;
                    let r = o..o + nx;
                    run(
                        p,
                        &soa.x[r.clone()],
                        &soa.y[r.clone()],
                        &soa.z[r],
                        xw,
                        wy,
                        &mut acc,
                    );
                }
                acc
            };
            let per = (CHUNK_NORMALS / nx).max(1);
            em(&|p: &P| {
                yi.par_chunks(per)
                    .zip(yw.par_chunks(per))
                    .map(|(a, b)| rows(p, a, b))
                    .collect::<Vec<_>>()
                    .into_iter()
                    .fold(zero(), &add)
            })
        } else {
            // Small footprints: gathered once, then every iteration runs over one array.
            let g = gather;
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
            let g = &*g;
            em(&|p: &P| {
                let mut acc = zero();
                run(p, &g.x, &g.y, &g.z, &g.w, 1.0, &mut acc);
                acc
            })
        }
    }
}

/// Fit level-k texel (i, j) into `out`; `exact` tells whether it has at most K normals.
fn fit_texel<const K: usize>(
    ctx: &Ctx,
    i: usize,
    j: usize,
    sc: &mut Scratch,
    out: &mut [f32],
    exact: &mut bool,
    st: &mut BakeStats,
) {
    // Candidates: the children's lobes, weighted by the reduction step.
    sc.cands.clear();
    let cands = &mut sc.cands;
    let all_exact = ctx.children(i, j, |cx, cy, wc| match ctx.prev {
        None => cands.push(Lobe {
            weight: wc,
            mean: ctx.map.at(cx, cy),
            kappa: KAPPA_CAP,
        }),
        Some(p) => cands.extend(lobes(p.texel(cx, cy)).map(|l| Lobe {
            weight: wc * l.weight,
            ..l
        })),
    });
    if all_exact && exact_union::<K>(&sc.cands, &mut sc.lobes) {
        write_lobes(&sc.lobes, out);
        *exact = true;
        st.exact += 1;
        return;
    }
    *exact = false;
    let start = merge::<K>(&sc.cands, &mut sc.mind);

    // EM over the level-0 normals of the footprint, with the weights of R_k.
    let (mix, iters, visits) = ctx.footprint_em(
        i,
        j,
        &mut sc.soa,
        Acc::<K>::zero,
        Acc::add,
        |p: &EParams<K>, x, y, z, w, scale, acc| run(p, x, y, z, w, scale, acc),
        |estep| em(start, estep),
    );
    st.em += 1;
    st.iterations += iters as usize;
    st.visits += visits;
    st.histogram[(iters as usize).min(EM_MAX_ITERS)] += 1;
    write_lobes(&mix.lobes(), out);
}
