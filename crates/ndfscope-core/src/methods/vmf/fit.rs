//! The vMF fit itself: the mixture, the M-step, EM, the exact fit of at most K distinct
//! normals, and the start that merges candidate lobes down to K (MATH.md, "vMF").

use super::estep::{Acc, EParams, Soa};
use super::{
    EM_MAX_ITERS, EM_TOL, LOBE_CHANNELS, Lobe, MIN_LOBE_WEIGHT, banerjee_kappa, mean_length_f64,
};
use crate::methods::KAPPA_CAP;
use glam::Vec3;

/// One-off fit of K lobes (1..=8) to weighted unit normals (weights > 0, any total).
/// At most K distinct normals: one lobe each. Otherwise EM started from farthest-point
/// seeds on the normals (heaviest first), with the budget and tolerance of the bake.
/// Lobes sorted by weight, heaviest first, weights summing to 1.
pub fn fit(samples: &[(Vec3, f32)], k: usize) -> Vec<Lobe> {
    match k {
        1 => fit_k::<1>(samples),
        2 => fit_k::<2>(samples),
        3 => fit_k::<3>(samples),
        4 => fit_k::<4>(samples),
        5 => fit_k::<5>(samples),
        6 => fit_k::<6>(samples),
        7 => fit_k::<7>(samples),
        8 => fit_k::<8>(samples),
        _ => panic!("vmf lobes {k} is out of range 1..=8"),
    }
}

/// A mixture of up to K lobes; weight 0 = unused.
#[derive(Clone, Copy, Debug)]
pub(super) struct Mix<const K: usize> {
    pub(super) a: [f64; K],
    pub(super) mu: [Vec3; K],
    pub(super) kappa: [f32; K],
}

impl<const K: usize> Mix<K> {
    pub(super) fn lobes(&self) -> Vec<Lobe> {
        let mut v: Vec<Lobe> = (0..K)
            .filter(|&j| self.a[j] > 0.0)
            .map(|j| Lobe {
                weight: self.a[j] as f32,
                mean: self.mu[j],
                kappa: self.kappa[j],
            })
            .collect();
        sort_lobes(&mut v);
        v
    }
}

/// Heaviest first; ties keep their order.
pub(super) fn sort_lobes(v: &mut [Lobe]) {
    v.sort_by(|a, b| b.weight.total_cmp(&a.weight));
}

/// The M-step: new weights, means and (Banerjee) concentrations from E-step sums.
pub(super) fn m_step<const K: usize>(acc: &Acc<K>, old: &Mix<K>) -> Mix<K> {
    let mut m = *old;
    for j in 0..K {
        let aj = acc.a[j];
        if aj.is_nan() || aj <= MIN_LOBE_WEIGHT * acc.w || old.a[j] <= 0.0 {
            m.a[j] = 0.0;
            m.mu[j] = Vec3::ZERO;
            m.kappa[j] = 0.0;
            continue;
        }
        m.a[j] = aj / acc.w;
        let (x, y, z) = (acc.rx[j], acc.ry[j], acc.rz[j]);
        let len = (x * x + y * y + z * z).sqrt();
        if len > 0.0 {
            m.mu[j] = Vec3::new((x / len) as f32, (y / len) as f32, (z / len) as f32);
            m.kappa[j] = banerjee_kappa(len / aj);
        } else {
            m.kappa[j] = 0.0;
        }
    }
    m
}

/// EM from `start` with E-step `estep`: the fit, the iterations run and the normals visited.
pub(super) fn em<const K: usize>(
    start: Mix<K>,
    estep: impl Fn(&EParams<K>) -> Acc<K>,
) -> (Mix<K>, u64, u64) {
    let mut mix = start;
    let mut prev: Option<f64> = None;
    let mut iters = 0;
    let mut visits = 0;
    for _ in 0..EM_MAX_ITERS {
        let acc = estep(&EParams::new(&mix));
        iters += 1;
        visits += acc.visits;
        if acc.w.is_nan() || acc.w <= 0.0 {
            break;
        }
        let ll = acc.ll / acc.w;
        mix = m_step(&acc, &mix);
        // One lobe owns every normal whatever its parameters: one M-step is the fit.
        if K == 1 {
            break;
        }
        if prev.is_some_and(|p| (ll - p).abs() < EM_TOL) {
            break;
        }
        prev = Some(ll);
    }
    (mix, iters, visits)
}

/// When the candidates (all deltas) hold at most K distinct means: one lobe per mean with
/// its total weight (normalised), kappa the cap, heaviest first, into `out`.
pub(super) fn exact_union<const K: usize>(cands: &[Lobe], out: &mut Vec<Lobe>) -> bool {
    let ok = exact_union_of::<_, K>(
        cands,
        out,
        |c| (c.weight, c.mean),
        |weight, mean| Lobe {
            weight,
            mean,
            kappa: KAPPA_CAP,
        },
    );
    if ok {
        sort_lobes(out);
    }
    ok
}

/// At most K distinct means (bit for bit) among the candidates' `(weight, mean)`: one
/// lobe each, `delta(weight, mean)`, of the candidates' weight at that mean over their
/// total, in first-seen order; false (and `out` unfinished) when there are more. The
/// exact fit of vmf and of vmf-aniso.
pub(crate) fn exact_union_of<T, const K: usize>(
    cands: &[T],
    out: &mut Vec<T>,
    weight_mean: impl Fn(&T) -> (f32, Vec3),
    delta: impl Fn(f32, Vec3) -> T,
) -> bool {
    out.clear();
    let mut total = 0.0f64;
    let mut sums = [0.0f64; K];
    let mut keys = [[0u32; 3]; K];
    let mut n = 0;
    for c in cands {
        let (w, m) = weight_mean(c);
        total += w as f64;
        let key = m.to_array().map(f32::to_bits);
        match keys[..n].iter().position(|k| *k == key) {
            Some(i) => sums[i] += w as f64,
            None => {
                if n == K {
                    return false;
                }
                sums[n] = w as f64;
                keys[n] = key;
                n += 1;
            }
        }
    }
    for (s, key) in sums.iter().zip(&keys).take(n) {
        out.push(delta(
            (s / total) as f32,
            Vec3::from_array(key.map(f32::from_bits)),
        ));
    }
    true
}

#[inline]
pub(crate) fn dist(a: Vec3, b: Vec3) -> f32 {
    // 1 - a.b for unit vectors.
    0.5 * (a - b).length_squared()
}

/// Up to K seeds among the candidates' `(weight, mean)` by weighted farthest point: the
/// heaviest first (ties to the first), then again and again the largest weight x
/// distance to the seeds chosen; the seeds' indices and how many. `mind` is scratch.
/// vmf's merge and vmf-aniso's.
pub(crate) fn farthest_seeds<T, const K: usize>(
    cands: &[T],
    weight_mean: impl Fn(&T) -> (f32, Vec3),
    mind: &mut Vec<f32>,
) -> ([usize; K], usize) {
    let mut seeds = [0usize; K];
    let mut best = 0;
    for (i, c) in cands.iter().enumerate() {
        if weight_mean(c).0 > weight_mean(&cands[best]).0 {
            best = i;
        }
    }
    seeds[0] = best;
    let mut ns = 1;
    mind.clear();
    mind.resize(cands.len(), f32::INFINITY);
    while ns < K {
        let s = weight_mean(&cands[seeds[ns - 1]]).1;
        let mut best = usize::MAX;
        let mut score = 0.0f32;
        for (i, c) in cands.iter().enumerate() {
            let (w, m) = weight_mean(c);
            let d = dist(m, s).min(mind[i]);
            mind[i] = d;
            let sc = w * d;
            if sc > score {
                score = sc;
                best = i;
            }
        }
        if best == usize::MAX {
            break;
        }
        seeds[ns] = best;
        ns += 1;
    }
    (seeds, ns)
}

/// Merge weighted candidate lobes down to at most K: seeds by weighted farthest point
/// (heaviest first, then the largest weight x distance to the seeds, ties to the first),
/// each candidate to its nearest seed, each group moment-matched into one lobe.
pub(super) fn merge<const K: usize>(cands: &[Lobe], mind: &mut Vec<f32>) -> Mix<K> {
    let (seeds, ns) = farthest_seeds::<_, K>(cands, |c| (c.weight, c.mean), mind);
    let mut w = [0.0f64; K];
    let mut r = [[0.0f64; 3]; K];
    let mut total = 0.0f64;
    for c in cands {
        let mut bj = 0;
        let mut bd = f32::INFINITY;
        for (j, &s) in seeds[..ns].iter().enumerate() {
            let d = dist(c.mean, cands[s].mean);
            if d < bd {
                bd = d;
                bj = j;
            }
        }
        let cw = c.weight as f64;
        let q = cw * mean_length_f64(c.kappa as f64);
        w[bj] += cw;
        total += cw;
        for (rr, v) in r[bj].iter_mut().zip(c.mean.to_array()) {
            *rr += q * v as f64;
        }
    }
    let mut mix = Mix {
        a: [0.0; K],
        mu: [Vec3::ZERO; K],
        kappa: [0.0; K],
    };
    for j in 0..ns {
        if w[j] <= 0.0 {
            continue;
        }
        let [x, y, z] = r[j];
        let len = (x * x + y * y + z * z).sqrt();
        mix.a[j] = w[j] / total;
        if len > 0.0 {
            mix.mu[j] = Vec3::new((x / len) as f32, (y / len) as f32, (z / len) as f32);
            mix.kappa[j] = banerjee_kappa(len / w[j]);
        } else {
            mix.mu[j] = cands[seeds[j]].mean;
        }
    }
    mix
}

pub(super) fn write_lobes(lobes: &[Lobe], out: &mut [f32]) {
    out.fill(0.0);
    for (l, o) in lobes.iter().zip(out.chunks_exact_mut(LOBE_CHANNELS)) {
        o.copy_from_slice(&[l.weight, l.mean.x, l.mean.y, l.mean.z, l.kappa]);
    }
}

pub(super) fn fit_k<const K: usize>(samples: &[(Vec3, f32)]) -> Vec<Lobe> {
    let cands: Vec<Lobe> = samples
        .iter()
        .filter(|s| s.1 > 0.0)
        .map(|&(n, w)| Lobe {
            weight: w,
            mean: n,
            kappa: KAPPA_CAP,
        })
        .collect();
    if cands.is_empty() {
        return Vec::new();
    }
    let mut out = Vec::new();
    if exact_union::<K>(&cands, &mut out) {
        return out;
    }
    let mut mind = Vec::new();
    let start = merge::<K>(&cands, &mut mind);
    let mut soa = Soa::default();
    for c in &cands {
        soa.push(c.mean, c.weight);
    }
    let (mix, _, _) = em(start, |p| soa.estep(p));
    mix.lobes()
}
