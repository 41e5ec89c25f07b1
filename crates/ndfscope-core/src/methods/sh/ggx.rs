//! Spherical harmonics under GGX (MATH.md, "GGX base lobe and roughness maps"): with a
//! roughness that varies from texel to texel the lobe's Funk-Hecke factors differ per
//! texel, so they move into the parameters, which stay linear:
//! q_lm = lambda_l(alpha_x) Y_lm(n_x), averaged by R_k, and f_A(h) = max(0, sum_lm q_lm
//! Y_lm(h)) is R_k of every texel's own truncated lobe. lambda_l(alpha) of the GGX lobe
//! comes from [`crate::lobes::ggx::LambdaTable`] (quadrature, interpolated over the roughness;
//! within 2e-5 of the quadrature). The diffuse term keeps its own unweighted bands 0..2
//! (9 more numbers, whatever L), evaluated with the clamped cosine's factors 1, 2/3,
//! 1/4; one last number, R_k r, serves the NDF view only: its bands are q_lm divided by
//! lambda_l of that mean roughness (exact for a constant roughness; a band whose factor
//! is below 1e-3 is left out). (L+1)^2 + 10 numbers in all.

use super::{INFO, SH_ORDER, Sh, per_coeff};
use crate::lobes::brdf::diffuse_lambdas;
use crate::lobes::ggx::LambdaTable;
use crate::lobes::sh::{self, MAX_COEFFS, coeff_count};
use crate::methods::{BakeKey, Base, Evaluator, Method, MethodInfo, Stat, Texel};
use glam::Vec3;
use std::cell::Cell;
use std::sync::Arc;

/// Unweighted bands kept for the diffuse term: 0..=2, 9 numbers.
pub const DIFFUSE_COEFFS: usize = 9;

/// The SH method of order L under GGX.
pub struct ShGgx {
    order: usize,
    roughness: f32,
    table: Arc<LambdaTable>,
}

impl ShGgx {
    pub fn new(order: usize, roughness: f32) -> Self {
        let order = SH_ORDER.clamp(order);
        ShGgx {
            order,
            roughness,
            table: Arc::new(LambdaTable::new(order)),
        }
    }

    fn spec_count(&self) -> usize {
        coeff_count(self.order)
    }
}

impl Method for ShGgx {
    fn info(&self) -> &'static MethodInfo {
        &INFO
    }
    fn channels(&self) -> usize {
        self.spec_count() + DIFFUSE_COEFFS + 1
    }
    fn base(&self) -> Base {
        Base::Ggx {
            roughness: self.roughness,
        }
    }
    fn bake_key(&self) -> BakeKey {
        crate::methods::base::ggx_key(INFO.id, vec![self.order], self.roughness)
    }
    fn with_base(self: Arc<Self>, base: Base) -> Arc<dyn Method> {
        match base {
            Base::BlinnPhong => Arc::new(Sh::new(self.order)),
            Base::Ggx { roughness } if roughness == self.roughness => self,
            Base::Ggx { roughness } => Arc::new(ShGgx {
                order: self.order,
                roughness,
                table: self.table.clone(),
            }),
        }
    }
    fn encode(&self, n: Vec3, out: &mut [f32]) {
        self.encode_texel(n, self.roughness, out)
    }
    fn encode_texel(&self, n: Vec3, r: f32, out: &mut [f32]) {
        let nc = self.spec_count();
        let mut y = [0.0f32; MAX_COEFFS];
        sh::eval(self.order.max(2), n, &mut y);
        let mut lam = [0.0f32; sh::MAX_ORDER + 1];
        self.table.at(r, &mut lam[..=self.order]);
        for l in 0..=self.order {
            for i in l * l..(l + 1) * (l + 1) {
                out[i] = lam[l] * y[i];
            }
        }
        out[nc..nc + DIFFUSE_COEFFS].copy_from_slice(&y[..DIFFUSE_COEFFS]);
        out[nc + DIFFUSE_COEFFS] = r;
    }
    fn evaluator(&self, _alpha: f32) -> Box<dyn Evaluator> {
        Box::new(ShGgxEval {
            order: self.order,
            diff: per_coeff(&diffuse_lambdas(2)),
            table: self.table.clone(),
        })
    }
}

/// Evaluation of order-L GGX coefficients.
pub struct ShGgxEval {
    order: usize,
    diff: [f32; MAX_COEFFS],
    table: Arc<LambdaTable>,
}

impl ShGgxEval {
    /// The specular series before the clamp.
    pub fn specular_unclamped(&self, p: &[f32], h: Vec3) -> f32 {
        let n = coeff_count(self.order).min(p.len());
        let mut y = [0.0f32; MAX_COEFFS];
        sh::eval(self.order, h, &mut y);
        p[..n].iter().zip(&y).map(|(a, b)| a * b).sum()
    }

    /// The diffuse series (bands 0..=2) before the clamp.
    pub fn diffuse_unclamped(&self, p: &[f32], l: Vec3) -> f32 {
        let nc = coeff_count(self.order);
        let Some(d) = p.get(nc..nc + DIFFUSE_COEFFS) else {
            return 0.0;
        };
        let mut y = [0.0f32; DIFFUSE_COEFFS];
        sh::eval(2, l, &mut y);
        (0..DIFFUSE_COEFFS)
            .map(|i| self.diff[i] * d[i] * y[i])
            .sum()
    }

    /// The NDF series: q_lm / lambda_l(R_k r), damped by exp(-l(l+1) blur / 2).
    fn ndf_factors(&self, p: &[f32], blur: f32) -> [f32; MAX_COEFFS] {
        let nc = coeff_count(self.order);
        let r = p.get(nc + DIFFUSE_COEFFS).copied().unwrap_or(0.0);
        let mut lam = [0.0f32; sh::MAX_ORDER + 1];
        self.table.at(r, &mut lam[..=self.order]);
        let mut g = [0.0f32; MAX_COEFFS];
        let blur = blur.max(0.0);
        for l in 0..=self.order {
            let v = if lam[l].abs() < 1e-3 {
                0.0
            } else {
                (-((l * (l + 1)) as f32) * blur * 0.5).exp() / lam[l]
            };
            g[l * l..(l + 1) * (l + 1)].fill(v);
        }
        g
    }
}

struct ShGgxTexel<'a> {
    e: &'a ShGgxEval,
    p: &'a [f32],
    blur: Cell<Option<(u32, [f32; MAX_COEFFS])>>,
}

impl Texel for ShGgxTexel<'_> {
    fn specular(&self, h: Vec3) -> f32 {
        self.e.specular_unclamped(self.p, h).max(0.0)
    }
    fn diffuse(&self, l: Vec3) -> f32 {
        self.e.diffuse_unclamped(self.p, l).max(0.0)
    }
    fn ndf(&self, n: Vec3, blur: f32) -> f32 {
        let g = match self.blur.get() {
            Some((b, g)) if b == blur.to_bits() => g,
            _ => {
                let g = self.e.ndf_factors(self.p, blur);
                self.blur.set(Some((blur.to_bits(), g)));
                g
            }
        };
        let nc = coeff_count(self.e.order).min(self.p.len());
        let mut y = [0.0f32; MAX_COEFFS];
        sh::eval(self.e.order, n, &mut y);
        (0..nc)
            .map(|i| g[i] * self.p[i] * y[i])
            .sum::<f32>()
            .max(0.0)
    }
    fn env_diffuse(&self, env: &crate::lighting::Lighting) -> Vec3 {
        let nc = coeff_count(self.e.order);
        let Some(d) = self.p.get(nc..nc + DIFFUSE_COEFFS) else {
            return Vec3::ZERO;
        };
        let e = env.sh();
        (0..DIFFUSE_COEFFS)
            .map(|i| e[i] * (self.e.diff[i] * d[i]))
            .sum::<Vec3>()
            .max(Vec3::ZERO)
    }
    fn env_specular(&self, env: &crate::lighting::Lighting, v: Vec3) -> Vec3 {
        let nc = coeff_count(self.e.order).min(self.p.len());
        let g = env.half_sh(v);
        (0..nc)
            .map(|i| g[i] * self.p[i])
            .sum::<Vec3>()
            .max(Vec3::ZERO)
    }
}

impl Evaluator for ShGgxEval {
    fn prepare<'a>(&'a self, p: &'a [f32]) -> Box<dyn Texel + 'a> {
        Box::new(ShGgxTexel {
            e: self,
            p,
            blur: Cell::new(None),
        })
    }
    fn stats(&self, p: &[f32]) -> Vec<Stat> {
        let n = coeff_count(self.order).min(p.len());
        let bands = (0..=self.order)
            .map(|l| {
                let r = (l * l).min(n)..((l + 1) * (l + 1)).min(n);
                p[r].iter().map(|v| v * v).sum()
            })
            .collect();
        vec![
            Stat::new("band energies (sum_m q_lm^2, l = 0..L)", bands),
            Stat::new("order", vec![self.order as f32]),
            Stat::new(
                "mean roughness",
                vec![p.get(n + DIFFUSE_COEFFS).copied().unwrap_or(0.0)],
            ),
        ]
    }
}
