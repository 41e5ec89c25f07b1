//! The fit: the M-step, EM, the start (candidate lobes merged down to K, as vmf's) and
//! the exact fit of at most K distinct normals.

use super::estep::{Acc, EP};
use super::lobe::Lobe;
use super::{EM_MAX_ITERS, VMAX, VMIN};
use crate::methods::vmf::fit::{dist, exact_union_of, farthest_seeds};
use crate::methods::vmf::{EM_TOL, MIN_LOBE_WEIGHT, banerjee_kappa, mean_length};
use glam::{DVec3, Vec3};

/// The eigenvalues (largest first) and the major axis of [[c11, c12], [c12, c22]].
pub(super) fn eigen(c11: f64, c12: f64, c22: f64) -> (f64, f64, f64, f64) {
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
pub(super) fn finish(a: f32, mu: Vec3, f: (Vec3, Vec3), cov: [f64; 3], kappa: f32) -> Lobe {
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
    let (v1, v2) = if tr > 0.0 {
        (l1 / tr * total, l2 / tr * total)
    } else {
        (0.5 * total, 0.5 * total)
    };
    let cl = |v: f64| (v as f32).clamp(VMIN, VMAX);
    Lobe {
        a,
        mu,
        e1,
        v1: cl(v1),
        v2: cl(v2),
    }
}

pub(super) fn m_step<const K: usize>(acc: &Acc<K>, old: &[Lobe; K]) -> [Lobe; K] {
    let mut m = [Lobe::default(); K];
    for j in 0..K {
        let s = &acc.s[j];
        let (aj, l) = (s[0], &old[j]);
        if aj.is_nan() || aj <= MIN_LOBE_WEIGHT * acc.w || l.a <= 0.0 {
            continue;
        }
        let r = DVec3::new(s[1], s[2], s[3]);
        let len = r.length();
        if len <= 0.0 {
            m[j] = Lobe {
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

pub(super) fn em<const K: usize>(
    start: [Lobe; K],
    estep: impl Fn(&EP<K>) -> Acc<K>,
) -> ([Lobe; K], u64, u64) {
    let (mut mix, mut prev, mut iters, mut visits) = (start, None::<f64>, 0, 0);
    for _ in 0..EM_MAX_ITERS {
        let acc = estep(&EP::new(&mix));
        iters += 1;
        visits += acc.visits;
        if acc.w.is_nan() || acc.w <= 0.0 {
            break;
        }
        let ll = acc.ll / acc.w;
        mix = m_step(&acc, &mix);
        if prev.is_some_and(|p| (ll - p).abs() < EM_TOL) {
            break;
        }
        prev = Some(ll);
    }
    (mix, iters, visits)
}

/// The children's lobes (weights summing to 1) merged down to at most K.
pub(super) fn merge<const K: usize>(
    cands: &[Lobe],
    mind: &mut Vec<f32>,
    group: &mut Vec<usize>,
) -> [Lobe; K] {
    let (seeds, ns) = farthest_seeds::<_, K>(cands, |c| (c.a, c.mu), mind);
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
        // Each child taken round, (v1 + v2) / 2 on both axes: carrying its axes into the
        // group's chart was worse (docs/accuracy.md).
        let v = 0.5 * (c.v1 + c.v2) as f64;
        let wc = c.a as f64;
        let m = &mut mom[g];
        m[0] += wc * (v + p1 * p1);
        m[1] += wc * (p1 * p2);
        m[2] += wc * (v + p2 * p2);
        m[3] += wc * p1;
        m[4] += wc * p2;
    }
    let mut mix = [Lobe::default(); K];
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
pub(super) fn exact_union<const K: usize>(cands: &[Lobe], out: &mut Vec<Lobe>) -> bool {
    exact_union_of::<_, K>(cands, out, |c| (c.a, c.mu), Lobe::delta)
}
