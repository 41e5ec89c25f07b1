//! The masking methods of the parallax family in the texel-aligned view (MATH.md,
//! "Parallax and masking towards the viewer", "Masking of a prefiltered NDF"), read by
//! [`ParallaxReads`](super::parallax_methods::ParallaxReads):
//!
//! - smith-slope ([`SlopeMoments`], [`smith_at_taps`]): the footprint's lean moments
//!   (Bbar, M; the slopes B = n.xy / n.z with lean's clamp n.z >= 1e-3, averaged by
//!   R_k as lean's are) read at the taps, lean's Sigma = Sigma_n + I e (e = 1 / alpha for
//!   Blinn-Phong; for GGX, whose slope variance is unbounded, e = a^2 / 2 with a the
//!   shading's constant GGX alpha, the Beckmann lobe of the same width: the stand-in
//!   MATH.md names for lean), and
//!   - specular f^v_A(h) = f_A(h) rho_v(h), rho_v = G(v.z + v.xy . B_c, s_c) / Z_v
//!     ([`LeanMask::rho_at`]): on lean this is lean+mask's lobe exactly (lean's lobe is
//!     P(t) / h.z^3 with the same Sigma), on the others the correction factor;
//!   - diffuse D^v_A = D_A d(n_v, l) / d(n_0, l), n_0 = normalize(Bbar, 1), n_v =
//!     normalize(Bbar_v, 1) (the seen mean slope, Stein's lemma). Guard (MATH.md leaves
//!     it): where d(n_0, l) = max(0, n_0 . l) < [`DIFFUSE_GUARD`] the factor is 1 (D_A
//!     kept), counted ([`MaskCounts::diffuse_guarded`]); n_0 . l >= 0.01 caps the factor
//!     at 100 and only a light within 0.6 degrees of the mean normal's horizon meets it.
//!   - Z_v = 0 (every normal of the footprint faces away from the eye): rho_v = 1 and
//!     Bbar_v = Bbar (the unmasked lobe), counted ([`MaskCounts::faces_away`]).
//!   Moments are f32: a variance below their rounding (4 eps M) is taken as 0.
//!   The factors depend on the footprint's moments, l and v only, not on the method: the
//!   same for every method, so level 0 and identical normals (Sigma_n = 0, rho_v = 1,
//!   Bbar_v = Bbar) give the method's own image.
//! - horizon-mask ([`HorizonMask`]): V_x(v) = [e_v > Theta_x(phi_v)] (the Shadows
//!   truth's horizon test with l replaced by v, radius [`DEFAULT_RADIUS`], on the
//!   relief's heights) and the weights W_x = V_x(v) max(0, v . n_x) / n_x.z (n.z clamped
//!   at lean's 1e-3) over T's texels, normalised, at the footprint's cost as shadow-pcf
//!   reads it: the method's NDF of the normals seen. MATH.md gives the weights, not how a
//!   method takes them; chosen here: a method whose parameters filter linearly (its level
//!   k is R_k of its encoding) reads sum_x w_x W_x par_x / sum_x w_x W_x (R_k's weights
//!   w_x; the albedo likewise), one that does not (vmf: fitted lobes) takes the factor
//!   the weights put on its level-0 shading (the W-weighted mean over the plain mean,
//!   [`HorizonMask::image`]). Where every texel of T has W_x = 0, the method's own value
//!   (counted, [`HorizonMask::all_hidden`]).

use glam::{DMat2, DVec2, DVec3, Vec3};
use rayon::prelude::*;

use crate::lobes::brdf::half_vector;
use crate::lobes::ggx::alpha_from_roughness;
use crate::lobes::{Lobe, Shading};
use crate::methods::{Baked, Evaluator};
use crate::parallax::masking::{LeanMask, ViewMasking, slope_gaussian};
use crate::planes::Planes;
use crate::pyramid;
use crate::render::{Prepared, Tap};
use crate::shadows::Heights;
use crate::shadows::horizon::{DEFAULT_RADIUS, visibility};

/// Below this d(n_0, l) = max(0, n_0 . l) smith-slope keeps the method's diffuse term.
pub const DIFFUSE_GUARD: f64 = 1e-2;

/// lean's smallest n.z for slopes (methods/lean.rs).
const MIN_NZ: f32 = crate::methods::lean::MIN_NZ;

/// The footprints' lean moments (Bx, By, Bx^2, By^2, Bx By) at one level.
#[derive(Clone, Debug)]
pub struct SlopeMoments {
    pub level: usize,
    pub moments: Planes,
}

impl SlopeMoments {
    /// Level `k` of the map's slope moments, reduced as every method's parameters are.
    pub fn new(p: &Prepared, k: usize) -> SlopeMoments {
        let m = &p.map;
        let moments = pyramid::level_of((m.width, m.height), k, 5, |x, y, out| {
            let n = m.normals[y * m.width + x];
            let nz = n.z.max(MIN_NZ);
            let b = (n.x / nz, n.y / nz);
            out.copy_from_slice(&[b.0, b.1, b.0 * b.0, b.1 * b.1, b.0 * b.1]);
        });
        SlopeMoments { level: k, moments }
    }

    /// The moments blended at `taps` (level `self.level`; taps of weight 0 at other
    /// levels are skipped), in f64.
    pub fn at_taps(&self, taps: &[Tap]) -> [f64; 5] {
        let mut out = [0.0f64; 5];
        for &(k, x, y, w) in taps {
            if w == 0.0 {
                continue;
            }
            assert_eq!(k, self.level, "a tap at another level");
            let i = (y * self.moments.width + x) * 5;
            for (o, m) in out.iter_mut().zip(&self.moments.data[i..i + 5]) {
                *o += w as f64 * *m as f64;
            }
        }
        out
    }
}

/// The base lobe's slope variance e that lean adds to Sigma_n: 1 / alpha (Blinn-Phong),
/// a^2 / 2 for GGX of the shading's constant alpha a.
pub fn base_variance(s: &Shading) -> f64 {
    match s.lobe {
        Lobe::BlinnPhong => 1.0 / s.alpha.max(1e-6) as f64,
        Lobe::Ggx => {
            let a = alpha_from_roughness(s.roughness) as f64;
            0.5 * a * a
        }
    }
}

/// smith-slope's two factors at one footprint: rho_v(h) on the specular term and the
/// diffuse factor, and whether each was guarded.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmithFactors {
    pub rho: f64,
    pub diffuse: f64,
    pub faces_away: bool,
    pub diffuse_guarded: bool,
}

fn unit(v: Vec3) -> DVec3 {
    DVec3::new(v.x as f64, v.y as f64, v.z as f64).normalize()
}

/// The factors for moments `m` (Bx, By, Bx^2, By^2, Bx By), base variance `extra`, light
/// `l`, view `v` and half vector `h` (tangent frame, v.z > 0, h.z > 0).
pub fn smith_factors(m: [f64; 5], extra: f64, l: Vec3, v: Vec3, h: Vec3) -> SmithFactors {
    let bbar = DVec2::new(m[0], m[1]);
    // M - Bbar Bbar^T below the f32 rounding of the moments (4 eps M) is rounding, not
    // spread: a single normal (level 0) has none, and at a facet seen edge-on (c_0 near
    // 0) that rounding would move rho_v by percents.
    let flat = |mm: f64, b: f64| {
        if mm - b * b <= 4.0 * f32::EPSILON as f64 * mm {
            b * b
        } else {
            mm
        }
    };
    let (mxx, myy) = (flat(m[2], m[0]), flat(m[3], m[1]));
    let mxy = if mxx == m[0] * m[0] || myy == m[1] * m[1] {
        m[0] * m[1]
    } else {
        m[4]
    };
    let second = [mxx, myy, mxy];
    let sigma_n = slope_gaussian(bbar, second, 0.0);
    let sigma: DMat2 = slope_gaussian(bbar, second, extra);
    let view = ViewMasking::new(unit(v), bbar, sigma_n);
    let mask = LeanMask::new(&view, sigma);
    let h = unit(h);
    let (rho, faces_away) = match mask.rho_at(h) {
        Some(r) => (r, false),
        None => (1.0, true),
    };
    let l = unit(l);
    let n0 = DVec3::new(bbar.x, bbar.y, 1.0).normalize();
    let d0 = n0.dot(l).max(0.0);
    let (diffuse, diffuse_guarded) = match view.bbar_v() {
        _ if d0 < DIFFUSE_GUARD => (1.0, true),
        Some(bv) => (
            DVec3::new(bv.x, bv.y, 1.0).normalize().dot(l).max(0.0) / d0,
            false,
        ),
        None => (1.0, false),
    };
    SmithFactors {
        rho,
        diffuse,
        faces_away,
        diffuse_guarded,
    }
}

/// `baked`'s radiance at `taps` towards light `l` from viewer `v` under smith-slope: as
/// the perspective view evaluates a tap set (parameters blended where the method filters linearly, else each tap
/// evaluated and blended), its specular term times `f.rho` and its diffuse term times
/// `f.diffuse`. Directional light only (no environment).
#[allow(clippy::too_many_arguments)]
pub fn smith_at_taps(
    p: &Prepared,
    baked: &Baked,
    eval: &dyn Evaluator,
    s: &Shading,
    taps: &[Tap],
    (l, v): (Vec3, Vec3),
    f: &SmithFactors,
    (par, acc): (&mut [f32], &mut [f32]),
) -> Vec3 {
    let h = half_vector(l, v);
    let (rho, dfac) = (f.rho as f32, f.diffuse as f32);
    let mut albedo = Vec3::ZERO;
    for &(k, x, y, w) in taps {
        albedo += p.albedo_at(k, x, y) * w;
    }
    let shade = |t: &dyn crate::methods::Texel| {
        let mut c = Vec3::ZERO;
        if s.kd != 0.0 {
            c += s.kd * dfac * t.diffuse_albedo(l, albedo);
        }
        if s.ks != 0.0 {
            c += Vec3::splat(s.ks * rho * t.specular(h));
        }
        c
    };
    if baked.method.linear() {
        acc.iter_mut().for_each(|a| *a = 0.0);
        for &(k, x, y, w) in taps {
            baked.params(k, x, y, par);
            for (a, q) in acc.iter_mut().zip(par.iter()) {
                *a += w * q;
            }
        }
        shade(eval.prepare(acc).as_ref())
    } else {
        let mut out = Vec3::ZERO;
        for &(k, x, y, w) in taps {
            baked.params(k, x, y, par);
            out += shade(eval.prepare(par).as_ref()) * w;
        }
        out
    }
}

/// What the masking guards met at one level and view: the level's texels where Z_v = 0
/// (rho_v = 1 kept) and where smith-slope's diffuse factor was guarded (1 kept), both at
/// the base point; and of `texels`.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct MaskCounts {
    pub faces_away: usize,
    pub diffuse_guarded: usize,
    pub texels: usize,
}

/// horizon-mask's weights at level 0 and what they give at one level.
#[derive(Clone, Debug)]
pub struct HorizonMask {
    pub level: usize,
    /// W_x = V_x(v) max(0, v . n_x) / n_x.z per level-0 texel, row-major.
    pub weights: Vec<f32>,
    /// F_v,k's mean over the level: R_k[V_x(v)], the seen fraction the horizon map gives.
    pub seen_fraction: f64,
    /// The level's texels whose texels all have W_x = 0 (the method's own value kept).
    pub all_hidden: usize,
}

impl HorizonMask {
    /// Level-0 weights `weights` (row-major, >= 0) read as horizon-mask reads its own,
    /// at level `k` (its seen fraction: the share of texels of positive weight).
    pub fn with_weights(p: &Prepared, weights: Vec<f32>, k: usize) -> HorizonMask {
        let m = &p.map;
        assert_eq!(weights.len(), m.width * m.height, "the weights' size");
        let level = pyramid::level_of((m.width, m.height), k, 2, |x, y, out| {
            let w = weights[y * m.width + x];
            out.copy_from_slice(&[f32::from(w > 0.0), w]);
        });
        let n = (level.width * level.height).max(1) as f64;
        HorizonMask {
            level: k,
            seen_fraction: level.data.chunks(2).map(|t| t[0] as f64).sum::<f64>() / n,
            all_hidden: level.data.chunks(2).filter(|t| !(t[1] > 0.0)).count(),
            weights,
        }
    }

    /// The weights of `p`'s level-0 texels towards the shading's view, V_x(v) from
    /// `heights` (the relief's, in texel units), and their figures at level `k`.
    ///
    /// Panics unless v.z > 0.
    pub fn new(p: &Prepared, s: &Shading, heights: &Heights, k: usize) -> HorizonMask {
        let v = s.v();
        assert!(v.z > 0.0, "a view from below the plane: {v}");
        let m = &p.map;
        let seen = visibility(heights, v, DEFAULT_RADIUS);
        let weights: Vec<f32> = (0..m.width * m.height)
            .into_par_iter()
            .map(|i| {
                let n = m.normals[i];
                seen.data[i] * v.dot(n).max(0.0) / n.z.max(MIN_NZ)
            })
            .collect();
        let level = pyramid::level_of((m.width, m.height), k, 2, |x, y, out| {
            let i = y * m.width + x;
            out.copy_from_slice(&[seen.data[i], weights[i]]);
        });
        let n = (level.width * level.height).max(1) as f64;
        HorizonMask {
            level: k,
            seen_fraction: level.data.chunks(2).map(|t| t[0] as f64).sum::<f64>() / n,
            all_hidden: level.data.chunks(2).filter(|t| !(t[1] > 0.0)).count(),
            weights,
        }
    }

    /// `baked`'s level-k image under horizon-mask, `own` its image without (kept where
    /// every W_x of a texel is 0). A method whose parameters filter linearly reads
    /// T's parameters sum_x w_x W_x par_x / sum_x w_x W_x (its level-0 parameters, the
    /// albedo likewise): its NDF of the normals seen. One that does not (vmf: fitted
    /// lobes, which cannot be refitted per view) takes the factor the weights put on its
    /// level-0 texels' shading: its own value times sum_x w_x W_x r_x / (sum_x w_x W_x)
    /// over sum_x w_x r_x (r_x its level-0 radiance; per channel, 1 where the
    /// denominator is 0), the same kind of per-footprint factor as smith-slope's rho_v.
    /// Times the visibility method's V^_k at T on a shadowed surface (the linear reads;
    /// `own` carries it already). Directional light only.
    pub fn image(&self, p: &Prepared, baked: &Baked, s: &Shading, own: &Planes) -> Planes {
        assert!(
            p.environment.is_none(),
            "horizon-mask is made under the directional light"
        );
        let m = &p.map;
        let (k, w0) = (self.level, m.width);
        let eval = baked.method.evaluator(s.alpha);
        let c = baked.channels();
        let (l, h) = (s.l(), half_vector(s.l(), s.v()));
        let linear = baked.method.linear();
        // Channels: W par (c) and W albedo (3), or W shade (3) and shade (3); then W.
        let lc = if linear { c + 3 } else { 6 };
        let level = pyramid::level_of((m.width, m.height), k, lc + 1, |x, y, out| {
            let wx = self.weights[y * w0 + x];
            let mut par = vec![0.0f32; c];
            baked.params(0, x, y, &mut par);
            let albedo = p.albedo_at(0, x, y);
            if linear {
                for (o, q) in out[..c].iter_mut().zip(&par) {
                    *o = wx * q;
                }
                out[c..c + 3].copy_from_slice(&(albedo * wx).to_array());
            } else {
                let t = eval.prepare(&par);
                let r = crate::render::texel_radiance(t.as_ref(), albedo, l, h, s);
                out[..3].copy_from_slice(&(r * wx).to_array());
                out[3..6].copy_from_slice(&r.to_array());
            }
            out[lc] = wx;
        });
        let (w, hh) = (level.width, level.height);
        assert_eq!(
            (own.width, own.height),
            (w, hh),
            "the method's own image's size"
        );
        let mut image = Planes::new(w, hh, 3);
        image
            .data
            .par_chunks_mut(w * 3)
            .enumerate()
            .for_each(|(y, row)| {
                let mut par = vec![0.0f32; c];
                for x in 0..w {
                    let t = level.texel(x, y);
                    let wt = t[lc];
                    let mut r = if !(wt > 0.0) {
                        let o = own.texel(x, y);
                        row[x * 3..x * 3 + 3].copy_from_slice(o);
                        continue;
                    } else if linear {
                        for (q, n) in par.iter_mut().zip(&t[..c]) {
                            *q = n / wt;
                        }
                        let albedo = Vec3::new(t[c], t[c + 1], t[c + 2]) / wt;
                        let tex = eval.prepare(&par);
                        crate::render::texel_radiance(tex.as_ref(), albedo, l, h, s)
                    } else {
                        let o = own.texel(x, y);
                        let mut r = Vec3::ZERO;
                        for ch in 0..3 {
                            let plain = t[3 + ch];
                            r[ch] = if plain > 0.0 {
                                o[ch] * (t[ch] / wt) / plain
                            } else {
                                o[ch]
                            };
                        }
                        row[x * 3..x * 3 + 3].copy_from_slice(&r.to_array());
                        continue;
                    };
                    if let Some(sh) = &p.shadowing {
                        r *= sh.at_level(k, x, y);
                    }
                    row[x * 3..x * 3 + 3].copy_from_slice(&r.to_array());
                }
            });
        image
    }
}

// The tests sit beside this file (measure/parallax_masks_tests.rs).
#[cfg(test)]
#[path = "parallax_masks_tests.rs"]
mod tests;
