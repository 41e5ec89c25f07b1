//! `ndfscope compare --parallax` (MATH.md, "Parallax and masking towards the viewer"), end
//! to end: report.json's parallax block on the bumps at a grazing view (a positive floor,
//! every method against GT* within the triangle inequality's reach of its figure against
//! GT, with every parallax method's figures and coordinate error, pom's below none's, GT*
//! written); at relief 0, on a flat map and looking straight down the floor is 0 and
//! every method's figure against GT* is today's (and with every parallax
//! method); bad values and combinations refused
//! in one line before any output folder is made; the truth against an independent ray
//! cast written here; render --parallax's P* and its figures; the lit shares with
//! --shadows; the cases on the bricks (the floor, from above) and the bumps.

use ndfscope_core::export::read_exr_layers;
use serde_json::Value;
use std::path::{Path, PathBuf};

#[path = "support/run.rs"]
mod run;
use run::{fails, ok, s};

fn tmp(name: &str) -> PathBuf {
    run::tmp("parallax", name)
}

fn report(out: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap()
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// A view of elevation 15 degrees at azimuth 30: grazing, the relief moves and hides.
const GRAZING: &str = "0.8365,0.4830,0.2588";

/// `compare --parallax` on `map` at level 2 with `extra` flags: stdout and report.json.
fn compare(name: &str, map: &str, view: &str, extra: &[&str]) -> (String, Value, PathBuf) {
    let out = tmp(name);
    let mut args = vec![
        "compare",
        "--map",
        map,
        "--level",
        "2",
        "--view",
        view,
        "--kd",
        "0.3",
        "--parallax",
        "--out",
        s(&out),
    ];
    args.extend(extra);
    let stdout = ok(&args);
    let r = report(&out);
    (stdout, r, out)
}

/// `compare --parallax` on `map` at `view`, level 3, compare's other defaults, with
/// `extra` flags: stdout and report.json.
fn compare_level3(name: &str, map: &str, view: &str, extra: &[&str]) -> (String, Value) {
    let out = tmp(name);
    let mut args = vec![
        "compare",
        "--map",
        map,
        "--level",
        "3",
        "--view",
        view,
        "--parallax",
        "--out",
    ];
    args.push(s(&out));
    args.extend(extra);
    let stdout = ok(&args);
    (stdout, report(&out))
}

/// The RMSE of two images of the same size and channels, over every value.
fn rmse(a: &Path, b: &Path) -> f64 {
    let read = |p: &Path| read_exr_layers(p).unwrap().remove(0).1;
    let (a, b) = (read(a), read(b));
    assert_eq!(
        (a.width, a.height, a.channels),
        (b.width, b.height, b.channels)
    );
    let se: f64 = a
        .data
        .iter()
        .zip(&b.data)
        .map(|(x, y)| (*x as f64 - *y as f64).powi(2))
        .sum();
    (se / a.data.len() as f64).sqrt()
}

/// The bumps at 15 degrees: the block has the heights (integrated), S, the march's texel
/// changes (a few in a hundred at most), the split with a positive floor, some texels
/// hidden, the seen area averaging 1; every method of the run has its figures against
/// GT*, finite, positive and at least what the triangle inequality leaves (|m - GT*| >=
/// |GT - GT*| - |m - GT| in RMSE), and its figure against GT is compare's own; GT* is
/// written, and its distance to ground_truth.exr is the floor's RMSE (within the files'
/// rounding); stdout has the table.
#[test]
fn the_bumps_at_a_grazing_view_have_a_floor_and_every_method_against_the_truth() {
    let (stdout, r, out) = compare("bumps", "builtin:bumps@64x64", GRAZING, &[]);
    let p = &r["parallax"];
    assert!(p.is_object(), "no parallax block: {r}");
    assert_eq!(p["level"], 2);
    assert_eq!(p["straight_down"], false);
    assert_eq!(p["height"]["source"], "integrated from the normals");
    assert!(num(&p["height"]["residual"]) >= 0.0);
    assert_eq!(num(&p["height"]["relief"]), 1.0);
    let (lo, hi) = (num(&p["height"]["lo"]), num(&p["height"]["hi"]));
    assert!(lo < 0.0 && hi > 0.0, "{lo} {hi}");
    assert_eq!(p["rays_per_side"], 4);
    assert_eq!(p["rays"], 64 * 64 * 16);
    let changes = num(&p["march"]["texel_change_fraction"]);
    assert!((0.0..0.05).contains(&changes), "{changes}");
    let split = &p["split"];
    let floor = num(&split["floor"]);
    assert!(floor > 0.05, "floor {floor}");
    for k in ["where_only", "which_only", "shift_vs_truth", "vis_vs_truth"] {
        assert!(
            num(&split[k]).is_finite() && num(&split[k]) > 0.0,
            "{k}: {split}"
        );
    }
    assert!(num(&split["rms_offset"]) > 0.0);
    assert_eq!(split["texels"], 16 * 16);
    assert!(num(&p["seen_area"]["hidden"]) > 0.0);
    assert!((num(&p["seen_area"]["mean"]) - 1.0).abs() < 1e-6);
    assert_eq!(num(&p["seen_area"]["min"]), 0.0);
    let floor_rmse = num(&p["floor_rmse"]);
    let methods = r["methods"].as_object().unwrap();
    assert!(methods.len() >= 10, "{} methods", methods.len());
    for (id, today) in methods {
        let m = &p["methods"][id]["none"];
        let (star, star_rmse) = (num(&m["rel_rmse"]), num(&m["rmse"]));
        assert!(star.is_finite() && star > 0.0, "{id}: {m}");
        assert_eq!(num(&m["rel_rmse_vs_gt"]), num(&today["rel_rmse"]), "{id}");
        let reach = floor_rmse - num(&today["rmse"]);
        assert!(star_rmse >= reach - 1e-9, "{id}: {star_rmse} < {reach}");
        assert!(
            stdout.contains(&format!("\n{id} ")),
            "{id} not in the table"
        );
    }
    for pid in ["none", "offset", "offset-limited", "pom"] {
        let e = num(&p["parallax_methods"][pid]["coordinate_error"]);
        assert!(e.is_finite() && e >= 0.0, "{pid}: {e}");
        assert!(
            stdout.contains(&format!("vs GT* {pid}")),
            "{pid} not a column"
        );
        for id in methods.keys() {
            let m = &p["methods"][id][pid];
            for k in ["rel_rmse", "rmse", "rel_rmse_vs_gt"] {
                assert!(
                    num(&m[k]).is_finite() && num(&m[k]) > 0.0,
                    "{id} {pid} {k}: {m}"
                );
            }
        }
    }
    for id in methods.keys() {
        let split = &p["methods"][id]["split"];
        for k in ["where", "which"] {
            assert!(num(&split[k]["rel_rmse"]).is_finite(), "{id} {k}: {split}");
        }
    }
    let error = |pid: &str| num(&p["parallax_methods"][pid]["coordinate_error"]);
    assert!(error("pom") < error("none"), "{}", p["parallax_methods"]);
    assert!((error("none") - num(&split["rms_offset"])).abs() < 1e-9);
    assert!(num(&p["pom_steps"]) >= 8.0);
    assert!(stdout.contains("coord. error"), "{stdout}");
    assert!(out.join("ground_truth_parallax.png").is_file());
    let gt_star = out.join("ground_truth_parallax.exr");
    let d = rmse(&gt_star, &out.join("ground_truth.exr"));
    assert!(
        (d - floor_rmse).abs() <= 1e-2 * floor_rmse,
        "{d} against {floor_rmse}"
    );
    assert_eq!(p["image"], "ground_truth_parallax.exr");
    assert!(stdout.contains("floor (GT vs GT*)"), "{stdout}");
}

/// At relief 0 (the bumps' heights times 0), on the flat map (its heights are 0) and
/// looking straight down at the bumps (every ray lands at its own point, said on
/// stdout) GT* is GT: the floor and its parts are 0, nothing is hidden, and every
/// method's figure against GT* is its figure against GT, compare's own, exactly.
#[test]
fn without_relief_or_looking_down_every_figure_is_todays() {
    for (name, map, view, extra) in [
        (
            "relief0",
            "builtin:bumps@64x64",
            GRAZING,
            &["--parallax-relief", "0"][..],
        ),
        ("flat", "builtin:flat@64x64", GRAZING, &[][..]),
        ("down", "builtin:bumps@64x64", "0,0,1", &[][..]),
    ] {
        let (stdout, r, out) = compare(
            name,
            map,
            view,
            &[extra, &["--methods", "linear,lean,vmf"]].concat(),
        );
        let p = &r["parallax"];
        assert_eq!(p["straight_down"], name == "down", "{name}");
        assert_eq!(stdout.contains("straight down"), name == "down", "{name}");
        for k in ["floor", "which_only", "rms_offset", "all_hidden"] {
            assert_eq!(num(&p["split"][k]), 0.0, "{name}: {k}");
        }
        assert!(num(&p["split"]["where_only"]) < 1e-6, "{name}");
        assert_eq!(num(&p["seen_area"]["hidden"]), 0.0, "{name}");
        assert_eq!(num(&p["march"]["texel_change_fraction"]), 0.0, "{name}");
        for (id, today) in r["methods"].as_object().unwrap() {
            let m = &p["methods"][id]["none"];
            assert_eq!(m["rel_rmse"], today["rel_rmse"], "{name}: {id}");
            assert_eq!(m["rel_rmse_vs_gt"], today["rel_rmse"], "{name}: {id}");
            for pid in ["offset", "offset-limited", "pom"] {
                assert_eq!(p["methods"][id][pid], *m, "{name}: {id} {pid}");
                assert_eq!(
                    num(&p["parallax_methods"][pid]["coordinate_error"]),
                    0.0,
                    "{name}: {pid}"
                );
            }
            // The method's own split: with the truth's where (the centroid: the base
            // point here) and its which (every seen area 1 here) it is none.
            let split = &p["methods"][id]["split"];
            assert_eq!(split["where"], *m, "{name}: {id}");
            let d = num(&split["which"]["rel_rmse"]) - num(&m["rel_rmse"]);
            assert!(d.abs() <= 1e-6, "{name}: {id} which: {d}");
            // The masking methods read the normals' slopes, not the heights: at relief 0
            // the bumps' normals still mask. On the flat map (every slope 0) and looking
            // straight down (v.xy = 0) they are none: smith-slope's rho_v = 1 exactly,
            // horizon-mask's weights all equal (their reduction rounds: 1e-6).
            if name != "relief0" {
                for pid in ["smith-slope", "horizon-mask"] {
                    let d = num(&p["methods"][id][pid]["rel_rmse"]) - num(&m["rel_rmse"]);
                    assert!(d.abs() <= 1e-6, "{name}: {id} {pid}: {d}");
                }
            }
        }
        assert_eq!(
            rmse(
                &out.join("ground_truth_parallax.exr"),
                &out.join("ground_truth.exr")
            ),
            0.0
        );
    }
}

/// Values out of range and the combinations not built yet are refused in one line
/// naming the flag, before any work: no output folder is made.
#[test]
fn bad_values_and_combinations_are_refused_before_any_work() {
    for (args, want) in [
        (
            &["--parallax", "--env", "builtin:sky"][..],
            "--parallax and --env: not yet",
        ),
        (
            &["--parallax", "--parallax-relief", "-1"][..],
            "--parallax-relief -1",
        ),
        (
            &["--parallax", "--parallax-relief", "nan"][..],
            "--parallax-relief",
        ),
        (
            &["--parallax", "--parallax-rays", "0"][..],
            "--parallax-rays 0",
        ),
        (
            &["--parallax", "--parallax-rays", "17"][..],
            "--parallax-rays 17",
        ),
        (
            &["--parallax", "--view", "1,0,0"][..],
            "a view above the surface",
        ),
        (
            &["--parallax", "--parallax-methods", "pom,smith"][..],
            "--parallax-methods \"pom,smith\": unknown parallax method \"smith\" (known: none, \
             offset, offset-limited, pom, smith-slope, horizon-mask, or all)",
        ),
    ] {
        let out =
            std::env::temp_dir().join(format!("ndfscope-parallax-never-{}", std::process::id()));
        let mut all = vec!["compare", "--map", "builtin:bumps@16x16"];
        all.extend(args);
        all.extend(["--out", s(&out)]);
        fails(&all, want);
        assert!(!out.exists(), "{args:?} made its output folder");
    }
}

/// The shipped bricks (their height map's strength as fitted, level 3, Blinn-Phong 64,
/// compare's defaults), the case: the parallax floor is reported, and from above
/// (elevation 89 degrees) every parallax method's figure against GT* is none's within
/// 1e-3 (no parallax and no masking from above; measured up to 3e-4).
#[test]
fn the_shipped_bricks_have_a_floor_and_from_above_every_method_is_none() {
    let map = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/maps/adsk_bricks_10_normal_256.exr"
    );
    for (name, view) in [("bricks15", GRAZING), ("bricks89", "0.0151,0.0087,0.99985")] {
        let (stdout, r) = compare_level3(
            name,
            map,
            view,
            &["--methods", "linear,gaussian,lean,vmf,sh"],
        );
        let p = &r["parallax"];
        assert_eq!(num(&p["level"]), 3.0);
        let floor = num(&p["split"]["floor"]);
        assert!(stdout.contains("floor (GT vs GT*)"), "{stdout}");
        if name == "bricks15" {
            assert!(floor > 0.3, "{floor}");
            // The height map beside the normal map, its strength fitted.
            let h = &p["height"];
            assert_eq!(h["source"], "height map", "{h}");
            assert!(
                h["file"]
                    .as_str()
                    .unwrap()
                    .ends_with("adsk_bricks_10_height_256.exr")
            );
            assert!(num(&h["strength"]) > 1.0, "{h}");
            continue;
        }
        assert!(floor < 1e-3, "{floor}");
        for (id, m) in p["methods"].as_object().unwrap() {
            let none = num(&m["none"]["rel_rmse"]);
            for (pid, f) in m.as_object().unwrap().iter().filter(|(k, _)| *k != "split") {
                let d = (num(&f["rel_rmse"]) - none).abs();
                assert!(d <= 1e-3, "{id} + {pid} at 89 deg: {d}");
            }
        }
    }
}

/// On the bumps, whose heights are the normals' own integral (residual 0.01), at level 3
/// and 15 degrees: pom and smith-slope lower gaussian's error against the truth relative
/// to none (measured on this machine: 0.903 to 0.739 and 0.883); docs/parallax.md has
/// the bricks, where they do not, and why.
#[test]
fn on_the_bumps_pom_and_smith_slope_lower_gaussians_error() {
    let (_, r) = compare_level3(
        "bumps256",
        "builtin:bumps@256x256",
        GRAZING,
        &[
            "--methods",
            "gaussian",
            "--parallax-methods",
            "pom,smith-slope",
        ],
    );
    let g = &r["parallax"]["methods"]["gaussian"];
    let f = |pid: &str| num(&g[pid]["rel_rmse"]);
    assert!(f("pom") < f("none") - 0.05, "{g}");
    assert!(f("smith-slope") < f("none") - 0.005, "{g}");
    assert!(g.get("offset").is_none(), "only the methods asked for: {g}");
}

/// `render --parallax` on `map` (48x36 pixels, 16 spp, elevation 12) with `extra`.
fn render(name: &str, map: &str, extra: &[&str]) -> (String, Value, PathBuf) {
    let out = tmp(name);
    let mut args = vec![
        "render",
        "--map",
        map,
        "--size",
        "48x36",
        "--elevation",
        "12",
        "--spp",
        "16",
        "--footprint-spp",
        "8",
        "--methods",
        "gaussian,vmf",
        "--parallax",
        "--out",
        s(&out),
    ];
    args.extend(extra);
    let stdout = ok(&args);
    let r = report(&out);
    (stdout, r, out)
}

/// The perspective view: P* marched from the eye on the bumps at a grazing camera has a
/// positive floor (P vs P*, debiased, below its raw figure: the correction removes
/// noise), samples that land elsewhere, and every method against P* beside its figure
/// against P; at relief 0 P* is P bit for bit, the floor 0 and each method's figure
/// against P* its figure against P.
#[test]
fn render_parallax_measures_the_perspective_view_against_p_star() {
    let (stdout, r, out) = render("render", "builtin:bumps@64x64", &[]);
    let p = &r["parallax"];
    let floor = &p["floor"];
    assert!(num(&floor["rel_rmse"]) > 0.05, "{floor}");
    assert!(
        num(&floor["rel_rmse"]) <= num(&floor["rel_rmse_raw"]),
        "{floor}"
    );
    assert!(num(&p["moved_fraction"]) > 0.05, "{p}");
    assert!(num(&p["reference_rel_std_error"]) > 0.0);
    // `all`: every method but horizon-mask (the texel-aligned view's).
    assert_eq!(
        p["parallax_methods"],
        serde_json::json!(["none", "offset", "offset-limited", "pom", "smith-slope"])
    );
    for id in ["gaussian", "vmf"] {
        let m = &p["methods"][id];
        for pid in ["none", "offset", "offset-limited", "pom", "smith-slope"] {
            assert!(num(&m[pid]["rel_rmse"]).is_finite(), "{m}");
        }
        assert_eq!(m["rel_rmse_vs_p"], r["methods"][id]["rel_rmse"], "{id}");
    }
    assert!(stdout.contains("floor (P vs P*)"), "{stdout}");
    for f in [
        "reference_parallax.exr",
        "reference_parallax.png",
        "parallax_change.exr",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let (_, r, out) = render(
        "render0",
        "builtin:bumps@64x64",
        &["--parallax-relief", "0"],
    );
    let p = &r["parallax"];
    assert_eq!(num(&p["floor"]["rel_rmse"]), 0.0);
    assert_eq!(num(&p["moved_fraction"]), 0.0);
    assert_eq!(
        rmse(
            &out.join("reference_parallax.exr"),
            &out.join("supersampled.exr")
        ),
        0.0
    );
    for id in ["gaussian", "vmf"] {
        let m = &p["methods"][id];
        let d = num(&m["none"]["rel_rmse"]) - num(&m["rel_rmse_vs_p"]);
        assert!(d.abs() < 1e-6, "{id}: {m}");
        // On the base plane every texture point is the base point.
        for pid in ["offset", "offset-limited", "pom"] {
            assert_eq!(m[pid], m["none"], "{id} {pid}");
        }
    }
}

/// render --parallax refuses, in one line and before any output, what it does not take.
#[test]
fn render_parallax_refuses_what_it_does_not_take() {
    for (args, want) in [
        (
            &["--shadows"][..],
            "render --parallax does not take --shadows",
        ),
        (
            &["--converge", "0.1"][..],
            "render --parallax does not take --converge",
        ),
        (
            &["--shape", "sphere"][..],
            "render --parallax does not take --shape",
        ),
        (
            &["--renderer", "gpu"][..],
            "render --parallax does not take --renderer gpu",
        ),
        (
            &["--path", "pan"][..],
            "render --parallax does not take --path",
        ),
        (&["--parallax-relief", "-2"][..], "--parallax-relief -2"),
        (
            &["--parallax-methods", "pom,horizon-mask"][..],
            "--parallax-methods \"pom,horizon-mask\": horizon-mask is measured in the \
             texel-aligned view",
        ),
        (
            &["--parallax-methods", "nope"][..],
            "--parallax-methods \"nope\": unknown parallax method \"nope\"",
        ),
    ] {
        let out = std::env::temp_dir().join(format!(
            "ndfscope-render-parallax-never-{}",
            std::process::id()
        ));
        let mut all = vec!["render", "--map", "builtin:bumps@16x16", "--parallax"];
        all.extend(args);
        all.extend(["--out", s(&out)]);
        fails(&all, want);
        assert!(!out.exists(), "{args:?} made its output folder");
    }
}

/// With --shadows the parallax block is shadowed by the same relief and reports the lit
/// shares: on the bumps under a grazing light, the lit share of what is seen (exact),
/// today's lit fraction and Smith's G2 are fractions that differ from one another, every
/// method's figures are finite, and the march towards the light agrees with the landing
/// texel's V on most rays; at relief 0 nothing is shadowed (the exact and today's shares
/// 1, no disagreement; Smith's G2, from the normals' slopes, still below 1) and the
/// floor is 0.
#[test]
fn with_shadows_the_lit_share_of_what_is_seen_is_reported() {
    for (name, relief) in [("shadows", "1"), ("shadows0", "0")] {
        let (stdout, r, _) = compare(
            name,
            "builtin:bumps@64x64",
            GRAZING,
            &[
                "--shadows",
                "--light",
                "-0.8365,0.4830,0.2588",
                "--parallax-relief",
                relief,
                "--methods",
                "gaussian,lean",
            ],
        );
        let p = &r["parallax"];
        let lit = &p["shadows"]["lit_share"];
        let f = |k: &str| num(&lit[k]);
        assert!(stdout.contains("lit share of what is seen"), "{stdout}");
        assert_eq!(p["shadows"]["pane_visibility"], "horizon-table");
        for id in ["gaussian", "lean"] {
            let all = p["methods"][id].as_object().unwrap();
            for (pid, m) in all.iter().filter(|(k, _)| *k != "split") {
                assert!(num(&m["rel_rmse"]).is_finite(), "{id} {pid}");
            }
        }
        if relief == "0" {
            for k in ["mean_exact", "mean_independent"] {
                assert!((f(k) - 1.0).abs() < 1e-6, "{k}: {lit}");
            }
            // G2 reads the normals' slopes, not the heights (as smith-slope does).
            assert!(f("mean_g2") < 1.0, "{lit}");
            assert_eq!(f("march_disagreement"), 0.0);
            assert_eq!(num(&p["split"]["floor"]), 0.0);
            continue;
        }
        for k in ["mean_exact", "mean_independent", "mean_g2"] {
            assert!(f(k) > 0.2 && f(k) < 0.999, "{k}: {lit}");
        }
        assert!(f("independent_vs_exact") > 0.01, "{lit}");
        assert!(f("g2_vs_exact") > 0.01, "{lit}");
        assert!(f("march_disagreement") < 0.25, "{lit}");
        assert!(f("probe_rays") >= 4096.0, "{lit}");
    }
}

/// In perspective on the 256x256 bumps (heights their normals' integral) at a grazing
/// camera, pom's texture point lowers gaussian's and vmf's error against P* (measured
/// on this machine: 0.81 to 0.76 and 0.80 to 0.74 at 160x120, 16 spp).
#[test]
fn in_perspective_pom_lowers_the_error_against_p_star_on_the_bumps() {
    let out = tmp("render-bumps256");
    ok(&[
        "render",
        "--map",
        "builtin:bumps@256x256",
        "--size",
        "160x120",
        "--elevation",
        "12",
        "--spp",
        "16",
        "--footprint-spp",
        "8",
        "--methods",
        "gaussian,vmf",
        "--parallax",
        "--parallax-methods",
        "pom",
        "--out",
        s(&out),
    ]);
    let r = report(&out);
    let p = &r["parallax"];
    assert_eq!(p["parallax_methods"], serde_json::json!(["none", "pom"]));
    for id in ["gaussian", "vmf"] {
        let m = &p["methods"][id];
        let f = |pid: &str| num(&m[pid]["rel_rmse"]);
        assert!(f("pom") < f("none") - 0.02, "{id}: {m}");
    }
}

/// An independent height-field ray cast, written here apart from the library: the
/// heights H (the relief's, texel units, mean removed) bilinear between texel centres
/// (c + 1/2, r + 1/2) and wrapping, each ray from above the highest height stepped down
/// by 1/16 texel of horizontal travel until it is at or below the surface, then 30
/// bisections; the ray shades the level-0 texel holding its landing point; a base
/// texel's value is the mean of its S x S rays at the cells' midpoints; level k the
/// 2^k x 2^k box mean (the maps here halve exactly). Returns level k, RGB row-major.
fn cast_truth(
    h: &[f32],
    (w, hh): (usize, usize),
    shade: &[glam::Vec3],
    v: glam::Vec3,
    k: usize,
    s_rays: usize,
) -> Vec<f64> {
    let hv = |x: f64, y: f64| -> f64 {
        let (fx, fy) = (x - 0.5, y - 0.5);
        let (x0, y0) = (fx.floor(), fy.floor());
        let (tx, ty) = (fx - x0, fy - y0);
        let at = |c: f64, r: f64| {
            let c = c.rem_euclid(w as f64) as usize;
            let r = r.rem_euclid(hh as f64) as usize;
            h[r * w + c] as f64
        };
        let a = at(x0, y0) * (1.0 - tx) + at(x0 + 1.0, y0) * tx;
        let b = at(x0, y0 + 1.0) * (1.0 - tx) + at(x0 + 1.0, y0 + 1.0) * tx;
        a * (1.0 - ty) + b * ty
    };
    let v = v.as_dvec3().normalize();
    // On the image rows grow down: the tangent frame's y is -row.
    let u = glam::DVec2::new(v.x / v.z, -v.y / v.z);
    let travel_per_z = u.length();
    let hi = h.iter().fold(f32::MIN, |m, &x| m.max(x)) as f64;
    let lo = h.iter().fold(f32::MAX, |m, &x| m.min(x)) as f64;
    let dz = (1.0 / 16.0) / travel_per_z;
    let mut q = vec![[0.0f64; 3]; w * hh];
    for r in 0..hh {
        for c in 0..w {
            let mut sum = [0.0f64; 3];
            for j in 0..s_rays * s_rays {
                let y = glam::DVec2::new(
                    c as f64 + ((j % s_rays) as f64 + 0.5) / s_rays as f64,
                    r as f64 + ((j / s_rays) as f64 + 0.5) / s_rays as f64,
                );
                let g = |z: f64| {
                    let p = y + z * u;
                    z - hv(p.x, p.y)
                };
                let (mut above, mut z) = (hi + 1e-9, hi + 1e-9);
                while z > lo && g(z) > 0.0 {
                    above = z;
                    z = (z - dz).max(lo);
                }
                let mut below = z;
                if g(below) <= 0.0 && below < above {
                    for _ in 0..30 {
                        let mid = 0.5 * (above + below);
                        if g(mid) > 0.0 {
                            above = mid;
                        } else {
                            below = mid;
                        }
                    }
                }
                let x = y + below * u;
                let tc = x.x.floor().rem_euclid(w as f64) as usize;
                let tr = x.y.floor().rem_euclid(hh as f64) as usize;
                let sh = shade[tr * w + tc];
                for (o, s) in sum.iter_mut().zip([sh.x, sh.y, sh.z]) {
                    *o += s as f64;
                }
            }
            let n = (s_rays * s_rays) as f64;
            q[r * w + c] = sum.map(|x| x / n);
        }
    }
    let f = 1 << k;
    let (lw, lh) = (w / f, hh / f);
    let mut out = vec![0.0f64; lw * lh * 3];
    for r in 0..hh {
        for c in 0..w {
            for ch in 0..3 {
                out[((r / f) * lw + c / f) * 3 + ch] += q[r * w + c][ch] / (f * f) as f64;
            }
        }
    }
    out
}

/// The library's truth GT* equals the independent ray cast above on two maps (the
/// 64x64 bumps at level 2, the shipped bricks at level 3) at two elevations (15 and 45
/// degrees): mean |difference| at most 0.005 of the peak (the bound; the two
/// casts differ by the library's coarser march, 1/2 texel steps and 16 bisections,
/// whose texel changes report.json counts).
#[test]
fn the_truth_agrees_with_an_independent_ray_cast() {
    use ndfscope_core::measure::parallax::{Relief, texel_aligned};
    let bricks = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/maps/adsk_bricks_10_normal_256.exr"
    );
    for (map, k) in [("builtin:bumps@64x64", 2usize), (bricks, 3)] {
        let surface = ndfscope_core::map::open(map, &Default::default()).unwrap();
        let p = ndfscope_core::render::Prepared::new(surface);
        let relief = Relief::of_map(map, &Default::default(), &p.map, 1.0).unwrap();
        for (e, phi) in [(15.0f64, 30.0f64), (45.0, -60.0)] {
            let (e, phi) = (e.to_radians(), phi.to_radians());
            let v = glam::DVec3::new(e.cos() * phi.cos(), e.cos() * phi.sin(), e.sin()).as_vec3();
            let s = ndfscope_core::lobes::Shading {
                view: v,
                kd: 0.3,
                ..Default::default()
            };
            let t = texel_aligned(&p, &s, &relief.field, k, 4);
            let size = (relief.field.width, relief.field.height);
            let cast = cast_truth(&relief.field.h, size, &t.shade, v, k, 4);
            let lib = &t.truth().data;
            assert_eq!(lib.len(), cast.len());
            let peak = cast.iter().fold(0.0f64, |m, &x| m.max(x));
            let mean = lib
                .iter()
                .zip(&cast)
                .map(|(a, b)| (*a as f64 - b).abs())
                .sum::<f64>()
                / cast.len() as f64;
            assert!(
                mean <= 0.005 * peak,
                "{map} at {:.0} deg: mean |GT* - cast| {mean} of peak {peak}",
                e.to_degrees()
            );
            eprintln!(
                "{map} {:.0} deg: {:.2e} of the peak",
                e.to_degrees(),
                mean / peak
            );
        }
    }
}
