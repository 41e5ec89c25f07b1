//! The parallax's wiring: the eye reference's P is the pixel reference bit for bit and at
//! strength 0 so is P*; the texel-aligned GT_k is today's bit for bit, and at strength 0
//! (and looking straight down, at any strength) GT* is too, the floor 0 and every
//! method's figure today's; with relief the floor is positive and the seen area averages
//! 1; the relief factor; the march's cost probe.

use glam::Vec3;

use super::*;
use crate::measure::parallax_fixtures::{bits, shading, surface_of, view};
use crate::measure::reference::pixel_reference;
use crate::render::{PixelFilter, ground_truth_texel_aligned};

/// P is `pixel_reference`'s bit for bit (mean, variance, horizon, spp) with and without
/// relief; at strength 0 P* is too and P* - P is 0, with both pixel filters, at a grazing
/// view (horizon pixels in it) and a steep one; with relief samples move at the grazing
/// view and P* differs from P.
#[test]
fn the_eye_reference_is_the_pixel_reference_at_strength_zero() {
    let heights = crate::shadows::test_field();
    let p = surface_of(&heights);
    let s = shading(view(45.0, 0.0));
    let relief = Relief::new(heights, 1.0);
    let flat = relief.field.scaled(0.0);
    for (e, filter) in [(12.0, PixelFilter::Box), (60.0, PixelFilter::Gaussian)] {
        let cam = Perspective {
            width: 40,
            height: 24,
            elevation_deg: e,
            azimuth_deg: 25.0,
            distance: 2.5,
            pixel_filter: filter,
            ..Perspective::default()
        };
        let today = pixel_reference(&p, &s, &cam, 16, 7);
        for field in [&flat, &relief.field] {
            let r = eye_reference(&p, &s, &cam, field, 16, 7);
            assert_eq!(bits(&r.plain.image.mean), bits(&today.image.mean), "e {e}");
            assert_eq!(bits(&r.plain.image.variance), bits(&today.image.variance));
            assert_eq!(r.plain.horizon, today.horizon);
            assert_eq!(r.plain.spp, today.spp);
        }
        let r = eye_reference(&p, &s, &cam, &flat, 16, 7);
        assert_eq!(bits(&r.star.mean), bits(&today.image.mean), "e {e}");
        assert_eq!(bits(&r.star.variance), bits(&today.image.variance), "e {e}");
        assert!(r.difference.mean.data.iter().all(|&v| v == 0.0));
        assert_eq!((r.moved, r.moved_fraction()), (0, 0.0));
        assert!(r.marched > 0);
        if e < 30.0 {
            assert!(today.horizon_pixels() > 0);
            let r = eye_reference(&p, &s, &cam, &relief.field, 16, 7);
            assert!(r.moved_fraction() > 0.1, "{}", r.moved_fraction());
            assert!(rel_rmse(&r.plain.image.mean, &r.star.mean) > 0.0);
        }
    }
}

/// GT_k is `ground_truth_texel_aligned`'s bit for bit at every level. At strength 0 A is
/// the identity, GT*_k is GT_k bit for bit, the floor, where and which are 0, no texel is
/// hidden, the seen area is 1 everywhere and every image's figure against GT* is its
/// figure against GT; looking straight down the same holds with full relief.
#[test]
fn at_strength_zero_the_truth_is_todays_bit_for_bit() {
    let heights = crate::shadows::test_field();
    let p = surface_of(&heights);
    let relief = Relief::new(heights.clone(), 1.0);
    let flat = Relief::new(heights, 0.0);
    assert_eq!((flat.field.lo, flat.field.hi), (0.0, 0.0));
    let down = Vec3::Z;
    assert!(straight_down(down) && !straight_down(view(80.0, 10.0)));
    for (v, field) in [(view(12.0, 30.0), &flat.field), (down, &relief.field)] {
        let s = shading(v);
        for k in [0, 2, 4] {
            let t = texel_aligned(&p, &s, field, k, 4);
            assert_eq!(bits(&t.gt), bits(&ground_truth_texel_aligned(&p, &s, k)));
            assert!(t.landing.is_identity());
            assert_eq!(bits(t.truth()), bits(&t.gt), "level {k} view {v}");
            let f = &t.figures;
            assert_eq!((f.floor, f.which_only, f.all_hidden), (0.0, 0.0, 0));
            assert!(f.where_only < 1e-6 && f.rms_offset == 0.0, "{f:?}");
            assert_eq!(t.seen.hidden, 0);
            assert_eq!((t.seen.min, t.seen.max, t.seen.mean), (1.0, 1.0, 1.0));
            // A method's image: any image of the level's size serves.
            let mut m = t.gt.clone();
            m.data.iter_mut().for_each(|v| *v *= 1.1);
            let mf = t.method(&m);
            assert_eq!(mf.rel_rmse, mf.rel_rmse_vs_gt);
            assert_eq!(mf.rel_rmse_vs_gt, metrics::compare(&t.gt, &m).rel_rmse);
        }
    }
}

/// With relief at a grazing view the floor is positive and larger than at a steep one,
/// some texels are hidden, the seen area averages 1 and reaches above 1 (facets facing
/// the viewer), the offsets are non-zero; GT* against itself is 0.
#[test]
fn with_relief_the_floor_is_positive() {
    let heights = crate::shadows::test_field();
    let p = surface_of(&heights);
    let relief = Relief::new(heights, 1.0);
    let mut floors = Vec::new();
    for e in [12.0, 60.0] {
        let s = shading(view(e, 30.0));
        let t = texel_aligned(&p, &s, &relief.field, 2, 4);
        let f = &t.figures;
        println!(
            "e_v {e}: floor {:.4}, where {:.4}, which {:.4}, RMS offset {:.2}, hidden {:.3}, \
             seen area {:.3}..{:.3}, A in {:.3} s",
            f.floor,
            f.where_only,
            f.which_only,
            f.rms_offset,
            t.seen.hidden_fraction(),
            t.seen.min,
            t.seen.max,
            t.landing_seconds
        );
        assert!(f.floor > 0.0 && f.rms_offset > 0.0, "{f:?}");
        assert!((t.seen.mean - 1.0).abs() < 1e-6, "{:?}", t.seen);
        assert!(t.seen.max > 1.0);
        assert_eq!(t.method(t.truth()).rel_rmse, 0.0);
        assert!(t.landing_seconds >= 0.0);
        if e < 30.0 {
            assert!(t.seen.hidden > 0);
        }
        floors.push(f.floor);
    }
    assert!(floors[0] > floors[1], "{floors:?}");
}

/// The relief factor scales the field (H_lo, H_hi with it) and 1 keeps it as read.
#[test]
fn the_relief_factor_scales_the_heights() {
    let heights = crate::shadows::test_field();
    let one = Relief::new(heights.clone(), 1.0);
    let plain = HeightField::from_heights(&heights);
    assert_eq!(one.field.h, plain.h);
    let half = Relief::new(heights, 0.5);
    assert!((half.field.hi - 0.5 * plain.hi).abs() < 1e-5);
    assert!((half.field.lo - 0.5 * plain.lo).abs() < 1e-5);
    assert_eq!(half.factor, 0.5);
}

/// The march's cost probe is positive and finite, and more rays cost more: S = 8 against
/// S = 2 is 16 times the rays (held above 4 times, for a machine's noise).
#[test]
fn the_march_cost_grows_with_the_rays() {
    let field = HeightField::from_heights(&crate::shadows::test_field());
    let v = view(15.0, 30.0);
    let settings = MarchSettings::default();
    let few = march_seconds(&field, v, 2, &settings);
    let many = march_seconds(&field, v, 8, &settings);
    println!("march: {few:.2e} s at S = 2, {many:.2e} s at S = 8");
    assert!(few > 0.0 && few.is_finite());
    assert!(many > 4.0 * few, "{many} against {few}");
}
