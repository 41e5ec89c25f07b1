//! Shimmer, measured (MATH.md, "Motion: shimmer, measured"): the debiasing holds whatever
//! the reference's sample count, an independent reference has no temporal error, and
//! `render --path` writes what it says, its TDE recomputed from its own frames.

use ndfscope_core::export::files::read_exr_layers;
use ndfscope_core::lobes::Shading;
use ndfscope_core::map::procedural;
use ndfscope_core::measure::reference::pixel_reference_halves;
use ndfscope_core::measure::temporal::{self, MethodFrames, ReferenceFrames, frame_seed};
use ndfscope_core::planes::Planes;
use ndfscope_core::render::paths::{CameraPath, PathKind};
use ndfscope_core::render::{Perspective, Prepared, supersampled_perspective};
use std::path::Path;

#[path = "support/run.rs"]
mod run;
use run::{fails, ok, s, tmp};

fn scene() -> (Prepared, Shading, Vec<Perspective>, CameraPath) {
    let p = Prepared::new(procedural::builtin("bumps", 64, 64).unwrap());
    let base = Perspective {
        width: 32,
        height: 24,
        elevation_deg: 25.0,
        distance: 3.0,
        ..Perspective::default()
    };
    let path = CameraPath::new(PathKind::Subpixel, 8, 1.0).unwrap();
    let shading = Shading {
        alpha: 32.0,
        ..Shading::default()
    };
    (p, shading, path.cameras(&base), path)
}

/// Supersampling at a fixed N = 4 pattern against references of 64 and of 1024 samples
/// (independent seeds): the debiased TDE^2 agrees within 3 of their combined standard
/// errors, while the plain one (the reference's temporal noise added back) does not,
/// so the debiasing is what removes the reference's noise.
#[test]
fn the_debiased_tde_does_not_change_with_the_reference_spp() {
    let (p, sh, cams, path) = scene();
    let method: Vec<Planes> = cams
        .iter()
        .map(|c| supersampled_perspective(&p, &sh, c, 4, 0xABCD))
        .collect();
    let fig = |spp: usize, seed: u64| {
        let r = ReferenceFrames::render(&p, &sh, &cams, spp, seed, path.loops(), &|_| {});
        let f = temporal::figures(&r, &MethodFrames::Exact(&method), true);
        (f, r.temporal_noise())
    };
    let (lo, noise_lo) = fig(64, 11);
    let (hi, noise_hi) = fig(1024, 12);
    let se = (lo.tde_squared_std_error.powi(2) + hi.tde_squared_std_error.powi(2)).sqrt();
    let diff = (lo.tde_squared - hi.tde_squared).abs();
    assert!(
        diff <= 3.0 * se,
        "debiased TDE^2 {} (64 spp) vs {} (1024 spp): {diff} > 3 x {se}",
        lo.tde_squared,
        hi.tde_squared
    );
    // Without the debiasing: TDE^2 + the reference's temporal noise^2.
    let plain = |f: &temporal::TemporalFigures, n: f64| f.tde_squared + n * n;
    let plain_diff = plain(&lo, noise_lo) - plain(&hi, noise_hi);
    assert!(
        plain_diff > 3.0 * se,
        "the plain TDE^2 should depend on the reference's noise: {plain_diff} vs {se}"
    );
    assert!(lo.tde > 0.0 && hi.tde > 0.0);
}

/// A second, independent reference of the same frames, measured as a method with its own
/// noise taken out as well: its TDE^2 is 0 within 3 stated standard errors, and so is its
/// still error's square within its noise.
#[test]
fn an_independent_reference_has_no_temporal_error() {
    let (p, sh, cams, path) = scene();
    let r = ReferenceFrames::render(&p, &sh, &cams, 64, 5, path.loops(), &|_| {});
    let other: Vec<_> = cams
        .iter()
        .enumerate()
        .map(|(t, c)| pixel_reference_halves(&p, &sh, c, 64, frame_seed(99, t)))
        .collect();
    let f = temporal::figures(&r, &MethodFrames::Halves(&other), true);
    assert!(f.tde_squared_std_error > 0.0);
    assert!(
        f.tde_squared.abs() <= 3.0 * f.tde_squared_std_error,
        "TDE^2 {} +- {}",
        f.tde_squared,
        f.tde_squared_std_error
    );
    // Without taking the method's own noise out it would show the two references' noise.
    let plain = temporal::figures(
        &r,
        &MethodFrames::Exact(
            &other
                .iter()
                .map(|h| {
                    let mut m = h.a.clone();
                    for (x, y) in m.data.iter_mut().zip(&h.b.data) {
                        *x = (*x + *y) / 2.0;
                    }
                    m
                })
                .collect::<Vec<_>>(),
        ),
        true,
    );
    assert!(
        plain.tde_squared > 3.0 * plain.tde_squared_std_error,
        "{plain:?}"
    );
}

fn read_rgb(p: &Path) -> Vec<f64> {
    let layers = read_exr_layers(p).unwrap();
    layers[0].1.data.iter().map(|&x| x as f64).collect()
}

/// TDE^2 from the written frames, by MATH.md's sums, in f64.
fn tde_from_frames(dir: &Path, id: &str, frames: usize, omega: &[bool]) -> f64 {
    let a: Vec<Vec<f64>> = (0..frames)
        .map(|t| read_rgb(&dir.join(format!("reference_a_{t:04}.exr"))))
        .collect();
    let b: Vec<Vec<f64>> = (0..frames)
        .map(|t| read_rgb(&dir.join(format!("reference_b_{t:04}.exr"))))
        .collect();
    let m: Vec<Vec<f64>> = (0..frames)
        .map(|t| read_rgb(&dir.join(format!("{id}_{t:04}.exr"))))
        .collect();
    let kept: Vec<usize> = (0..omega.len())
        .filter(|&i| omega[i])
        .flat_map(|i| (0..3).map(move |c| i * 3 + c))
        .collect();
    let r = |t: usize, j: usize| ((a[t][j] + b[t][j]) / 2.0, (a[t][j] - b[t][j]).powi(2) / 4.0);
    let q: f64 = (0..frames)
        .flat_map(|t| kept.iter().map(move |&j| (t, j)))
        .map(|(t, j)| r(t, j).0.powi(2) - r(t, j).1)
        .sum::<f64>()
        / frames as f64;
    let mut n = 0.0;
    for t in 0..frames {
        let u = (t + frames - 1) % frames;
        for &j in &kept {
            let d = (m[t][j] - r(t, j).0) - (m[u][j] - r(u, j).0);
            n += d * d - r(t, j).1 - r(u, j).1;
        }
    }
    n / frames as f64 / q
}

/// The APNG's frame count, from its acTL chunk.
fn apng_frames(p: &Path) -> u32 {
    let d = std::fs::read(p).unwrap();
    let i = d
        .windows(4)
        .position(|w| w == b"acTL")
        .expect("an animated PNG");
    u32::from_be_bytes(d[i + 4..i + 8].try_into().unwrap())
}

/// `render --path subpixel --frames 16` on the shipped bricks: every method's TDE with
/// its standard error, the independent reference at 0 within 3 of them, 16-frame APNGs,
/// and the report's TDE recomputed from the --frames-exr files to 1e-6.
#[test]
fn render_path_writes_the_loop_and_its_figures() {
    let out = tmp("motion", "subpixel");
    let map = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/maps/adsk_bricks_10_normal_256.exr"
    );
    ok(&[
        "render",
        "--map",
        map,
        "--path",
        "subpixel",
        "--frames",
        "16",
        "--size",
        "64x48",
        "--elevation",
        "15",
        "--spp",
        "32",
        "--methods",
        "linear,gaussian,vmf",
        "--frames-exr",
        "--out",
        s(&out),
    ]);
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    let t = &report["temporal"];
    assert_eq!(t["path"], "subpixel");
    assert_eq!(t["frames"], 16);
    assert_eq!(t["split_defined"], true);
    let check = &t["independent_reference"];
    let (c2, cse) = (
        check["tde_squared"].as_f64().unwrap(),
        check["tde_squared_std_error"].as_f64().unwrap(),
    );
    assert!(
        c2.abs() <= 3.0 * cse,
        "independent reference TDE^2 {c2} +- {cse}"
    );
    let omega_png = image::open(out.join("frames/omega.png")).unwrap().to_rgb8();
    let omega: Vec<bool> = omega_png.pixels().map(|p| p.0[0] > 127).collect();
    for id in ["linear", "gaussian", "vmf"] {
        let m = &t["methods"][id];
        let tde = m["tde"].as_f64().unwrap();
        assert!(
            tde > 0.0 && m["tde_std_error"].as_f64().unwrap() > 0.0,
            "{id}: {m}"
        );
        assert!(m["static"].as_f64().is_some() && m["shimmer"].as_f64().is_some());
        assert!(m["still_rel_rmse_mean"].as_f64().unwrap() > 0.0);
        let again = tde_from_frames(&out.join("frames"), id, 16, &omega);
        let reported = m["tde_squared"].as_f64().unwrap();
        assert!(
            (again - reported).abs() <= 1e-6 * reported.abs().max(1e-12),
            "{id}: TDE^2 {reported} in the report, {again} from the frames"
        );
        assert_eq!(apng_frames(&out.join(format!("{id}.apng"))), 16);
        assert!(out.join(format!("{id}_flicker.png")).exists());
    }
    assert_eq!(apng_frames(&out.join("supersampled.apng")), 16);
    assert_eq!(apng_frames(&out.join("side_by_side.apng")), 16);
    // Supersampling's temporal curve, both patterns.
    let curve = t["supersampling"].as_array().unwrap();
    for pattern in ["fresh", "fixed"] {
        assert!(
            curve
                .iter()
                .any(|p| p["pattern"] == pattern && p["spp"] == 16)
        );
    }
}

#[test]
fn bad_paths_are_refused_before_any_work() {
    let out = tmp("motion", "bad");
    let o = s(&out);
    fails(
        &[
            "render",
            "--map",
            "builtin:bumps",
            "--path",
            "spin",
            "--out",
            o,
        ],
        "spin",
    );
    fails(
        &[
            "render",
            "--map",
            "builtin:bumps",
            "--path",
            "subpixel",
            "--frames",
            "7",
            "--out",
            o,
        ],
        "even",
    );
    fails(
        &[
            "render",
            "--map",
            "builtin:bumps",
            "--path",
            "pan",
            "--speed",
            "0",
            "--out",
            o,
        ],
        "--speed",
    );
    fails(
        &[
            "render",
            "--map",
            "builtin:bumps",
            "--path",
            "pan",
            "--frames",
            "100000",
            "--out",
            o,
        ],
        "--frames",
    );
    fails(
        &[
            "render",
            "--map",
            "builtin:bumps",
            "--path",
            "pan",
            "--shadows",
            "--out",
            o,
        ],
        "--shadows",
    );
    assert!(!out.join("report.json").exists());
}

/// Long work says what it costs before it starts: the example (every sample sums
/// eight million environment texels: hours) stops at once with one line asking for
/// --force, and so does a compare whose truth would take hours; a small job runs and
/// says its estimate.
#[test]
fn long_work_asks_for_force_before_it_starts() {
    let out = tmp("motion", "budget");
    let o = s(&out);
    let t = std::time::Instant::now();
    let err = fails(
        &[
            "render",
            "--map",
            "builtin:bumps",
            "--env",
            "builtin:sky",
            "--env-size",
            "4096x2048",
            "--size",
            "64x48",
            "--spp",
            "4",
            "--out",
            o,
        ],
        "--force",
    );
    assert!(
        err.contains("would take about") && err.contains(" h "),
        "{err}"
    );
    fails(
        &[
            "compare",
            "--map",
            "builtin:bumps@1024x1024",
            "--env",
            "builtin:sky",
            "--env-size",
            "2048x1024",
            "--level",
            "2",
            "--methods",
            "linear",
            "--out",
            o,
        ],
        "--force",
    );
    // Both refusals come from probes, not the work: well under a minute together (the
    // work itself is hours).
    assert!(t.elapsed().as_secs() < 60, "{:?}", t.elapsed());
    assert!(!out.join("report.json").exists());
    let run = run::bin()
        .args([
            "render",
            "--map",
            "builtin:bumps@64x64",
            "--size",
            "16x12",
            "--spp",
            "4",
        ])
        .args(["--footprint-spp", "4", "--methods", "linear", "--out", o])
        .output()
        .unwrap();
    assert!(run.status.success());
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(
        err.contains("about") && err.contains("on this machine"),
        "{err}"
    );
}
