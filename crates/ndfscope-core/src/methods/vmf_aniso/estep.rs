//! The E-step: per lobe the log-density of the chart's Gaussian,
//! ln a + ln norm(k1, k2) - (k1 u^2 + k2 v^2) / (1 + c) with u = n.e1, v = n.e2,
//! c = n.mu, eight normals in f32 lanes, sums flushed to f64 every 512 normals (as vmf's).

use super::lobe::{Lobe, log_norm};
use crate::numerics::lanes::{F8, LANES};

/// Normals a flush of the lanes' sums to f64.
const BLOCK: usize = 512;

pub(super) struct EP<const K: usize> {
    pub(super) c: [f32; K],
    pub(super) k1: [f32; K],
    pub(super) k2: [f32; K],
    pub(super) mu: [[f32; 3]; K],
    pub(super) e1: [[f32; 3]; K],
    pub(super) e2: [[f32; 3]; K],
}

impl<const K: usize> EP<K> {
    pub(super) fn new(m: &[Lobe; K]) -> Self {
        let mut p = EP {
            c: [-1e30; K],
            k1: [0.0; K],
            k2: [0.0; K],
            mu: [[0.0; 3]; K],
            e1: [[0.0; 3]; K],
            e2: [[0.0; 3]; K],
        };
        for (j, l) in m.iter().enumerate() {
            if l.a <= 0.0 {
                continue;
            }
            let (k1, k2) = (1.0 / l.v1, 1.0 / l.v2);
            // For k1 + k2 > 40, 1 - exp(-(k1 + k2)) is 1 in f32: f32 logs suffice.
            let ln_norm = if k1 + k2 > 40.0 {
                0.5 * (k1 * k2).ln() - (2.0 * std::f32::consts::PI).ln()
            } else {
                log_norm(k1 as f64, k2 as f64) as f32
            };
            p.c[j] = l.a.ln() + ln_norm;
            p.k1[j] = k1;
            p.k2[j] = k2;
            p.mu[j] = l.mu.to_array();
            p.e1[j] = l.e1.to_array();
            p.e2[j] = l.e2().to_array();
        }
        p
    }
}

/// Per lobe: weight, weighted normal (3), weighted u^2, uv, v^2 over (1 + c).
#[derive(Clone, Copy)]
pub(super) struct Acc<const K: usize> {
    pub(super) s: [[f64; 7]; K],
    pub(super) ll: f64,
    pub(super) w: f64,
    pub(super) visits: u64,
}

impl<const K: usize> Acc<K> {
    pub(super) fn zero() -> Self {
        Acc {
            s: [[0.0; 7]; K],
            ll: 0.0,
            w: 0.0,
            visits: 0,
        }
    }
    pub(super) fn add(mut self, o: Self) -> Self {
        for (a, b) in self.s.iter_mut().zip(&o.s) {
            for (x, y) in a.iter_mut().zip(b) {
                *x += y;
            }
        }
        self.ll += o.ll;
        self.w += o.w;
        self.visits += o.visits;
        self
    }
}

pub(super) struct Lanes<const K: usize> {
    pub(super) s: [[F8; 7]; K],
    pub(super) ll: F8,
    pub(super) w: F8,
}

impl<const K: usize> Lanes<K> {
    pub(super) fn zero() -> Self {
        Lanes {
            s: [[F8::splat(0.0); 7]; K],
            ll: F8::splat(0.0),
            w: F8::splat(0.0),
        }
    }
    pub(super) fn flush(&mut self, scale: f32, acc: &mut Acc<K>) {
        let sc = scale as f64;
        let sum = |v: &F8| v.0.iter().sum::<f32>() as f64 * sc;
        for (a, l) in acc.s.iter_mut().zip(&self.s) {
            for (x, y) in a.iter_mut().zip(l) {
                *x += sum(y);
            }
        }
        acc.ll += sum(&self.ll);
        acc.w += sum(&self.w);
        *self = Self::zero();
    }
}

#[allow(clippy::needless_range_loop)]
#[inline(always)]
pub(super) fn block<const K: usize>(p: &EP<K>, x: F8, y: F8, z: F8, w: F8, la: &mut Lanes<K>) {
    let mut l = [F8::splat(0.0); K];
    let mut mo = [[F8::splat(0.0); 3]; K];
    let mut m = F8::splat(f32::NEG_INFINITY);
    let d = |a: &[f32]| F8::splat(a[0]) * x + F8::splat(a[1]) * y + F8::splat(a[2]) * z;
    for j in 0..K {
        let c = d(&p.mu[j]);
        let u = d(&p.e1[j]);
        let v = d(&p.e2[j]);
        let r = F8::splat(1.0) / (F8::splat(1.0) + c).map(|t| if t > 1e-6 { t } else { 1e-6 });
        let (uu, uv, vv) = (u * u * r, u * v * r, v * v * r);
        let e = F8::splat(p.c[j]) - F8::splat(p.k1[j]) * uu - F8::splat(p.k2[j]) * vv;
        l[j] = e;
        mo[j] = [uu, uv, vv];
        m = m.map2(e, |a, b| if b > a { b } else { a });
    }
    let mut s = F8::splat(0.0);
    for lj in l.iter_mut() {
        *lj = (*lj - m).exp();
        s = s + *lj;
    }
    let g = w / s;
    la.ll = la.ll + w * (m + s.ln());
    la.w = la.w + w;
    for j in 0..K {
        let q = l[j] * g;
        let a = &mut la.s[j];
        a[0] = a[0] + q;
        a[1] = a[1] + q * x;
        a[2] = a[2] + q * y;
        a[3] = a[3] + q * z;
        a[4] = a[4] + q * mo[j][0];
        a[5] = a[5] + q * mo[j][1];
        a[6] = a[6] + q * mo[j][2];
    }
}

pub(super) fn lane(v: &[f32], i: usize) -> F8 {
    F8(v[i..i + LANES].try_into().unwrap())
}

#[inline(always)]
pub(super) fn run_body<const K: usize>(p: &EP<K>, s: [&[f32]; 4], scale: f32, acc: &mut Acc<K>) {
    let [x, y, z, w] = s;
    let n = w.len();
    let mut la = Lanes::<K>::zero();
    let full = n / LANES * LANES;
    let mut i = 0;
    while i < full {
        let end = (i + BLOCK).min(full);
        while i < end {
            block(p, lane(x, i), lane(y, i), lane(z, i), lane(w, i), &mut la);
            i += LANES;
        }
        la.flush(scale, acc);
    }
    if full < n {
        let (mut t, k) = ([[0f32; LANES]; 4], n - full);
        t[2] = [1.0; LANES];
        for (tt, v) in t.iter_mut().zip([x, y, z, w]) {
            tt[..k].copy_from_slice(&v[full..n]);
        }
        block(p, F8(t[0]), F8(t[1]), F8(t[2]), F8(t[3]), &mut la);
        la.flush(scale, acc);
    }
    acc.visits += n as u64;
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(super) fn run_avx2<const K: usize>(p: &EP<K>, s: [&[f32]; 4], scale: f32, acc: &mut Acc<K>) {
    run_body(p, s, scale, acc)
}

pub(super) fn run<const K: usize>(p: &EP<K>, s: [&[f32]; 4], scale: f32, acc: &mut Acc<K>) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, checked just above.
        return unsafe { run_avx2(p, s, scale, acc) };
    }
    run_body(p, s, scale, acc)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{DVec3, Vec3};

    #[test]
    fn lanes_match_the_f64_formulas() {
        // 203 normals (not a multiple of the lanes, so the tail is padded) around three
        // lobes, one round, one elongated, one broad: the f32 sums within 2e-4 of their
        // f64 values relative to the largest sum of their kind, the log-likelihood within
        // 2e-4 relative. f32 holds about 7 digits; 512-normal blocks flushed to f64 keep
        // the error of each block's sum at a few 1e-6 of it.
        let mk = |a: f32, mu: Vec3, v1: f32, v2: f32| {
            let mu = mu.normalize();
            Lobe {
                a,
                mu,
                e1: mu.any_orthonormal_vector(),
                v1,
                v2,
            }
        };
        let mix = [
            mk(0.5, Vec3::Z, 0.01, 0.01),
            mk(0.3, Vec3::new(0.4, 0.1, 1.0), 0.05, 0.002),
            mk(0.2, Vec3::new(-0.3, -0.6, 0.8), 0.5, 0.2),
        ];
        let (mut x, mut y, mut z, mut w) = (vec![], vec![], vec![], vec![]);
        for i in 0..203 {
            let t = i as f32 * 0.618_034;
            let r = 0.6 * ((i * 37 % 101) as f32 / 101.0);
            let n = Vec3::new(r * (6.283 * t).cos(), r * (6.283 * t).sin(), 1.0).normalize();
            x.push(n.x);
            y.push(n.y);
            z.push(n.z);
            w.push(0.5 + (i % 7) as f32 / 7.0);
        }
        let mut acc = Acc::<3>::zero();
        run(&EP::new(&mix), [&x, &y, &z, &w], 1.0, &mut acc);
        let mut want = [[0.0f64; 7]; 3];
        let mut ll = 0.0;
        for i in 0..w.len() {
            let n = DVec3::new(x[i] as f64, y[i] as f64, z[i] as f64);
            let lp: Vec<f64> = mix
                .iter()
                .map(|l| (l.a as f64).ln() + l.log_density(n, 0.0))
                .collect();
            let m = lp.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let s: f64 = lp.iter().map(|v| (v - m).exp()).sum();
            ll += w[i] as f64 * (m + s.ln());
            for (j, l) in mix.iter().enumerate() {
                let q = w[i] as f64 * (lp[j] - m).exp() / s;
                let (mu, e1) = (l.mu.as_dvec3(), l.e1.as_dvec3());
                let (u, v, c) = (n.dot(e1), n.dot(mu.cross(e1)), n.dot(mu));
                let r = 1.0 / (1.0 + c);
                let terms = [1.0, n.x, n.y, n.z, u * u * r, u * v * r, v * v * r];
                for (a, t) in want[j].iter_mut().zip(terms) {
                    *a += q * t;
                }
            }
        }
        for k in 0..7 {
            let scale = (0..3).map(|j| want[j][k].abs()).fold(0.0, f64::max);
            for j in 0..3 {
                let e = (acc.s[j][k] - want[j][k]).abs() / scale;
                assert!(
                    e < 2e-4,
                    "lobe {j} sum {k}: {} against {}",
                    acc.s[j][k],
                    want[j][k]
                );
            }
        }
        assert!(
            (acc.ll - ll).abs() < 2e-4 * ll.abs(),
            "{} against {ll}",
            acc.ll
        );
        let tw: f64 = w.iter().map(|&v| v as f64).sum();
        assert!((acc.w - tw).abs() < 1e-5 * tw);
    }
}
