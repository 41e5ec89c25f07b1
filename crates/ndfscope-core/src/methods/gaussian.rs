//! **3D Gaussian of normals** (Olano & North 1997, "normal distribution mapping").
//!
//! Stores: the first and second moments of the normals, M1 = E[n] (3 numbers) and
//! M2 = E[n n^T] (6: xx, yy, zz, xy, xz, yz): 9 numbers, all averaged by the MIP
//! reduction, so the pyramid is exact for these moments.
//!
//! Evaluates: a Gaussian in 3D, Sigma = M2 - M1 M1^T + (1/alpha) I (the base lobe as a
//! Gaussian of variance 1/alpha; convolution adds covariances), restricted to the unit
//! sphere of half vectors: f_A(h) = G(h) / Z with
//! G(h) = exp(-1/2 (h - M1)^T Sigma^-1 (h - M1)) and Z = the integral of G over the
//! sphere, so that f_A is a density. Diffuse: max(0, M1.l)/pi, exact for the unclamped
//! cosine. At level 0 (M1 = n, Sigma = I/alpha) G(h) = exp(-alpha (1 - n.h)): a vMF
//! lobe of concentration alpha, close to Blinn-Phong (the peak is alpha/(alpha+1) of it:
//! 11% low at alpha = 8, 0.2% at 512). Its NDF is the same Gaussian with the blur
//! variance in place of 1/alpha (at least 1e-6 = 1/KAPPA_CAP, so a single normal shows as
//! a vMF of concentration at most 1e6), normalised on the sphere the same way.
//!
//! Computing Z: where Sigma = s I (level 0, round footprints) exactly,
//! Z = 2 pi s/d (exp(-(1-d)^2/(2s)) - exp(-(1+d)^2/(2s))), d = |M1|. Otherwise Z is
//! the density of |x| at 1 for x ~ N(M1, Sigma), times (2 pi)^(3/2) sqrt(det Sigma):
//! a one-dimensional quantity, whatever the shape of G on the sphere (one peak, a ring,
//! two peaks). That density is the inverse Laplace transform of the closed-form
//! transform E[exp(-t |x|^2)] = prod_i (1 + 2 s_i t)^(-1/2) exp(-m_i^2 t / (1 + 2 s_i t))
//! (s_i, m_i: eigenvalues of Sigma and M1 in its eigenframe), taken by a trapezoid rule
//! on a contour through the saddle point that bends like the path of steepest descent:
//! after a 3x3 eigen-solve (the isolated eigenvalue in closed form, the other two by one
//! exact rotation; [`sym3::eigen`]) and a Newton search for the saddle in f64, at most
//! 64 nodes (12 to 16 on average), eight at a time in f32 lanes in the saddle's frame
//! (no cancellation), each one complex square root (its branch told by the signs of
//! Re(1 + 2 s_i t), so no complex logarithm) and one lane log, exp and sin_cos
//! ([`crate::numerics::laplace`]); about 0.6 us a lobe, against 1.3 to 1.8 us for the
//! f64 nodes and Jacobi rotations before. Measured against a brute-force sphere
//! quadrature (4M-point Fibonacci grid, itself exact to 1e-7) over round, elongated
//! (variance ratio up to 1000), ring-shaped and two-peaked (V-grooves of 5 to 60
//! degrees) footprints and nearly uniform ones (M1 ~ 0), alpha 1 to 1024 and GGX
//! roughness 0.2 to 1, its worst relative error is 9.7e-6, the trapezoid rule's own (the
//! f64 nodes gave the same); the tests assert 1e-4 (Z scales the whole lobe, so that is a
//! 1e-4 relative error in every pixel's specular term, below a tenth of one 8-bit display
//! step).
//! Z is not tabulated: it depends on five numbers (the three variances and the centre's
//! direction in their frame, not only its length), and the saddlepoint approximation
//! with its first correction, the cheap base a small table would correct, is off by
//! 1e-3 (median) to 1e-1 on footprints of unit normals, and its error is not a function
//! of the standardized cumulants (lobes of equal third and fourth cumulants differ by
//! 0.1 in it).
//!
//! Gets right: anisotropy, and, because the centre of the Gaussian lies inside the
//! sphere, a V-groove can show its two peaks on the sphere.
//!
//! Gets wrong: one Gaussian only: the two peaks of a V-groove are smeared and their
//! depth depends on alpha; a Gaussian is not a Blinn-Phong lobe; the normalisation Z is
//! a non-trivial integral per evaluation. Covariance eigenvalues below 1e-6 are f32
//! rounding of M2 - M1 M1^T and count as 0.
//!
//! Under GGX: stores M1, M2 and alpha^2 (10 numbers), all averaged. GGX has no finite
//! slope variance; the stand-in is the Gaussian of the same peak (a GGX lobe of alpha
//! peaks at 1/(pi alpha^2), a vMF of concentration 1/v at 1/(2 pi v)), so the added
//! variance is v = R_k alpha^2 / 2 in place of 1/alpha. The lobe stays a Gaussian: its
//! tails are far lighter than GGX's, which is this method's error at level 0: measured
//! 4.1e-2 of the peak (RMSE / max) against the ground truth at roughness 0.3.
//!
//! Source: M. Olano and M. North, "Normal distribution mapping", UNC TR 97-041, 1997.

use super::Base;
use super::{
    EnvRead, Evaluator, Expect, KAPPA_CAP, Method, MethodEntry, MethodInfo, MethodSettings, Stat,
    TableRow, Texel, VGroove,
};
use crate::numerics::laplace::ln_z;
use crate::numerics::sym3;
use glam::Vec3;
use std::cell::Cell;
use std::sync::Arc;

pub static INFO: MethodInfo = MethodInfo {
    id: "gaussian",
    name: "3D Gaussian of normals (Olano & North)",
    source: include_str!("gaussian.rs"),
    wgsl: include_str!("gaussian.wgsl"),
    settings: &[],
    default_pane: true,
    color: None,
    expect: Expect {
        exact_at_level0: false,
        lobe_is_density: true,
        vgroove: VGroove::TwoPeaks,
        filters_the_ndf: true,
    },
    table: TableRow {
        stores: "E[n], E[nn^T] (9)",
        right: "anisotropy; a V-groove shows two peaks on the sphere",
        wrong: "one Gaussian; vMF, not Blinn-Phong, at level 0 (11% off at alpha 8); the normalisation Z is a contour integral per lobe (about 0.6 µs on the CPU)",
    },
    env: EnvRead::Quadrature,
    rule: None,
};

pub const ENTRY: MethodEntry = MethodEntry {
    info: &INFO,
    make: |_s: &MethodSettings| Arc::new(Gaussian),
};

pub struct Gaussian;

/// Covariance eigenvalues below this are rounding noise of M2 - M1 M1^T (f32) and count as 0.
pub const COV_NOISE: f64 = 1e-6;
/// Smallest variance added to the covariance (the ndf at blur 0): 1 / KAPPA_CAP.
pub const MIN_EXTRA: f64 = 1.0 / KAPPA_CAP as f64;
/// Largest variance added (alpha -> 0): the lobe is then nearly uniform.
pub const MAX_EXTRA: f64 = 1e3;

impl Method for Gaussian {
    fn info(&self) -> &'static MethodInfo {
        &INFO
    }
    fn channels(&self) -> usize {
        9
    }
    fn encode(&self, n: Vec3, out: &mut [f32]) {
        out.copy_from_slice(&[
            n.x,
            n.y,
            n.z,
            n.x * n.x,
            n.y * n.y,
            n.z * n.z,
            n.x * n.y,
            n.x * n.z,
            n.y * n.z,
        ]);
    }
    fn with_base(self: Arc<Self>, base: Base) -> Arc<dyn Method> {
        match base {
            Base::BlinnPhong => self,
            Base::Ggx { roughness } => Arc::new(GaussianGgx { roughness }),
        }
    }
    fn evaluator(&self, alpha: f32) -> Box<dyn Evaluator> {
        Box::new(GaussianEval { alpha, ggx: false })
    }
}

/// The Gaussian method under GGX: M1, M2 and alpha^2, all averaged.
pub struct GaussianGgx {
    roughness: f32,
}

impl Method for GaussianGgx {
    fn info(&self) -> &'static MethodInfo {
        &INFO
    }
    fn channels(&self) -> usize {
        10
    }
    fn ggx_roughness(&self) -> Option<f32> {
        Some(self.roughness)
    }
    fn with_base(self: Arc<Self>, base: Base) -> Arc<dyn Method> {
        match base {
            Base::BlinnPhong => Arc::new(Gaussian),
            Base::Ggx { roughness } => Arc::new(GaussianGgx { roughness }),
        }
    }
    fn encode(&self, n: Vec3, out: &mut [f32]) {
        self.encode_texel(n, self.roughness, out)
    }
    fn encode_texel(&self, n: Vec3, r: f32, out: &mut [f32]) {
        Gaussian.encode(n, &mut out[..9]);
        let a = crate::lobes::ggx::alpha_from_roughness(r);
        out[9] = a * a;
    }
    fn evaluator(&self, _alpha: f32) -> Box<dyn Evaluator> {
        Box::new(GaussianEval {
            alpha: 0.0,
            ggx: true,
        })
    }
}

/// `x` limited to `[lo, hi]`, `lo` when `x` is NaN.
fn sane(x: f64, lo: f64, hi: f64) -> f64 {
    if x >= lo { x.min(hi) } else { lo }
}

/// The covariance M2 - M1 M1^T of the 9 moments (M1, then M2 as xx, yy, zz, xy, xz, yz),
/// in the same order as M2.
pub fn covariance(q: &[f64; 9]) -> [f64; 6] {
    let m = [q[0], q[1], q[2]];
    [
        q[3] - m[0] * m[0],
        q[4] - m[1] * m[1],
        q[5] - m[2] * m[2],
        q[6] - m[0] * m[1],
        q[7] - m[0] * m[2],
        q[8] - m[1] * m[2],
    ]
}

/// The Gaussian of one texel's parameters, in the eigenframe of its covariance.
#[derive(Clone, Copy, Debug)]
pub struct Lobe {
    /// M1 (the centre, inside the sphere).
    pub m: [f64; 3],
    /// Eigenvalues of the covariance M2 - M1 M1^T (clamped at 0, noise snapped to 0).
    pub cov: [f64; 3],
    /// Unit eigenvectors matching `cov`.
    pub axes: [[f64; 3]; 3],
    /// Eigenvalues of Sigma: `cov` plus the added variance.
    pub var: [f64; 3],
    /// M1 in the eigenframe.
    pub mu: [f64; 3],
    /// ln Z, Z = the integral of G over the unit sphere.
    pub ln_z: f64,
}

impl Lobe {
    /// The lobe of parameters `p` (9 numbers) with `extra` variance added isotropically
    /// (clamped to [MIN_EXTRA, MAX_EXTRA]). Non-finite parameters read as the normal z.
    pub fn new(p: &[f32], extra: f64) -> Lobe {
        let mut q = [0.0f64; 9];
        let finite = p.len() >= 9 && p[..9].iter().all(|x| x.is_finite());
        if finite {
            for (d, s) in q.iter_mut().zip(p) {
                *d = *s as f64;
            }
        } else {
            q = [0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0];
        }
        let m = [q[0], q[1], q[2]];
        let (mut cov, axes) = sym3::eigen(covariance(&q));
        for e in cov.iter_mut() {
            if e.is_nan() || *e <= COV_NOISE {
                *e = 0.0;
            }
        }
        let extra = sane(extra, MIN_EXTRA, MAX_EXTRA);
        let var = cov.map(|e| e + extra);
        let mu = axes.map(|a| a[0] * m[0] + a[1] * m[1] + a[2] * m[2]);
        let ln_z = ln_z(var, mu);
        Lobe {
            m,
            cov,
            axes,
            var,
            mu,
            ln_z,
        }
    }

    /// -1/2 (h - M1)^T Sigma^-1 (h - M1), i.e. ln G(h), for the direction of `h`
    /// (normalised in f64; a zero or non-finite `h` reads as the normal z).
    #[inline]
    pub fn ln_g(&self, h: Vec3) -> f64 {
        let mut h = [h.x as f64, h.y as f64, h.z as f64];
        let len = (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt();
        if len > 0.0 && len.is_finite() {
            h = h.map(|x| x / len);
        } else {
            h = [0.0, 0.0, 1.0];
        }
        let d = [h[0] - self.m[0], h[1] - self.m[1], h[2] - self.m[2]];
        let mut q = 0.0;
        for i in 0..3 {
            let a = self.axes[i];
            let t = a[0] * d[0] + a[1] * d[1] + a[2] * d[2];
            q += t * t / self.var[i];
        }
        -0.5 * q
    }

    /// The density G(h) / Z on the sphere.
    #[inline]
    pub fn density(&self, h: Vec3) -> f32 {
        let v = (self.ln_g(h) - self.ln_z).exp();
        if v.is_finite() { v as f32 } else { 0.0 }
    }
}

struct GaussianEval {
    alpha: f32,
    /// Built for GGX: the base lobe's variance is half the stored alpha^2.
    ggx: bool,
}

impl GaussianEval {
    /// The base lobe's variance: 1/alpha (Blinn-Phong), or, built for GGX, half the
    /// stored mean alpha^2.
    fn extra(&self, p: &[f32]) -> f64 {
        if self.ggx {
            0.5 * p.get(9).copied().unwrap_or(1.0) as f64
        } else {
            1.0 / self.alpha as f64
        }
    }
}

/// A texel: its specular lobe (eigen-system and Z) made on first use, and its NDF's
/// lobe at the last blur asked for.
struct GaussianTexel<'a> {
    p: &'a [f32],
    extra: f64,
    spec: Cell<Option<Lobe>>,
    ndf: Cell<Option<(u32, Lobe)>>,
}

impl Texel for GaussianTexel<'_> {
    fn specular(&self, h: Vec3) -> f32 {
        let lobe = self.spec.get().unwrap_or_else(|| {
            let l = Lobe::new(self.p, self.extra);
            self.spec.set(Some(l));
            l
        });
        lobe.density(h)
    }
    fn diffuse(&self, l: Vec3) -> f32 {
        let p = self.p;
        let m = Vec3::new(p[0], p[1], p[2]);
        let v = m.dot(l).max(0.0) / std::f32::consts::PI;
        if v.is_finite() { v } else { 0.0 }
    }
    fn ndf(&self, n: Vec3, blur: f32) -> f32 {
        let lobe = match self.ndf.get() {
            Some((b, l)) if b == blur.to_bits() => l,
            _ => {
                let l = Lobe::new(self.p, blur as f64);
                self.ndf.set(Some((blur.to_bits(), l)));
                l
            }
        };
        lobe.density(n)
    }
}

impl Evaluator for GaussianEval {
    fn prepare<'a>(&'a self, p: &'a [f32]) -> Box<dyn Texel + 'a> {
        Box::new(GaussianTexel {
            p,
            extra: self.extra(p),
            spec: Cell::new(None),
            ndf: Cell::new(None),
        })
    }
    fn stats(&self, p: &[f32]) -> Vec<Stat> {
        let lobe = Lobe::new(p, self.extra(p));
        let m = lobe.m;
        let len = (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]).sqrt();
        let mut cov = lobe.cov;
        cov.sort_by(|a, b| b.total_cmp(a));
        vec![
            Stat::new("M1 (mean normal)", m.map(|x| x as f32).to_vec()),
            Stat::new("|M1|", vec![len as f32]),
            Stat::new("covariance eigenvalues", cov.map(|x| x as f32).to_vec()),
            Stat::new(
                "Z (sphere integral of G, with 1/alpha)",
                vec![lobe.ln_z.exp() as f32],
            ),
        ]
    }
}

#[cfg(test)]
mod tests;
