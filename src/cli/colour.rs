//! The colour block of `compare` (a surface with a colour map): the independent floor
//! (R_k albedo times the exact uncoloured shading) against the coupled ground truth, the
//! colour-shading covariance as a heatmap, and which methods carry colour.

use super::output::{metrics_json, out_file, write_radiance};
use anyhow::Result;
use ndfscope_core::export::color::error_heatmap;
use ndfscope_core::export::write_png_rgb8;
use ndfscope_core::lobes::Shading;
use ndfscope_core::measure::correlation::{covariance, covariance_grey, independent_floor};
use ndfscope_core::measure::metrics;
use ndfscope_core::methods::{METHODS, MethodSettings};
use ndfscope_core::planes::Planes;
use ndfscope_core::render::Prepared;
use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// `independent_floor.{exr,png}` and `color_covariance.png` in `dir`, and the report's
/// "color" block (each carrier's colour floats at `settings`); None without a colour map.
#[allow(clippy::too_many_arguments)]
pub fn compare_color(
    p: &Prepared,
    s: &Shading,
    settings: &MethodSettings,
    k: usize,
    gt: &Planes,
    dir: &Path,
    exposure: f32,
    inputs: &[PathBuf],
) -> Result<Option<Value>> {
    if p.albedo.is_none() {
        return Ok(None);
    }
    let t = Instant::now();
    let floor = independent_floor(p, s, k);
    let secs = t.elapsed().as_secs_f64();
    write_radiance(dir, "independent_floor", &floor, exposure, inputs)?;
    let cov = covariance_grey(&covariance(gt, &floor));
    let scale = cov.iter().fold(0.0f32, |m, c| m.max(c.abs()));
    write_png_rgb8(
        &out_file(dir, "color_covariance.png", inputs)?,
        gt.width,
        gt.height,
        &error_heatmap(&cov, scale),
    )?;
    let carriers: Vec<Value> = METHODS
        .iter()
        .filter_map(|m| {
            m.info.color.map(|c| {
                let floats = m.build(settings).color_channels();
                json!({"id": m.id(), "base": c.base.id, "color_floats": floats,
                       "exact_at_level0": c.exact_at_level0, "below_base": c.below_base})
            })
        })
        .collect();
    Ok(Some(json!({
        "independent_floor": metrics_json(&metrics::compare(gt, &floor), secs, 0.0),
        "independent_floor_measures": "R_k albedo times the exact uncoloured shading (kd R_k albedo R_k d(n, l) + ks R_k s(n, h)) against the coupled ground truth R_k[kd albedo d(n, l) + ks s(n, h)]: the least error of any method that filters the albedo on its own",
        "covariance_max": scale,
        "covariance_measures": "color_covariance.png: the coupled truth minus the independent floor, the mean of r, g, b per texel (kd times the footprint covariance of albedo and diffuse shading); blue = independence too bright, red = too dark, full colour at covariance_max",
        "carriers": carriers,
    })))
}
