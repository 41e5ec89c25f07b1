//! The methods with parallax: `none` is today's texel-aligned image bit for bit, with and
//! without relief; on the base plane (relief 0) every parallax method reads the base
//! point, its image none's and its coordinate error 0; on the bumps at 15 degrees every
//! combination is finite and pom lands nearer the truth's centroid than none.

use super::*;
use crate::measure::parallax::{Relief, texel_aligned};
use crate::measure::parallax_fixtures::{bakes, bits, shading, surface_of, view};
use crate::parallax::methods::Mask;
use crate::render::method_texel_aligned;

/// `none` reads T's own texel: today's texel-aligned image bit for bit, at levels 0 and
/// 2, on the base plane and with relief, at a grazing view.
#[test]
fn none_is_todays_texel_aligned_image_bit_for_bit() {
    let heights = crate::shadows::test_field();
    let p = surface_of(&heights);
    let s = shading(view(15.0, 30.0));
    let relief = Relief::new(heights, 1.0);
    for field in [&relief.field.scaled(0.0), &relief.field] {
        for k in [0usize, 2] {
            let (w, h) = p.level_size(k);
            let offsets = vec![DVec2::ZERO; w * h];
            let heights = LevelHeights::new(field, k);
            let none = ParallaxPoints::new(
                &crate::parallax::methods::NONE,
                &heights,
                field,
                s.v(),
                &offsets,
                &ParallaxSettings::default(),
            );
            for b in bakes(&p, &s, k, &["linear", "lean", "vmf", "sh"]) {
                let today = method_texel_aligned(&p, &b, &s, k);
                let got = method_at(&p, &b, &s, k, &none.uv);
                assert_eq!(bits(&got), bits(&today), "{} at {k}", b.method.info().id);
            }
        }
    }
}

/// At relief 0 every parallax method's uv' is the base point: its image is none's bit
/// for bit and its coordinate error 0 (o_T = 0).
#[test]
fn on_the_base_plane_every_parallax_method_is_none() {
    let heights = crate::shadows::test_field();
    let p = surface_of(&heights);
    let s = shading(view(15.0, 30.0));
    let field = Relief::new(heights, 0.0).field;
    let k = 2;
    let t = texel_aligned(&p, &s, &field, k, 2);
    let points = ParallaxPoints::all(
        &field,
        k,
        s.v(),
        &t.split.offsets,
        &ParallaxSettings::default(),
    );
    assert_eq!(points.len(), PARALLAX_METHODS.len());
    for b in bakes(&p, &s, k, &["lean", "vmf"]) {
        let none = bits(&method_at(&p, &b, &s, k, &points[0].uv));
        for q in &points {
            assert_eq!(q.coordinate_error, 0.0, "{}", q.method.id);
            assert_eq!(
                bits(&method_at(&p, &b, &s, k, &q.uv)),
                none,
                "{}",
                q.method.id
            );
        }
    }
}

/// The bumps at 15 degrees: every method with every parallax method has finite figures
/// against GT*, the moving ones differ from none, and pom's uv' is nearer the landing
/// points' centroid than the base point is (none's error is RMS |o_T| itself).
#[test]
fn on_the_bumps_pom_lands_nearer_the_truth_than_none() {
    let heights = crate::shadows::test_field();
    let p = surface_of(&heights);
    let s = shading(view(15.0, 30.0));
    let field = Relief::new(heights, 1.0).field;
    let k = 2;
    let t = texel_aligned(&p, &s, &field, k, 2);
    let points = ParallaxPoints::all(
        &field,
        k,
        s.v(),
        &t.split.offsets,
        &ParallaxSettings::default(),
    );
    let error = |id: &str| {
        points
            .iter()
            .find(|q| q.method.id == id)
            .unwrap()
            .coordinate_error
    };
    assert!((error("none") - t.figures.rms_offset).abs() < 1e-9);
    assert!(error("pom") < error("none"), "{points:?}");
    for b in bakes(&p, &s, k, &["linear", "lean", "vmf"]) {
        let none = method_at(&p, &b, &s, k, &points[0].uv);
        for q in &points {
            let img = method_at(&p, &b, &s, k, &q.uv);
            let f = t.method(&img);
            assert!(
                f.rel_rmse.is_finite() && f.rmse.is_finite(),
                "{}",
                q.method.id
            );
            assert!(q.coordinate_error.is_finite());
            // The texture points that move (the masking methods read at the base point).
            if q.method.id != "none" && q.method.mask == Mask::None {
                assert_ne!(bits(&img), bits(&none), "{}", q.method.id);
            }
        }
    }
}
