//! `--shadows` of `compare` (the texel-aligned view) and of `render` (the perspective
//! view): the true lit fraction and each visibility method's, as one-channel OpenEXR
//! files (and PNGs), and the figures for report.json.

use super::args::{MapArgs, ShadowArgs};
use super::output::out_file;
use anyhow::Result;
use ndfscope_core::export::{write_exr_layers, write_png_rgb8};
use ndfscope_core::lobes::Shading;
use ndfscope_core::measure::noisy::{Noisy, debiased_rel_rmse};
use ndfscope_core::measure::reference::{PixelReference, pixel_reference};
use ndfscope_core::measure::shadow_figures::shadow_figures;
use ndfscope_core::planes::Planes;
use ndfscope_core::render::Perspective;
use ndfscope_core::render::Prepared;
use ndfscope_core::render::shadowed::{Shadowing, visibility_perspective, visibility_pyramid};
use ndfscope_core::shadows::Heights;
use ndfscope_core::shadows::vis::{
    HorizonSettings, ShadowMapSettings, VIS_METHODS, VisMethod, horizon_map, vis_by_id,
};
use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// A one-channel plane in [0, 1] as OpenEXR (channel Y, `NAME.exr`) and as an 8-bit
/// grey PNG to look at (`NAME.png`, white: lit), never over an input.
fn write_grey(dir: &Path, name: &str, v: &Planes, inputs: &[PathBuf]) -> Result<()> {
    let names = ["Y".to_string()];
    let exr = format!("{name}.exr");
    write_exr_layers(&out_file(dir, &exr, inputs)?, &[(None, v, &names[..])])?;
    let rgb: Vec<u8> = ndfscope_core::export::color::grey8(&v.data)
        .into_iter()
        .flat_map(|g| [g; 3])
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

/// What `render --shadows` needs besides the shadowed surface: the plain surface (the
/// unshadowed reference), the heights, the settings and the methods.
pub struct PerspectiveShadows {
    plain: Prepared,
    heights: Heights,
    hs: HorizonSettings,
    ss: ShadowMapSettings,
    methods: Vec<&'static VisMethod>,
    horizon: Option<Planes>,
    truth: Vec<f32>,
    /// The visibility method the methods' panes are shadowed with.
    pane: &'static VisMethod,
}

/// The shadowed surface `render --shadows` renders (every reference shades each
/// level-0 texel with V_x, every method multiplies by `pane`'s V^ at its taps), and
/// what its shadows block needs.
pub fn perspective_setup(
    map: &MapArgs,
    a: &ShadowArgs,
    pane: &str,
    plain: Prepared,
    s: &Shading,
) -> Result<(Prepared, PerspectiveShadows)> {
    let hs = a.settings()?;
    let ss = ShadowMapSettings::default();
    let methods = a.methods()?;
    let pane = vis_by_id(pane).ok_or_else(|| {
        let ids: Vec<_> = VIS_METHODS.iter().map(|m| m.id).collect();
        anyhow::anyhow!(
            "--pane-visibility: no visibility method '{pane}' (there are {})",
            ids.join(", ")
        )
    })?;
    let l = s.l();
    if l.z <= 0.0 {
        anyhow::bail!("--shadows needs a light above the surface (--light with z > 0)");
    }
    let spec = map.spec();
    let heights = Heights::of_map(&spec.spec, &spec.options, &plain.map)?;
    let horizon = (methods.iter().chain([&pane]).any(|m| m.horizon().is_some()))
        .then(|| horizon_map(&heights, &hs));
    let sh = Shadowing::with_panes(
        pane,
        &hs,
        &ss,
        &heights,
        &plain.map.normals,
        horizon.as_ref(),
        l,
    )?;
    let truth = sh.truth.clone();
    let shadowed = plain.without_shadowing().with_shadowing(sh);
    Ok((
        shadowed,
        PerspectiveShadows {
            plain,
            heights,
            hs,
            ss,
            methods,
            horizon,
            truth,
            pane,
        },
    ))
}

/// Channel 0 of an RGB image, as one channel.
fn grey_of(rgb: &Planes) -> Planes {
    let mut g = Planes::new(rgb.width, rgb.height, 1);
    for (o, c) in g.data.iter_mut().zip(rgb.data.chunks(3)) {
        *o = c[0];
    }
    g
}

/// `a` times `b` pixel by pixel (a grey, b RGB, both noisy and independent), with the
/// variance of the product: a^2 Var b + b^2 Var a + Var a Var b.
fn product(a: &Noisy, b: &Noisy) -> Noisy {
    let mut mean = b.mean.clone();
    let mut variance = b.variance.clone();
    for (i, (m, v)) in mean
        .data
        .iter_mut()
        .zip(variance.data.iter_mut())
        .enumerate()
    {
        let (x, vx) = (a.mean.data[i], a.variance.data[i]);
        let (y, vy) = (*m, *v);
        *m = x * y;
        *v = x * x * vy + y * y * vx + vx * vy;
    }
    Noisy { mean, variance }
}

/// The shadows block of `render --shadows` (the perspective view): against the
/// shadowed pixel reference `shadowed_ref` (the converged one the methods' figures use),
/// an unshadowed pixel reference and the true lit fraction's, each at its spp with its
/// own seed (independent, so that the debiasing holds): the independence floor and, per
/// visibility method, its visibility error (its image through each pixel's kernel
/// against the supersampled lit fraction) and shaded error (times the unshadowed
/// reference, against the shadowed one), every figure debiased for the references'
/// noise. Writes OUT/visibility_truth.exr and OUT/visibility_<m>.exr (with PNGs).
#[allow(clippy::too_many_arguments)]
pub fn render_shadows(
    ps: &PerspectiveShadows,
    s: &Shading,
    cam: &Perspective,
    shadowed_ref: &PixelReference,
    seed: u64,
    out: &Path,
    inputs: &[PathBuf],
) -> Result<Value> {
    let spp = shadowed_ref.spp;
    let mask = shadowed_ref.mask();
    let t = Instant::now();
    let unshadowed = pixel_reference(&ps.plain, s, cam, spp, seed ^ 0x5AD0_0001);
    let only = ps
        .plain
        .without_shadowing()
        .with_shadowing(Shadowing::visibility_only(ps.truth.clone()));
    let lit = pixel_reference(&only, s, cam, spp, seed ^ 0x717E_0002);
    let reference_seconds = t.elapsed().as_secs_f64();
    let floor = debiased_rel_rmse(
        &product(&lit.image, &unshadowed.image),
        &shadowed_ref.image,
        Some(&mask),
    );
    let counted: Vec<f32> = grey_of(&lit.image.mean)
        .data
        .iter()
        .zip(&mask)
        .filter(|(_, m)| **m)
        .map(|(v, _)| *v)
        .collect();
    let lit_fraction = counted.iter().map(|&v| v as f64).sum::<f64>() / counted.len().max(1) as f64;
    write_grey(out, "visibility_truth", &grey_of(&lit.image.mean), inputs)?;
    println!(
        "shadows (perspective, {spp} spp references): lit fraction {lit_fraction:.3}, \
         independence floor {:.3} (debiased); the panes shadowed by {} (heights: {})",
        floor.rel_rmse,
        ps.pane.id,
        ps.heights.describe()
    );
    println!(
        "{:<16} {:>7} {:>10} {:>10}",
        "visibility", "floats", "rel_rmse", "shaded"
    );
    let mut per = serde_json::Map::new();
    for m in &ps.methods {
        let t = Instant::now();
        let pyr = visibility_pyramid(
            m,
            &ps.hs,
            &ps.ss,
            &ps.heights,
            &ps.plain.map.normals,
            ps.horizon.as_ref(),
            s.l(),
        )?;
        let img = visibility_perspective(&ps.plain, &pyr, cam);
        let seconds = t.elapsed().as_secs_f64();
        let vis = Noisy::exact(img);
        let e = debiased_rel_rmse(&vis, &lit.image, Some(&mask));
        let shaded = debiased_rel_rmse(
            &product(&vis, &unshadowed.image),
            &shadowed_ref.image,
            Some(&mask),
        );
        write_grey(
            out,
            &format!("visibility_{}", m.id),
            &grey_of(&vis.mean),
            inputs,
        )?;
        let floats = m.floats(&ps.hs);
        println!(
            "{:<16} {:>7} {:>10.4} {:>10.4}",
            m.id, floats, e.rel_rmse, shaded.rel_rmse
        );
        per.insert(
            m.id.to_string(),
            json!({
                "floats": floats,
                "rel_rmse": e.rel_rmse,
                "rel_rmse_raw": e.rel_rmse_raw,
                "shaded_rel_rmse": shaded.rel_rmse,
                "shaded_rel_rmse_raw": shaded.rel_rmse_raw,
                "seconds": seconds,
            }),
        );
    }
    Ok(json!({
        "light": s.l().to_array(),
        "lit_fraction": lit_fraction,
        "height": {
            "source": ps.heights.source.label(),
            "strength": ps.heights.strength,
            "residual": ps.heights.residual,
            "file": ps.heights.companion.as_ref().map(|f| f.display().to_string()),
        },
        "horizon": {"azimuths": ps.hs.azimuths, "thresholds": ps.hs.thresholds, "radius": ps.hs.radius},
        "independence_floor": floor.rel_rmse,
        "independence_floor_raw": floor.rel_rmse_raw,
        "panes_visibility": ps.pane.id,
        "references": {
            "spp": spp,
            "unshadowed_rel_std_error": unshadowed.image.rel_std_error(Some(&mask)),
            "lit_fraction_rel_std_error": lit.image.rel_std_error(Some(&mask)),
            "shadowed_rel_std_error": shadowed_ref.image.rel_std_error(Some(&mask)),
            "seconds": reference_seconds,
        },
        "measures": "perspective view, every figure debiased for the references' noise (rel_rmse_raw: without). The references: the pixel reference shading each sample's level-0 texel with its true visibility V_x (the methods' figures and the split use it; their panes are their shading times the panes' visibility method at their taps), an unshadowed one and the lit fraction's (V_x averaged like the shading), each from its own samples. rel_rmse: a visibility method's lit fraction read through each pixel's kernel against the supersampled lit fraction; shaded_rel_rmse: it times the unshadowed reference against the shadowed one; independence_floor: the supersampled lit fraction times the unshadowed reference against the shadowed one. Masking towards the viewer and parallax are not modelled",
        "methods": per,
    }))
}
