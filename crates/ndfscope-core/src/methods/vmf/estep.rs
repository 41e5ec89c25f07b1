//! The E-step of the vMF fit: each normal's memberships in the K lobes and the sums the
//! M-step needs, eight normals at a time in f32 lanes (sums flushed to f64 every 512
//! normals), with an AVX2 build of the same code where the CPU has it.

use super::fit::Mix;
use super::log_norm;
use crate::numerics::lanes::{F8, LANES};
use glam::Vec3;
use std::f32::consts::PI;

/// The E-step's view of a mixture: log(a_j) + log normaliser, kappa_j / 2, mean.
pub(super) struct EParams<const K: usize> {
    pub(super) c: [f32; K],
    pub(super) hk: [f32; K],
    pub(super) mx: [f32; K],
    pub(super) my: [f32; K],
    pub(super) mz: [f32; K],
}

impl<const K: usize> EParams<K> {
    pub(super) fn new(m: &Mix<K>) -> Self {
        let mut p = EParams {
            c: [-1e30; K],
            hk: [0.0; K],
            mx: [0.0; K],
            my: [0.0; K],
            mz: [0.0; K],
        };
        for j in 0..K {
            if m.a[j] > 0.0 {
                let k = m.kappa[j];
                // For kappa > 20, 1 - exp(-2 kappa) is 1 in f32: one f32 log suffices.
                let ln_norm = if k > 20.0 {
                    k.ln() - (2.0 * PI).ln()
                } else {
                    log_norm(k as f64) as f32
                };
                p.c[j] = (m.a[j] as f32).ln() + ln_norm;
                p.hk[j] = 0.5 * m.kappa[j];
                p.mx[j] = m.mu[j].x;
                p.my[j] = m.mu[j].y;
                p.mz[j] = m.mu[j].z;
            }
        }
        p
    }
}

/// Sums of one E-step: per lobe the weighted memberships and membership-weighted normals,
/// the weighted log-likelihood and the total weight.
#[derive(Clone, Copy, Debug)]
pub(super) struct Acc<const K: usize> {
    pub(super) a: [f64; K],
    pub(super) rx: [f64; K],
    pub(super) ry: [f64; K],
    pub(super) rz: [f64; K],
    pub(super) ll: f64,
    pub(super) w: f64,
    pub(super) visits: u64,
}

impl<const K: usize> Acc<K> {
    pub(super) fn zero() -> Self {
        Acc {
            a: [0.0; K],
            rx: [0.0; K],
            ry: [0.0; K],
            rz: [0.0; K],
            ll: 0.0,
            w: 0.0,
            visits: 0,
        }
    }
    pub(super) fn add(mut self, o: Self) -> Self {
        for j in 0..K {
            self.a[j] += o.a[j];
            self.rx[j] += o.rx[j];
            self.ry[j] += o.ry[j];
            self.rz[j] += o.rz[j];
        }
        self.ll += o.ll;
        self.w += o.w;
        self.visits += o.visits;
        self
    }
}

/// Normals summed in f32 before the sums go to f64.
const BLOCK: usize = 512;
/// Per-lane f32 sums of the E-step.
pub(super) struct Lanes<const K: usize> {
    pub(super) a: [[f32; LANES]; K],
    pub(super) rx: [[f32; LANES]; K],
    pub(super) ry: [[f32; LANES]; K],
    pub(super) rz: [[f32; LANES]; K],
    pub(super) ll: [f32; LANES],
    pub(super) w: [f32; LANES],
}

impl<const K: usize> Lanes<K> {
    pub(super) fn zero() -> Self {
        Lanes {
            a: [[0.0; LANES]; K],
            rx: [[0.0; LANES]; K],
            ry: [[0.0; LANES]; K],
            rz: [[0.0; LANES]; K],
            ll: [0.0; LANES],
            w: [0.0; LANES],
        }
    }

    pub(super) fn flush(&mut self, scale: f32, acc: &mut Acc<K>) {
        let sc = scale as f64;
        let sum = |v: &[f32; LANES]| v.iter().sum::<f32>() as f64 * sc;
        for j in 0..K {
            acc.a[j] += sum(&self.a[j]);
            acc.rx[j] += sum(&self.rx[j]);
            acc.ry[j] += sum(&self.ry[j]);
            acc.rz[j] += sum(&self.rz[j]);
        }
        acc.ll += sum(&self.ll);
        acc.w += sum(&self.w);
        *self = Self::zero();
    }
}

/// E-step of 8 normals (x, y, z, weight w; a weight 0 lane adds nothing).
#[allow(clippy::needless_range_loop)]
#[inline(always)]
pub(super) fn block<const K: usize>(
    p: &EParams<K>,
    x: &[f32; LANES],
    y: &[f32; LANES],
    z: &[f32; LANES],
    w: &[f32; LANES],
    la: &mut Lanes<K>,
) {
    let (x, y, z, w) = (F8(*x), F8(*y), F8(*z), F8(*w));
    let mut l = [F8::splat(0.0); K];
    let mut m = F8::splat(f32::NEG_INFINITY);
    for j in 0..K {
        let dx = F8::splat(p.mx[j]) - x;
        let dy = F8::splat(p.my[j]) - y;
        let dz = F8::splat(p.mz[j]) - z;
        // 1 - mu.n = |mu - n|^2 / 2, accurate when mu and n nearly agree.
        let v = F8::splat(p.c[j]) - F8::splat(p.hk[j]) * (dx * dx + dy * dy + dz * dz);
        l[j] = v;
        m = m.map2(v, |a, b| if b > a { b } else { a });
    }
    let mut s = F8::splat(0.0);
    for lj in l.iter_mut() {
        *lj = (*lj - m).exp();
        s = s + *lj;
    }
    let g = w / s;
    let ll = w * (m + s.ln());
    la.ll = (F8(la.ll) + ll).0;
    la.w = (F8(la.w) + w).0;
    for j in 0..K {
        let q = l[j] * g;
        la.a[j] = (F8(la.a[j]) + q).0;
        la.rx[j] = (F8(la.rx[j]) + q * x).0;
        la.ry[j] = (F8(la.ry[j]) + q * y).0;
        la.rz[j] = (F8(la.rz[j]) + q * z).0;
    }
}

/// E-step sums over a run of normals (struct of arrays; `w` their weights), added to
/// `acc` times `scale`. Sums are kept in f32 over blocks of 512 normals, in f64 beyond.
#[inline(always)]
pub(super) fn run_body<const K: usize>(
    p: &EParams<K>,
    x: &[f32],
    y: &[f32],
    z: &[f32],
    w: &[f32],
    scale: f32,
    acc: &mut Acc<K>,
) {
    let n = w.len();
    let (x, y, z) = (&x[..n], &y[..n], &z[..n]);
    let mut la = Lanes::<K>::zero();
    let full = n / LANES * LANES;
    let mut i = 0;
    while i < full {
        let end = (i + BLOCK).min(full);
        while i < end {
            let r = i..i + LANES;
            block(
                p,
                x[r.clone()].try_into().unwrap(),
                y[r.clone()].try_into().unwrap(),
                z[r.clone()].try_into().unwrap(),
                w[r].try_into().unwrap(),
                &mut la,
            );
            i += LANES;
        }
        la.flush(scale, acc);
    }
    if full < n {
        let (mut tx, mut ty, mut tz, mut tw) =
            ([0f32; LANES], [0f32; LANES], [1f32; LANES], [0f32; LANES]);
        let k = n - full;
        tx[..k].copy_from_slice(&x[full..]);
        ty[..k].copy_from_slice(&y[full..]);
        tz[..k].copy_from_slice(&z[full..]);
        tw[..k].copy_from_slice(&w[full..]);
        block(p, &tx, &ty, &tz, &tw, &mut la);
        la.flush(scale, acc);
    }
    acc.visits += n as u64;
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(super) fn run_avx2<const K: usize>(
    p: &EParams<K>,
    x: &[f32],
    y: &[f32],
    z: &[f32],
    w: &[f32],
    scale: f32,
    acc: &mut Acc<K>,
) {
    run_body(p, x, y, z, w, scale, acc)
}

/// [`run_body`], 8 lanes wide where the CPU has AVX2 (the same operations, so the same
/// results, on either path).
pub(super) fn run<const K: usize>(
    p: &EParams<K>,
    x: &[f32],
    y: &[f32],
    z: &[f32],
    w: &[f32],
    scale: f32,
    acc: &mut Acc<K>,
) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, checked just above.
        return unsafe { run_avx2(p, x, y, z, w, scale, acc) };
    }
    run_body(p, x, y, z, w, scale, acc)
}

/// Normals as a struct of arrays, with weights.
#[derive(Default)]
pub(crate) struct Soa {
    pub(crate) x: Vec<f32>,
    pub(crate) y: Vec<f32>,
    pub(crate) z: Vec<f32>,
    pub(crate) w: Vec<f32>,
}

impl Soa {
    pub(crate) fn clear(&mut self) {
        self.x.clear();
        self.y.clear();
        self.z.clear();
        self.w.clear();
    }
    pub(crate) fn push(&mut self, n: Vec3, w: f32) {
        self.x.push(n.x);
        self.y.push(n.y);
        self.z.push(n.z);
        self.w.push(w);
    }
    pub(super) fn estep<const K: usize>(&self, p: &EParams<K>) -> Acc<K> {
        let mut acc = Acc::zero();
        run(p, &self.x, &self.y, &self.z, &self.w, 1.0, &mut acc);
        acc
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::methods::KAPPA_CAP;
    use crate::methods::vmf::fit::Mix;
    use crate::methods::vmf::log_norm;

    /// The E-step sums in f64, directly from the formulas.
    #[allow(clippy::needless_range_loop)]
    fn reference<const K: usize>(m: &Mix<K>, n: &[(Vec3, f32)]) -> Acc<K> {
        let mut acc = Acc::zero();
        for &(v, w) in n {
            let mut d = [0.0f64; K];
            for j in 0..K {
                if m.a[j] > 0.0 {
                    let k = m.kappa[j] as f64;
                    let c = m.mu[j].as_dvec3().dot(v.as_dvec3());
                    d[j] = m.a[j] * (log_norm(k) + k * (c - 1.0)).exp();
                }
            }
            let s: f64 = d.iter().sum();
            for j in 0..K {
                let q = w as f64 * d[j] / s;
                acc.a[j] += q;
                acc.rx[j] += q * v.x as f64;
                acc.ry[j] += q * v.y as f64;
                acc.rz[j] += q * v.z as f64;
            }
            acc.ll += w as f64 * s.ln();
            acc.w += w as f64;
        }
        acc
    }

    #[test]
    fn e_step_kernel_matches_the_formulas() {
        // 1003 normals (a padded tail), three used lobes from kappa 0.5 to 1e6, one unused.
        let mut state = 1u32;
        let mut rnd = || {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            state as f32 / u32::MAX as f32
        };
        let mix = Mix::<4> {
            a: [0.5, 0.3, 0.2, 0.0],
            mu: [
                Vec3::new(0.3, 0.1, 0.9).normalize(),
                Vec3::new(-0.4, 0.2, 0.8).normalize(),
                Vec3::Z,
                Vec3::ZERO,
            ],
            kappa: [30.0, 0.5, KAPPA_CAP, 0.0],
        };
        let mut pts: Vec<(Vec3, f32)> = (0..1003)
            .map(|_| {
                let v = Vec3::new(rnd() - 0.5, rnd() - 0.5, 0.8).normalize();
                (v, 0.5 + rnd())
            })
            .collect();
        pts[17].0 = Vec3::Z; // exactly on the sharp lobe
        let mut soa = Soa::default();
        for &(v, w) in &pts {
            soa.push(v, w);
        }
        let p = EParams::new(&mix);
        let got = soa.estep(&p);
        let mut generic = Acc::zero();
        run_body(&p, &soa.x, &soa.y, &soa.z, &soa.w, 1.0, &mut generic);
        let want = reference(&mix, &pts);
        assert_eq!(got.visits, 1003);
        let close = |a: f64, b: f64, what: &str| {
            assert!(
                (a - b).abs() <= 2e-5 * b.abs().max(1.0),
                "{what}: {a} vs {b}"
            );
        };
        close(got.w, want.w, "w");
        close(got.ll, want.ll, "ll");
        for j in 0..4 {
            close(got.a[j], want.a[j], "a");
            close(got.rx[j], want.rx[j], "rx");
            close(got.ry[j], want.ry[j], "ry");
            close(got.rz[j], want.rz[j], "rz");
            // Eight lanes of AVX2 or of plain code: the same operations, the same bits.
            assert_eq!(got.a[j].to_bits(), generic.a[j].to_bits());
            assert_eq!(got.rz[j].to_bits(), generic.rz[j].to_bits());
        }
        assert_eq!(got.a[3], 0.0);
        assert_eq!(got.ll.to_bits(), generic.ll.to_bits());
    }
}
