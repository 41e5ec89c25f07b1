//! The masking methods of the parallax family: from above every parallax method is
//! none (MATH.md: no parallax and no masking from above), smith-slope at level 0 is the
//! method itself (Sigma_n = 0: rho_v = 1, Bbar_v = Bbar), lean under smith-slope is
//! lean+mask, a lobe of integral 1 (quadrature), and horizon-mask's weights are the
//! horizon test and the projected area, its image none's on the base plane.

use glam::{DVec3, Vec3};

use super::*;
use crate::map::{NormalMap, Surface};
use crate::measure::parallax::{Relief, texel_aligned};
use crate::measure::parallax_fixtures::{bakes, shading, surface_of, view};
use crate::measure::parallax_methods::{ParallaxReads, method_at};
use crate::parallax::methods::{NONE, PARALLAX_METHODS, SMITH_SLOPE};
use crate::parallax::offset::ParallaxSettings;

/// The reads at level `k` of `p` with `relief` towards `s`'s view.
fn reads(p: &Prepared, relief: &Relief, s: &Shading, k: usize) -> ParallaxReads {
    let t = texel_aligned(p, s, &relief.field, k, 2);
    ParallaxReads::new(
        p,
        relief,
        s,
        k,
        &t.split.offsets,
        &ParallaxSettings::default(),
    )
}

/// max |a - b| over the peak of `b`.
fn max_rel(a: &Planes, b: &Planes) -> f32 {
    let peak = b.data.iter().fold(0.0f32, |m, v| m.max(v.abs()));
    let d = a
        .data
        .iter()
        .zip(&b.data)
        .fold(0.0f32, |m, (x, y)| m.max((x - y).abs()));
    d / peak
}

const IDS: &[&str] = &["linear", "toksvig", "gaussian", "lean", "vmf", "sh"];

/// From above, no parallax and no masking. At elevation 89.9 degrees every parallax
/// method's rel_rmse against the truth GT* is none's within 1e-3 (the bound, which
/// tests/parallax.rs holds at 89 degrees on the shipped bricks; on these steep 64x64
/// bumps, heights over 6 texels, 89 degrees still shifts by H cot 89 deg = 0.1 texels and
/// moves linear's figure by 6e-3: a real parallax, hence 89.9 here); straight down
/// (v.z = 1) every method is none within 1e-5 of the peak at every pixel (uv' = y,
/// rho_v = 1 and W_x = 1 exactly; the reduction of the weights rounds).
#[test]
fn from_above_every_parallax_method_is_none() {
    let heights = crate::shadows::test_field();
    let p = surface_of(&heights);
    let relief = Relief::new(heights, 1.0);
    let k = 2;
    for e in [89.9, 90.0] {
        let v = if e == 90.0 { Vec3::Z } else { view(e, 30.0) };
        let s = shading(v);
        let t = texel_aligned(&p, &s, &relief.field, k, 2);
        let r = ParallaxReads::new(
            &p,
            &relief,
            &s,
            k,
            &t.split.offsets,
            &ParallaxSettings::default(),
        );
        for b in bakes(&p, &s, k, IDS) {
            let none = r.image(&NONE, &p, &b, &s);
            let base = t.method(&none).rel_rmse;
            for m in PARALLAX_METHODS {
                let img = r.image(m, &p, &b, &s);
                let id = b.method.info().id;
                if e == 90.0 {
                    let d = max_rel(&img, &none);
                    assert!(d <= 1e-5, "{id} + {} straight down: {d}", m.id);
                } else {
                    let d = (t.method(&img).rel_rmse - base).abs();
                    assert!(d <= 1e-3, "{id} + {} at 89.9 deg: {d}", m.id);
                }
            }
        }
    }
}

/// At level 0 the footprint is one normal: Sigma_n = 0, rho_v = 1 and Bbar_v = Bbar, so
/// smith-slope is the method itself (within f32 rounding, 1e-6 of the peak), at a
/// grazing view where masking is strongest; no guard is met on the bumps.
#[test]
fn smith_slope_at_level_zero_is_the_method() {
    let heights = crate::shadows::test_field();
    let p = surface_of(&heights);
    let relief = Relief::new(heights, 1.0);
    let s = shading(view(15.0, 30.0));
    let r = reads(&p, &relief, &s, 0);
    // rho_v = 1 up to the rounding of M - Bbar Bbar^T (f32 moments).
    let worst = r
        .smith
        .iter()
        .filter(|f| !f.faces_away)
        .map(|f| (f.rho - 1.0).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-4, "{worst}");
    eprintln!("level 0: |rho_v - 1| <= {worst:e}");
    for b in bakes(&p, &s, 0, IDS) {
        let none = method_at(&p, &b, &s, 0, &r.points_of(&NONE).uv);
        let d = max_rel(&r.image(&SMITH_SLOPE, &p, &b, &s), &none);
        eprintln!("{}: {d:e}", b.method.info().id);
        assert!(d <= 1e-6, "{}: {d}", b.method.info().id);
    }
}

/// lean under smith-slope is lean+mask, f_A(h) rho_v(h) with lean's own Sigma: a lobe
/// of integral 1 over the hemisphere (the mean of rho_v over lean's t ~ N(0, Sigma) is
/// 1), on level-2 footprints of the bumps whose slopes spread, at a grazing view; and
/// rho_v moves the lobe (it is not 1). Midpoint quadrature in (theta, phi) on 1024 x 1024
/// cells; the tolerance 2e-3 is the quadrature's (lean alone integrates to 1 within
/// 1e-3 on the same grid, asserted).
#[test]
fn lean_under_smith_slope_is_a_lobe_of_integral_one() {
    let heights = crate::shadows::test_field();
    let p = surface_of(&heights);
    let s = shading(view(20.0, 30.0));
    let k = 2;
    let b = &bakes(&p, &s, k, &["lean"])[0];
    let eval = b.method.evaluator(s.alpha);
    let moments = SlopeMoments::new(&p, k);
    let extra = base_variance(&s);
    let mut checked = 0;
    for (x, y) in [(3usize, 5usize), (8, 2), (12, 12)] {
        let m = moments.at_taps(&[(k, x, y, 1.0)]);
        let spread = m[2] - m[0] * m[0] + m[3] - m[1] * m[1];
        if spread < 0.01 {
            continue;
        }
        let mut par = vec![0.0f32; b.channels()];
        b.params(k, x, y, &mut par);
        let t = eval.prepare(&par);
        let n = 1024;
        let (mut plain, mut masked, mut moved) = (0.0f64, 0.0f64, 0.0f64);
        for i in 0..n {
            let th = (i as f64 + 0.5) / n as f64 * std::f64::consts::FRAC_PI_2;
            for j in 0..n {
                let ph = (j as f64 + 0.5) / n as f64 * std::f64::consts::TAU;
                let h = DVec3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos());
                let da = th.sin()
                    * (std::f64::consts::FRAC_PI_2 / n as f64)
                    * (std::f64::consts::TAU / n as f64);
                let f = t.specular(h.as_vec3()) as f64;
                let rho = smith_factors(m, extra, s.l(), s.v(), h.as_vec3()).rho;
                plain += f * da;
                masked += f * rho * da;
                moved += f * (rho - 1.0).abs() * da;
            }
        }
        assert!((plain - 1.0).abs() < 1e-3, "lean at ({x}, {y}): {plain}");
        assert!(
            (masked - 1.0).abs() < 2e-3,
            "lean+mask at ({x}, {y}): {masked}"
        );
        assert!(moved > 0.05, "rho_v moves the lobe at ({x}, {y}): {moved}");
        checked += 1;
    }
    assert!(checked >= 2, "footprints whose slopes spread");
}

/// horizon-mask's weights are the horizon test towards the viewer times the projected
/// area v.n / n.z; on the base plane (relief 0) nothing is hidden and, on flat normals,
/// every weight is v.z: the image is none's (within 1e-5 of the peak); with relief at
/// 15 degrees some texels are hidden and the image moves.
#[test]
fn horizon_mask_weights_are_the_horizon_and_the_projected_area() {
    let heights = crate::shadows::test_field();
    let p = surface_of(&heights);
    let s = shading(view(15.0, 30.0));
    let v = s.v();
    let k = 2;
    let relief = Relief::new(heights.clone(), 1.0);
    let hm = HorizonMask::new(&p, &s, &relief.heights, k);
    let seen = visibility(&relief.heights, v, DEFAULT_RADIUS);
    for (i, w) in hm.weights.iter().enumerate() {
        let n = p.map.normals[i];
        let want = seen.data[i] * v.dot(n).max(0.0) / n.z.max(MIN_NZ);
        assert_eq!(*w, want);
    }
    assert!(
        hm.seen_fraction < 0.99 && hm.seen_fraction > 0.5,
        "{}",
        hm.seen_fraction
    );
    let flat = Relief::new(heights.clone(), 0.0);
    let flat_field = Heights {
        h: vec![0.0; heights.h.len()],
        ..heights.clone()
    };
    let plane = HorizonMask::new(&p, &s, &flat_field, k);
    assert_eq!(plane.seen_fraction, 1.0);
    let r = reads(&p, &flat, &s, k);
    assert_eq!(r.horizon.seen_fraction, 1.0);
    let with = reads(&p, &relief, &s, k);
    let horizon = crate::parallax::methods::parallax_by_id("horizon-mask").unwrap();
    for b in bakes(&p, &s, k, &["linear", "lean", "vmf"]) {
        let none = r.image(&NONE, &p, &b, &s);
        let moved = with.image(horizon, &p, &b, &s);
        assert!(max_rel(&moved, &none) > 1e-2, "{}", b.method.info().id);
    }
    // Flat normals: W_x = V_x(v) v.z, so on the base plane horizon-mask is none.
    let flat_p = Prepared::new(Surface {
        normals: NormalMap::from_normals(
            heights.width,
            heights.height,
            vec![Vec3::Z; heights.h.len()],
            "flat",
            "test",
        ),
        albedo: None,
        roughness: None,
    });
    let r = reads(&flat_p, &flat, &s, k);
    for b in bakes(&flat_p, &s, k, IDS) {
        let none = r.image(&NONE, &flat_p, &b, &s);
        let d = max_rel(&r.image(horizon, &flat_p, &b, &s), &none);
        assert!(d <= 1e-5, "{}: {d}", b.method.info().id);
    }
}
