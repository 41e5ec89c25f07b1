//! The bake: every texel of levels 1..n fitted to the level-0 normals under it, started
//! from its children's stored lobes, on vmf's driver (`vmf::bake::bake_levels`: rows in
//! parallel, large footprints in fixed chunks of rows, so that the result does not
//! depend on the thread count).

use super::estep::{Acc, EP, run};
use super::fit::{em, exact_union, merge};
use super::lobe::{Lobe, lobes};
use super::{K, LOBE_CHANNELS};
use crate::map::NormalMap;
use crate::methods::vmf::bake::{Ctx, bake_levels};
use crate::methods::vmf::estep::Soa;
use crate::planes::Planes;
use crate::pyramid::Footprints;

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

/// Only the levels `keep` (clamped to 1..=the top level) of the pyramid of `map`: every
/// level below is fitted too (a level starts from the lobes of the one below) and dropped
/// once the next one is made.
pub fn bake_range(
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
            let mut lobes = fit_texel(ctx, i, j, sc, exact, st);
            // Heaviest first; ties keep their order.
            lobes.sort_by(|a, b| b.a.total_cmp(&a.a));
            for (l, p) in lobes.iter().zip(out.chunks_exact_mut(LOBE_CHANNELS)) {
                l.store(p);
            }
        },
    )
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
    let cands = &mut sc.cands;
    let all_exact = ctx.children(i, j, |cx, cy, wc| match ctx.prev {
        None => cands.push(Lobe::delta(wc, ctx.map.at(cx, cy))),
        Some(p) => cands.extend(lobes(p.texel(cx, cy)).map(|l| Lobe { a: wc * l.a, ..l })),
    });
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
    let (mix, iters, visits) = ctx.footprint_em(
        i,
        j,
        &mut sc.soa,
        Acc::<K>::zero,
        Acc::add,
        |p: &EP<K>, x, y, z, w, scale, acc| run(p, [x, y, z, w], scale, acc),
        |estep| em(start, estep),
    );
    st.em += 1;
    st.iterations += iters as usize;
    st.visits += visits;
    mix
}
