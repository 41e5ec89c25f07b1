//! `ndfscope render --shape`: the map on a sphere, a cylinder and a torus (MATH.md,
//! "Curved surfaces and geometric specular antialiasing"), end to end: report.json's
//! shape, figures, geometric AA and plain blocks; bad values refused in one line before
//! any work; the plane through the shape's path gives today's figures.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ndfscope-curved-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ndfscope"))
        .args(args)
        .output()
        .unwrap()
}

fn report(out: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap()
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// The plain sphere with every rule: the report has the shape, the split, every rule's
/// figures for every GGX method, the floor and the plain block; the floor's error is at
/// most every rule's on fit (its c is fitted against the same reference), and the
/// images of every combination are written.
#[test]
fn a_sphere_with_every_rule_reports_every_combination() {
    let out = tmp("sphere");
    let o = run(&[
        "render",
        "--map",
        "builtin:flat@64x64",
        "--shape",
        "sphere",
        "--size",
        "96x64",
        "--distance",
        "4",
        "--lobe",
        "ggx",
        "--roughness",
        "0.2",
        "--methods",
        "linear,fit,hdrp",
        "--geometric-aa",
        "all",
        "--spp",
        "32",
        "--footprint-spp",
        "16",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r = report(&out);
    assert_eq!(r["shape"]["id"], "sphere");
    assert_eq!(num(&r["shape"]["tiles_v"]), 2.0, "n_u / 2 on the sphere");
    let f = &r["figures"];
    assert!(num(&f["pixels"]) > 500.0, "{}", f["pixels"]);
    assert!(num(&f["edge_pixels"]["miss"]) > 0.0);
    assert!(num(&f["geometric"]) > 0.0);
    let rules = r["geometric_aa_rules"].as_array().unwrap();
    assert_eq!(rules.len(), 7);
    for m in ["linear", "fit", "hdrp"] {
        let g = f["methods"][m]["geometric_aa"].as_object().unwrap();
        assert_eq!(g.len(), 8, "{m}: none and seven rules");
        for (id, v) in g {
            assert!(num(&v["rel_rmse"]).is_finite(), "{m} {id}");
            assert!(num(&v["rel_rmse_ndf"]).is_finite(), "{m} {id}");
            if id != "none" {
                assert!(out.join(format!("geometric_aa/{m}+{id}.png")).exists());
            }
        }
    }
    let floor = num(&f["floor"]["rel_rmse"]);
    for (id, v) in f["methods"]["fit"]["geometric_aa"].as_object().unwrap() {
        assert!(
            floor <= num(&v["rel_rmse"]) + 1e-9,
            "{id}: {v} below the floor {floor}"
        );
    }
    // The map is flat: the plain block is the same view's, its figures the same.
    assert_eq!(r["plain"]["geometric"], f["geometric"]);
}

/// Bad shapes, rules and combinations are refused in one line, before any work (no
/// output folder is made).
#[test]
fn bad_values_are_refused_before_any_work() {
    for (args, want) in [
        (vec!["--shape", "cone"], "unknown shape 'cone'"),
        (
            vec!["--shape", "sphere", "--geometric-aa", "gsaa-nope"],
            "unknown geometric AA rule",
        ),
        (vec!["--shape", "torus", "--tube", "2"], "tube < radius"),
        (
            vec!["--shape", "sphere", "--shadows"],
            "does not take --shadows",
        ),
        (
            vec!["--shape", "sphere", "--geometric-aa", "all"],
            "use --lobe ggx",
        ),
        (vec!["--geometric-aa", "all"], "--shape"),
    ] {
        let out =
            std::env::temp_dir().join(format!("ndfscope-curved-never-{}", std::process::id()));
        let mut all = vec!["render", "--map", "builtin:flat@16x16", "--size", "16x8"];
        all.extend(args.iter().copied());
        all.extend(["--out", out.to_str().unwrap()]);
        let o = run(&all);
        assert!(!o.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(want), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?} made its output folder");
    }
}

/// `--shape plane` goes through the shapes' code and gives today's figures: the same
/// reference and images, so the same debiased errors.
#[test]
fn the_plane_through_the_shapes_path_is_todays_render() {
    let common = [
        "render",
        "--map",
        "builtin:bumps@64x64",
        "--size",
        "48x32",
        "--elevation",
        "25",
        "--lobe",
        "ggx",
        "--roughness",
        "0.3",
        "--methods",
        "linear,vmf",
        "--spp",
        "16",
    ];
    let (a, b) = (tmp("today"), tmp("plane"));
    let mut x: Vec<&str> = common.to_vec();
    x.extend(["--out", a.to_str().unwrap()]);
    let mut y: Vec<&str> = common.to_vec();
    y.extend(["--shape", "plane", "--out", b.to_str().unwrap()]);
    for args in [&x, &y] {
        let o = run(args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let (ra, rb) = (report(&a), report(&b));
    for m in ["linear", "vmf"] {
        for k in ["rel_rmse", "rel_rmse_ndf", "rmse"] {
            let (p, q) = (num(&ra["methods"][m][k]), num(&rb["methods"][m][k]));
            assert!(
                (p - q).abs() <= 1e-9 * p.abs().max(1.0),
                "{m} {k}: {p} today, {q} here"
            );
        }
    }
}
