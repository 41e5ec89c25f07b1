//! **Fitted GGX lobe** (ours): the floor of any single-lobe roughness map.
//!
//! Stores: per texel of level k the GGX lobe closest in L2 over the sphere to the
//! footprint's exact lobe, f(h) = sum_x w_x k_{alpha_x}(n_x . h) over the level-0 texels
//! of R_k's footprint (MATH.md, "The engines' roughness rules", `fit`; the search is
//! `ggx_fit`). By default on the axis every engine keeps, n' = n_A = normalize(R_k n),
//! with alpha' alone fitted: the best any roughness map over the linear normal MIP can
//! do, the floor of the engines' rules in their own terms. With `--fit-axis 1` the axis is
//! fitted too, MATH.md's (n', alpha') (`ggx_fit::refine_axis`): the best any single GGX
//! lobe can do, a normal map and a roughness map both made for the level; from 1.3 to 3
//! times the bake's time. Not the default: where a footprint's facets are far apart and
//! sharp the best single lobe sits on one of them, so a symmetric V-groove renders one
//! facet bright and the other dark (the lower L2 error, and a picture no engine would
//! want). 4 numbers: n' and alpha'. Level 0 is each texel's own lobe.
//! The parameters do not filter linearly: each level is fitted from level 0, and between
//! texels the evaluated lobes are blended (as for vmf).
//!
//! Evaluates: specular GGX of alpha' at n'; diffuse max(0, n'.l)/pi.
//!
//! Under GGX the footprint's texels carry their own alpha (the roughness map, else the
//! constant), and the search starts from the best of the five engine rules' alpha' (and
//! candidates of its own), so its L2 error is never above theirs; the free axis starts
//! from that fit and keeps only steps that lower the error.
//! Under Blinn-Phong the fit is of the distribution of normals itself (every texel a
//! lobe of the smallest alpha, 0.002), and the evaluator adds the base lobe in GGX terms,
//! alpha''^2 = alpha_BP^2 + alpha'^2 - 0.002^2 with alpha_BP^2 = 2 / (power + 2), brought
//! back as power'' = 2 / alpha''^2 - 2 (as the engine rules are under Blinn-Phong); level 0
//! is then the texel's exponent up to f32 rounding.
//!
//! Gets wrong: one round lobe per texel, so a V-groove's two facets become one wide lobe
//! between them (with the free axis, one lobe on one facet), and grooves stay round. What it shows is how far any single-lobe map could get. Slower to bake than the
//! rules: on the mean normal about 37 evaluations of E per texel, each one exp per term of
//! the footprint (a texel, or above 256 texels a bin of texels in angle: a few hundred
//! terms at one roughness; alpha' within 0.5% of a direct search, see `ggx_fit`), then
//! about 110 more on at most 64 of its texels and 12 on all of them for the axis.
//!
//! Source: ours; the L2 fit of the exact footprint lobe MATH.md defines.

use super::linear::{GgxTexel, LinearTexel};
use super::rule::{ggx_of_power, power_of_ggx};
use super::{
    BakeKey, Base, EnvRead, Evaluator, Expect, Method, MethodEntry, MethodInfo, MethodSettings,
    Setting, Source, Stat, TableRow, Texel, VGroove,
};
use crate::lobes::ggx::{self, ALPHA_MIN};
use crate::planes::Planes;
use crate::pyramid::{Footprints, clamp_range, level_size};
use crate::rules::ggx_fit::{self, Sample};
use glam::Vec3;
use rayon::prelude::*;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

pub static INFO: MethodInfo = MethodInfo {
    id: "fit",
    name: "Fitted GGX lobe (the single-lobe floor)",
    source: include_str!("fit.rs"),
    wgsl: include_str!("fit.wgsl"),
    settings: &[&FIT_AXIS],
    default_pane: false,
    color: None,
    expect: Expect {
        exact_at_level0: true,
        lobe_is_density: true,
        vgroove: VGroove::OnePeakBetween,
        filters_the_ndf: true,
    },
    table: TableRow {
        stores: "n' and alpha' (4): per texel the GGX alpha' at the mean normal n_A closest in L2 to the footprint's exact lobe (`--fit-axis 1`: the axis n' fitted too)",
        right: "the floor of every roughness map over the linear normal MIP (`--fit-axis 1`: of every single-lobe map): at most every rule's lobe error in every texel",
        wrong: "one round lobe per texel; a slower bake (about 40 evaluations of a sum over the footprint per texel for alpha', with the free axis about 110 more on at most 64 of its texels)",
    },
    env: EnvRead::Lobes,
    rule: None,
};

pub const ENTRY: MethodEntry = MethodEntry {
    info: &INFO,
    make: |s: &MethodSettings| {
        Arc::new(Fit {
            base: Base::BlinnPhong,
            free_axis: s.get(&FIT_AXIS) == 1,
        })
    },
};

/// The fit's axis: 0 the mean normal (default; the floor of a roughness map), 1 fitted.
pub static FIT_AXIS: Setting = Setting {
    key: "fit_axis",
    label: "fit: free axis",
    help: "fit's axis: 0 the mean normal (the floor of a roughness map over the linear normal MIP), 1 fitted too (the floor of any single GGX lobe)",
    min: 0,
    max: 1,
    default: 0,
};

pub struct Fit {
    base: Base,
    free_axis: bool,
}

impl Fit {
    /// The alpha a level-0 texel carries into the fit.
    fn alpha_of(&self, r: f32) -> f32 {
        match self.base {
            Base::BlinnPhong => ALPHA_MIN,
            Base::Ggx { .. } => ggx::alpha_from_roughness(r),
        }
    }

    /// The fitted lobe of level-k texel (i, j).
    fn fit_texel(&self, src: &Source, fp: &Footprints, k: usize, i: usize, j: usize) -> [f32; 4] {
        let samples: Vec<Sample> = fp
            .texels(k, i, j)
            .map(|(x, y, w)| {
                let (n, r) = src.at(x, y);
                Sample {
                    n,
                    alpha: self.alpha_of(r),
                    w,
                }
            })
            .collect();
        // The engines' rules at the mean normal: R_k of the perceptual roughness, |R_k n|.
        let mut mean = Vec3::ZERO;
        let mut p = 0.0f32;
        let mut total = 0.0f32;
        for (x, y, w) in fp.texels(k, i, j) {
            let (n, r) = src.at(x, y);
            mean += n * w;
            p += r * w;
            total += w;
        }
        let len = (mean.length() / total.max(1e-30)).min(1.0);
        let a = match self.base {
            Base::BlinnPhong => ALPHA_MIN,
            Base::Ggx { .. } => ggx::alpha_from_roughness(p / total.max(1e-30)),
        };
        let cands: Vec<f32> = super::engine_rules()
            .map(|(_, r)| r.rule.alpha_prime(a, len))
            .collect();
        let mut f = ggx_fit::fit(&samples, &cands);
        if self.free_axis {
            f = ggx_fit::refine_axis(&samples, f);
        }
        [f.n.x, f.n.y, f.n.z, f.alpha]
    }
}

impl Method for Fit {
    fn info(&self) -> &'static MethodInfo {
        &INFO
    }
    fn channels(&self) -> usize {
        4
    }
    fn ggx_roughness(&self) -> Option<f32> {
        match self.base {
            Base::Ggx { roughness } => Some(roughness),
            Base::BlinnPhong => None,
        }
    }
    fn with_base(self: Arc<Self>, base: Base) -> Arc<dyn Method> {
        Arc::new(Fit {
            base,
            free_axis: self.free_axis,
        })
    }
    fn bake_key(&self) -> BakeKey {
        let values = vec![usize::from(self.free_axis)];
        match self.base {
            Base::Ggx { roughness } => super::base::ggx_key(INFO.id, values, roughness),
            Base::BlinnPhong => BakeKey {
                id: INFO.id,
                values,
            },
        }
    }
    fn encode(&self, n: Vec3, out: &mut [f32]) {
        let r = match self.base {
            Base::BlinnPhong => 0.0,
            Base::Ggx { roughness } => roughness,
        };
        self.encode_texel(n, r, out)
    }
    fn encode_texel(&self, n: Vec3, r: f32, out: &mut [f32]) {
        out.copy_from_slice(&[n.x, n.y, n.z, self.alpha_of(r)]);
    }
    fn linear(&self) -> bool {
        false
    }
    fn bake_levels(
        &self,
        src: &Source,
        footprints: &Footprints,
        levels: std::ops::RangeInclusive<usize>,
        progress: &(dyn Fn(f32) + Sync),
    ) -> Vec<Planes> {
        let (w0, h0) = (src.map.width, src.map.height);
        let (lo, hi) = clamp_range(w0, h0, levels);
        let rows_total: usize = (lo..=hi).map(|k| level_size(w0, h0, k).1).sum();
        let done = AtomicUsize::new(0);
        // The table's rows for the level-0 texels' alphas (alpha grows with roughness).
        let (r_lo, r_hi) = src.roughness.range();
        ggx_fit::warm_up_for(self.alpha_of(r_lo), self.alpha_of(r_hi));
        let out = (lo..=hi)
            .map(|k| {
                let (w, h) = level_size(w0, h0, k);
                let mut pl = Planes::new(w, h, 4);
                pl.data
                    .par_chunks_mut(w * 4)
                    .enumerate()
                    .for_each(|(j, row)| {
                        for (i, t) in row.chunks_exact_mut(4).enumerate() {
                            t.copy_from_slice(&self.fit_texel(src, footprints, k, i, j));
                        }
                        let d = done.fetch_add(1, Ordering::Relaxed) + 1;
                        progress(d as f32 / rows_total.max(1) as f32);
                    });
                pl
            })
            .collect();
        progress(1.0);
        out
    }
    fn evaluator(&self, alpha: f32) -> Box<dyn Evaluator> {
        Box::new(FitEval {
            power: (!self.base.is_ggx()).then_some(alpha),
        })
    }
}

struct FitEval {
    /// The Blinn-Phong exponent (None under GGX).
    power: Option<f32>,
}

fn axis(p: &[f32]) -> Vec3 {
    Vec3::new(p[0], p[1], p[2]).normalize_or(Vec3::Z)
}

/// alpha''^2 = alpha_BP^2 + alpha'^2 - 0.002^2 (see the header).
fn with_base_lobe(power: f32, alpha_fit: f32) -> f32 {
    let b = ggx_of_power(power);
    (b * b + (alpha_fit * alpha_fit - ALPHA_MIN * ALPHA_MIN).max(0.0)).sqrt()
}

impl Evaluator for FitEval {
    fn prepare<'a>(&'a self, p: &'a [f32]) -> Box<dyn Texel + 'a> {
        let n = axis(p);
        match self.power {
            Some(power) => Box::new(LinearTexel {
                n,
                alpha: power_of_ggx(with_base_lobe(power, p[3])),
            }),
            None => Box::new(GgxTexel {
                n,
                alpha: p[3].clamp(ALPHA_MIN, 1.0),
                rule: None,
            }),
        }
    }
    fn stats(&self, p: &[f32]) -> Vec<Stat> {
        let mut out = vec![
            Stat::new("n' (fitted axis)", axis(p).to_array().to_vec()),
            Stat::new("alpha' (fitted GGX alpha)", vec![p[3]]),
        ];
        if let Some(power) = self.power {
            out.push(Stat::new(
                "Blinn-Phong exponent with the base lobe",
                vec![power_of_ggx(with_base_lobe(power, p[3]))],
            ));
        }
        out
    }
}
