//! The shadows' truth against a brute-force computation of MATH.md written apart from
//! the library (f64, an arctangent per step, its own bilinear lookup and box averages),
//! on the shipped height map and on a procedural one; and the heights integrated from
//! the shipped normal maps, with the residual an independent computation gave.

use glam::Vec3;
use ndfscope_core::map::{self, LoadOptions};
use ndfscope_core::shadows::{Heights, lit_fraction_pyramid};
use std::path::PathBuf;

fn asset(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("assets/maps")
        .join(name)
}

/// V_x by brute force: the horizon at the light's azimuth by MATH.md's steps, in f64.
fn brute_visibility(w: usize, h: usize, hs: &[f32], l: Vec3, radius: usize) -> Vec<f64> {
    let l = l.as_dvec3().normalize();
    let (e, phi) = (l.z.asin(), l.y.atan2(l.x));
    let at = |x: i64, y: i64| {
        hs[(y.rem_euclid(h as i64) as usize) * w + x.rem_euclid(w as i64) as usize] as f64
    };
    let bilinear = |fx: f64, fy: f64| {
        let (x0, y0) = (fx.floor(), fy.floor());
        let (a, b) = (fx - x0, fy - y0);
        let (x0, y0) = (x0 as i64, y0 as i64);
        (1.0 - b) * ((1.0 - a) * at(x0, y0) + a * at(x0 + 1, y0))
            + b * ((1.0 - a) * at(x0, y0 + 1) + a * at(x0 + 1, y0 + 1))
    };
    (0..w * h)
        .map(|i| {
            let (c, r) = ((i % w) as f64, (i / w) as f64);
            let h0 = hs[i] as f64;
            let mut theta = 0.0f64;
            for j in 1..=2 * radius {
                let t = j as f64 / 2.0;
                let hp = bilinear(c + t * phi.cos(), r - t * phi.sin());
                theta = theta.max(((hp - h0) / t).atan());
            }
            if e > theta { 1.0 } else { 0.0 }
        })
        .collect()
}

/// The mean of each 2^k x 2^k block (R_k on a power-of-two map).
fn box_level(w: usize, v: &[f64], k: usize) -> Vec<f64> {
    let h = v.len() / w;
    let b = 1 << k;
    let (wk, hk) = (w / b, h / b);
    (0..wk * hk)
        .map(|i| {
            let (bx, by) = (i % wk, i / wk);
            let mut s = 0.0;
            for y in by * b..(by + 1) * b {
                for x in bx * b..(bx + 1) * b {
                    s += v[y * w + x];
                }
            }
            s / (b * b) as f64
        })
        .collect()
}

/// V_k of the library and of the brute force agree to a mean absolute difference of
/// 0.005 at levels 0 to 4 (a texel whose horizon is within f32 rounding of the light's
/// elevation may fall either side; none should on most texels), on the shipped brick
/// height map (strength 8) and on a procedural field, at two lights.
#[test]
fn the_lit_fraction_equals_a_brute_force_computation() {
    let (w, h, raw) = map::load_height_values(&asset("adsk_bricks_10_height_256.exr")).unwrap();
    let bricks = Heights::from_height_map(w, h, &raw, 8.0, false);
    // Round hills on a 48x32 field (not a power of two, and apart from the library's
    // own test fields): pseudo-random centres and radii, heights wrapping.
    let (pw, ph) = (48usize, 32usize);
    let hills: Vec<(f32, f32, f32)> = (0..12u32)
        .map(|i| {
            let hash = |k: u32| {
                (i.wrapping_mul(2654435761)
                    .wrapping_add(k.wrapping_mul(40503))
                    % 1000) as f32
                    / 1000.0
            };
            (
                hash(1) * pw as f32,
                hash(2) * ph as f32,
                2.0 + 4.0 * hash(3),
            )
        })
        .collect();
    let bumps: Vec<f32> = (0..pw * ph)
        .map(|i| {
            let (x, r) = ((i % pw) as f32, (i / pw) as f32);
            hills
                .iter()
                .map(|&(cx, cy, rad)| {
                    let dx = (x - cx + 1.5 * pw as f32) % pw as f32 - 0.5 * pw as f32;
                    let dy = (r - cy + 1.5 * ph as f32) % ph as f32 - 0.5 * ph as f32;
                    (1.0 - (dx * dx + dy * dy) / (rad * rad)).max(0.0).sqrt()
                })
                .fold(0.0f32, f32::max)
        })
        .collect();
    let procedural = Heights::from_height_map(pw, ph, &bumps, 6.0, false);
    for (name, hm) in [("bricks", &bricks), ("procedural", &procedural)] {
        for l in [Vec3::new(0.8, 0.2, 0.5), Vec3::new(-0.3, 0.9, 0.2)] {
            let lib = lit_fraction_pyramid(hm, l, 32);
            let brute = brute_visibility(hm.width, hm.height, &hm.h, l, 32);
            for k in 0..=4 {
                let want = box_level(hm.width, &brute, k);
                let got = &lib[k].data;
                assert_eq!(got.len(), want.len());
                let mad = got
                    .iter()
                    .zip(&want)
                    .map(|(a, b)| (*a as f64 - b).abs())
                    .sum::<f64>()
                    / want.len() as f64;
                assert!(
                    mad <= 0.005,
                    "{name} light {l} level {k}: mean |diff| {mad}"
                );
            }
            // Not a trivial light: some texels in shadow, most lit.
            let lit = brute.iter().sum::<f64>() / brute.len() as f64;
            assert!(lit > 0.3 && lit < 1.0, "{name} light {l}: lit {lit}");
        }
    }
}

/// The heights of a height map come back from its normals (up to a constant), and the
/// residuals of the shipped brick normal maps are the independent computation's, 0.24
/// and 0.48 (to 0.03: the slopes' clamp at n.z = 0.1 and f32 normals).
#[test]
fn heights_of_the_shipped_maps_and_their_residual() {
    let path = asset("adsk_bricks_10_height_256.exr");
    let opts = LoadOptions {
        height_strength: Some(8.0),
        ..Default::default()
    };
    let surface = map::open(path.to_str().unwrap(), &opts).unwrap();
    let own = Heights::of_map(path.to_str().unwrap(), &opts, &surface.normals).unwrap();
    assert_eq!(own.strength, Some(8.0));
    let integrated = Heights::integrate(&surface.normals);
    let shift = own.h[0] - integrated.h[0];
    let worst = own
        .h
        .iter()
        .zip(&integrated.h)
        .map(|(a, b)| (a - b - shift).abs())
        .fold(0.0f32, f32::max);
    // The height map's Nyquist part is invisible to central differences: the bricks'
    // mortar edges hold a little of it.
    assert!(worst < 0.5, "worst {worst} texels of an 8-texel range");
    let normal = asset("adsk_bricks_10_normal_256.exr");
    let surface = map::open(normal.to_str().unwrap(), &LoadOptions::default()).unwrap();
    let hs = Heights::of_map(
        normal.to_str().unwrap(),
        &LoadOptions::default(),
        &surface.normals,
    )
    .unwrap();
    // Integrated, its residual is 0.24 (0.24 independently).
    let integrated = Heights::integrate(&surface.normals);
    assert_eq!(integrated.strength, None);
    assert!(
        (integrated.residual - 0.24).abs() < 0.03,
        "residual {}",
        integrated.residual
    );
    // But it has a height map beside it, which the shadows use: its strength fitted to
    // the normals' slopes is 3.1 texels, and it leaves more of them unexplained (0.45)
    // than the least-squares integral: the normal map carries detail the height map
    // does not.
    assert_eq!(hs.companion, Some(asset("adsk_bricks_10_height_256.exr")));
    let s = hs.strength.unwrap();
    assert!((s - 3.09).abs() < 0.05, "strength {s}");
    assert!(
        (hs.residual - 0.448).abs() < 0.03,
        "residual {}",
        hs.residual
    );
    // The MaterialX scanned bricks (a DirectX JPEG): 0.48 independently.
    let jpeg = asset("materialx_brick_normal_2k.jpg");
    let dx = LoadOptions {
        directx: true,
        ..Default::default()
    };
    let surface = map::open(jpeg.to_str().unwrap(), &dx).unwrap();
    let hs = Heights::of_map(jpeg.to_str().unwrap(), &dx, &surface.normals).unwrap();
    assert!(
        (hs.residual - 0.48).abs() < 0.03,
        "residual {}",
        hs.residual
    );
}

#[path = "support/run.rs"]
mod run;

/// report.json's shadows block names every visibility method with finite errors and
/// storage, and OUT has each one's EXR and PNG; its methods.
fn every_method_reported<'a>(
    sh: &'a serde_json::Value,
    d: &std::path::Path,
) -> &'a serde_json::Map<String, serde_json::Value> {
    let methods = sh["methods"].as_object().unwrap();
    for m in ndfscope_core::shadows::vis::VIS_METHODS {
        let e = &methods[m.id];
        for f in ["rel_rmse", "shaded_rel_rmse"] {
            assert!(e[f].as_f64().unwrap().is_finite(), "{} {f}", m.id);
        }
        assert!(e["floats"].as_u64().unwrap() > 0);
        for ext in ["exr", "png"] {
            assert!(d.join(format!("visibility_{}.{ext}", m.id)).is_file());
        }
    }
    methods
}

/// `compare --shadows` on the shipped brick height map: report.json's shadows block
/// (the heights' source, the lit fraction, the independence floor, every visibility
/// method's storage and errors), visibility_truth.exr equal to the library's V_k, a
/// file per method; horizon-table, the near-exact one, closer to the truth than the
/// mean horizon; the shadow map's own figures; and the refusals.
#[test]
fn compare_reports_the_shadows() {
    let d = run::tmp("shadows", "compare");
    let map = asset("adsk_bricks_10_height_256.exr");
    let args = [
        "compare",
        "--map",
        map.to_str().unwrap(),
        "--height",
        "8",
        "--shadows",
        "--light",
        "0.8,0.2,0.5",
        "--level",
        "3",
        "--methods",
        "linear",
        "--out",
        run::s(&d),
    ];
    let out = run::ok(&args);
    assert!(out.contains("independence floor"), "{out}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("report.json")).unwrap()).unwrap();
    let sh = &report["shadows"];
    assert_eq!(sh["height"]["source"], "height map");
    assert_eq!(sh["height"]["strength"], 8.0);
    assert_eq!(sh["horizon"]["azimuths"], 16);
    let lit = sh["lit_fraction"].as_f64().unwrap();
    assert!(lit > 0.5 && lit < 1.0, "{lit}");
    let floor = sh["independence_floor"].as_f64().unwrap();
    assert!(floor > 0.0 && floor.is_finite(), "{floor}");
    let methods = every_method_reported(sh, &d);
    let table = methods["horizon-table"]["rel_rmse"].as_f64().unwrap();
    let mean = methods["horizon-linear"]["rel_rmse"].as_f64().unwrap();
    assert!(table < mean && table < 0.1, "table {table}, linear {mean}");
    // The shadow map's own level-0 error is reported and small (2.5% of the texels off
    // V_x here, on shadow edges); shadow-pcf, which filters the test's result, is near
    // the truth (0.045) and far closer than shadow-linear, which filters its input
    // (0.25); the filtered methods report their bumpy-receiver part, shadow-pcf none.
    let smap = &sh["shadow_map"];
    let off = smap["level0_mismatch"].as_f64().unwrap();
    assert!(off > 0.0 && off < 0.05, "{off}");
    let pcf = methods["shadow-pcf"]["rel_rmse"].as_f64().unwrap();
    let slin = methods["shadow-linear"]["rel_rmse"].as_f64().unwrap();
    assert!(pcf < 0.1 && pcf < slin, "pcf {pcf}, shadow-linear {slin}");
    assert!(methods["shadow-pcf"].get("bumpy_receiver").is_none());
    for id in ["shadow-linear", "vsm", "esm", "msm"] {
        let b = methods[id]["bumpy_receiver"].as_f64().unwrap();
        assert!(b > 0.0 && b.is_finite(), "{id}: {b}");
    }
    // The truth file is the library's V_3.
    let layers = ndfscope_core::export::read_exr_layers(&d.join("visibility_truth.exr")).unwrap();
    let (w, h, raw) = map::load_height_values(&map).unwrap();
    let hm = Heights::from_height_map(w, h, &raw, 8.0, false);
    let want = &lit_fraction_pyramid(&hm, Vec3::new(0.8, 0.2, 0.5), 32)[3];
    assert_eq!(layers[0].1.data, want.data);
    // --vis-methods needs --shadows; an unknown id and a bad K are refused.
    let mut bad = args.to_vec();
    bad.extend(["--vis-methods", "horizon-nope"]);
    run::fails(&bad, "horizon-nope");
    let mut bad = args.to_vec();
    bad.extend(["--horizon-azimuths", "0"]);
    run::fails(&bad, "--horizon-azimuths");
}

/// `info` reports the heights: integrated with their residual for a normal map, the
/// height map's own with its strength, and not integrated (said so, residual null)
/// beyond 4096² texels, where the solve would hold gigabytes.
#[test]
fn info_reports_the_heights() {
    let json = |args: &[&str]| -> serde_json::Value {
        let mut a = vec!["info", "--json"];
        a.extend(args);
        serde_json::from_str(&run::ok(&a)).unwrap()
    };
    let v = json(&["--map", "builtin:bumps@64x64"]);
    assert_eq!(v["heights"]["source"], "integrated from the normals");
    let r = v["heights"]["residual"].as_f64().unwrap();
    assert!((0.0..1.0).contains(&r), "{r}");
    let map = asset("adsk_bricks_10_height_256.exr");
    let v = json(&["--map", map.to_str().unwrap(), "--height", "8"]);
    assert_eq!(v["heights"]["source"], "height map");
    assert_eq!(v["heights"]["strength"], 8.0);
    let v = json(&["--map", "builtin:bumps@4200x4100"]);
    assert!(v["heights"]["residual"].is_null());
    assert!(
        v["heights"]["note"]
            .as_str()
            .unwrap()
            .contains("not integrated")
    );
    let text = run::ok(&["info", "--map", "builtin:bumps@64x64"]);
    assert!(
        text.contains("heights      integrated from the normals: residual"),
        "{text}"
    );
}

/// `render --shadows` (the perspective view) on the shipped brick height map: the
/// shadows block (the lit fraction, the independence floor and every visibility method's
/// debiased errors, the references' noise), the truth and a file per method; the
/// references and panes are shadowed (the supersampled image is darker than without
/// shadows, by about the lit fraction or more); shadow-pcf and horizon-table nearer the
/// truth than shadow-linear; and a bad --pane-visibility refused.
#[test]
fn render_reports_the_shadows_in_the_perspective_view() {
    let map = asset("adsk_bricks_10_height_256.exr");
    let base = [
        "render",
        "--map",
        map.to_str().unwrap(),
        "--height",
        "8",
        "--light",
        "0.95,0.237,0.2",
        "--kd",
        "0.5",
        "--size",
        "96x64",
        "--elevation",
        "30",
        "--spp",
        "32",
        "--footprint-spp",
        "16",
        "--methods",
        "linear",
    ];
    let plain_dir = run::tmp("shadows", "render-plain");
    let mut plain = base.to_vec();
    plain.extend(["--out", run::s(&plain_dir)]);
    run::ok(&plain);
    let d = run::tmp("shadows", "render");
    let mut args = base.to_vec();
    args.extend(["--shadows", "--out", run::s(&d)]);
    let out = run::ok(&args);
    assert!(out.contains("independence floor"), "{out}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("report.json")).unwrap()).unwrap();
    let sh = &report["shadows"];
    assert_eq!(sh["panes_visibility"], "horizon-table");
    let lit = sh["lit_fraction"].as_f64().unwrap();
    assert!(lit > 0.5 && lit < 0.98, "{lit}");
    let floor = sh["independence_floor"].as_f64().unwrap();
    assert!(floor > 0.0 && floor.is_finite(), "{floor}");
    assert!(
        sh["references"]["lit_fraction_rel_std_error"]
            .as_f64()
            .unwrap()
            < 0.2
    );
    let methods = every_method_reported(sh, &d);
    assert!(d.join("visibility_truth.png").is_file());
    let e = |id: &str| methods[id]["rel_rmse"].as_f64().unwrap();
    assert!(
        e("shadow-pcf") < e("shadow-linear"),
        "{} {}",
        e("shadow-pcf"),
        e("shadow-linear")
    );
    assert!(e("horizon-table") < e("horizon-linear"));
    // The shadowed reference is darker than the plain one.
    let mean = |dir: &std::path::Path| -> f64 {
        let l = ndfscope_core::export::read_exr_layers(&dir.join("supersampled.exr")).unwrap();
        let v = &l[0].1.data;
        v.iter().map(|&x| x as f64).sum::<f64>() / v.len() as f64
    };
    let (a, b) = (mean(&d), mean(&plain_dir));
    assert!(a < 0.98 * b && a > 0.0, "shadowed {a}, plain {b}");
    let mut bad = args.clone();
    bad.extend(["--pane-visibility", "nope"]);
    run::fails(&bad, "nope");
}
