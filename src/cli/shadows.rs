//! `--shadows` of `compare`: the true lit fraction and each visibility method's, as
//! one-channel OpenEXR files, and the figures for report.json.

use super::args::{MapArgs, ShadowArgs};
use super::output::out_file;
use anyhow::Result;
use ndfscope_core::export::{write_exr_layers, write_png_rgb8};
use ndfscope_core::planes::Planes;
use ndfscope_core::render::Prepared;
use ndfscope_core::scene::Shading;
use ndfscope_core::shadows::Heights;
use ndfscope_core::shadows::figures::shadow_figures;
use ndfscope_core::shadows::vis::ShadowMapSettings;
use serde_json::{Value, json};
use std::path::{Path, PathBuf};

/// A one-channel plane in [0, 1] as OpenEXR (channel Y, `NAME.exr`) and as an 8-bit
/// grey PNG to look at (`NAME.png`, white: lit), never over an input.
fn write_grey(dir: &Path, name: &str, v: &Planes, inputs: &[PathBuf]) -> Result<()> {
    let names = ["Y".to_string()];
    let exr = format!("{name}.exr");
    write_exr_layers(&out_file(dir, &exr, inputs)?, &[(None, v, &names[..])])?;
    let rgb: Vec<u8> = v
        .data
        .iter()
        .flat_map(|x| [(x.clamp(0.0, 1.0) * 255.0).round() as u8; 3])
        .collect();
    let png = format!("{name}.png");
    write_png_rgb8(&out_file(dir, &png, inputs)?, v.width, v.height, &rgb)?;
    Ok(())
}

/// The shadows at level `k` (`unshadowed`: the level's ground truth): writes
/// OUT/visibility_truth.exr and OUT/visibility_<id>.exr (with a PNG of each), prints a
/// table and returns report.json's "shadows" block.
pub fn compare_shadows(
    map: &MapArgs,
    a: &ShadowArgs,
    p: &Prepared,
    s: &Shading,
    k: usize,
    unshadowed: &Planes,
    out: &Path,
    inputs: &[PathBuf],
) -> Result<Value> {
    let hs = a.settings()?;
    let methods = a.methods()?;
    let spec = map.spec();
    let heights = Heights::of_map(&spec.spec, &spec.options, &p.map)?;
    let ss = ShadowMapSettings::default();
    let f = shadow_figures(p, &heights, s, k, unshadowed, &hs, &ss, &methods, None)?;
    write_grey(out, "visibility_truth", &f.truth, inputs)?;
    let mut per = serde_json::Map::new();
    println!(
        "shadows: lit fraction {:.3}, independence floor {:.3} (heights: {})",
        f.lit_fraction,
        f.independence_floor,
        heights.describe()
    );
    if let Some(m) = &f.shadow_map {
        println!(
            "shadow map: level-0 test against the truth: rel RMSE {:.3}, {:.2}% of the texels off",
            m.level0_rel_rmse,
            100.0 * m.level0_mismatch
        );
    }
    println!(
        "{:<16} {:>7} {:>10} {:>10} {:>8}",
        "visibility", "floats", "rel_rmse", "shaded", "bumpy"
    );
    for m in &f.methods {
        write_grey(out, &format!("visibility_{}", m.id), &m.visibility, inputs)?;
        let bumpy = m
            .bumpy_receiver
            .map_or("-".to_string(), |b| format!("{b:.4}"));
        println!(
            "{:<16} {:>7} {:>10.4} {:>10.4} {:>8}",
            m.id, m.floats, m.rel_rmse, m.shaded_rel_rmse, bumpy
        );
        let mut e = json!({
            "floats": m.floats,
            "rel_rmse": m.rel_rmse,
            "shaded_rel_rmse": m.shaded_rel_rmse,
            "seconds": m.seconds,
        });
        if let Some(b) = m.bumpy_receiver {
            e["bumpy_receiver"] = json!(b);
        }
        per.insert(m.id.to_string(), e);
    }
    Ok(json!({
        "light": s.l().to_array(),
        "lit_fraction": f.lit_fraction,
        "height": {
            "source": heights.source.label(),
            "strength": heights.strength,
            "residual": heights.residual,
            "file": heights.companion.as_ref().map(|f| f.display().to_string()),
        },
        "horizon": {"azimuths": hs.azimuths, "thresholds": hs.thresholds, "radius": hs.radius},
        "horizon_seconds": f.horizon_seconds,
        "shadow_map": f.shadow_map.as_ref().map(|m| json!({
            "level0_rel_rmse": m.level0_rel_rmse,
            "level0_mismatch": m.level0_mismatch,
            "seconds": m.seconds,
            "esm_c": ss.esm_c,
            "vsm_bleeding": ss.vsm_bleeding,
            "rasteriser": "the height field as a mesh of two triangles a texel, projected along the light onto z = 0 and rasterised at the shadow texels' centres on the map's grid; each keeps the largest normalised height. Depth z = 1 - that; receivers tested at z_r minus a slope-scaled bias, through four bilinear taps",
        })),
        "independence_floor": f.independence_floor,
        "measures": "rel_rmse: of the method's lit fraction against the true one (visibility_truth.exr), per texel of the level; shaded_rel_rmse: of its lit fraction times the unshadowed ground truth against the shadowed ground truth; independence_floor: the true lit fraction times the unshadowed ground truth against the shadowed ground truth, the error of filtering visibility apart from shading even when both are exact; bumpy_receiver (filtered shadow-map methods): rel RMSE of the method's lit fraction, tested at the footprint's mean depth, against the same filtered map tested at each texel's own depth; floats of a shadow-map method: per shadow-map texel plus 2 per surface texel (the receiver's height and bias). Masking towards the viewer and parallax are not modelled",
        "methods": per,
    }))
}
