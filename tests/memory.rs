//! Bakes that keep only the levels a view reads: a level built straight from level 0
//! equals the same level of the whole pyramid, a partial bake holds what it says and no
//! more, and the views read only the levels they ask for.
//!
//! Tolerance of "equal to f32 rounding" (linear methods): the whole pyramid makes level k
//! in k steps, each a sum of at most 9 weighted texels rounded in f32 (the step of an odd
//! size covers up to 3 texels per axis), which is off by at most 9 u M, with u = 2^-24
//! the unit roundoff and M the largest magnitude of the channel at level 0 (every level is
//! a convex combination of level 0, and an error of level m passes into level m+1 through
//! weights summing to 1). The direct build sums in f64 with the same f32 step weights
//! composed in f64; it rounds each composite weight and the result once, 2 u M. So the two
//! differ by at most (9 k + 2) u M; the tests allow (10 k + 2) eps M, eps = 2 u, about
//! twice that. A non-linear method (vmf) fits each level from the one below whatever
//! levels are kept, so there the levels must be equal bit for bit.

use glam::Vec3;
use ndfscope_core::map::{ColorMap, Surface};
use ndfscope_core::methods::{METHODS, MethodSettings};
use ndfscope_core::planes::Planes;
use ndfscope_core::pyramid::{self, Footprints};
use ndfscope_core::render::{self, Prepared, Rng};
use ndfscope_core::{lobes::Shading, render::Perspective};

#[path = "support/bumpy.rs"]
mod support;
use support::{bumpy, prepared};

/// Largest magnitude of each channel over a level.
fn channel_max(p: &Planes) -> Vec<f32> {
    let mut m = vec![0.0f32; p.channels];
    for t in p.data.chunks_exact(p.channels.max(1)) {
        for (a, v) in m.iter_mut().zip(t) {
            *a = a.max(v.abs());
        }
    }
    m
}

/// `got` is level k of the whole pyramid `want` to the rounding of the k steps (header).
fn assert_rounding_close(what: &str, k: usize, got: &Planes, want: &Planes, m: &[f32]) {
    assert_eq!(
        (got.width, got.height, got.channels),
        (want.width, want.height, want.channels),
        "{what}: level {k} shape"
    );
    let c = got.channels;
    let mut worst = 0.0f32;
    for (i, (a, b)) in got.data.iter().zip(&want.data).enumerate() {
        let tol = (10 * k + 2) as f32 * f32::EPSILON * m[i % c];
        let d = (a - b).abs();
        assert!(
            d <= tol,
            "{what}: level {k} texel {} channel {}: {a} vs {b} (tolerance {tol:e})",
            i / c,
            i % c
        );
        worst = worst.max(d / m[i % c].max(f32::MIN_POSITIVE));
    }
    // The difference is rounding: below the bound, and not zero everywhere by accident
    // of a path that did not change (reported for the record when run with --nocapture).
    println!("{what}: level {k}: largest difference {worst:e} M");
}

/// Sizes that do not halve exactly, and tall enough (>= 64 rows at levels 2 and 3) for
/// the direct build to be the one used.
const SIZES: [(usize, usize); 2] = [(301, 259), (263, 515)];

#[test]
fn a_level_baked_alone_is_that_level_of_the_whole_pyramid() {
    for (w, h) in SIZES {
        let p = prepared(bumpy(w, h, 7 + w as u64, 0.6));
        let top = p.level_count() - 1;
        for e in METHODS {
            let method = (e.make)(&MethodSettings::default());
            let whole = p.bake(method.clone(), &|_| {});
            assert_eq!(whole.level_count(), top + 1);
            let level0 = whole.level(0).into_owned();
            let m = channel_max(&level0);
            let what = format!("{} on {w}x{h}", e.id());
            let check = |k: usize, got: &Planes| {
                let want = &whole.levels[k - 1];
                if method.linear() {
                    assert_rounding_close(&what, k, got, want, &m);
                } else {
                    assert!(got == want, "{what}: level {k} differs");
                }
            };
            for k in [1, 2, 3, top - 1, top] {
                let b = p.bake_levels(method.clone(), k..=k, &|_| {});
                assert_eq!((b.first, b.levels.len(), b.level_count()), (k, 1, k + 1));
                check(k, &b.levels[0]);
            }
            let b = p.bake_levels(method.clone(), 2..=4, &|_| {});
            assert_eq!((b.first, b.levels.len()), (2, 3), "{what}");
            for k in 2..=4 {
                check(k, &b.levels[k - 2]);
            }
            // Starting at level 1 it is the whole pyramid, bit for bit.
            let b = p.bake_levels(method.clone(), 0..=3, &|_| {});
            assert!(b.levels[..] == whole.levels[..3], "{what}: levels 1..=3");
        }
    }
}

/// The direct build at every level, also where a bake would not use it (fewer than 64
/// rows), against the steps, on sizes with odd sides, one texel wide or high, and 1x1.
#[test]
fn level_direct_equals_the_steps_at_every_level() {
    for (w, h) in [(13, 7), (40, 24), (1, 9), (9, 1), (1, 1), (37, 101)] {
        let map = bumpy(w, h, (w * 31 + h) as u64, 0.8);
        let fp = Footprints::new(w, h);
        // Five channels of different scales, one of them signed.
        let fetch = |x: usize, y: usize, out: &mut [f32]| {
            let n = map.at(x, y);
            out.copy_from_slice(&[n.x, n.y * 100.0, n.z, n.x * n.y, 1.0]);
        };
        let steps = pyramid::build_implicit((w, h), 5, usize::MAX, fetch, &|_| {});
        let level0 = Planes::from_fn(w, h, 5, fetch);
        let m = channel_max(&level0);
        assert_eq!(steps.len(), fp.levels() - 1);
        for k in 1..fp.levels() {
            let last = std::sync::Mutex::new(0.0f32);
            let direct = pyramid::level_direct(&fp, k, 5, fetch, &|f| *last.lock().unwrap() = f);
            assert_eq!(*last.lock().unwrap(), 1.0);
            assert_rounding_close(&format!("{w}x{h}"), k, &direct, &steps[k - 1], &m);
        }
    }
}

#[test]
fn a_partial_bake_holds_only_its_levels() {
    let p = prepared(bumpy(301, 259, 3, 0.5));
    for e in METHODS {
        let method = (e.make)(&MethodSettings::default());
        let b = p.bake_levels(method.clone(), 5..=5, &|_| {});
        let (w, h) = p.level_size(5);
        assert_eq!(b.bytes(), w * h * method.channels() * 4, "{}", e.id());
        assert!(b.holds(0) && b.holds(5));
        assert!(!b.holds(1) && !b.holds(4) && !b.holds(6));
        // Level 0 only: nothing stored.
        let b = p.bake_levels(method.clone(), 0..=0, &|_| {});
        assert_eq!((b.bytes(), b.level_count()), (0, 1));
        // Past the top: clamped, nothing stored, and no level claimed beyond the map.
        let b = p.bake_levels(method, 20..=30, &|_| {});
        assert_eq!(b.bytes(), 0);
        assert!(b.level_count() <= p.level_count());
    }
}

#[test]
#[should_panic(expected = "level 3 is not in this bake")]
fn reading_a_level_not_held_says_so() {
    let p = prepared(bumpy(64, 64, 1, 0.5));
    let b = p.bake_levels(
        (METHODS[0].make)(&MethodSettings::default()),
        4..=5,
        &|_| {},
    );
    let mut out = vec![0.0; b.channels()];
    b.params(3, 0, 0, &mut out);
}

/// The ground truth at level k is R_k of the shaded level-0 texels: against a sum in f64
/// over the composite footprints, with a colour map, to the rounding of its k steps.
#[test]
fn the_ground_truth_is_r_k_of_the_shaded_texels() {
    let (w, h) = (301, 259);
    let map = bumpy(w, h, 11, 0.7);
    let mut rng = Rng::new(5);
    let color = ColorMap {
        width: w,
        height: h,
        texels: (0..w * h)
            .map(|_| Vec3::new(rng.next_f32(), rng.next_f32(), 0.5))
            .collect(),
    };
    let p = Prepared::new(Surface {
        normals: map,
        albedo: Some(color),
        roughness: None,
    });
    let s = Shading {
        alpha: 24.0,
        kd: 0.4,
        ..Shading::default()
    };
    let (l, hv) = (s.l(), s.h());
    let shade =
        |x: usize, y: usize| render::shade_normal(p.map.at(x, y), p.albedo_at(0, x, y), l, hv, &s);
    let level0 = Planes::from_fn(w, h, 3, |x, y, o| {
        o.copy_from_slice(&shade(x, y).to_array())
    });
    let m = channel_max(&level0);
    for k in [0, 1, 2, 5, p.level_count() - 1] {
        let gt = render::ground_truth_texel_aligned(&p, &s, k);
        let (lw, lh) = p.level_size(k);
        let want = Planes::from_fn(lw, lh, 3, |i, j, o| {
            let mut acc = glam::DVec3::ZERO;
            for (x, y, wt) in p.footprints.texels(k, i, j) {
                acc += shade(x, y).as_dvec3() * wt as f64;
            }
            o.copy_from_slice(&acc.as_vec3().to_array());
        });
        assert_rounding_close("ground truth", k, &gt, &want, &m);
    }
}

/// A perspective view reads only the levels `perspective_levels` names: rendered from a
/// bake of the whole pyramid cut down to those levels (so every value read is the same)
/// it is the same image, bit for bit, and a bake of those levels alone serves it too.
#[test]
fn the_perspective_view_reads_only_the_levels_it_names() {
    let p = prepared(bumpy(512, 384, 9, 0.6));
    let s = Shading::default();
    let far = Perspective {
        width: 48,
        height: 32,
        ..Perspective::default()
    };
    let near = Perspective {
        distance: 0.02,
        elevation_deg: 60.0,
        ..far
    };
    let levels_far = p.perspective_levels(&far);
    assert!(
        *levels_far.start() >= 2,
        "a distant view reads from level 2 up: {levels_far:?}"
    );
    assert_eq!(*levels_far.end(), p.level_count() - 1);
    assert_eq!(*p.perspective_levels(&near).start(), 0);
    for e in METHODS {
        let method = (e.make)(&MethodSettings::default());
        let whole = p.bake(method.clone(), &|_| {});
        for cam in [far, near] {
            let levels = p.perspective_levels(&cam);
            let first = (*levels.start()).max(1);
            let cut = ndfscope_core::methods::Baked {
                method: method.clone(),
                map: p.map.clone(),
                levels: whole.levels[first - 1..].to_vec(),
                first,
                roughness: whole.roughness.clone(),
                albedo: whole.albedo.clone(),
            };
            let want = render::method_perspective(&p, &whole, &s, &cam);
            assert!(
                render::method_perspective(&p, &cut, &s, &cam) == want,
                "{}: {levels:?}",
                e.id()
            );
            let alone = p.bake_levels(method.clone(), levels.clone(), &|_| {});
            assert_eq!(alone.first, first);
            let img = render::method_perspective(&p, &alone, &s, &cam);
            assert_eq!((img.width, img.height), (want.width, want.height));
        }
    }
}
