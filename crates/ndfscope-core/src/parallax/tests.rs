//! The march against the exact cell walk (MATH.md, "Parallax and masking towards the
//! viewer"), the exact walk against dense sampling, and the rays that land at y.

use glam::{DVec2, Vec3};

use super::*;
use crate::numerics::rng::Rng;
use crate::shadows::Heights;

/// The view direction of elevation `e_deg` degrees and azimuth `phi` (tangent frame).
fn view(e_deg: f64, phi: f64) -> Vec3 {
    let e = e_deg.to_radians();
    Vec3::new(
        (e.cos() * phi.cos()) as f32,
        (e.cos() * phi.sin()) as f32,
        e.sin() as f32,
    )
}

/// The smooth field: the shadows' bumps (64x64, heights up to about 6 texels).
fn smooth() -> HeightField {
    HeightField::from_heights(&crate::shadows::test_field())
}

/// The sharp field: independent heights uniform in [0, 3) texels, 32x32 (neighbours
/// differ by up to 3 texels: K is large and the march misses slivers).
fn sharp() -> HeightField {
    let mut rng = Rng::new(28);
    let h: Vec<f32> = (0..32 * 32).map(|_| rng.range(0.0, 3.0)).collect();
    HeightField::new(32, 32, &h)
}

/// `n` rays towards elevation `e_deg` over `field`, their y and azimuths uniform.
fn rays(field: &HeightField, e_deg: f64, n: usize, seed: u64) -> Vec<(Ray, Vec3)> {
    let mut rng = Rng::new(seed);
    (0..n)
        .map(|_| {
            let y = DVec2::new(
                rng.next_f64_open0() * field.width as f64,
                rng.next_f64_open0() * field.height as f64,
            );
            let v = view(e_deg, rng.next_f64_open0() * std::f64::consts::TAU);
            (Ray::new(y, v), v)
        })
        .collect()
}

const ELEVATIONS: [f64; 5] = [5.0, 15.0, 30.0, 60.0, 85.0];

/// The heights lose their mean (the base plane is the mean plane); H_lo < 0 < H_hi; Dx,
/// Dy bound the bilinear slope (checked by finite differences at random points); a
/// constant field is 0 exactly; scaling by 0 gives the base plane.
#[test]
fn a_height_field_is_its_heights_less_their_mean() {
    let f = smooth();
    let mean = f.h.iter().map(|&v| v as f64).sum::<f64>() / f.h.len() as f64;
    assert!(mean.abs() < 1e-5, "{mean}");
    assert!(f.lo < 0.0 && f.hi > 0.0 && f.hi - f.lo < 7.0);
    let mut rng = Rng::new(3);
    let (k, eps) = (f.slope_bound(), 1e-4);
    for _ in 0..2000 {
        let p = DVec2::new(rng.range(0.0, 64.0) as f64, rng.range(0.0, 64.0) as f64);
        let phi = rng.range(0.0, std::f32::consts::TAU) as f64;
        let d = DVec2::new(phi.cos(), phi.sin());
        let slope = (f.sample(p + eps * d) - f.sample(p - eps * d)) / (2.0 * eps);
        assert!(slope.abs() <= k * (1.0 + 1e-3), "{slope} > {k}");
    }
    let flat = HeightField::new(8, 4, &[3.7; 32]);
    assert!(flat.h.iter().all(|&v| v == 0.0));
    assert_eq!((flat.lo, flat.hi, flat.dx, flat.dy), (0.0, 0.0, 0.0, 0.0));
    assert!((flat.mean - 3.7f32 as f64).abs() < 1e-12);
    let zero = f.scaled(0.0);
    assert!(zero.h.iter().all(|&v| v == 0.0) && zero.hi == 0.0);
}

/// The exact walk lands on a root of g (or at H_lo), never below a crossing that dense
/// sampling of g (every 1/64 texel of travel) finds, and with g >= 0 above it.
#[test]
fn the_exact_walk_finds_the_first_crossing() {
    for (name, field) in [("smooth", smooth()), ("sharp", sharp())] {
        for e in ELEVATIONS {
            for (ray, _) in rays(&field, e, 150, 7) {
                let hit = exact(&field, &ray);
                let g = ray.clearance(&field, hit.z);
                assert!(g <= 1e-9, "{name} {e}: g(z*) = {g}");
                assert!(hit.z == field.lo as f64 || g >= -1e-9, "{name} {e}: {g}");
                let above = min_clearance(&field, &ray, field.hi as f64, hit.z + 1e-7);
                assert!(above >= -1e-9, "{name} {e}: a crossing above z*: {above}");
                let (hi, dz) = (field.hi as f64, ray.tan_e / 64.0);
                let dense = (0..)
                    .map(|k| (hi - k as f64 * dz).max(field.lo as f64))
                    .find(|&z| z <= field.lo as f64 || ray.clearance(&field, z) <= 0.0)
                    .unwrap();
                assert!(dense <= hit.z + 1e-9, "{name} {e}: {dense} above {}", hit.z);
                assert_eq!(hit.x, ray.at(hit.z));
            }
        }
    }
}

/// The march against the exact walk, MATH.md's bound held ray by ray: over [above, H_hi]
/// (every sample there had g > 0) the ray is never deeper than K Delta / 2 under the
/// surface; a ray whose exact z* is in its last bracket has x* within Delta 2^-b of
/// travel of the exact one; the others missed a sliver. The fraction of rays whose
/// landing texel differs is printed and held small:
///
/// - where no sliver is missed, a texel can differ only when x* is within Delta 2^-b
///   (7.6e-6 texel) of a texel edge: a fraction of about 4 Delta 2^-b = 3e-5 of the
///   rays; held under 1e-3;
/// - a miss needs the ray to graze a crest, entering and leaving the surface within one
///   step (a chord under the surface shorter than Delta = 1/2 texel), which a smooth
///   field rarely offers: on the bumps (K Delta / 2 = 0.52 texel at 5 degrees) 0.45% of
///   the rays at 5 degrees, 0.25% at 15, none from 60 (measured, seeds fixed); held under
///   1% at every elevation, every differing texel a miss or the edge case above. The
///   sharp field (neighbours up to 3 texels apart: K Delta / 2 about 1.1 texels) is the
///   march's worst case, a chord under every other crest: 19% at 5 degrees, 4% at 30,
///   0.2% at 60; printed, and held under 10% where the view is steep (30 degrees and up).
#[test]
fn the_march_agrees_with_the_exact_walk_within_its_bound() {
    let settings = MarchSettings::default();
    let n = 2000;
    for (name, field) in [("smooth", smooth()), ("sharp", sharp())] {
        for e in ELEVATIONS {
            let (mut missed, mut differs, mut differs_kept, mut steps) = (0, 0, 0, 0);
            let mut bound = 0.0;
            for (ray, v) in rays(&field, e, n, 11) {
                let m = march(&field, &ray, &settings);
                let x = exact(&field, &ray);
                let k = field.sliver_bound(v, settings.delta);
                bound = k;
                assert!(m.z <= x.z + 1e-9, "{name} {e}: march above the exact");
                assert!(m.z <= m.above);
                let depth = -min_clearance(&field, &ray, field.hi as f64, m.above);
                assert!(depth <= k + 1e-9, "{name} {e}: a sliver {depth} deep > {k}");
                let miss = x.z > m.above + 1e-9;
                if !miss {
                    let travel = (m.x - x.x).length();
                    assert!(
                        travel <= settings.travel_error() + 1e-9,
                        "{name} {e}: x* off by {travel}"
                    );
                }
                let texel_differs = m.texel(&field) != x.texel(&field);
                missed += usize::from(miss);
                differs += usize::from(texel_differs);
                differs_kept += usize::from(texel_differs && !miss);
                steps += m.steps;
            }
            let f = |c: usize| c as f64 / n as f64;
            println!(
                "{name:>6} e_v {e:>4}: landing texel differs {:.4}, slivers missed {:.4} \
                 (bound K Delta/2 = {bound:.3} texel), differs without a miss {:.4}, \
                 {:.1} steps a ray",
                f(differs),
                f(missed),
                f(differs_kept),
                steps as f64 / n as f64
            );
            assert!(f(differs_kept) < 1e-3, "{name} {e}");
            if name == "smooth" {
                assert!(f(differs) < 0.01 && f(missed) < 0.01, "{name} {e}");
            } else if e >= 30.0 {
                assert!(f(differs) < 0.1, "{name} {e}");
            }
        }
    }
}

/// A ray looking straight down (v.z = 1) lands at y, at the height H(y), marched or
/// exactly.
#[test]
fn a_vertical_ray_lands_at_y() {
    let field = smooth();
    let mut rng = Rng::new(5);
    for _ in 0..200 {
        let y = DVec2::new(rng.range(0.0, 64.0) as f64, rng.range(-64.0, 128.0) as f64);
        let ray = Ray::new(y, Vec3::Z);
        assert!(ray.is_vertical());
        for hit in [
            march(&field, &ray, &MarchSettings::default()),
            exact(&field, &ray),
        ] {
            assert_eq!(hit.x, y);
            assert_eq!(hit.z, field.sample(y));
            assert_eq!(hit.texel(&field), field.texel_of(y));
        }
    }
}

/// Over a flat field (any constant, which loses its mean) and at strength 0 (a height
/// map's, or a field scaled by 0), every ray lands at its own y, at any elevation down
/// to grazing: today's images.
#[test]
fn a_flat_field_and_strength_zero_land_at_y() {
    let raw: Vec<f32> = (0..24 * 16).map(|i| (i as f32 * 0.37).sin()).collect();
    let fields = [
        HeightField::new(24, 16, &[2.5; 24 * 16]),
        HeightField::from_heights(&Heights::from_height_map(24, 16, &raw, 0.0, false)),
        smooth().scaled(0.0),
    ];
    for field in &fields {
        for e in [1.0, 5.0, 30.0, 89.0] {
            for (ray, _) in rays(field, e, 100, 13) {
                for hit in [
                    march(field, &ray, &MarchSettings::default()),
                    exact(field, &ray),
                ] {
                    assert_eq!(hit.x, ray.y, "e_v {e}");
                    assert_eq!(hit.z, 0.0);
                }
            }
        }
    }
}

/// The fraction of rays whose texel changes from Delta = 1/2 to 1/8 (the figure the
/// parallax truth reports), printed per field and elevation, with 2 x 2 rays a texel:
/// 0 on a flat field and looking straight down; on the smooth field under 1% at every
/// elevation (0.24% at 5 degrees, as its missed slivers); the sharp field's larger (16%
/// at 5 degrees, 2% at 30, none from 60).
#[test]
fn the_texel_change_from_delta_one_half_to_one_eighth() {
    let (coarse, fine) = (
        MarchSettings::default(),
        MarchSettings::with_delta(FINE_DELTA),
    );
    let flat = HeightField::new(16, 16, &[1.0; 256]);
    assert_eq!(
        texel_change_fraction(&flat, view(5.0, 0.3), 2, &coarse, &fine),
        0.0
    );
    for (name, field) in [("smooth", smooth()), ("sharp", sharp())] {
        assert_eq!(
            texel_change_fraction(&field, Vec3::Z, 2, &coarse, &fine),
            0.0
        );
        for e in ELEVATIONS {
            let f = texel_change_fraction(&field, view(e, 0.7), 2, &coarse, &fine);
            println!("{name:>6} e_v {e:>4}: texel changes from Delta 1/2 to 1/8: {f:.4}");
            assert!((0.0..=1.0).contains(&f));
            if name == "smooth" {
                assert!(f < 0.01, "{name} {e}: {f}");
            }
        }
    }
    // The ray origins: S x S cell midpoints inside the texel.
    let o: Vec<DVec2> = ray_origins(3, 5, 2).collect();
    assert_eq!(
        o,
        [
            DVec2::new(3.25, 5.25),
            DVec2::new(3.75, 5.25),
            DVec2::new(3.25, 5.75),
            DVec2::new(3.75, 5.75)
        ]
    );
}
