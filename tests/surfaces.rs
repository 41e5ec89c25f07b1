//! Height maps, conventions, the builtin surfaces and `map::open`.

use glam::Vec3;
use ndfscope_core::Error;
use ndfscope_core::map::{
    self, BUILTINS, Convention, FloatEncoding, LoadOptions, guess_convention, height_to_normals,
    load_normal_map,
};

#[path = "support/maps.rs"]
mod support;
use support::*;

// ---------------------------------------------------------------------------------
// Height maps and conventions

/// A plane h = 2 x + 3 (31 - row) on 32 x 32 texels: min 0, max 155, so strength 155
/// keeps the heights as they are. Away from the wrapped borders, central differences
/// are exact: n = normalize(-2, -3, 1) (y up: heights grow towards row 0), to 1e-6
/// (1e-5 for the depth map, whose 1 - t loses a few bits).
#[test]
fn height_ramp_gives_the_analytic_normal() {
    let (w, h) = (32, 32);
    let hf: Vec<f32> = (0..w * h)
        .map(|i| 2.0 * (i % w) as f32 + 3.0 * (31 - i / w) as f32)
        .collect();
    let m = height_to_normals(w, h, &hf, 155.0, false, "ramp");
    let want = Vec3::new(-2.0, -3.0, 1.0).normalize();
    let d = height_to_normals(w, h, &hf, 155.0, true, "ramp");
    let want_depth = Vec3::new(2.0, 3.0, 1.0).normalize();
    for y in 1..h - 1 {
        for x in 1..w - 1 {
            assert!(
                (m.at(x, y) - want).length() < 1e-6,
                "({x},{y}) {}",
                m.at(x, y)
            );
            assert!((d.at(x, y) - want_depth).length() < 1e-5);
        }
    }
    assert_eq!(m.report.convention, Some(Convention::OpenGl));
    assert_eq!(m.report.height_strength, Some(155.0));
    assert!(d.report.depth);
    // Scaling the input does not matter (it is normalised); the strength does.
    let hf2: Vec<f32> = hf.iter().map(|v| 10.0 * v - 4.0).collect();
    let m2 = height_to_normals(w, h, &hf2, 155.0, false, "ramp");
    assert!(max_angle_deg(&m.normals, &m2.normals) < 1e-3);
    let flat = height_to_normals(w, h, &vec![3.0; w * h], 10.0, false, "flat");
    assert!(flat.normals.iter().all(|n| *n == Vec3::Z));
    assert_eq!(guess_convention(&flat), None);
}

/// A periodic height field (so the wrap is seamless): everywhere
/// dh/dx = s * 2 pi/W cos(2 pi x/W) to within the central difference's sin(k)/k.
#[test]
fn height_wraps_at_the_borders() {
    let (w, h) = (16, 4);
    let k = std::f32::consts::TAU / w as f32;
    let hf: Vec<f32> = (0..w * h).map(|i| ((i % w) as f32 * k).sin()).collect();
    // Heights span [-1, 1]: scaled by s / 2.
    let s = 8.0;
    let m = height_to_normals(w, h, &hf, s, false, "sine");
    for x in 0..w {
        let dhdx = s / 2.0 * (x as f32 * k).cos() * k.sin();
        let want = Vec3::new(-dhdx, 0.0, 1.0).normalize();
        assert!((m.at(x, 2) - want).length() < 1e-5, "{x}");
    }
}

/// A height field's normals guess OpenGL; with y flipped, DirectX.
#[test]
fn convention_guess_from_curl() {
    let (w, h) = (64, 48);
    let hf: Vec<f32> = (0..w * h)
        .map(|i| {
            let (x, y) = ((i % w) as f32, (i / w) as f32);
            (x * 0.3).sin() * (y * 0.2).cos() + 0.5 * ((x + y) * 0.15).sin()
        })
        .collect();
    let m = height_to_normals(w, h, &hf, 6.0, false, "waves");
    assert_eq!(guess_convention(&m), Some(Convention::OpenGl));
    let flipped: Vec<Vec3> = m
        .normals
        .iter()
        .map(|n| Vec3::new(n.x, -n.y, n.z))
        .collect();
    let f = map::NormalMap::from_normals(w, h, flipped, "flipped", "test");
    assert_eq!(guess_convention(&f), Some(Convention::DirectX));
    // Detail along one axis only cannot tell.
    let ridges: Vec<f32> = (0..w * h).map(|i| ((i % w) as f32 * 0.4).sin()).collect();
    let r = height_to_normals(w, h, &ridges, 6.0, false, "ridges");
    assert_eq!(guess_convention(&r), None);
}

// ---------------------------------------------------------------------------------
// Builtins and open

#[test]
fn builtins_are_deterministic_unit_and_work_at_any_size() {
    for b in BUILTINS {
        for (w, h) in [(1, 1), (745, 745), (1024, 512), (3, 17)] {
            let s = map::builtin(b.name, w, h).unwrap();
            let n = &s.normals;
            assert_eq!(
                (n.width, n.height, n.normals.len()),
                (w, h, w * h),
                "{}",
                b.name
            );
            assert!(
                n.normals
                    .iter()
                    .all(|v| (v.length() - 1.0).abs() < 1e-5 && v.z > 0.0),
                "{} {w}x{h}",
                b.name
            );
            assert_eq!(n.report.repaired_invalid + n.report.repaired_back_facing, 0);
            assert_eq!(s.albedo.is_some(), b.has_color, "{}", b.name);
            if let Some(c) = &s.albedo {
                assert_eq!((c.width, c.height, c.texels.len()), (w, h, w * h));
                assert!(
                    c.texels
                        .iter()
                        .all(|t| t.min_element() >= 0.0 && t.max_element() <= 1.0)
                );
            }
            if (w, h) == (745, 745) {
                let again = map::builtin(b.name, w, h).unwrap();
                let bits = |v: &[Vec3]| {
                    v.iter()
                        .flat_map(|n| n.to_array().map(f32::to_bits))
                        .collect::<Vec<_>>()
                };
                assert_eq!(bits(&n.normals), bits(&again.normals.normals), "{}", b.name);
                if let (Some(a), Some(c)) = (&s.albedo, &again.albedo) {
                    assert_eq!(bits(&a.texels), bits(&c.texels));
                }
                // Not flat: every builtin has detail, but the flat one (the curved
                // shapes' plain case), whose every normal is (0, 0, 1).
                if b.name == "flat" {
                    assert!(n.normals.iter().all(|v| *v == Vec3::Z));
                } else {
                    assert!(n.normals.iter().any(|v| v.z < 0.97), "{}", b.name);
                }
            }
        }
        assert!(!b.description.is_empty());
    }
    assert!(BUILTINS.iter().any(|b| b.name == map::DEFAULT_BUILTIN));
    for name in ["vgrooves", "bumps", "scratches", "flakes", "tiles"] {
        assert!(BUILTINS.iter().any(|b| b.name == name), "{name}");
    }
}

#[test]
fn vgrooves_have_exactly_two_symmetric_normals() {
    let s = map::builtin("vgrooves", 512, 512).unwrap();
    let mut set: Vec<[u32; 3]> = s
        .normals
        .normals
        .iter()
        .map(|n| n.to_array().map(f32::to_bits))
        .collect();
    set.sort();
    set.dedup();
    assert_eq!(set.len(), 2);
    let a = Vec3::from_array(set[0].map(f32::from_bits));
    let b = Vec3::from_array(set[1].map(f32::from_bits));
    assert_eq!(a, Vec3::new(-b.x, b.y, b.z));
    assert_eq!(a.y, 0.0);
    assert!((a.x.abs().asin().to_degrees() - 30.0).abs() < 1e-3);
    // Both facets cover half the texels.
    let left = s.normals.normals.iter().filter(|n| n.x > 0.0).count();
    assert_eq!(left, 512 * 512 / 2);
}

#[test]
fn tiles_colour_is_dark_where_normals_tilt() {
    let s = map::builtin("tiles", 512, 512).unwrap();
    let c = s.albedo.as_ref().unwrap();
    let (mut tilt, mut nt, mut flat, mut nf) = (0.0f64, 0, 0.0f64, 0);
    for (n, a) in s.normals.normals.iter().zip(&c.texels) {
        let lum = a.dot(Vec3::new(0.2126, 0.7152, 0.0722)) as f64;
        if n.z < 20f32.to_radians().cos() {
            tilt += lum;
            nt += 1;
        } else if n.z > 5f32.to_radians().cos() {
            flat += lum;
            nf += 1;
        }
    }
    let (tilt, flat) = (tilt / nt as f64, flat / nf as f64);
    eprintln!(
        "tiles: mean albedo {tilt:.3} where tilted ({nt} texels), {flat:.3} where flat ({nf})"
    );
    assert!(nt > 512 * 512 / 20 && nf > 512 * 512 / 2);
    assert!(tilt < 0.3 * flat, "tilted {tilt}, flat {flat}");
}

#[test]
fn builtins_and_convention_guess() {
    // Bumps and tiles have 2D detail: their data must read as OpenGL.
    for name in ["bumps", "tiles"] {
        let s = map::builtin(name, 256, 256).unwrap();
        assert_eq!(
            guess_convention(&s.normals),
            Some(Convention::OpenGl),
            "{name}"
        );
    }
}

#[test]
fn open_parses_builtin_specs_and_paths() {
    let s = map::open("builtin:bumps", &LoadOptions::default()).unwrap();
    assert_eq!((s.normals.width, s.normals.height), (512, 512));
    assert_eq!(s.normals.report.source, "builtin:bumps");
    let s = map::open("builtin:tiles@64x32", &LoadOptions::default()).unwrap();
    assert_eq!((s.normals.width, s.normals.height), (64, 32));
    assert!(s.albedo.is_some());
    for bad in [
        "builtin:nope",
        "builtin:tiles@0x4",
        "builtin:tiles@axb",
        "builtin:tiles@99999x99999",
    ] {
        let e = map::open(bad, &LoadOptions::default()).unwrap_err();
        assert!(matches!(e, Error::Invalid(_)), "{bad}: {e:?}");
    }
    let e = map::open("builtin:nope", &LoadOptions::default())
        .unwrap_err()
        .to_string();
    for b in BUILTINS {
        assert!(e.contains(b.name), "{e}");
    }
    let p = temp_path("open.png");
    image::RgbImage::from_pixel(4, 4, image::Rgb([128, 128, 255]))
        .save(&p)
        .unwrap();
    let s = map::open(p.to_str().unwrap(), &LoadOptions::default()).unwrap();
    assert!(s.albedo.is_none());
    assert_eq!(s.normals.width, 4);
}

#[test]
fn attach_color_checks_the_size() {
    let mut s = map::builtin("bumps", 8, 4).unwrap();
    let p = temp_path("colour-wrong.png");
    let e = map::attach_color(&mut s, map::ColorMap::constant(4, 8, Vec3::ONE), &p)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("colour-wrong.png") && e.contains("4x8") && e.contains("8x4"),
        "{e}"
    );
    assert!(s.albedo.is_none());
    map::attach_color(&mut s, map::ColorMap::constant(8, 4, Vec3::ONE), &p).unwrap();
    assert!(s.albedo.is_some());
}

#[test]
fn huge_tga_header_is_refused_before_allocating() {
    // 18-byte header: uncompressed true colour, 65535 x 65535, 24 bits per texel.
    let mut tga = vec![0u8; 18];
    tga[2] = 2;
    tga[12..14].copy_from_slice(&65535u16.to_le_bytes());
    tga[14..16].copy_from_slice(&65535u16.to_le_bytes());
    tga[16] = 24;
    let p = temp_path_with(&tga, "huge.tga");
    let e = assert_names_file(load_normal_map(&p, &LoadOptions::default()), &p);
    assert!(matches!(e, Error::TooLarge { .. }), "{e:?}");
}

/// A float map with x and y only: z is reconstructed as sqrt(1 - x^2 - y^2).
#[test]
fn two_channel_float_map_reconstructs_z() {
    let p = temp_path("rg.exr");
    write_exr(
        &p,
        2,
        1,
        &[("R", vec![0.6, -0.3]), ("G", vec![0.0, 0.4])],
        false,
    );
    let m = load_normal_map(&p, &LoadOptions::default()).unwrap();
    assert_eq!(m.report.float_encoding, Some(FloatEncoding::Signed));
    assert_eq!(m.report.channels, 2);
    assert!((m.normals[0] - Vec3::new(0.6, 0.0, 0.8)).length() < 1e-6);
    assert!((m.normals[1] - Vec3::new(-0.3, 0.4, 0.75f32.sqrt())).length() < 1e-6);
}

#[test]
fn open_reads_height_maps_when_asked() {
    let p = temp_path("height.png");
    image::GrayImage::from_fn(16, 8, |x, _| image::Luma([(x * 10) as u8]))
        .save(&p)
        .unwrap();
    let opts = LoadOptions {
        height_strength: Some(150.0),
        ..Default::default()
    };
    let s = map::open(p.to_str().unwrap(), &opts).unwrap();
    let n = &s.normals;
    assert_eq!((n.width, n.height, n.report.channels), (16, 8, 1));
    assert_eq!(n.report.format, "png");
    // Heights 0..150 in steps of 10 texel units: slope 10 inside.
    let want = Vec3::new(-10.0, 0.0, 1.0).normalize();
    assert!((n.at(5, 3) - want).length() < 1e-5, "{}", n.at(5, 3));
    // Without the option the same file is refused as a height map.
    let e = map::open(p.to_str().unwrap(), &LoadOptions::default()).unwrap_err();
    assert!(e.to_string().contains("--height"), "{e}");
}
