//! The texture-point parallax methods in the perspective view (MATH.md, "Parallax and
//! masking towards the viewer", "The methods", read as the perspective view reads a
//! method): each pixel's kernel moved by uv' - y, y the pixel centre's hit (level-0
//! texels on the image) and uv' the parallax method's point for that pixel's own view
//! direction (the hit's to_eye, in texel units: [`TexelUnits::view`]), from the heights
//! H_k of level k = floor(log2 max(|dx|, |dy|)) (the isotropic level of the pixel's
//! one-pixel differences, clamped to the pyramid; chosen here: MATH.md's "the method's
//! level of the height pyramid" for a kernel that spans levels). The kernel's taps are
//! then the camera's own lookup ([`kernel_taps`]) at the moved centre with the same
//! differences, evaluated as [`method_perspective`] does: `none` is its image bit for
//! bit.
//!
//! smith-slope reads here too: the footprint's slope moments blended at the kernel's own
//! taps ([`SlopePyramid`], every level: lean's reduction) and the pixel's own view and
//! light, its factors as measure/parallax_masks.rs makes them. horizon-mask is measured
//! in the texel-aligned view only: its weights V_x(v) max(0, v.n_x) / n_x.z belong to one
//! view, and every pixel has its own ([`supports`] says which methods this view reads).
//!
//! [`method_perspective`]: crate::render::method_perspective

use glam::{DVec2, Vec2};
use rayon::prelude::*;

use crate::lobes::Shading;
use crate::lobes::brdf::half_vector;
use crate::measure::parallax_masks::{SlopeMoments, base_variance, smith_at_taps, smith_factors};
use crate::methods::Baked;
use crate::parallax::methods::{Mask, ParallaxMethod};
use crate::parallax::offset::{LevelHeights, ParallaxSettings};
use crate::parallax::{HeightField, TexelUnits};
use crate::planes::Planes;
use crate::pyramid;
use crate::render::{Perspective, Prepared, Tap, kernel_taps, radiance_at_taps};

/// Whether the perspective view reads parallax method `m` (the texture-point methods
/// and smith-slope; not horizon-mask).
pub fn supports(m: &ParallaxMethod) -> bool {
    m.mask != Mask::Horizon
}

/// The footprints' lean moments (Bx, By, Bx^2, By^2, Bx By) at every level of the
/// pyramid, for smith-slope's reads at a kernel's taps.
pub struct SlopePyramid {
    pub levels: Vec<Planes>,
}

impl SlopePyramid {
    /// The moments of `p`'s map (lean's slopes, n.z clamped at 1e-3), reduced level by
    /// level.
    pub fn new(p: &Prepared) -> SlopePyramid {
        SlopePyramid {
            levels: pyramid::pyramid(SlopeMoments::new(p, 0).moments),
        }
    }

    /// The moments blended at `taps`.
    pub fn at_taps(&self, taps: &[Tap]) -> [f64; 5] {
        let mut out = [0.0f64; 5];
        for &(k, x, y, w) in taps {
            if w == 0.0 {
                continue;
            }
            let t = self.levels[k.min(self.levels.len() - 1)].texel(x, y);
            for (o, m) in out.iter_mut().zip(t) {
                *o += w as f64 * *m as f64;
            }
        }
        out
    }
}

/// The level heights H_k of every level of a map's pyramid (`levels` of them).
pub struct PyramidHeights {
    pub levels: Vec<LevelHeights>,
}

impl PyramidHeights {
    /// H_k for k = 0..levels of `field`.
    pub fn new(field: &HeightField, levels: usize) -> PyramidHeights {
        PyramidHeights {
            levels: (0..levels.max(1))
                .into_par_iter()
                .map(|k| LevelHeights::new(field, k))
                .collect(),
        }
    }

    /// The level a pixel of one-pixel differences `dx`, `dy` (level-0 texels) reads its
    /// heights at: floor(log2 max(|dx|, |dy|)), clamped to the levels (the top where a
    /// difference is infinite: a horizon pixel).
    pub fn level_of(&self, dx: Vec2, dy: Vec2) -> usize {
        let top = self.levels.len() - 1;
        let d = dx.length().max(dy.length());
        if !d.is_finite() {
            return top;
        }
        if d <= 1.0 {
            return 0;
        }
        (d.log2().floor() as usize).min(top)
    }
}

/// `baked`'s perspective image of `cam`'s view of `p` shaded by `s`, each pixel read at
/// parallax method `m`'s point (module header) over `heights` with `settings`, masked as
/// `m` declares (smith-slope: from `slopes`).
///
/// Panics unless `m` is one [`supports`] says this view reads, and smith-slope has its
/// `slopes`.
#[allow(clippy::too_many_arguments)]
pub fn method_perspective_at(
    p: &Prepared,
    baked: &Baked,
    s: &Shading,
    cam: &Perspective,
    m: &ParallaxMethod,
    heights: &PyramidHeights,
    slopes: Option<&SlopePyramid>,
    settings: &ParallaxSettings,
) -> Planes {
    assert!(
        supports(m),
        "{} is read in the texel-aligned view only",
        m.id
    );
    let smith = match m.mask {
        Mask::SmithSlope => Some(slopes.expect("smith-slope reads the slope pyramid")),
        _ => None,
    };
    let extra = base_variance(s);
    let eval = baked.method.evaluator(s.alpha);
    let l = s.l();
    let (mw, mh) = (p.map.width, p.map.height);
    let levels = baked.level_count();
    let c = baked.channels();
    let units = TexelUnits::new(mw, mh, cam.tile);
    let mut out = Planes::new(cam.width, cam.height, 3);
    out.data
        .par_chunks_mut(cam.width * 3)
        .enumerate()
        .for_each(|(py, row)| {
            let mut par = vec![0.0f32; c];
            let mut acc = vec![0.0f32; c];
            let mut taps = Vec::new();
            for px in 0..cam.width {
                let (fx, fy) = (px as f32 + 0.5, py as f32 + 0.5);
                let Some(hit) = cam.hit(fx, fy, mw, mh) else {
                    continue;
                };
                let diff = |h: Option<crate::render::Hit>| {
                    h.map(|d| d.texel - hit.texel)
                        .unwrap_or(Vec2::splat(f32::INFINITY))
                };
                let dx = diff(cam.hit(fx + 1.0, fy, mw, mh));
                let dy = diff(cam.hit(fx, fy + 1.0, mw, mh));
                let v = units.view(hit.to_eye);
                // A ray at or below the horizon (v.z <= 0) is not moved.
                let centre = if v.z > 0.0 {
                    let k = heights.level_of(dx, dy);
                    let y = DVec2::new(hit.texel.x as f64, hit.texel.y as f64);
                    let uv = m.at(&heights.levels[k], y, v, settings);
                    hit.texel + (uv - y).as_vec2()
                } else {
                    hit.texel
                };
                taps.clear();
                kernel_taps(
                    cam.lookup,
                    (mw, mh, levels),
                    centre,
                    dx,
                    dy,
                    cam.aniso,
                    &mut taps,
                );
                let r = match smith {
                    // The pixel's own view (world frame: slopes have no units).
                    Some(sp) if hit.to_eye.z > 0.0 => {
                        let h = half_vector(l, hit.to_eye);
                        let f = smith_factors(sp.at_taps(&taps), extra, l, hit.to_eye, h);
                        smith_at_taps(
                            p,
                            baked,
                            eval.as_ref(),
                            s,
                            &taps,
                            (l, hit.to_eye),
                            &f,
                            (&mut par, &mut acc),
                        )
                    }
                    _ => radiance_at_taps(
                        p,
                        baked,
                        eval.as_ref(),
                        s,
                        &taps,
                        (l, hit.to_eye),
                        (&mut par, &mut acc),
                    ),
                };
                let r = match &p.shadowing {
                    Some(sh) => r * sh.at_taps(&taps),
                    None => r,
                };
                row[px * 3..px * 3 + 3].copy_from_slice(&r.to_array());
            }
        });
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::{NormalMap, Surface};
    use crate::measure::parallax::Relief;
    use crate::methods::{Base, MethodSettings};
    use crate::parallax::methods::Mask;
    use crate::parallax::methods::{NONE, PARALLAX_METHODS};
    use crate::render::method_perspective;

    fn bits(p: &Planes) -> Vec<u32> {
        p.data.iter().map(|v| v.to_bits()).collect()
    }

    /// `none` is today's perspective image bit for bit; on the base plane (relief 0)
    /// every texture-point method is too (uv' = y exactly); with relief at a grazing
    /// camera they move the image; smith-slope masks (it reads the normals' slopes).
    #[test]
    fn none_and_the_base_plane_are_todays_perspective_image() {
        let heights = crate::shadows::test_field();
        let normals = NormalMap::from_normals(
            heights.width,
            heights.height,
            heights.normals(),
            "heights",
            "test",
        );
        let p = Prepared::new(Surface {
            normals,
            albedo: None,
            roughness: None,
        });
        let s = Shading::default();
        let cam = Perspective {
            width: 48,
            height: 32,
            elevation_deg: 12.0,
            distance: 2.0,
            ..Perspective::default()
        };
        let relief = Relief::new(heights, 1.0);
        let levels = p.level_count();
        let settings = ParallaxSettings::default();
        let slopes = SlopePyramid::new(&p);
        for id in ["gaussian", "vmf"] {
            let e = crate::methods::by_id(id).unwrap();
            let m = e.build_for(&MethodSettings::default(), Base::of(&s));
            let b = p.bake_levels(m, 0..=levels - 1, &|_| {});
            let today = method_perspective(&p, &b, &s, &cam);
            for (field, moves) in [
                (relief.field.scaled(0.0), false),
                (relief.field.clone(), true),
            ] {
                let h = PyramidHeights::new(&field, levels);
                for m in PARALLAX_METHODS.iter().filter(|m| supports(m)) {
                    let img =
                        method_perspective_at(&p, &b, &s, &cam, m, &h, Some(&slopes), &settings);
                    let same = bits(&img) == bits(&today);
                    // smith-slope masks by the normals' slopes, whatever the relief.
                    if m.mask == Mask::SmithSlope {
                        assert!(!same, "{id} + {} masks", m.id);
                    } else if std::ptr::eq(*m, &NONE) || !moves {
                        assert!(same, "{id} + {} (moves {moves})", m.id);
                    } else {
                        assert!(!same, "{id} + {} moves the image", m.id);
                    }
                }
            }
        }
        assert!(PARALLAX_METHODS.iter().any(|m| !supports(m)));
    }

    /// The heights' level: 0 up to one texel a pixel, then floor(log2), the top for a
    /// horizon pixel.
    #[test]
    fn the_heights_level_follows_the_pixel_footprint() {
        let field = HeightField::from_heights(&crate::shadows::test_field());
        let h = PyramidHeights::new(&field, 7);
        let d = |x: f32| Vec2::new(x, 0.0);
        assert_eq!(h.level_of(d(0.5), d(0.2)), 0);
        assert_eq!(h.level_of(d(1.9), d(0.2)), 0);
        assert_eq!(h.level_of(d(2.0), d(0.2)), 1);
        assert_eq!(h.level_of(d(0.1), d(9.0)), 3);
        assert_eq!(h.level_of(d(1e6), d(1.0)), 6);
        assert_eq!(h.level_of(Vec2::splat(f32::INFINITY), d(1.0)), 6);
    }

    /// smith-slope on flat normals (every slope 0: rho_v = 1, the diffuse factor 1) is
    /// today's perspective image bit for bit.
    #[test]
    fn smith_slope_on_flat_normals_is_todays_image() {
        let p = Prepared::new(Surface {
            normals: NormalMap::from_normals(32, 32, vec![glam::Vec3::Z; 32 * 32], "flat", "test"),
            albedo: None,
            roughness: None,
        });
        let s = Shading::default();
        let cam = Perspective {
            width: 40,
            height: 30,
            elevation_deg: 15.0,
            distance: 2.0,
            ..Perspective::default()
        };
        let levels = p.level_count();
        let flat = HeightField::new(32, 32, &vec![0.0; 32 * 32]);
        let h = PyramidHeights::new(&flat, levels);
        let slopes = SlopePyramid::new(&p);
        let smith = crate::parallax::methods::parallax_by_id("smith-slope").unwrap();
        for id in ["gaussian", "lean", "vmf"] {
            let e = crate::methods::by_id(id).unwrap();
            let m = e.build_for(&MethodSettings::default(), Base::of(&s));
            let b = p.bake_levels(m, 0..=levels - 1, &|_| {});
            let today = method_perspective(&p, &b, &s, &cam);
            let img = method_perspective_at(
                &p,
                &b,
                &s,
                &cam,
                smith,
                &h,
                Some(&slopes),
                &ParallaxSettings::default(),
            );
            assert_eq!(bits(&img), bits(&today), "{id}");
        }
    }
}
