//! The shadow map and the shadow-map methods against the truth and their definitions.

use super::*;
use crate::shadows::horizon::visibility;
use crate::shadows::vis::{VIS_METHODS, vis_by_id};

/// The shadows' shared test field.
fn field() -> Heights {
    crate::shadows::test_field()
}

fn light(azimuth_deg: f32, elevation_deg: f32) -> Vec3 {
    let (p, e) = (azimuth_deg.to_radians(), elevation_deg.to_radians());
    Vec3::new(p.cos() * e.cos(), p.sin() * e.cos(), e.sin())
}

fn mean(v: &[f32]) -> f32 {
    v.iter().sum::<f32>() / v.len() as f32
}

/// Every shadow texel is written by the rasteriser, at a grazing light too, and a flat
/// surface is lit everywhere with z = 1.
#[test]
fn the_rasteriser_covers_the_map_and_a_flat_surface_is_lit() {
    let h = field();
    for l in [light(20.0, 10.0), light(200.0, 35.0), light(0.0, 89.0)] {
        let sm = ShadowMap::new(&h, l).unwrap();
        let s = sm.rasterise(&h);
        assert!(
            s.iter()
                .all(|t| t.is_finite() && (-1e-6..=1.0 + 1e-6).contains(t))
        );
    }
    let flat = Heights::from_height_map(16, 8, &[0.3; 128], 4.0, false);
    let sm = ShadowMap::new(&flat, light(60.0, 15.0)).unwrap();
    assert!(sm.z.iter().all(|&z| z == 1.0));
    let test = sm.test_plane(&flat, &flat.normals());
    assert!(test.data.iter().all(|&v| v == 1.0));
    assert!(ShadowMap::new(&flat, Vec3::new(1.0, 0.0, -0.1)).is_err());
}

/// A wall one texel wide and 8 high across a flat floor, lit from +x at 45 degrees:
/// the floor is dark for 8 texels behind it (towards -x... the light comes from +x, so
/// the shadow falls on -x), lit beyond, and the test agrees with V_x except within a
/// texel of the shadow's ends.
#[test]
fn a_wall_casts_the_shadow_of_its_height() {
    let (w, h) = (64usize, 4usize);
    let raw: Vec<f32> = (0..w * h)
        .map(|i| if i % w == 40 { 1.0 } else { 0.0 })
        .collect();
    let hs = Heights::from_height_map(w, h, &raw, 8.0, false);
    let l = light(0.0, 45.0);
    let sm = ShadowMap::new(&hs, l).unwrap();
    let test = sm.test_plane(&hs, &hs.normals());
    for c in 0..w {
        let v = test.texel(c, 1)[0];
        // The wall's top shades the floor from column 40 - 8 to 40.
        if (33..=38).contains(&c) {
            assert_eq!(v, 0.0, "column {c}");
        }
        if c <= 30 || c >= 42 {
            assert_eq!(v, 1.0, "column {c}");
        }
    }
    let truth = visibility(&hs, l, 32);
    let off = (0..w)
        .filter(|&c| (test.texel(c, 1)[0] - truth.texel(c, 1)[0]).abs() > 0.5)
        .count();
    assert!(off <= 3, "{off} columns off the truth");
}

/// The level-0 test (shadow-pcf at level 0) against V_x on the field, at three lights:
/// it disagrees on at most 5% of the texels (measured 0.9% to 3.9%: texels on a shadow's
/// edge, where the mesh the map rasterises (triangles) and the truth's bilinear heights
/// put the edge a fraction of a texel apart, or a tap reads the occluder).
#[test]
fn the_level0_test_is_close_to_the_truth() {
    let h = field();
    let normals = h.normals();
    for l in [light(30.0, 20.0), light(135.0, 12.0), light(260.0, 25.0)] {
        let sm = ShadowMap::new(&h, l).unwrap();
        let test = sm.test_plane(&h, &normals);
        let truth = visibility(&h, l, 32);
        let lit = mean(&truth.data);
        assert!(lit > 0.2 && lit < 0.95, "{l}: lit {lit}");
        let off = test
            .data
            .iter()
            .zip(&truth.data)
            .filter(|(a, b)| (*a - *b).abs() > 0.5)
            .count() as f32
            / truth.data.len() as f32;
        println!("{l}: lit {lit:.3}, level-0 mismatch {off:.4}");
        assert!(off <= 0.05, "{l}: {off}");
    }
}

/// Every shadow-map method at level 0 on the field is within 0.1 mean absolute of V_x
/// (measured 0.056 to 0.087: the level-0 test's 3% of texels off, the four taps'
/// partial answers on shadow edges, vsm's and msm's tails and esm's glow), and at level
/// 3 shadow-pcf is within 0.03 of the true V_3 (measured 0.024): filtering the test's
/// result is right; shadow-linear, which filters its input, is further off (0.42).
#[test]
fn the_shadow_map_methods_against_the_truth() {
    let h = field();
    let normals = h.normals();
    let ss = ShadowMapSettings::default();
    let l = light(30.0, 20.0);
    let sm = ShadowMap::new(&h, l).unwrap();
    let truth = crate::pyramid::pyramid(visibility(&h, l, 32));
    let mad = |a: &[f32], b: &[f32]| {
        a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum::<f32>() / a.len() as f32
    };
    let mut at3 = Vec::new();
    for m in VIS_METHODS
        .iter()
        .filter_map(|m| m.shadow_map().map(|s| (m.id, s)))
    {
        let v0 = evaluate_level(m.1, &ss, &sm, &h, &normals, 0);
        let d0 = mad(&v0.visibility.data, &truth[0].data);
        assert!(d0 <= 0.1, "{} level 0: {d0}", m.0);
        assert!(v0.visibility.data.iter().all(|v| (0.0..=1.0).contains(v)));
        let v3 = evaluate_level(m.1, &ss, &sm, &h, &normals, 3);
        assert_eq!(v3.own_depth.is_none(), m.1.lookup == Lookup::Footprint);
        let d3 = mad(&v3.visibility.data, &truth[3].data);
        println!("{}: level 0 {d0:.4}, level 3 {d3:.4}", m.0);
        at3.push((m.0, d3));
    }
    let get = |id: &str| at3.iter().find(|(i, _)| *i == id).unwrap().1;
    assert!(get("shadow-pcf") <= 0.03, "{}", get("shadow-pcf"));
    assert!(get("shadow-linear") > get("shadow-pcf"));
}

/// On a two-valued footprint (an occluder over part of a 2x2 block, the receiver's own
/// floor beyond) msm gives the lit fraction to within its moment bias (2e-3), vsm no
/// less than it, shadow-pcf exactly, esm to exp(-c 0.7) of it (the occluder well in
/// front); and every filtered method at level 0 is the hard test.
#[test]
fn moments_on_a_two_valued_footprint() {
    let ss = ShadowMapSettings::default();
    // A flat receiver at height 0 under a vertical light (no shift), H range 1, so its
    // depth is 1 and its bias 0.1.
    let flat = Heights::from_height_map(4, 4, &[0.0; 16], 1.0, false);
    let normals = flat.normals();
    for n_dark in 1..4usize {
        let mut z = vec![1.0f32; 16];
        // In the top-left 2x2 block, n_dark texels hold an occluder at depth 0.3.
        for t in 0..n_dark {
            z[(t / 2) * 4 + t % 2] = 0.3;
        }
        let sm = ShadowMap {
            width: 4,
            height: 4,
            z,
            light: Vec3::Z,
            h_min: 0.0,
            h_range: 1.0,
            shift: (0.0, 0.0),
        };
        let want = 1.0 - n_dark as f32 / 4.0;
        let at = |id: &str, k: usize| {
            let m = vis_by_id(id).unwrap().shadow_map().unwrap();
            evaluate_level(m, &ss, &sm, &flat, &normals, k)
                .visibility
                .texel(0, 0)[0]
        };
        let msm = at("msm", 1);
        assert!((msm - want).abs() < 2e-3, "{n_dark}: msm {msm} vs {want}");
        let vsm = at("vsm", 1);
        assert!(vsm >= want - 1e-4, "{n_dark}: vsm {vsm} below {want}");
        let pcf = at("shadow-pcf", 1);
        assert!((pcf - want).abs() < 1e-6, "{n_dark}: pcf {pcf}");
        let esm = at("esm", 1);
        assert!((esm - want).abs() < 1e-3, "{n_dark}: esm {esm}");
        for id in ["shadow-linear", "vsm", "esm", "msm"] {
            // vsm's variance floor leaves 1e-6 / 0.36 of light there.
            let v = at(id, 0);
            assert!(v < 1e-4, "{id} on the occluded texel at level 0: {v}");
        }
    }
}

/// A filtered method's own-depth answer is its answer at level 0 (where the footprint
/// is the texel), for every filtered method, and differs above (the bumpy receiver).
#[test]
fn at_level_zero_the_own_depth_answer_is_the_answer() {
    let h = field();
    let normals = h.normals();
    let ss = ShadowMapSettings::default();
    let sm = ShadowMap::new(&h, light(30.0, 20.0)).unwrap();
    for m in VIS_METHODS.iter().filter_map(|m| m.shadow_map()) {
        if m.lookup == Lookup::Footprint {
            continue;
        }
        let v = evaluate_level(m, &ss, &sm, &h, &normals, 0);
        assert_eq!(v.visibility.data, v.own_depth.unwrap().data);
        let v = evaluate_level(m, &ss, &sm, &h, &normals, 2);
        assert_ne!(v.visibility.data, v.own_depth.unwrap().data);
    }
}
