//! The exported mip chains read back by readers that others wrote and users run, pixel
//! for pixel against the PNG export of the same chains (issue 29's "files every reader
//! reads"):
//! - every DDS export (8 and 16 bits, rgba and rg normals, roughness and ORM, BC4/BC5)
//!   by Pillow's DDS plugin (Debian's python3-pil; tests/py/dds_read.py), every level;
//! - every DDS export by NVIDIA Texture Tools' `nvdecompress` (Debian's libnvtt-bin),
//!   level 0, the one it decodes (it writes level 0 as a TGA);
//! - every KTX2 export by three.js's KTX2Loader under node (tests/js/ktx2_levels.mjs),
//!   every level's mip data.
//!
//! Uncompressed levels must equal the PNG export's to the bit: the same values in the same
//! unsigned-normalised integers (8 or 16 bits), A = the format's 1 where the container
//! adds alpha. KTX2's 16-bit levels hold half floats of the values the 16-bit PNG rounds
//! to 1/65535: each must be the f16 nearest some value that rounds to the PNG's integer
//! (the f16 nearest one end of its rounding interval or between them). BC4/BC5 levels,
//! decoded by the reader, must lie within BC4's own error of the PNG's 8-bit pixels in
//! each 4x4 block: a palette step's half, span / 14, plus half an 8-bit step for the
//! encoder's rounding and one step for the decoder's (readers round the interpolated
//! palette (6 a + b) / 7 differently).
//!
//! A reader that is not installed makes its test a counted skip (.ci/run installs all
//! three: python3-pil, libnvtt-bin, and node with tests/js's three.js).

use ndfscope_core::pyramid::{level_count, level_size};
use ndfscope_core::skip::skip;
use std::path::{Path, PathBuf};
use std::process::Command;

#[path = "support/readers.rs"]
mod readers;
#[path = "support/run.rs"]
mod run;
use run::{ok, s};

const MAP: &str = "builtin:bumps@40x24";
const W: usize = 40;
const H: usize = 24;

fn tmp(name: &str) -> PathBuf {
    run::tmp("readers", name)
}

/// A 16-bit roughness ramp with a checker, so that the roughness chain is not constant.
fn roughness_png(path: &Path) {
    let img = image::ImageBuffer::from_fn(W as u32, H as u32, |x, y| {
        let v =
            0.05 + 0.9 * (x as f32 / W as f32) * if (x / 3 + y / 2) % 2 == 0 { 1.0 } else { 0.5 };
        image::Luma([(v * 65535.0).round() as u16])
    });
    img.save(path).unwrap();
}

fn widen<T: Into<u32>>(v: Vec<T>) -> Vec<u32> {
    v.into_iter().map(Into::into).collect()
}

/// One export: the options that differ between cases.
#[derive(Clone, Copy, Debug)]
struct Case {
    bits: u32,
    rg: bool,
    orm: bool,
    bc: bool,
}

impl Case {
    fn all() -> Vec<Case> {
        let mut v = Vec::new();
        for bits in [8, 16] {
            for rg in [false, true] {
                for orm in [false, true] {
                    v.push(Case {
                        bits,
                        rg,
                        orm,
                        bc: false,
                    });
                }
            }
        }
        v.push(Case {
            bits: 8,
            rg: false,
            orm: false,
            bc: true,
        });
        v
    }
    fn name(self) -> String {
        format!(
            "b{}-{}-{}{}",
            self.bits,
            if self.rg { "rg" } else { "rgba" },
            if self.orm { "orm" } else { "rough" },
            if self.bc { "-bc" } else { "" }
        )
    }
    fn rough_part(self) -> &'static str {
        if self.orm { "orm" } else { "roughness" }
    }
    /// The two files of `container` this case writes under `dir`, normals first, with
    /// (part, channels of the data).
    fn files(self, dir: &Path, ext: &str) -> [(PathBuf, &'static str, usize); 2] {
        let base = dir.join(self.name());
        let nc = if self.bc {
            2
        } else if self.rg {
            2
        } else {
            4
        };
        let rc = if self.orm { 4 } else { 1 };
        [
            (
                PathBuf::from(format!("{}_normal.{ext}", s(&base))),
                "normal",
                nc,
            ),
            (
                PathBuf::from(format!("{}_{}.{ext}", s(&base), self.rough_part())),
                self.rough_part(),
                rc,
            ),
        ]
    }
    fn export(self, dir: &Path, rough: &Path, format: &str) {
        let base = dir.join(self.name());
        let bits = self.bits.to_string();
        let mut args = vec![
            "export",
            "--map",
            MAP,
            "--rule",
            "filament",
            "--roughness-map",
            s(rough),
            "--format",
            format,
            "--bits",
            &bits,
            "--normal-channels",
            if self.rg { "rg" } else { "rgba" },
            "--out",
            s(&base),
        ];
        if self.orm {
            args.push("--orm");
        }
        if self.bc {
            args.push("--bc");
        }
        ok(&args);
    }
}

/// The PNG export's levels of one part, as integers: (width, height, channels, values).
type Levels = Vec<(usize, usize, usize, Vec<u32>)>;

/// `export --format png` of `bits` (rgba normals; ORM or roughness), every level read
/// with the `image` crate.
fn png_levels(dir: &Path, rough: &Path, bits: u32, orm: bool) -> (Levels, Levels) {
    let c = Case {
        bits,
        rg: false,
        orm,
        bc: false,
    };
    c.export(dir, rough, "png");
    let base = dir.join(c.name());
    let read = |part: &str| -> Levels {
        (0..level_count(W, H))
            .map(|k| {
                let p = format!("{}_{part}_{k}.png", s(&base));
                let img = image::open(&p).unwrap_or_else(|e| panic!("{p}: {e}"));
                let (w, h) = (img.width() as usize, img.height() as usize);
                assert_eq!((w, h), level_size(W, H, k), "{p}");
                let ch = img.color().channel_count() as usize;
                // 16-bit PNGs as 16-bit values, 8-bit ones as bytes; grey or RGB.
                let v: Vec<u32> = match (bits, ch) {
                    (8, 1) => widen(img.into_luma8().into_raw()),
                    (8, 3) => widen(img.into_rgb8().into_raw()),
                    (16, 1) => widen(img.into_luma16().into_raw()),
                    (16, 3) => widen(img.into_rgb16().into_raw()),
                    other => panic!("{p}: {other:?}"),
                };
                (w, h, ch, v)
            })
            .collect()
    };
    (read("normal"), read(c.rough_part()))
}

/// An exported file of one case: its path, its name (the case's and the part's), the
/// case, the channels of its data, and the PNG export's levels of the same chain.
struct Exported {
    path: PathBuf,
    name: String,
    case: Case,
    data_c: usize,
    want: Levels,
}

/// Every case exported as `format` under `dir`, each file with the PNG export's levels
/// of its chain (one PNG export per bit depth and roughness layout, for the cases that
/// share it).
fn export_all(dir: &Path, rough: &Path, format: &str) -> Vec<Exported> {
    let mut pngs = std::collections::HashMap::new();
    let mut out = Vec::new();
    for case in Case::all() {
        case.export(dir, rough, format);
        let (normals, roughness) = pngs
            .entry((case.bits, case.orm))
            .or_insert_with(|| png_levels(&dir.join("png"), rough, case.bits, case.orm));
        for (path, part, data_c) in case.files(dir, format) {
            out.push(Exported {
                path,
                name: format!("{}-{part}", case.name()),
                case,
                data_c,
                want: if part == "normal" {
                    normals.clone()
                } else {
                    roughness.clone()
                },
            });
        }
    }
    out
}

/// Where the levels start in a DDS file: after "DDS ", the 124-byte header and, when the
/// pixel format's FourCC is "DX10", the 20-byte DX10 header.
fn dds_data_start(bytes: &[u8]) -> usize {
    let flags = u32::from_le_bytes(bytes[80..84].try_into().unwrap());
    if flags & 0x4 != 0 && &bytes[84..88] == b"DX10" {
        148
    } else {
        128
    }
}

/// Bytes of a level in a chain of `channels` channels of `bits`, or of BC blocks.
fn level_bytes(w: usize, h: usize, channels: usize, bits: u32, bc: bool) -> usize {
    if bc {
        w.div_ceil(4) * h.div_ceil(4) * if channels == 2 { 16 } else { 8 }
    } else {
        w * h * channels * bits as usize / 8
    }
}

/// A reader's level (values of `got_c` channels a texel, integers of `bits`) against the
/// PNG export's (`want_c` channels): the first min(got_c, want_c) channels equal to the
/// bit (within BC's error where `bc`), any further channel the format's 1.
#[allow(clippy::too_many_arguments)]
fn check_level(
    what: &str,
    got: &[u32],
    got_c: usize,
    want: &(usize, usize, usize, Vec<u32>),
    data_c: usize,
    bits: u32,
    bc: bool,
) -> Result<f32, String> {
    let (w, h, want_c, wv) = (want.0, want.1, want.2, &want.3);
    if got.len() != w * h * got_c {
        return Err(format!(
            "{what}: {} values, {w}x{h} of {got_c} channels expected",
            got.len()
        ));
    }
    let one = (1u32 << bits) - 1;
    let shared = data_c.min(want_c);
    let mut worst = 0f32;
    for by in 0..h.div_ceil(4) {
        for bx in 0..w.div_ceil(4) {
            let texels: Vec<(usize, usize)> = (0..16)
                .map(|i| (bx * 4 + i % 4, by * 4 + i / 4))
                .filter(|&(x, y)| x < w && y < h)
                .collect();
            for c in 0..data_c.min(got_c) {
                let vals: Vec<u32> = texels
                    .iter()
                    .map(|&(x, y)| {
                        if c < shared {
                            wv[(y * w + x) * want_c + c]
                        } else {
                            one
                        }
                    })
                    .collect();
                let span = (vals.iter().max().unwrap() - vals.iter().min().unwrap()) as f32;
                let tol = if bc { span / 14.0 + 1.5 } else { 0.0 };
                for (&(x, y), &v) in texels.iter().zip(&vals) {
                    let g = got[(y * w + x) * got_c + c];
                    let e = (g as f32 - v as f32).abs();
                    worst = worst.max(e);
                    if e > tol {
                        return Err(format!(
                            "{what}: texel ({x}, {y}) channel {c} is {g}, the PNG export's \
                             {v} (tolerance {tol})"
                        ));
                    }
                }
            }
        }
    }
    Ok(worst)
}

/// A python3 with Pillow: `python3` on the PATH, else Debian's /usr/bin/python3 (a
/// PATH python from pyenv or a venv may lack Debian's python3-pil).
fn python_with_pillow() -> Option<(String, String)> {
    for py in ["python3", "/usr/bin/python3"] {
        if let Ok(o) = Command::new(py)
            .args(["-c", "import PIL; print(PIL.__version__)"])
            .output()
            && o.status.success()
        {
            return Some((
                py.to_string(),
                String::from_utf8_lossy(&o.stdout).trim().to_string(),
            ));
        }
    }
    None
}

/// Pillow's mode to (channels, bits) of its raw bytes.
fn pillow_layout(mode: &str) -> Option<(usize, u32)> {
    Some(match mode {
        "L" => (1, 8),
        "LA" => (2, 8),
        "RGB" => (3, 8),
        "RGBA" => (4, 8),
        "I;16" | "I;16L" => (1, 16),
        _ => return None,
    })
}

fn to_values(bytes: &[u8], bits: u32) -> Vec<u32> {
    if bits == 8 {
        bytes.iter().map(|&b| u32::from(b)).collect()
    } else {
        bytes
            .chunks_exact(2)
            .map(|b| u32::from(u16::from_le_bytes([b[0], b[1]])))
            .collect()
    }
}

/// Every DDS export, every level, read by Pillow: the PNG export's pixels.
#[test]
fn every_dds_export_reads_back_in_pillow() {
    let Some((py, version)) = python_with_pillow() else {
        return skip("python3 with Pillow is missing (apt-get install python3-pil)");
    };
    let d = tmp("pillow");
    let rough = d.join("rough.png");
    roughness_png(&rough);
    let expect = export_all(&d, &rough, "dds");
    let specs: Vec<serde_json::Value> = expect
        .iter()
        .map(|e| {
            let bytes = std::fs::read(&e.path).unwrap();
            let mut off = dds_data_start(&bytes);
            let levels: Vec<serde_json::Value> = (0..level_count(W, H))
                .map(|k| {
                    let (w, h) = level_size(W, H, k);
                    let n = level_bytes(w, h, e.data_c, e.case.bits, e.case.bc);
                    let v = serde_json::json!({"width": w, "height": h, "offset": off, "bytes": n});
                    off += n;
                    v
                })
                .collect();
            assert_eq!(off, bytes.len(), "{}: levels and size", e.path.display());
            serde_json::json!({"path": s(&e.path), "name": e.name, "levels": levels})
        })
        .collect();
    let spec = d.join("spec.json");
    std::fs::write(&spec, serde_json::to_vec(&specs).unwrap()).unwrap();
    let out_dir = d.join("pillow-out");
    std::fs::create_dir_all(&out_dir).unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/py/dds_read.py");
    let r = readers::run_json(
        Command::new(&py).arg(&script).arg(&spec).arg(&out_dir),
        "tests/py/dds_read.py",
    );
    let files = r["files"].as_array().unwrap();
    assert_eq!(files.len(), expect.len());
    let mut failures = Vec::new();
    let mut limits = 0;
    for (f, e) in files.iter().zip(&expect) {
        let Exported {
            name,
            case: c,
            data_c,
            want,
            ..
        } = e;
        assert_eq!(f["name"].as_str(), Some(name.as_str()));
        let mode = f["mode"].as_str().unwrap_or("");
        let layout = pillow_layout(mode);
        // Pillow has no 16-bit DDS reading (9.4 and 13 alike): it refuses RG16 and RGBA16
        // and reads L16 as 8-bit L. Counted, not compared; a 16-bit mode would be.
        if c.bits == 16 && layout.is_none_or(|l| l.1 != 16) {
            let how = f["error"]
                .as_str()
                .map_or(format!("read as {mode}"), String::from);
            eprintln!("{name}: Pillow {version} cannot read 16-bit DDS ({how})");
            limits += 1;
            continue;
        }
        if let Some(e) = f["error"].as_str() {
            failures.push(format!("{name}: Pillow {version} refused it: {e}"));
            continue;
        }
        let Some((got_c, bits)) = layout else {
            failures.push(format!("{name}: Pillow's mode {mode}"));
            continue;
        };
        if bits != c.bits {
            failures.push(format!(
                "{name}: Pillow reads it as {mode}, {bits} bits, not {}",
                c.bits
            ));
            continue;
        }
        let paths = f["levels"].as_array().unwrap();
        assert_eq!(paths.len(), want.len(), "{name}");
        let mut worst = 0f32;
        for (k, (p, wl)) in paths.iter().zip(want).enumerate() {
            let got = to_values(&std::fs::read(p.as_str().unwrap()).unwrap(), bits);
            match check_level(
                &format!("{name} level {k} (Pillow, {mode})"),
                &got,
                got_c,
                wl,
                *data_c,
                bits,
                c.bc,
            ) {
                Ok(e) => worst = worst.max(e),
                Err(e) => failures.push(e),
            }
        }
        eprintln!("{name}: Pillow {mode}, every level, worst difference {worst}");
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // Every 8-bit and BC file read and compared; the 16-bit ones (8 files) are Pillow's
    // limit.
    assert_eq!(limits, 8, "16-bit files Pillow did not read");
}

/// The f16 `bits` as f64.
fn half_value(bits: u16) -> f64 {
    f64::from(exr::prelude::f16::from_bits(bits).to_f32())
}

/// Whether the half float `h` is the f16 nearest some value that rounds to the 16-bit
/// integer `p` (the interval [(p - 1/2) / 65535, (p + 1/2) / 65535] clamped to [0, 1]):
/// between the f16s nearest the interval's ends, as rounding to nearest is monotone.
fn half_of_unorm16(h: u16, p: u32) -> bool {
    let lo = ((p as f32 - 0.5) / 65535.0).clamp(0.0, 1.0);
    let hi = ((p as f32 + 0.5) / 65535.0).clamp(0.0, 1.0);
    let (a, b) = (
        exr::prelude::f16::from_f32(lo).to_f32(),
        exr::prelude::f16::from_f32(hi).to_f32(),
    );
    let v = half_value(h) as f32;
    a <= v && v <= b
}

/// Every KTX2 export's mip data as three.js's KTX2Loader gives it, every level: the
/// PNG export's pixels (8 bits to the bit; 16 bits, which KTX2 holds as half floats, the
/// f16 of the PNG's value; BC4/BC5 blocks decoded here within BC's error).
#[test]
fn every_ktx2_exports_mip_data_in_three_js_is_the_png_exports() {
    let (js, node) = match readers::three_js() {
        Ok(t) => t,
        Err(why) => return skip(why),
    };
    let d = tmp("three");
    let rough = d.join("rough.png");
    roughness_png(&rough);
    let expect = export_all(&d, &rough, "ktx2");
    let specs: Vec<serde_json::Value> = expect
        .iter()
        .map(|e| serde_json::json!({"path": s(&e.path), "name": e.name}))
        .collect();
    let spec = d.join("spec.json");
    std::fs::write(&spec, serde_json::to_vec(&specs).unwrap()).unwrap();
    let out_dir = d.join("three-out");
    std::fs::create_dir_all(&out_dir).unwrap();
    let r = readers::run_json(
        Command::new("node")
            .arg(js.join("ktx2_levels.mjs"))
            .arg(&spec)
            .arg(&out_dir),
        &format!("tests/js/ktx2_levels.mjs (node {node})"),
    );
    let files = r["files"].as_array().unwrap();
    assert_eq!(files.len(), expect.len());
    let mut failures = Vec::new();
    for (f, e) in files.iter().zip(&expect) {
        let Exported {
            name,
            case: c,
            data_c,
            want,
            ..
        } = e;
        if let Some(e) = f["error"].as_str() {
            failures.push(format!("{name}: three.js {} refused it: {e}", r["three"]));
            continue;
        }
        let levels = f["levels"].as_array().unwrap();
        assert_eq!(levels.len(), want.len(), "{name}: levels");
        let mut worst = 0f32;
        for (k, (l, wl)) in levels.iter().zip(want).enumerate() {
            let (w, h) = (wl.0, wl.1);
            assert_eq!(
                (l["width"].as_u64(), l["height"].as_u64()),
                (Some(w as u64), Some(h as u64)),
                "{name} level {k}"
            );
            let bytes = std::fs::read(l["path"].as_str().unwrap()).unwrap();
            let what = format!("{name} level {k} (three.js {}, {})", f["format"], f["type"]);
            let res = if c.bc {
                let dec = ndfscope_core::export::texture::bc::decode(&bytes, w, h, *data_c);
                let got: Vec<u32> = dec.into_iter().map(u32::from).collect();
                check_level(&what, &got, *data_c, wl, *data_c, 8, true)
            } else if c.bits == 8 {
                let got: Vec<u32> = bytes.into_iter().map(u32::from).collect();
                check_level(&what, &got, *data_c, wl, *data_c, 8, false)
            } else {
                // Half floats: each the f16 of the PNG's 16-bit value; an added alpha 1.
                let halves: Vec<u16> = bytes
                    .chunks_exact(2)
                    .map(|b| u16::from_le_bytes([b[0], b[1]]))
                    .collect();
                let shared = (*data_c).min(wl.2);
                let bad = (0..w * h * data_c).find(|&i| {
                    let (t, ch) = (i / data_c, i % data_c);
                    if ch < shared {
                        !half_of_unorm16(halves[i], wl.3[t * wl.2 + ch])
                    } else {
                        half_value(halves[i]) != 1.0
                    }
                });
                match (halves.len() == w * h * data_c, bad) {
                    (false, _) => Err(format!("{what}: {} halves", halves.len())),
                    (true, Some(i)) => Err(format!(
                        "{what}: value {i} is {} (f16), the PNG's {}",
                        half_value(halves[i]),
                        wl.3.get(i / data_c * wl.2 + i % data_c)
                            .copied()
                            .unwrap_or(65535)
                    )),
                    (true, None) => Ok(0.0),
                }
            };
            match res {
                Ok(e) => worst = worst.max(e),
                Err(e) => failures.push(e),
            }
        }
        eprintln!("{name}: three.js, every level, worst difference {worst}");
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The RGBA8 pixels of an uncompressed true-colour TGA, what nvdecompress writes (the
/// `image` crate refuses its 32-bit files, whose descriptor gives no alpha bits): the
/// 18-byte header, an image ID, 24- or 32-bit BGR(A) rows, bottom first unless the
/// descriptor's bit 5 says top first; A = 255 for 24 bits.
fn read_tga(bytes: &[u8]) -> Result<(usize, usize, Vec<u8>), String> {
    if bytes.len() < 18 {
        return Err("shorter than its header".into());
    }
    let (id_len, ty) = (bytes[0] as usize, bytes[2]);
    if ty != 2 {
        return Err(format!("image type {ty}, not 2 (uncompressed true colour)"));
    }
    let w = u16::from_le_bytes([bytes[12], bytes[13]]) as usize;
    let h = u16::from_le_bytes([bytes[14], bytes[15]]) as usize;
    let bpp = bytes[16] as usize / 8;
    if bpp != 3 && bpp != 4 {
        return Err(format!("{} bits a pixel", bytes[16]));
    }
    let top_first = bytes[17] & 0x20 != 0;
    let data = &bytes[(18 + id_len).min(bytes.len())..];
    if data.len() < w * h * bpp {
        return Err("shorter than its pixels".into());
    }
    let mut out = vec![0u8; w * h * 4];
    for y in 0..h {
        let row = if top_first { y } else { h - 1 - y };
        for x in 0..w {
            let p = &data[(row * w + x) * bpp..];
            let o = &mut out[(y * w + x) * 4..];
            o[..3].copy_from_slice(&[p[2], p[1], p[0]]);
            o[3] = if bpp == 4 { p[3] } else { 255 };
        }
    }
    Ok((w, h, out))
}

/// Every DDS export's level 0 decoded by NVIDIA Texture Tools' `nvdecompress` (it
/// decodes level 0 only, to 8-bit RGBA): the 8-bit PNG export's pixels to the bit (16-bit
/// files: the PNG's 16-bit value narrowed to 8 bits as nvdecompress narrows it, its
/// high byte), BC within BC's error as above. One channel
/// is read as grey (R = G = B). libnvtt 2.0.8 decodes no luminance format (L8, A8L8,
/// L16) and no 64-bit one (A16B16G16R16): those come back all zeros, which is checked
/// and counted, not compared.
#[test]
fn every_dds_export_reads_back_in_nvdecompress() {
    if Command::new("nvdecompress").output().is_err() {
        return skip("nvdecompress is missing (apt-get install libnvtt-bin)");
    }
    let d = tmp("nvtt");
    let rough = d.join("rough.png");
    roughness_png(&rough);
    let mut failures = Vec::new();
    let mut limits = Vec::new();
    for e in export_all(&d, &rough, "dds") {
        let Exported {
            path,
            name,
            case: c,
            data_c,
            want,
        } = e;
        let out = Command::new("nvdecompress").arg(&path).output().unwrap();
        let tga = path.with_extension("tga");
        let bytes = match std::fs::read(&tga) {
            Ok(b) if out.status.success() => b,
            _ => {
                failures.push(format!(
                    "{name}: nvdecompress wrote no {}: {}{}",
                    tga.display(),
                    String::from_utf8_lossy(&out.stdout),
                    String::from_utf8_lossy(&out.stderr)
                ));
                continue;
            }
        };
        let px = match read_tga(&bytes) {
            Ok((w, h, px)) if (w, h) == (W, H) => px,
            Ok((w, h, _)) => {
                failures.push(format!("{name}: nvdecompress gave {w}x{h}"));
                continue;
            }
            Err(e) => {
                failures.push(format!("{name}: its TGA: {e}"));
                continue;
            }
        };
        // Luminance (one channel, or RG8 as A8L8) and 64-bit RGBA16: nvtt's zeros.
        let unsupported =
            !c.bc && (data_c == 1 || (data_c == 2 && c.bits == 8) || (data_c == 4 && c.bits == 16));
        if unsupported {
            if px.chunks_exact(4).all(|p| p[..3] == [0, 0, 0]) {
                limits.push(name);
            } else {
                failures.push(format!(
                    "{name}: nvdecompress now decodes it (not all zeros): compare it"
                ));
            }
            continue;
        }
        let want = &want[0];
        // The PNG's level 0 in 8 bits, and nvdecompress's channels that hold the data.
        let narrowed: Vec<u32> = want
            .3
            .iter()
            .map(|&v| if c.bits == 8 { v } else { v >> 8 })
            .collect();
        let want8 = (want.0, want.1, want.2, narrowed);
        let got_c = data_c.min(3);
        let got: Vec<u32> = px
            .chunks_exact(4)
            .flat_map(|p| p[..got_c].iter().map(|&b| u32::from(b)))
            .collect();
        if data_c == 1 && px.chunks_exact(4).any(|p| p[1] != p[0] || p[2] != p[0]) {
            failures.push(format!("{name}: not grey"));
            continue;
        }
        match check_level(
            &format!("{name} level 0 (nvdecompress)"),
            &got,
            got_c,
            &want8,
            got_c,
            8,
            c.bc,
        ) {
            Ok(e) => eprintln!("{name}: nvdecompress level 0, worst difference {e}"),
            Err(e) => failures.push(e),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    eprintln!("nvdecompress decodes as zeros (its limits): {limits:?}");
    // 8 bits: R8 roughness twice, RG8 normals twice; 16 bits: R16 roughness twice, RGBA16
    // normals twice and RGBA16 ORM twice. Counted exactly, so that a change in the
    // export's formats or in nvdecompress shows here.
    assert_eq!(limits.len(), 10, "{limits:?}");
}
