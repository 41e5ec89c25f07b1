//! Errors of a method's image against the ground truth (same size, 3 channels).
//!
//! - `rmse`: root mean square of the difference over every pixel and channel.
//! - `rel_rmse`: RMSE / RMS of the ground truth. The RMS is tiny where a sharp lobe
//!   misses every normal (alpha = 512 and a grazing half vector), so report
//! - `peak_rmse`: RMSE / max of the ground truth, beside it.
//! - `mean_ratio`: mean of the method / mean of the ground truth (energy; 1 is right).

use crate::planes::Planes;

#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Metrics {
    pub rmse: f64,
    pub rel_rmse: f64,
    pub peak_rmse: f64,
    pub mean_ratio: f64,
}

/// Metrics of `img` against `gt`. Ratios whose denominator is zero are reported as 0
/// when the numerator is zero too, else as infinity.
pub fn compare(gt: &Planes, img: &Planes) -> Metrics {
    assert_eq!(
        (gt.width, gt.height, gt.channels),
        (img.width, img.height, img.channels)
    );
    let n = gt.data.len().max(1) as f64;
    let (mut se, mut sg2, mut sg, mut si, mut mx) = (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (&g, &i) in gt.data.iter().zip(&img.data) {
        let (g, i) = (g as f64, i as f64);
        se += (i - g) * (i - g);
        sg2 += g * g;
        sg += g;
        si += i;
        mx = mx.max(g);
    }
    let rmse = (se / n).sqrt();
    let rms = (sg2 / n).sqrt();
    let ratio = |a: f64, b: f64| {
        if b > 0.0 {
            a / b
        } else if a == 0.0 {
            0.0
        } else {
            f64::INFINITY
        }
    };
    Metrics {
        rmse,
        rel_rmse: ratio(rmse, rms),
        peak_rmse: ratio(rmse, mx),
        mean_ratio: if sg > 0.0 {
            si / sg
        } else if si == 0.0 {
            1.0
        } else {
            f64::INFINITY
        },
    }
}

/// Signed per-pixel error (mean over channels) of `img` against `gt`.
pub fn signed_error(gt: &Planes, img: &Planes) -> Vec<f32> {
    let c = gt.channels;
    gt.data
        .chunks_exact(c)
        .zip(img.data.chunks_exact(c))
        .map(|(g, i)| i.iter().zip(g).map(|(a, b)| a - b).sum::<f32>() / c as f32)
        .collect()
}

/// Largest absolute per-pixel error.
pub fn max_abs_error(gt: &Planes, img: &Planes) -> f32 {
    signed_error(gt, img)
        .into_iter()
        .fold(0.0, |m, e| m.max(e.abs()))
}
