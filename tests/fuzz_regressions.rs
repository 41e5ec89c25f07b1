//! Inputs found by fuzzing the loaders and parsers (fuzz/, see its run.sh), or crafted
//! after what fuzzing showed: each one crashed, hung or exhausted memory before the fix
//! in the loader, and must now give an error that names the file (or load correctly).
//! The inputs are made here in code; none needs the shared maps.

use std::io::Cursor;
use std::path::Path;

use ndfscope_core::Error;
use ndfscope_core::map::load::{
    LoadOptions, load_color_map_from_bytes, load_normal_map_from_bytes,
};

/// The error of a refused input, checked to name the file.
fn refused<T: std::fmt::Debug>(r: ndfscope_core::Result<T>, name: &str) -> Error {
    let e = r.expect_err("expected the input to be refused");
    let msg = e.to_string();
    assert!(msg.contains(name), "message does not name {name}: {msg}");
    e
}

/// A 1x1 OpenEXR file (ZIP, 16 scanlines a block) with `channels` half channels.
fn exr_1x1(channels: usize) -> Vec<u8> {
    use exr::prelude::*;
    let list: SmallVec<[AnyChannel<FlatSamples>; 4]> = (0..channels)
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
        .unwrap();
    v
}

/// Where the value of an EXR header attribute starts (after name, type and size).
fn exr_attribute(bytes: &[u8], key: &[u8]) -> usize {
    bytes
        .windows(key.len())
        .position(|x| x == key)
        .expect("attribute")
        + key.len()
        + 4
}

/// Sets an EXR file's data window to `w` x `h` texels and its block count to match
/// (ZIP: 16 lines a block); only the header changes.
fn patch_exr_size(bytes: &mut [u8], w: i32, h: i32) {
    let at = exr_attribute(bytes, b"dataWindow\0box2i\0");
    // box2i: xMin, yMin, xMax, yMax.
    bytes[at + 8..at + 12].copy_from_slice(&(w - 1).to_le_bytes());
    bytes[at + 12..at + 16].copy_from_slice(&(h - 1).to_le_bytes());
    let at = exr_attribute(bytes, b"chunkCount\0int\0");
    bytes[at..at + 4].copy_from_slice(&(h + 15).div_euclid(16).to_le_bytes());
}

/// The EXR decoder allocates every channel of the layer at full size before it reads a
/// block, so a header alone could ask for gigabytes: 32 half channels of 8192 x 8192
/// texels (within the per-image limits) are 4 GiB. Before the fix this 9 KB file took
/// 4.2 GB of memory and 10 s to be refused as cut short; now it is refused from the
/// header.
#[test]
fn exr_header_with_many_large_channels_is_refused_before_allocating() {
    let mut bytes = exr_1x1(32);
    patch_exr_size(&mut bytes, 8192, 8192);
    // Room for the offset table the new size implies (512 blocks), so that the file
    // gets past the header.
    bytes.extend(std::iter::repeat_n(0u8, 8 * 512));
    let p = Path::new("many_channels.exr");
    let e = refused(
        load_normal_map_from_bytes(p, &bytes, &LoadOptions::default()),
        "many_channels.exr",
    );
    assert!(e.to_string().contains("32 channels"), "{e}");
    refused(load_color_map_from_bytes(p, &bytes), "many_channels.exr");
    // The same 32 channels at 1x1 are fine: read as a colour map (the first one as grey).
    let small = exr_1x1(32);
    assert!(load_color_map_from_bytes(p, &small).is_ok());
}

/// Environments (the `env` fuzz target's loader): a Radiance header claiming
/// 100000 x 50000 texels is refused before anything of that size is allocated, a file
/// cut short and one of the wrong shape are refused, each naming the file; a small one
/// loads.
#[test]
fn environments_that_claim_too_much_or_too_little_are_refused() {
    use ndfscope_core::lighting::Environment;
    let header =
        |w: usize, h: usize| format!("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y {h} +X {w}\n");
    refused(
        Environment::from_bytes(Path::new("huge.hdr"), header(100_000, 50_000).as_bytes()),
        "huge.hdr",
    );
    let mut flat = header(16, 8).into_bytes();
    for _ in 0..16 * 8 {
        flat.extend_from_slice(&[100, 100, 60, 128]);
    }
    let env = Environment::from_bytes(Path::new("flat.hdr"), &flat).unwrap();
    assert_eq!((env.width, env.height), (16, 8));
    refused(
        Environment::from_bytes(Path::new("cut.hdr"), &flat[..flat.len() / 2]),
        "cut.hdr",
    );
    let mut square = header(8, 8).into_bytes();
    square.extend(std::iter::repeat_n([100u8, 100, 60, 128], 64).flatten());
    refused(
        Environment::from_bytes(Path::new("square.hdr"), &square),
        "square.hdr",
    );
}
