//! Helpers shared by the map tests (tests/maps.rs, tests/surfaces.rs).
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use glam::Vec3;
use ndfscope_core::Error;

// ---------------------------------------------------------------------------------
// Helpers

/// A fresh path in the system's temp folder, unique per process and call.
pub fn temp_path(name: &str) -> PathBuf {
    static N: AtomicUsize = AtomicUsize::new(0);
    let k = N.fetch_add(1, Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("ndfscope-maps-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(format!("{k}-{name}"))
}

/// The maps shipped with the project (assets/maps, see its SOURCES.md): always there.
pub fn assets_maps() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/maps")
}

/// The team's larger maps folder, for the maps that are not shipped in assets/maps;
/// None (and the test is recorded as skipped, with `why`) when it is absent.
pub fn shared_maps(why: &str) -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/maps");
    if dir.is_dir() {
        Some(dir)
    } else {
        ndfscope_core::skip::skip(&format!("{} is absent: {why}", dir.display()));
        None
    }
}

/// The error's message must name the file.
pub fn assert_names_file<T: std::fmt::Debug>(r: ndfscope_core::Result<T>, path: &Path) -> Error {
    let e = r.expect_err("expected an error");
    let msg = e.to_string();
    let name = path.file_name().unwrap().to_string_lossy();
    assert!(msg.contains(&*name), "message does not name {name}: {msg}");
    e
}

pub fn write_exr(path: &Path, w: usize, h: usize, channels: &[(&str, Vec<f32>)], half: bool) {
    use exr::prelude::*;
    let list: SmallVec<[AnyChannel<FlatSamples>; 4]> = channels
        .iter()
        .map(|(name, v)| {
            let data = if half {
                FlatSamples::F16(v.iter().map(|&x| f16::from_f32(x)).collect())
            } else {
                FlatSamples::F32(v.clone())
            };
            AnyChannel::new(*name, data)
        })
        .collect();
    let layer = Layer::new(
        (w, h),
        LayerAttributes::default(),
        Encoding::FAST_LOSSLESS,
        AnyChannels::sort(list),
    );
    Image::from_layer(layer).write().to_file(path).unwrap();
}

/// CRC-32 (IEEE, as PNG uses), bit by bit.
pub fn crc32(data: &[u8]) -> u32 {
    let mut crc = 0xFFFF_FFFFu32;
    for &b in data {
        crc ^= b as u32;
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

pub fn png_chunk(out: &mut Vec<u8>, kind: &[u8; 4], data: &[u8]) {
    out.extend_from_slice(&(data.len() as u32).to_be_bytes());
    let mut body = kind.to_vec();
    body.extend_from_slice(data);
    out.extend_from_slice(&body);
    out.extend_from_slice(&crc32(&body).to_be_bytes());
}

pub fn max_angle_deg(a: &[Vec3], b: &[Vec3]) -> f32 {
    a.iter()
        .zip(b)
        // atan2 of |a x b| and a.b stays accurate for tiny angles, unlike acos.
        .map(|(x, y)| x.cross(*y).length().atan2(x.dot(*y)).to_degrees())
        .fold(0.0, f32::max)
}

pub fn temp_path_with(data: &[u8], name: &str) -> PathBuf {
    let p = temp_path(name);
    std::fs::write(&p, data).unwrap();
    p
}
