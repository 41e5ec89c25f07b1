//! `ndfscope render` end to end on a shipped map (assets/maps/adsk_bricks_10_normal_256.exr,
//! 256x256, so that a run takes seconds): the debiased figures of report.json do not
//! depend on the reference's sample count, and straight down the NDF error and the
//! footprint error match exact footprint-matched computations.

use ndfscope_core::export::read_exr_layers;
use ndfscope_core::measure::noisy::{Noisy, debiased_rel_rmse};
use ndfscope_core::measure::reference;
use ndfscope_core::methods::METHODS;
use ndfscope_core::planes::Planes;
use ndfscope_core::render::Prepared;
use ndfscope_core::{lobes::Shading, render::Perspective};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

fn map() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/maps/adsk_bricks_10_normal_256.exr")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "ndfscope-perspective-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `ndfscope render` on the map with these arguments; the report.
fn render(out: &Path, args: &[&str]) -> Value {
    let m = map();
    let mut all = vec!["render", "--map", m.to_str().unwrap()];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--out", out.to_str().unwrap()]);
    let o = Command::new(env!("CARGO_BIN_EXE_ndfscope"))
        .args(&all)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "ndfscope {all:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap()
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// At a grazing angle (elevation 15, alpha 128), runs with a 64-spp and a 1024-spp
/// reference and other seeds agree on every method's total error and NDF error within
/// 0.02, and on the footprint error: the debiasing subtracts the reference's own noise,
/// so each figure's expectation does not depend on the reference's sample count; what
/// is left is the figures' scatter. 160x100 pixels (22% of them past the horizon, left
/// out): with six 64-spp seeds against two 1024-spp ones the largest difference measured
/// was 0.007 (lean), a third of the tolerance. The 64-spp reference itself is four times
/// noisier (relative standard error 0.25 against 0.057), so the agreement is the
/// debiasing's, not two equal references'.
#[test]
fn figures_agree_at_64_and_1024_spp() {
    let view = [
        "--size",
        "160x100",
        "--elevation",
        "15",
        "--alpha",
        "128",
        "--footprint-spp",
        "1024",
    ];
    let run = |spp: &str, seed: &str| {
        let mut a = view.to_vec();
        a.extend_from_slice(&["--spp", spp, "--seed", seed]);
        render(&tmp(&format!("agree-{spp}")), &a)
    };
    let (lo, hi) = (run("64", "3"), run("1024", "4"));
    assert_eq!(
        (lo["spp"].as_u64(), hi["spp"].as_u64()),
        (Some(64), Some(1024))
    );
    let (se_lo, se_hi) = (
        num(&lo["reference"]["rel_std_error"]),
        num(&hi["reference"]["rel_std_error"]),
    );
    // sqrt(1024 / 64) = 4, less for the scatter of the estimates.
    assert!(se_lo > 3.4 * se_hi, "{se_lo} vs {se_hi}");
    let (f_lo, f_hi) = (
        num(&lo["footprint"]["rel_rmse"]),
        num(&hi["footprint"]["rel_rmse"]),
    );
    assert!((f_lo - f_hi).abs() < 0.02, "footprint {f_lo} vs {f_hi}");
    let methods = hi["methods"].as_object().unwrap();
    assert_eq!(methods.len(), METHODS.len());
    for (id, h) in methods {
        let l = &lo["methods"][id];
        for k in ["rel_rmse", "rel_rmse_ndf"] {
            let (a, b) = (num(&l[k]), num(&h[k]));
            eprintln!("{id} {k}: 64 spp {a:.4}, 1024 spp {b:.4}");
            assert!((a - b).abs() < 0.02, "{id} {k}: 64 spp {a}, 1024 spp {b}");
        }
    }
}

/// The radiance of an EXR that `render` writes (channels B, G, R in the file).
fn read_radiance(path: &Path) -> Planes {
    let layers = read_exr_layers(path).unwrap();
    let (names, img) = (&layers[0].2, &layers[0].1);
    assert_eq!(names, &["B", "G", "R"], "{}", path.display());
    let mut out = Planes::new(img.width, img.height, 3);
    for (o, i) in out.data.chunks_mut(3).zip(img.data.chunks(3)) {
        o.copy_from_slice(&[i[2], i[1], i[0]]);
    }
    out
}

/// Straight down (elevation 89, isotropic trilinear): report.json's one footprint error
/// and every method's NDF error, both from the sampled footprint-matched reference, are
/// within 0.01 of the same figures from the exact one (every level-0 texel under every
/// tap), computed here from the method images the command wrote. 0.01 is the criterion
/// the core holds its sampled reference to (reference/tests.rs, on a builtin).
#[test]
fn straight_down_the_split_matches_an_exact_footprint_reference() {
    let out = tmp("down");
    let r = render(
        &out,
        &[
            "--size",
            "48x32",
            "--elevation",
            "89",
            "--distance",
            "3",
            "--aniso",
            "1",
            "--alpha",
            "32",
            "--kd",
            "0.3",
            "--spp",
            "256",
            "--footprint-spp",
            "512",
            "--seed",
            "5",
        ],
    );
    // No pixel sees the horizon, so every figure is over the whole image.
    assert_eq!(r["horizon_pixels"], 0);
    let cam: Perspective = serde_json::from_value(r["camera"].clone()).unwrap();
    let s: Shading = serde_json::from_value(r["shading"].clone()).unwrap();
    assert_eq!((cam.width, cam.height, cam.aniso), (48, 32, 1));
    let p = Prepared::new(
        ndfscope_core::map::open(map().to_str().unwrap(), &Default::default()).unwrap(),
    );
    let exact = Noisy::exact(reference::footprint_reference_exact(&p, &s, &cam, 1));
    // The command's pixel reference (at --spp without --converge it is one run with
    // the command's seed), against the exact footprint-matched one.
    let pixel = reference::pixel_reference(&p, &s, &cam, 256, 5);
    assert_eq!(pixel.horizon_pixels(), 0);
    let got = num(&r["footprint"]["rel_rmse"]);
    let want = debiased_rel_rmse(&exact, &pixel.image, None).rel_rmse;
    eprintln!("footprint error: report {got:.4}, exact {want:.4}");
    assert!(
        (got - want).abs() < 0.01,
        "footprint: report {got}, exact {want}"
    );
    // Not an agreement of two zeros: the footprint's shape has an error of its own here
    // (0.060 measured).
    assert!(want > 0.05, "{want}");
    let methods = r["methods"].as_object().unwrap();
    assert_eq!(methods.len(), METHODS.len());
    for (id, m) in methods {
        let img = Noisy::exact(read_radiance(&out.join(format!("{id}.exr"))));
        let want = debiased_rel_rmse(&img, &exact, None).rel_rmse;
        let got = num(&m["rel_rmse_ndf"]);
        eprintln!("{id}: NDF error report {got:.4}, exact {want:.4}");
        assert!(
            (got - want).abs() < 0.01,
            "{id}: report {got}, exact {want}"
        );
    }
}
