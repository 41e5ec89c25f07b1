//! The M-step, EM, the start (children's lobes merged to K), the exact fit, and the
//! bake of every level.

use super::*;

// ---------------------------------------------------------------------------------------
// The fit.

/// The eigenvalues (largest first) and the major axis of [[c11, c12], [c12, c22]].
pub(crate) fn eigen(c11: f64, c12: f64, c22: f64) -> (f64, f64, f64, f64) {
    let tr = c11 + c22;
    let det = c11 * c22 - c12 * c12;
    let disc = (0.25 * tr * tr - det).max(0.0).sqrt();
    let (l1, l2) = ((0.5 * tr + disc).max(0.0), (0.5 * tr - disc).max(0.0));
    let (ex, ey) = if c12.abs() > 1e-30 {
        (l1 - c22, c12)
    } else if c11 >= c22 {
        (1.0, 0.0)
    } else {
        (0.0, 1.0)
    };
    (l1, l2, ex, ey)
}

/// A lobe of weight `a` at `mu` from a chart covariance in the frame (f1, f2), its trace
/// scaled to 2 / kappa.
pub(crate) fn finish(a: f32, mu: Vec3, f: (Vec3, Vec3), cov: [f64; 3], kappa: f32) -> L {
    let (l1, l2, ex, ey) = eigen(cov[0], cov[1], cov[2]);
    let e = ex as f32 * f.0 + ey as f32 * f.1;
    let e = e - e.dot(mu) * mu;
    let e1 = if e.length_squared() > 1e-20 {
        e.normalize()
    } else {
        mu.any_orthonormal_vector()
    };
    let total = if kappa > 0.0 {
        2.0 / kappa as f64
    } else {
        2.0 * VMAX as f64
    };
    let tr = l1 + l2;
    let (v1, v2) = if knobs().no_scale && tr > 0.0 {
        (l1, l2)
    } else if tr > 0.0 {
        (l1 / tr * total, l2 / tr * total)
    } else {
        (0.5 * total, 0.5 * total)
    };
    let cl = |v: f64| (v as f32).clamp(VMIN, VMAX);
    L {
        a,
        mu,
        e1,
        v1: cl(v1),
        v2: cl(v2),
    }
}

pub(crate) fn m_step<const K: usize>(acc: &Acc<K>, old: &[L; K]) -> [L; K] {
    let mut m = [L::default(); K];
    for j in 0..K {
        let s = &acc.s[j];
        let (aj, l) = (s[0], &old[j]);
        if aj.is_nan() || aj <= MIN_WEIGHT * acc.w || l.a <= 0.0 {
            continue;
        }
        let r = DVec3::new(s[1], s[2], s[3]);
        let len = r.length();
        if len <= 0.0 {
            m[j] = L {
                a: (aj / acc.w) as f32,
                ..*l
            };
            continue;
        }
        let mu = (r / len).as_vec3();
        let kappa = banerjee_kappa(len / aj);
        let (e1, e2) = (l.e1, l.e2());
        let sc = (2.0 / (1.0 + mu.dot(l.mu)).max(1e-6)).sqrt();
        let (m1, m2) = ((mu.dot(e1) * sc) as f64, (mu.dot(e2) * sc) as f64);
        let cov = [
            2.0 * s[4] / aj - m1 * m1,
            2.0 * s[5] / aj - m1 * m2,
            2.0 * s[6] / aj - m2 * m2,
        ];
        m[j] = finish((aj / acc.w) as f32, mu, (e1, e2), cov, kappa);
    }
    m
}

pub(crate) fn em<const K: usize>(
    start: [L; K],
    estep: impl Fn(&EP<K>) -> Acc<K>,
) -> ([L; K], u64, u64) {
    let (mut mix, mut prev, mut iters, mut visits) = (start, None::<f64>, 0, 0);
    for _ in 0..knobs().iters {
        let acc = estep(&EP::new(&mix));
        iters += 1;
        visits += acc.visits;
        if acc.w.is_nan() || acc.w <= 0.0 {
            break;
        }
        let ll = acc.ll / acc.w;
        mix = m_step(&acc, &mix);
        if prev.is_some_and(|p| (ll - p).abs() < TOL) {
            break;
        }
        prev = Some(ll);
    }
    (mix, iters, visits)
}

pub(crate) fn dist(a: Vec3, b: Vec3) -> f32 {
    0.5 * (a - b).length_squared()
}

/// The children's lobes (weights summing to 1) merged down to at most K.
pub(crate) fn merge<const K: usize>(
    cands: &[L],
    mind: &mut Vec<f32>,
    group: &mut Vec<usize>,
) -> [L; K] {
    let mut seeds = [0usize; K];
    let mut ns = 1;
    seeds[0] = (0..cands.len()).fold(0, |b, i| if cands[i].a > cands[b].a { i } else { b });
    mind.clear();
    mind.resize(cands.len(), f32::INFINITY);
    while ns < K {
        let s = cands[seeds[ns - 1]].mu;
        let (mut best, mut score) = (usize::MAX, 0.0f32);
        for (i, c) in cands.iter().enumerate() {
            let d = dist(c.mu, s).min(mind[i]);
            mind[i] = d;
            if c.a * d > score {
                score = c.a * d;
                best = i;
            }
        }
        if best == usize::MAX {
            break;
        }
        seeds[ns] = best;
        ns += 1;
    }
    let mut w = [0.0f64; K];
    let mut r = [DVec3::ZERO; K];
    group.clear();
    for c in cands {
        let bj = (0..ns).fold(0, |b, j| {
            let (d, db) = (
                dist(c.mu, cands[seeds[j]].mu),
                dist(c.mu, cands[seeds[b]].mu),
            );
            if d < db { j } else { b }
        });
        group.push(bj);
        w[bj] += c.a as f64;
        let kap = 2.0 / (c.v1 + c.v2);
        // coth(kappa) is 1 in f32 beyond kappa 20.
        let ml = if kap > 20.0 {
            1.0 - 1.0 / kap
        } else {
            mean_length(kap)
        };
        r[bj] += c.mu.as_dvec3() * (c.a * ml) as f64;
    }
    let total: f64 = w.iter().sum();
    let mut frames = [(Vec3::ZERO, Vec3::ZERO, Vec3::ZERO); K];
    for j in 0..ns {
        let len = r[j].length();
        let mu = if len > 0.0 {
            (r[j] / len).as_vec3()
        } else {
            cands[seeds[j]].mu
        };
        let (t, b) = mu.any_orthonormal_pair();
        frames[j] = (mu, t, b);
    }
    // Chart moments: sum w (Sigma + t t^T) and sum w t, per group.
    let mut mom = [[0.0f64; 5]; K];
    for (c, &g) in cands.iter().zip(group.iter()) {
        let (mu, t, b) = frames[g];
        let sc = (2.0 / (1.0 + c.mu.dot(mu)).max(1e-6)).sqrt();
        let (p1, p2) = ((c.mu.dot(t) * sc) as f64, (c.mu.dot(b) * sc) as f64);
        let (x, y) = (c.e1.dot(t) as f64, c.e1.dot(b) as f64);
        let n = (x * x + y * y).sqrt();
        let (x, y) = if n > 1e-12 {
            (x / n, y / n)
        } else {
            (1.0, 0.0)
        };
        let (v1, v2) = if knobs().iso_start {
            let v = 0.5 * (c.v1 + c.v2) as f64;
            (v, v)
        } else {
            (c.v1 as f64, c.v2 as f64)
        };
        let wc = c.a as f64;
        let m = &mut mom[g];
        m[0] += wc * (v1 * x * x + v2 * y * y + p1 * p1);
        m[1] += wc * ((v1 - v2) * x * y + p1 * p2);
        m[2] += wc * (v1 * y * y + v2 * x * x + p2 * p2);
        m[3] += wc * p1;
        m[4] += wc * p2;
    }
    let mut mix = [L::default(); K];
    for j in 0..ns {
        if w[j] <= 0.0 {
            continue;
        }
        let m = mom[j].map(|v| v / w[j]);
        let cov = [m[0] - m[3] * m[3], m[1] - m[3] * m[4], m[2] - m[4] * m[4]];
        let (mu, t, b) = frames[j];
        let kappa = banerjee_kappa(r[j].length() / w[j]);
        mix[j] = finish((w[j] / total) as f32, mu, (t, b), cov, kappa);
    }
    mix
}

/// At most K distinct means among the (all delta) candidates: one lobe each.
pub(crate) fn exact_union<const K: usize>(cands: &[L], out: &mut Vec<L>) -> bool {
    out.clear();
    let mut total = 0.0f64;
    let mut sums = [0.0f64; K];
    for c in cands {
        total += c.a as f64;
        let key = c.mu.to_array().map(f32::to_bits);
        match out
            .iter()
            .position(|l| l.mu.to_array().map(f32::to_bits) == key)
        {
            Some(i) => sums[i] += c.a as f64,
            None => {
                if out.len() == K {
                    return false;
                }
                sums[out.len()] = c.a as f64;
                out.push(L::delta(0.0, c.mu));
            }
        }
    }
    for (l, s) in out.iter_mut().zip(sums) {
        l.a = (s / total) as f32;
    }
    true
}

// ---------------------------------------------------------------------------------------
// The bake.

/// One level: the working form (FULL floats a lobe), the stored form (STORED floats a
/// lobe), which texels were fitted exactly, and what the level cost.
pub(crate) struct Level {
    pub(crate) w: usize,
    pub(crate) full: Vec<f32>,
    pub(crate) stored: Vec<f32>,
    pub(crate) exact: Vec<bool>,
    pub(crate) stats: Stats,
}

#[derive(Clone, Copy, Default, Debug)]
pub(crate) struct Stats {
    pub(crate) exact: usize,
    pub(crate) em: usize,
    pub(crate) iterations: usize,
    pub(crate) visits: u64,
    pub(crate) seconds: f64,
}

impl Stats {
    pub(crate) fn add(mut self, o: Stats) -> Stats {
        self.exact += o.exact;
        self.em += o.em;
        self.iterations += o.iterations;
        self.visits += o.visits;
        self
    }
}

#[derive(Default)]
pub(crate) struct Scratch {
    pub(crate) cands: Vec<L>,
    pub(crate) out: Vec<L>,
    pub(crate) mind: Vec<f32>,
    pub(crate) group: Vec<usize>,
    pub(crate) soa: Soa,
}

pub(crate) struct Ctx<'a> {
    pub(crate) map: &'a NormalMap,
    pub(crate) soa: &'a Soa,
    pub(crate) fp: &'a Footprints,
    pub(crate) k: usize,
    pub(crate) sx: &'a AxisTaps,
    pub(crate) sy: &'a AxisTaps,
    pub(crate) prev: Option<&'a Level>,
    pub(crate) cw: usize,
}

/// Every level 1..=top of `map` (top clamped to the pyramid's).
/// `keep_full`: keep every level's working form (else only the top level's).
pub(crate) fn bake(
    map: &NormalMap,
    fp: &Footprints,
    kk: usize,
    top: usize,
    keep_full: bool,
) -> Vec<Level> {
    match kk {
        3 => bake_k::<3>(map, fp, top, keep_full),
        4 => bake_k::<4>(map, fp, top, keep_full),
        5 => bake_k::<5>(map, fp, top, keep_full),
        6 => bake_k::<6>(map, fp, top, keep_full),
        _ => panic!("K {kk} is out of 3..=6"),
    }
}

pub(crate) fn bake_k<const K: usize>(
    map: &NormalMap,
    fp: &Footprints,
    top: usize,
    keep_full: bool,
) -> Vec<Level> {
    let (w, h) = (map.width, map.height);
    let n = fp.levels().min(top + 1);
    let soa = Soa {
        x: map.normals.iter().map(|v| v.x).collect(),
        y: map.normals.iter().map(|v| v.y).collect(),
        z: map.normals.iter().map(|v| v.z).collect(),
        w: Vec::new(),
    };
    let mut levels: Vec<Level> = Vec::new();
    for k in 1..n {
        let t0 = Instant::now();
        let (cw, ch) = level_size(w, h, k - 1);
        let (pw, ph) = level_size(w, h, k);
        let (sx, sy) = (AxisTaps::step(cw, pw), AxisTaps::step(ch, ph));
        let mut full = vec![0.0f32; pw * ph * K * FULL];
        let mut stored = vec![0.0f32; pw * ph * K * STORED];
        let mut exact = vec![false; pw * ph];
        let ctx = Ctx {
            map,
            soa: &soa,
            fp,
            k,
            sx: &sx,
            sy: &sy,
            prev: levels.last(),
            cw,
        };
        let mut stats = full
            .par_chunks_mut(pw * K * FULL)
            .zip(stored.par_chunks_mut(pw * K * STORED))
            .zip(exact.par_chunks_mut(pw))
            .enumerate()
            .map_init(Scratch::default, |sc, (j, ((fr, sr), er))| {
                let mut st = Stats::default();
                for i in 0..pw {
                    let lobes = fit_texel::<K>(&ctx, i, j, sc, &mut er[i], &mut st);
                    for (q, l) in lobes.iter().enumerate() {
                        let o = (i * K + q) * FULL;
                        l.write(&mut fr[o..o + FULL]);
                        let o = (i * K + q) * STORED;
                        encode(l, &mut sr[o..o + STORED]);
                    }
                }
                st
            })
            .reduce(Stats::default, Stats::add);
        stats.seconds = t0.elapsed().as_secs_f64();
        if !keep_full && let Some(l) = levels.last_mut() {
            // Only the level above reads a level's working form.
            l.full = Vec::new();
        }
        levels.push(Level {
            w: pw,
            full,
            stored,
            exact,
            stats,
        });
    }
    levels
}

pub(crate) fn fit_texel<const K: usize>(
    ctx: &Ctx,
    i: usize,
    j: usize,
    sc: &mut Scratch,
    exact: &mut bool,
    st: &mut Stats,
) -> [L; K] {
    sc.cands.clear();
    let mut all_exact = true;
    for (cy, wy) in ctx.sy.taps(j) {
        for (cx, wx) in ctx.sx.taps(i) {
            let (cx, cy) = (cx as usize, cy as usize);
            let wc = wx * wy;
            match ctx.prev {
                None => sc.cands.push(L::delta(wc, ctx.map.at(cx, cy))),
                Some(p) => {
                    let t = cy * ctx.cw + cx;
                    all_exact &= p.exact[t];
                    let lobes = &p.full[t * K * FULL..(t + 1) * K * FULL];
                    for c in lobes.chunks_exact(FULL).filter(|c| c[0] > 0.0) {
                        let l = L::read(c);
                        sc.cands.push(L { a: wc * l.a, ..l });
                    }
                }
            }
        }
    }
    let mut res = [L::default(); K];
    if all_exact && exact_union::<K>(&sc.cands, &mut sc.out) {
        res[..sc.out.len()].copy_from_slice(&sc.out);
        *exact = true;
        st.exact += 1;
        return res;
    }
    let start = merge::<K>(&sc.cands, &mut sc.mind, &mut sc.group);
    let (soa, width) = (ctx.soa, ctx.map.width);
    let (xt, yt) = (&ctx.fp.x[ctx.k], &ctx.fp.y[ctx.k]);
    let xr = xt.start[i] as usize..xt.start[i + 1] as usize;
    let yr = yt.start[j] as usize..yt.start[j + 1] as usize;
    let (xi, xw) = (&xt.idx[xr.clone()], &xt.w[xr]);
    let (yi, yw) = (&yt.idx[yr.clone()], &yt.w[yr]);
    let x0 = xi[0] as usize;
    let contiguous = xi[xi.len() - 1] as usize - x0 + 1 == xi.len();
    let (mix, iters, visits) = if contiguous && xi.len() * yi.len() >= PAR_FOOTPRINT {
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
    *exact = false;
    st.em += 1;
    st.iterations += iters as usize;
    st.visits += visits;
    mix
}
