//! The horizon-map methods against their MATH.md definitions and the truth.

use super::*;
use crate::shadows::horizon::lit_fraction_pyramid;

/// The shadows' shared test field.
fn field() -> Heights {
    crate::shadows::test_field()
}

/// The light at azimuth index `i` and elevation `e`.
fn light_at(s: &HorizonSettings, i: usize, e: f32) -> Vec3 {
    let phi = azimuth(s, i);
    Vec3::new(phi.cos() * e.cos(), phi.sin() * e.cos(), e.sin())
}

/// The horizon-map method of a horizon-map entry of the list.
fn hm(m: &VisMethod) -> &HorizonMethod {
    m.horizon().expect("a horizon-map method")
}

fn pyramid_of(m: &VisMethod, s: &HorizonSettings, h: &Heights, horizon: &Planes) -> Vec<Planes> {
    crate::pyramid::pyramid(encode_level0(hm(m), s, horizon, &h.normals()))
}

fn mean_abs(a: &[f32], b: &[f32]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs() as f64)
        .sum::<f64>()
        / a.len() as f64
}

/// Level 0, a light at one of the K azimuths: horizon-linear and horizon-table give
/// the truth V_x (to 0.01 on average: a horizon within rounding of the light may fall
/// either side, and horizon-table's elevation is its own threshold).
#[test]
fn at_level_zero_on_an_azimuth_the_horizon_methods_give_the_truth() {
    let h = field();
    let s = HorizonSettings::default();
    let horizon = horizon_map(&h, &s);
    for (i, j) in [(0, 1), (3, 0), (9, 2)] {
        let u = (j as f32 + 0.5) / s.thresholds as f32;
        let l = light_at(&s, i, u.asin());
        let truth = crate::shadows::visibility(&h, l, s.radius);
        // A light that shadows part of the field, so that a method that says "lit" (or
        // "dark") everywhere fails.
        let lit = truth.data.iter().sum::<f32>() / truth.data.len() as f32;
        assert!(
            lit > 0.1 && lit < 0.9,
            "azimuth {i} threshold {j}: lit {lit}"
        );
        for m in [&horizon_linear::METHOD, &horizon_table::METHOD] {
            let v = evaluate(
                hm(m),
                &s,
                &encode_level0(hm(m), &s, &horizon, &h.normals()),
                l,
            );
            let d = mean_abs(&v.data, &truth.data);
            assert!(d <= 0.01, "{} azimuth {i} threshold {j}: {d}", m.id);
        }
    }
}

/// horizon-linear at level k is [e_l > mean angle] with the mean taken over each
/// 2^k block directly (f64), and horizon-table at a tabulated light is the true lit
/// fraction V_k: both to 0.01 on average.
#[test]
fn above_level_zero_the_methods_follow_their_definitions() {
    let h = field();
    let s = HorizonSettings::default();
    let horizon = horizon_map(&h, &s);
    let lin = pyramid_of(&horizon_linear::METHOD, &s, &h, &horizon);
    let table = pyramid_of(&horizon_table::METHOD, &s, &h, &horizon);
    let (i, j) = (3, 1);
    let u = (j as f32 + 0.5) / s.thresholds as f32;
    let l = light_at(&s, i, u.asin());
    let truth = lit_fraction_pyramid(&h, l, s.radius);
    let lit = truth[0].data.iter().sum::<f32>() / truth[0].data.len() as f32;
    assert!(lit > 0.1 && lit < 0.9, "lit {lit}");
    for k in 1..=4 {
        let b = 1usize << k;
        let (wk, hk) = (h.width / b, h.height / b);
        // The direct definition of horizon-linear.
        let want: Vec<f32> = (0..wk * hk)
            .map(|t| {
                let (bx, by) = (t % wk, t / wk);
                let mut sum = 0.0f64;
                for y in by * b..(by + 1) * b {
                    for x in bx * b..(bx + 1) * b {
                        sum += horizon.texel(x, y)[i] as f64;
                    }
                }
                let mean = sum / (b * b) as f64;
                if (u.asin() as f64) > mean { 1.0 } else { 0.0 }
            })
            .collect();
        let got = evaluate(hm(&horizon_linear::METHOD), &s, &lin[k], l);
        let d = mean_abs(&got.data, &want);
        assert!(d <= 0.01, "horizon-linear level {k}: {d}");
        let got = evaluate(hm(&horizon_table::METHOD), &s, &table[k], l);
        let d = mean_abs(&got.data, &truth[k].data);
        assert!(d <= 0.01, "horizon-table level {k}: {d}");
    }
}

/// horizon-vsm's one-tailed Chebyshev bound is never below the true lit fraction at the
/// K azimuths, at any level (to 1e-3 for the f32 sums), and it is a bound with room:
/// above level 0 it over-lights somewhere.
#[test]
fn horizon_vsm_bounds_the_lit_fraction_from_above() {
    let h = field();
    let s = HorizonSettings::default();
    let horizon = horizon_map(&h, &s);
    let vsm = pyramid_of(&horizon_vsm::METHOD, &s, &h, &horizon);
    let mut over = 0.0f32;
    for (i, e) in [(1, 0.25f32), (5, 0.4), (12, 0.15)] {
        let l = light_at(&s, i, e);
        let truth = lit_fraction_pyramid(&h, l, s.radius);
        for k in 0..=4 {
            let got = evaluate(hm(&horizon_vsm::METHOD), &s, &vsm[k], l);
            for (g, t) in got.data.iter().zip(&truth[k].data) {
                assert!(g + 1e-3 >= *t, "azimuth {i} level {k}: {g} < {t}");
                if k > 0 {
                    over = over.max(g - t);
                }
            }
        }
    }
    assert!(over > 0.05, "{over}");
}

/// horizon-msm on two-valued footprints (a 2x2 block whose texels have one of two
/// horizons towards the light's azimuth) gives the true lit fraction to within its
/// bias (2e-3 here), and like horizon-vsm it never falls below the truth on the field,
/// while over-lighting less than horizon-vsm on average.
#[test]
fn horizon_msm_is_exact_on_two_valued_footprints_and_tighter_than_vsm() {
    let s = HorizonSettings::default();
    let m = &horizon_msm::METHOD;
    let e = 0.3f32;
    let u_l = e.sin();
    for (ua, ub, n_low) in [(0.1f32, 0.6f32, 1usize), (0.05, 0.7, 3), (0.2, 0.9, 2)] {
        // Four texels, n_low of them at the low horizon (lit), the rest at the high one.
        let mut level0 = Planes::new(2, 2, m.floats(&s));
        for t in 0..4 {
            let u = if t < n_low { ua } else { ub };
            let theta = vec![u.asin(); s.azimuths];
            let input = TexelInput {
                theta: &theta,
                normal: Vec3::Z,
            };
            (hm(m).encode)(&s, &input, level0.texel_mut(t % 2, t / 2));
        }
        let level1 = crate::pyramid::reduce(&level0);
        let l = light_at(&s, 4, e);
        let got = evaluate(hm(m), &s, &level1, l).data[0];
        let want = n_low as f32 / 4.0;
        assert!(ua < u_l && u_l < ub);
        assert!(
            (got - want).abs() < 2e-3,
            "{ua} {ub} {n_low}: {got} vs {want}"
        );
    }
    let h = field();
    let horizon = horizon_map(&h, &s);
    let msm = pyramid_of(m, &s, &h, &horizon);
    let vsm = pyramid_of(&horizon_vsm::METHOD, &s, &h, &horizon);
    let l = light_at(&s, 5, 0.4);
    let truth = lit_fraction_pyramid(&h, l, s.radius);
    for k in 1..=4 {
        let a = evaluate(hm(m), &s, &msm[k], l);
        let b = evaluate(hm(&horizon_vsm::METHOD), &s, &vsm[k], l);
        for (g, t) in a.data.iter().zip(&truth[k].data) {
            assert!(g + 2e-3 >= *t, "level {k}: {g} < {t}");
        }
        let (em, ev) = (
            mean_abs(&a.data, &truth[k].data),
            mean_abs(&b.data, &truth[k].data),
        );
        assert!(em < ev, "level {k}: msm {em} vs vsm {ev}");
    }
}

/// smith at level 0 is [n . l > 0]: 1 on a texel lit by the light, whatever stands
/// around it, 0 on one facing away; above level 0 it stays in [0, 1], and a flat
/// footprint is lit; erfc is Numerical Recipes' to 1.2e-7.
#[test]
fn smith_at_level_zero_is_the_facing_test() {
    let s = HorizonSettings::default();
    let m = &smith::METHOD;
    let h = field();
    let normals = h.normals();
    let horizon = horizon_map(&h, &s);
    let level0 = encode_level0(hm(m), &s, &horizon, &normals);
    for (i, e) in [(2usize, 0.3f32), (7, 0.1), (13, 0.6)] {
        let l = light_at(&s, i, e);
        let v = evaluate(hm(m), &s, &level0, l);
        let mut lit = 0;
        for (got, n) in v.data.iter().zip(&normals) {
            let want = if n.dot(l) > 0.0 { 1.0 } else { 0.0 };
            // The light's azimuth comes back from its vector to f32 rounding: a texel
            // with n . l within 1e-5 of 0 may fall either side.
            if n.dot(l).abs() > 1e-5 {
                assert_eq!(*got, want, "azimuth {i} elevation {e}: n {n}");
            }
            lit += (*got == 1.0) as usize;
        }
        assert!(lit > 0 && lit < normals.len(), "azimuth {i}: {lit} lit");
        let pyr = crate::pyramid::pyramid(level0.clone());
        for level in &pyr[1..] {
            for x in &evaluate(hm(m), &s, level, l).data {
                assert!((0.0..=1.0).contains(x), "{x}");
            }
        }
    }
    let flat = [0.0f32; 5];
    assert_eq!((hm(m).eval)(&s, &flat, 0.2, 3.0), 1.0);
    for (x, want) in [
        (0.0, 1.0),
        (1.0, 0.157_299_207),
        (2.0, 0.004_677_735),
        (-1.0, 1.842_700_793),
    ] {
        let got = smith::erfc(x);
        assert!(
            (got - want).abs() <= 1.2e-7 * want + 1e-12,
            "erfc({x}) = {got}"
        );
    }
}

/// Every method's storage is what it declares, and the list finds each by id.
#[test]
fn the_list_declares_storage_and_ids() {
    let s = HorizonSettings::default();
    let floats: Vec<(&str, usize)> = VIS_METHODS.iter().map(|m| (m.id, m.floats(&s))).collect();
    assert_eq!(
        floats,
        [
            ("horizon-linear", 16),
            ("horizon-table", 128),
            ("horizon-vsm", 32),
            ("horizon-msm", 64),
            ("smith", 5),
            ("shadow-pcf", 3),
            ("shadow-linear", 3),
            ("vsm", 4),
            ("esm", 3),
            ("msm", 6),
        ]
    );
    for m in VIS_METHODS {
        assert!(std::ptr::eq(vis_by_id(m.id).unwrap(), *m));
        assert!(!m.teaching.is_empty() && !m.name.is_empty());
    }
}

/// The stored levels evaluated under a light are the V^ pyramid the panes are shadowed
/// with, bit for bit (a renderer evaluating V^ itself from them draws the CPU's
/// shadows), and their size is `stored_bytes`.
#[test]
fn the_stored_levels_evaluate_to_the_visibility_pyramid() {
    let h = field();
    let s = HorizonSettings::default();
    let horizon = horizon_map(&h, &s);
    let normals = h.normals();
    let light = light_at(&s, 3, 0.3) + Vec3::new(0.05, -0.02, 0.0);
    for m in VIS_METHODS.iter().filter(|m| m.horizon().is_some()) {
        let want = crate::render::shadowed::visibility_pyramid(
            m,
            &s,
            &Default::default(),
            &h,
            &normals,
            Some(&horizon),
            light.normalize(),
        )
        .unwrap();
        let mut bytes = 0u64;
        let mut count = 0;
        stored_levels(hm(m), &s, &horizon, &normals, |k, level| {
            bytes += (level.data.len() * 4) as u64;
            count += 1;
            let got = evaluate(hm(m), &s, level, light.normalize());
            assert_eq!(got.data, want[k].data, "{} level {k}", m.id);
        });
        assert_eq!(count, want.len(), "{}", m.id);
        assert_eq!(
            bytes,
            stored_bytes(hm(m), &s, (h.width, h.height)),
            "{}",
            m.id
        );
    }
}
