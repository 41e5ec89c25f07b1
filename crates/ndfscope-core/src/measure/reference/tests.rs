use super::*;
use crate::map;
use crate::measure::metrics;
use crate::measure::noisy::debiased_rel_rmse;
use crate::methods::{METHODS, MethodSettings};
use crate::render::{lod_at, method_perspective, trilinear_taps};

fn surface(name: &str) -> Prepared {
    Prepared::new(map::open(name, &Default::default()).unwrap())
}

fn shading() -> Shading {
    Shading {
        alpha: 32.0,
        kd: 0.3,
        ..Shading::default()
    }
}

fn camera(elevation: f32, distance: f32) -> Perspective {
    Perspective {
        width: 48,
        height: 32,
        elevation_deg: elevation,
        distance,
        ..Perspective::default()
    }
}

/// At anisotropy 1 the kernel is the renderer's trilinear rule, tap for tap.
#[test]
fn kernel_at_aniso_one_is_the_renderers() {
    let p = surface("builtin:bumps@64x48");
    let cam = camera(20.0, 3.0);
    let (mw, mh, levels) = (p.map.width, p.map.height, p.level_count());
    let mut checked = 0;
    for py in (0..cam.height).step_by(3) {
        for px in (0..cam.width).step_by(5) {
            let (fx, fy) = (px as f32 + 0.5, py as f32 + 0.5);
            let k = pixel_kernel(&cam, fx, fy, mw, mh, levels, 1);
            let r = lod_at(&cam, fx, fy, mw, mh);
            assert_eq!(k.is_some(), r.is_some());
            if let (Some(k), Some((t, _, lod))) = (k, r) {
                let (taps, n) = trilinear_taps(mw, mh, levels, t, lod);
                assert_eq!(k.taps, taps[..n].to_vec(), "pixel {px},{py}");
                checked += 1;
            }
        }
    }
    assert!(checked > 50);
}

/// The halves' noise estimate is right: the relative standard error falls as
/// 1/sqrt(N) (64 to 1024 spp: a factor 4, within 15%), and a 64-spp reference and a
/// 1024-spp one of other seeds agree once debiased: their debiased relative RMSE is
/// under 0.02 (it estimates 0), while the raw one carries the 64-spp noise.
#[test]
fn pixel_reference_noise_is_estimated() {
    let p = surface("builtin:bumps@64x64");
    let (s, cam) = (shading(), camera(25.0, 2.5));
    let lo = pixel_reference(&p, &s, &cam, 64, 1);
    let hi = pixel_reference(&p, &s, &cam, 1024, 2);
    let mask = hi.mask();
    let (e_lo, e_hi) = (
        lo.image.rel_std_error(Some(&mask)),
        hi.image.rel_std_error(Some(&mask)),
    );
    assert!(
        e_lo > 0.0 && (e_lo / e_hi / 4.0 - 1.0).abs() < 0.15,
        "{e_lo} {e_hi}"
    );
    let d = debiased_rel_rmse(&lo.image, &hi.image, Some(&mask));
    assert!(d.rel_rmse < 0.02, "{d:?}");
    assert!(d.rel_rmse_raw > 2.0 * d.rel_rmse.max(0.01), "{d:?}");
    // The pattern of halves averages to plain supersampling's estimator: the old
    // function at 1024 spp agrees with the halves within their noise.
    let plain = crate::render::supersampled_perspective(&p, &s, &cam, 1024, 3);
    let d = debiased_rel_rmse(
        &crate::measure::noisy::Noisy::exact(plain),
        &hi.image,
        Some(&mask),
    );
    assert!(d.rel_rmse < 0.03, "{d:?}");
}

/// The Monte Carlo footprint-matched reference converges to the exact one: debiased
/// relative RMSE under 0.01 at 2048 samples, for the isotropic and a 4x kernel, and for
/// EWA lookups (eccentricity up to 4; their taps are many and small). (The
/// debiased figure of two images that agree estimates 0, and its own noise, about
/// the square root of the correction's scatter, is near 0.02 at 256 samples here, 0.005
/// at 2048.)
#[test]
fn footprint_reference_by_sampling_matches_the_exact_one() {
    let p = surface("builtin:bumps@32x32");
    let (s, cam) = (shading(), camera(20.0, 3.0));
    let ewa = Perspective {
        lookup: crate::render::Lookup::Ewa,
        ..cam
    };
    for (cam, aniso) in [(cam, 1), (cam, 4), (ewa, 4)] {
        let exact = footprint_reference_exact(&p, &s, &cam, aniso);
        let mc = footprint_reference(&p, &s, &cam, aniso, 2048, 7);
        let d = debiased_rel_rmse(
            &mc,
            &crate::measure::noisy::Noisy::exact(exact.clone()),
            None,
        );
        assert!(d.rel_rmse < 0.01, "{:?} aniso {aniso}: {d:?}", cam.lookup);
        assert!(exact.data.iter().any(|v| *v > 0.0));
    }
}

/// With identical normals every method's NDF is exact: against the footprint-matched
/// reference of its own (trilinear) kernel, linear MIP has no error beyond f32 rounding
/// (measured 1.0e-5 relative: renormalising the filtered normal moves n.h by about
/// 1e-7, which the exponent 32 amplifies, plus sums of a few hundred weighted shadings;
/// 5e-5 is allowed).
#[test]
fn identical_normals_have_no_ndf_error() {
    let n = vec![Vec3::new(0.3, -0.2, 0.93).normalize(); 32 * 32];
    let p = Prepared::new(crate::map::Surface {
        normals: crate::map::NormalMap::from_normals(32, 32, n, "flat", "test"),
        albedo: None,
        roughness: None,
    });
    let (s, cam) = (shading(), camera(20.0, 3.0));
    let exact = footprint_reference_exact(&p, &s, &cam, 1);
    let b = p.bake(METHODS[0].build(&MethodSettings::default()), &|_| {});
    let m = method_perspective(&p, &b, &s, &cam);
    let e = metrics::compare(&exact, &m);
    assert!(e.rel_rmse < 5e-5, "{e:?}");
}

/// Straight down, the sampled NDF error of every method is within 0.01 of the exact
/// footprint-matched computation (the criterion the perspective figures are held to).
#[test]
fn ndf_error_by_sampling_matches_the_exact_one_straight_down() {
    let p = surface("builtin:bumps@64x64");
    let (s, cam) = (shading(), camera(89.0, 8.0));
    let exact = footprint_reference_exact(&p, &s, &cam, 1);
    let mc = footprint_reference(&p, &s, &cam, 1, 512, 11);
    for e in METHODS {
        let b = p.bake(e.build(&MethodSettings::default()), &|_| {});
        let m = method_perspective(&p, &b, &s, &cam);
        let want = metrics::compare(&exact, &m).rel_rmse;
        let got = debiased_rel_rmse(&crate::measure::noisy::Noisy::exact(m), &mc, None).rel_rmse;
        assert!(
            (got - want).abs() < 0.01,
            "{}: sampled {got}, exact {want}",
            e.id()
        );
    }
}
