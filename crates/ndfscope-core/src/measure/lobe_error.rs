//! The lobe error: how far a method's specular lobe is from the exact footprint lobe over
//! every half vector, the L2 distance `fit` minimises (MATH.md, "The engines' roughness
//! rules").
//!
//! Under GGX the exact specular lobe of level-k texel A is
//! f(h) = sum_x w_x k_{alpha_x}(n_x . h) over the level-0 texels x of R_k's footprint, and
//! the specular term of the image at half vector h is ks f(h) (MATH.md, "GGX base lobe").
//! So |f - g|^2 = int (f - g)^2 dh over the sphere is the squared specular error of the
//! texel averaged over all half vectors (times 4 pi): a figure of the lobe, of every light
//! and view at once. The texel-aligned image error is that of one light and view, one h:
//! no single-lobe map is the floor of it (at one h a per-texel alpha can match f(h)
//! exactly, and a different one at the next light), so the floor `fit` is is this one.
//!
//! The figure: rel_l2 = sqrt(sum_A |f - g|^2 / sum_A |f|^2) over the level's texels, or
//! a regular subgrid of them where there are more than `MAX_TEXELS` or their footprints'
//! pairs would cost more than `PAIR_BUDGET` (down to `MIN_TEXELS`); the report says how
//! many. For a method whose lobe is a mixture of GGX lobes g = sum_j c_j k_{a_j}(m_j . h)
//! (it says so through [`crate::methods::Texel::ggx_lobes`]: linear, toksvig, vmf, the
//! engines' rules, fit) every term is a sum of overlap integrals,
//!
//!   |f - g|^2 = sum_xy w_x w_y O_xy - 2 sum_xj w_x c_j O_xj + sum_ij c_i c_j O_ij,
//!
//! read from the table `ggx_fit` fits with (so that fit's floor holds in this figure to
//! the last bit). The table's error on the figure is tested against a direct quadrature
//! of every overlap (see the tests). Other lobes (sh, gaussian, lean) are not GGX
//! mixtures and get no figure here: `None`. Under Blinn-Phong there is none either.
//!
//! |f|^2 is quadratic in the footprint (the footprint's pairs), the same for every
//! method: [`LobeTruth`] computes it once per level.

use crate::lobes::ggx::alpha_from_roughness;
use crate::methods::{Baked, GgxLobe};
use crate::render::prepared::Prepared;
use crate::rules::ggx_fit::{Sample, overlap, self_norm};
use crate::{lobes::Lobe, lobes::Shading};
use rayon::prelude::*;

/// The most texels the figure is computed on (all of them up to this).
pub const MAX_TEXELS: usize = 4096;
/// Footprint pairs |f|^2 may cost in all (a few seconds on two cores): on levels whose
/// footprints are large the figure is computed on fewer texels, down to `MIN_TEXELS`.
pub const PAIR_BUDGET: usize = 20_000_000;
/// The fewest texels the figure is computed on (all of them when the level has fewer).
pub const MIN_TEXELS: usize = 16;

/// Why a level has no lobe error.
#[derive(Clone, Debug, PartialEq)]
pub enum NoFigure {
    /// The shading's lobe is Blinn-Phong.
    NotGgx,
    /// Even `MIN_TEXELS` texels' footprints would cost over 4 x `PAIR_BUDGET` pairs.
    FootprintTooLarge { footprint: usize },
}

impl std::fmt::Display for NoFigure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NoFigure::NotGgx => write!(f, "the lobe error is defined under GGX"),
            NoFigure::FootprintTooLarge { footprint } => write!(
                f,
                "footprints of {footprint} texels: |f|^2 would cost over {} pairs",
                4 * PAIR_BUDGET
            ),
        }
    }
}

/// The exact side of the lobe error at one level: the texels it is computed on, their
/// footprints and |f|^2 of each.
pub struct LobeTruth {
    pub level: usize,
    /// (i, j) of the texels used.
    pub texels: Vec<(usize, usize)>,
    /// The footprint of each (level-0 normal, its alpha, its weight).
    footprints: Vec<Vec<Sample>>,
    /// |f|^2 of each.
    norms: Vec<f64>,
}

/// The lobe error of one method at one level.
#[derive(Clone, Debug, serde::Serialize)]
pub struct LobeError {
    /// sqrt(sum |f - g|^2 / sum |f|^2).
    pub rel_l2: f64,
    /// Texels it was computed on.
    pub texels: usize,
    /// Texels of the level.
    pub of: usize,
}

/// Up to `max` indices spread evenly over 0..n (all of them when n <= max).
fn spread(n: usize, max: usize) -> Vec<usize> {
    if n <= max {
        return (0..n).collect();
    }
    (0..max).map(|i| (2 * i + 1) * n / (2 * max)).collect()
}

impl LobeTruth {
    /// The exact lobes of level k's texels (a regular subgrid of at most `max_texels`), or
    /// why there is none: the shading's lobe is not GGX, or the footprints are too large
    /// to pair up.
    pub fn new(p: &Prepared, s: &Shading, k: usize, max_texels: usize) -> Result<Self, NoFigure> {
        if s.lobe != Lobe::Ggx {
            return Err(NoFigure::NotGgx);
        }
        let (w, h) = p.level_size(k);
        let n = p.footprints.texels(k, 0, 0).count().max(1);
        let pairs = n * (n + 1) / 2;
        if pairs.saturating_mul(MIN_TEXELS.min(w * h)) > 4 * PAIR_BUDGET {
            return Err(NoFigure::FootprintTooLarge { footprint: n });
        }
        let max_texels = (PAIR_BUDGET / pairs).clamp(MIN_TEXELS, MIN_TEXELS.max(max_texels));
        let side = (max_texels as f64).sqrt().floor() as usize;
        let (xs, ys) = if w * h <= max_texels {
            (spread(w, w), spread(h, h))
        } else {
            // Keep the level's aspect: about max_texels in all.
            let fx = ((w as f64 / h as f64).sqrt() * side as f64)
                .round()
                .max(1.0) as usize;
            let fy = (max_texels / fx.max(1)).max(1);
            (spread(w, fx), spread(h, fy))
        };
        let texels: Vec<(usize, usize)> = ys
            .iter()
            .flat_map(|&j| xs.iter().map(move |&i| (i, j)))
            .collect();
        crate::rules::ggx_fit::warm_up();
        let footprints: Vec<Vec<Sample>> = texels
            .par_iter()
            .map(|&(i, j)| {
                p.footprints
                    .texels(k, i, j)
                    .map(|(x, y, wt)| Sample {
                        n: p.map.at(x, y),
                        alpha: alpha_from_roughness(p.roughness_at(x, y, s.roughness)),
                        w: wt,
                    })
                    .collect()
            })
            .collect();
        let norms = footprints.par_iter().map(|f| self_norm(f)).collect();
        Ok(LobeTruth {
            level: k,
            texels,
            footprints,
            norms,
        })
    }

    /// |f|^2 of each texel.
    pub fn norms(&self) -> &[f64] {
        &self.norms
    }

    /// |f - g|^2 of each texel for `baked` (None unless its lobe is a GGX mixture).
    pub fn texel_errors(&self, baked: &Baked, s: &Shading) -> Option<Vec<f64>> {
        let eval = baked.method.evaluator(s.alpha);
        let c = baked.channels();
        self.texels
            .par_iter()
            .zip(&self.footprints)
            .zip(&self.norms)
            .map(|((&(i, j), fp), &norm)| {
                let mut par = vec![0.0f32; c];
                baked.params(self.level, i, j, &mut par);
                let lobes = eval.prepare(&par).ggx_lobes()?;
                Some(norm + distance_terms(fp, &lobes))
            })
            .collect()
    }

    /// The lobe error of `baked` (None unless its lobe is a GGX mixture).
    pub fn error(&self, baked: &Baked, s: &Shading, of: usize) -> Option<LobeError> {
        let e = self.texel_errors(baked, s)?;
        let num: f64 = e.iter().map(|v| v.max(0.0)).sum();
        let den: f64 = self.norms.iter().sum();
        Some(LobeError {
            rel_l2: (num / den.max(f64::MIN_POSITIVE)).sqrt(),
            texels: self.texels.len(),
            of,
        })
    }
}

/// |g|^2 - 2 <f, g> for a footprint f and a GGX mixture g.
pub fn distance_terms(fp: &[Sample], g: &[GgxLobe]) -> f64 {
    let mut cross = 0.0;
    for l in g {
        let mut c = 0.0;
        for s in fp {
            c += f64::from(s.w) * overlap(s.alpha, l.alpha, s.n, l.axis);
        }
        cross += f64::from(l.w) * c;
    }
    let mut gg = 0.0;
    for a in g {
        for b in g {
            gg += f64::from(a.w) * f64::from(b.w) * overlap(a.alpha, b.alpha, a.axis, b.axis);
        }
    }
    gg - 2.0 * cross
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rules::ggx_fit::overlap_direct;
    use glam::Vec3;

    fn angle(p: Vec3, q: Vec3) -> f64 {
        let (p, q) = (p.as_dvec3(), q.as_dvec3());
        p.cross(q).length().atan2(p.dot(q))
    }

    /// |f - g|^2 with every overlap by direct quadrature (no table).
    fn direct(fp: &[Sample], g: &[GgxLobe]) -> f64 {
        let o = |a: f32, b: f32, p: Vec3, q: Vec3| {
            overlap_direct(f64::from(a), f64::from(b), angle(p, q))
        };
        let mut e = 0.0;
        for x in fp {
            for y in fp {
                e += f64::from(x.w) * f64::from(y.w) * o(x.alpha, y.alpha, x.n, y.n);
            }
            for l in g {
                e -= 2.0 * f64::from(x.w) * f64::from(l.w) * o(x.alpha, l.alpha, x.n, l.axis);
            }
        }
        for a in g {
            for b in g {
                e += f64::from(a.w) * f64::from(b.w) * o(a.alpha, b.alpha, a.axis, b.axis);
            }
        }
        e
    }

    /// The table's figure against direct quadrature of every overlap, on footprints of
    /// 16 normals spread like a bumpy map's (up to 0.3 rad) at three alphas, for the
    /// single lobe at the mean normal with alphas from too sharp to too wide: the
    /// relative L2 error sqrt(|f - g|^2 / |f|^2) by the table is within 0.008 of the direct
    /// one, plus 2% of it (measured: 0.0037 at most; the table reads O to about 2% where O
    /// matters, and |f - g|^2 is a difference of such sums).
    #[test]
    fn the_table_figure_matches_direct_quadrature() {
        let mut rng = crate::numerics::rng::Rng::new(11);
        let mut worst = 0.0f64;
        for &alpha in &[0.04f32, 0.16, 0.49] {
            for _ in 0..3 {
                let fp: Vec<Sample> = (0..16)
                    .map(|_| {
                        let t = 0.3 * rng.next_f32();
                        let ph = std::f32::consts::TAU * rng.next_f32();
                        Sample {
                            n: Vec3::new(t.sin() * ph.cos(), t.sin() * ph.sin(), t.cos()),
                            alpha,
                            w: 1.0 / 16.0,
                        }
                    })
                    .collect();
                let mean: Vec3 = fp.iter().map(|s| s.n * s.w).sum();
                let norm = direct(&fp, &[]);
                for scale in [1.0f32, 1.5, 2.5, 4.0] {
                    let g = [GgxLobe {
                        axis: mean.normalize(),
                        alpha: (alpha * scale).min(1.0),
                        w: 1.0,
                    }];
                    let want = (direct(&fp, &g) / norm).max(0.0).sqrt();
                    let got = ((self_norm(&fp) + distance_terms(&fp, &g)) / self_norm(&fp))
                        .max(0.0)
                        .sqrt();
                    worst = worst.max((got - want).abs());
                    assert!(
                        (got - want).abs() <= 0.008 + 0.02 * want,
                        "alpha {alpha} x{scale}: table {got} vs direct {want}"
                    );
                }
            }
        }
        eprintln!("largest |table - direct| of rel_l2: {worst:.4}");
    }

    /// A footprint of one texel against its own lobe: error 0 to rounding; against a lobe
    /// elsewhere, the relative error is sqrt(2) (no overlap: |f - g|^2 = |f|^2 + |g|^2).
    #[test]
    fn known_values() {
        let fp = [Sample {
            n: Vec3::Z,
            alpha: 0.1,
            w: 1.0,
        }];
        let same = [GgxLobe {
            axis: Vec3::Z,
            alpha: 0.1,
            w: 1.0,
        }];
        let e = self_norm(&fp) + distance_terms(&fp, &same);
        assert!(e.abs() <= 1e-9 * self_norm(&fp), "{e}");
        let far = [GgxLobe {
            axis: Vec3::X,
            alpha: 0.1,
            w: 1.0,
        }];
        let r = ((self_norm(&fp) + distance_terms(&fp, &far)) / self_norm(&fp)).sqrt();
        assert!((r - 2f64.sqrt()).abs() < 1e-3, "{r}");
    }
}
