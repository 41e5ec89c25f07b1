//! The lobe, its stored form, and the E-step (eight normals in f32 lanes).

use super::*;

#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct L {
    pub(crate) a: f32,
    pub(crate) mu: Vec3,
    pub(crate) e1: Vec3,
    pub(crate) v1: f32,
    pub(crate) v2: f32,
}

impl L {
    pub(crate) fn e2(&self) -> Vec3 {
        self.mu.cross(self.e1)
    }
    pub(crate) fn read(p: &[f32]) -> L {
        L {
            a: p[0],
            mu: Vec3::new(p[1], p[2], p[3]),
            e1: Vec3::new(p[4], p[5], p[6]),
            v1: p[7],
            v2: p[8],
        }
    }
    pub(crate) fn write(&self, o: &mut [f32]) {
        let (m, e) = (self.mu, self.e1);
        o.copy_from_slice(&[self.a, m.x, m.y, m.z, e.x, e.y, e.z, self.v1, self.v2]);
    }
    pub(crate) fn delta(a: f32, mu: Vec3) -> L {
        L {
            a,
            mu,
            e1: mu.any_orthonormal_vector(),
            v1: VMIN,
            v2: VMIN,
        }
    }
    /// Convolved with Blinn-Phong `alpha`, at `h` (f64).
    pub(crate) fn specular(&self, h: DVec3, alpha: f64) -> f64 {
        let mu = self.mu.as_dvec3();
        let c = mu.dot(h);
        if c <= 0.0 || self.a <= 0.0 {
            return 0.0;
        }
        let e1 = self.e1.as_dvec3();
        let e2 = mu.cross(e1);
        let a1 = 1.0 / (self.v1 as f64 + 1.0 / alpha);
        let a2 = 1.0 / (self.v2 as f64 + 1.0 / alpha);
        let (u, v) = (h.dot(e1), h.dot(e2));
        let t = u * u + v * v;
        let (c2, s2) = if t > 0.0 {
            (u * u / t, v * v / t)
        } else {
            (1.0, 0.0)
        };
        self.a as f64 * ((a1 + 1.0) * (a2 + 1.0)).sqrt() / (2.0 * std::f64::consts::PI)
            * c.powf(a1 * c2 + a2 * s2)
    }
}

pub(crate) fn oct_enc(n: Vec3) -> [f32; 2] {
    let p = n / (n.x.abs() + n.y.abs() + n.z.abs());
    if p.z < 0.0 {
        [
            (1.0 - p.y.abs()) * p.x.signum(),
            (1.0 - p.x.abs()) * p.y.signum(),
        ]
    } else {
        [p.x, p.y]
    }
}

pub(crate) fn oct_dec(e: [f32; 2]) -> Vec3 {
    let [x, y] = e;
    let z = 1.0 - x.abs() - y.abs();
    let (x, y) = if z < 0.0 {
        ((1.0 - y.abs()) * x.signum(), (1.0 - x.abs()) * y.signum())
    } else {
        (x, y)
    };
    Vec3::new(x, y, z).normalize()
}

/// The 6 stored floats of a lobe.
pub(crate) fn encode(l: &L, o: &mut [f32]) {
    if l.a <= 0.0 {
        o.fill(0.0);
        return;
    }
    let [ox, oy] = oct_enc(l.mu);
    // A round lobe (every delta) has no axis to store.
    let mut phi = 0.0;
    if l.v1 != l.v2 {
        let (t, b) = oct_dec([ox, oy]).any_orthonormal_pair();
        phi = l.e1.dot(b).atan2(l.e1.dot(t));
        if phi < 0.0 {
            phi += std::f32::consts::PI;
        }
    }
    o.copy_from_slice(&[l.a, ox, oy, phi, l.v1, l.v2]);
}

/// A stored lobe back; `q16`: the octahedral numbers and the angle in 16 bits first.
pub(crate) fn decode(p: &[f32], q16: bool) -> L {
    let q = |x: f32, lo: f32, hi: f32| {
        if !q16 {
            return x;
        }
        let s = ((x - lo) / (hi - lo) * 65535.0).round().clamp(0.0, 65535.0);
        lo + s / 65535.0 * (hi - lo)
    };
    let mu = oct_dec([q(p[1], -1.0, 1.0), q(p[2], -1.0, 1.0)]);
    let (t, b) = mu.any_orthonormal_pair();
    let phi = q(p[3], 0.0, std::f32::consts::PI);
    let e1 = (phi.cos() * t + phi.sin() * b).normalize();
    L {
        a: p[0],
        mu,
        e1,
        v1: p[4],
        v2: p[5],
    }
}

// ---------------------------------------------------------------------------------------
// The E-step.

pub(crate) struct EP<const K: usize> {
    pub(crate) c: [f32; K],
    pub(crate) k1: [f32; K],
    pub(crate) k2: [f32; K],
    pub(crate) mu: [[f32; 3]; K],
    pub(crate) e1: [[f32; 3]; K],
    pub(crate) e2: [[f32; 3]; K],
}

impl<const K: usize> EP<K> {
    pub(crate) fn new(m: &[L; K]) -> Self {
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
                let (k1, k2) = (k1 as f64, k2 as f64);
                (0.5 * (k1 * k2).ln()
                    - (2.0 * std::f64::consts::PI).ln()
                    - (-(-(k1 + k2)).exp_m1()).ln()) as f32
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
pub(crate) struct Acc<const K: usize> {
    pub(crate) s: [[f64; 7]; K],
    pub(crate) ll: f64,
    pub(crate) w: f64,
    pub(crate) visits: u64,
}

impl<const K: usize> Acc<K> {
    pub(crate) fn zero() -> Self {
        Acc {
            s: [[0.0; 7]; K],
            ll: 0.0,
            w: 0.0,
            visits: 0,
        }
    }
    pub(crate) fn add(mut self, o: Self) -> Self {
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

pub(crate) struct Lanes<const K: usize> {
    pub(crate) s: [[F8; 7]; K],
    pub(crate) ll: F8,
    pub(crate) w: F8,
}

impl<const K: usize> Lanes<K> {
    pub(crate) fn zero() -> Self {
        Lanes {
            s: [[F8::splat(0.0); 7]; K],
            ll: F8::splat(0.0),
            w: F8::splat(0.0),
        }
    }
    pub(crate) fn flush(&mut self, scale: f32, acc: &mut Acc<K>) {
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
pub(crate) fn block<const K: usize>(p: &EP<K>, x: F8, y: F8, z: F8, w: F8, la: &mut Lanes<K>) {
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

pub(crate) fn lane(v: &[f32], i: usize) -> F8 {
    F8(v[i..i + LANES].try_into().unwrap())
}

#[inline(always)]
pub(crate) fn run_body<const K: usize>(p: &EP<K>, s: [&[f32]; 4], scale: f32, acc: &mut Acc<K>) {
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
pub(crate) fn run_avx2<const K: usize>(p: &EP<K>, s: [&[f32]; 4], scale: f32, acc: &mut Acc<K>) {
    run_body(p, s, scale, acc)
}

pub(crate) fn run<const K: usize>(p: &EP<K>, s: [&[f32]; 4], scale: f32, acc: &mut Acc<K>) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, checked just above.
        return unsafe { run_avx2(p, s, scale, acc) };
    }
    run_body(p, s, scale, acc)
}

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
}
