//! Writes the seed corpora of the fuzz targets: small versions of the maps in a folder
//! (downscaled to 32x32 and re-encoded in each format) and crafted files (cut short,
//! claiming a huge size, 1x1, grey, NaN, ...). Usage: seed OUT_DIR [MAPS_DIR]; each
//! target's seeds go to OUT_DIR/<target>/.

use std::io::Cursor;
use std::path::{Path, PathBuf};

use exr::prelude::*;
use image::{DynamicImage, ImageFormat, imageops::FilterType};

const SIDE: u32 = 32;

struct Seeds {
    out: PathBuf,
    count: usize,
}

impl Seeds {
    fn put(&mut self, target: &str, name: &str, bytes: &[u8]) {
        let dir = self.out.join(target);
        std::fs::create_dir_all(&dir).expect("create the corpus folder");
        std::fs::write(dir.join(name), bytes).expect("write a seed");
        self.count += 1;
    }
    /// Image files go to their format's target, the colour target and the height target.
    fn put_image(&mut self, target: &str, name: &str, bytes: &[u8]) {
        self.put(target, name, bytes);
        self.put("color", name, bytes);
        self.put("height", name, bytes);
    }
}

fn encode(img: &DynamicImage, format: ImageFormat) -> Option<Vec<u8>> {
    let mut v = Vec::new();
    img.write_to(&mut Cursor::new(&mut v), format).ok()?;
    Some(v)
}

fn tga(img: &DynamicImage, rle: bool) -> Option<Vec<u8>> {
    let mut v = Vec::new();
    let enc = image::codecs::tga::TgaEncoder::new(&mut v);
    let enc = if rle { enc } else { enc.disable_rle() };
    img.write_with_encoder(enc).ok()?;
    Some(v)
}

/// Every small variant of one decoded image: PNG 8 and 16 bit (RGB, RGBA, grey), JPEG
/// (RGB, grey), TGA (RLE and raw) and EXR (half and float).
fn variants(seeds: &mut Seeds, stem: &str, img: &DynamicImage) {
    let img = img.resize_exact(SIDE, SIDE, FilterType::Triangle);
    let forms = [
        ("rgb8", DynamicImage::ImageRgb8(img.to_rgb8())),
        ("rgba8", DynamicImage::ImageRgba8(img.to_rgba8())),
        ("grey8", DynamicImage::ImageLuma8(img.to_luma8())),
        ("greya8", DynamicImage::ImageLumaA8(img.to_luma_alpha8())),
        ("rgb16", DynamicImage::ImageRgb16(img.to_rgb16())),
        ("rgba16", DynamicImage::ImageRgba16(img.to_rgba16())),
        ("grey16", DynamicImage::ImageLuma16(img.to_luma16())),
    ];
    for (kind, f) in &forms {
        let target = if kind.ends_with("16") {
            "png16"
        } else {
            "png8"
        };
        if let Some(b) = encode(f, ImageFormat::Png) {
            seeds.put_image(target, &format!("{stem}_{kind}.png"), &b);
        }
        if matches!(*kind, "rgb8" | "grey8") {
            if let Some(b) = encode(f, ImageFormat::Jpeg) {
                seeds.put_image("jpeg", &format!("{stem}_{kind}.jpg"), &b);
            }
        }
        if kind.ends_with('8') {
            for rle in [true, false] {
                if let Some(b) = tga(f, rle) {
                    let r = if rle { "rle" } else { "raw" };
                    seeds.put_image("tga", &format!("{stem}_{kind}_{r}.tga"), &b);
                }
            }
        }
    }
    let rgb = img.to_rgb32f();
    let planes: Vec<Vec<f32>> = (0..3)
        .map(|c| rgb.pixels().map(|p| p.0[c]).collect())
        .collect();
    write_exr_variants(
        seeds,
        stem,
        SIDE as usize,
        SIDE as usize,
        &["R", "G", "B"],
        &planes,
    );
    write_exr_variants(
        seeds,
        &format!("{stem}_y"),
        SIDE as usize,
        SIDE as usize,
        &["Y"],
        &planes[..1],
    );
}

/// EXR files of the planes under several compressions, in half and in float.
fn write_exr_variants(
    seeds: &mut Seeds,
    stem: &str,
    w: usize,
    h: usize,
    names: &[&str],
    planes: &[Vec<f32>],
) {
    let encodings = [
        ("none", Encoding::UNCOMPRESSED),
        ("rle", Encoding::FAST_LOSSLESS),
        ("zip", Encoding::SMALL_LOSSLESS),
        ("piz", Encoding::SMALL_FAST_LOSSLESS),
        (
            "pxr24",
            Encoding {
                compression: Compression::PXR24,
                ..Encoding::UNCOMPRESSED
            },
        ),
        (
            "b44",
            Encoding {
                compression: Compression::B44,
                ..Encoding::UNCOMPRESSED
            },
        ),
    ];
    for half in [true, false] {
        for (ename, enc) in &encodings {
            // The exr crate's B44 writer fails on blocks less than 4 texels high.
            if *ename == "b44" && h < 4 {
                continue;
            }
            // Large images only run-length encoded, to keep the seeds small.
            if w * h > 4096 && *ename != "rle" {
                continue;
            }
            let list: SmallVec<[AnyChannel<FlatSamples>; 4]> = names
                .iter()
                .zip(planes)
                .map(|(n, p)| {
                    let data = if half {
                        FlatSamples::F16(p.iter().map(|&v| f16::from_f32(v)).collect())
                    } else {
                        FlatSamples::F32(p.clone())
                    };
                    AnyChannel::new(*n, data)
                })
                .collect();
            let layer = Layer::new(
                (w, h),
                LayerAttributes::named("normal"),
                *enc,
                AnyChannels::sort(list),
            );
            let image = Image::from_layer(layer);
            let mut v = Vec::new();
            if image.write().to_buffered(Cursor::new(&mut v)).is_ok() {
                let t = if half { "half" } else { "float" };
                seeds.put_image("exr", &format!("{stem}_{t}_{ename}.exr"), &v);
                // The environment loader reads OpenEXR too (and refuses what is not 2:1).
                seeds.put("env", &format!("{stem}_{t}_{ename}.exr"), &v);
            }
        }
    }
}

/// A 1x1 EXR (ZIP, 16 lines a block) with `n` half channels.
fn exr_1x1_channels(n: usize) -> Vec<u8> {
    let list: SmallVec<[AnyChannel<FlatSamples>; 4]> = (0..n)
        .map(|i| {
            AnyChannel::new(
                format!("c{i:02}").as_str(),
                FlatSamples::F16(vec![f16::ONE]),
            )
        })
        .collect();
    let layer = Layer::new(
        (1, 1),
        LayerAttributes::default(),
        Encoding::SMALL_LOSSLESS,
        AnyChannels::sort(list),
    );
    let mut v = Vec::new();
    Image::from_layer(layer)
        .write()
        .to_buffered(Cursor::new(&mut v))
        .expect("write an EXR");
    v
}

/// CRC-32 of PNG chunks (ISO 3309), bit by bit.
fn crc32(data: &[u8]) -> u32 {
    let mut c = 0xffff_ffffu32;
    for &b in data {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xedb8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
    }
    !c
}

fn png_chunk(out: &mut Vec<u8>, kind: &[u8; 4], data: &[u8]) {
    out.extend_from_slice(&(data.len() as u32).to_be_bytes());
    let mut body = kind.to_vec();
    body.extend_from_slice(data);
    out.extend_from_slice(&body);
    out.extend_from_slice(&crc32(&body).to_be_bytes());
}

/// A PNG with a valid IHDR claiming `w` x `h` and no image data.
fn png_header_only(w: u32, h: u32, depth: u8, colour: u8) -> Vec<u8> {
    let mut v = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut ihdr = Vec::new();
    ihdr.extend_from_slice(&w.to_be_bytes());
    ihdr.extend_from_slice(&h.to_be_bytes());
    ihdr.extend_from_slice(&[depth, colour, 0, 0, 0]);
    png_chunk(&mut v, b"IHDR", &ihdr);
    png_chunk(&mut v, b"IEND", &[]);
    v
}

fn crafted(seeds: &mut Seeds) {
    // Radiance .hdr environments: a flat 16x8 one, one whose header claims a huge size,
    // one cut short, one with run-length scanlines.
    let header =
        |w: usize, h: usize| format!("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y {h} +X {w}\n");
    let mut flat = header(16, 8).into_bytes();
    for i in 0..16 * 8 {
        flat.extend_from_slice(&[(i % 200) as u8 + 20, 100, 60, 128]);
    }
    seeds.put("env", "flat.hdr", &flat);
    seeds.put("env", "cut.hdr", &flat[..flat.len() / 2]);
    seeds.put("env", "huge.hdr", header(100_000, 50_000).as_bytes());
    let mut rle = header(16, 8).into_bytes();
    for _ in 0..8 {
        rle.extend_from_slice(&[2, 2, 0, 16]);
        for _ in 0..4 {
            rle.extend_from_slice(&[128 + 16, 90]);
        }
    }
    seeds.put("env", "rle.hdr", &rle);
    // A 1x1 16-bit PNG, a grey 8-bit PNG, a truncated PNG, huge headers.
    let one16 = DynamicImage::ImageRgb16(image::ImageBuffer::from_pixel(
        1,
        1,
        image::Rgb([40000u16, 30000, 65535]),
    ));
    let png1 = encode(&one16, ImageFormat::Png).unwrap();
    seeds.put_image("png16", "one_16bit.png", &png1);
    let grey = DynamicImage::ImageLuma8(image::ImageBuffer::from_fn(8, 8, |x, y| {
        image::Luma([(x * 30 + y * 3) as u8])
    }));
    let gpng = encode(&grey, ImageFormat::Png).unwrap();
    seeds.put_image("png8", "grey8.png", &gpng);
    seeds.put_image("png8", "truncated.png", &gpng[..gpng.len() / 2]);
    seeds.put_image("png16", "truncated16.png", &png1[..png1.len() - 10]);
    seeds.put_image(
        "png8",
        "huge_100000.png",
        &png_header_only(100_000, 100_000, 8, 2),
    );
    seeds.put_image("png8", "big_8192.png", &png_header_only(8192, 8192, 8, 6));
    seeds.put_image("png16", "huge16.png", &png_header_only(16385, 1, 16, 2));
    let palette = DynamicImage::ImageRgb8(image::ImageBuffer::from_pixel(
        4,
        4,
        image::Rgb([128u8, 128, 255]),
    ));
    seeds.put_image(
        "jpeg",
        "flat.jpg",
        &encode(&palette, ImageFormat::Jpeg).unwrap(),
    );
    let jpg = encode(&palette, ImageFormat::Jpeg).unwrap();
    seeds.put_image("jpeg", "truncated.jpg", &jpg[..jpg.len() / 2]);
    // TGA: a header claiming 65535x65535, then nothing.
    let mut t = vec![0u8, 0, 2, 0, 0, 0, 0, 0, 0, 0, 0, 0];
    t.extend_from_slice(&[0xff, 0xff, 0xff, 0xff, 24, 0]);
    seeds.put_image("tga", "huge.tga", &t);
    seeds.put_image("tga", "flat_rle.tga", &tga(&palette, true).unwrap());
    // EXR with NaN and infinity, and one wider than the limit.
    let n = 4 * 4;
    let mut nan = vec![vec![0.5f32; n], vec![0.5; n], vec![1.0; n]];
    nan[0][3] = f32::NAN;
    nan[1][5] = f32::INFINITY;
    nan[2][7] = f32::NEG_INFINITY;
    write_exr_variants(seeds, "nan", 4, 4, &["R", "G", "B"], &nan);
    let xy = vec![vec![-0.2f32; n], vec![0.3; n]];
    write_exr_variants(seeds, "xy", 4, 4, &["X", "Y"], &xy);
    write_exr_variants(seeds, "wide", 20_000, 1, &["Y"], &[vec![0.0; 20_000]]);
    // 32 half channels at 1x1, then the header patched to 8192x8192: the decoder would
    // allocate every channel (4 GiB) before finding the blocks missing.
    let mut many = exr_1x1_channels(32);
    let key = b"dataWindow\0box2i\0";
    if let Some(at) = many.windows(key.len()).position(|x| x == key) {
        let at = at + key.len() + 4;
        many[at + 8..at + 12].copy_from_slice(&8191i32.to_le_bytes());
        many[at + 12..at + 16].copy_from_slice(&8191i32.to_le_bytes());
        // The block count the new size implies (16 lines a block), and room for its
        // offset table.
        let key = b"chunkCount\0int\0";
        if let Some(at) = many.windows(key.len()).position(|x| x == key) {
            let at = at + key.len() + 4;
            many[at..at + 4].copy_from_slice(&512i32.to_le_bytes());
        }
        many.extend(std::iter::repeat_n(0u8, 8 * 512));
        seeds.put_image("exr", "many_channels.exr", &many);
    }
    // Text and nothing.
    seeds.put_image("png8", "text.png", b"not an image\n");
    // Parsers.
    for (i, s) in [
        "1,2,3",
        " -0.5, 0.3,0.8",
        "1e40,0,1",
        "nan,1,2",
        "inf,1",
        "0.5,0.5",
        "512x320",
        "64",
        "7X9",
        "0x4",
        "3,4",
        "-1,2",
        "18446744073709551616x1",
        "",
        ",",
        "1,,2",
    ]
    .iter()
    .enumerate()
    {
        seeds.put("parse", &format!("p{i}"), s.as_bytes());
    }
    let mut specs: Vec<String> = ndfscope_core::map::BUILTINS
        .iter()
        .flat_map(|b| [format!("{}@8x8", b.name), format!("{}@3x5", b.name)])
        .collect();
    specs.extend(
        [
            "tiles@100000x100000",
            "tiles@16385x1",
            "tiles@8193x8192",
            "nope@4",
            "tiles@0x4",
            "tiles@4x",
            "tiles@",
            "@8",
            "tiles@1x1",
        ]
        .map(String::from),
    );
    for (i, s) in specs.iter().enumerate() {
        seeds.put("builtin", &format!("b{i}"), s.as_bytes());
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let Some(out) = args.get(1) else {
        eprintln!("usage: seed OUT_DIR [MAPS_DIR]");
        std::process::exit(2);
    };
    let mut seeds = Seeds {
        out: PathBuf::from(out),
        count: 0,
    };
    if let Some(maps) = args.get(2) {
        let mut files: Vec<_> = std::fs::read_dir(maps)
            .map(|d| d.filter_map(|e| e.ok()).map(|e| e.path()).collect())
            .unwrap_or_default();
        files.sort();
        for path in files {
            let stem = path
                .file_stem()
                .and_then(|s| s.to_str())
                .unwrap_or("map")
                .to_string();
            match path.extension().and_then(|e| e.to_str()) {
                Some("png" | "jpg" | "jpeg" | "tga") => match image::open(&path) {
                    Ok(img) => variants(&mut seeds, &stem, &img),
                    Err(e) => eprintln!("{}: skipped: {e}", path.display()),
                },
                Some("exr") => seed_exr(&mut seeds, &stem, &path),
                _ => {}
            }
        }
    }
    crafted(&mut seeds);
    meshes(&mut seeds);
    println!("{} seed files in {}", seeds.count, seeds.out.display());
}

/// The top-left 32x32 of every channel of an EXR file, written back in half and float.
fn seed_exr(seeds: &mut Seeds, stem: &str, path: &Path) {
    let img = match read_first_flat_layer_from_file(path) {
        Ok(i) => i,
        Err(e) => {
            eprintln!("{}: skipped: {e}", path.display());
            return;
        }
    };
    let layer = img.layer_data;
    let (w, h) = (layer.size.width(), layer.size.height());
    let (cw, ch) = (w.min(SIDE as usize), h.min(SIDE as usize));
    let mut names = Vec::new();
    let mut planes = Vec::new();
    for c in layer.channel_data.list.iter() {
        let all: Vec<f32> = c.sample_data.values_as_f32().collect();
        let mut p = Vec::with_capacity(cw * ch);
        for y in 0..ch {
            p.extend_from_slice(&all[y * w..y * w + cw]);
        }
        names.push(c.name.to_string());
        planes.push(p);
    }
    let names: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
    write_exr_variants(seeds, stem, cw, ch, &names, &planes);
}

fn base64(b: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in b.chunks(3) {
        let n = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            s.push(if k <= c.len() {
                A[(n >> (18 - 6 * k) & 63) as usize] as char
            } else {
                '='
            });
        }
    }
    s
}

/// glTF seeds for the mesh target: a quad (positions, normals, texcoords, tangents,
/// u16 indices) as an embedded .gltf and as a .glb, without tangents, without normals,
/// with a node transform, as lines, cut short, and a sparse accessor.
fn meshes(seeds: &mut Seeds) {
    let mut bin = Vec::new();
    let f = |bin: &mut Vec<u8>, v: &[f32]| v.iter().for_each(|x| bin.extend(x.to_le_bytes()));
    f(&mut bin, &[0., 0., 0., 1., 0., 0., 1., 1., 0., 0., 1., 0.]); // 0: 48
    f(&mut bin, &[0., 0., 1., 0., 0., 1., 0., 0., 1., 0., 0., 1.]); // 48: 48
    f(&mut bin, &[0., 1., 1., 1., 1., 0., 0., 0.]); // 96: 32
    f(
        &mut bin,
        &[
            1., 0., 0., 1., 1., 0., 0., 1., 1., 0., 0., 1., 1., 0., 0., 1.,
        ],
    ); // 128: 64
    [0u16, 1, 2, 0, 2, 3]
        .iter()
        .for_each(|i| bin.extend(i.to_le_bytes())); // 192: 12
    let views = r#""bufferViews":[{"buffer":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":48},{"buffer":0,"byteOffset":96,"byteLength":32},{"buffer":0,"byteOffset":128,"byteLength":64},{"buffer":0,"byteOffset":192,"byteLength":12}]"#;
    let accessors = r#""accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3"},{"bufferView":1,"componentType":5126,"count":4,"type":"VEC3"},{"bufferView":2,"componentType":5126,"count":4,"type":"VEC2"},{"bufferView":3,"componentType":5126,"count":4,"type":"VEC4"},{"bufferView":4,"componentType":5123,"count":6,"type":"SCALAR"}]"#;
    let json = |attrs: &str, mode: u32, node: &str, buffer: &str| {
        format!(
            r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0{node}}}],"meshes":[{{"primitives":[{{"attributes":{{{attrs}}},"indices":4,"mode":{mode},"material":0}}]}}],"materials":[{{"normalTexture":{{"index":0}}}}],"textures":[{{"source":0}}],"images":[{{"uri":"n.png"}}],{accessors},{views},"buffers":[{buffer}]}}"#
        )
    };
    let embedded = format!(
        r#"{{"byteLength":{},"uri":"data:application/octet-stream;base64,{}"}}"#,
        bin.len(),
        base64(&bin)
    );
    let glb_buffer = format!(r#"{{"byteLength":{}}}"#, bin.len());
    let all = r#""POSITION":0,"NORMAL":1,"TEXCOORD_0":2,"TANGENT":3"#;
    let glb = |json: String| {
        let mut j = json.into_bytes();
        while !j.len().is_multiple_of(4) {
            j.push(b' ');
        }
        let total = 12 + 8 + j.len() + 8 + bin.len();
        let mut out = Vec::new();
        out.extend(b"glTF");
        out.extend(2u32.to_le_bytes());
        out.extend((total as u32).to_le_bytes());
        out.extend((j.len() as u32).to_le_bytes());
        out.extend(b"JSON");
        out.extend(j);
        out.extend((bin.len() as u32).to_le_bytes());
        out.extend(b"BIN\0");
        out.extend(&bin);
        out
    };
    seeds.put("mesh", "quad.gltf", json(all, 4, "", &embedded).as_bytes());
    let quad = glb(json(all, 4, "", &glb_buffer));
    seeds.put("mesh", "quad.glb", &quad);
    seeds.put("mesh", "cut.glb", &quad[..quad.len() - 40]);
    let no_tangent = r#""POSITION":0,"NORMAL":1,"TEXCOORD_0":2"#;
    seeds.put(
        "mesh",
        "no-tangent.glb",
        &glb(json(no_tangent, 4, "", &glb_buffer)),
    );
    let no_normal = r#""POSITION":0,"TEXCOORD_0":2"#;
    seeds.put(
        "mesh",
        "no-normal.glb",
        &glb(json(no_normal, 4, "", &glb_buffer)),
    );
    let node = r#","translation":[1,2,3],"rotation":[0,0,0.7071068,0.7071068],"scale":[-2,1,1]"#;
    seeds.put("mesh", "node.glb", &glb(json(all, 4, node, &glb_buffer)));
    seeds.put("mesh", "lines.glb", &glb(json(all, 1, "", &glb_buffer)));
    // POSITION without a buffer view: zeros, vertices 1 and 2 set by sparse values.
    let sparse = json(all, 4, "", &embedded).replace(
        r#"{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3"}"#,
        r#"{"componentType":5126,"count":4,"type":"VEC3","sparse":{"count":2,"indices":{"bufferView":4,"componentType":5123},"values":{"bufferView":0,"byteOffset":12}}}"#,
    );
    seeds.put("mesh", "sparse.gltf", sparse.as_bytes());
}
