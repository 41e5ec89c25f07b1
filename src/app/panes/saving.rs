//! Saving what the panes show: the pictures side by side as PNG (composited as the
//! command line does, `ndfscope_core::export::color`), or every pane's linear values as the
//! layers of one EXR. An export never writes over an input file of the map.

use crate::app::jobs::compute::Rendered;
use crate::app::jobs::data::Source;
use ndfscope_core::export;
use ndfscope_core::methods::METHODS;
use ndfscope_core::planes::Planes;
use std::path::{Path, PathBuf};

const NOTHING: &str = "nothing to save yet";

/// Where to save: the path given, else one picked in the save dialog, else (no dialog)
/// a time-stamped name in the working directory.
#[cfg(not(target_arch = "wasm32"))]
fn target(given: Option<PathBuf>, ext: &str) -> Result<PathBuf, String> {
    Ok(given
        .or_else(|| crate::app::platform::dialog::save(&default_name(ext).display().to_string()))
        .unwrap_or_else(|| default_name(ext)))
}

/// The web build writes no files (a page has no file system).
#[cfg(target_arch = "wasm32")]
fn target(_given: Option<PathBuf>, _ext: &str) -> Result<PathBuf, String> {
    Err(crate::app::platform::web::NO_WRITES.into())
}

#[cfg(not(target_arch = "wasm32"))]
fn default_name(ext: &str) -> PathBuf {
    let t = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    PathBuf::from(format!("ndfscope-panes-{t}.{ext}"))
}

/// The shown pictures side by side (the heatmaps where `heat`) as RGB8: (pixels, width,
/// height). None when no pane has a picture.
pub fn composite(r: &Rendered, heat: bool) -> Option<(Vec<u8>, usize, usize)> {
    let rgb: Vec<(Vec<u8>, usize, usize)> = r
        .panes
        .iter()
        .filter_map(|p| {
            if heat {
                p.heat.as_ref()
            } else {
                p.radiance.as_ref()
            }
        })
        .map(|img| {
            let px = img.pixels.iter().flat_map(|c| [c.r(), c.g(), c.b()]);
            (px.collect(), img.size[0], img.size[1])
        })
        .collect();
    if rgb.is_empty() {
        return None;
    }
    let sized: Vec<(&[u8], usize, usize)> =
        rgb.iter().map(|(p, w, h)| (p.as_slice(), *w, *h)).collect();
    Some(ndfscope_core::export::color::side_by_side_sized_rgb8(
        &sized,
    ))
}

/// Save the pictures side by side as PNG; Ok(the path written) or why not.
pub fn save_png(
    r: Option<&Rendered>,
    heat: bool,
    inputs: &[PathBuf],
    path: Option<PathBuf>,
) -> Result<PathBuf, String> {
    let (rgb, w, h) = r.and_then(|r| composite(r, heat)).ok_or(NOTHING)?;
    let out = target(path, "png")?;
    write(&out, inputs, |o| export::write_png_rgb8(o, w, h, &rgb))
}

/// Save every pane's linear radiance as one EXR layer each, named by method id.
pub fn save_exr(
    r: Option<&Rendered>,
    inputs: &[PathBuf],
    path: Option<PathBuf>,
) -> Result<PathBuf, String> {
    let r = r.ok_or(NOTHING)?;
    let names = ["R", "G", "B"].map(String::from);
    let layers: Vec<(Option<String>, &Planes, &[String])> = r
        .panes
        .iter()
        .filter_map(|p| {
            let id = match p.source {
                Source::Method(i) => METHODS[i].info.id.to_string(),
                Source::GroundTruth => "ground_truth".to_string(),
            };
            p.planes.as_deref().map(|pl| (Some(id), pl, &names[..]))
        })
        .collect();
    if layers.is_empty() {
        return Err(NOTHING.into());
    }
    let out = target(path, "exr")?;
    write(&out, inputs, |o| export::write_exr_layers(o, &layers))
}

fn write(
    out: &Path,
    inputs: &[PathBuf],
    f: impl FnOnce(&Path) -> ndfscope_core::Result<()>,
) -> Result<PathBuf, String> {
    export::refuse_overwrite(out, inputs)
        .and_then(|_| f(out))
        .map(|_| out.to_path_buf())
        .map_err(|e| format!("cannot save: {e}"))
}
