//! FLIP beside rel RMSE (src/cli/flip.rs, docs/flip.md): an image against itself gives
//! exactly 0; FLIP's known pair gives the mean FLIP's own tool gives; the noisy
//! reference's halves are rebuilt pixel for pixel; and `compare` and `render` write a
//! mean in [0, 1] and a heatmap PNG of the image's size for every method.

use ndfscope_core::measure::noisy::Noisy;
use ndfscope_core::planes::Planes;
use serde_json::Value;
use std::path::{Path, PathBuf};

#[allow(dead_code)]
#[path = "../src/cli/flip.rs"]
mod flip;

#[path = "support/run.rs"]
mod run;
use run::{ok, s};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/flip")
        .join(name)
}

fn rgb8(path: &Path) -> (Vec<u8>, usize, usize) {
    let img = image::open(path).unwrap().into_rgb8();
    let (w, h) = img.dimensions();
    (img.into_raw(), w as usize, h as usize)
}

fn report(dir: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap()
}

/// A radiance image with highlights, gradients and black: every part of the tone curve.
fn radiance(w: usize, h: usize) -> Planes {
    let mut p = Planes::new(w, h, 3);
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) * 3;
            let u = x as f32 / w as f32;
            let v = y as f32 / h as f32;
            let spot = (-((u - 0.3).powi(2) + (v - 0.6).powi(2)) * 80.0).exp() * 40.0;
            p.data[i] = u * 0.5 + spot;
            p.data[i + 1] = v * 0.3 + spot;
            p.data[i + 2] = if (x / 7 + y / 5) % 2 == 0 { 0.0 } else { 0.2 } + spot;
        }
    }
    p
}

#[test]
fn an_image_against_itself_gives_exactly_zero() {
    let (tree, w, h) = rgb8(&data("tree-ref.png"));
    let map = flip::error_map(&tree, &tree, w, h);
    assert_eq!(map.len(), w * h);
    assert!(
        map.iter().all(|&e| e == 0.0),
        "a pixel of the tree against itself is not 0"
    );
    assert_eq!(flip::mean(&map, None), 0.0);
    // A radiance image, tone-mapped as the panes are.
    let img = flip::ldr(&radiance(96, 64), 1.5);
    let map = flip::error_map(&img, &img, 96, 64);
    assert!(map.iter().all(|&e| e == 0.0));
    assert_eq!(flip::mean(&map, None), 0.0);
}

#[test]
fn flips_known_pair_gives_the_mean_of_flips_own_tool() {
    // tests/data/flip/SOURCES.md: nv-flip's own end_to_end test holds this pair's mean to
    // 0.133285 (from FLIP's command line tool) within 0.0001.
    let (r, w, h) = rgb8(&data("tree-ref.png"));
    let (t, tw, th) = rgb8(&data("tree-test.png"));
    assert_eq!((w, h), (tw, th));
    let map = flip::error_map(&r, &t, w, h);
    let m = flip::mean(&map, None);
    assert!(
        (m - 0.133285).abs() <= 1e-4,
        "mean FLIP {m}, expected 0.133285"
    );
    // The crate's own pooled mean agrees with ours.
    let pool = nv_flip::FlipPool::from_image(&nv_flip::FlipImageFloat::with_data(
        w as u32, h as u32, &map,
    ));
    assert!(
        (pool.mean() as f64 - m).abs() <= 1e-5,
        "{} {m}",
        pool.mean()
    );
    assert!(map.iter().all(|e| (0.0..=1.0).contains(e)));
    // A mask of the left half averages only there.
    let left: Vec<bool> = (0..w * h).map(|i| i % w < w / 2).collect();
    let lm: f64 = (0..w * h)
        .filter(|i| left[*i])
        .map(|i| map[i] as f64)
        .sum::<f64>()
        / left.iter().filter(|&&b| b).count() as f64;
    assert!((flip::mean(&map, Some(&left)) - lm).abs() < 1e-12);
    // The heatmap: one RGB8 pixel a pixel, black where there is no error.
    let heat = flip::heatmap(&map, w, h);
    assert_eq!(heat.len(), w * h * 3);
    let zero = flip::heatmap(&[0.0], 1, 1);
    assert!(
        zero.iter().all(|&c| c < 8),
        "magma at 0 is near black: {zero:?}"
    );
}

#[test]
fn the_default_viewing_is_flips_67_pixels_per_degree() {
    assert_eq!(flip::PIXELS_PER_DEGREE, 67.0);
    let ppd = nv_flip::pixels_per_degree(
        flip::VIEW_DISTANCE_M,
        flip::MONITOR_WIDTH_PX,
        flip::MONITOR_WIDTH_M,
    );
    assert!((ppd - 67.0).abs() < 0.05, "{ppd}");
}

#[test]
fn the_halves_are_rebuilt_pixel_for_pixel() {
    // Two halves whose channels differ in the same direction at each pixel (as under a
    // white light): each rebuilt pixel is the pair itself, in one order or the other.
    let a = radiance(40, 30);
    let mut b = a.clone();
    for (p, px) in b.data.chunks_mut(3).enumerate() {
        let d = if p % 3 == 0 { 0.9 } else { 1.2 };
        for c in px.iter_mut() {
            *c *= d;
        }
    }
    let (x, y) = flip::halves(&Noisy::from_halves(&a, &b));
    let mut swapped = 0;
    for p in 0..40 * 30 {
        let i = p * 3..p * 3 + 3;
        let close = |u: &[f32], v: &[f32]| {
            u.iter()
                .zip(v)
                .all(|(s, t)| (s - t).abs() <= 1e-5 * t.abs().max(1.0))
        };
        let same = close(&x.data[i.clone()], &a.data[i.clone()])
            && close(&y.data[i.clone()], &b.data[i.clone()]);
        let swap = close(&x.data[i.clone()], &b.data[i.clone()])
            && close(&y.data[i.clone()], &a.data[i.clone()]);
        assert!(same || swap, "pixel {p}");
        swapped += (swap && !same) as usize;
    }
    // The order is random: about half of the pixels that differ are swapped.
    assert!((400..800).contains(&swapped), "{swapped} of 1200 swapped");
}

/// Every method has a finite mean in [0, 1] and a heatmap PNG of the image's size.
fn check_methods(d: &Path, r: &Value, size: (u32, u32)) {
    let methods = r["methods"].as_object().unwrap();
    assert!(!methods.is_empty());
    for (id, m) in methods {
        let f = &m["flip"];
        let mean = f["mean"].as_f64().unwrap_or(f64::NAN);
        assert!((0.0..=1.0).contains(&mean), "{id}: flip mean {mean}");
        let name = f["heatmap"].as_str().unwrap();
        assert_eq!(name, format!("{id}_flip.png"));
        let img = image::open(d.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!((img.width(), img.height()), size, "{name}");
    }
    let b = &r["flip"];
    assert_eq!(b["pixels_per_degree"].as_f64(), Some(67.0));
    assert_eq!(b["exposure"], r["exposure"]);
    assert_eq!(b["viewing"]["monitor_width_px"].as_f64(), Some(3840.0));
}

#[test]
fn compare_reports_flip_for_every_method() {
    let d = run::tmp("flip", "compare");
    ok(&[
        "compare",
        "--map",
        "builtin:tiles@64x64",
        "--level",
        "2",
        "--out",
        s(&d),
    ]);
    let r = report(&d);
    check_methods(&d, &r, (16, 16));
    assert!(r["flip"]["reference_noise"].is_null(), "the truth is exact");
    // A method that misses the truth shows it: linear MIP at level 2 of the tiles.
    assert!(r["methods"]["linear"]["flip"]["mean"].as_f64().unwrap() > 0.0);
    // --no-flip leaves it out.
    let e = run::tmp("flip", "compare-none");
    ok(&[
        "compare",
        "--map",
        "builtin:tiles@64x64",
        "--level",
        "2",
        "--methods",
        "linear",
        "--no-flip",
        "--out",
        s(&e),
    ]);
    let r = report(&e);
    assert!(r["flip"].is_null());
    assert!(r["methods"]["linear"].get("flip").is_none());
    assert!(!e.join("linear_flip.png").exists());
}

#[test]
fn render_reports_flip_and_the_references_noise_floor() {
    let d = run::tmp("flip", "render");
    ok(&[
        "render",
        "--map",
        "builtin:bumps@64x64",
        "--size",
        "48x32",
        "--spp",
        "16",
        "--footprint-spp",
        "8",
        "--methods",
        "linear,toksvig,vmf",
        "--out",
        s(&d),
    ]);
    let r = report(&d);
    check_methods(&d, &r, (48, 32));
    let n = &r["flip"]["reference_noise"];
    let floor = n["halves_mean"].as_f64().unwrap_or(f64::NAN);
    assert!((0.0..=1.0).contains(&floor), "halves' FLIP {floor}");
    assert!(floor > 0.0, "16 spp halves differ");
    assert_eq!(n["spp_each"].as_u64(), Some(8));
    let counted = 48 * 32 - r["horizon_pixels"].as_u64().unwrap();
    assert_eq!(r["flip"]["pixels"].as_u64(), Some(counted));
}
