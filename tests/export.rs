//! `export`, the engine pair of mip chains: values against the rules of engine_rules.rs on
//! R_k of the map, files read back with the `ktx2` and `ddsfile` crates, every KTX2
//! layout loaded by three.js's KTX2Loader under node (tests/js), PNG levels, BC4/BC5
//! bounds, refused outputs.

use ndfscope_core::export::texture::{Format, bc, dds};
use ndfscope_core::pyramid::{Footprints, level_count, level_size};
use ndfscope_core::rules::engine_rules as er;
use ndfscope_core::skip::skip;
use std::path::{Path, PathBuf};
use std::process::Command;

#[path = "support/readers.rs"]
mod readers;
#[path = "support/run.rs"]
mod run;
use run::{fails, ok, s};

/// A DDS file's legacy pixel format is the export's for `f` (export/texture/dds.rs's
/// table), read from the bytes: `ddsfile` identifies no luminance format when it reads
/// a file (its parse leaves their masks out), so the words are compared here.
fn assert_dds_format(bytes: &[u8], f: Format, what: &str) {
    let u = |i: usize| u32::from_le_bytes(bytes[4 * i..4 * i + 4].try_into().unwrap());
    let pf = dds::pixel_format(f).unwrap();
    let want = [&[pf.flags, pf.fourcc, pf.bits][..], &pf.masks].concat();
    assert_eq!(
        (20..27).map(u).collect::<Vec<_>>(),
        want,
        "{what}: the pixel format of {f:?}"
    );
}

fn tmp(name: &str) -> PathBuf {
    run::tmp("export", name)
}

// ---------------------------------------------------------------------------------
// export

const MAP: &str = "builtin:bumps@40x24";

/// Each rule's formula as engine_rules.rs states it, on perceptual p (alpha = p^2) and r.
fn rule_formula(rule: &str, p: f32, r: f32) -> f32 {
    match rule {
        "none" => p,
        // Filament's roughness-prefilter (main.cpp at 28fc69f, lines 193-195, 216-229),
        // transcribed in f64 rather than called, clamped to 1 as the UNORM map stores it.
        "filament" => {
            let (p, r) = (p as f64, r as f64);
            let variance = if r < 1.0 {
                0.25 / ((3.0 * r - r * r * r) / (1.0 - r * r))
            } else {
                0.0
            };
            (p * p + (2.0 * variance).min(0.2 * 0.2)).min(1.0).sqrt() as f32
        }
        "neubelt" => er::neubelt(p * p, r).sqrt(),
        "hdrp" => er::hdrp(p * p, r, er::HDRP_THRESHOLD).sqrt(),
        "godot" => er::godot_perceptual(p, r),
        "unreal" => er::unreal(p * p, r, er::UNREAL_COMPOSITE_POWER).sqrt(),
        _ => unreachable!(),
    }
}

const RULES: [&str; 6] = ["none", "filament", "neubelt", "hdrp", "godot", "unreal"];

/// A 16-bit grey roughness PNG of `w` x `h`: a ramp with a checker, 0.05..0.95.
fn roughness_png(path: &Path, w: u32, h: u32) -> Vec<f32> {
    let img = image::ImageBuffer::from_fn(w, h, |x, y| {
        let v =
            0.05 + 0.9 * (x as f32 / w as f32) * if (x / 3 + y / 2) % 2 == 0 { 1.0 } else { 0.5 };
        image::Luma([(v * 65535.0).round() as u16])
    });
    img.save(path).unwrap();
    img.pixels().map(|p| p.0[0] as f32 / 65535.0).collect()
}

/// The level-0 unit normals of MAP.
fn normals() -> ndfscope_core::map::NormalMap {
    ndfscope_core::map::open(MAP, &Default::default())
        .unwrap()
        .normals
}

/// (R_k n, R_k p) of texel (i, j) at level k, summed over its footprint of level 0 in f64
/// (not by the pyramid's steps, which the export uses).
fn reduce(
    fp: &Footprints,
    map: &ndfscope_core::map::NormalMap,
    rough: &dyn Fn(usize, usize) -> f32,
    k: usize,
    i: usize,
    j: usize,
) -> ([f64; 3], f64) {
    let (mut m, mut p) = ([0f64; 3], 0f64);
    for (x, y, w) in fp.texels(k, i, j) {
        let n = map.at(x, y);
        for c in 0..3 {
            m[c] += f64::from(w) * f64::from(n[c]);
        }
        p += f64::from(w) * f64::from(rough(x, y));
    }
    (m, p)
}

fn u16s(b: &[u8]) -> Vec<u16> {
    b.chunks_exact(2)
        .map(|c| u16::from_le_bytes([c[0], c[1]]))
        .collect()
}

/// The value of binary16 bits (IEEE 754 half), decoded here, apart from the writer's
/// conversion.
fn half(b: u16) -> f64 {
    let sign = if b & 0x8000 != 0 { -1.0 } else { 1.0 };
    let (e, m) = (i32::from((b >> 10) & 0x1f), f64::from(b & 0x3ff));
    sign * match e {
        0 => m * 2f64.powi(-24),
        31 if m == 0.0 => f64::INFINITY,
        31 => f64::NAN,
        _ => (1.0 + m / 1024.0) * 2f64.powi(e - 15),
    }
}

/// The largest |f16(v) - v| for v near `v`: half an f16 step, at most |v| 2^-11 (2^-25
/// below the normal range, covered by the 16-bit step the callers add).
fn half_step(v: f64) -> f64 {
    v.abs() * 2f64.powi(-11)
}

/// One 16-bit export's two chains, level by level, as values in [0, 1]: normals four a
/// texel (x, y, z, 1), roughness one.
struct Chains16 {
    normals: Vec<Vec<f64>>,
    roughness: Vec<Vec<f64>>,
}

/// `export --rule RULE --bits 16 --out BASE` with the roughness map `map` (None: the
/// constant 0.3), as DDS and as KTX2. Returns the DDS chains (R16G16B16A16_UNORM and
/// R16_UNORM, read with `ddsfile`), after checking the KTX2 files (read with the `ktx2`
/// crate): R16G16B16A16_SFLOAT and R16_SFLOAT, 40x24, every level down to 1x1, alpha
/// exactly 1, and each half float the f16 of the value the DDS file holds to 16 bits:
/// |h - u| <= half an f16 step of u plus half a 16-bit step (both round the same f32).
fn export_16(rule: &str, base: &Path, map: Option<&Path>) -> Chains16 {
    for format in ["dds", "ktx2"] {
        let mut args = vec![
            "export",
            "--map",
            MAP,
            "--rule",
            rule,
            "--format",
            format,
            "--bits",
            "16",
            "--out",
            s(base),
        ];
        match map {
            Some(m) => args.extend(["--roughness-map", s(m)]),
            None => args.extend(["--roughness", "0.3"]),
        }
        ok(&args);
    }
    let file = |part: &str, ext: &str| std::fs::read(format!("{}_{part}.{ext}", s(base))).unwrap();
    let n_levels = level_count(40, 24);
    let mut out = Vec::new();
    for (part, c, dxgi, vk) in [
        (
            "normal",
            4,
            Format::Rgba16,
            ktx2::Format::R16G16B16A16_SFLOAT,
        ),
        ("roughness", 1, Format::R16, ktx2::Format::R16_SFLOAT),
    ] {
        let bytes = file(part, "dds");
        let d = ddsfile::Dds::read(&bytes[..]).unwrap();
        assert_dds_format(&bytes, dxgi, &format!("{rule} {part}"));
        assert_eq!((d.get_width(), d.get_height()), (40, 24));
        assert_eq!(d.get_num_mipmap_levels() as usize, n_levels);
        let all = u16s(&d.data);
        let kb = file(part, "ktx2");
        let kr = ktx2::Reader::new(&kb[..]).unwrap();
        let h = kr.header();
        assert_eq!(h.format, Some(vk), "{rule} {part}");
        assert_eq!((h.pixel_width, h.pixel_height), (40, 24));
        assert_eq!(h.level_count as usize, n_levels);
        let mut levels = Vec::new();
        let mut off = 0;
        for (k, kl) in kr.levels().enumerate() {
            let (w, hh) = level_size(40, 24, k);
            let unorm = &all[off..off + w * hh * c];
            off += w * hh * c;
            let halves = u16s(kl.data);
            assert_eq!(halves.len(), unorm.len(), "{rule} {part} level {k}");
            let v: Vec<f64> = unorm.iter().map(|&u| f64::from(u) / 65535.0).collect();
            for (i, (&hb, &u)) in halves.iter().zip(&v).enumerate() {
                if c == 4 && i % 4 == 3 {
                    assert_eq!((hb, u), (0x3C00, 1.0), "{rule} alpha, level {k}");
                }
                let tol = half_step(u + 0.5 / 65535.0) + 0.5 / 65535.0;
                assert!(
                    (half(hb) - u).abs() <= tol,
                    "{rule} {part} level {k} value {i}: half {} vs 16-bit {u}",
                    half(hb)
                );
            }
            levels.push(v);
        }
        assert_eq!(off, all.len());
        out.push(levels);
    }
    let roughness = out.pop().unwrap();
    let normals = out.pop().unwrap();
    Chains16 { normals, roughness }
}

/// `--rule fit`, with a constant roughness and with a roughness map: the 16-bit roughness
/// chain (DDS; the KTX2 half floats checked against it in `export_16`) holds p at level 0
/// and, at every level above, sqrt(alpha') of the `fit` method on the mean normal baked
/// here through the library with the same roughness, to half a 16-bit step plus 1e-6
/// (the same computation; the file rounds it to 16 bits), and the normals are those of
/// every other rule (the linear normal MIP, checked below).
#[test]
fn the_fit_rule_stores_the_fitted_roughness() {
    use ndfscope_core::map::{RoughnessMap, Surface};
    use ndfscope_core::methods::{Base, MethodSettings, by_id, fit::FIT_AXIS};
    use ndfscope_core::render::Prepared;
    let d = tmp("fit");
    let ramp = roughness_png(&d.join("rough.png"), 40, 24);
    let tol16 = 0.5 / 65535.0 + 1e-6;
    for with_map in [false, true] {
        let base = d.join(format!("fit-{with_map}"));
        let rpath = d.join("rough.png");
        let chains = export_16("fit", &base, with_map.then_some(rpath.as_path()));
        let p = Prepared::new(Surface {
            normals: normals(),
            albedo: None,
            roughness: with_map.then(|| RoughnessMap {
                width: 40,
                height: 24,
                texels: ramp.clone(),
            }),
        });
        let fit = p.bake(
            by_id("fit").unwrap().build_for(
                &MethodSettings::with(&FIT_AXIS, 0),
                Base::Ggx { roughness: 0.3 },
            ),
            &|_| {},
        );
        assert_eq!(chains.roughness.len(), level_count(40, 24));
        let mut par = [0f32; 4];
        for (k, rv) in chains.roughness.iter().enumerate() {
            let (w, h) = level_size(40, 24, k);
            for j in 0..h {
                for i in 0..w {
                    let got = rv[j * w + i];
                    let want = if k == 0 {
                        if with_map { ramp[j * 40 + i] } else { 0.3 }
                    } else {
                        fit.params(k, i, j, &mut par);
                        par[3].sqrt()
                    } as f64;
                    assert!(
                        (got - want).abs() <= tol16,
                        "map {with_map} level {k} ({i},{j}): {got} vs {want}"
                    );
                }
            }
        }
    }
}

/// For every rule, with a constant roughness and with a roughness map: 16-bit files (DDS
/// UNORM read with `ddsfile`, KTX2 half floats with the `ktx2` crate and checked against
/// them in `export_16`: format, size, every level down to 1x1) whose level-k roughness is
/// the rule's formula on (R_k p, |R_k n|) and whose normals are normalize(R_k n), each to
/// half a 16-bit step plus 2e-5: the export reduces in f32 by steps, the test in f64 over
/// the footprint, and the rules amplify the difference in r (~1e-6) by at most |dp'/dr|,
/// under 10 on this map (p >= 0.05).
#[test]
fn every_rule_stores_its_formula_on_r_k() {
    let d = tmp("rules");
    let map = normals();
    let fp = Footprints::new(40, 24);
    let ramp = roughness_png(&d.join("rough.png"), 40, 24);
    let n_levels = level_count(40, 24);
    let tol16 = 0.5 / 65535.0 + 2e-5;
    let mut worst = 0f64;
    for rule in RULES {
        for with_map in [false, true] {
            let base = d.join(format!("{rule}-{with_map}"));
            let rpath = d.join("rough.png");
            let chains = export_16(rule, &base, with_map.then_some(rpath.as_path()));
            let rough: Box<dyn Fn(usize, usize) -> f32> = if with_map {
                Box::new(|x, y| ramp[y * 40 + x])
            } else {
                Box::new(|_, _| 0.3)
            };
            assert_eq!(chains.normals.len(), n_levels);
            for (k, (nv, rv)) in chains.normals.iter().zip(&chains.roughness).enumerate() {
                let (w, h) = level_size(40, 24, k);
                assert_eq!((nv.len(), rv.len()), (w * h * 4, w * h), "{rule} level {k}");
                for j in 0..h {
                    for i in 0..w {
                        let t = j * w + i;
                        let (m, p) = reduce(&fp, &map, &rough, k, i, j);
                        let len = (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]).sqrt();
                        let want = rule_formula(rule, p as f32, len as f32) as f64;
                        let got = rv[t];
                        worst = worst.max((got - want).abs());
                        assert!(
                            (got - want).abs() <= tol16,
                            "{rule} map {with_map} level {k} ({i},{j}): {got} vs {want}"
                        );
                        for c in 0..3 {
                            let want = (m[c] / len + 1.0) / 2.0;
                            let got = nv[4 * t + c];
                            assert!((got - want).abs() <= tol16, "{rule} normal {k} {c}");
                        }
                        assert_eq!(nv[4 * t + 3], 1.0);
                    }
                }
            }
        }
    }
    // The perceptual-space formulas agree with the rules' alpha form above the floor.
    for (m, info) in ndfscope_core::methods::engine_rules() {
        let rule = info.rule;
        for &(p, r) in &[(0.3f32, 0.9f32), (0.5, 0.7), (0.1, 0.99)] {
            let a = rule.alpha_prime(p * p, r).sqrt();
            assert!((a - rule_formula(m.id, p, r)).abs() < 1e-5, "{rule:?}");
        }
    }
    eprintln!("worst 16-bit roughness difference: {worst:e}");
}

/// 8-bit: half an 8-bit step plus the same 2e-5; DDS read with `ddsfile`; ORM packing;
/// RG normals (`--normal-channels rg`) are the x and y of the RGBA ones.
#[test]
fn dds_8_bit_and_orm() {
    let d = tmp("dds");
    let map = normals();
    let fp = Footprints::new(40, 24);
    for orm in [false, true] {
        let base = d.join(format!("out-{orm}.dds"));
        let mut args = vec![
            "export",
            "--map",
            MAP,
            "--rule",
            "filament",
            "--format",
            "dds",
            "--out",
            s(&base),
        ];
        if orm {
            args.push("--orm");
        }
        ok(&args);
        let stem = d.join(format!("out-{orm}"));
        let rname = if orm { "orm" } else { "roughness" };
        let nb = std::fs::read(format!("{}_normal.dds", s(&stem))).unwrap();
        let rb = std::fs::read(format!("{}_{rname}.dds", s(&stem))).unwrap();
        let n = ddsfile::Dds::read(&nb[..]).unwrap();
        let r = ddsfile::Dds::read(&rb[..]).unwrap();
        assert_dds_format(&nb, Format::Rgba8, "normal");
        assert_dds_format(&rb, if orm { Format::Rgba8 } else { Format::R8 }, rname);
        for f in [&n, &r] {
            assert_eq!((f.get_width(), f.get_height()), (40, 24));
            assert_eq!(f.get_num_mipmap_levels() as usize, level_count(40, 24));
        }
        let c = if orm { 4 } else { 1 };
        let data = &r.data;
        let mut off = 0;
        for k in 0..level_count(40, 24) {
            let (w, h) = level_size(40, 24, k);
            for j in 0..h {
                for i in 0..w {
                    let (m, _) = reduce(&fp, &map, &|_, _| 0.5, k, i, j);
                    let len = (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]).sqrt();
                    let want = rule_formula("filament", 0.5, len as f32) as f64;
                    let t = &data[off + (j * w + i) * c..][..c];
                    let g = if orm { t[1] } else { t[0] };
                    assert!((g as f64 / 255.0 - want).abs() <= 0.5 / 255.0 + 2e-5);
                    if orm {
                        assert_eq!((t[0], t[2], t[3]), (255, 0, 255));
                    }
                }
            }
            off += w * h * c;
        }
        assert_eq!(off, data.len());
        // --normal-channels rg: R8G8_UNORM holding the x and y bytes of the RGBA chain.
        if !orm {
            let rg = d.join("rg");
            ok(&[
                "export",
                "--map",
                MAP,
                "--rule",
                "filament",
                "--format",
                "dds",
                "--normal-channels",
                "rg",
                "--out",
                s(&rg),
            ]);
            let gb = std::fs::read(format!("{}_normal.dds", s(&rg))).unwrap();
            let g = ddsfile::Dds::read(&gb[..]).unwrap();
            assert_dds_format(&gb, Format::Rg8, "rg normal");
            assert_eq!(g.get_num_mipmap_levels() as usize, level_count(40, 24));
            let want: Vec<u8> = n.data.chunks_exact(4).flat_map(|t| [t[0], t[1]]).collect();
            assert_eq!(g.data, want);
        }
    }
}

/// BC5 normals and BC4 roughness (DDS and KTX2) decode to within the block bound of the
/// 8-bit chains: per channel and block, (max - min) / 14 + 0.5 of the palette step and
/// the decoder's rounding (texture/bc.rs).
#[test]
fn block_compressed_chains_decode_within_the_bound() {
    let d = tmp("bc");
    let rpath = d.join("rough.png");
    roughness_png(&rpath, 40, 24);
    let common = [
        "--map",
        MAP,
        "--rule",
        "godot",
        "--roughness-map",
        s(&rpath),
    ];
    let plain = d.join("plain");
    let packed = d.join("packed");
    ok(&[
        &["export"],
        &common[..],
        &["--format", "ktx2", "--out", s(&plain)],
    ]
    .concat());
    ok(&[
        &["export"],
        &common[..],
        &["--format", "ktx2", "--bc", "--out", s(&packed)],
    ]
    .concat());
    ok(&[
        &["export"],
        &common[..],
        &["--format", "dds", "--bc", "--out", s(&packed)],
    ]
    .concat());
    for (part, plain_c, bc_c, fmt) in [
        ("normal", 4, 2, ktx2::Format::BC5_UNORM_BLOCK),
        ("roughness", 1, 1, ktx2::Format::BC4_UNORM_BLOCK),
    ] {
        let pb = std::fs::read(format!("{}_{part}.ktx2", s(&plain))).unwrap();
        let bb = std::fs::read(format!("{}_{part}.ktx2", s(&packed))).unwrap();
        let db = std::fs::read(format!("{}_{part}.dds", s(&packed))).unwrap();
        let p = ktx2::Reader::new(&pb[..]).unwrap();
        let plain_f = if plain_c == 4 {
            ktx2::Format::R8G8B8A8_UNORM
        } else {
            ktx2::Format::R8_UNORM
        };
        assert_eq!(p.header().format, Some(plain_f));
        let b = ktx2::Reader::new(&bb[..]).unwrap();
        assert_eq!(b.header().format, Some(fmt));
        let dds = ddsfile::Dds::read(&db[..]).unwrap();
        let dfmt = if bc_c == 2 {
            ddsfile::DxgiFormat::BC5_UNorm
        } else {
            ddsfile::DxgiFormat::BC4_UNorm
        };
        assert_eq!(dds.get_dxgi_format(), Some(dfmt));
        let dds_all = dds.get_data(0).unwrap();
        let mut dds_off = 0;
        let mut worst = 0f32;
        for (k, (pl, bl)) in p.levels().zip(b.levels()).enumerate() {
            let (w, h) = level_size(40, 24, k);
            assert_eq!(
                &dds_all[dds_off..dds_off + bl.data.len()],
                bl.data,
                "DDS = KTX2 blocks"
            );
            dds_off += bl.data.len();
            let dec = bc::decode(bl.data, w, h, bc_c);
            for by in 0..h.div_ceil(4) {
                for bx in 0..w.div_ceil(4) {
                    for c in 0..bc_c {
                        let texels: Vec<(usize, usize)> = (0..16)
                            .map(|i| (bx * 4 + i % 4, by * 4 + i / 4))
                            .filter(|&(x, y)| x < w && y < h)
                            .collect();
                        let vals: Vec<u8> = texels
                            .iter()
                            .map(|&(x, y)| pl.data[(y * w + x) * plain_c + c])
                            .collect();
                        let span = (vals.iter().max().unwrap() - vals.iter().min().unwrap()) as f32;
                        for (&(x, y), &v) in texels.iter().zip(&vals) {
                            let e = (dec[(y * w + x) * bc_c + c] as f32 - v as f32).abs();
                            worst = worst.max(e);
                            assert!(e <= span / 14.0 + 0.5, "{part} level {k} ({x},{y}): {e}");
                        }
                    }
                }
            }
        }
        assert_eq!(dds_off, dds_all.len());
        eprintln!("{part}: worst BC error {worst} of 255");
    }
}

/// PNG: one file per level of each chain, of the level's size; 16-bit grey roughness.
/// The folder of --out is created when it is missing.
#[test]
fn png_levels_have_their_sizes() {
    let d = tmp("png").join("made/here");
    assert!(!d.exists());
    let base = d.join("brick.png");
    ok(&[
        "export",
        "--map",
        MAP,
        "--rule",
        "hdrp",
        "--format",
        "png",
        "--bits",
        "16",
        "--out",
        s(&base),
    ]);
    for k in 0..level_count(40, 24) {
        let n = image::open(d.join(format!("brick_normal_{k}.png"))).unwrap();
        let r = image::open(d.join(format!("brick_roughness_{k}.png"))).unwrap();
        let size = level_size(40, 24, k);
        assert_eq!((n.width() as usize, n.height() as usize), size);
        assert_eq!((r.width() as usize, r.height() as usize), size);
        assert_eq!(n.color(), image::ColorType::Rgb16);
        assert_eq!(r.color(), image::ColorType::L16);
    }
    assert!(
        !d.join(format!("brick_normal_{}.png", level_count(40, 24)))
            .exists()
    );
}

/// An output that is an input is refused and the input left as it was; so are options
/// that do not go together, and bad values, each with one error line.
#[test]
fn export_refuses_inputs_and_bad_choices() {
    let d = tmp("refuse");
    let input = d.join("m_normal_0.png");
    image::RgbImage::from_pixel(8, 8, image::Rgb([128, 128, 255]))
        .save(&input)
        .unwrap();
    let before = std::fs::read(&input).unwrap();
    let base = d.join("m");
    let e = |extra: &[&str], needle: &str| {
        let mut a = vec![
            "export",
            "--map",
            s(&input),
            "--rule",
            "none",
            "--out",
            s(&base),
        ];
        a.extend_from_slice(extra);
        fails(&a, needle);
    };
    e(&["--format", "png"], "m_normal_0.png");
    assert_eq!(std::fs::read(&input).unwrap(), before);
    let rough = d.join("r.png");
    image::GrayImage::from_pixel(8, 8, image::Luma([100]))
        .save(&rough)
        .unwrap();
    fails(
        &[
            "export",
            "--map",
            s(&input),
            "--roughness-map",
            s(&rough),
            "--rule",
            "none",
            "--format",
            "ktx2",
            "--out",
            s(&rough),
        ],
        "r.png",
    );
    e(&["--format", "png", "--bc"], "--bc");
    e(
        &["--format", "png", "--normal-channels", "rg"],
        "--normal-channels rg",
    );
    e(&["--format", "dds", "--bc", "--bits", "16"], "--bc");
    e(&["--format", "ktx2", "--bc", "--orm"], "--orm");
    e(&["--format", "ktx2", "--bits", "12"], "--bits 12");
    e(
        &["--format", "ktx2", "--roughness", "1.5"],
        "--roughness 1.5",
    );
    fails(
        &[
            "export",
            "--map",
            s(&input),
            "--rule",
            "toksvig",
            "--format",
            "ktx2",
            "--out",
            s(&base),
        ],
        "toksvig",
    );
    let small = d.join("small.png");
    image::GrayImage::from_pixel(4, 8, image::Luma([100]))
        .save(&small)
        .unwrap();
    e(
        &["--format", "ktx2", "--roughness-map", s(&small)],
        "same size",
    );
    assert_eq!(std::fs::read(&input).unwrap(), before);
}

// ---------------------------------------------------------------------------------
// three.js

/// The three.js constants KTX2Loader gives a format: (format, type, float samples,
/// bytes of a 4x4 block or 0).
fn three_format(f: ktx2::Format) -> (&'static str, &'static str, bool, usize) {
    use ktx2::Format as F;
    match f {
        F::R8_UNORM => ("RedFormat", "UnsignedByteType", false, 0),
        F::R8G8_UNORM => ("RGFormat", "UnsignedByteType", false, 0),
        F::R8G8B8A8_UNORM => ("RGBAFormat", "UnsignedByteType", false, 0),
        F::R16_SFLOAT => ("RedFormat", "HalfFloatType", true, 0),
        F::R16G16_SFLOAT => ("RGFormat", "HalfFloatType", true, 0),
        F::R16G16B16A16_SFLOAT => ("RGBAFormat", "HalfFloatType", true, 0),
        F::BC4_UNORM_BLOCK => ("RED_RGTC1_Format", "UnsignedByteType", false, 8),
        F::BC5_UNORM_BLOCK => ("RED_GREEN_RGTC2_Format", "UnsignedByteType", false, 16),
        f => panic!("the export writes no {f:?}"),
    }
}

/// Every KTX2 file the export writes, loaded by three.js's own KTX2Loader (npm `three`,
/// pinned in tests/js/package-lock.json) under node: 8 and 16 bits, rgba and rg normals,
/// roughness and ORM, and BC5/BC4 (one export each, rule filament, a 16-bit roughness
/// map). tests/js/ktx2_check.mjs checks each file's format and type as three.js reads
/// them, its DFD's samples (float or not, lower and upper) through three.js's ktx-parse,
/// linear colour space, size, level count and every level's size, and for uncompressed
/// files two texels, level 0's (3, 2) and the 1x1 level's, against the values computed
/// here in f64 over the footprint: normalize(R_k n) as (v + 1) / 2 (A = 1), the rule's
/// p' (ORM: 1, p', 0, 1), to half an 8-bit step, or half an f16 step of the value
/// (|v| 2^-11), plus 2e-5 (the export's f32 steps against f64, as above). Skipped, never
/// passed, when node or tests/js/node_modules is missing (.ci/run installs both).
#[test]
fn every_ktx2_file_loads_in_three_js() {
    let (js, node) = match readers::three_js() {
        Ok(t) => t,
        Err(why) => return skip(why),
    };
    let d = tmp("three");
    let rpath = d.join("rough.png");
    let ramp = roughness_png(&rpath, 40, 24);
    let map = normals();
    let fp = Footprints::new(40, 24);
    let n_levels = level_count(40, 24);
    let last = n_levels - 1;
    let rough = |x: usize, y: usize| ramp[y * 40 + x];
    let mut specs = Vec::new();
    let mut cases: Vec<(&str, &str, bool, bool)> = Vec::new();
    for bits in ["8", "16"] {
        for channels in ["rgba", "rg"] {
            for orm in [false, true] {
                cases.push((bits, channels, orm, false));
            }
        }
    }
    cases.push(("8", "rgba", false, true));
    for (bits, channels, orm, bc) in cases {
        let base = d.join(format!("b{bits}-{channels}-orm{orm}-bc{bc}"));
        let mut args = vec![
            "export",
            "--map",
            MAP,
            "--rule",
            "filament",
            "--roughness-map",
            s(&rpath),
            "--format",
            "ktx2",
            "--bits",
            bits,
            "--normal-channels",
            channels,
            "--out",
            s(&base),
        ];
        if orm {
            args.push("--orm");
        }
        if bc {
            args.push("--bc");
        }
        ok(&args);
        let rname = if orm { "orm" } else { "roughness" };
        for part in ["normal", rname] {
            let path = PathBuf::from(format!("{}_{part}.ktx2", s(&base)));
            let bytes = std::fs::read(&path).unwrap();
            let format = ktx2::Reader::new(&bytes[..])
                .unwrap()
                .header()
                .format
                .unwrap();
            let (three, ty, float, block) = three_format(format);
            let c = match (part, channels, orm) {
                ("normal", "rg", _) => 2,
                ("normal", _, _) | (_, _, true) => 4,
                _ => 1,
            };
            let want = |k: usize, i: usize, j: usize| -> Vec<f64> {
                let (m, p) = reduce(&fp, &map, &rough, k, i, j);
                let len = (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]).sqrt();
                let v = if part == "normal" {
                    let n = m.map(|x| (x / len + 1.0) / 2.0);
                    vec![n[0], n[1], n[2], 1.0]
                } else {
                    let p = f64::from(rule_formula("filament", p as f32, len as f32));
                    if orm { vec![1.0, p, 0.0, 1.0] } else { vec![p] }
                };
                v[..c].to_vec()
            };
            let texels: Vec<serde_json::Value> = if block > 0 {
                Vec::new()
            } else {
                [(0, 3, 2), (last, 0, 0)]
                    .into_iter()
                    .map(|(k, i, j)| {
                        let v = want(k, i, j);
                        let tol: Vec<f64> = v
                            .iter()
                            .map(|&x| if float { half_step(x) } else { 0.5 / 255.0 } + 2e-5)
                            .collect();
                        serde_json::json!({ "level": k, "x": i, "y": j, "want": v, "tol": tol })
                    })
                    .collect()
            };
            specs.push(serde_json::json!({
                "path": s(&path),
                "vkFormat": format.value(),
                "format": three,
                "type": ty,
                "float": float,
                "blockBytes": block,
                "width": 40,
                "height": 24,
                "levels": n_levels,
                "texels": texels,
            }));
        }
    }
    assert_eq!(specs.len(), 18);
    let spec = d.join("spec.json");
    std::fs::write(&spec, serde_json::to_vec_pretty(&specs).unwrap()).unwrap();
    let out = Command::new("node")
        .arg(js.join("ktx2_check.mjs"))
        .arg(&spec)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "three.js's KTX2Loader (node {node}) refused or misread files:\n{stderr}{stdout}"
    );
    assert_eq!(
        stdout.lines().filter(|l| l.starts_with("ok ")).count(),
        18,
        "{stdout}"
    );
    eprintln!("node {node}:\n{stdout}");
}
