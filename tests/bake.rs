//! `bake` files: the levels written (level 0 left out by default, --from-level), 16-bit
//! floats to f16 rounding, every compression read back exactly, inputs never overwritten.

use ndfscope_core::export::read_exr_layers;
use ndfscope_core::pyramid::{level_count, level_size};
use std::path::{Path, PathBuf};

#[path = "support/run.rs"]
mod run;
use run::{bin, fails, ok, s};

fn tmp(name: &str) -> PathBuf {
    run::tmp("bake", name)
}

const MAP: &str = "builtin:bumps@40x24";

/// The library's bake of `method` (SH order 3) over MAP, every level.
fn library_bake(method: &str) -> ndfscope_core::methods::Baked {
    let settings =
        ndfscope_core::methods::MethodSettings::with(&ndfscope_core::methods::sh::SH_ORDER, 3);
    let e = ndfscope_core::methods::by_id(method).unwrap();
    let surface = ndfscope_core::map::open(MAP, &Default::default()).unwrap();
    ndfscope_core::render::Prepared::new(surface).bake(e.build(&settings), &|_| {})
}

/// Layers of a bake file against the library's bake: names level<k> for the levels
/// `from..`, sizes, channel names, and each value equal to `round(v)`.
fn check_bake_file(path: &Path, method: &str, from: usize, round: impl Fn(f32) -> f32) {
    let baked = library_bake(method);
    let names = baked.method.channel_names();
    let layers = read_exr_layers(path).unwrap();
    let levels: Vec<usize> = (from..level_count(40, 24)).collect();
    assert_eq!(layers.len(), levels.len(), "{method} from {from}");
    for ((name, planes, chans), &k) in layers.iter().zip(&levels) {
        assert_eq!(name, &format!("level{k:02}"));
        assert_eq!((planes.width, planes.height), level_size(40, 24, k));
        assert_eq!(chans.len(), names.len());
        let lvl = baked.level(k);
        for (ci, cname) in chans.iter().enumerate() {
            let src = names.iter().position(|n| n == cname).unwrap();
            for t in 0..planes.len_texels() {
                let want = round(lvl.data[t * lvl.channels + src]);
                let got = planes.data[t * chans.len() + ci];
                assert_eq!(got, want, "{method} level {k} {cname} texel {t}");
            }
        }
    }
}

/// By default the file leaves out level 0; --from-level picks the first level; every
/// compression reads back exactly in 32-bit floats.
#[test]
fn bake_levels_and_compressions() {
    let d = tmp("bake-levels");
    for (from, compression) in [
        (None, "piz"),
        (Some("0"), "none"),
        (Some("3"), "rle"),
        (Some("1"), "zip"),
    ] {
        let f = d.join(format!("sh-{compression}.exr"));
        let mut args = vec!["bake", "--map", MAP, "--method", "sh", "--sh-order", "3"];
        args.extend(["--compression", compression, "--out", s(&f)]);
        if let Some(k) = from {
            args.extend(["--from-level", k]);
        }
        let out = ok(&args);
        let first: usize = from.map_or(1, |k| k.parse().unwrap());
        assert!(out.contains(&format!("levels {first}..=5")), "{out}");
        check_bake_file(&f, "sh", first, |v| v);
    }
    // Level 5 is the 1x1 level and the last one; 6 does not exist.
    let f = d.join("top.exr");
    ok(&[
        "bake",
        "--map",
        MAP,
        "--method",
        "linear",
        "--from-level",
        "5",
        "--out",
        s(&f),
    ]);
    check_bake_file(&f, "linear", 5, |v| v);
    fails(
        &[
            "bake",
            "--map",
            MAP,
            "--method",
            "linear",
            "--from-level",
            "6",
            "--out",
            s(&f),
        ],
        "--from-level 6",
    );
    // A value outside the list is clap's refusal, as for every command's listed flags.
    let out = bin()
        .args([
            "bake",
            "--map",
            MAP,
            "--method",
            "linear",
            "--compression",
            "lzw",
            "--out",
            s(&f),
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("'lzw'"));
}

/// --half: 16-bit float channels (so said the file's header), each value the bake's
/// rounded to the nearest f16 (the conversion is exact rounding, so equality holds;
/// in f16's normal range, |v| >= 2^-14, that is within 2^-11 relative, checked too).
#[test]
fn bake_half_round_trips_to_f16_rounding() {
    use exr::prelude::f16;
    let d = tmp("bake-half");
    for method in ["sh", "vmf", "toksvig"] {
        for from in ["0", "2"] {
            let f = d.join(format!("{method}-{from}.exr"));
            ok(&[
                "bake",
                "--map",
                MAP,
                "--method",
                method,
                "--sh-order",
                "3",
                "--half",
                "--from-level",
                from,
                "--out",
                s(&f),
            ]);
            check_bake_file(&f, method, from.parse().unwrap(), |v| {
                let h = f16::from_f32(v).to_f32();
                // f16's smallest normal value is 2^-14.
                if h.abs() >= 2f32.powi(-14) && h.is_finite() {
                    assert!((h - v).abs() <= v.abs() * 2f32.powi(-11), "{v} -> {h}");
                }
                h
            });
            let meta = exr::meta::MetaData::read_from_file(&f, true).unwrap();
            for h in &meta.headers {
                for c in &h.channels.list {
                    assert_eq!(c.sample_type, exr::meta::attribute::SampleType::F16);
                }
            }
        }
    }
}

/// A method whose parameters a 16-bit float cannot hold (vmf-aniso's packed weight and
/// angle, integers up to 2^24) refuses --half with a message naming it, and writes no
/// file; its 32-bit bake reads back exactly.
#[test]
fn bake_half_is_refused_where_f16_cannot_hold_the_parameters() {
    let d = tmp("bake-half-refused");
    let mut refused = 0;
    for e in ndfscope_core::methods::METHODS {
        if e.build(&Default::default()).half_floats_hold_it() {
            continue;
        }
        refused += 1;
        let f = d.join(format!("{}.exr", e.id()));
        let args = ["bake", "--map", MAP, "--method", e.id(), "--out", s(&f)];
        let msg = fails(&[&args[..], &["--half"][..]].concat(), e.id());
        assert!(msg.contains("--half"), "{msg}");
        assert!(!f.exists(), "{}: a file was written", e.id());
        ok(&args);
        check_bake_file(&f, e.id(), 1, |v| v);
    }
    assert!(refused >= 1);
}

#[test]
fn bake_never_overwrites_its_input() {
    let d = tmp("bake-input");
    let input = d.join("in.exr");
    ndfscope_core::export::write_exr_rgb(&input, &ndfscope_core::planes::Planes::new(4, 4, 3))
        .unwrap();
    let before = std::fs::read(&input).unwrap();
    fails(
        &[
            "bake",
            "--map",
            s(&input),
            "--method",
            "linear",
            "--half",
            "--out",
            s(&input),
        ],
        "in.exr",
    );
    assert_eq!(std::fs::read(&input).unwrap(), before);
}

/// The bake guesses the green convention from the data while it works and says so on
/// stderr when the map was read as the other one: an OpenGL map (made here from a
/// height field, y up) baked with --dx gets the note, baked without it none.
#[test]
fn bake_notes_a_map_read_with_the_other_convention() {
    let d = tmp("bake-convention");
    let (w, h) = (64u32, 64u32);
    // h = sin(x/5) sin(r/7), rows r down: dh/dy = -dh/dr for y up (OpenGL).
    let img = image::RgbImage::from_fn(w, h, |x, r| {
        let (x, r) = (x as f32, r as f32);
        let hx = (x / 5.0).cos() / 5.0 * (r / 7.0).sin();
        let hy = -((x / 5.0).sin() * (r / 7.0).cos() / 7.0);
        let n = glam::Vec3::new(-hx, -hy, 1.0).normalize();
        let c = |v: f32| ((v * 0.5 + 0.5) * 255.0).round() as u8;
        image::Rgb([c(n.x), c(n.y), c(n.z)])
    });
    let map = d.join("gl.png");
    img.save(&map).unwrap();
    for (dx, note) in [
        (false, None),
        (true, Some("the data look like the OpenGl convention")),
    ] {
        let out = d.join(format!("linear-{dx}.exr"));
        let mut args = vec![
            "bake",
            "--map",
            s(&map),
            "--method",
            "linear",
            "--out",
            s(&out),
        ];
        if dx {
            args.push("--dx");
        }
        let run = bin().args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&run.stderr);
        assert!(run.status.success(), "{args:?}: {err}");
        assert!(out.is_file());
        match note {
            None => assert!(!err.contains("note:"), "{args:?}: {err}"),
            Some(n) => {
                let line = err
                    .lines()
                    .find(|l| l.starts_with("note:"))
                    .unwrap_or_default();
                assert!(
                    line.contains(n) && line.contains("drop --dx"),
                    "{args:?}: {err}"
                );
                assert!(line.contains("gl.png"), "the note names the file: {line}");
            }
        }
    }
}
