//! [`Lighting`]: what evaluation under an environment needs, made once per environment:
//! the clipped texels, the SH projection of E', the prefilter ladder, and (per view) the
//! SH projection of E' in half-vector terms.

use super::image::{Environment, row_above_horizon};
use super::prefilter::Ladder;
use crate::lobes::brdf::half_vector;
use crate::lobes::sh::{self, MAX_COEFFS, MAX_ORDER};
use crate::lobes::{GgxLobe, PhongLobe};
use glam::Vec3;
use std::sync::{Arc, RwLock};

/// One texel of the clipped environment: the direction of its centre and its power
/// E dOmega (per channel).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnvTexel {
    pub dir: Vec3,
    pub power: Vec3,
}

/// The environment made ready for evaluation (see the module docs of [`crate::lighting`]).
pub struct Lighting {
    /// The environment's description.
    pub source: String,
    /// The environment's size.
    pub size: (usize, usize),
    texels: Vec<EnvTexel>,
    sh: Vec<Vec3>,
    ladder: Ladder,
    /// g_lm(v) per view asked for (a few; the texel-aligned view has one).
    half: RwLock<Vec<HalfEntry>>,
}

/// One view's half-vector projection, keyed by the bits of v.
type HalfEntry = ([u32; 3], Arc<[Vec3]>);

/// The views whose half-vector projection is kept.
const HALF_CACHE: usize = 16;

impl Lighting {
    /// Makes the clipped texel list, the SH projection up to order 12 and the prefilter
    /// ladder of `env`. `progress` goes from 0 to 1 (the ladder is most of the work).
    pub fn new(env: &Environment, progress: &(dyn Fn(f32) + Sync)) -> Lighting {
        let clipped = env.clipped();
        let mut texels = Vec::new();
        for j in 0..env.height {
            if !row_above_horizon(env.height, j) {
                continue;
            }
            let dw = env.solid_angle(j) as f32;
            for i in 0..env.width {
                let e = env.at(i, j);
                if e != Vec3::ZERO {
                    texels.push(EnvTexel {
                        dir: env.direction(i, j),
                        power: e * dw,
                    });
                }
            }
        }
        let sh = project(&texels, |t| t.dir);
        progress(0.05);
        let ladder = Ladder::new(&clipped, &|f| progress(0.05 + 0.95 * f));
        progress(1.0);
        Lighting {
            source: env.source.clone(),
            size: (env.width, env.height),
            texels,
            sh,
            ladder,
            half: RwLock::new(Vec::new()),
        }
    }

    /// The clipped texels with non-zero power (rows above the horizon).
    pub fn texels(&self) -> &[EnvTexel] {
        &self.texels
    }

    /// e_lm = sum_j E'_j dOmega_j Y_lm(omega_j), bands 0..=12 (index l*l + l + m).
    pub fn sh(&self) -> &[Vec3] {
        &self.sh
    }

    /// The prefilter ladder.
    pub fn ladder(&self) -> &Ladder {
        &self.ladder
    }

    /// E'_kappa(d): the clipped environment convolved with the normalised vMF lobe of
    /// concentration `kappa` about `d` ([`Ladder::lookup`]).
    pub fn prefiltered(&self, d: Vec3, kappa: f32) -> Vec3 {
        self.ladder.lookup(d, kappa)
    }

    /// sum_j E'_j dOmega_j f(omega_j): a function of the light direction integrated
    /// against the clipped environment.
    pub fn over_l(&self, f: impl Fn(Vec3) -> f32) -> Vec3 {
        self.texels.iter().map(|t| t.power * f(t.dir)).sum()
    }

    /// sum_j E'_j dOmega_j f(h_j), h_j = normalize(omega_j + v): a lobe over half vectors
    /// integrated against the clipped environment (dl, not dh: no Jacobian to add).
    pub fn over_h(&self, v: Vec3, f: impl Fn(Vec3) -> f32) -> Vec3 {
        self.texels
            .iter()
            .map(|t| t.power * f(half_vector(t.dir, v)))
            .sum()
    }

    /// g_lm(v) = sum_j E'_j dOmega_j Y_lm(normalize(omega_j + v)), bands 0..=12: the
    /// environment projected in half-vector terms for the view v, so that for any lobe
    /// f(h) = sum f_lm Y_lm(h), int E'(l) f(h(l)) dl = sum f_lm g_lm(v) exactly. Kept for
    /// the last 16 views asked for.
    pub fn half_sh(&self, v: Vec3) -> Arc<[Vec3]> {
        let key = v.to_array().map(f32::to_bits);
        if let Some((_, g)) = self.half.read().unwrap().iter().find(|(k, _)| *k == key) {
            return g.clone();
        }
        let g: Arc<[Vec3]> = project(&self.texels, |t| half_vector(t.dir, v)).into();
        let mut cache = self.half.write().unwrap();
        if cache.len() >= HALF_CACHE {
            cache.remove(0);
        }
        cache.push((key, g.clone()));
        g
    }

    /// One lobe over half vectors, of unit mass, with axis `axis` and vMF concentration
    /// `kappa`, under the environment, by the warp: moved to the reflection direction
    /// r = 2 (v . mu) mu - v with concentration kappa / (4 mu . v), looked up in the
    /// prefiltered environment, times the lobe's mass in l-space 4 E[h . v] = 4 c (mu . v),
    /// c = `mean_cos` = E[mu . h] of the lobe. Zero when mu . v <= 0.
    pub fn warped_lobe(&self, v: Vec3, axis: Vec3, kappa: f32, mean_cos: f32) -> Vec3 {
        let mv = axis.dot(v);
        if mv <= 0.0 {
            return Vec3::ZERO;
        }
        let r = (2.0 * mv * axis - v).normalize_or(axis);
        self.prefiltered(r, kappa / (4.0 * mv)) * (4.0 * mean_cos * mv)
    }

    /// A mixture of Blinn-Phong lobes under the environment: each as the vMF of kappa =
    /// its exponent, warped ([`Lighting::warped_lobe`]), mean cosine (a + 1)/(a + 2).
    pub fn phong(&self, v: Vec3, lobes: &[PhongLobe]) -> Vec3 {
        lobes
            .iter()
            .map(|l| {
                let a = l.exponent.max(0.0);
                self.warped_lobe(v, l.axis, a, phong_mean_cos(a)) * l.w
            })
            .sum()
    }

    /// A mixture of GGX lobes under the environment: each as the vMF of kappa = 2 /
    /// alpha^2 (the same peak), warped, with GGX's own mean cosine ([`ggx_mean_cos`]).
    pub fn ggx(&self, v: Vec3, lobes: &[GgxLobe]) -> Vec3 {
        lobes
            .iter()
            .map(|l| {
                let a = l.alpha.max(crate::lobes::ggx::ALPHA_MIN);
                self.warped_lobe(v, l.axis, ggx_kappa(a), ggx_mean_cos(a)) * l.w
            })
            .sum()
    }
}

/// sum over texels of power * Y_lm(dir(t)), bands 0..=12, f64 sums.
fn project(texels: &[EnvTexel], dir: impl Fn(&EnvTexel) -> Vec3) -> Vec<Vec3> {
    let mut acc = vec![[0.0f64; 3]; MAX_COEFFS];
    let mut y = [0.0f64; MAX_COEFFS];
    for t in texels {
        let d = dir(t);
        sh::eval_f64(MAX_ORDER, [d.x as f64, d.y as f64, d.z as f64], &mut y);
        let p = [t.power.x as f64, t.power.y as f64, t.power.z as f64];
        for (a, yi) in acc.iter_mut().zip(&y) {
            a[0] += p[0] * yi;
            a[1] += p[1] * yi;
            a[2] += p[2] * yi;
        }
    }
    acc.iter()
        .map(|a| Vec3::new(a[0] as f32, a[1] as f32, a[2] as f32))
        .collect()
}

/// E[mu . h] of the Blinn-Phong lobe of exponent a: (a + 1) / (a + 2).
#[inline]
pub fn phong_mean_cos(a: f32) -> f32 {
    (a + 1.0) / (a + 2.0)
}

/// The vMF concentration standing for the GGX lobe of `alpha`: 2 / alpha^2, the
/// concentration of the same peak (GGX's 1 / (pi alpha^2), the vMF's kappa / (2 pi)).
#[inline]
pub fn ggx_kappa(alpha: f32) -> f32 {
    2.0 / (alpha * alpha)
}

/// E[mu . h] of the GGX lobe k_alpha: 2 pi int_0^1 D(t) t^2 dt
/// = (1 - alpha^2 artanh(b) / b) / b^2 with b = sqrt(1 - alpha^2) (2/3 at alpha = 1; a
/// series near it).
pub fn ggx_mean_cos(alpha: f32) -> f32 {
    let a2 = (alpha as f64).clamp(1e-6, 1.0).powi(2);
    let b2 = 1.0 - a2;
    if b2 < 1e-4 {
        return (2.0 / 3.0 + 2.0 * b2 / 15.0) as f32;
    }
    let b = b2.sqrt();
    ((1.0 - a2 * b.atanh() / b) / b2) as f32
}
