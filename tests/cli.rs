//! The command line end to end: built-in maps, the real maps shipped in assets/maps and
//! those only in ../shared/maps, and bad inputs (each refused with a non-zero exit and
//! one line naming the file).
//!
//! (Over 800 lines on purpose: every command's end-to-end tests in one binary; a second
//! test file would be a second binary linked against the whole app, which costs the
//! 2-core CI more than a long file costs its reader. Each test runs the real binary.)

use ndfscope_core::export::read_exr_layers;
use ndfscope_core::methods::METHODS;
use serde_json::Value;
use std::path::{Path, PathBuf};

#[path = "support/run.rs"]
mod run;
use run::{bin, fails, ok};

fn tmp(name: &str) -> PathBuf {
    run::tmp("cli", name)
}

/// A map shipped in assets/maps (always there).
fn asset(file: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/maps")
        .join(file)
}

/// A map only the team's ../shared/maps holds; None (the test recorded as skipped) when
/// that folder is absent.
fn shared(file: &str) -> Option<PathBuf> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/maps")
        .join(file);
    if p.exists() {
        Some(p)
    } else {
        ndfscope_core::skip::skip(&format!(
            "{file} is not shipped in assets/maps and ../shared/maps is absent"
        ));
        None
    }
}

fn report(dir: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap()
}

/// The radiance image of an EXR the commands write (channels B, G, R in the file).
fn read_radiance(path: &Path) -> ndfscope_core::planes::Planes {
    let layers = read_exr_layers(path).unwrap();
    let (names, img) = (&layers[0].2, &layers[0].1);
    assert_eq!(names, &["B", "G", "R"], "{}", path.display());
    let mut out = ndfscope_core::planes::Planes::new(img.width, img.height, 3);
    for (o, i) in out.data.chunks_mut(3).zip(img.data.chunks(3)) {
        o.copy_from_slice(&[i[2], i[1], i[0]]);
    }
    out
}

/// Every method's figures in report.json are the metrics of its EXR against the
/// reference's EXR. The files hold the same f32 values the command measured, and the
/// metrics are computed by the same function, so they agree to the printing of f64 in
/// JSON: relative 1e-9 (a figure from another image, level or method would be off by far
/// more).
fn assert_report_matches_files(out: &Path, reference: &str, r: &Value) {
    let gt = read_radiance(&out.join(format!("{reference}.exr")));
    let methods = r["methods"].as_object().unwrap();
    assert!(!methods.is_empty());
    for (id, m) in methods {
        let img = read_radiance(&out.join(format!("{id}.exr")));
        let want = ndfscope_core::measure::metrics::compare(&gt, &img);
        for (k, w) in [
            ("rmse", want.rmse),
            ("rel_rmse", want.rel_rmse),
            ("peak_rmse", want.peak_rmse),
            ("mean_ratio", want.mean_ratio),
        ] {
            let got = m[k].as_f64().unwrap();
            assert!(
                (got - w as f64).abs() <= 1e-9 * (w as f64).abs().max(1e-12),
                "{id} {k}: report {got}, files {w}"
            );
        }
    }
}

#[test]
fn compare_writes_the_contract() {
    let out = tmp("compare");
    let o = out.to_str().unwrap();
    ok(&[
        "compare",
        "--map",
        "builtin:tiles@96x64",
        "--level",
        "2",
        "--alpha",
        "32",
        "--light",
        "0.2,0.3,0.9",
        "--view=-0.5,0.3,0.8",
        "--kd",
        "0.3",
        "--out",
        o,
    ]);
    let r = report(&out);
    for e in METHODS {
        let m = &r["methods"][e.id()];
        for k in ["rmse", "rel_rmse", "peak_rmse", "mean_ratio", "seconds"] {
            assert!(m[k].is_number(), "{} {k}: {m}", e.id());
        }
        let layers = read_exr_layers(&out.join(format!("{}.exr", e.id()))).unwrap();
        assert_eq!((layers[0].1.width, layers[0].1.height), (24, 16));
        for f in [format!("{}.png", e.id()), format!("{}_error.png", e.id())] {
            assert!(out.join(&f).exists(), "{f}");
        }
    }
    assert!(out.join("side_by_side.png").exists() && out.join("ground_truth.png").exists());
    assert_report_matches_files(&out, "ground_truth", &r);
    // The EXR holds the value I of MATH.md: the library's ground truth, exactly.
    let gt = read_exr_layers(&out.join("ground_truth.exr")).unwrap();
    let (names, img) = (&gt[0].2, &gt[0].1);
    assert_eq!(names, &["B", "G", "R"]);
    let s = ndfscope_core::lobes::Shading {
        alpha: 32.0,
        light: glam::Vec3::new(0.2, 0.3, 0.9),
        view: glam::Vec3::new(-0.5, 0.3, 0.8),
        kd: 0.3,
        ks: 1.0,
        ..Default::default()
    };
    let surface = ndfscope_core::map::open("builtin:tiles@96x64", &Default::default()).unwrap();
    let p = ndfscope_core::render::Prepared::new(surface);
    let want = ndfscope_core::render::ground_truth_texel_aligned(&p, &s, 2);
    for (i, t) in want.data.chunks(3).enumerate() {
        // File channels are sorted B, G, R.
        let got = [img.data[i * 3 + 2], img.data[i * 3 + 1], img.data[i * 3]];
        assert_eq!(got, [t[0], t[1], t[2]]);
    }
    // Negative vectors parse with a space too.
    ok(&[
        "compare",
        "--map",
        "builtin:bumps@16x16",
        "--view",
        "-0.5,0.3,0.8",
        "--methods",
        METHODS[0].id(),
        "--out",
        o,
    ]);
}

/// `compare` on a real map at level 6: every method in the report, the figures those of
/// the files.
fn compare_real_map(path: &Path, extra: &[&str], color: Option<&Path>) {
    let file = path.file_name().unwrap().to_string_lossy().to_string();
    let out = tmp(&format!("real-{file}"));
    let mut args = vec![
        "compare",
        "--map",
        path.to_str().unwrap(),
        "--level",
        "6",
        "--alpha",
        "48",
        "--kd",
        "0.5",
    ];
    args.extend_from_slice(extra);
    if let Some(c) = color {
        args.extend_from_slice(&["--color", c.to_str().unwrap()]);
    }
    args.extend_from_slice(&["--out", out.to_str().unwrap()]);
    ok(&args);
    let r = report(&out);
    assert_eq!(
        r["methods"].as_object().unwrap().len(),
        METHODS.len(),
        "{file}"
    );
    assert_report_matches_files(&out, "ground_truth", &r);
}

/// A shipped 2k map at a quarter of its size (triangle filter), written again in its own
/// format: the same decoder, convention and colour-map path at a sixteenth of the work
/// (every method at level 6 of a 2k map, fit's search above all, takes a minute in the
/// test build; the 2k MaterialX map itself is read whole by
/// `info_reports_conventions_and_repairs`).
fn quarter(file: &str, dir: &Path) -> PathBuf {
    let img = image::open(asset(file)).unwrap().to_rgb8();
    let (w, h) = (img.width() / 4, img.height() / 4);
    let small = image::imageops::resize(&img, w, h, image::imageops::FilterType::Triangle);
    let out = dir.join(file);
    small.save(&out).unwrap();
    out
}

#[test]
fn compare_every_shipped_map() {
    let d = tmp("quarter");
    compare_real_map(
        &quarter("khronos_NormalTangentTest_normal.png", &d),
        &[],
        None,
    );
    compare_real_map(
        &quarter("materialx_brick_normal_2k.jpg", &d),
        &["--dx"],
        Some(&quarter("materialx_brick_base_gray_2k.jpg", &d)),
    );
    compare_real_map(&asset("adsk_bricks_10_normal_256.exr"), &[], None);
    compare_real_map(
        &asset("adsk_bricks_10_height_256.exr"),
        &["--height", "4"],
        None,
    );
}

#[test]
fn compare_every_shared_only_map() {
    let cases: &[(&str, &[&str])] = &[
        ("bevy_ScratchedGold_normal.png", &["--dx"]),
        ("polyhaven_wood_cabinet_worn_long_nor_gl_1k.png", &[]),
        (
            "polyhaven_wood_cabinet_worn_long_disp_1k.png",
            &["--height", "8"],
        ),
    ];
    for (file, extra) in cases {
        let Some(path) = shared(file) else { return };
        compare_real_map(&path, extra, None);
    }
}

#[test]
fn info_reports_conventions_and_repairs() {
    let p = asset("materialx_brick_normal_2k.jpg");
    let v: Value =
        serde_json::from_str(&ok(&["info", "--map", p.to_str().unwrap(), "--json"])).unwrap();
    assert_eq!(v["width"], 2048);
    assert_eq!(v["convention_guess"], "directx");
    let text = ok(&["info", "--list"]);
    for e in METHODS {
        assert!(text.contains(e.id()));
    }
    // A float EXR with NaN texels: repaired and counted, not refused.
    let d = tmp("nan");
    let f = d.join("nan.exr");
    let mut planes = ndfscope_core::planes::Planes::new(4, 4, 3);
    for (i, t) in planes.data.chunks_mut(3).enumerate() {
        t.copy_from_slice(&if i % 5 == 0 {
            [f32::NAN, 0.5, 1.0]
        } else {
            [0.5, 0.5, 1.0]
        });
    }
    ndfscope_core::export::write_exr_rgb(&f, &planes).unwrap();
    let v: Value =
        serde_json::from_str(&ok(&["info", "--map", f.to_str().unwrap(), "--json"])).unwrap();
    assert_eq!(v["repaired_invalid"], 4);
    ok(&[
        "compare",
        "--map",
        f.to_str().unwrap(),
        "--level",
        "1",
        "--out",
        d.join("o").to_str().unwrap(),
    ]);
}

/// `info` on the 16-bit, non-square map that only the shared folder has.
#[test]
fn info_on_a_shared_only_map() {
    let Some(p) = shared("polyhaven_wood_cabinet_worn_long_nor_gl_1k.png") else {
        return;
    };
    let v: Value =
        serde_json::from_str(&ok(&["info", "--map", p.to_str().unwrap(), "--json"])).unwrap();
    assert_eq!(
        (
            v["width"].as_u64(),
            v["height"].as_u64(),
            v["bit_depth"].as_u64()
        ),
        (Some(1024), Some(512), Some(16))
    );
    assert_eq!(v["convention_guess"], "opengl");
}

#[test]
fn bad_inputs_are_refused_with_the_file_named() {
    let d = tmp("bad");
    let o = d.join("out");
    let o = o.to_str().unwrap();
    let write = |name: &str, bytes: &[u8]| -> String {
        let p = d.join(name);
        std::fs::write(&p, bytes).unwrap();
        p.to_str().unwrap().to_string()
    };
    let empty = write("empty.png", b"");
    fails(&["compare", "--map", &empty, "--out", o], "empty.png");
    // A real PNG cut in half.
    let mut png = Vec::new();
    {
        use image::ImageEncoder;
        let px: Vec<u8> = (0..64 * 64 * 3).map(|i| (i * 7 % 251) as u8).collect();
        image::codecs::png::PngEncoder::new(&mut png)
            .write_image(&px, 64, 64, image::ExtendedColorType::Rgb8)
            .unwrap();
    }
    let truncated = write("truncated.png", &png[..png.len() / 2]);
    fails(
        &["compare", "--map", &truncated, "--out", o],
        "truncated.png",
    );
    let mut rng = ndfscope_core::render::Rng::new(1);
    let noise: Vec<u8> = (0..4096).map(|_| rng.next_u64() as u8).collect();
    let random = write("random.png", &noise);
    fails(&["compare", "--map", &random, "--out", o], "random.png");
    let text = write("notes.txt", b"this is not an image\n");
    fails(&["compare", "--map", &text, "--out", o], "notes.txt");
    fails(
        &["info", "--map", &d.join("missing.png").to_string_lossy()],
        "missing.png",
    );
    // A header claiming 100000 x 100000 texels: refused before allocating.
    let mut huge = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut ihdr = b"IHDR".to_vec();
    ihdr.extend_from_slice(&100_000u32.to_be_bytes());
    ihdr.extend_from_slice(&100_000u32.to_be_bytes());
    ihdr.extend_from_slice(&[8, 2, 0, 0, 0]);
    huge.extend_from_slice(&13u32.to_be_bytes());
    huge.extend_from_slice(&ihdr);
    huge.extend_from_slice(&crc32(&ihdr).to_be_bytes());
    let huge = write("huge.png", &huge);
    fails(&["compare", "--map", &huge, "--out", o], "huge.png");
    // A 1x1 image works (one level).
    let mut one = Vec::new();
    {
        use image::ImageEncoder;
        image::codecs::png::PngEncoder::new(&mut one)
            .write_image(&[128, 140, 250], 1, 1, image::ExtendedColorType::Rgb8)
            .unwrap();
    }
    let one = write("one.png", &one);
    ok(&["compare", "--map", &one, "--level", "0", "--out", o]);
    fails(
        &["compare", "--map", &one, "--level", "1", "--out", o],
        "level 1",
    );
    // Other bad arguments.
    fails(
        &["compare", "--map", "builtin:nosuch", "--out", o],
        "nosuch",
    );
    fails(
        &[
            "compare",
            "--map",
            "builtin:bumps@8x8",
            "--methods",
            "linear,bogus",
            "--out",
            o,
        ],
        "bogus",
    );
    fails(
        &[
            "compare",
            "--map",
            "builtin:bumps@8x8",
            "--sh-order",
            "13",
            "--out",
            o,
        ],
        "13",
    );
    fails(
        &[
            "compare",
            "--map",
            "builtin:bumps@8x8",
            "--alpha",
            "-3",
            "--out",
            o,
        ],
        "alpha",
    );
    // An input file is never overwritten.
    let input = write("in.exr", b"");
    ndfscope_core::export::write_exr_rgb(
        Path::new(&input),
        &ndfscope_core::planes::Planes::new(2, 2, 3),
    )
    .unwrap();
    let before = std::fs::read(&input).unwrap();
    fails(
        &[
            "bake",
            "--map",
            &input,
            "--method",
            METHODS[0].id(),
            "--out",
            &input,
        ],
        "in.exr",
    );
    assert_eq!(std::fs::read(&input).unwrap(), before);
}

fn crc32(data: &[u8]) -> u32 {
    let mut c = 0xFFFF_FFFFu32;
    for &b in data {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xEDB8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
    }
    !c
}

#[test]
fn bake_writes_every_level_and_channel() {
    let d = tmp("bake");
    for e in METHODS {
        let f = d.join(format!("{}.exr", e.id()));
        ok(&[
            "bake",
            "--map",
            "builtin:bumps@40x24",
            "--method",
            e.id(),
            "--sh-order",
            "3",
            "--from-level",
            "0",
            "--out",
            f.to_str().unwrap(),
        ]);
        let layers = read_exr_layers(&f).unwrap();
        let settings =
            ndfscope_core::methods::MethodSettings::with(&ndfscope_core::methods::sh::SH_ORDER, 3);
        let method = (e.make)(&settings);
        assert_eq!(
            layers.len(),
            ndfscope_core::pyramid::level_count(40, 24),
            "{}",
            e.id()
        );
        let surface = ndfscope_core::map::open("builtin:bumps@40x24", &Default::default()).unwrap();
        let p = ndfscope_core::render::Prepared::new(surface);
        let baked = p.bake(method.clone(), &|_| {});
        let names = method.channel_names();
        for (k, (name, planes, chans)) in layers.iter().enumerate() {
            assert_eq!(name, &format!("level{k:02}"));
            assert_eq!(
                (planes.width, planes.height),
                ndfscope_core::pyramid::level_size(40, 24, k)
            );
            assert_eq!(chans.len(), method.channels());
            // Values equal the library's, channel by channel (file order is sorted by name).
            let lvl = baked.level(k);
            for (ci, cname) in chans.iter().enumerate() {
                let src = names.iter().position(|n| n == cname).unwrap();
                for t in 0..planes.len_texels() {
                    assert_eq!(
                        planes.data[t * chans.len() + ci],
                        lvl.data[t * lvl.channels + src]
                    );
                }
            }
        }
    }
}

#[test]
fn render_and_lobe() {
    let d = tmp("render");
    ok(&[
        "render",
        "--map",
        "builtin:scratches@64x64",
        "--size",
        "40x24",
        "--spp",
        "16",
        "--out",
        d.to_str().unwrap(),
    ]);
    let r = report(&d);
    assert_eq!(r["methods"].as_object().unwrap().len(), METHODS.len());
    assert!(d.join("supersampled.exr").exists());
    let l = tmp("lobe");
    let text = ok(&[
        "lobe",
        "--map",
        "builtin:vgrooves@64x64",
        "--level",
        "2",
        "--texel",
        "3,4",
        "--grid",
        "16",
        "--out",
        l.to_str().unwrap(),
    ]);
    assert!(text.contains("normals"));
    let v: Value =
        serde_json::from_str(&std::fs::read_to_string(l.join("lobe.json")).unwrap()).unwrap();
    assert_eq!(v["footprint_count"], 16);
    assert_eq!(v["methods"].as_array().unwrap().len(), METHODS.len());
    assert_eq!(v["histogram"].as_array().unwrap().len(), 256);
    for f in ["ndf_row.png", "lobe_row.png", "ndf_footprint.png"] {
        assert!(l.join(f).exists());
    }
    fails(
        &[
            "lobe",
            "--map",
            "builtin:vgrooves@64x64",
            "--level",
            "2",
            "--texel",
            "16,0",
            "--out",
            l.to_str().unwrap(),
        ],
        "16,0",
    );
}

/// The lookups and pixel filters on the CPU renderer, and `render --renderer gpu`: the
/// adapter and the clock in report.json, supersampling's curve timed on the GPU (N = 1
/// to 16 below the reference's 32 spp), every method's pane timed, the hardware lookup's
/// departure from the software rule for parameters that filter linearly (not vmf's);
/// and the combinations that cannot be are refused (a motion render is the CPU's).
#[test]
fn render_lookups_and_the_gpu_renderer() {
    let base = |d: &Path| {
        vec![
            "render".to_string(),
            "--map".into(),
            "builtin:bumps@64x64".into(),
            "--size".into(),
            "48x32".into(),
            "--spp".into(),
            "32".into(),
            "--footprint-spp".into(),
            "32".into(),
            "--methods".into(),
            "linear,vmf".into(),
            "--aniso".into(),
            "16".into(),
            "--out".into(),
            d.to_str().unwrap().into(),
        ]
    };
    let args = |v: &[String], extra: &[&str]| -> Vec<String> {
        v.iter()
            .cloned()
            .chain(extra.iter().map(|s| s.to_string()))
            .collect()
    };
    let run = |v: Vec<String>| ok(&v.iter().map(String::as_str).collect::<Vec<_>>());
    let d = tmp("render-ewa");
    run(args(
        &base(&d),
        &["--lookup", "ewa", "--pixel-filter", "gaussian"],
    ));
    let r = report(&d);
    assert_eq!(r["lookup"], "ewa");
    assert_eq!(r["pixel_filter"], "gaussian");
    assert_eq!(r["camera"]["lookup"], "ewa");
    assert!(r["footprint"]["rel_rmse"].as_f64().unwrap().is_finite());
    let no =
        |v: Vec<String>, what: &str| fails(&v.iter().map(String::as_str).collect::<Vec<_>>(), what);
    no(args(&base(&d), &["--lookup", "hardware"]), "--renderer gpu");
    no(
        args(&base(&d), &["--renderer", "gpu", "--path", "pan"]),
        "drop --renderer gpu",
    );
    let skip = std::env::var("NDFSCOPE_SKIP_GPU").is_ok_and(|v| v == "1");
    if let Err(e) = ndfscope_gpu::GpuContext::headless() {
        assert!(
            skip,
            "{e} (set NDFSCOPE_SKIP_GPU=1 to skip the GPU renderer)"
        );
        ndfscope_core::skip::skip(&format!("no Vulkan device for render --renderer gpu: {e}"));
        return;
    }
    let g = tmp("render-gpu");
    run(args(
        &base(&g),
        &["--renderer", "gpu", "--lookup", "hardware"],
    ));
    let r = report(&g);
    assert_eq!(r["renderer"], "gpu");
    assert!(!r["gpu"]["adapter"].as_str().unwrap().is_empty());
    assert!(r["gpu"]["software_rasteriser_on_the_cpu"].is_boolean());
    assert!(
        r["clock"].as_str().unwrap().contains("time")
            || r["clock"].as_str().unwrap().contains("timestamp")
    );
    let curve = r["supersampling"].as_array().unwrap();
    let spp: Vec<u64> = curve.iter().map(|c| c["spp"].as_u64().unwrap()).collect();
    assert_eq!(spp, [1, 2, 4, 8, 16]);
    for c in curve {
        assert!(c["seconds"].as_f64().unwrap() > 0.0 && c["rel_rmse"].as_f64().unwrap() > 0.0);
    }
    let m = &r["methods"];
    for id in ["linear", "vmf"] {
        assert!(m[id]["render_seconds"].as_f64().unwrap() > 0.0, "{id}");
        assert!(m[id]["gpu"]["time"]["runs"].as_u64().unwrap() >= 3, "{id}");
        assert!(m[id]["rel_rmse"].as_f64().unwrap().is_finite(), "{id}");
    }
    let dep = m["linear"]["gpu"]["rule_rel_rmse"].as_f64().unwrap();
    assert!(dep.is_finite() && dep >= 0.0);
    assert!(m["vmf"]["gpu"]["rule_rel_rmse"].is_null());
}

/// `render --renderer gpu --shadows` and `--renderer gpu --env builtin:sky` on a tiny map:
/// the GPU draws supersampling's curve and every method's pane lit as the CPU's are (the
/// panes' visibility method on every method, or the environment read as each method
/// declares), so report.json has the same blocks as the CPU's render of the same options
/// (the shadows' figures and the references are the CPU's, the same numbers; the
/// methods' figures within a percent of relative RMSE of the CPU's), timed on the GPU.
#[test]
fn render_on_the_gpu_with_shadows_and_under_an_environment() {
    let skip = std::env::var("NDFSCOPE_SKIP_GPU").is_ok_and(|v| v == "1");
    if let Err(e) = ndfscope_gpu::GpuContext::headless() {
        assert!(
            skip,
            "{e} (set NDFSCOPE_SKIP_GPU=1 to skip the GPU renderer)"
        );
        ndfscope_core::skip::skip(&format!(
            "no Vulkan device for render --renderer gpu --shadows / --env: {e}"
        ));
        return;
    }
    let base = [
        "render",
        "--map",
        "builtin:bumps@32x32",
        "--size",
        "24x16",
        "--spp",
        "8",
        "--footprint-spp",
        "8",
        "--methods",
        "linear,vmf",
        "--kd",
        "0.5",
    ];
    let lights: [(&str, &[&str]); 2] = [
        ("shadows", &["--shadows", "--light", "0.8,0.2,0.5"]),
        (
            "environment",
            &["--env", "builtin:sky", "--env-size", "8x4"],
        ),
    ];
    for (block, light) in lights {
        let reports: Vec<Value> = ["cpu", "gpu"]
            .iter()
            .map(|renderer| {
                let d = tmp(&format!("render-{renderer}-{block}"));
                let mut v: Vec<&str> = base.to_vec();
                v.extend(light);
                v.extend(["--renderer", renderer, "--out", d.to_str().unwrap()]);
                ok(&v);
                assert!(d.join("supersampled.exr").is_file(), "{renderer} {block}");
                report(&d)
            })
            .collect();
        let (cpu, gpu) = (&reports[0], &reports[1]);
        assert_eq!(gpu["renderer"], "gpu");
        assert!(!gpu["gpu"]["adapter"].as_str().unwrap().is_empty());
        let spp: Vec<u64> = gpu["supersampling"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["spp"].as_u64().unwrap())
            .collect();
        assert_eq!(spp, [1, 2, 4], "{block}");
        // The block of the light, as the CPU's render writes it.
        let (c, g) = (&cpu[block], &gpu[block]);
        assert!(g.is_object(), "{block}: {gpu}");
        match block {
            "shadows" => {
                assert_eq!(g["panes_visibility"], c["panes_visibility"]);
                assert_eq!(g["lit_fraction"], c["lit_fraction"]);
                assert_eq!(g["independence_floor"], c["independence_floor"]);
                assert_eq!(
                    g["methods"].as_object().unwrap().len(),
                    c["methods"].as_object().unwrap().len()
                );
            }
            _ => {
                assert_eq!(g["size"], serde_json::json!([8, 4]));
                assert_eq!(g["source"], c["source"]);
            }
        }
        // The same reference; every method drawn and timed on the GPU, its figures the
        // CPU's.
        assert_eq!(gpu["reference"]["spp"], cpu["reference"]["spp"]);
        assert_eq!(
            gpu["reference"]["rel_std_error"],
            cpu["reference"]["rel_std_error"]
        );
        for id in ["linear", "vmf"] {
            let (mg, mc) = (&gpu["methods"][id], &cpu["methods"][id]);
            assert!(mg["render_seconds"].as_f64().unwrap() > 0.0, "{block} {id}");
            assert!(
                mg["gpu"]["time"]["runs"].as_u64().unwrap() >= 1,
                "{block} {id}"
            );
            let (eg, ec) = (
                mg["rel_rmse_raw"].as_f64().unwrap(),
                mc["rel_rmse_raw"].as_f64().unwrap(),
            );
            assert!((eg - ec).abs() < 0.01, "{block} {id}: GPU {eg}, CPU {ec}");
        }
    }
}

/// `ndfscope MAP` opens MAP in the app: the positional map parses (without a display the
/// app says so in one line and exits 2, rather than clap refusing the argument), and a
/// subcommand still takes precedence.
#[test]
fn a_map_argument_opens_the_app() {
    let out = bin()
        .arg("assets/maps/adsk_bricks_10_normal_256.exr")
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("no display"), "{err}");
    assert!(!err.contains("unexpected argument"), "{err}");
    ok(&["info", "--list"]);
}

/// A map with colour: report.json's colour block (the independent floor, the library's
/// exactly) and the covariance heatmap; none without colour. `--env`: the environment
/// block and the quadrature truth of that environment, turned and resampled as asked;
/// a bad environment and shadows under an environment are refused.
#[test]
fn compare_colour_and_environment() {
    use ndfscope_core::lighting::{Environment, Lighting};
    use ndfscope_core::render::Prepared;
    use ndfscope_core::render::ground_truth_env_texel_aligned;
    let out = tmp("colour");
    let o = out.to_str().unwrap();
    ok(&[
        "compare",
        "--map",
        "builtin:tiles@64x64",
        "--kd",
        "1",
        "--level",
        "2",
        "--vmf-lobes",
        "2",
        "--out",
        o,
    ]);
    let r = report(&out);
    let c = &r["color"];
    assert!(
        c["independent_floor"]["rel_rmse"].as_f64().unwrap() > 1e-3,
        "{c}"
    );
    let carriers = c["carriers"].as_array().unwrap();
    assert_eq!(
        carriers.len(),
        METHODS.iter().filter(|m| m.info.color.is_some()).count()
    );
    // The colour floats of the run's settings: vmf-colour's 3K at K = 2.
    let vc = carriers.iter().find(|m| m["id"] == "vmf-colour").unwrap();
    assert_eq!(vc["color_floats"], 6, "{vc}");
    assert!(out.join("color_covariance.png").exists());
    let floor = read_radiance(&out.join("independent_floor.exr"));
    let surface = ndfscope_core::map::open("builtin:tiles@64x64", &Default::default()).unwrap();
    let p = Prepared::new(surface);
    let s = ndfscope_core::lobes::Shading {
        kd: 1.0,
        ..Default::default()
    };
    let want = ndfscope_core::measure::correlation::independent_floor(&p, &s, 2);
    assert_eq!(floor.data, want.data);
    ok(&["compare", "--map", "builtin:bumps@16x16", "--out", o]);
    assert!(report(&out)["color"].is_null());

    let env_out = tmp("environment");
    let e = env_out.to_str().unwrap();
    ok(&[
        "compare",
        "--map",
        "builtin:tiles@32x32",
        "--env",
        "builtin:sky",
        "--env-rotate",
        "30",
        "--env-size",
        "16x8",
        "--kd",
        "0.5",
        "--level",
        "1",
        "--out",
        e,
    ]);
    let r = report(&env_out);
    let env = &r["environment"];
    assert_eq!(env["size"], serde_json::json!([16, 8]));
    assert!(
        env["source"].as_str().unwrap().contains("builtin:sky"),
        "{env}"
    );
    assert!(env["truth_seconds"].is_number());
    assert_eq!(read_radiance(&env_out.join("environment.exr")).width, 16);
    for m in METHODS {
        assert!(r["methods"][m.id()]["rel_rmse"].is_number(), "{}", m.id());
    }
    let sky = Environment::from_spec("builtin:sky")
        .unwrap()
        .rotated(30.0)
        .resized(16, 8)
        .unwrap();
    let surface = ndfscope_core::map::open("builtin:tiles@32x32", &Default::default()).unwrap();
    let p = Prepared::new(surface);
    let s = ndfscope_core::lobes::Shading {
        kd: 0.5,
        ..Default::default()
    };
    let want = ground_truth_env_texel_aligned(&p, &s, &Lighting::new(&sky, &|_| {}), 1, &|_| {});
    assert_eq!(
        read_radiance(&env_out.join("ground_truth.exr")).data,
        want.data
    );
    let missing = env_out.join("no_such_sky.exr");
    fails(
        &[
            "compare",
            "--map",
            "builtin:tiles@32x32",
            "--env",
            missing.to_str().unwrap(),
            "--out",
            e,
        ],
        "no_such_sky.exr",
    );
    fails(
        &[
            "compare",
            "--map",
            "builtin:tiles@32x32",
            "--env",
            "builtin:sky",
            "--shadows",
            "--out",
            e,
        ],
        "--env",
    );
    // The perspective view under the environment: its reference, figures and block.
    let rd = tmp("render-environment");
    ok(&[
        "render",
        "--map",
        "builtin:bumps@32x32",
        "--env",
        "builtin:sky",
        "--env-size",
        "8x4",
        "--size",
        "24x16",
        "--spp",
        "4",
        "--footprint-spp",
        "4",
        "--out",
        rd.to_str().unwrap(),
    ]);
    let r = report(&rd);
    assert_eq!(r["environment"]["size"], serde_json::json!([8, 4]));
    assert_eq!(r["methods"].as_object().unwrap().len(), METHODS.len());
    assert!(rd.join("environment.png").exists() && rd.join("supersampled.exr").exists());
}
