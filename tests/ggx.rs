//! The GGX base lobe and roughness maps (MATH.md, "GGX base lobe and roughness maps")
//! through the ground truth and every method, against computations written here from
//! MATH.md's formulas alone (f64, no library code but the map and the images).

use glam::Vec3;
use ndfscope_core::map::{NormalMap, RoughnessMap, Surface};
use ndfscope_core::measure::metrics;
use ndfscope_core::methods::{Base, METHODS, MethodSettings};
use ndfscope_core::planes::Planes;
use ndfscope_core::render::{self, Prepared};
use ndfscope_core::{lobes::Lobe, lobes::Shading};

#[path = "support/bumpy.rs"]
mod support;
use support::bumpy;

/// MATH.md: alpha = max(r^2, 0.002), D(t) = alpha^2 / (pi ((alpha^2 - 1) t^2 + 1)^2),
/// the lobe D(t) t for t > 0.
fn ggx_lobe(t: f64, r: f64) -> f64 {
    if t <= 0.0 {
        return 0.0;
    }
    let a2 = (r * r).max(0.002).powi(2);
    let q = (a2 - 1.0) * t * t + 1.0;
    a2 / (std::f64::consts::PI * q * q) * t
}

/// kd * max(0, n.l) / pi + ks * lobe(n.h), one texel (albedo 1).
fn shade(n: Vec3, r: f32, s: &Shading) -> f64 {
    let n = n.as_dvec3();
    let l = s.light.as_dvec3().normalize();
    let v = s.view.as_dvec3().normalize();
    let h = (l + v).normalize();
    s.kd as f64 * n.dot(l).max(0.0) / std::f64::consts::PI
        + s.ks as f64 * ggx_lobe(n.dot(h), r as f64)
}

/// Level k of a power-of-two map by plain 2^k x 2^k box averages (MATH.md's R_k when
/// the size halves exactly), of the per-texel shading with each texel's own roughness.
fn independent(
    map: &NormalMap,
    r: &dyn Fn(usize, usize) -> f32,
    s: &Shading,
    k: usize,
) -> Vec<f64> {
    let b = 1usize << k;
    let (w, h) = (map.width / b, map.height / b);
    let mut out = Vec::with_capacity(w * h);
    for y in 0..h {
        for x in 0..w {
            let mut acc = 0.0;
            for yy in y * b..(y + 1) * b {
                for xx in x * b..(x + 1) * b {
                    acc += shade(map.at(xx, yy), r(xx, yy), s);
                }
            }
            out.push(acc / (b * b) as f64);
        }
    }
    out
}

/// The largest difference of an image's channels from `want` (grey: all three equal),
/// relative to the peak of `want`.
fn worst_of_peak(img: &Planes, want: &[f64]) -> f64 {
    let peak = want.iter().fold(0.0f64, |m, &v| m.max(v));
    assert!(peak > 0.0);
    let worst = img
        .data
        .chunks_exact(3)
        .zip(want)
        .flat_map(|(t, &w)| t.iter().map(move |&c| (c as f64 - w).abs()))
        .fold(0.0f64, f64::max);
    worst / peak
}

fn ggx_shading(roughness: f32) -> Shading {
    Shading {
        lobe: Lobe::Ggx,
        roughness,
        kd: 0.3,
        light: Vec3::new(-0.3, 0.2, 0.93),
        view: Vec3::new(0.25, -0.2, 0.95),
        ..Shading::default()
    }
}

fn surface(map: NormalMap, roughness: Option<RoughnessMap>) -> Prepared {
    Prepared::new(Surface {
        normals: map,
        albedo: None,
        roughness,
    })
}

/// With `--lobe ggx --roughness 0.3` the ground truth (levels 0 and 2) and linear MIP
/// (level 0) equal the computation above to 1e-4 of the peak. f32 evaluation of a lobe
/// whose peak is 1/(pi alpha^2) = 39: about 1e-6 of the peak is rounding, so 1e-4
/// leaves room for rounding only; a wrong alpha (r instead of r^2, a missing clamp or
/// cosine factor) is off by tens of percent.
#[test]
fn ground_truth_and_linear_equal_the_formulas_at_roughness_0_3() {
    let map = bumpy(32, 32, 21, 0.5);
    let s = ggx_shading(0.3);
    let p = surface(map.clone(), None);
    for k in [0, 2] {
        let want = independent(&map, &|_, _| 0.3, &s, k);
        let gt = render::ground_truth_texel_aligned(&p, &s, k);
        let e = worst_of_peak(&gt, &want);
        println!("ground truth level {k}: {e:.2e} of the peak");
        assert!(e < 1e-4, "ground truth level {k}: {e:.3e} of the peak");
    }
    let want = independent(&map, &|_, _| 0.3, &s, 0);
    let linear = METHODS.iter().find(|e| e.id() == "linear").unwrap();
    let b = p.bake(
        linear.build_for(&MethodSettings::default(), Base::of(&s)),
        &|_| {},
    );
    let img = render::method_texel_aligned(&p, &b, &s, 0);
    let e = worst_of_peak(&img, &want);
    println!("linear level 0: {e:.2e} of the peak");
    assert!(e < 1e-4, "linear level 0: {e:.3e} of the peak");
}

/// A roughness map of two values (columns alternating 0.2 and 0.7) through the ground
/// truth: every texel keeps its own alpha, and level 1 averages the four shaded texels
/// (not the lobe of an averaged roughness, which is checked to differ by far more than
/// the tolerance: with alphas 0.04 and 0.49 the two disagree by about half the peak).
#[test]
fn a_two_value_roughness_map_through_the_ground_truth() {
    let map = bumpy(32, 32, 22, 0.3);
    let rough = |x: usize, _y: usize| if x % 2 == 0 { 0.2 } else { 0.7 };
    let texels = (0..32 * 32).map(|i| rough(i % 32, i / 32)).collect();
    let rm = RoughnessMap {
        width: 32,
        height: 32,
        texels,
    };
    let s = ggx_shading(0.5);
    let p = surface(map.clone(), Some(rm));
    for k in [0, 1, 3] {
        let want = independent(&map, &rough, &s, k);
        let gt = render::ground_truth_texel_aligned(&p, &s, k);
        let e = worst_of_peak(&gt, &want);
        assert!(e < 1e-4, "level {k}: {e:.3e} of the peak");
    }
    // The lobe of the mean roughness (0.45) is another image altogether.
    let mean = independent(&map, &|_, _| 0.45, &s, 1);
    let gt = render::ground_truth_texel_aligned(&p, &s, 1);
    assert!(worst_of_peak(&gt, &mean) > 0.05);
    // The methods read the map too: linear at level 0 is the ground truth again, up to
    // the renormalisation of n (1e-7 in n.h), which the lobe's slope at its peak,
    // 4 / alpha^2 = 2500 at alpha 0.04, amplifies to 2.5e-4 of the peak: 5e-4 allowed.
    let linear = METHODS.iter().find(|e| e.id() == "linear").unwrap();
    let b = p.bake(
        linear.build_for(&MethodSettings::default(), Base::of(&s)),
        &|_| {},
    );
    let img = render::method_texel_aligned(&p, &b, &s, 0);
    let e = worst_of_peak(&img, &independent(&map, &rough, &s, 0));
    println!("linear on the two-value map: {e:.2e} of the peak");
    assert!(e < 5e-4, "linear on the map: {e:.3e} of the peak");
}

/// Level-0 error of every method under GGX against the ground truth, RMSE / max(GT),
/// at roughness 0.3 and on the two-value map. Methods whose `expect` says exact are
/// held to 1e-4 (f32 rounding of a lobe of peak 39; toksvig adds 2 (1 - |n|)/|n|, about
/// 1e-7, to alpha^2). The others are held to a bound above what their files' headers
/// report as measured here, so a change of their GGX stand-in shows.
#[test]
fn every_method_at_level_zero_under_ggx() {
    let map = bumpy(32, 32, 23, 0.5);
    // Measured (this map, both roughness cases): gaussian 4.1e-2 / 3.0e-2, lean
    // 1.8e-3 / 1.6e-3, sh (L = 7) 1.1e-1 / 7.1e-2, vmf 1.9e-5 / 1.6e-5.
    let bound = |id: &str| match id {
        "gaussian" => 0.06,
        "lean" => 3e-3,
        "sh" => 0.16,
        "vmf" => 4e-5,
        _ => 1e-4,
    };
    let two = RoughnessMap {
        width: 32,
        height: 32,
        texels: (0..32 * 32)
            .map(|i| if i % 2 == 0 { 0.25 } else { 0.6 })
            .collect(),
    };
    for (name, rm) in [("roughness 0.3", None), ("two-value map", Some(two))] {
        let p = surface(map.clone(), rm);
        let s = ggx_shading(0.3);
        let gt = render::ground_truth_texel_aligned(&p, &s, 0);
        for e in METHODS {
            let b = p.bake(
                e.build_for(&MethodSettings::default(), Base::of(&s)),
                &|_| {},
            );
            let m = metrics::compare(&gt, &render::method_texel_aligned(&p, &b, &s, 0));
            println!("{name}: {} level 0 peak_rmse {:.3e}", e.id(), m.peak_rmse);
            // A method that carries colour has its base's specular term.
            let tol = if e.info.expect.exact_at_level0 {
                1e-4
            } else {
                bound(e.info.color.map_or(e.id(), |c| c.base.id))
            };
            assert!(m.peak_rmse < tol, "{name}: {}: {m:?}", e.id());
        }
    }
}

/// SH stays exact in the linear sense under a varying roughness: level 0 stores
/// q_lm = lambda_l(alpha_x) Y_lm(n_x) (checked against the quadrature of
/// `ggx::lambdas` and `sh::eval`, to 3e-5: the table's interpolation, 2e-5, and f32),
/// and level 2 is the 4x4 average of those (1e-5: f32 sums of 16 texels), so the
/// level-k lobe is the footprint's average of every texel's own truncated lobe.
#[test]
fn sh_filters_every_texels_own_lobe() {
    let map = bumpy(16, 16, 24, 0.4);
    let rough = |y: usize| if y % 2 == 0 { 0.35f32 } else { 0.8 };
    let rm = RoughnessMap {
        width: 16,
        height: 16,
        texels: (0..256).map(|i| rough(i / 16)).collect(),
    };
    let p = surface(map.clone(), Some(rm));
    let s = ggx_shading(0.5);
    let sh = METHODS.iter().find(|e| e.id() == "sh").unwrap();
    let b = p.bake(
        sh.build_for(&MethodSettings::default(), Base::of(&s)),
        &|_| {},
    );
    let order = 7;
    let nc = (order + 1) * (order + 1);
    let mut par = vec![0.0; b.channels()];
    let mut y = vec![0.0f32; nc];
    for (i, j) in [(0, 0), (2, 1)] {
        let mut avg = vec![0.0f64; nc];
        for yy in 4 * j..4 * j + 4 {
            for xx in 4 * i..4 * i + 4 {
                b.params(0, xx, yy, &mut par);
                let lam = ndfscope_core::lobes::ggx::lambdas(
                    ndfscope_core::lobes::ggx::alpha_from_roughness(rough(yy)),
                    order,
                );
                ndfscope_core::lobes::sh::eval(order, map.at(xx, yy), &mut y);
                for l in 0..=order {
                    for c in l * l..(l + 1) * (l + 1) {
                        let want = lam[l] * y[c] as f64;
                        assert!(
                            (par[c] as f64 - want).abs() < 3e-5,
                            "{}: {} vs {want}",
                            c,
                            par[c]
                        );
                        avg[c] += par[c] as f64 / 16.0;
                    }
                }
            }
        }
        b.params(2, i, j, &mut par);
        for c in 0..nc {
            assert!(
                (par[c] as f64 - avg[c]).abs() < 1e-5,
                "{c}: {} vs {}",
                par[c],
                avg[c]
            );
        }
    }
}

/// The base lobe travels with the method: building for GGX changes the bake key and the
/// layout (more channels, or as many for fit, whose fourth is alpha' either way), building back for Blinn-Phong restores both, and a roughness map changes a
/// GGX bake but not a Blinn-Phong one.
#[test]
fn the_base_lobe_is_part_of_the_bake() {
    let map = bumpy(16, 16, 25, 0.4);
    let rm = RoughnessMap::constant(16, 16, 0.8);
    let (plain, rough) = (surface(map.clone(), None), surface(map, Some(rm)));
    let ggx = Base::Ggx { roughness: 0.3 };
    for e in METHODS {
        let s = MethodSettings::default();
        let (bp, g) = (e.build(&s), e.build_for(&s, ggx));
        assert_eq!(g.base(), ggx, "{}", e.id());
        assert_ne!(bp.bake_key(), g.bake_key(), "{}", e.id());
        assert!(g.channels() >= bp.channels(), "{}", e.id());
        let back = g.clone().with_base(Base::BlinnPhong);
        assert_eq!(back.bake_key(), bp.bake_key(), "{}", e.id());
        assert_eq!(back.channels(), bp.channels(), "{}", e.id());
        let (a, b) = (
            plain.bake_to(bp.clone(), 2, &|_| {}),
            rough.bake_to(bp, 2, &|_| {}),
        );
        assert!(
            a.levels == b.levels,
            "{}: Blinn-Phong reads no roughness",
            e.id()
        );
        let (a, b) = (
            plain.bake_to(g.clone(), 2, &|_| {}),
            rough.bake_to(g, 2, &|_| {}),
        );
        assert!(
            a.levels != b.levels,
            "{}: GGX reads the roughness map",
            e.id()
        );
    }
}

/// The command line: `--lobe ggx --roughness R` and `--roughness-map` reach the ground
/// truth and report.json records them ("lobe", and "roughness" the constant or the
/// map's path); a map of another size is refused naming the file.
#[test]
fn the_command_line_records_the_lobe_and_the_roughness() {
    let dir = std::env::temp_dir().join(format!("ndfscope-ggx-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let run = |extra: &[&str], out: &str| {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_ndfscope"))
            .args([
                "compare",
                "--map",
                "builtin:tiles@16x16",
                "--methods",
                "linear",
                "--lobe",
                "ggx",
            ])
            .args(extra)
            .arg("--out")
            .arg(dir.join(out))
            .output()
            .unwrap();
        (
            o.status.success(),
            String::from_utf8_lossy(&o.stderr).to_string(),
        )
    };
    let report = |out: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(dir.join(out).join("report.json")).unwrap())
            .unwrap()
    };
    let (ok, err) = run(&["--roughness", "0.3"], "constant");
    assert!(ok, "{err}");
    let r = report("constant");
    assert_eq!(r["shading"]["lobe"], "ggx");
    assert_eq!(r["shading"]["roughness"].as_f64().unwrap() as f32, 0.3);
    let rough = dir.join("rough.png");
    image::GrayImage::from_fn(16, 16, |x, _| image::Luma([if x < 8 { 50 } else { 200 }]))
        .save(&rough)
        .unwrap();
    let (ok, err) = run(&["--roughness-map", rough.to_str().unwrap()], "map");
    assert!(ok, "{err}");
    let r = report("map");
    assert_eq!(r["shading"]["roughness"], rough.display().to_string());
    // Linear MIP at level 0 is the ground truth with the map as with the constant.
    assert!(
        r["methods"]["linear"]["peak_rmse"].as_f64().unwrap() < 1e-4,
        "{r}"
    );
    let small = dir.join("small.png");
    image::GrayImage::from_pixel(8, 8, image::Luma([100]))
        .save(&small)
        .unwrap();
    let (ok, err) = run(&["--roughness-map", small.to_str().unwrap()], "small");
    assert!(
        !ok && err.contains("small.png") && err.contains("8x8"),
        "{err}"
    );
    let (ok, err) = run(&["--roughness", "1.5"], "bad");
    assert!(!ok && err.contains("roughness"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// `compare` reports each method's lobe error (lobe_l2) under GGX: on every texel of a
/// small level, linear's above fit's and both positive (the level is bumpy), none for sh
/// (not a GGX mixture); under Blinn-Phong none at all, and the report says why.
#[test]
fn compare_reports_the_lobe_error() {
    let dir = std::env::temp_dir().join(format!("ndfscope-lobe-l2-{}", std::process::id()));
    let run = |extra: &[&str], out: &str| -> serde_json::Value {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_ndfscope"))
            .args([
                "compare",
                "--map",
                "builtin:bumps@32x32",
                "--level",
                "2",
                "--methods",
                "linear,fit,sh",
            ])
            .args(extra)
            .arg("--out")
            .arg(dir.join(out))
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_str(&std::fs::read_to_string(dir.join(out).join("report.json")).unwrap())
            .unwrap()
    };
    let r = run(&["--lobe", "ggx", "--roughness", "0.3"], "ggx");
    let l2 = |id: &str| r["methods"][id]["lobe_l2"]["rel_l2"].as_f64();
    let (lin, fit) = (l2("linear").unwrap(), l2("fit").unwrap());
    assert!(fit > 0.0 && lin > fit, "{r}");
    assert_eq!(r["methods"]["fit"]["lobe_l2"]["texels"], 64);
    assert_eq!(r["methods"]["fit"]["lobe_l2"]["of"], 64);
    assert!(r["methods"]["sh"]["lobe_l2"].is_null(), "{r}");
    assert!(r["lobe_l2_missing"].is_null(), "{r}");
    let r = run(&[], "blinn-phong");
    assert!(r["methods"]["linear"]["lobe_l2"].is_null(), "{r}");
    assert!(
        r["lobe_l2_missing"].as_str().unwrap().contains("GGX"),
        "{r}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// The single-lobe methods at the mean normal (the engines' rules, and linear and
/// toksvig, which are of the same kind) that fit is the floor of.
const SINGLE_LOBE: [&str; 7] = [
    "linear", "toksvig", "filament", "neubelt", "hdrp", "godot", "unreal",
];

/// Fit against every single-lobe method on `map` under GGX of `roughness` at each of
/// `levels`, in the figure fit minimises: the lobe error (`lobe_error`, what `compare`
/// reports as lobe_l2: the L2 distance over every half vector of a method's specular lobe
/// to the exact footprint lobe). In every texel fit's |f - g|^2 is at most each method's,
/// with a slack of 1e-6 of the texel's |f|^2 (the methods' mean normals and roughness come
/// from f32 sums in other orders than fit's), and so its rel_l2 is at most each one's;
/// fit with a free axis (`--fit-axis 1`) is at most fit on the mean normal, texel by texel.
/// Returns, per level, the texel-aligned image errors of fit on the mean normal and with
/// a free axis, and the smallest of the rules'.
fn fit_floors_the_rules(map: &NormalMap, roughness: f32, levels: &[usize]) -> Vec<(f64, f64, f64)> {
    use ndfscope_core::measure::lobe_error::{LobeTruth, MAX_TEXELS};
    use ndfscope_core::methods::by_id;
    let p = surface(map.clone(), None);
    let s = ggx_shading(roughness);
    let base = Base::Ggx { roughness };
    let mut out = Vec::new();
    for &k in levels {
        // Each method holds level k alone (fit bakes each level from level 0).
        let bake_with = |id: &str, settings: &MethodSettings| {
            p.bake_levels(by_id(id).unwrap().build_for(settings, base), k..=k, &|_| {})
        };
        let bake = |id: &str| bake_with(id, &MethodSettings::default());
        let axis = |v| MethodSettings::with(&ndfscope_core::methods::fit::FIT_AXIS, v);
        let fit = bake_with("fit", &axis(0));
        let free = bake_with("fit", &axis(1));
        let others: Vec<_> = SINGLE_LOBE.iter().map(|id| (*id, bake(id))).collect();
        let truth = LobeTruth::new(&p, &s, k, MAX_TEXELS).unwrap();
        let (w, h) = p.level_size(k);
        assert_eq!(truth.texels.len(), w * h, "every texel of level {k}");
        let norms = truth.norms();
        let e_fit = truth.texel_errors(&fit, &s).unwrap();
        let l2_fit = truth.error(&fit, &s, w * h).unwrap().rel_l2;
        // The free axis is at most the mean normal's in every texel (same slack).
        let e_free = truth.texel_errors(&free, &s).unwrap();
        for (t, ((a, b), n)) in e_free.iter().zip(&e_fit).zip(truth.norms()).enumerate() {
            assert!(
                *a <= b + 1e-6 * n,
                "free axis, texel {t} level {k}: {a} vs {b}"
            );
        }
        let l2_free = truth.error(&free, &s, w * h).unwrap().rel_l2;
        let gt = render::ground_truth_texel_aligned(&p, &s, k);
        let img = |b| metrics::compare(&gt, &render::method_texel_aligned(&p, b, &s, k)).rel_rmse;
        let img_fit = img(&fit);
        let mut line = format!(
            "r {roughness} level {k}: lobe_l2 / image: fit {l2_fit:.4} / {img_fit:.4}, free axis {l2_free:.4} / {:.4}",
            img(&free)
        );
        let mut best_rule = f64::INFINITY;
        for (id, b) in &others {
            let e = truth.texel_errors(b, &s).unwrap();
            let l2 = truth.error(b, &s, w * h).unwrap().rel_l2;
            let im = img(b);
            if !["linear", "toksvig"].contains(id) {
                best_rule = best_rule.min(im);
            }
            line += &format!(", {id} {l2:.4} / {im:.4}");
            for (t, ((ef, er), n)) in e_fit.iter().zip(&e).zip(norms).enumerate() {
                let slack = 1e-6 * n;
                assert!(
                    ef <= &(er + slack),
                    "{id} texel {t} level {k} r {roughness}: {ef} vs {er}"
                );
            }
            assert!(l2_fit <= l2 + 1e-6, "{line}");
        }
        eprintln!("{line}");
        out.push((img_fit, img(&free), best_rule));
    }
    out
}

/// Fit is the floor of the rules on a bumpy map at three roughness values, levels 2..=4,
/// in the lobe error (texel by texel, above). The texel-aligned image error at this light
/// and view is not what fit minimises, and no single-lobe map is the floor of it at one
/// light; still, fit with its free axis (`--fit-axis 1`) is below the best rule's in every
/// case tested here and on the real map below (measured, not guaranteed: the figures are
/// printed), and fit on the mean normal within 0.01 of it on this map.
#[test]
fn fit_is_the_floor_of_the_rules() {
    let map = bumpy(32, 32, 7, 0.5);
    for roughness in [0.1f32, 0.3, 0.6] {
        for (img_fit, img_free, best) in fit_floors_the_rules(&map, roughness, &[2, 3, 4]) {
            assert!(img_fit <= best + 0.01, "mean normal {img_fit} vs {best}");
            assert!(img_free <= best, "free axis {img_free} vs {best}");
        }
    }
}

/// The same on the shipped adsk bricks map (256x256) in the README's cases: roughness
/// 0.2, 0.4 and 0.7 at levels 2 and 4 (the image error of fit on the mean normal is
/// above the best rule's in three of them, and not asserted).
#[test]
fn fit_is_the_floor_of_the_rules_on_a_real_map() {
    use ndfscope_core::map::{LoadOptions, load_normal_map};
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/maps/adsk_bricks_10_normal_256.exr");
    let map = load_normal_map(&path, &LoadOptions::default()).unwrap();
    for roughness in [0.2f32, 0.4, 0.7] {
        for (_, img_free, best) in fit_floors_the_rules(&map, roughness, &[2, 4]) {
            assert!(img_free <= best, "free axis {img_free} vs {best}");
        }
    }
}
