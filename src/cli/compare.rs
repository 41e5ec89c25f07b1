//! `ndfscope compare`: the texel-aligned view at one MIP level, every method against
//! the exact ground truth.

use super::args::{
    MapArgs, MethodArgs, ShadingArgs, ShadowArgs, bake_and_render_each, load_surface, method_list,
    shading, shading_json,
};
use super::output::{map_json, out_dir, print_table, write_comparison, write_json};
use anyhow::Result;
use clap::Args;
use ndfscope_core::measure::lobe_error::{LobeTruth, MAX_TEXELS};
use ndfscope_core::methods::Base;
use ndfscope_core::render::{self, Prepared};
use ndfscope_core::render::{ground_truth_env_texel_aligned, method_env_texel_aligned};
use serde_json::json;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Args, Debug)]
pub struct CompareArgs {
    #[command(flatten)]
    pub map: MapArgs,
    /// MIP level.
    #[arg(long, default_value_t = 0)]
    pub level: usize,
    #[command(flatten)]
    pub shading: ShadingArgs,
    #[command(flatten)]
    pub methods: MethodArgs,
    #[command(flatten)]
    pub shadows: ShadowArgs,
    #[command(flatten)]
    pub env: super::environment::EnvArgs,
    #[command(flatten)]
    pub parallax: super::parallax::ParallaxArgs,
    /// Output folder (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// Run even when the estimated time is past the budget (10 minutes).
    #[arg(long)]
    pub force: bool,
    /// Leave out FLIP, the perceptual figure beside rel_rmse (report.json's flip blocks
    /// and the ID_flip.png heatmaps; see docs/flip.md).
    #[arg(long)]
    pub no_flip: bool,
}

pub fn compare(a: &CompareArgs) -> Result<()> {
    let (surface, inputs) = load_surface(&a.map)?;
    let s = shading(&a.shading)?;
    let (list, settings) = method_list(&a.methods)?;
    // The shadows' flags are checked before any work.
    if a.shadows.shadows {
        a.shadows.settings()?;
        a.shadows.methods()?;
    }
    if a.shadows.shadows && a.env.env.is_some() {
        anyhow::bail!("--shadows and --env: shadows are cast by one light direction (--light)");
    }
    a.parallax.check(&s, a.env.env.is_some())?;
    let prepared = Prepared::new(surface);
    prepared.check_level(a.level)?;
    let source = a.env.read()?;
    if let Some(src) = &source {
        let probes = super::environment::EnvArgs::probes(src)?;
        // The truth under an environment sums every environment texel for every level-0
        // texel (and so do the methods that read it by quadrature, at the level): said
        // before it starts, and before a large environment is prefiltered, from probes of
        // 16 x 16 texels under two small versions of it, linear in its texel count; the
        // prefilter itself from the probes' own.
        let (ew, eh) = a.env.env_size;
        let per_texel = super::budget::seconds_per_env_texel(&s, &probes.lit, (ew, eh));
        let prefilter = super::budget::prefilter_seconds(&probes, (ew, eh));
        let (w, h) = prepared.level_size(a.level);
        let quadrature = list
            .iter()
            .filter(|m| m.info.env == ndfscope_core::methods::EnvRead::Quadrature)
            .count();
        let texels = (prepared.map.width * prepared.map.height + quadrature * w * h) as f64;
        super::budget::check(
            &format!("the truth under a {ew}x{eh} environment ({texels} texels)"),
            prefilter + per_texel * texels,
            a.force,
        )?;
    }
    let env = a.env.setup(source)?;
    let horizon = match a.shadows.shadows {
        true => Some(a.shadows.settings()?),
        false => None,
    };
    let parallax = a.parallax.setup(&a.map, &prepared, &s, horizon, a.force)?;
    out_dir(&a.out, &inputs)?;
    if let Some(e) = &env {
        e.write(&a.out, &inputs)?;
    }
    let t = Instant::now();
    let gt = match &env {
        Some(e) => {
            let started = Instant::now();
            let shown = std::sync::atomic::AtomicU32::new(0);
            ground_truth_env_texel_aligned(&prepared, &s, &e.lighting, a.level, &|f| {
                // A line every tenth, with the time left.
                let tenth = (f * 10.0).floor() as u32;
                if tenth > shown.fetch_max(tenth, std::sync::atomic::Ordering::Relaxed) && f < 1.0 {
                    let el = started.elapsed().as_secs_f64();
                    eprintln!(
                        "truth under the environment {:.0}% ({} left)",
                        f * 100.0,
                        super::budget::duration(el / f.max(1e-6) as f64 * (1.0 - f as f64))
                    );
                }
            })
        }
        None => render::ground_truth_texel_aligned(&prepared, &s, a.level),
    };
    let gt_secs = t.elapsed().as_secs_f64();
    // Under GGX, the exact lobes of the level once: each method's lobe error reads them.
    let truth = LobeTruth::new(&prepared, &s, a.level, MAX_TEXELS);
    let (w, h) = prepared.level_size(a.level);
    let mut lobe_errors = Vec::new();
    // The truth with parallax before the bakes, so that each method is read at the
    // parallax methods' points from the bake compare renders.
    let px_view = match &parallax {
        Some(px) => Some(px.prepare(&prepared, &s, a.level)?),
        None => None,
    };
    let mut px_images = Vec::new();
    // Each method holds level `a.level` alone, and one method at a time.
    let results = bake_and_render_each(
        &prepared,
        &list,
        &settings,
        Base::of(&s),
        a.level..=a.level,
        |b| {
            if let Some(v) = &px_view {
                px_images.push(v.images(&prepared, b, &s));
            }
            match &env {
                Some(e) => {
                    lobe_errors.push(None);
                    method_env_texel_aligned(&prepared, b, &s, &e.lighting, a.level)
                }
                None => {
                    lobe_errors.push(truth.as_ref().ok().and_then(|t| t.error(b, &s, w * h)));
                    render::method_texel_aligned(&prepared, b, &s, a.level)
                }
            }
        },
    );
    let (mut report, scale, exposure) = write_comparison(
        &a.out,
        "ground_truth",
        &gt,
        &results,
        a.shading.exposure,
        &inputs,
    )?;
    let flip = (!a.no_flip)
        .then(|| {
            super::flip::add_flip(
                &a.out,
                &gt,
                &results,
                exposure,
                None,
                None,
                &mut report,
                &inputs,
            )
        })
        .transpose()?;
    for ((id, ..), e) in results.iter().zip(&lobe_errors) {
        if let Some(m) = report.get_mut(*id).and_then(|m| m.as_object_mut()) {
            m.insert("lobe_l2".into(), serde_json::to_value(e)?);
        }
    }
    // The independent floor is made under the directional light only.
    let color = match env {
        None => super::colour::compare_color(
            &prepared, &s, &settings, a.level, &gt, &a.out, exposure, &inputs,
        )?,
        Some(_) => None,
    };
    let shadows = if a.shadows.shadows {
        Some(super::shadows::compare_shadows(
            &a.map, &a.shadows, &prepared, &s, a.level, &gt, &a.out, &inputs,
        )?)
    } else {
        None
    };
    let parallax = match &parallax {
        Some(px) => Some(px.compare(
            px_view.expect("prepared with the parallax"),
            &prepared,
            &s,
            &results,
            &px_images,
            &a.out,
            exposure,
            &inputs,
        )?),
        None => None,
    };
    let order: Vec<_> = std::iter::once("ground_truth")
        .chain(results.iter().map(|r| r.0))
        .collect();
    write_json(
        &a.out.join("report.json"),
        &json!({
            "methods": report,
            "view": "texel-aligned",
            "lobe_l2_missing": truth.as_ref().err().map(|e| e.to_string()),
            "lobe_l2_measures": "per method, sqrt(sum |f - g|^2 / sum |f|^2) over every half vector: the distance of its specular lobe g to the exact footprint lobe f, on lobe_l2.texels of the level's lobe_l2.of texels; GGX mixtures only (null otherwise and under Blinn-Phong)",
            "level": a.level,
            "size": [w, h],
            "shading": shading_json(&s, &a.map),
            "settings": settings,
            "ground_truth_seconds": gt_secs,
            "heatmap_scale": scale,
            "exposure": exposure,
            "flip": flip,
            "side_by_side_order": order,
            "map": map_json(&prepared),
            "shadows": shadows,
            "parallax": parallax,
            "color": color,
            "environment": env.as_ref().map(|e| e.json(gt_secs)),
        }),
    )?;
    print_table(&report);
    eprintln!("wrote {}", a.out.display());
    Ok(())
}
