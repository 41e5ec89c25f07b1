//! The methods with parallax in the texel-aligned view, as MATH.md's "Parallax and
//! masking towards the viewer", "The methods" defines them: "m + p", method m's NDF read
//! at the texture point uv' of each parallax method p of [`PARALLAX_METHODS`], and p's
//! coordinate error.
//!
//! - [`ParallaxPoints`]: for each level-k texel T (y its centre, level-0 texels on the
//!   image), uv' = `p.at(H_k, y, v)` with H_k = R_k H ([`LevelHeights`]), and the
//!   coordinate error RMS over T of |uv' - (y + o_T)|, o_T the split's offsets
//!   ([`Split::offsets`](crate::parallax::Split::offsets)): the landing points'
//!   centroid. uv' depends on the view and the heights only, so one set serves every
//!   method.
//! - [`method_at`]: m's level-k image with T's value read at uv': m's kernel moved by
//!   uv' - y, bilinear at level k ([`trilinear_taps`] at lod k) and evaluated as the
//!   perspective view reads a tap set ([`radiance_at_taps`]: the parameters filtered
//!   where they filter linearly, else each tap evaluated and blended, as vmf's lobes).
//!   At uv' = y (`none`) the read is T's own texel with weight 1, so the image is
//!   [`method_texel_aligned`]'s bit for bit where y is a level-k texel centre exactly
//!   (the map's sides halve exactly).
//!
//! [`method_texel_aligned`]: crate::render::method_texel_aligned

use glam::{DVec2, Vec2, Vec3};
use rayon::prelude::*;

use crate::lobes::Shading;
use crate::lobes::brdf::half_vector;
use crate::measure::parallax::Relief;
use crate::measure::parallax_masks::{
    HorizonMask, MaskCounts, SlopeMoments, SmithFactors, base_variance, smith_at_taps,
    smith_factors,
};
use crate::methods::{Baked, Evaluator};
use crate::parallax::HeightField;
use crate::parallax::methods::{Mask, NONE, PARALLAX_METHODS, ParallaxMethod};
use crate::parallax::offset::{LevelHeights, ParallaxSettings};
use crate::parallax::truth::Landing;
use crate::planes::Planes;
use crate::pyramid;
use crate::render::{Prepared, Tap, radiance_at_taps, trilinear_taps};

// The tests sit beside this file (measure/parallax_methods_tests.rs).
#[cfg(test)]
#[path = "parallax_methods_tests.rs"]
mod tests;

/// Where one parallax method reads the level-k texels, and how far that is from the
/// truth's centroid shift.
#[derive(Clone, Debug)]
pub struct ParallaxPoints {
    pub method: &'static ParallaxMethod,
    pub level: usize,
    /// uv' per level-k texel (row-major), level-0 texels on the image.
    pub uv: Vec<DVec2>,
    /// RMS over the level's texels of |uv' - (y + o_T)|, level-0 texels.
    pub coordinate_error: f64,
}

/// The centre y of level-k texel (x, y) of a `map_w` x `map_h` map, level-0 texels on
/// the image: texel i covers [i s, (i + 1) s) along an axis, s = W / W_k.
fn texel_centre(map_w: usize, map_h: usize, k: usize, x: usize, y: usize) -> DVec2 {
    let (w, h) = pyramid::level_size(map_w, map_h, k);
    DVec2::new(
        (x as f64 + 0.5) * map_w as f64 / w as f64,
        (y as f64 + 0.5) * map_h as f64 / h as f64,
    )
}

impl ParallaxPoints {
    /// `method`'s uv' at level `k` of `field` (level 0's heights, the map's size) towards
    /// the distant viewer `v` with `settings`, and its coordinate error against
    /// `offsets` (o_T per level-k texel, row-major).
    ///
    /// Panics unless v.z > 0 (for any method but `none`) and `offsets` has level k's
    /// size.
    pub fn new(
        method: &'static ParallaxMethod,
        heights: &LevelHeights,
        field: &HeightField,
        v: Vec3,
        offsets: &[DVec2],
        settings: &ParallaxSettings,
    ) -> ParallaxPoints {
        let (mw, mh) = (field.width, field.height);
        let k = heights.level;
        let (w, h) = pyramid::level_size(mw, mh, k);
        assert_eq!(offsets.len(), w * h, "the offsets' size");
        let uv: Vec<DVec2> = (0..w * h)
            .into_par_iter()
            .map(|i| method.at(heights, texel_centre(mw, mh, k, i % w, i / w), v, settings))
            .collect();
        let se: f64 = uv
            .iter()
            .zip(offsets)
            .enumerate()
            .map(|(i, (p, o))| {
                let y = texel_centre(mw, mh, k, i % w, i / w);
                (*p - (y + *o)).length_squared()
            })
            .sum();
        ParallaxPoints {
            method,
            level: k,
            uv,
            coordinate_error: (se / (w * h).max(1) as f64).sqrt(),
        }
    }

    /// Every method of [`PARALLAX_METHODS`] at level `k` of `field` ([`ParallaxPoints::new`]),
    /// in its order.
    pub fn all(
        field: &HeightField,
        k: usize,
        v: Vec3,
        offsets: &[DVec2],
        settings: &ParallaxSettings,
    ) -> Vec<ParallaxPoints> {
        let heights = LevelHeights::new(field, k);
        PARALLAX_METHODS
            .iter()
            .map(|m| ParallaxPoints::new(m, &heights, field, v, offsets, settings))
            .collect()
    }
}

/// `baked`'s level-`k` image of `p` shaded by `s` (its light and view), texel T read at
/// `uv[T]` (level-0 texels, row-major over level k): bilinear at level k, wrapping, the
/// taps evaluated by [`radiance_at_taps`], times the visibility method's V^_k at the same
/// taps on a shadowed surface.
///
/// Panics unless `uv` has level k's size and `baked` holds level k.
pub fn method_at(p: &Prepared, baked: &Baked, s: &Shading, k: usize, uv: &[DVec2]) -> Planes {
    let (l, v) = (s.l(), s.v());
    read_at(p, baked, s, k, uv, |_, taps, eval, bufs| {
        radiance_at_taps(p, baked, eval, s, taps, (l, v), bufs)
    })
}

/// The level-k image of `baked` with texel T's value `f(T, taps, evaluator, buffers)` of
/// the taps at `uv[T]` (bilinear at level k, wrapping; T = (x, y)), times the visibility
/// method's V^_k at the same taps on a shadowed surface: [`method_at`]'s reading, with
/// the shading left to `f`.
fn read_at(
    p: &Prepared,
    baked: &Baked,
    s: &Shading,
    k: usize,
    uv: &[DVec2],
    f: impl Fn((usize, usize), &[Tap], &dyn Evaluator, (&mut [f32], &mut [f32])) -> Vec3 + Sync,
) -> Planes {
    let (mw, mh) = (p.map.width, p.map.height);
    let (w, h) = p.level_size(k);
    assert_eq!(uv.len(), w * h, "uv's size");
    let eval = baked.method.evaluator(s.alpha);
    let c = baked.channels();
    let levels = p.level_count();
    let mut out = Planes::new(w, h, 3);
    out.data
        .par_chunks_mut(w * 3)
        .enumerate()
        .for_each(|(y, row)| {
            let (mut par, mut acc) = (vec![0.0f32; c], vec![0.0f32; c]);
            for x in 0..w {
                let t = uv[y * w + x].as_vec2();
                let (taps, n) = trilinear_taps(mw, mh, levels, Vec2::new(t.x, t.y), k as f32);
                let taps = &taps[..n];
                let mut r = f((x, y), taps, eval.as_ref(), (&mut par, &mut acc));
                if let Some(sh) = &p.shadowing {
                    r *= sh.at_taps(taps);
                }
                row[x * 3..x * 3 + 3].copy_from_slice(&r.to_array());
            }
        });
    out
}

/// Every parallax method's read at one level and view, made once (the texture points,
/// the footprints' slope moments, horizon-mask's image) and then applied to each baked
/// method ([`ParallaxReads::image`]).
#[derive(Clone, Debug)]
pub struct ParallaxReads {
    pub level: usize,
    /// uv' of every method of [`PARALLAX_METHODS`], in its order.
    pub points: Vec<ParallaxPoints>,
    /// The level's slope moments (smith-slope).
    pub moments: SlopeMoments,
    /// smith-slope's factors at each level-k texel's base point (row-major), and how
    /// often its guards were met.
    pub smith: Vec<SmithFactors>,
    pub counts: MaskCounts,
    /// horizon-mask's weights and figures.
    pub horizon: HorizonMask,
}

impl ParallaxReads {
    /// The reads at level `k` of `p` (its map), heights `relief`, towards the shading's
    /// view with `settings`; `offsets`: the truth's o_T per level-k texel (the
    /// coordinate errors' reference).
    ///
    /// Panics unless v.z > 0 and `offsets` has level k's size.
    pub fn new(
        p: &Prepared,
        relief: &Relief,
        s: &Shading,
        k: usize,
        offsets: &[DVec2],
        settings: &ParallaxSettings,
    ) -> ParallaxReads {
        let field = &relief.field;
        let points = ParallaxPoints::all(field, k, s.v(), offsets, settings);
        let moments = SlopeMoments::new(p, k);
        let extra = base_variance(s);
        let (l, v) = (s.l(), s.v());
        let h = half_vector(l, v);
        let smith: Vec<SmithFactors> = moments
            .moments
            .data
            .par_chunks(5)
            .map(|m| {
                let m = [m[0], m[1], m[2], m[3], m[4]].map(f64::from);
                smith_factors(m, extra, l, v, h)
            })
            .collect();
        let counts = MaskCounts {
            faces_away: smith.iter().filter(|f| f.faces_away).count(),
            diffuse_guarded: smith.iter().filter(|f| f.diffuse_guarded).count(),
            texels: smith.len(),
        };
        // The relief's heights (times its factor) in texel units for the horizon test.
        let mut heights = relief.heights.clone();
        heights.h.clone_from(&field.h);
        let horizon = HorizonMask::new(p, s, &heights, k);
        ParallaxReads {
            level: k,
            points,
            moments,
            smith,
            counts,
            horizon,
        }
    }

    /// The texture points of parallax method `m`.
    pub fn points_of(&self, m: &ParallaxMethod) -> &ParallaxPoints {
        self.points
            .iter()
            .find(|q| std::ptr::eq(q.method, m))
            .expect("every method of the list has its points")
    }

    /// `baked`'s level-k image shaded by `s` under parallax method `m`: read at m's uv'
    /// ([`method_at`]) and masked as m declares (smith-slope: [`smith_at_taps`] with the
    /// footprint's moments at the same taps; horizon-mask: [`HorizonMask::image`]).
    pub fn image(
        &self,
        m: &'static ParallaxMethod,
        p: &Prepared,
        baked: &Baked,
        s: &Shading,
    ) -> Planes {
        let uv = &self.points_of(m).uv;
        match m.mask {
            Mask::None => method_at(p, baked, s, self.level, uv),
            Mask::SmithSlope => self.smith_image(p, baked, s, uv),
            Mask::Horizon => {
                let own = method_at(p, baked, s, self.level, &self.points_of(&NONE).uv);
                self.horizon.image(p, baked, s, &own)
            }
        }
    }

    /// `baked` under each of `methods` (in their order), its base-point image made once:
    /// `none`'s, and horizon-mask's fallback where a texel is wholly hidden. Each image is
    /// [`ParallaxReads::image`]'s.
    pub fn images(
        &self,
        methods: &[&'static ParallaxMethod],
        p: &Prepared,
        baked: &Baked,
        s: &Shading,
    ) -> Vec<Planes> {
        let own = method_at(p, baked, s, self.level, &self.points_of(&NONE).uv);
        methods
            .iter()
            .map(|m| match m.mask {
                _ if std::ptr::eq(*m, &NONE) => own.clone(),
                Mask::Horizon => self.horizon.image(p, baked, s, &own),
                _ => self.image(m, p, baked, s),
            })
            .collect()
    }

    /// smith-slope's image read at `uv`: the factors at the base point where uv' = y
    /// (the texel's own), else from the moments read at the same taps as the method.
    fn smith_image(&self, p: &Prepared, baked: &Baked, s: &Shading, uv: &[DVec2]) -> Planes {
        assert!(
            p.environment.is_none(),
            "smith-slope is made under the directional light"
        );
        let k = self.level;
        let (w, _) = p.level_size(k);
        let (extra, l, v) = (base_variance(s), s.l(), s.v());
        let hv = half_vector(l, v);
        read_at(p, baked, s, k, uv, |(x, y), taps, eval, bufs| {
            let own = taps
                .iter()
                .all(|&(tk, tx, ty, tw)| tw == 0.0 || (tk == k && tx == x && ty == y));
            let f = if own {
                self.smith[y * w + x]
            } else {
                smith_factors(self.moments.at_taps(taps), extra, l, v, hv)
            };
            smith_at_taps(p, baked, eval, s, taps, (l, v), &f, bufs)
        })
    }
}

/// A method's error split into where and which (MATH.md's split of the truth, applied to
/// a method): the method read with the truth's own answers to each question, one at a
/// time. *where*: its NDF read at y + o_T, the landing points' centroid (a perfect rigid
/// offset, [`Split::offsets`](crate::parallax::Split::offsets)); *which*: its
/// footprint's normals weighted by their seen area a(x) from the truth's rays (a perfect
/// masking, no offset: [`HorizonMask::image`]'s reading with W_x = a(x)).
#[derive(Clone, Debug)]
pub struct Oracles {
    pub level: usize,
    /// y + o_T per level-k texel (row-major), level-0 texels on the image.
    pub uv: Vec<DVec2>,
    /// The seen-area weights, read as horizon-mask reads its own.
    pub seen: HorizonMask,
}

impl Oracles {
    /// The oracles of level `k` of `p` from the truth's landing `landing` and offsets
    /// o_T (`offsets`, level-k row-major).
    pub fn new(p: &Prepared, landing: &Landing, offsets: &[DVec2], k: usize) -> Oracles {
        let (mw, mh) = (p.map.width, p.map.height);
        let (w, h) = p.level_size(k);
        assert_eq!(offsets.len(), w * h, "the offsets' size");
        let uv = (0..w * h)
            .map(|i| texel_centre(mw, mh, k, i % w, i / w) + offsets[i])
            .collect();
        let a: Vec<f32> = landing.seen_area().iter().map(|&a| a as f32).collect();
        Oracles {
            level: k,
            uv,
            seen: HorizonMask::with_weights(p, a, k),
        }
    }

    /// `baked` read at the landing points' centroid (perfect *where*).
    pub fn where_image(&self, p: &Prepared, baked: &Baked, s: &Shading) -> Planes {
        method_at(p, baked, s, self.level, &self.uv)
    }

    /// `baked`'s footprint weighted by the seen area (perfect *which*); `own` its image
    /// at the base point (kept where a texel is wholly hidden).
    pub fn which_image(&self, p: &Prepared, baked: &Baked, s: &Shading, own: &Planes) -> Planes {
        self.seen.image(p, baked, s, own)
    }
}
