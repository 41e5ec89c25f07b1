//! The clipped environment prefiltered per concentration: E'_kappa(r) = int vMF_kappa(r .
//! l) E'(l) dl, on a ladder of kappa levels, looked up at any direction and concentration
//! (see the module docs of [`crate::lighting`], "The prefilter ladder").

use super::image::{Environment, texel_solid_angle};
use glam::Vec3;
use rayon::prelude::*;
use std::f64::consts::PI;

/// The highest level of the ladder that is ever made: kappa = 2^14.
pub const KAPPA_TOP_LOG2: u32 = 14;

/// The vMF weight below which a source texel is left out of a level's sum:
/// exp(kappa (cos gamma - 1)) < 1e-6 of the peak.
const CUTOFF: f64 = 13.815_510_557_964_274; // -ln(1e-6)

/// One level: the prefiltered E' at concentration `kappa` over the whole sphere.
#[derive(Clone, Debug)]
pub struct Level {
    pub kappa: f32,
    pub image: Environment,
}

/// The ladder: kappa = 0 (the mean of E' over the sphere, one texel), then 1, 2, 4, ...,
/// 2^14; above it, E' itself, looked up bilinearly, stands for the sharpest lobes.
#[derive(Clone, Debug)]
pub struct Ladder {
    /// levels[0] has kappa 0, levels[i] kappa 2^(i-1).
    pub levels: Vec<Level>,
    /// E' at its own resolution (the "infinitely sharp" level).
    pub sharp: Environment,
}

/// The resolution a level of concentration `kappa` is made at from a W x H environment:
/// texels of at most a quarter of the lobe's width 1 / sqrt(kappa) (W >= 8 pi sqrt(kappa),
/// at least 16), never finer than the environment; H keeps the aspect, even (so that the
/// horizon stays a row edge).
pub fn level_size(kappa: f32, w: usize, h: usize) -> (usize, usize) {
    if kappa <= 0.0 {
        return (1, 1);
    }
    let want = (8.0 * std::f64::consts::PI * (kappa as f64).sqrt()).ceil() as usize;
    let lw = want.max(16).min(w);
    let lh = ((lw as f64 * h as f64 / w as f64 / 2.0).round() as usize * 2).clamp(2, h.max(2));
    (lw, lh.min(h).max(1))
}

impl Ladder {
    /// The ladder of the clipped environment `clipped` (E', zero below the horizon).
    pub fn new(clipped: &Environment, progress: &(dyn Fn(f32) + Sync)) -> Ladder {
        let (w, h) = (clipped.width, clipped.height);
        let top = KAPPA_TOP_LOG2;
        let p = clipped.power();
        let mean = Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32) / (4.0 * PI as f32);
        let mut levels = vec![Level {
            kappa: 0.0,
            image: Environment::new(1, 1, vec![mean], "kappa 0").unwrap(),
        }];
        let n = top as usize + 1;
        for e in 0..=top {
            let kappa = (1u64 << e) as f32;
            let (lw, lh) = level_size(kappa, w, h);
            let src = clipped.resized(lw, lh).expect("a level's size is valid");
            levels.push(Level {
                kappa,
                image: convolve(&src, kappa),
            });
            progress((e as f32 + 1.0) / n as f32);
        }
        Ladder {
            levels,
            sharp: clipped.clone(),
        }
    }

    /// The largest kappa of a made level.
    pub fn top_kappa(&self) -> f32 {
        self.levels.last().map_or(0.0, |l| l.kappa)
    }

    /// E'_kappa at unit direction `d`: bilinear within a level; between the levels
    /// kappa_i <= kappa < kappa_(i+1) linear in log2 kappa; between kappa 0 and 1 linear
    /// in kappa; above the top level linear in 1 / kappa between it and E' itself
    /// (reached at kappa = infinity).
    pub fn lookup(&self, d: Vec3, kappa: f32) -> Vec3 {
        let n = self.levels.len();
        if kappa.is_nan() || kappa <= 0.0 || n == 1 {
            return self.levels[0].image.texels[0];
        }
        let top = self.top_kappa();
        if kappa >= top {
            let t = top / kappa; // weight of the top level, linear in 1 / kappa
            let a = self.levels[n - 1].image.lookup(d);
            if t >= 1.0 {
                return a;
            }
            return a * t + self.sharp.lookup(d) * (1.0 - t);
        }
        if kappa < 1.0 {
            let a = self.levels[0].image.texels[0];
            return a.lerp(self.levels[1].image.lookup(d), kappa);
        }
        let lk = kappa.log2();
        let i = (lk.floor() as usize).min(n.saturating_sub(3));
        let f = lk - i as f32;
        let a = self.levels[i + 1].image.lookup(d);
        let b = self.levels[i + 2].image.lookup(d);
        a.lerp(b, f)
    }
}

/// E' (`src`, zero below the horizon) convolved with the normalised vMF of `kappa`, at
/// the centres of `src`'s own texels: for each output direction d the sum over source
/// texels of exp(kappa (d . l - 1)) dOmega E(l), divided by the same sum without E (so
/// that a constant environment comes out exactly constant), over the source texels where
/// the weight is above 1e-6 of the peak, and at least those within 1.5 texels (rows by
/// theta, then the azimuths in reach). A lobe narrower than a texel so becomes a soft
/// nearest-texel lookup: E' at the texels' own resolution.
pub fn convolve(src: &Environment, kappa: f32) -> Environment {
    let (w, h) = (src.width, src.height);
    let k = kappa as f64;
    // The reach: where the weight falls below 1e-6 of the peak, and never less than 1.5
    // texels (so that a lobe narrower than a texel still reads its nearest texels).
    let floor = 1.5 * (2.0 * PI / w as f64).max(PI / h as f64);
    let cut = if 1.0 - CUTOFF / k <= -1.0 {
        PI
    } else {
        (1.0 - CUTOFF / k).acos().max(floor).min(PI)
    };
    let cos_c = if cut >= PI { -2.0 } else { cut.cos() };
    let dirs: Vec<[f64; 3]> = (0..h)
        .flat_map(|j| (0..w).map(move |i| (i, j)))
        .map(|(i, j)| {
            let d = src.direction(i, j);
            [d.x as f64, d.y as f64, d.z as f64]
        })
        .collect();
    let theta: Vec<f64> = (0..h).map(|j| PI * (j as f64 + 0.5) / h as f64).collect();
    let dw: Vec<f64> = (0..h).map(|j| texel_solid_angle(w, h, j)).collect();
    let mut out = vec![Vec3::ZERO; w * h];
    out.par_chunks_mut(w).enumerate().for_each(|(jd, row)| {
        let td = theta[jd];
        let (std_, ctd) = td.sin_cos();
        for (id, o) in row.iter_mut().enumerate() {
            let d = dirs[jd * w + id];
            let (mut acc, mut wsum) = ([0.0f64; 3], 0.0f64);
            for js in 0..h {
                let ts = theta[js];
                if (ts - td).abs() > cut {
                    continue;
                }
                let (sts, cts) = ts.sin_cos();
                // Azimuth reach: cos dphi >= (cos c - cos td cos ts) / (sin td sin ts).
                let den = std_ * sts;
                let half = if cos_c <= -1.0 || den <= 1e-12 {
                    w as f64
                } else {
                    let c = (cos_c - ctd * cts) / den;
                    if c >= 1.0 {
                        continue;
                    } else if c <= -1.0 {
                        w as f64
                    } else {
                        c.acos() * w as f64 / (2.0 * PI)
                    }
                };
                let (first, count) = if 2.0 * half + 1.0 >= w as f64 {
                    (0i64, w)
                } else {
                    // Same column index in every row: centre at id; reach +-half.
                    let lo = (id as f64 - half).ceil() as i64;
                    let hi = (id as f64 + half).floor() as i64;
                    (lo, (hi - lo + 1).max(0) as usize)
                };
                let wrow = dw[js];
                for c in 0..count {
                    let is = (first + c as i64).rem_euclid(w as i64) as usize;
                    let l = dirs[js * w + is];
                    let t = d[0] * l[0] + d[1] * l[1] + d[2] * l[2];
                    let wt = (k * (t - 1.0)).exp() * wrow;
                    wsum += wt;
                    let e = src.texels[js * w + is];
                    acc[0] += wt * e.x as f64;
                    acc[1] += wt * e.y as f64;
                    acc[2] += wt * e.z as f64;
                }
            }
            *o = if wsum > 0.0 {
                Vec3::new(
                    (acc[0] / wsum) as f32,
                    (acc[1] / wsum) as f32,
                    (acc[2] / wsum) as f32,
                )
            } else {
                Vec3::ZERO
            };
        }
    });
    Environment {
        width: w,
        height: h,
        texels: out,
        source: format!("{} prefiltered at kappa {kappa}", src.source),
        repaired: 0,
    }
}
