//! The parallax methods' texture points (MATH.md, "Parallax and masking towards the
//! viewer", "The methods") against the exact visible point ([`exact`]): exact cases,
//! pom's step bound, and each method's coordinate error on the bumps.

use glam::{DVec2, Vec3};

use super::*;
use crate::parallax::exact;
use crate::parallax::methods::{PARALLAX_METHODS, parallax_by_id, parse_parallax_methods};

/// The view direction of elevation `e_deg` degrees and azimuth `phi` (tangent frame).
fn view(e_deg: f64, phi: f64) -> Vec3 {
    let e = e_deg.to_radians();
    Vec3::new(
        (e.cos() * phi.cos()) as f32,
        (e.cos() * phi.sin()) as f32,
        e.sin() as f32,
    )
}

/// The shadows' bumps (64x64, heights up to about 6 texels), mean removed.
fn bumps() -> HeightField {
    HeightField::from_heights(&crate::shadows::test_field())
}

/// A `w` x `h` field at constant height `c` (not mean-removed: a plane at z = c).
fn plane_at(w: usize, h: usize, c: f32) -> HeightField {
    HeightField {
        width: w,
        height: h,
        h: vec![c; w * h],
        mean: 0.0,
        lo: c,
        hi: c,
        dx: 0.0,
        dy: 0.0,
    }
}

#[test]
fn the_list_of_parallax_methods() {
    let ids: Vec<&str> = PARALLAX_METHODS.iter().map(|m| m.id).collect();
    assert_eq!(
        ids,
        [
            "none",
            "offset",
            "offset-limited",
            "pom",
            "smith-slope",
            "horizon-mask"
        ]
    );
    for m in PARALLAX_METHODS {
        assert!(std::ptr::eq(parallax_by_id(m.id).unwrap(), *m));
        assert!(!m.name.is_empty() && !m.summary.is_empty());
    }
    assert!(parallax_by_id("smith").is_none());
    let s = ParallaxSettings::default();
    assert_eq!((s.pom_min_steps, s.pom_max_steps), (8, 32));
    assert_eq!(pom_steps(Vec3::Z, &s), 8);
    assert_eq!(pom_steps(view(30.0, 0.0), &s), 20);
    assert_eq!(pom_steps(Vec3::new(1.0, 0.0, 1e-6), &s), 32);
}

/// `--parallax-methods`' lists: none first and once, the list's order, "all", and an
/// unknown id refused naming it and the ids known.
#[test]
fn parallax_method_lists_parse_or_are_refused() {
    let ids = |s: &str| -> Vec<&str> {
        parse_parallax_methods(s)
            .unwrap()
            .iter()
            .map(|m| m.id)
            .collect()
    };
    assert_eq!(ids("pom"), ["none", "pom"]);
    assert_eq!(
        ids("smith-slope, pom,none,pom"),
        ["none", "pom", "smith-slope"]
    );
    assert_eq!(ids("all").len(), PARALLAX_METHODS.len());
    let e = parse_parallax_methods("pom,smith").unwrap_err();
    assert!(e.contains("\"smith\"") && e.contains("horizon-mask"), "{e}");
    assert!(!e.contains('\n'));
    assert!(parse_parallax_methods("").is_err());
}

/// H_k = R_k H: level 1 of an 8x8 field is the 2x2 boxes' means, read at the level-1
/// texel's centre (level-0 point (2i + 1, 2j + 1)); an odd 7x5 field keeps its mean at
/// level 1 (3x2, area-weighted boxes); level 0 is the field itself.
#[test]
fn level_heights_are_the_reduced_heights_read_at_level_k() {
    let h: Vec<f32> = (0..64).map(|i| ((i * 37) % 11) as f32 * 0.5).collect();
    let f = HeightField::new(8, 8, &h);
    let l1 = LevelHeights::new(&f, 1);
    assert_eq!(
        (l1.field.width, l1.field.height, l1.scale),
        (4, 4, DVec2::splat(0.5))
    );
    for j in 0..4 {
        for i in 0..4 {
            let at = |c: usize, r: usize| f.h[r * 8 + c] as f64;
            let (c, r) = (2 * i, 2 * j);
            let want = (at(c, r) + at(c + 1, r) + at(c, r + 1) + at(c + 1, r + 1)) / 4.0;
            let got = l1.sample(DVec2::new(c as f64 + 1.0, r as f64 + 1.0));
            assert!((got - want).abs() < 1e-5, "({i}, {j}): {got} vs {want}");
        }
    }
    // Wrapping: the point a tile away reads the same.
    let p = DVec2::new(0.3, 7.9);
    assert!((l1.sample(p) - l1.sample(p + DVec2::new(8.0, -8.0))).abs() < 1e-9);
    let odd: Vec<f32> = (0..35).map(|i| ((i * 13) % 7) as f32).collect();
    let f = HeightField::new(7, 5, &odd);
    let l1 = LevelHeights::new(&f, 1);
    assert_eq!((l1.field.width, l1.field.height), (3, 2));
    let mean = l1.field.h.iter().map(|&v| v as f64).sum::<f64>() / 6.0;
    assert!(mean.abs() < 1e-5, "{mean}");
    let l0 = LevelHeights::new(&f, 0);
    assert_eq!((l0.field.h.clone(), l0.scale), (f.h.clone(), DVec2::ONE));
    let (lo, hi) = l1.range();
    assert!(lo >= f.lo as f64 && hi <= f.hi as f64 && lo < hi);
}

/// A plane at constant height c: offset lands at y + c u exactly, which is where the
/// exact march lands, and pom too; offset-limited's shift is offset's times v.z. A flat
/// field as the parallax builds it (mean removed: c = 0) moves nothing.
#[test]
fn on_a_plane_offset_and_pom_are_exact() {
    let s = ParallaxSettings::default();
    for c in [-1.5f32, 0.0, 2.25] {
        let field = plane_at(16, 8, c);
        for level in [0, 1, 2] {
            let hk = LevelHeights::new(&field, level);
            for (e, phi) in [(5.0, 0.4), (15.0, 2.0), (45.0, 3.5), (80.0, 5.9)] {
                let v = view(e, phi);
                for y in [DVec2::new(3.25, 4.5), DVec2::new(15.9, 0.1)] {
                    let ray = Ray::new(y, v);
                    let want = y + c as f64 * ray.u;
                    let x = exact(&field, &ray).x;
                    assert!((x - want).length() < 1e-12, "exact {x} vs {want}");
                    assert_eq!(offset(&hk, y, v, &s), want);
                    assert!((pom(&hk, y, v, &s) - want).length() < 1e-12);
                    let vz = ray.tan_e / (1.0 + ray.tan_e * ray.tan_e).sqrt();
                    let lim = offset_limited(&hk, y, v, &s) - y;
                    assert!((lim - (want - y) * vz).length() < 1e-12, "{lim}");
                }
            }
        }
    }
    let flat = HeightField::new(8, 8, &[3.0; 64]);
    let hk = LevelHeights::new(&flat, 0);
    let (y, v) = (DVec2::new(2.5, 6.0), view(10.0, 1.0));
    for m in PARALLAX_METHODS {
        assert_eq!(m.at(&hk, y, v, &s), y, "{}", m.id);
    }
}

/// On the bumps, at every level: offset-limited's shift is offset's times v.z, and
/// looking straight down every method reads y.
#[test]
fn offset_limiting_scales_the_shift_by_v_z_and_the_vertical_view_reads_y() {
    let field = bumps();
    let s = ParallaxSettings::default();
    for level in [0, 2] {
        let hk = LevelHeights::new(&field, level);
        for k in 0..50 {
            let y = DVec2::new(k as f64 * 1.27 % 64.0, k as f64 * 3.31 % 64.0);
            for e in [10.0, 40.0, 75.0] {
                let v = view(e, k as f64 * 0.37);
                let vz = (e as f64).to_radians().sin();
                let (a, b) = (offset(&hk, y, v, &s) - y, offset_limited(&hk, y, v, &s) - y);
                assert!((b - a * vz).length() < 1e-6 * (1.0 + a.length()), "{a} {b}");
            }
            for m in PARALLAX_METHODS {
                assert_eq!(m.at(&hk, y, Vec3::Z, &s), y, "{}", m.id);
            }
        }
    }
}

/// RMS of |uv' - x*| over a grid of y (2 x 2 rays a texel) and four azimuths, and pom's
/// bound: the share of rays whose exact crossing lies in pom's bracket, and the largest
/// error / bound over those rays.
struct Errors {
    rms: [f64; 4],
    in_bracket: f64,
    worst_ratio: f64,
}

fn errors(field: &HeightField, e_deg: f64) -> Errors {
    let hk = LevelHeights::new(field, 0);
    let s = ParallaxSettings::default();
    let (mut sums, mut n) = ([0.0f64; 4], 0usize);
    let (mut inside, mut worst) = (0usize, 0.0f64);
    for phi in [0.3, 1.9, 3.4, 5.0] {
        let v = view(e_deg, phi);
        for r in 0..2 * field.height {
            for c in 0..2 * field.width {
                let y = DVec2::new((c as f64 + 0.5) / 2.0, (r as f64 + 0.5) / 2.0);
                let truth = exact(field, &Ray::new(y, v));
                let (x, z) = (truth.x, truth.z);
                let hit = pom_hit(&hk, y, v, &s);
                for (k, uv) in [
                    y,
                    offset(&hk, y, v, &s),
                    offset_limited(&hk, y, v, &s),
                    hit.uv,
                ]
                .into_iter()
                .enumerate()
                {
                    sums[k] += (uv - x).length_squared();
                }
                let slack = 1e-9;
                if z >= hit.bracket.0 - slack && z <= hit.bracket.1 + slack {
                    inside += 1;
                    worst = worst.max((hit.uv - x).length() / hit.bound);
                }
                n += 1;
            }
        }
    }
    Errors {
        rms: sums.map(|s| (s / n as f64).sqrt()),
        in_bracket: inside as f64 / n as f64,
        worst_ratio: worst,
    }
}

/// On the bumps at level 0: pom's error is within its bound |u| (H_hi - H_lo) / J for
/// every ray whose exact crossing lies in pom's bracket, which is most rays; the RMS
/// coordinate error of each method at 15 and 45 degrees (printed); pom's below offset's
/// at 15 degrees; and none's is the mean |z* u|.
#[test]
fn on_the_bumps_pom_is_within_its_bound_and_beats_offset_at_grazing_views() {
    let field = bumps();
    for e in [15.0, 45.0] {
        let err = errors(&field, e);
        println!(
            "parallax at {e} degrees on the bumps (H_hi - H_lo = {:.2} texels), RMS |uv' - x*| \
             in level-0 texels: none {:.3}, offset {:.3}, offset-limited {:.3}, pom {:.3}; \
             pom's crossing in its bracket for {:.1}% of rays, largest error / bound there {:.3}",
            field.hi - field.lo,
            err.rms[0],
            err.rms[1],
            err.rms[2],
            err.rms[3],
            100.0 * err.in_bracket,
            err.worst_ratio
        );
        assert!(err.worst_ratio <= 1.0 + 1e-9, "pom beyond its bound at {e}");
        assert!(
            err.in_bracket > 0.9,
            "pom's bracket held x* for {}",
            err.in_bracket
        );
        assert!(err.rms[3] < err.rms[0], "pom no better than none at {e}");
        if e == 15.0 {
            assert!(
                err.rms[3] < err.rms[1],
                "pom {} vs offset {}",
                err.rms[3],
                err.rms[1]
            );
        }
    }
}
