//! Properties every method is held to (MATH.md, "Properties the tests can hold the code
//! to"), iterating over the list of methods.

use glam::Vec3;
use ndfscope_core::map::NormalMap;
use ndfscope_core::measure::metrics;
use ndfscope_core::methods::{Base, METHODS, MethodEntry, MethodSettings, all_settings};
use ndfscope_core::planes::Planes;
use ndfscope_core::render;
use ndfscope_core::{lobes::Shading, render::Perspective};

#[path = "support/bumpy.rs"]
mod support;
use support::{bumpy, prepared};

fn settings() -> MethodSettings {
    MethodSettings::default()
}

/// The shared tests run under both base lobes: Blinn-Phong, and GGX of roughness 0.3
/// (alpha 0.09) carried in every texel's parameters.
const BASES: [Base; 2] = [Base::BlinnPhong, Base::Ggx { roughness: 0.3 }];

/// Every method under every base lobe, with a label for messages.
fn methods_and_bases() -> Vec<(&'static MethodEntry, Base, String)> {
    METHODS
        .iter()
        .flat_map(|e| BASES.map(|b| (e, b, format!("{} ({:?})", e.id(), b.lobe()))))
        .collect()
}

/// Directions on the sphere, equal-area (Fibonacci), for quadrature: each carries
/// 4 pi / N sr. Its error on a lobe of exponent 64 is far below 0.1% at N = 400k.
fn fibonacci(n: usize) -> Vec<Vec3> {
    ndfscope_core::lobes::quadrature::fibonacci_sphere(n)
}

/// A footprint of identical normals makes every method reduce to its level-0 form:
/// a constant tilted map, evaluated at levels 0..=3 at several half vectors (relative
/// 2e-4: f32 sums of identical values, and exp/pow of nearly equal arguments), under
/// both base lobes.
#[test]
fn identical_normals_reduce_to_level_zero() {
    let n = Vec3::new(0.2, -0.3, 0.9).normalize();
    let p = prepared(NormalMap::constant(24, 16, n));
    let hs = [n, Vec3::new(0.3, -0.2, 0.93).normalize(), Vec3::Z];
    for (e, base, id) in methods_and_bases() {
        let b = p.bake(e.build_for(&settings(), base), &|_| {});
        let eval = b.method.evaluator(32.0);
        let mut p0 = vec![0.0; b.channels()];
        let mut pk = p0.clone();
        b.params(0, 0, 0, &mut p0);
        for k in 1..=3 {
            b.params(k, 1, 0, &mut pk);
            for h in hs {
                let (a, c) = (eval.specular(&p0, h), eval.specular(&pk, h));
                assert!(
                    (a - c).abs() <= 2e-4 * a.abs().max(1e-3),
                    "{} level {k} h {h}: {c} vs {a}",
                    id
                );
                let (a, c) = (eval.diffuse(&p0, h), eval.diffuse(&pk, h));
                assert!(
                    (a - c).abs() <= 2e-4 * a.abs().max(1e-3),
                    "{} diffuse level {k}: {c} vs {a}",
                    id
                );
            }
        }
    }
}

/// Every filtered specular lobe is a density: it integrates to 1 over the sphere.
/// Footprints of a bumpy map at level 3 (64 normals each), alpha 16 and 64, by the
/// Fibonacci rule above; under GGX (roughness 0.3, alpha 0.09: about 16 directions of
/// the rule across the lobe's half width) the exponent is unused, so once. Tolerance:
/// 1.5% either way, except above for sh, whose clamp to >= 0 adds back the ringing's
/// negative area (MATH.md: sh integrates to 1 before the clamp, which its own tests
/// check; at order 7 and alpha 64 the clamp adds about 18%).
#[test]
fn every_lobe_integrates_to_one() {
    let p = prepared(bumpy(64, 64, 3, 0.5));
    let dirs = fibonacci(400_000);
    let dw = 4.0 * std::f64::consts::PI / dirs.len() as f64;
    for (e, base, id) in methods_and_bases() {
        let b = p.bake(e.build_for(&settings(), base), &|_| {});
        let alphas: &[f32] = if base.is_ggx() {
            &[16.0]
        } else {
            &[16.0, 64.0]
        };
        for &alpha in alphas {
            let eval = b.method.evaluator(alpha);
            let mut par = vec![0.0; b.channels()];
            for (i, j) in [(0, 0), (3, 5), (7, 7)] {
                b.params(3, i, j, &mut par);
                let s: f64 = dirs
                    .iter()
                    .map(|&d| eval.specular(&par, d) as f64)
                    .sum::<f64>()
                    * dw;
                let hi = if e.info.expect.lobe_is_density {
                    1.015
                } else {
                    f64::INFINITY
                };
                assert!(
                    s > 0.985 && s < hi,
                    "{} alpha {alpha} texel {i},{j}: integral {s}",
                    id
                );
            }
        }
    }
}

/// Flipping the green channel and mirroring l and v in y leaves every result unchanged
/// (texel-aligned images at levels 0..=3 equal to relative 1e-4 of the image's peak),
/// under both base lobes. The flipped map is the same unit normals with y negated, bit
/// for bit (not normalised again: that can move a unit vector by an ulp, and vmf-aniso's
/// EM turns a one-ulp change of its input into 1.6e-4 of the peak at level 3).
#[test]
fn green_flip_symmetry() {
    let a = bumpy(32, 32, 4, 0.6);
    let mut b = a.clone();
    for n in &mut b.normals {
        n.y = -n.y;
    }
    let (pa, pb) = (prepared(a), prepared(b));
    let s = Shading {
        alpha: 24.0,
        light: Vec3::new(0.3, 0.4, 0.8),
        view: Vec3::new(-0.2, 0.3, 0.9),
        kd: 0.5,
        ks: 1.0,
        ..Default::default()
    };
    let mirror = |v: Vec3| Vec3::new(v.x, -v.y, v.z);
    let sm = Shading {
        light: mirror(s.light),
        view: mirror(s.view),
        ..s
    };
    for (e, base, id) in methods_and_bases() {
        let (s, sm) = (
            Shading {
                lobe: base.lobe(),
                ..s
            },
            Shading {
                lobe: base.lobe(),
                ..sm
            },
        );
        let ba = pa.bake(e.build_for(&settings(), base), &|_| {});
        let bb = pb.bake(e.build_for(&settings(), base), &|_| {});
        for k in 0..=3 {
            let ia = render::method_texel_aligned(&pa, &ba, &s, k);
            let ib = render::method_texel_aligned(&pb, &bb, &sm, k);
            let peak = ia.data.iter().fold(0.0f32, |m, &v| m.max(v));
            let worst = ia
                .data
                .iter()
                .zip(&ib.data)
                .fold(0.0f32, |m, (x, y)| m.max((x - y).abs()));
            assert!(
                worst <= 1e-4 * peak,
                "{} level {k}: {worst} (peak {peak})",
                id
            );
        }
    }
}

/// Level 0: every method is close to the ground truth at a moderate exponent (alpha 8,
/// relative RMSE < 15%: the gaussian's vMF base lobe is about 11% off Blinn-Phong there,
/// the largest of the methods' own level-0 approximations).
#[test]
fn level_zero_close_to_ground_truth() {
    let p = prepared(bumpy(32, 32, 5, 0.6));
    let s = Shading {
        alpha: 8.0,
        kd: 0.5,
        ..Shading::default()
    };
    let gt = render::ground_truth_texel_aligned(&p, &s, 0);
    for e in METHODS {
        let b = p.bake((e.make)(&settings()), &|_| {});
        let m = metrics::compare(&gt, &render::method_texel_aligned(&p, &b, &s, 0));
        assert!(m.rel_rmse < 0.15, "{}: {m:?}", e.id());
    }
}

/// The point of prefiltering: at level 3 of a bumpy map every other method is closer to
/// the ground truth than averaged normals (alpha 16, where SH at order 7 still holds).
#[test]
fn linear_is_worst_at_a_distance() {
    let p = prepared(bumpy(128, 128, 6, 0.5));
    let s = Shading {
        alpha: 16.0,
        ..Shading::default()
    };
    let gt = render::ground_truth_texel_aligned(&p, &s, 3);
    let errs: Vec<(&str, f64)> = METHODS
        .iter()
        .map(|e| {
            let b = p.bake_to((e.make)(&settings()), 3, &|_| {});
            (
                e.id(),
                metrics::compare(&gt, &render::method_texel_aligned(&p, &b, &s, 3)).rel_rmse,
            )
        })
        .collect();
    // Every method that filters the NDF beats every one that averages normals.
    let averaging = METHODS
        .iter()
        .zip(&errs)
        .filter(|(e, _)| !e.info.expect.filters_the_ndf);
    let best_averaging = averaging.map(|(_, r)| r.1).fold(f64::INFINITY, f64::min);
    assert!(
        best_averaging.is_finite(),
        "no averaging method to compare with"
    );
    for (e, (id, err)) in METHODS.iter().zip(&errs) {
        if e.info.expect.filters_the_ndf {
            assert!(
                *err < best_averaging,
                "{id}: {err} vs averaged normals {best_averaging} ({errs:?})"
            );
        }
    }
}

/// The perspective view renders something for every method: finite, non-negative, and
/// close to the supersampled truth in the rows nearest the camera (the bottom quarter),
/// where a pixel covers about one texel, so every method is near its level-0 form.
/// Relative RMSE allowed in the rows nearest the camera. Measured (alpha 16, 1024-spp
/// reference, whose own noise is a few percent): vmf 0.087, gaussian 0.092, sh 0.098,
/// lean 0.108, toksvig 0.136, linear 0.266 (the footprint still holds several texels
/// near the bottom edge). 0.35 leaves a margin over linear; a wrong level, tap, axis or
/// formula gives errors of order 1.
const NEAR_TOLERANCE: f64 = 0.35;

#[test]
fn perspective_renders_every_method() {
    let p = prepared(bumpy(128, 128, 7, 0.4));
    let cam = Perspective {
        width: 64,
        height: 48,
        ..Default::default()
    };
    let s = Shading {
        alpha: 16.0,
        ..Shading::default()
    };
    let gt = render::supersampled_perspective(&p, &s, &cam, 1024, 1);
    let gt_mean = gt.data.iter().map(|&v| v as f64).sum::<f64>();
    assert!(gt_mean > 0.0);
    let near = |img: &Planes| {
        let rows = img.height / 4;
        let skip = (img.height - rows) * img.width * img.channels;
        Planes {
            width: img.width,
            height: rows,
            channels: img.channels,
            data: img.data[skip..].to_vec(),
        }
    };
    for e in METHODS {
        let b = p.bake((e.make)(&settings()), &|_| {});
        let img = render::method_perspective(&p, &b, &s, &cam);
        assert!(
            img.data.iter().all(|v| v.is_finite() && *v >= 0.0),
            "{}",
            e.id()
        );
        assert!(img.data.iter().any(|v| *v > 0.0), "{}: black", e.id());
        let m = metrics::compare(&near(&gt), &near(&img));
        println!("{}: near rows {m:?}", e.id());
        assert!(m.rel_rmse < NEAR_TOLERANCE, "{}: {m:?}", e.id());
    }
}

/// A method's bake key names everything its bake reads besides the map: equal keys
/// under two settings give identical pyramids, different keys different ones (the app
/// keeps the bakes whose key a settings change leaves alone).
#[test]
fn bake_keys_tell_when_a_bake_changes() {
    let p = prepared(bumpy(16, 16, 9, 0.5));
    let a = MethodSettings::default();
    // Every declared setting moved off its default.
    let mut b = MethodSettings::default();
    for d in all_settings() {
        b.set(d, if d.default > d.min { d.min } else { d.max });
    }
    for e in METHODS {
        let (ma, mb) = ((e.make)(&a), (e.make)(&b));
        let (ba, bb) = (p.bake(ma.clone(), &|_| {}), p.bake(mb.clone(), &|_| {}));
        let same = ba.levels.len() == bb.levels.len()
            && ba.levels.iter().zip(&bb.levels).all(|(x, y)| x == y);
        assert_eq!(
            ma.bake_key() == mb.bake_key(),
            same,
            "{}: keys {} / {}",
            e.id(),
            ma.bake_key(),
            mb.bake_key()
        );
        assert_eq!(ma.bake_key().id, e.id());
    }
}

/// Linear and toksvig equal the ground truth exactly at level 0 (MATH.md): one normal,
/// r = 1, alpha' = alpha, so both are the Blinn-Phong lobe and Lambert term of the
/// texel's own normal. Exact up to f32 rounding: renormalising a unit normal moves n.h
/// by about 1e-7, which the power alpha = 90 amplifies to about 1e-5; relative RMSE
/// below 2e-5 is asserted.
#[test]
fn linear_and_toksvig_are_exact_at_level_zero() {
    let p = prepared(bumpy(32, 32, 10, 0.7));
    let s = Shading {
        alpha: 90.0,
        kd: 0.7,
        ..Shading::default()
    };
    let gt = render::ground_truth_texel_aligned(&p, &s, 0);
    for e in METHODS.iter().filter(|e| e.info.expect.exact_at_level0) {
        let b = p.bake((e.make)(&settings()), &|_| {});
        let m = metrics::compare(&gt, &render::method_texel_aligned(&p, &b, &s, 0));
        assert!(m.rel_rmse < 2e-5, "{}: {m:?}", e.id());
    }
}
