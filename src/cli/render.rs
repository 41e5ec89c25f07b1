//! `ndfscope render`: the perspective view of the tiled plane, every method against
//! supersampling, with the error split into the MIP footprint and the NDF, every figure
//! debiased for the references' noise, and supersampling's cost curve.

use super::args::{
    MapArgs, MethodArgs, ShadingArgs, ShadowArgs, bake_and_render_each, method_list, shading,
    shading_json,
};
use super::output::{map_json, out_dir, print_table, write_comparison, write_json};
use super::render_gpu::{gpu_json, gpu_measure};
use anyhow::bail;
use anyhow::{Context, Result};
use clap::Args;
use glam::Vec2;
use ndfscope_core::measure::noisy::debiased_rel_rmse;
use ndfscope_core::measure::reference;
use ndfscope_core::measure::split::{self, SplitOptions};
use ndfscope_core::methods::Base;
use ndfscope_core::parse;
use ndfscope_core::render::aniso::ANISO_LEVELS;
use ndfscope_core::render::{self, Prepared};
use ndfscope_core::{render::Lookup, render::Perspective, render::PixelFilter};
use serde_json::{Value, json};
use std::path::PathBuf;
use std::time::Instant;

/// --map may be left out with --mesh (its own normal texture): it reads "" then.
#[derive(Args, Debug)]
#[command(mut_arg("map", |a| a.required(false).default_value("")))]
pub struct RenderArgs {
    #[command(flatten)]
    pub map: MapArgs,
    #[command(flatten)]
    pub shading: ShadingArgs,
    #[command(flatten)]
    pub methods: MethodArgs,
    /// Image size in pixels, WxH.
    #[arg(long, value_parser = parse::size, default_value = "512x512")]
    pub size: (usize, usize),
    /// Camera elevation above the plane, degrees (small = grazing).
    #[arg(long, default_value_t = 20.0)]
    pub elevation: f32,
    /// Camera azimuth about the plane normal, degrees.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub azimuth: f32,
    /// Distance from the eye to the target point, in map tiles.
    #[arg(long, default_value_t = 4.0)]
    pub distance: f32,
    /// Vertical field of view, degrees.
    #[arg(long, default_value_t = 50.0)]
    pub fov: f32,
    /// Size of one repetition of the map, world units.
    #[arg(long, default_value_t = 1.0)]
    pub tile: f32,
    /// Target point on the plane, X,Y.
    #[arg(long, value_parser = parse::vec2, allow_hyphen_values = true, default_value = "0,0")]
    pub target: Vec2,
    /// Samples per pixel of the supersampled reference (the most, with --converge).
    #[arg(long, default_value_t = 256)]
    pub spp: usize,
    /// Refine the reference from 64 spp, doubling, until its relative standard error is
    /// at most REL (or --spp is reached).
    #[arg(long, value_name = "REL")]
    pub converge: Option<f64>,
    /// Samples per pixel of the footprint-matched reference's sampled taps.
    #[arg(long, default_value_t = 256)]
    pub footprint_spp: usize,
    /// Anisotropic filtering: the most probes per pixel (1 = isotropic trilinear).
    #[arg(long, default_value_t = 1, value_parser = parse_aniso)]
    pub aniso: u32,
    /// The methods' lookup kernel: probes (trilinear, up to --aniso probes, in
    /// software), ewa (an elliptical Gaussian, eccentricity up to --aniso) or hardware
    /// (the GPU sampler's own filtering; needs --renderer gpu).
    #[arg(long, default_value = "probes")]
    pub lookup: Lookup,
    /// The reference's pixel filter: box (uniform over the pixel) or gaussian (sigma 0.5
    /// pixel, truncated at 1 pixel: EWA's weight).
    #[arg(long, default_value = "box")]
    pub pixel_filter: PixelFilter,
    /// Which renderer draws and is timed: cpu, or gpu (the wgpu renderer, timed with
    /// timestamp queries where the adapter has them).
    #[arg(long, default_value = "cpu", value_parser = ["cpu", "gpu"])]
    pub renderer: String,
    /// Seed of the jitter.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    #[command(flatten)]
    pub shadows: ShadowArgs,
    /// With --shadows: the visibility method the methods' panes are shadowed with (their
    /// figures and the split then measure shadowed shading against the shadowed truth).
    #[arg(
        long,
        value_name = "ID",
        default_value = ndfscope_core::shadows::vis::DEFAULT_VIS.id,
        requires = "shadows"
    )]
    pub pane_visibility: String,
    /// Render every frame of a camera path: pan, subpixel, dolly or orbit (see
    /// docs/motion.md). Writes each pane as an animated PNG, the flicker maps and report.json's
    /// "temporal" block.
    #[arg(long, value_name = "PATH")]
    pub path: Option<String>,
    /// With --path: the frame count (default: one loop of the path: pan 32, subpixel 8,
    /// dolly 32, orbit 72).
    #[arg(long, value_name = "F", requires = "path")]
    pub frames: Option<usize>,
    /// With --path: the speed (1: pan one tile a loop, subpixel one pixel, dolly 2^(1/8) a
    /// frame, orbit 5 degrees a frame).
    #[arg(long, value_name = "S", default_value_t = 1.0, requires = "path")]
    pub speed: f32,
    /// With --path: also write every frame as OpenEXR (frames/): the reference's two halves,
    /// each method's image, and the pixels counted (omega.png).
    #[arg(long, requires = "path")]
    pub frames_exr: bool,
    /// With --path: frames a second of the animated PNGs.
    #[arg(long, default_value_t = 10, requires = "path")]
    pub fps: u16,
    /// Run even when the estimated time is past the budget (10 minutes).
    #[arg(long)]
    pub force: bool,
    /// Leave out FLIP, the perceptual figure beside rel_rmse (report.json's flip blocks
    /// and the ID_flip.png heatmaps; see docs/flip.md).
    #[arg(long)]
    pub no_flip: bool,
    #[command(flatten)]
    pub env: super::environment::EnvArgs,
    #[command(flatten)]
    pub shape: super::shape::ShapeArgs,
    #[command(flatten)]
    pub parallax: super::render_parallax::RenderParallaxArgs,
    /// Output folder (created if missing).
    #[arg(long)]
    pub out: PathBuf,
}

fn parse_aniso(s: &str) -> std::result::Result<u32, String> {
    match s.trim().parse::<u32>() {
        Ok(v) if ANISO_LEVELS.contains(&v) => Ok(v),
        _ => Err(format!("expected one of 1, 2, 4, 8, 16, got '{s}'")),
    }
}

pub fn render_cmd(a: &RenderArgs) -> Result<()> {
    // A bad path is refused before any work.
    let path = match &a.path {
        Some(name) => Some(super::motion::camera_path(a, name)?),
        None => None,
    };
    let mesh = a.shape.load_mesh()?;
    let (surface, inputs) = super::shape::load_surface_or_mesh_texture(&a.map, mesh.as_deref())?;
    let s = shading(&a.shading)?;
    let (list, settings) = method_list(&a.methods)?;
    if a.spp < 2 || a.spp > 65536 {
        bail!("--spp {} must be between 2 and 65536", a.spp);
    }
    if a.footprint_spp < 2 || a.footprint_spp > 65536 {
        bail!(
            "--footprint-spp {} must be between 2 and 65536",
            a.footprint_spp
        );
    }
    if let Some(r) = a.converge
        && !(r > 0.0 && r < 1.0)
    {
        bail!("--converge {r} must be a relative error between 0 and 1, e.g. 0.01");
    }
    let cam = Perspective {
        width: a.size.0,
        height: a.size.1,
        elevation_deg: a.elevation,
        azimuth_deg: a.azimuth,
        distance: a.distance,
        fov_y_deg: a.fov,
        tile: a.tile,
        target: a.target,
        aniso: a.aniso,
        lookup: a.lookup,
        pixel_filter: a.pixel_filter,
    };
    cam.validate()?;
    if a.lookup == Lookup::Hardware && a.renderer != "gpu" {
        bail!("--lookup hardware is the GPU sampler's own filtering: it needs --renderer gpu");
    }
    if a.shadows.shadows && a.env.env.is_some() {
        bail!("--shadows and --env: shadows are cast by one light direction (--light)");
    }
    a.parallax.check(
        &s,
        &super::render_parallax::Others {
            flags: vec![
                (a.shadows.shadows, "--shadows"),
                (a.env.env.is_some(), "--env"),
                (a.path.is_some(), "--path"),
                (a.converge.is_some(), "--converge"),
                (a.shape.shape.is_some(), "--shape"),
                (mesh.is_some(), "--mesh"),
                (a.renderer == "gpu", "--renderer gpu"),
            ],
        },
    )?;
    if let Some((view, rules)) = a.shape.view(cam, mesh)? {
        // A shape other than the plane is lit by one light, unshadowed, seen still, on
        // the CPU (MATH.md: shadows and the environment stay on the plane).
        let other = [
            (a.shadows.shadows, "--shadows"),
            (a.env.env.is_some(), "--env"),
            (a.path.is_some(), "--path"),
            (a.renderer == "gpu", "--renderer gpu"),
            (a.converge.is_some(), "--converge"),
        ];
        if let Some((_, flag)) = other.iter().find(|(on, _)| *on) {
            let what = if view.shape.is_mesh() {
                "--mesh".to_string()
            } else {
                format!("--shape {}", view.shape.info.id)
            };
            bail!(
                "{what} does not take {flag} (shadows, environments and camera paths are on the plane; the shapes and meshes render on the CPU)"
            );
        }
        let run = super::shape::ShapeRun {
            map: &a.map,
            methods: &a.methods,
            spp: a.spp,
            footprint_spp: a.footprint_spp,
            seed: a.seed,
            force: a.force,
            exposure: a.shading.exposure,
            out: &a.out,
        };
        return super::shape::render_shape(
            &run, view, rules, surface, &inputs, &s, &list, &settings,
        );
    }
    if let Some(path) = path {
        return super::motion::render_motion(a, path, surface, &inputs, &s, &list, &settings, cam);
    }
    // What the references will cost, said before they start (and before a large
    // environment is prefiltered): the pixel reference (at most --spp samples a pixel),
    // the footprint-matched one and supersampling's curve (under --spp in all), each
    // sample probed on this view with its light.
    let surface = Prepared::new(surface);
    let source = a.env.read()?;
    let (per_sample, prefilter) = match &source {
        Some(env) => {
            let probes = super::environment::EnvArgs::probes(env)?;
            (
                super::budget::seconds_per_sample_lit(
                    &surface,
                    &s,
                    &cam,
                    &probes.lit,
                    a.env.env_size,
                ),
                super::budget::prefilter_seconds(&probes, a.env.env_size),
            )
        }
        None => (super::budget::seconds_per_sample(&surface, &s, &cam), 0.0),
    };
    let samples = (cam.width * cam.height) as f64 * (2 * a.spp + a.footprint_spp) as f64;
    super::budget::check(
        &format!(
            "the references ({}x{} pixels, up to {} + {} samples a pixel)",
            cam.width, cam.height, a.spp, a.footprint_spp
        ),
        prefilter + per_sample * samples,
        a.force,
    )?;
    let parallax = a.parallax.setup(&a.map, &surface, &cam, a.spp, a.force)?;
    let env = a.env.setup(source)?;
    let (prepared, shadows) = if a.shadows.shadows {
        let (p, ps) =
            super::shadows::perspective_setup(&a.map, &a.shadows, &a.pane_visibility, surface, &s)?;
        (p, Some(ps))
    } else {
        match &env {
            // Every reference and method reads the environment from the surface.
            Some(e) => (surface.lit_by(e.lighting.clone()), None),
            None => (surface, None),
        }
    };
    out_dir(&a.out, &inputs)?;
    if let Some(e) = &env {
        e.write(&a.out, &inputs)?;
    }
    let o = SplitOptions {
        spp: a.spp,
        converge: a.converge,
        footprint_spp: a.footprint_spp,
        seed: a.seed,
        cost_curve: true,
    };
    let note = |m: &str| eprintln!("{m}");
    let t = Instant::now();
    let pixel = split::converged_reference(&prepared, &s, &cam, &o, &|spp, e| {
        eprintln!("reference {spp} spp: relative standard error {e:.4}")
    });
    let ref_secs = t.elapsed().as_secs_f64();
    let mask = pixel.mask();
    let ref_se = pixel.image.rel_std_error(Some(&mask));
    eprintln!(
        "reference {} spp in {ref_secs:.3} s, relative standard error {ref_se:.4}, {} horizon pixels left out",
        pixel.spp,
        pixel.horizon_pixels()
    );
    let fp = reference::footprint_reference(
        &prepared,
        &s,
        &cam,
        a.aniso,
        a.footprint_spp,
        a.seed ^ 0xF00D,
    );
    let footprint = debiased_rel_rmse(&fp, &pixel.image, Some(&mask));
    // The GPU measurer lights the surface as the CPU does: with its shadows (the panes'
    // visibility method on every method) or its environment; what it cannot draw is
    // refused naming the option.
    let light = if a.shadows.shadows {
        format!(" with --shadows (--pane-visibility {})", a.pane_visibility)
    } else if let Some(e) = &a.env.env {
        format!(" with --env {e}")
    } else {
        String::new()
    };
    let gpu_failed = || format!("--renderer gpu{light}");
    let mut gpu = match a.renderer.as_str() {
        "gpu" => Some(gpu_measure(&prepared)?),
        _ => None,
    };
    let (curve, curve_times) = match &mut gpu {
        Some(g) => g
            .supersampling_curve(&s, &cam, &pixel, a.seed, &note)
            .with_context(gpu_failed)?
            .into_iter()
            .map(|(c, t)| (c, Some(t)))
            .unzip::<_, _, Vec<_>, Vec<_>>(),
        None => (
            split::supersampling_curve(&prepared, &s, &cam, &pixel, a.seed, &note),
            Vec::new(),
        ),
    };
    let gt = pixel.image.mean.clone();
    // Only the levels the camera's pixels read (a distant view skips the large ones),
    // one method at a time; every level for the GPU (its sampler picks its own).
    let levels = match gpu {
        Some(_) => 0..=prepared.level_count() - 1,
        None => prepared.perspective_levels(&cam),
    };
    let mut render_secs = Vec::new();
    let mut gpu_extra: Vec<Value> = Vec::new();
    let mut method_times = Vec::new();
    let mut gpu_error = None;
    let mut px_images = Vec::new();
    let results = bake_and_render_each(&prepared, &list, &settings, Base::of(&s), levels, |b| {
        if let Some(px) = &parallax {
            px_images.push(px.images(&prepared, b, &s, &cam));
        }
        if let Some(g) = &mut gpu {
            match g.method(&prepared, b, &s, &cam) {
                Ok(pane) => {
                    render_secs.push(pane.time.seconds);
                    method_times.push(pane.time);
                    let rule = pane
                        .rule_image
                        .as_ref()
                        .map(|r| ndfscope_gpu::departure(&pane.image, r, &mask));
                    gpu_extra.push(json!({"time": pane.time, "rule_rel_rmse": rule}));
                    return pane.image;
                }
                Err(e) => {
                    gpu_error.get_or_insert(anyhow::anyhow!(e));
                    render_secs.push(f64::NAN);
                    gpu_extra.push(Value::Null);
                    return ndfscope_core::planes::Planes::new(cam.width, cam.height, 3);
                }
            }
        }
        let t = Instant::now();
        let img = render::method_perspective(&prepared, b, &s, &cam);
        render_secs.push(t.elapsed().as_secs_f64());
        img
    });
    if let Some(e) = gpu_error {
        return Err(e.context(gpu_failed()));
    }
    let mut curve = curve;
    let curve_times: Vec<_> = curve_times.into_iter().flatten().collect();
    let clock = match &gpu {
        Some(g) => {
            let c =
                ndfscope_gpu::one_clock(&mut curve, &curve_times, &mut render_secs, &method_times);
            eprintln!("timed on {}", g.describe(c));
            c.name()
        }
        None => "wall time on the CPU",
    };
    let (mut report, scale, exposure) = write_comparison(
        &a.out,
        "supersampled",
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
                Some(&mask),
                Some((&pixel.image, pixel.spp)),
                &mut report,
                &inputs,
            )
        })
        .transpose()?;
    let order: Vec<_> = std::iter::once("supersampled")
        .chain(results.iter().map(|r| r.0))
        .collect();
    // The plain figures against the reference's mean stay as they were; rel_rmse
    // becomes the debiased total, beside the NDF error and the place on the cost curve.
    for (i, ((id, img, _, _), secs)) in results.iter().zip(&render_secs).enumerate() {
        let f = split::method_figures(id, img, *secs, &pixel.image, &fp, &mask, &curve);
        let m = report.get_mut(*id).expect("every method is in the report");
        m["rel_rmse_raw"] = m["rel_rmse"].clone();
        m["rel_rmse"] = json!(f.rel_rmse);
        m["rel_rmse_ndf"] = json!(f.rel_rmse_ndf);
        m["render_seconds"] = json!(secs);
        if let Some(x) = gpu_extra.get(i) {
            m["gpu"] = x.clone();
        }
        if let Some(q) = f.equivalent {
            m["equivalent_spp"] = json!(q.equivalent_spp);
            m["speedup"] = json!(q.speedup);
            m["equivalent_extrapolated"] = json!(q.extrapolated);
        }
    }
    let parallax_json = match &parallax {
        Some(px) => {
            let vs_p: Vec<f64> = results
                .iter()
                .map(|(id, ..)| report[*id]["rel_rmse"].as_f64().unwrap_or(f64::NAN))
                .collect();
            Some(px.figures(
                &prepared, &s, &cam, &pixel, a.seed, &results, &px_images, &vs_p, &a.out, exposure,
                &inputs,
            )?)
        }
        None => None,
    };
    let shadows_json = match &shadows {
        Some(ps) => Some(super::shadows::render_shadows(
            ps, &s, &cam, &pixel, a.seed, &a.out, &inputs,
        )?),
        None => None,
    };
    let mut report_json = json!({
            "methods": report,
            "view": "perspective",
            "camera": cam,
            "spp": pixel.spp,
            "reference": {"spp": pixel.spp, "rel_std_error": ref_se, "seconds": ref_secs},
            "aniso": a.aniso,
            "horizon_pixels": pixel.horizon_pixels(),
            "footprint": {"rel_rmse": footprint.rel_rmse, "rel_std_error": fp.rel_std_error(Some(&mask)), "spp": a.footprint_spp},
            "supersampling": curve,
            "renderer": a.renderer,
            "lookup": cam.lookup.name(),
            "kernel": cam.lookup.describe(cam.aniso),
            "pixel_filter": cam.pixel_filter.name(),
            "gpu": gpu.as_ref().map(gpu_json),
            "supersampling_gpu_times": curve_times,
            "clock": clock,
            "shading": shading_json(&s, &a.map),
            "settings": settings,
            "supersampled_seconds": ref_secs,
            "heatmap_scale": scale,
            "exposure": exposure,
            "flip": flip,
            "side_by_side_order": order,
            "map": map_json(&prepared),
    });
    if let Some(sh) = shadows_json {
        report_json["shadows"] = sh;
    }
    if let Some(px) = parallax_json {
        report_json["parallax"] = px;
    }
    if let Some(e) = &env {
        // The reference's time is the truth's under this environment.
        report_json["environment"] = e.json(ref_secs);
    }
    write_json(&a.out.join("report.json"), &report_json)?;
    println!(
        "reference {} spp (relative standard error {ref_se:.4}); footprint error {:.4}; {} horizon pixels left out",
        pixel.spp,
        footprint.rel_rmse,
        pixel.horizon_pixels()
    );
    print_table(&report);
    eprintln!("wrote {}", a.out.display());
    Ok(())
}
