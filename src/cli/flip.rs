//! ꟻLIP, NVIDIA's perceptual difference (Andersson et al. 2020), of every method's image
//! against the reference's, beside the relative RMSE: `compare` and `render` write each
//! method's mean in report.json (`methods.ID.flip`) and its heatmap `ID_flip.png`, and
//! report.json's `flip` block says how it was measured.
//!
//! The LDR form, on the images the panes show: radiance times 2^exposure, Reinhard, the
//! sRGB curve, 8 bits (`color::tonemap`, the PNGs beside report.json), the same exposure
//! for the reference and every method. FLIP's own default viewing: 67 pixels per degree
//! (a 0.7 m wide, 3840 pixel monitor seen from 0.7 m). The code is NVIDIA's reference C++
//! through the `nv-flip` crate.
//!
//! Self-contained (no `super::`), so that tests/flip.rs can include it.

use anyhow::Result;
use ndfscope_core::export::color::tonemap_rgb;
use ndfscope_core::export::{refuse_overwrite, write_png_rgb8};
use ndfscope_core::measure::noisy::Noisy;
use ndfscope_core::planes::Planes;
use rayon::prelude::*;
use serde_json::{Map, Value, json};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// FLIP's default pixels per degree of visual angle (nv-flip's constant, FLIP's own).
pub const PIXELS_PER_DEGREE: f32 = nv_flip::DEFAULT_PIXELS_PER_DEGREE;
/// The viewing FLIP's default stands for: distance to the monitor, its width, its
/// horizontal resolution (`nv_flip::pixels_per_degree` of these is 67.02).
pub const VIEW_DISTANCE_M: f32 = 0.7;
pub const MONITOR_WIDTH_M: f32 = 0.7;
pub const MONITOR_WIDTH_PX: f32 = 3840.0;

/// The per-pixel FLIP error, in [0, 1], of `test` against `reference`: tightly packed
/// sRGB RGB8 images of `width` x `height`, row by row from the top left.
pub fn error_map(reference: &[u8], test: &[u8], width: usize, height: usize) -> Vec<f32> {
    assert_eq!(reference.len(), width * height * 3);
    assert_eq!(test.len(), width * height * 3);
    let (w, h) = (width as u32, height as u32);
    let r = nv_flip::FlipImageRgb8::with_data(w, h, reference);
    let t = nv_flip::FlipImageRgb8::with_data(w, h, test);
    nv_flip::flip(r, t, PIXELS_PER_DEGREE).to_vec()
}

/// The mean of an error map over the pixels of `mask` (every pixel with None; 0 with
/// none), in f64.
pub fn mean(map: &[f32], mask: Option<&[bool]>) -> f64 {
    let (mut sum, mut n) = (0.0f64, 0usize);
    for (i, &v) in map.iter().enumerate() {
        if mask.is_none_or(|m| m[i]) {
            sum += v as f64;
            n += 1;
        }
    }
    if n == 0 { 0.0 } else { sum / n as f64 }
}

/// FLIP's heatmap of an error map as RGB8: its magma scale (nv-flip's table, the one
/// FLIP's own tool writes), black at 0 to pale yellow at 1.
pub fn heatmap(map: &[f32], width: usize, height: usize) -> Vec<u8> {
    let img = nv_flip::FlipImageFloat::with_data(width as u32, height as u32, map);
    img.apply_color_lut(&nv_flip::magma_lut()).to_vec()
}

/// A radiance image as the panes show it, and so as FLIP reads it.
pub fn ldr(img: &Planes, exposure: f32) -> Vec<u8> {
    assert_eq!(img.channels, 3);
    tonemap_rgb(&img.data, exposure)
}

/// FLIP of each method in `results` against `reference`, both tone-mapped at `exposure`:
/// writes `ID_flip.png` in `dir`, sets `report[ID]["flip"]` to the method's mean over
/// `mask` (every pixel with None) and its heatmap's name, and returns report.json's
/// `flip` block. With `noisy` (render's supersampled reference), the block also holds the
/// FLIP of the reference's two halves against each other: the floor its noise sets.
#[allow(clippy::too_many_arguments)]
pub fn add_flip(
    dir: &Path,
    reference: &Planes,
    results: &[(&'static str, Planes, f64, f64)],
    exposure: f32,
    mask: Option<&[bool]>,
    noisy: Option<(&Noisy, usize)>,
    report: &mut Map<String, Value>,
    inputs: &[PathBuf],
) -> Result<Value> {
    let t = Instant::now();
    let (w, h) = (reference.width, reference.height);
    let r = ldr(reference, exposure);
    // One comparison a method, in parallel (FLIP's C++ is single-threaded here), each
    // heatmap written as soon as it is made.
    let means: Vec<(String, f64)> = results
        .par_iter()
        .map(|(id, img, ..)| {
            let map = error_map(&r, &ldr(img, exposure), w, h);
            let name = format!("{id}_flip.png");
            let path = dir.join(&name);
            refuse_overwrite(&path, inputs)?;
            write_png_rgb8(&path, w, h, &heatmap(&map, w, h))?;
            Ok((name, mean(&map, mask)))
        })
        .collect::<Result<_>>()?;
    for ((id, ..), (name, mean)) in results.iter().zip(means) {
        if let Some(m) = report.get_mut(*id).and_then(|m| m.as_object_mut()) {
            m.insert("flip".into(), json!({"mean": mean, "heatmap": name}));
        }
    }
    let floor = noisy.map(|(n, spp)| {
        let (a, b) = halves(n);
        let map = error_map(&ldr(&a, exposure), &ldr(&b, exposure), w, h);
        json!({
            "halves_mean": mean(&map, mask),
            "spp_each": spp / 2,
            "measures": "the FLIP of the supersampled reference's two independent halves against each other, tone-mapped as the methods are: the floor the reference's noise sets. The halves differ by twice the standard deviation of their mean's noise, so this is above what that noise adds to a method's FLIP",
            "halves_rebuilt": "the render keeps the reference's mean G and per-pixel variance V = (a - b)^2 / 4, not a and b: they are rebuilt as G + s sqrt(V) and G - s sqrt(V), one random sign s a pixel for its three channels: each pixel's own two halves (max and min of each channel), in an order as random as the true one. Exact where a pixel's channels differ in the same direction (white light); under --converge V pools the rounds, so the pair has the halves' spread on average, not pixel by pixel",
        })
    });
    let counted = mask.map_or(w * h, |m| m.iter().filter(|&&c| c).count());
    Ok(json!({
        "measures": "NVIDIA's FLIP (LDR; nv-flip 0.1.2, the reference C++) of each method's image against the reference's, per pixel in [0, 1] (0: no visible difference); methods.ID.flip.mean is its mean over the pixels the figures count, ID_flip.png its heatmap (FLIP's magma scale, black 0 to pale yellow 1)",
        "input": "the tone-mapped images the panes show (the PNGs): radiance times 2^exposure, Reinhard x / (1 + x), sRGB, 8 bits; the same exposure for the reference and every method",
        "exposure": exposure,
        "pixels_per_degree": PIXELS_PER_DEGREE,
        "viewing": {
            "distance_m": VIEW_DISTANCE_M,
            "monitor_width_m": MONITOR_WIDTH_M,
            "monitor_width_px": MONITOR_WIDTH_PX,
            "pixels_per_degree": nv_flip::pixels_per_degree(VIEW_DISTANCE_M, MONITOR_WIDTH_PX, MONITOR_WIDTH_M),
            "note": "FLIP's default; one image pixel is one monitor pixel",
        },
        "pixels": counted,
        "size": [w, h],
        "reference_noise": floor,
        "seconds": t.elapsed().as_secs_f64(),
    }))
}

/// Two images with the spread of a noisy reference's halves (see `halves_rebuilt` in
/// [`add_flip`]): G + s sqrt(V) and G - s sqrt(V), s = +-1 from a hash of the pixel.
pub fn halves(n: &Noisy) -> (Planes, Planes) {
    let (mut a, mut b) = (n.mean.clone(), n.mean.clone());
    let c = n.mean.channels;
    for (p, ((ra, rb), rv)) in a
        .data
        .chunks_mut(c)
        .zip(b.data.chunks_mut(c))
        .zip(n.variance.data.chunks(c))
        .enumerate()
    {
        let s = if splitmix(p as u64) >> 63 == 0 {
            1.0
        } else {
            -1.0
        };
        for ((x, y), v) in ra.iter_mut().zip(rb.iter_mut()).zip(rv) {
            let d = s * v.max(0.0).sqrt();
            *x += d;
            *y -= d;
        }
    }
    (a, b)
}

fn splitmix(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}
