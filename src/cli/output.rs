//! Output files of the commands: folders that never hold an input, atomic JSON,
//! radiance images (EXR + tone-mapped PNG), comparisons with error heatmaps, tables.

use anyhow::{Context, Result, bail};
pub use ndfscope_core::export::color::auto_exposure;
use ndfscope_core::export::color::{error_heatmap, side_by_side_rgb8, tonemap_rgb};
use ndfscope_core::export::{refuse_overwrite, write_exr_rgb, write_png_rgb8};
use ndfscope_core::measure::metrics::{self, Metrics};
use ndfscope_core::planes::Planes;
use ndfscope_core::render::Prepared;
use serde_json::{Value, json};
use std::path::{Path, PathBuf};

pub fn out_dir(dir: &Path, inputs: &[PathBuf]) -> Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("{}: cannot create the output folder", dir.display()))?;
    for i in inputs {
        if let (Ok(a), Ok(b)) = (std::fs::canonicalize(i), std::fs::canonicalize(dir))
            && a == b
        {
            bail!("{}: the output folder is an input file", dir.display());
        }
    }
    Ok(())
}

pub fn out_file(dir: &Path, name: &str, inputs: &[PathBuf]) -> Result<PathBuf> {
    let p = dir.join(name);
    refuse_overwrite(&p, inputs)?;
    Ok(p)
}

pub fn metrics_json(m: &Metrics, seconds: f64, bake: f64) -> Value {
    json!({
        "rmse": m.rmse,
        "rel_rmse": m.rel_rmse,
        "peak_rmse": m.peak_rmse,
        "mean_ratio": m.mean_ratio,
        "seconds": seconds,
        "bake_seconds": bake,
        "render_seconds": seconds - bake,
    })
}

/// Write `name`.exr and `name`.png of a radiance image.
pub fn write_radiance(
    dir: &Path,
    name: &str,
    img: &Planes,
    exposure: f32,
    inputs: &[PathBuf],
) -> Result<()> {
    write_exr_rgb(&out_file(dir, &format!("{name}.exr"), inputs)?, img)?;
    write_png_rgb8(
        &out_file(dir, &format!("{name}.png"), inputs)?,
        img.width,
        img.height,
        &tonemap_rgb(&img.data, exposure),
    )?;
    Ok(())
}

/// Write the comparison files of a set of images against a reference.
#[allow(clippy::too_many_arguments)]
pub fn write_comparison(
    dir: &Path,
    gt_name: &str,
    gt: &Planes,
    results: &[(&'static str, Planes, f64, f64)],
    exposure: Option<f32>,
    inputs: &[PathBuf],
) -> Result<(serde_json::Map<String, Value>, f32, f32)> {
    let exposure = exposure.unwrap_or_else(|| auto_exposure(gt));
    write_radiance(dir, gt_name, gt, exposure, inputs)?;
    let mut pngs = vec![tonemap_rgb(&gt.data, exposure)];
    let mut report = serde_json::Map::new();
    let scale = results
        .iter()
        .map(|(_, img, _, _)| metrics::max_abs_error(gt, img))
        .fold(0.0f32, f32::max);
    for (id, img, secs, bake) in results {
        write_radiance(dir, id, img, exposure, inputs)?;
        pngs.push(tonemap_rgb(&img.data, exposure));
        let err = metrics::signed_error(gt, img);
        write_png_rgb8(
            &out_file(dir, &format!("{id}_error.png"), inputs)?,
            img.width,
            img.height,
            &error_heatmap(&err, scale),
        )?;
        report.insert(
            id.to_string(),
            metrics_json(&metrics::compare(gt, img), *secs, *bake),
        );
    }
    let (sbs, total) = side_by_side_rgb8(&pngs, gt.width, gt.height);
    write_png_rgb8(
        &out_file(dir, "side_by_side.png", inputs)?,
        total,
        gt.height,
        &sbs,
    )?;
    Ok((report, scale, exposure))
}

pub fn write_json(path: &Path, v: &Value) -> Result<()> {
    let text = serde_json::to_string_pretty(v)?;
    ndfscope_core::export::write_atomic(path, |f| {
        use std::io::Write;
        f.write_all(text.as_bytes())
            .map_err(|e| ndfscope_core::Error::Write {
                path: path.to_path_buf(),
                source: e,
            })
    })?;
    Ok(())
}

pub fn map_json(p: &Prepared) -> Value {
    serde_json::to_value(&p.map.report).unwrap_or(Value::Null)
}

pub fn print_table(report: &serde_json::Map<String, Value>) {
    // The lobe error (compare under GGX) where any method has one; FLIP unless --no-flip.
    let lobe = report.values().any(|m| m["lobe_l2"].is_object());
    let flip = report.values().any(|m| m["flip"].is_object());
    println!(
        "{:<12} {:>12} {:>10} {:>10} {:>10} {:>9}{}{}",
        "method",
        "rmse",
        "rel_rmse",
        "peak_rmse",
        "mean_ratio",
        "seconds",
        if lobe { "    lobe_l2" } else { "" },
        if flip { "       flip" } else { "" }
    );
    for (id, m) in report {
        let g = |k: &str| m[k].as_f64().unwrap_or(f64::NAN);
        let column = |v: Option<f64>, shown: bool| match v {
            Some(v) => format!(" {v:>10.4}"),
            None if shown => format!(" {:>10}", "-"),
            None => String::new(),
        };
        let l = column(m["lobe_l2"]["rel_l2"].as_f64(), lobe);
        let f = column(m["flip"]["mean"].as_f64(), flip);
        println!(
            "{:<12} {:>12.5} {:>10.4} {:>10.4} {:>10.4} {:>9.3}{l}{f}",
            id,
            g("rmse"),
            g("rel_rmse"),
            g("peak_rmse"),
            g("mean_ratio"),
            g("seconds")
        );
    }
}
