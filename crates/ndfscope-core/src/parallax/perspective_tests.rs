//! The perspective reference marched from the eye (MATH.md, "Parallax and masking towards
//! the viewer", "Perspective"): its P halves are today's pixel reference's bit for bit,
//! at strength 0 so are P*'s; with relief some samples move and P* - P is estimated by
//! its own halves; the texel units of a camera's world ray.
//!
//! [`eye_reference`] is the wiring the measures would hold (the parallax cannot import
//! the camera or the noisy images): the pixel reference's own samples as a
//! [`PixelSamples`], and the halves combined into [`Noisy`] images.

use glam::{Vec2, Vec3};

use super::*;
use crate::lobes::Shading;
use crate::lobes::brdf::half_vector;
use crate::map::{NormalMap, Surface};
use crate::measure::curved::debiased_rel_rms_of_difference;
use crate::measure::noisy::{Noisy, debiased_rel_rmse};
use crate::measure::reference::{pixel_reference, pixel_reference_halves};
use crate::planes::Planes;
use crate::render::{
    Perspective, PixelFilter, Prepared, Rng, kernel_bounded, pixel_hash, shade_texel,
    stratified_samples,
};
use crate::shadows::Heights;

/// The pixel reference's samples of one camera, seed and shading.
struct CameraSamples<'a> {
    p: &'a Prepared,
    s: &'a Shading,
    cam: &'a Perspective,
    frame: (Vec3, Vec3, Vec3, Vec3),
    seed: u64,
}

impl PixelSamples for CameraSamples<'_> {
    fn bounded(&self, px: usize, py: usize) -> bool {
        let (mw, mh) = (self.p.map.width, self.p.map.height);
        kernel_bounded(self.cam, px as f32 + 0.5, py as f32 + 0.5, mw, mh)
    }

    /// As `pixel_reference_halves` and `supersample_pixel` draw them.
    fn samples(&self, px: usize, py: usize, part: u64, n: usize, out: &mut Vec<Option<EyeSample>>) {
        let mut rng =
            Rng::new(self.seed ^ part.wrapping_mul(0xD1B5_4A32_D192_ED03) ^ pixel_hash(px, py));
        let mut pts = Vec::with_capacity(n);
        stratified_samples(n, &mut rng, &mut pts);
        let (eye, right, up, forward) = self.frame;
        let (mw, mh) = (self.p.map.width, self.p.map.height);
        out.extend(pts.iter().map(|q| {
            let q = self.cam.pixel_filter.warp(*q);
            self.cam
                .hit_with(
                    eye,
                    right,
                    up,
                    forward,
                    px as f32 + q.x,
                    py as f32 + q.y,
                    mw,
                    mh,
                )
                .map(|h| EyeSample {
                    texel: h.texel,
                    to_eye: h.to_eye,
                })
        }));
    }

    fn shade(&self, x: usize, y: usize, to_eye: Vec3) -> Vec3 {
        let l = self.s.l();
        shade_texel(self.p, x, y, l, half_vector(l, to_eye), self.s)
    }
}

/// P*, P* - P and P as noisy images, with the halves they came from.
struct EyeReference {
    star: Noisy,
    difference: Noisy,
    plain: Noisy,
    halves: EyeHalves,
}

/// The perspective reference marched from the eye over `field` (the map's heights), with
/// today's pixel reference's samples (`spp`, `seed`).
fn eye_reference(
    p: &Prepared,
    s: &Shading,
    cam: &Perspective,
    field: &HeightField,
    spp: usize,
    seed: u64,
) -> EyeReference {
    let pixels = CameraSamples {
        p,
        s,
        cam,
        frame: cam.frame(),
        seed,
    };
    let units = TexelUnits::new(p.map.width, p.map.height, cam.tile);
    let halves = eye_halves(
        (cam.width, cam.height),
        spp,
        field,
        &units,
        &MarchSettings::default(),
        &pixels,
    );
    let noisy = |h: &[Planes; 2]| Noisy::from_halves(&h[0], &h[1]);
    EyeReference {
        star: noisy(&halves.star),
        difference: noisy(&halves.difference),
        plain: noisy(&halves.plain),
        halves,
    }
}

fn surface_of(heights: &Heights) -> Prepared {
    let normals = NormalMap::from_normals(
        heights.width,
        heights.height,
        heights.normals(),
        "heights",
        "test",
    );
    Prepared::new(Surface {
        normals,
        albedo: None,
        roughness: None,
    })
}

fn shading() -> Shading {
    Shading {
        alpha: 32.0,
        kd: 0.3,
        ..Shading::default()
    }
}

fn camera(elevation: f32, filter: PixelFilter) -> Perspective {
    Perspective {
        width: 48,
        height: 32,
        elevation_deg: elevation,
        azimuth_deg: 25.0,
        distance: 2.5,
        pixel_filter: filter,
        ..Perspective::default()
    }
}

fn bits(p: &Planes) -> Vec<u32> {
    p.data.iter().map(|v| v.to_bits()).collect()
}

/// P's halves are `pixel_reference_halves`' bit for bit at any strength (the same samples
/// summed the same way), and their noisy image is `pixel_reference`'s; at strength 0
/// every ray lands at y, so P*'s halves are P's bit for bit and P* - P is 0, with both
/// pixel filters, at a grazing and a steep view (horizon pixels in the image at 12
/// degrees, none missing at 60).
#[test]
fn at_strength_zero_the_eye_reference_is_todays_bit_for_bit() {
    let heights = crate::shadows::test_field();
    let p = surface_of(&heights);
    let s = shading();
    let relief = HeightField::from_heights(&heights);
    let flat = relief.scaled(0.0);
    for (e, filter) in [
        (12.0, PixelFilter::Box),
        (60.0, PixelFilter::Gaussian),
        (12.0, PixelFilter::Gaussian),
    ] {
        let cam = camera(e, filter);
        let today = pixel_reference_halves(&p, &s, &cam, 16, 7);
        let image = pixel_reference(&p, &s, &cam, 16, 7).image;
        for field in [&flat, &relief] {
            let r = eye_reference(&p, &s, &cam, field, 16, 7);
            assert_eq!(bits(&r.halves.plain[0]), bits(&today.a), "e_v {e}");
            assert_eq!(bits(&r.halves.plain[1]), bits(&today.b), "e_v {e}");
            assert_eq!(r.halves.horizon, today.horizon);
            assert_eq!(bits(&r.plain.mean), bits(&image.mean));
            assert_eq!(bits(&r.plain.variance), bits(&image.variance));
            assert_eq!(r.halves.spp, today.spp);
        }
        let r = eye_reference(&p, &s, &cam, &flat, 16, 7);
        assert_eq!(bits(&r.star.mean), bits(&image.mean), "e_v {e}");
        assert_eq!(bits(&r.star.variance), bits(&image.variance), "e_v {e}");
        assert!(r.difference.mean.data.iter().all(|&v| v == 0.0));
        assert_eq!(r.halves.moved, 0);
        let horizon = today.horizon.iter().filter(|&&h| h).count();
        println!(
            "e_v {e} {filter:?}: {horizon} horizon pixels of {}",
            cam.width * cam.height
        );
        assert_eq!(horizon > 0, e < 30.0, "e_v {e}: {horizon} horizon pixels");
    }
}

/// With relief (the bumps, 6 texels tall on a 64-texel tile, and the same at a tenth of
/// that) samples move, more at a grazing view and with more relief. P* - P's halves are
/// each half's per-sample differences: their mean is P*'s minus P's within f32 rounding
/// of sums of 8 terms of size up to 1 (held within 1e-5). Where few samples move (the
/// tenth, at 60 degrees: 10% of them) the difference's variance is well below P*'s, as
/// MATH.md expects: a sample that stays adds nothing to it, so it is about twice the
/// moved fraction of P*'s (0.26 measured; held under 1/2 over the counted pixels); at
/// full relief most samples move by several texels and the difference is as noisy as P*
/// itself (printed). rel_rmse(P vs P*) is printed debiased by the difference's own
/// halves (P and P* share their samples, so debiasing each by its own variance, as for
/// independent images, takes off far too much: printed beside it), with the moved
/// fraction and the march's cost.
#[test]
fn the_eye_reference_moves_samples_with_relief() {
    let heights = crate::shadows::test_field();
    let p = surface_of(&heights);
    let s = shading();
    let full = HeightField::from_heights(&heights);
    let mut moved = Vec::new();
    for (strength, field) in [(1.0, full.clone()), (0.1, full.scaled(0.1))] {
        for e in [12.0f32, 60.0] {
            let cam = camera(e, PixelFilter::Box);
            let r = eye_reference(&p, &s, &cam, &field, 16, 3);
            let h = &r.halves;
            for part in 0..2 {
                for ((d, a), b) in h.difference[part]
                    .data
                    .iter()
                    .zip(&h.star[part].data)
                    .zip(&h.plain[part].data)
                {
                    assert!((d - (a - b)).abs() < 1e-5, "e_v {e}: {d} against {}", a - b);
                }
            }
            let mask: Vec<bool> = h.horizon.iter().map(|&x| !x).collect();
            let d = debiased_rel_rms_of_difference(&r.difference, &r.star, &mask);
            let naive = debiased_rel_rmse(&r.plain, &r.star, Some(&mask));
            let var = |n: &Noisy| -> f64 {
                n.variance
                    .data
                    .chunks_exact(3)
                    .zip(&mask)
                    .filter(|(_, m)| **m)
                    .map(|(v, _)| v.iter().map(|&x| x as f64).sum::<f64>())
                    .sum()
            };
            let (vd, vs) = (var(&r.difference), var(&r.star));
            let f = h.moved as f64 / h.marched.max(1) as f64;
            println!(
                "strength {strength} e_v {e}: moved {f:.3} of {} samples marched, {:.1} steps a \
                 sample; rel_rmse(P vs P*) {:.4} (raw {:.4}; as if independent {:.4}); variance of \
                 P* - P / of P*: {:.3}",
                h.marched,
                h.steps as f64 / h.marched.max(1) as f64,
                d.rel_rmse,
                d.rel_rmse_raw,
                naive.rel_rmse,
                vd / vs
            );
            assert!(h.marched > 0 && d.rel_rmse.is_finite());
            if strength < 1.0 && e == 60.0 {
                assert!(vd < 0.5 * vs, "{vd} against {vs}");
            }
            moved.push(f);
        }
    }
    // Full relief at 12 and 60 degrees, then a tenth of it.
    assert!(
        moved[0] > moved[1] && moved[2] > moved[3] && moved[3] > 0.0,
        "{moved:?}"
    );
    assert!(moved[0] > moved[2] && moved[1] > moved[3], "{moved:?}");
}

/// A camera's world ray in texel units: a world point at height Z over the plane point
/// P along the direction e towards the eye, P + (Z / e.z) e, is on the image at
/// (X W / L, -Y H / L); the ray through P's texel point is over it at the height Z
/// sqrt(W H) / L. Held within 1e-4 texel: the view is normalised in f32 (a relative
/// 1e-7 of a travel of up to 350 texels here: heights up to 70 texels, elevations from
/// 11 degrees), for square texels (where the direction keeps its angles: within 1e-6 of
/// e), 64 x 32 texels on a tile of 2 and 100 x 300 on a tile of 1/2.
#[test]
fn texel_units_map_a_world_ray_to_the_texel_ray() {
    let mut rng = crate::numerics::rng::Rng::new(9);
    for (w, h, tile) in [(64usize, 64usize, 1.0f32), (64, 32, 2.0), (100, 300, 0.5)] {
        let units = TexelUnits::new(w, h, tile);
        assert_eq!(units.is_square(), w == h);
        for _ in 0..200 {
            let plane = Vec2::new(rng.range(-3.0, 3.0), rng.range(-3.0, 3.0));
            let phi = rng.range(0.0, std::f32::consts::TAU);
            let el = rng.range(0.2, 1.5);
            let e = Vec3::new(el.cos() * phi.cos(), el.cos() * phi.sin(), el.sin());
            let texel = Vec2::new(plane.x / tile * w as f32, -plane.y / tile * h as f32);
            let ray = units.ray(texel, e);
            if w == h {
                assert!((units.view(e) - e).length() < 1e-6);
            }
            let z_world = rng.range(0.0, 0.2) as f64;
            let q = plane.as_dvec2() + (z_world / e.z as f64) * e.truncate().as_dvec2();
            let want =
                glam::DVec2::new(q.x / tile as f64 * w as f64, -q.y / tile as f64 * h as f64);
            let got = ray.at(z_world * units.z);
            assert!(
                (got - want).length() < 1e-4,
                "{w}x{h} on {tile}: {got} against {want}"
            );
        }
    }
}
