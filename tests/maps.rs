//! Making maps from files: real maps and hand-made ones, good and bad, formats and
//! precision (height maps, conventions and the builtin surfaces: tests/surfaces.rs).

use glam::Vec3;
use ndfscope_core::Error;
use ndfscope_core::map::{
    self, Convention, FloatEncoding, LoadOptions, guess_convention, load_color_map, load_normal_map,
};

#[path = "support/maps.rs"]
mod support;
use support::*;

// ---------------------------------------------------------------------------------
// Real maps: the ones shipped in assets/maps (always run) and the ones only in the
// team's shared/maps folder (see each folder's SOURCES.md)

enum Kind {
    Normal(Convention),
    Color,
    Height,
}

use Convention::{DirectX as Dx, OpenGl as Gl};

/// File, width, height, bits per channel, channels in the file, kind.
type RealMap = (&'static str, usize, usize, u32, u32, Kind);

#[test]
fn shipped_maps_load_with_size_depth_and_convention() {
    #[rustfmt::skip]
    let table: &[RealMap] = &[
        ("khronos_NormalTangentTest_normal.png", 2048, 2048, 8, 3, Kind::Normal(Gl)),
        ("khronos_NormalTangentTest_basecolor.png", 2048, 2048, 8, 3, Kind::Color),
        ("materialx_brick_normal_2k.jpg", 2048, 2048, 8, 3, Kind::Normal(Dx)),
        ("materialx_brick_base_gray_2k.jpg", 2048, 2048, 8, 1, Kind::Color),
        ("adsk_bricks_10_normal_256.exr", 256, 256, 16, 3, Kind::Normal(Gl)),
        ("adsk_bricks_10_height_256.exr", 256, 256, 16, 1, Kind::Height),
    ];
    check_real_maps(&assets_maps(), table);
}

/// The maps of shared/maps that assets/maps does not ship: an RGBA DirectX map with
/// sparse detail, and a 16-bit, non-square normal and height pair.
#[test]
fn shared_only_maps_load_with_size_depth_and_convention() {
    let Some(dir) = shared_maps(
        "bevy_ScratchedGold (8-bit RGBA) and the Poly Haven wood pair (16-bit, 1024x512) are \
         only there, not in assets/maps",
    ) else {
        return;
    };
    // (The Poly Haven displacement map is stored as 16-bit RGB with equal channels.)
    #[rustfmt::skip]
    let table: &[RealMap] = &[
        ("bevy_ScratchedGold_normal.png", 1024, 1024, 8, 4, Kind::Normal(Dx)),
        ("polyhaven_wood_cabinet_worn_long_nor_gl_1k.png", 1024, 512, 16, 4, Kind::Normal(Gl)),
        ("polyhaven_wood_cabinet_worn_long_disp_1k.png", 1024, 512, 16, 3, Kind::Height),
    ];
    check_real_maps(&dir, table);
}

fn check_real_maps(dir: &std::path::Path, table: &[RealMap]) {
    for (file, w, h, bits, channels, kind) in table {
        let path = dir.join(file);
        match kind {
            Kind::Normal(conv) => {
                let t = std::time::Instant::now();
                let m = load_normal_map(&path, &LoadOptions::default()).unwrap();
                let secs = t.elapsed().as_secs_f64();
                let score = map::convention::convention_score(m.width, m.height, &m.normals);
                eprintln!(
                    "{file}: {}x{} {}-bit {} ch, loaded in {secs:.2} s, curl score {score:?}, \
                     repaired {} + {}",
                    m.width,
                    m.height,
                    m.report.bit_depth,
                    m.report.channels,
                    m.report.repaired_invalid,
                    m.report.repaired_back_facing
                );
                assert_eq!((m.width, m.height), (*w, *h), "{file}");
                assert_eq!(m.report.bit_depth, *bits, "{file}");
                assert_eq!(m.report.channels, *channels, "{file}");
                assert_eq!(m.normals.len(), w * h);
                assert_eq!(guess_convention(&m), Some(*conv), "{file}");
                assert_eq!(m.report.convention_guess, Some(*conv), "{file}");
                assert_eq!(m.report.convention, Some(Gl));
                assert_eq!(m.report.source, path.display().to_string());
                assert!(m.normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-4));
                // Clear of the decision threshold by a margin.
                assert!(
                    score.is_some_and(|s| s.abs() > 2.0 * map::convention::DECISION_THRESHOLD),
                    "{file}: {score:?}"
                );
                // Loaded with the flip, a DirectX map is OpenGL data.
                if *conv == Dx {
                    let opts = LoadOptions {
                        directx: true,
                        ..Default::default()
                    };
                    let f = load_normal_map(&path, &opts).unwrap();
                    assert_eq!(guess_convention(&f), Some(Gl), "{file} flipped");
                    assert_eq!(f.report.convention_guess, Some(Dx), "{file} flipped");
                    assert_eq!(f.report.convention, Some(Dx));
                }
            }
            Kind::Color => {
                let c = load_color_map(&path).unwrap();
                assert_eq!((c.width, c.height), (*w, *h), "{file}");
                if *channels == 1 {
                    assert!(c.texels.iter().all(|t| t.x == t.y && t.y == t.z), "{file}");
                }
                assert!(
                    c.texels
                        .iter()
                        .all(|t| t.is_finite() && t.min_element() >= 0.0)
                );
            }
            Kind::Height => {
                let opts = LoadOptions {
                    height_strength: Some(4.0),
                    ..Default::default()
                };
                let m = load_normal_map(&path, &opts).unwrap();
                assert_eq!((m.width, m.height), (*w, *h), "{file}");
                assert_eq!(m.report.bit_depth, *bits, "{file}");
                assert_eq!(m.report.channels, *channels, "{file}");
                assert_eq!(m.report.height_strength, Some(4.0));
            }
        }
    }
}

/// Cosine similarity of the x slopes and of the y slopes of two maps (p = -n.x/n.z,
/// q = -n.y/n.z), uncentred.
fn slope_agreement(a: &[Vec3], b: &[Vec3]) -> (f64, f64) {
    let (mut xx, mut aa_x, mut bb_x, mut yy, mut aa_y, mut bb_y) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for (m, n) in a.iter().zip(b) {
        let (pa, qa) = ((-m.x / m.z) as f64, (-m.y / m.z) as f64);
        let (pb, qb) = ((-n.x / n.z) as f64, (-n.y / n.z) as f64);
        xx += pa * pb;
        aa_x += pa * pa;
        bb_x += pb * pb;
        yy += qa * qb;
        aa_y += qa * qa;
        bb_y += qb * qb;
    }
    (xx / (aa_x * bb_x).sqrt(), yy / (aa_y * bb_y).sqrt())
}

/// The real height maps, converted, point their slopes the way the supplied normal maps
/// do, in x and (the y-up convention) in y: cosine similarity of each slope field above
/// 0.5. A wrong y convention would make the y similarity negative.
#[test]
fn shipped_height_map_agrees_with_its_normal_map() {
    check_height_pair(
        &assets_maps(),
        "adsk_bricks_10_height_256.exr",
        "adsk_bricks_10_normal_256.exr",
    );
}

/// The same for the non-square 16-bit Poly Haven pair, which only shared/maps has.
#[test]
fn shared_only_height_map_agrees_with_its_normal_map() {
    let Some(dir) = shared_maps("the Poly Haven wood pair is only there, not in assets/maps")
    else {
        return;
    };
    check_height_pair(
        &dir,
        "polyhaven_wood_cabinet_worn_long_disp_1k.png",
        "polyhaven_wood_cabinet_worn_long_nor_gl_1k.png",
    );
}

fn check_height_pair(dir: &std::path::Path, hf: &str, nf: &str) {
    let opts = LoadOptions {
        height_strength: Some(8.0),
        ..Default::default()
    };
    let from_height = load_normal_map(&dir.join(hf), &opts).unwrap();
    let normal = load_normal_map(&dir.join(nf), &LoadOptions::default()).unwrap();
    assert_eq!(
        (from_height.width, from_height.height),
        (normal.width, normal.height)
    );
    let (sx, sy) = slope_agreement(&from_height.normals, &normal.normals);
    eprintln!("{hf} vs {nf}: slope similarity x {sx:.3}, y {sy:.3}");
    assert!(sx > 0.5 && sy > 0.5, "{hf}: x {sx}, y {sy}");
    // As a depth map, every slope turns round.
    let depth = LoadOptions {
        depth: true,
        ..opts
    };
    let d = load_normal_map(&dir.join(hf), &depth).unwrap();
    let (dx, dy) = slope_agreement(&d.normals, &normal.normals);
    assert!(dx < -0.5 && dy < -0.5, "{hf} as depth: x {dx}, y {dy}");
}

// ---------------------------------------------------------------------------------
// Bad input

#[test]
fn missing_file_is_an_io_error_naming_it() {
    let p = temp_path("does-not-exist.png");
    let e = assert_names_file(load_normal_map(&p, &LoadOptions::default()), &p);
    assert!(matches!(e, Error::Io { .. }), "{e:?}");
    assert_names_file(load_color_map(&p), &p);
}

#[test]
fn bad_files_are_typed_errors_naming_the_file() {
    // A good PNG to cut short.
    let good = temp_path("good.png");
    image::RgbImage::from_fn(64, 64, |x, y| image::Rgb([x as u8 * 3, y as u8 * 2, 200]))
        .save(&good)
        .unwrap();
    let bytes = std::fs::read(&good).unwrap();
    let cases: Vec<(&str, Vec<u8>)> = vec![
        ("empty.png", vec![]),
        ("truncated.png", bytes[..bytes.len() / 2].to_vec()),
        ("header-only.png", bytes[..20].to_vec()),
        (
            "random.png",
            (0..5000u32)
                .map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8)
                .collect(),
        ),
        (
            "notes.png",
            b"this is a text file\nwith two lines\n".to_vec(),
        ),
        (
            "notes.txt",
            "plain text, with a non-ASCII character: é\n".into(),
        ),
        (
            "unknown.xyz",
            vec![1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        ),
        ("bad.exr", vec![0x76, 0x2f, 0x31, 0x01, 2, 0, 0, 0, 0, 0]),
        ("bad.tga", vec![0, 0, 2, 0, 0]),
    ];
    for (name, data) in cases {
        let p = temp_path(name);
        std::fs::write(&p, &data).unwrap();
        let e = assert_names_file(load_normal_map(&p, &LoadOptions::default()), &p);
        assert!(matches!(e, Error::BadFile { .. }), "{name}: {e:?}");
        eprintln!("{name}: {e}");
        assert_names_file(load_color_map(&p), &p);
        let h = LoadOptions {
            height_strength: Some(1.0),
            ..Default::default()
        };
        assert_names_file(load_normal_map(&p, &h), &p);
    }
    let e = load_normal_map(
        &temp_path_with(b"hello\n", "t.png"),
        &LoadOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("text"), "{e}");
}

#[test]
fn huge_png_header_is_refused_before_allocating() {
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut ihdr = Vec::new();
    ihdr.extend_from_slice(&100_000u32.to_be_bytes());
    ihdr.extend_from_slice(&100_000u32.to_be_bytes());
    ihdr.extend_from_slice(&[8, 2, 0, 0, 0]); // 8-bit RGB, deflate, no filter, no interlace
    png_chunk(&mut png, b"IHDR", &ihdr);
    png_chunk(&mut png, b"IEND", &[]);
    let p = temp_path_with(&png, "huge.png");
    let e = assert_names_file(load_normal_map(&p, &LoadOptions::default()), &p);
    match e {
        Error::TooLarge { width, height, .. } => assert_eq!((width, height), (100_000, 100_000)),
        other => panic!("expected TooLarge, got {other:?}"),
    }
    // Within the per-side limit but over the texel limit.
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut ihdr = Vec::new();
    ihdr.extend_from_slice(&16_000u32.to_be_bytes());
    ihdr.extend_from_slice(&16_000u32.to_be_bytes());
    ihdr.extend_from_slice(&[8, 2, 0, 0, 0]);
    png_chunk(&mut png, b"IHDR", &ihdr);
    let p = temp_path_with(&png, "wide.png");
    let e = assert_names_file(load_color_map(&p), &p);
    assert!(matches!(e, Error::TooLarge { .. }), "{e:?}");
}

#[test]
fn huge_exr_header_is_refused_before_allocating() {
    // A real EXR header, then a data window patched to 100000 x 100000.
    let p = temp_path("small.exr");
    write_exr(
        &p,
        4,
        4,
        &[
            ("R", vec![0.5; 16]),
            ("G", vec![0.5; 16]),
            ("B", vec![1.0; 16]),
        ],
        true,
    );
    let mut bytes = std::fs::read(&p).unwrap();
    let key = b"dataWindow\0box2i\0";
    let at = bytes
        .windows(key.len())
        .position(|w| w == key)
        .expect("dataWindow attribute")
        + key.len()
        + 4;
    // box2i: xMin, yMin, xMax, yMax.
    bytes[at + 8..at + 12].copy_from_slice(&99_999i32.to_le_bytes());
    bytes[at + 12..at + 16].copy_from_slice(&99_999i32.to_le_bytes());
    let p = temp_path_with(&bytes, "huge.exr");
    let e = assert_names_file(load_normal_map(&p, &LoadOptions::default()), &p);
    assert!(matches!(e, Error::TooLarge { .. }), "{e:?}");
}

#[test]
fn grey_normal_map_is_refused_as_a_height_map() {
    for (name, img) in [
        (
            "grey.png",
            image::DynamicImage::ImageLuma8(image::GrayImage::new(8, 8)),
        ),
        (
            "greyalpha.png",
            image::DynamicImage::ImageLumaA8(image::GrayAlphaImage::new(8, 8)),
        ),
    ] {
        let p = temp_path(name);
        img.save(&p).unwrap();
        let e = assert_names_file(load_normal_map(&p, &LoadOptions::default()), &p).to_string();
        assert!(e.contains("height map") && e.contains("--height"), "{e}");
    }
    let p = temp_path("grey.exr");
    write_exr(&p, 4, 4, &[("Y", vec![0.5; 16])], false);
    let e = assert_names_file(load_normal_map(&p, &LoadOptions::default()), &p).to_string();
    assert!(e.contains("height map"), "{e}");
}

#[test]
fn one_texel_images_load() {
    let p = temp_path("one.png");
    image::RgbImage::from_pixel(1, 1, image::Rgb([128, 128, 255]))
        .save(&p)
        .unwrap();
    let m = load_normal_map(&p, &LoadOptions::default()).unwrap();
    assert_eq!((m.width, m.height), (1, 1));
    assert!((m.normals[0] - Vec3::Z).length() < 0.01);
    assert_eq!(m.report.convention_guess, None);
    let h = LoadOptions {
        height_strength: Some(3.0),
        ..Default::default()
    };
    let m = load_normal_map(&p, &h).unwrap();
    assert_eq!(m.normals, vec![Vec3::Z]);
    let c = load_color_map(&p).unwrap();
    assert_eq!(c.texels.len(), 1);
}

#[test]
fn format_comes_from_the_content_not_the_name() {
    let p = temp_path("looks-like.dat");
    image::RgbImage::from_pixel(3, 2, image::Rgb([255, 128, 128]))
        .save_with_format(&p, image::ImageFormat::Png)
        .unwrap();
    let m = load_normal_map(&p, &LoadOptions::default()).unwrap();
    assert_eq!(m.report.format, "png");
    // A PNG named .jpg is still a PNG.
    let q = temp_path("really-png.jpg");
    std::fs::copy(&p, &q).unwrap();
    assert_eq!(
        load_normal_map(&q, &LoadOptions::default())
            .unwrap()
            .report
            .format,
        "png"
    );
}

// ---------------------------------------------------------------------------------
// Formats and precision

#[test]
fn sixteen_bit_png_keeps_its_precision() {
    // Values 32768 + k differ by far less than one 8-bit step (257).
    let (w, h) = (16u32, 4u32);
    let img = image::ImageBuffer::<image::Rgb<u16>, Vec<u16>>::from_fn(w, h, |x, y| {
        let k = (y * w + x) as u16;
        image::Rgb([32768 + k, 32768 - k, 65535])
    });
    let p = temp_path("sixteen.png");
    img.save(&p).unwrap();
    let m = load_normal_map(&p, &LoadOptions::default()).unwrap();
    assert_eq!(m.report.bit_depth, 16);
    assert_eq!(m.report.channels, 3);
    for (i, n) in m.normals.iter().enumerate() {
        let c = Vec3::new(
            (32768 + i) as f32 / 65535.0,
            (32768 - i) as f32 / 65535.0,
            1.0,
        );
        let want = (2.0 * c - Vec3::ONE).normalize();
        assert!((*n - want).length() < 2e-6, "texel {i}: {n} vs {want}");
    }
    // Neighbours differ: an 8-bit reduction would have made them equal.
    assert!(m.normals[0] != m.normals[1]);
    let distinct: std::collections::HashSet<u32> =
        m.normals.iter().map(|n| n.x.to_bits()).collect();
    assert_eq!(distinct.len(), (w * h) as usize);

    // 16-bit grey as a height map keeps its steps too.
    let g = image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::from_fn(8, 1, |x, _| {
        image::Luma([30000 + x as u16])
    });
    let p = temp_path("sixteen-grey.png");
    g.save(&p).unwrap();
    let opts = LoadOptions {
        height_strength: Some(7.0),
        ..Default::default()
    };
    let m = load_normal_map(&p, &opts).unwrap();
    assert_eq!(m.report.bit_depth, 16);
    // Interior texels: a ramp of one unit per texel after scaling.
    for x in 1..7 {
        let want = Vec3::new(-1.0, 0.0, 1.0).normalize();
        assert!(
            (m.normals[x] - want).length() < 1e-4,
            "{x}: {}",
            m.normals[x]
        );
    }
}

#[test]
fn eight_bit_decoding_is_linear_and_alpha_is_ignored() {
    let p = temp_path("rgba8.png");
    image::RgbaImage::from_fn(2, 1, |x, _| {
        if x == 0 {
            image::Rgba([255, 128, 128, 0])
        } else {
            image::Rgba([64, 192, 200, 255])
        }
    })
    .save(&p)
    .unwrap();
    let m = load_normal_map(&p, &LoadOptions::default()).unwrap();
    assert_eq!((m.report.channels, m.report.bit_depth), (4, 8));
    let want = |r: f32, g: f32, b: f32| (Vec3::new(r, g, b) / 255.0 * 2.0 - Vec3::ONE).normalize();
    assert!((m.normals[0] - want(255.0, 128.0, 128.0)).length() < 1e-6);
    assert!((m.normals[1] - want(64.0, 192.0, 200.0)).length() < 1e-6);
}

#[test]
fn tga_and_jpeg_load() {
    let img = image::RgbImage::from_fn(20, 10, |x, y| {
        image::Rgb([100 + x as u8, 120 + y as u8, 240])
    });
    let t = temp_path("map.tga");
    img.save(&t).unwrap();
    let m = load_normal_map(&t, &LoadOptions::default()).unwrap();
    assert_eq!(
        (m.width, m.height, m.report.format.as_str()),
        (20, 10, "tga")
    );
    let want = (Vec3::new(105.0, 123.0, 240.0) / 255.0 * 2.0 - Vec3::ONE).normalize();
    assert!((m.at(5, 3) - want).length() < 1e-6);
    let j = temp_path("map.jpg");
    img.save(&j).unwrap();
    let m = load_normal_map(&j, &LoadOptions::default()).unwrap();
    assert_eq!(
        (m.width, m.height, m.report.format.as_str()),
        (20, 10, "jpeg")
    );
    // Lossy, but close.
    assert!(m.at(5, 3).dot(want) > 0.99);
}

#[test]
fn color_maps_are_srgb_decoded_and_grey_expands() {
    let p = temp_path("colour.png");
    image::RgbImage::from_fn(2, 1, |x, _| {
        if x == 0 {
            image::Rgb([128, 0, 255])
        } else {
            image::Rgb([10, 188, 64])
        }
    })
    .save(&p)
    .unwrap();
    let c = load_color_map(&p).unwrap();
    let srgb = |v: f32| {
        let v = v / 255.0;
        if v <= 0.04045 {
            v / 12.92
        } else {
            ((v + 0.055) / 1.055).powf(2.4)
        }
    };
    assert!((c.texels[0] - Vec3::new(srgb(128.0), 0.0, 1.0)).length() < 1e-6);
    assert!((c.texels[0].x - 0.2158605).abs() < 1e-5);
    assert!((c.texels[1] - Vec3::new(srgb(10.0), srgb(188.0), srgb(64.0))).length() < 1e-6);
    let g = temp_path("grey-colour.png");
    image::GrayImage::from_pixel(3, 3, image::Luma([128]))
        .save(&g)
        .unwrap();
    let c = load_color_map(&g).unwrap();
    assert!(
        c.texels
            .iter()
            .all(|t| (*t - Vec3::splat(srgb(128.0))).length() < 1e-6)
    );
    // EXR colour is linear as stored.
    let e = temp_path("colour.exr");
    write_exr(
        &e,
        2,
        2,
        &[
            ("R", vec![0.25; 4]),
            ("G", vec![0.5; 4]),
            ("B", vec![2.0; 4]),
        ],
        false,
    );
    let c = load_color_map(&e).unwrap();
    assert!(c.texels.iter().all(|t| *t == Vec3::new(0.25, 0.5, 2.0)));
}

#[test]
fn float_encoding_is_detected_and_can_be_overridden() {
    let (w, h) = (8, 8);
    let signed: Vec<Vec3> = (0..w * h)
        .map(|i| {
            let a = i as f32 * 0.37;
            Vec3::new(0.4 * a.cos(), 0.4 * a.sin(), 1.0).normalize()
        })
        .collect();
    let plane = |v: &[Vec3], f: fn(Vec3) -> f32| v.iter().map(|n| f(*n)).collect::<Vec<f32>>();
    let p = temp_path("signed.exr");
    write_exr(
        &p,
        w,
        h,
        &[
            ("R", plane(&signed, |n| n.x)),
            ("G", plane(&signed, |n| n.y)),
            ("B", plane(&signed, |n| n.z)),
        ],
        false,
    );
    let m = load_normal_map(&p, &LoadOptions::default()).unwrap();
    assert_eq!(m.report.float_encoding, Some(FloatEncoding::Signed));
    assert_eq!(m.report.bit_depth, 32);
    assert!(max_angle_deg(&m.normals, &signed) < 0.01);

    let q = temp_path("encoded.exr");
    write_exr(
        &q,
        w,
        h,
        &[
            ("R", plane(&signed, |n| (n.x + 1.0) / 2.0)),
            ("G", plane(&signed, |n| (n.y + 1.0) / 2.0)),
            ("B", plane(&signed, |n| (n.z + 1.0) / 2.0)),
            ("A", vec![1.0; w * h]),
        ],
        true,
    );
    let m = load_normal_map(&q, &LoadOptions::default()).unwrap();
    assert_eq!(m.report.float_encoding, Some(FloatEncoding::Encoded));
    assert_eq!((m.report.bit_depth, m.report.channels), (16, 4));
    assert!(max_angle_deg(&m.normals, &signed) < 0.2, "half precision");

    // Overridden: the encoded file read as signed gives other normals.
    let opts = LoadOptions {
        float_encoding: Some(FloatEncoding::Signed),
        ..Default::default()
    };
    let m = load_normal_map(&q, &opts).unwrap();
    assert_eq!(m.report.float_encoding, Some(FloatEncoding::Signed));
    assert!(max_angle_deg(&m.normals, &signed) > 5.0);

    // The rule's edges: all x, y in [-0.05, 0.6] with mean 0.275 is encoded; a single
    // value below -0.1 makes it signed; a mean below 0.25 too.
    use ndfscope_core::map::load::detect_float_encoding;
    let xy = vec![(-0.05f32, 0.6f32), (0.5, 0.05)];
    assert_eq!(detect_float_encoding(xy.clone()), FloatEncoding::Encoded);
    let mut below = xy.clone();
    below.push((-0.11, 0.9));
    assert_eq!(detect_float_encoding(below), FloatEncoding::Signed);
    assert_eq!(
        detect_float_encoding(vec![(0.2f32, 0.2f32)]),
        FloatEncoding::Signed
    );
    assert_eq!(
        detect_float_encoding(vec![(0.5f32, 0.5f32), (f32::NAN, -5.0)]),
        FloatEncoding::Encoded
    );
}

#[test]
fn nan_and_bad_texels_are_repaired_and_counted() {
    // Signed float normals: NaN, infinite, zero, two back-facing, the rest fine.
    let texels = [
        Vec3::new(f32::NAN, 0.0, 1.0),
        Vec3::new(0.0, f32::INFINITY, 1.0),
        Vec3::ZERO,
        Vec3::new(0.6, 0.0, -0.8),
        Vec3::new(0.0, 0.0, -1.0),
        Vec3::new(-0.3, 0.2, 0.9),
    ];
    let mut all = texels.to_vec();
    all.resize(16, Vec3::new(-0.5, -0.5, 0.7));
    let plane = |f: fn(&Vec3) -> f32| all.iter().map(f).collect::<Vec<f32>>();
    let p = temp_path("nan.exr");
    write_exr(
        &p,
        4,
        4,
        &[
            ("R", plane(|n| n.x)),
            ("G", plane(|n| n.y)),
            ("B", plane(|n| n.z)),
        ],
        false,
    );
    let m = load_normal_map(&p, &LoadOptions::default()).unwrap();
    assert_eq!(m.report.float_encoding, Some(FloatEncoding::Signed));
    assert_eq!(m.report.repaired_invalid, 3);
    assert_eq!(m.report.repaired_back_facing, 2);
    assert_eq!(&m.normals[..3], &[Vec3::Z; 3]);
    // Back-facing: keeps its azimuth, z = 1e-3 before normalising.
    assert!((m.normals[3] - Vec3::new(0.6, 0.0, 1e-3).normalize()).length() < 1e-6);
    assert!(
        m.normals
            .iter()
            .all(|n| (n.length() - 1.0).abs() < 1e-5 && n.z > 0.0)
    );
    // A NaN in a height map counts as the lowest height, not an error.
    let q = temp_path("nan-height.exr");
    let mut h = vec![0.5f32; 16];
    h[5] = f32::NAN;
    write_exr(&q, 4, 4, &[("Y", h)], false);
    let opts = LoadOptions {
        height_strength: Some(1.0),
        ..Default::default()
    };
    let m = load_normal_map(&q, &opts).unwrap();
    assert!(m.normals.iter().all(|n| n.is_finite()));
}

#[test]
fn directx_flag_flips_y() {
    let p = temp_path("dx.png");
    image::RgbImage::from_fn(5, 3, |x, y| {
        image::Rgb([60 + 30 * x as u8, 50 + 60 * y as u8, 230])
    })
    .save(&p)
    .unwrap();
    let gl = load_normal_map(&p, &LoadOptions::default()).unwrap();
    let dx = load_normal_map(
        &p,
        &LoadOptions {
            directx: true,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(dx.report.convention, Some(Convention::DirectX));
    assert_eq!(gl.report.convention, Some(Convention::OpenGl));
    for (a, b) in gl.normals.iter().zip(&dx.normals) {
        assert_eq!(*b, Vec3::new(a.x, -a.y, a.z));
    }
}
