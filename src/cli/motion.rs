//! `ndfscope render --path P --frames F [--speed S]`: every frame of a camera path, the
//! reference and each method, shimmer measured (MATH.md, "Motion: shimmer, measured";
//! the figures: ndfscope_core::measure::temporal). Writes each pane as an animated PNG,
//! side_by_side.apng, a flicker map per method, the frames as OpenEXR with --frames-exr,
//! and report.json with its "temporal" block.

use super::args::{bake_one, shading_json};
use super::output::{map_json, out_dir, out_file, write_json};
use super::render::RenderArgs;
use anyhow::{Result, bail};
use ndfscope_core::export::color::{auto_exposure, sequential, side_by_side_rgb8, tonemap_rgb};
use ndfscope_core::export::files::{write_apng_rgb8, write_exr_rgb, write_png_rgb8};
use ndfscope_core::lobes::Shading;
use ndfscope_core::map::Surface;
use ndfscope_core::measure::reference::{Halves, pixel_reference_halves};
use ndfscope_core::measure::temporal::{
    self, MethodFrames, Pattern, ReferenceFrames, TemporalFigures, frame_seed,
};
use ndfscope_core::methods::{Base, MethodEntry, MethodSettings};
use ndfscope_core::planes::Planes;
use ndfscope_core::render::paths::{CameraPath, PathKind};
use ndfscope_core::render::{self, Lookup, Perspective, Prepared};
use serde_json::{Value, json};
use std::path::PathBuf;
use std::time::Instant;

/// The seed of the independent check reference (a second reference of the same frames,
/// measured as a method: its debiased TDE must be 0 within its standard error).
const CHECK_SEED: u64 = 0x5EC0_4D5E_ED00_0001;

/// The path of `--path NAME` with --frames and --speed, and the options it cannot go with:
/// refused in one line before any work.
pub fn camera_path(a: &RenderArgs, name: &str) -> Result<CameraPath> {
    let kind: PathKind = name.parse()?;
    let path = CameraPath::new(kind, a.frames.unwrap_or(kind.default_frames()), a.speed)?;
    let not_with = [
        (a.renderer != "cpu", "--renderer gpu"),
        (a.shadows.shadows, "--shadows"),
        (a.env.env.is_some(), "--env"),
        (
            a.converge.is_some(),
            "--converge (every frame has --spp samples)",
        ),
        (a.lookup == Lookup::Hardware, "--lookup hardware"),
    ];
    for (bad, what) in not_with {
        if bad {
            bail!(
                "--path: a motion render is drawn on the CPU, without shadows or an environment; drop {what}"
            );
        }
    }
    Ok(path)
}

use super::budget::duration;

/// A progress line with the time left, from the work done so far.
fn progress(what: &str, done: usize, total: usize, started: Instant) {
    let el = started.elapsed().as_secs_f64();
    let left = el / done.max(1) as f64 * (total - done) as f64;
    eprintln!(
        "{what} {done}/{total} ({} so far, about {} left)",
        duration(el),
        duration(left)
    );
}

/// The radiance of pixel i summed over channels, 0 outside Omega, as a sequential map of
/// `v / scale` in [0, 1].
fn map_png(v: &[f32], scale: f32) -> Vec<u8> {
    v.iter()
        .flat_map(|&x| sequential((x / scale.max(1e-30)).clamp(0.0, 1.0)))
        .collect()
}

fn figures_json(f: &TemporalFigures) -> Value {
    serde_json::to_value(f).expect("figures serialise")
}

#[allow(clippy::too_many_arguments)]
pub fn render_motion(
    a: &RenderArgs,
    path: CameraPath,
    surface: Surface,
    inputs: &[PathBuf],
    s: &Shading,
    list: &[&'static MethodEntry],
    settings: &MethodSettings,
    base: Perspective,
) -> Result<()> {
    if a.spp < 2 || a.spp > 65536 {
        bail!("--spp {} must be between 2 and 65536", a.spp);
    }
    let prepared = Prepared::new(surface);
    let cams = path.cameras(&base);
    for c in &cams {
        c.validate()?;
    }
    let f = path.frames;
    let px = base.width * base.height;
    // The work's size, said first: two references (the reference and the independent
    // check), supersampling's curve (fresh and fixed, N = 1, 2, ... below --spp: about
    // twice --spp), each a sample per pixel per frame.
    let samples = f as f64 * px as f64 * (4.0 * a.spp as f64);
    let per_sample = super::budget::seconds_per_sample(&prepared, s, &base);
    super::budget::check(
        &format!(
            "{} path, {f} frames of {}x{} ({:.2e} reference samples, {} method renders)",
            path.kind.name(),
            base.width,
            base.height,
            samples,
            f * list.len()
        ),
        per_sample * samples,
        a.force,
    )?;
    out_dir(&a.out, inputs)?;
    let t0 = Instant::now();
    let started = Instant::now();
    let refs = ReferenceFrames::render(&prepared, s, &cams, a.spp, a.seed, path.loops(), &|t| {
        progress("reference frame", t + 1, f, started)
    });
    let ref_secs = t0.elapsed().as_secs_f64();
    let started = Instant::now();
    let check: Vec<Halves> = cams
        .iter()
        .enumerate()
        .map(|(t, c)| {
            let h =
                pixel_reference_halves(&prepared, s, c, a.spp, frame_seed(a.seed ^ CHECK_SEED, t));
            progress("independent reference frame", t + 1, f, started);
            h
        })
        .collect();
    let fixed = path.fixed_geometry();
    let check_fig = temporal::figures(&refs, &MethodFrames::Halves(&check), fixed);
    // The methods: one bake of the levels every frame reads, then each frame.
    let levels = cams
        .iter()
        .map(|c| prepared.perspective_levels(c))
        .filter(|r| !r.is_empty())
        .fold(None, |acc: Option<(usize, usize)>, r| match acc {
            None => Some((*r.start(), *r.end())),
            Some((lo, hi)) => Some((lo.min(*r.start()), hi.max(*r.end()))),
        })
        .map_or(1..=0, |(lo, hi)| lo..=hi);
    let mut methods: Vec<(&'static str, Vec<Planes>, f64)> = Vec::new();
    for e in list {
        let (b, _) = bake_one(&prepared, e, settings, Base::of(s), levels.clone());
        let t = Instant::now();
        let frames: Vec<Planes> = cams
            .iter()
            .map(|c| render::method_perspective(&prepared, &b, s, c))
            .collect();
        let per_frame = t.elapsed().as_secs_f64() / f as f64;
        eprintln!("{}: {f} frames, {per_frame:.3} s a frame", e.id());
        methods.push((e.id(), frames, per_frame));
    }
    let curve =
        temporal::supersampling_curve(&prepared, s, &cams, &refs, a.seed, &|m| eprintln!("{m}"));
    // Figures.
    let mut per_method = serde_json::Map::new();
    for (id, frames, secs) in &methods {
        let fg = temporal::figures(&refs, &MethodFrames::Exact(frames), fixed);
        let mut m = figures_json(&fg);
        m["seconds_per_frame"] = json!(secs);
        let mut eq = serde_json::Map::new();
        for p in Pattern::ALL {
            if let Some(q) = temporal::temporal_equivalent(&curve, p, fg.tde, *secs) {
                eq.insert(p.name().to_string(), serde_json::to_value(q)?);
            }
        }
        m["temporal_equivalent_spp"] = Value::Object(eq);
        per_method.insert(id.to_string(), m);
    }
    // Pictures: every pane's frames at one exposure (the reference's), the flicker maps on
    // one scale (the largest method's).
    let means = refs.means();
    let exposure = a
        .shading
        .exposure
        .unwrap_or_else(|| auto_exposure(&means[0]));
    let (w, h) = (base.width, base.height);
    let tone = |frames: &[Planes]| -> Vec<Vec<u8>> {
        frames
            .iter()
            .map(|p| tonemap_rgb(&p.data, exposure))
            .collect()
    };
    let mut panes: Vec<(&str, Vec<Vec<u8>>)> = vec![("supersampled", tone(&means))];
    for (id, frames, _) in &methods {
        panes.push((id, tone(frames)));
    }
    for (id, frames) in &panes {
        write_apng_rgb8(
            &out_file(&a.out, &format!("{id}.apng"), inputs)?,
            w,
            h,
            frames,
            a.fps,
        )?;
    }
    let mut sbs = Vec::with_capacity(f);
    let mut total_w = w;
    for t in 0..f {
        let row: Vec<Vec<u8>> = panes.iter().map(|(_, fr)| fr[t].clone()).collect();
        let (img, tw) = side_by_side_rgb8(&row, w, h);
        sbs.push(img);
        total_w = tw;
    }
    write_apng_rgb8(
        &out_file(&a.out, "side_by_side.apng", inputs)?,
        total_w,
        h,
        &sbs,
        a.fps,
    )?;
    let maps: Vec<(&str, Vec<f32>, Vec<f32>)> = methods
        .iter()
        .map(|(id, frames, _)| {
            let (phi, noise) = temporal::flicker_map(&refs, &MethodFrames::Exact(frames));
            (*id, phi, noise)
        })
        .collect();
    let scale = maps
        .iter()
        .flat_map(|(_, phi, _)| phi.iter().copied())
        .fold(0.0f32, f32::max);
    for (id, phi, _) in &maps {
        write_png_rgb8(
            &out_file(&a.out, &format!("{id}_flicker.png"), inputs)?,
            w,
            h,
            &map_png(phi, scale),
        )?;
    }
    if let Some((_, _, noise)) = maps.first() {
        write_png_rgb8(
            &out_file(&a.out, "reference_flicker_noise.png", inputs)?,
            w,
            h,
            &map_png(noise, scale),
        )?;
    }
    if a.frames_exr {
        let dir = a.out.join("frames");
        out_dir(&dir, inputs)?;
        for (t, hv) in refs.halves.iter().enumerate() {
            write_exr_rgb(
                &out_file(&dir, &format!("reference_a_{t:04}.exr"), inputs)?,
                &hv.a,
            )?;
            write_exr_rgb(
                &out_file(&dir, &format!("reference_b_{t:04}.exr"), inputs)?,
                &hv.b,
            )?;
        }
        for (id, frames, _) in &methods {
            for (t, img) in frames.iter().enumerate() {
                write_exr_rgb(&out_file(&dir, &format!("{id}_{t:04}.exr"), inputs)?, img)?;
            }
        }
        let omega: Vec<u8> = refs
            .omega
            .iter()
            .flat_map(|k| if *k { [255u8; 3] } else { [0u8; 3] })
            .collect();
        write_png_rgb8(&out_file(&dir, "omega.png", inputs)?, w, h, &omega)?;
    }
    let curve_json: Vec<Value> = curve
        .iter()
        .map(|p| serde_json::to_value(p).expect("points serialise"))
        .collect();
    let report = json!({
        "view": "perspective",
        "camera": base,
        "shading": shading_json(s, &a.map),
        "settings": settings,
        "map": map_json(&prepared),
        "temporal": {
            "path": path.kind.name(),
            "frames": f,
            "speed": path.speed,
            "loops": path.loops(),
            "split_defined": fixed,
            "pixels_counted": refs.omega.iter().filter(|k| **k).count(),
            "fps": a.fps,
            "reference": {
                "spp": refs.spp(),
                "rel_std_error": refs.rel_std_error(),
                "temporal_noise": refs.temporal_noise(),
                "seconds": ref_secs,
            },
            "independent_reference": figures_json(&check_fig),
            "methods": per_method,
            "supersampling": curve_json,
            "supersampling_monotone": {
                "fresh": temporal::falls_monotonically(&curve, Pattern::Fresh),
                "fixed": temporal::falls_monotonically(&curve, Pattern::Fixed),
            },
            "flicker_scale": scale,
            "exposure": exposure,
            "side_by_side_order": panes.iter().map(|(id, _)| *id).collect::<Vec<_>>(),
        },
    });
    write_json(&a.out.join("report.json"), &report)?;
    println!(
        "{} path, {f} frames, reference {} spp (relative standard error {:.4}, temporal noise {:.4})",
        path.kind.name(),
        refs.spp(),
        refs.rel_std_error(),
        refs.temporal_noise()
    );
    println!(
        "independent reference as a method: TDE^2 {:.2e} +- {:.2e} (0 within its noise)",
        check_fig.tde_squared, check_fig.tde_squared_std_error
    );
    println!(
        "{:<12} {:>8} {:>8} {:>8} {:>8}",
        "method", "TDE", "+-", "still", "shimmer"
    );
    for (id, _, _) in &methods {
        let m = &per_method[*id];
        println!(
            "{:<12} {:>8.4} {:>8.4} {:>8.4} {:>8}",
            id,
            m["tde"].as_f64().unwrap_or(f64::NAN),
            m["tde_std_error"].as_f64().unwrap_or(f64::NAN),
            m["still_rel_rmse_mean"].as_f64().unwrap_or(f64::NAN),
            m["shimmer"]
                .as_f64()
                .map_or("-".to_string(), |x| format!("{x:.4}"))
        );
    }
    eprintln!("wrote {}", a.out.display());
    Ok(())
}
