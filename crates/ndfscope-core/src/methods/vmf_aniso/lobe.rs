//! One anisotropic lobe in the bake's working form, and its stored form: 5 numbers, the
//! weight and the major axis' angle packed as one integer, the mean in two octahedral
//! numbers, the two variances.

use super::{ANGLE_STEPS, LOBE_CHANNELS, VMIN, WEIGHT_STEPS};
use glam::{DVec3, Vec3};
use std::f32::consts::PI;

/// One lobe: weight `a`, mean `mu`, tangent axes `e1` and `e2 = mu x e1`, variances `v1`,
/// `v2` along them (of the Lambert azimuthal chart at `mu`). Weight 0 = unused.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Lobe {
    pub a: f32,
    pub mu: Vec3,
    pub e1: Vec3,
    pub v1: f32,
    pub v2: f32,
}

impl Lobe {
    pub fn e2(&self) -> Vec3 {
        self.mu.cross(self.e1)
    }

    /// A delta of weight `a` at `n` (both variances at the floor, 1e-6: vmf's kappa cap).
    pub fn delta(a: f32, n: Vec3) -> Lobe {
        Lobe {
            a,
            mu: n,
            e1: n.any_orthonormal_vector(),
            v1: VMIN,
            v2: VMIN,
        }
    }

    /// Its round equivalent's concentration, 2 / (v1 + v2): vmf's kappa of a round lobe.
    pub fn kappa(&self) -> f32 {
        2.0 / (self.v1 + self.v2)
    }

    /// The 5 stored numbers (all 0 for an unused lobe).
    pub fn store(&self, o: &mut [f32]) {
        let q = (self.a.clamp(0.0, 1.0) * WEIGHT_STEPS as f32).round() as u32;
        if self.a <= 0.0 || q == 0 {
            o.fill(0.0);
            return;
        }
        let [ox, oy] = oct_enc(self.mu);
        // The angle of e1 in the frame of the decoded mean, an axis (e1 and -e1 alike);
        // a round lobe stores 0.
        let mut s = 0u32;
        if self.v1 != self.v2 {
            let (t, b) = oct_dec([ox, oy]).any_orthonormal_pair();
            s = angle_step(self.e1.dot(t), self.e1.dot(b));
        }
        let packed = (q * ANGLE_STEPS + s) as f32;
        o.copy_from_slice(&[packed, ox, oy, self.v1, self.v2]);
    }

    /// A stored lobe back (weight 0 when unused).
    pub fn load(p: &[f32]) -> Lobe {
        let packed = p[0].max(0.0) as u32;
        let (q, s) = (packed / ANGLE_STEPS, packed % ANGLE_STEPS);
        let a = q as f32 / WEIGHT_STEPS as f32;
        if a <= 0.0 {
            return Lobe::default();
        }
        let mu = oct_dec([p[1], p[2]]);
        let (t, b) = mu.any_orthonormal_pair();
        let (c, sn) = angle_of_step(s);
        Lobe {
            a,
            mu,
            e1: (c * t + sn * b).normalize(),
            v1: p[3].max(VMIN),
            v2: p[4].max(VMIN),
        }
    }

    /// Its log-density (of the chart's Gaussian) at unit `n`, in f64.
    pub fn log_density(&self, n: DVec3, blur: f64) -> f64 {
        let (mu, e1) = (self.mu.as_dvec3(), self.e1.as_dvec3());
        let c = mu.dot(n);
        if c <= -1.0 + 1e-12 {
            return f64::NEG_INFINITY;
        }
        let (u, v) = (n.dot(e1), n.dot(mu.cross(e1)));
        let k1 = 1.0 / (self.v1 as f64 + blur.max(0.0));
        let k2 = 1.0 / (self.v2 as f64 + blur.max(0.0));
        log_norm(k1, k2) - (k1 * u * u + k2 * v * v) / (1.0 + c)
    }
}

/// The step of the axis (x, y) (a direction in a tangent frame, taken with either sign),
/// in 0..ANGLE_STEPS: round(phi / pi ANGLE_STEPS) for its angle phi in [0, pi). Made from
/// |phi| in [0, pi/2] with x >= 0, so that the mirror image (x, -y) gets exactly
/// ANGLE_STEPS minus the step (mod ANGLE_STEPS): a map and its green-flipped copy store
/// mirrored lobes bit for bit.
pub fn angle_step(x: f32, y: f32) -> u32 {
    let (x, y) = if x < 0.0 { (-x, -y) } else { (x, y) };
    let q = (y.abs().atan2(x) / PI * ANGLE_STEPS as f32).round() as u32;
    if y >= 0.0 || q == 0 {
        q
    } else {
        ANGLE_STEPS - q
    }
}

/// (cos, sin) of an axis' step: of s pi / ANGLE_STEPS up to pi/2, beyond it of the same
/// axis turned by -pi (cos and -sin of (ANGLE_STEPS - s) pi / ANGLE_STEPS), so that steps
/// s and ANGLE_STEPS - s give mirrored axes bit for bit.
pub fn angle_of_step(s: u32) -> (f32, f32) {
    let half = ANGLE_STEPS / 2;
    let s = s % ANGLE_STEPS;
    let th = |k: u32| k as f32 / ANGLE_STEPS as f32 * PI;
    if s == half {
        // Exactly (0, 1), where cos(pi / 2) in f32 is -4e-8: its own mirror image.
        (0.0, 1.0)
    } else if s < half {
        (th(s).cos(), th(s).sin())
    } else {
        let t = th(ANGLE_STEPS - s);
        (t.cos(), -t.sin())
    }
}

/// The log of the chart Gaussian's normaliser on the sphere,
/// ln(sqrt(k1 k2) / (2 pi (1 - exp(-(k1 + k2))))): vmf's `log_norm(kappa)` when k1 = k2.
pub fn log_norm(k1: f64, k2: f64) -> f64 {
    let s = k1 + k2;
    if s < 1e-9 {
        return -(4.0 * std::f64::consts::PI).ln();
    }
    0.5 * (k1 * k2).ln() - (2.0 * std::f64::consts::PI).ln() - (-(-s).exp_m1()).ln()
}

/// The lobes of one stored texel, used ones only, in stored order.
pub fn lobes(p: &[f32]) -> impl Iterator<Item = Lobe> + '_ {
    p.chunks_exact(LOBE_CHANNELS)
        .map(Lobe::load)
        .filter(|l| l.a > 0.0)
}

/// A unit vector in two octahedral numbers, each in [-1, 1].
pub fn oct_enc(n: Vec3) -> [f32; 2] {
    let p = n / (n.x.abs() + n.y.abs() + n.z.abs());
    if p.z < 0.0 {
        [(1.0 - p.y.abs()) * sign(p.x), (1.0 - p.x.abs()) * sign(p.y)]
    } else {
        [p.x, p.y]
    }
}

/// `oct_enc` undone (any two numbers give a unit vector).
pub fn oct_dec(e: [f32; 2]) -> Vec3 {
    let [x, y] = e;
    let z = 1.0 - x.abs() - y.abs();
    let (x, y) = if z < 0.0 {
        ((1.0 - y.abs()) * sign(x), (1.0 - x.abs()) * sign(y))
    } else {
        (x, y)
    };
    Vec3::new(x, y, z).normalize()
}

/// 1 for x >= 0 (also -0), else -1: WGSL's `select(-1, 1, x >= 0)`.
fn sign(x: f32) -> f32 {
    if x >= 0.0 { 1.0 } else { -1.0 }
}
