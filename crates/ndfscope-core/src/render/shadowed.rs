//! Shadows in the perspective view and in any render of a [`Prepared`] surface
//! (MATH.md, "Shadows"): a surface carries a [`Shadowing`] (the true visibility V_x of
//! every level-0 texel, and the pyramid V^_k of one visibility method for the methods'
//! panes), and then
//!
//! - every reference shades each level-0 texel with its V_x (`shade_texel`): the
//!   supersampled pixel reference each sample's texel, the footprint-matched reference
//!   every texel under the method's taps, the texel-aligned ground truth GT_k;
//! - every method's render multiplies its shading by the visibility method's V^ read
//!   at the same taps (trilinear, weighted as its parameters are): V^ times the
//!   method's own shading, as the panes show it.
//!
//! With `visibility_only`, the references show the lit fraction itself (V_x as grey)
//! instead of shading: the supersampled true lit fraction of each pixel, which a
//! visibility method's own image ([`visibility_perspective`]) is measured against.

use glam::Vec3;

use crate::Result;
use crate::planes::Planes;
use crate::pyramid;
use crate::render::Perspective;
use crate::render::{Prepared, Tap};
use crate::shadows::heights::Heights;
use crate::shadows::shadow_map::{ShadowMap, evaluate_level};
use crate::shadows::vis::{
    HorizonSettings, ShadowMapSettings, VisKind, VisMethod, evaluate, horizon_fetch,
    horizon_or_make,
};

/// What a shadowed render reads.
#[derive(Clone, Debug)]
pub struct Shadowing {
    /// V_x of every level-0 texel under the light (row-major, the map's size).
    pub truth: Vec<f32>,
    /// The visibility method the panes are shadowed with and its V^_k, level 0 first;
    /// None: the methods' renders are not shadowed.
    pub panes: Option<(&'static str, Vec<Planes>)>,
    /// The references give V_x alone (grey), not the shading.
    pub visibility_only: bool,
}

impl Shadowing {
    /// The shadows of `heights` (with the map's `normals`) under `light`: the truth
    /// V_x, and visibility method `pane`'s V^ pyramid on the methods' renders (the
    /// horizon map of `hs` given, or made when it needs one).
    #[allow(clippy::too_many_arguments)]
    pub fn with_panes(
        pane: &'static VisMethod,
        hs: &HorizonSettings,
        ss: &ShadowMapSettings,
        heights: &Heights,
        normals: &[Vec3],
        horizon: Option<&Planes>,
        light: Vec3,
    ) -> Result<Shadowing> {
        let pyr = visibility_pyramid(pane, hs, ss, heights, normals, horizon, light)?;
        Ok(Shadowing {
            truth: crate::shadows::horizon::visibility(heights, light, hs.radius).data,
            panes: Some((pane.id, pyr)),
            visibility_only: false,
        })
    }

    /// The references show the truth V_x alone; the methods are not shadowed.
    pub fn visibility_only(truth: Vec<f32>) -> Shadowing {
        Shadowing {
            truth,
            panes: None,
            visibility_only: true,
        }
    }

    /// V_x of level-0 texel (x, y).
    #[inline]
    pub fn at(&self, width: usize, x: usize, y: usize) -> f32 {
        self.truth[y * width + x]
    }

    /// The panes' V^ at the taps, weighted as the taps are (1 without a visibility
    /// method).
    #[inline]
    pub fn at_taps(&self, taps: &[Tap]) -> f32 {
        match &self.panes {
            Some((_, levels)) => taps
                .iter()
                .map(|&(k, x, y, w)| w * levels[k.min(levels.len() - 1)].texel(x, y)[0])
                .sum(),
            None => 1.0,
        }
    }

    /// The panes' V^ of texel (x, y) of level k (1 without a visibility method).
    #[inline]
    pub fn at_level(&self, k: usize, x: usize, y: usize) -> f32 {
        match &self.panes {
            Some((_, levels)) => levels[k.min(levels.len() - 1)].texel(x, y)[0],
            None => 1.0,
        }
    }
}

/// V^_k of visibility method `m` at every level of the map (level 0 first, one channel
/// each) under `light`: the heights, the map's normals (row-major) and, for a
/// horizon-map method, the horizon map of `hs` (made here when None).
pub fn visibility_pyramid(
    m: &VisMethod,
    hs: &HorizonSettings,
    ss: &ShadowMapSettings,
    heights: &Heights,
    normals: &[Vec3],
    horizon: Option<&Planes>,
    light: Vec3,
) -> Result<Vec<Planes>> {
    let (w, h) = (heights.width, heights.height);
    let n_levels = pyramid::level_count(w, h);
    match &m.kind {
        VisKind::Horizon(hm) => {
            let horizon = horizon_or_make(horizon, heights, hs);
            let floats = (hm.floats)(hs);
            let fetch = horizon_fetch(hm, hs, &horizon, normals);
            // Level 0 evaluated texel by texel, never stored whole; then each level
            // reduced from the one before and evaluated.
            let (l0e, a) = crate::shadows::vis::light_index(hs, light);
            let mut t = vec![0.0f32; floats];
            let mut out = vec![Planes::from_fn(w, h, 1, |x, y, o| {
                fetch(x, y, &mut t);
                o[0] = (hm.eval)(hs, &t, l0e, a);
            })];
            if n_levels > 1 {
                let (w1, h1) = pyramid::next_size(w, h);
                let mut level = pyramid::reduce_with((w, h), (w1, h1), floats, fetch);
                out.push(evaluate(hm, hs, &level, light));
                while out.len() < n_levels {
                    level = pyramid::reduce(&level);
                    out.push(evaluate(hm, hs, &level, light));
                }
            }
            Ok(out)
        }
        VisKind::ShadowMap(sm_m) => {
            let sm = ShadowMap::new(heights, light)?;
            let hn = heights.normals();
            Ok((0..n_levels)
                .map(|k| evaluate_level(sm_m, ss, &sm, heights, &hn, k).visibility)
                .collect())
        }
    }
}

/// A visibility method's own image in the perspective view: its V^ pyramid read through
/// each pixel's kernel (the methods' taps, anisotropy `cam.aniso`), as grey RGB; 0
/// above the horizon.
pub fn visibility_perspective(p: &Prepared, levels: &[Planes], cam: &Perspective) -> Planes {
    let size = (p.map.width, p.map.height);
    crate::render::per_kernel(cam, size, levels.len(), cam.aniso, |k| {
        Vec3::splat(
            k.taps
                .iter()
                .map(|&(l, x, y, w)| w * levels[l].texel(x, y)[0])
                .sum(),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lobes::Shading;
    use crate::map::{NormalMap, Surface};
    use crate::measure::shadow_figures::shadow_figures;
    use crate::render::{self, ground_truth_texel_aligned};
    use crate::shadows::horizon::visibility;
    use crate::shadows::vis::{VIS_METHODS, vis_by_id};

    fn surface(h: &Heights) -> Prepared {
        Prepared::new(Surface {
            normals: NormalMap::from_normals(h.width, h.height, h.normals(), "test", "test"),
            albedo: None,
            roughness: None,
        })
    }

    fn shading() -> Shading {
        let e = 20f32.to_radians();
        Shading {
            light: Vec3::new(0.8 * e.cos(), 0.6 * e.cos(), e.sin()),
            kd: 0.5,
            ..Default::default()
        }
    }

    /// Every method's pyramid has the map's levels, values in [0, 1], and at each level
    /// equals the figures' V^_k (the same definitions, reached another way).
    #[test]
    fn the_pyramid_is_the_figures_visibility_at_every_level() {
        let h = crate::shadows::test_field();
        let p = surface(&h);
        let s = shading();
        let hs = HorizonSettings::default();
        let ss = ShadowMapSettings::default();
        let horizon = crate::shadows::vis::horizon_map(&h, &hs);
        for m in VIS_METHODS {
            let pyr =
                visibility_pyramid(m, &hs, &ss, &h, &p.map.normals, Some(&horizon), s.l()).unwrap();
            assert_eq!(pyr.len(), p.level_count(), "{}", m.id);
            for k in [0usize, 2, 4] {
                let gt = ground_truth_texel_aligned(&p, &s, k);
                let f =
                    shadow_figures(&p, &h, &s, k, &gt, &hs, &ss, &[*m], Some(&horizon)).unwrap();
                let want = &f.methods[0].visibility.data;
                let got = &pyr[k].data;
                let worst = got
                    .iter()
                    .zip(want)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0f32, f32::max);
                assert!(worst < 1e-5, "{} level {k}: {worst}", m.id);
                assert!(got.iter().all(|v| (-1e-6..=1.0 + 1e-6).contains(v)));
            }
        }
    }

    /// A shadowed surface: its texel-aligned ground truth is the figures' GT_k, a
    /// method's texel-aligned render is its plain render times the panes' V^_k, its
    /// perspective render times V^ at its taps; the visibility-only references give
    /// V_x's supersampled mean (a grey image between 0 and 1, darker than all-lit).
    #[test]
    fn a_shadowed_surface_shades_with_the_visibility() {
        let h = crate::shadows::test_field();
        let plain = surface(&h);
        let s = shading();
        let hs = HorizonSettings::default();
        let ss = ShadowMapSettings::default();
        let m = vis_by_id("horizon-table").unwrap();
        let sh = Shadowing::with_panes(m, &hs, &ss, &h, &plain.map.normals, None, s.l()).unwrap();
        let pyr = sh.panes.clone().unwrap().1;
        let truth = visibility(&h, s.l(), hs.radius).data;
        assert_eq!(sh.truth, truth);
        let shadowed = surface(&h).with_shadowing(sh);
        let k = 2;
        let gt = ground_truth_texel_aligned(&plain, &s, k);
        let f = shadow_figures(&plain, &h, &s, k, &gt, &hs, &ss, &[m], None).unwrap();
        let got = ground_truth_texel_aligned(&shadowed, &s, k);
        for (a, b) in got.data.iter().zip(&f.shaded_truth.data) {
            assert!((a - b).abs() <= 1e-5 * b.abs().max(1.0), "{a} vs {b}");
        }
        let method = crate::methods::by_id("linear").unwrap();
        let built = method.build_for(&Default::default(), crate::methods::Base::of(&s));
        let baked = plain.bake(built, &|_| {});
        let a = render::method_texel_aligned(&plain, &baked, &s, k);
        let b = render::method_texel_aligned(&shadowed, &baked, &s, k);
        for (i, (x, y)) in a.data.chunks(3).zip(b.data.chunks(3)).enumerate() {
            let v = pyr[k].data[i];
            for c in 0..3 {
                assert!((y[c] - x[c] * v).abs() <= 1e-6 * x[c].abs().max(1.0));
            }
        }
        let cam = Perspective {
            width: 24,
            height: 16,
            ..Default::default()
        };
        let a = render::method_perspective(&plain, &baked, &s, &cam);
        let b = render::method_perspective(&shadowed, &baked, &s, &cam);
        let vis = visibility_perspective(&plain, &pyr, &cam);
        for ((x, y), v) in a.data.iter().zip(&b.data).zip(&vis.data) {
            assert!(
                (y - x * v).abs() <= 1e-5 * x.abs().max(1.0),
                "{y} vs {x} x {v}"
            );
        }
        let only = surface(&h).with_shadowing(Shadowing::visibility_only(truth));
        let r = crate::measure::reference::pixel_reference(&only, &s, &cam, 16, 3);
        let mask = r.mask();
        let vals: Vec<f32> = r
            .image
            .mean
            .data
            .chunks(3)
            .zip(&mask)
            .filter(|(_, m)| **m)
            .map(|(c, _)| {
                assert!(c[0] == c[1] && c[1] == c[2]);
                c[0]
            })
            .collect();
        assert!(!vals.is_empty());
        assert!(vals.iter().all(|v| (0.0..=1.0).contains(v)));
        let mean = vals.iter().sum::<f32>() / vals.len() as f32;
        assert!(mean > 0.2 && mean < 0.99, "{mean}");
    }
}
