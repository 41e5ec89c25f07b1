//! The headless command line: compare, render, lobe, bake, info.

use anyhow::{Context, Result, bail};
use clap::{Args, Parser, Subcommand};
use glam::{Vec2, Vec3};
use ndfscope::color::{error_heatmap, sequential, tonemap_rgb};
use ndfscope::export::{refuse_overwrite, write_bake_exr, write_exr_rgb, write_png_rgb8};
use ndfscope::map::{self, LoadOptions, Surface};
use ndfscope::methods::{self, Baked, MethodEntry, MethodSettings};
use ndfscope::metrics::{self, Metrics};
use ndfscope::planes::Planes;
use ndfscope::render::{self, Prepared};
use ndfscope::scene::{Perspective, Shading};
use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Parser, Debug)]
#[command(
    name = "ndfscope",
    version,
    about = "Non-linear prefiltering of normal maps: every method against the supersampled ground truth",
    long_about = "Without a subcommand ndfscope opens the desktop app. The subcommands run headless.\n\
                  Maps: a file (PNG, JPEG, TGA, OpenEXR) or builtin:NAME[@WxH] (see `ndfscope info --list`)."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Render the texel-aligned view at one MIP level for every method and the exact ground truth.
    Compare(CompareArgs),
    /// Render the perspective view of the tiled plane for every method and supersampled.
    Render(RenderArgs),
    /// Inspect one texel: its footprint's NDF and every method's NDF and lobe.
    Lobe(LobeArgs),
    /// Bake one method's whole pyramid to a multi-part OpenEXR file.
    Bake(BakeArgs),
    /// Describe a map: size, depth, encoding, convention guess, repairs.
    Info(InfoArgs),
}

/// Which map, and how to read it.
#[derive(Args, Debug, Clone)]
pub struct MapArgs {
    /// Normal map file, or builtin:NAME[@WxH].
    #[arg(long)]
    pub map: String,
    #[command(flatten)]
    pub format: FormatArgs,
    /// Colour map (sRGB) multiplying the diffuse term; same size as the normal map.
    #[arg(long, value_name = "PATH")]
    pub color: Option<PathBuf>,
}

/// How to decode a normal map file.
#[derive(Args, Debug, Clone)]
pub struct FormatArgs {
    /// The map is DirectX (-Y): flip the green channel.
    #[arg(long)]
    pub dx: bool,
    /// The file is a height map: make normals with this strength (texel units).
    #[arg(long, value_name = "STRENGTH", allow_hyphen_values = true)]
    pub height: Option<f32>,
    /// With --height: the file is a depth map (1 - h).
    #[arg(long)]
    pub depth: bool,
    /// Float maps: override the detected encoding.
    #[arg(long, value_parser = ["signed", "encoded"])]
    pub float_encoding: Option<String>,
}

/// Light, view and the shading model.
#[derive(Args, Debug, Clone)]
pub struct ShadingArgs {
    /// Blinn-Phong exponent.
    #[arg(long, default_value_t = 64.0, allow_hyphen_values = true)]
    pub alpha: f32,
    /// Direction towards the light, X,Y,Z (tangent space, z up).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true, default_value = "-0.4,0.3,0.866")]
    pub light: Vec3,
    /// Direction towards the viewer, X,Y,Z (texel-aligned view and lobe).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true, default_value = "0.4,-0.3,0.866")]
    pub view: Vec3,
    /// Diffuse weight.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub kd: f32,
    /// Specular weight.
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub ks: f32,
    /// Exposure of the PNGs, in stops; default: the ground truth's mean maps to 0.25
    /// before tone mapping (one exposure for every image of a run, so they compare).
    #[arg(long, allow_hyphen_values = true)]
    pub exposure: Option<f32>,
}

/// Which methods, and their settings.
#[derive(Args, Debug, Clone)]
pub struct MethodArgs {
    /// Comma-separated method ids, or "all".
    #[arg(long, default_value = "all")]
    pub methods: String,
    #[command(flatten)]
    pub settings: SettingsArgs,
}

/// What changes a method's bake.
#[derive(Args, Debug, Clone)]
pub struct SettingsArgs {
    /// SH order L (bands 0..=L), 1..=12.
    #[arg(long, default_value_t = 7)]
    pub sh_order: usize,
    /// vMF lobes per texel, 1..=8.
    #[arg(long, default_value_t = 4)]
    pub vmf_lobes: usize,
}

impl SettingsArgs {
    /// The settings, checked.
    fn settings(&self) -> Result<MethodSettings> {
        let s = MethodSettings {
            sh_order: self.sh_order,
            vmf_lobes: self.vmf_lobes,
        };
        s.validate()?;
        Ok(s)
    }
}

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
    /// Output folder (created if missing).
    #[arg(long)]
    pub out: PathBuf,
}

#[derive(Args, Debug)]
pub struct RenderArgs {
    #[command(flatten)]
    pub map: MapArgs,
    #[command(flatten)]
    pub shading: ShadingArgs,
    #[command(flatten)]
    pub methods: MethodArgs,
    /// Image size in pixels, WxH.
    #[arg(long, value_parser = parse_size, default_value = "512x512")]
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
    #[arg(long, value_parser = parse_vec2, allow_hyphen_values = true, default_value = "0,0")]
    pub target: Vec2,
    /// Samples per pixel of the supersampled ground truth.
    #[arg(long, default_value_t = 64)]
    pub spp: usize,
    /// Seed of the jitter.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output folder (created if missing).
    #[arg(long)]
    pub out: PathBuf,
}

#[derive(Args, Debug)]
pub struct LobeArgs {
    #[command(flatten)]
    pub map: MapArgs,
    /// MIP level.
    #[arg(long, default_value_t = 0)]
    pub level: usize,
    /// Texel I,J (column, row) at that level.
    #[arg(long, value_parser = parse_usize2)]
    pub texel: (usize, usize),
    /// Cells per side of the hemisphere grid.
    #[arg(long, default_value_t = 64)]
    pub grid: usize,
    #[command(flatten)]
    pub shading: ShadingArgs,
    #[command(flatten)]
    pub methods: MethodArgs,
    /// Output folder (created if missing).
    #[arg(long)]
    pub out: PathBuf,
}

#[derive(Args, Debug)]
pub struct BakeArgs {
    #[command(flatten)]
    pub map: MapArgs,
    /// Method id.
    #[arg(long)]
    pub method: String,
    #[command(flatten)]
    pub settings: SettingsArgs,
    /// Output OpenEXR file.
    #[arg(long)]
    pub out: PathBuf,
}

#[derive(Args, Debug)]
pub struct InfoArgs {
    /// Normal map file or builtin:NAME[@WxH]; omit with --list.
    #[arg(long)]
    pub map: Option<String>,
    #[command(flatten)]
    pub format: FormatArgs,
    /// List the built-in maps and the methods.
    #[arg(long)]
    pub list: bool,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

fn parse_floats(s: &str, n: usize) -> std::result::Result<Vec<f32>, String> {
    let v: std::result::Result<Vec<f32>, _> =
        s.split(',').map(|t| t.trim().parse::<f32>()).collect();
    match v {
        Ok(v) if v.len() == n && v.iter().all(|x| x.is_finite()) => Ok(v),
        _ => Err(format!("expected {n} comma-separated numbers, got '{s}'")),
    }
}

fn parse_vec3(s: &str) -> std::result::Result<Vec3, String> {
    parse_floats(s, 3).map(|v| Vec3::new(v[0], v[1], v[2]))
}

fn parse_vec2(s: &str) -> std::result::Result<Vec2, String> {
    parse_floats(s, 2).map(|v| Vec2::new(v[0], v[1]))
}

fn parse_size(s: &str) -> std::result::Result<(usize, usize), String> {
    let v: Vec<_> = s
        .split(['x', 'X'])
        .map(|t| t.trim().parse::<usize>())
        .collect();
    match v.as_slice() {
        [Ok(a), Ok(b)] => Ok((*a, *b)),
        _ => Err(format!("expected WxH (e.g. 512x320), got '{s}'")),
    }
}

fn parse_usize2(s: &str) -> std::result::Result<(usize, usize), String> {
    let v: Vec<_> = s.split(',').map(|t| t.trim().parse::<usize>()).collect();
    match v.as_slice() {
        [Ok(a), Ok(b)] => Ok((*a, *b)),
        _ => Err(format!("expected I,J (two whole numbers), got '{s}'")),
    }
}

fn load_options(f: &FormatArgs) -> LoadOptions {
    LoadOptions {
        directx: f.dx,
        float_encoding: f.float_encoding.as_deref().map(|e| match e {
            "signed" => map::FloatEncoding::Signed,
            _ => map::FloatEncoding::Encoded,
        }),
        height_strength: f.height,
        depth: f.depth,
    }
}

/// The surface and the input files it was read from.
fn load_surface(a: &MapArgs) -> Result<(Surface, Vec<PathBuf>)> {
    let opts = load_options(&a.format);
    let mut surface = map::open(&a.map, &opts)?;
    let mut inputs = Vec::new();
    if !a.map.starts_with("builtin:") {
        inputs.push(PathBuf::from(&a.map));
    }
    if let Some(c) = &a.color {
        let cm = map::load_color_map(c)?;
        map::attach_color(&mut surface, cm, c)?;
        inputs.push(c.clone());
    }
    Ok((surface, inputs))
}

fn shading(a: &ShadingArgs) -> Result<Shading> {
    let s = Shading {
        alpha: a.alpha,
        light: a.light,
        view: a.view,
        kd: a.kd,
        ks: a.ks,
    };
    s.validate()?;
    Ok(s)
}

fn method_list(a: &MethodArgs) -> Result<(Vec<&'static MethodEntry>, MethodSettings)> {
    Ok((methods::parse_list(&a.methods)?, a.settings.settings()?))
}

fn out_dir(dir: &Path, inputs: &[PathBuf]) -> Result<()> {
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

fn out_file(dir: &Path, name: &str, inputs: &[PathBuf]) -> Result<PathBuf> {
    let p = dir.join(name);
    refuse_overwrite(&p, inputs)?;
    Ok(p)
}

/// Bake every listed method up to `max_level`, with progress on stderr.
fn bake_all(
    prepared: &Prepared,
    list: &[&'static MethodEntry],
    settings: &MethodSettings,
    max_level: usize,
) -> Vec<(Baked, f64)> {
    list.iter()
        .map(|e| {
            let t = Instant::now();
            let id = e.id();
            let progress = |f: f32| eprint!("\rbaking {id:<9} {:>3.0}%", f * 100.0);
            let b = prepared.bake_to((e.make)(settings), max_level, &progress);
            let s = t.elapsed().as_secs_f64();
            eprintln!("\rbaked  {id:<9} in {s:.3} s");
            (b, s)
        })
        .collect()
}

/// Render every bake with `render`: (id, image, bake + render seconds, bake seconds).
fn render_each(
    bakes: &[(Baked, f64)],
    render: impl Fn(&Baked) -> Planes,
) -> Vec<(&'static str, Planes, f64, f64)> {
    bakes
        .iter()
        .map(|(b, bake_s)| {
            let t = Instant::now();
            let img = render(b);
            let total = bake_s + t.elapsed().as_secs_f64();
            (b.method.info().id, img, total, *bake_s)
        })
        .collect()
}

fn metrics_json(m: &Metrics, seconds: f64, bake: f64) -> Value {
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
fn write_radiance(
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

/// Images side by side with a 4-pixel dark gap, as RGB8.
fn side_by_side(imgs: &[Vec<u8>], w: usize, h: usize) -> (Vec<u8>, usize) {
    let gap = 4;
    let total = imgs.len() * w + (imgs.len().saturating_sub(1)) * gap;
    let mut out = vec![32u8; total * h * 3];
    for (i, img) in imgs.iter().enumerate() {
        let x0 = i * (w + gap);
        for y in 0..h {
            let dst = (y * total + x0) * 3;
            out[dst..dst + w * 3].copy_from_slice(&img[y * w * 3..(y + 1) * w * 3]);
        }
    }
    (out, total)
}

/// Write the comparison files of a set of images against a reference.
#[allow(clippy::too_many_arguments)]
fn write_comparison(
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
    let (sbs, total) = side_by_side(&pngs, gt.width, gt.height);
    write_png_rgb8(
        &out_file(dir, "side_by_side.png", inputs)?,
        total,
        gt.height,
        &sbs,
    )?;
    Ok((report, scale, exposure))
}

/// The exposure (stops) that maps the mean of `img` to 0.25 before tone mapping.
fn auto_exposure(img: &Planes) -> f32 {
    let mean = img.data.iter().map(|&v| v as f64).sum::<f64>() / img.data.len().max(1) as f64;
    if mean > 0.0 {
        (0.25 / mean).log2() as f32
    } else {
        0.0
    }
}

fn write_json(path: &Path, v: &Value) -> Result<()> {
    let text = serde_json::to_string_pretty(v)?;
    ndfscope::export::write_atomic(path, |f| {
        use std::io::Write;
        f.write_all(text.as_bytes())
            .map_err(|e| ndfscope::Error::Write {
                path: path.to_path_buf(),
                source: e,
            })
    })?;
    Ok(())
}

fn map_json(p: &Prepared) -> Value {
    serde_json::to_value(&p.map.report).unwrap_or(Value::Null)
}

pub fn compare(a: &CompareArgs) -> Result<()> {
    let (surface, inputs) = load_surface(&a.map)?;
    let s = shading(&a.shading)?;
    let (list, settings) = method_list(&a.methods)?;
    let prepared = Prepared::new(surface);
    prepared.check_level(a.level)?;
    out_dir(&a.out, &inputs)?;
    let t = Instant::now();
    let gt = render::ground_truth_texel_aligned(&prepared, &s, a.level);
    let gt_secs = t.elapsed().as_secs_f64();
    let bakes = bake_all(&prepared, &list, &settings, a.level);
    let results = render_each(&bakes, |b| {
        render::method_texel_aligned(&prepared, b, &s, a.level)
    });
    let (report, scale, exposure) = write_comparison(
        &a.out,
        "ground_truth",
        &gt,
        &results,
        a.shading.exposure,
        &inputs,
    )?;
    let (w, h) = prepared.level_size(a.level);
    let order: Vec<_> = std::iter::once("ground_truth")
        .chain(results.iter().map(|r| r.0))
        .collect();
    write_json(
        &a.out.join("report.json"),
        &json!({
            "methods": report,
            "view": "texel-aligned",
            "level": a.level,
            "size": [w, h],
            "shading": s,
            "settings": settings,
            "ground_truth_seconds": gt_secs,
            "heatmap_scale": scale,
            "exposure": exposure,
            "side_by_side_order": order,
            "map": map_json(&prepared),
        }),
    )?;
    print_table(&report);
    eprintln!("wrote {}", a.out.display());
    Ok(())
}

fn print_table(report: &serde_json::Map<String, Value>) {
    println!(
        "{:<10} {:>12} {:>10} {:>10} {:>10} {:>9}",
        "method", "rmse", "rel_rmse", "peak_rmse", "mean_ratio", "seconds"
    );
    for (id, m) in report {
        let g = |k: &str| m[k].as_f64().unwrap_or(f64::NAN);
        println!(
            "{:<10} {:>12.5} {:>10.4} {:>10.4} {:>10.4} {:>9.3}",
            id,
            g("rmse"),
            g("rel_rmse"),
            g("peak_rmse"),
            g("mean_ratio"),
            g("seconds")
        );
    }
}

pub fn render_cmd(a: &RenderArgs) -> Result<()> {
    let (surface, inputs) = load_surface(&a.map)?;
    let s = shading(&a.shading)?;
    let (list, settings) = method_list(&a.methods)?;
    if a.spp == 0 || a.spp > 65536 {
        bail!("--spp {} must be between 1 and 65536", a.spp);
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
    };
    cam.validate()?;
    let prepared = Prepared::new(surface);
    out_dir(&a.out, &inputs)?;
    let t = Instant::now();
    let gt = render::supersampled_perspective(&prepared, &s, &cam, a.spp, a.seed);
    let gt_secs = t.elapsed().as_secs_f64();
    eprintln!("supersampled {} spp in {gt_secs:.3} s", a.spp);
    let top = prepared.level_count() - 1;
    let bakes = bake_all(&prepared, &list, &settings, top);
    let results = render_each(&bakes, |b| {
        render::method_perspective(&prepared, b, &s, &cam)
    });
    let (report, scale, exposure) = write_comparison(
        &a.out,
        "supersampled",
        &gt,
        &results,
        a.shading.exposure,
        &inputs,
    )?;
    let order: Vec<_> = std::iter::once("supersampled")
        .chain(results.iter().map(|r| r.0))
        .collect();
    write_json(
        &a.out.join("report.json"),
        &json!({
            "methods": report,
            "view": "perspective",
            "camera": cam,
            "spp": a.spp,
            "shading": s,
            "settings": settings,
            "supersampled_seconds": gt_secs,
            "heatmap_scale": scale,
            "exposure": exposure,
            "side_by_side_order": order,
            "map": map_json(&prepared),
        }),
    )?;
    print_table(&report);
    eprintln!("wrote {}", a.out.display());
    Ok(())
}

/// A density grid (NaN outside the hemisphere) to RGB8 with a shared scale: value / max,
/// square-rooted so that faint tails stay visible; outside the disk dark grey.
fn grid_png(v: &[f32], max: f32) -> Vec<u8> {
    v.iter()
        .flat_map(|&x| {
            if x.is_nan() {
                [40, 40, 40]
            } else {
                sequential((x / max.max(1e-30)).max(0.0).sqrt())
            }
        })
        .collect()
}

/// Nearest-neighbour enlargement of an RGB8 image by an integer factor.
fn upscale(rgb: &[u8], w: usize, h: usize, f: usize) -> Vec<u8> {
    let mut out = Vec::with_capacity(rgb.len() * f * f);
    for y in 0..h * f {
        for x in 0..w * f {
            let i = ((y / f) * w + x / f) * 3;
            out.extend_from_slice(&rgb[i..i + 3]);
        }
    }
    out
}

fn grid_max<'a>(grids: impl Iterator<Item = &'a Vec<f32>>) -> f32 {
    grids
        .flat_map(|g| g.iter())
        .filter(|x| x.is_finite())
        .fold(0.0f32, |m, &x| m.max(x))
}

pub fn lobe(a: &LobeArgs) -> Result<()> {
    let (surface, inputs) = load_surface(&a.map)?;
    let s = shading(&a.shading)?;
    let (list, settings) = method_list(&a.methods)?;
    if !(4..=512).contains(&a.grid) {
        bail!("--grid {} must be between 4 and 512", a.grid);
    }
    let prepared = Prepared::new(surface);
    prepared.check_level(a.level)?;
    out_dir(&a.out, &inputs)?;
    let bakes = bake_all(&prepared, &list, &settings, a.level);
    let refs: Vec<&Baked> = bakes.iter().map(|b| &b.0).collect();
    let grid = ndfscope::inspect::HemiGrid::new(a.grid);
    let ins =
        ndfscope::inspect::inspect(&prepared, &refs, &s, a.level, a.texel.0, a.texel.1, grid)?;
    // Grid pictures are enlarged to at least 256 pixels a side.
    let f = (256 / grid.n).max(1);
    let n = grid.n * f;
    let grid_png = |v: &[f32], max: f32| upscale(&grid_png(v, max), grid.n, grid.n, f);
    // One shared scale per row: NDFs (histogram and methods), lobes (ground truth and methods).
    let ndf_max =
        grid_max(std::iter::once(&ins.histogram).chain(ins.methods.iter().map(|m| &m.ndf)));
    let lobe_max = grid_max(
        std::iter::once(&ins.ground_truth_lobe).chain(ins.methods.iter().map(|m| &m.lobe)),
    );
    let mut ndf_row = vec![grid_png(&ins.histogram, ndf_max)];
    let mut lobe_row = vec![grid_png(&ins.ground_truth_lobe, lobe_max)];
    write_png_rgb8(
        &out_file(&a.out, "ndf_footprint.png", &inputs)?,
        n,
        n,
        &ndf_row[0],
    )?;
    write_png_rgb8(
        &out_file(&a.out, "lobe_ground_truth.png", &inputs)?,
        n,
        n,
        &lobe_row[0],
    )?;
    for m in &ins.methods {
        let np = grid_png(&m.ndf, ndf_max);
        let lp = grid_png(&m.lobe, lobe_max);
        write_png_rgb8(
            &out_file(&a.out, &format!("ndf_{}.png", m.id), &inputs)?,
            n,
            n,
            &np,
        )?;
        write_png_rgb8(
            &out_file(&a.out, &format!("lobe_{}.png", m.id), &inputs)?,
            n,
            n,
            &lp,
        )?;
        ndf_row.push(np);
        lobe_row.push(lp);
    }
    let (sbs, total) = side_by_side(&ndf_row, n, n);
    write_png_rgb8(&out_file(&a.out, "ndf_row.png", &inputs)?, total, n, &sbs)?;
    let (sbs, total) = side_by_side(&lobe_row, n, n);
    write_png_rgb8(&out_file(&a.out, "lobe_row.png", &inputs)?, total, n, &sbs)?;
    let mut v = serde_json::to_value(&ins)?;
    v["ndf_scale_max"] = json!(ndf_max);
    v["lobe_scale_max"] = json!(lobe_max);
    v["shading"] = serde_json::to_value(s)?;
    v["settings"] = serde_json::to_value(settings)?;
    v["map"] = map_json(&prepared);
    write_json(&a.out.join("lobe.json"), &v)?;
    println!(
        "texel {},{} at level {}: {} normals, mean ({:.4}, {:.4}, {:.4}), r = {:.4}, covariance eigenvalues {:.3e} {:.3e} {:.3e}",
        a.texel.0,
        a.texel.1,
        a.level,
        ins.footprint_count,
        ins.mean_normal[0],
        ins.mean_normal[1],
        ins.mean_normal[2],
        ins.r,
        ins.covariance_eigenvalues[0],
        ins.covariance_eigenvalues[1],
        ins.covariance_eigenvalues[2]
    );
    println!("{:<10} {:>12} {:>12}", "", "f(h)", "D(l)");
    println!("{:<10} {:>12.5}", "truth", ins.ground_truth_at_h);
    for m in &ins.methods {
        println!(
            "{:<10} {:>12.5} {:>12.5}",
            m.id, m.specular_at_h, m.diffuse_at_l
        );
        for st in &m.stats {
            println!("{:<10}   {}: {:?}", "", st.name, st.values);
        }
    }
    eprintln!("wrote {}", a.out.display());
    Ok(())
}

pub fn bake(a: &BakeArgs) -> Result<()> {
    let (surface, inputs) = load_surface(&a.map)?;
    let entry = methods::parse_list(&a.method)?;
    let [entry] = entry.as_slice() else {
        bail!("--method takes one method id, got '{}'", a.method);
    };
    let settings = a.settings.settings()?;
    refuse_overwrite(&a.out, &inputs)?;
    if a.out
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.eq_ignore_ascii_case("exr"))
        != Some(true)
    {
        bail!(
            "{}: the bake is written as OpenEXR; name the file .exr",
            a.out.display()
        );
    }
    let prepared = Prepared::new(surface);
    let top = prepared.level_count() - 1;
    let bakes = bake_all(&prepared, &[*entry], &settings, top);
    let baked = &bakes[0].0;
    write_bake_exr(&a.out, baked)?;
    println!(
        "wrote {}: {} levels of {} channels ({})",
        a.out.display(),
        baked.level_count(),
        baked.channels(),
        baked.method.channel_names().join(", ")
    );
    Ok(())
}

pub fn info(a: &InfoArgs) -> Result<()> {
    if a.list {
        println!("built-in maps (builtin:NAME or builtin:NAME@WxH):");
        for b in map::BUILTINS {
            println!(
                "  {:<10} {}{}",
                b.name,
                b.description,
                if b.has_color {
                    " (with colour map)"
                } else {
                    ""
                }
            );
        }
        println!("methods:");
        for m in methods::METHODS {
            println!("  {:<10} {}", m.id(), m.info.name);
        }
        return Ok(());
    }
    let Some(spec) = &a.map else {
        bail!("info needs --map PATH|builtin:NAME, or --list");
    };
    let opts = load_options(&a.format);
    let surface = map::open(spec, &opts)?;
    let m = &surface.normals;
    let levels = ndfscope::pyramid::level_count(m.width, m.height);
    if a.json {
        let mut v = serde_json::to_value(&m.report)?;
        v["width"] = json!(m.width);
        v["height"] = json!(m.height);
        v["levels"] = json!(levels);
        v["has_color"] = json!(surface.albedo.is_some());
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    let r = &m.report;
    println!("map          {}", r.source);
    println!(
        "size         {}x{} ({} MIP levels, down to 1x1)",
        m.width, m.height, levels
    );
    println!(
        "format       {}, {} channel(s), {} bit",
        r.format, r.channels, r.bit_depth
    );
    if let Some(e) = r.float_encoding {
        println!("encoding     {e:?}");
    }
    println!(
        "convention   applied {}, guessed from the data {}",
        r.convention.map_or("-".to_string(), |c| format!("{c:?}")),
        r.convention_guess
            .map_or("undecided".to_string(), |c| format!("{c:?}"))
    );
    if let (Some(applied), Some(guess)) = (r.convention, r.convention_guess)
        && applied != guess
    {
        let flag = if guess == map::Convention::DirectX {
            "add --dx"
        } else {
            "drop --dx"
        };
        println!("             the data looks {guess:?}: {flag}");
    }
    println!(
        "repaired     {} invalid (NaN, infinite, zero) -> (0,0,1), {} back-facing -> n.z = 1e-3",
        r.repaired_invalid, r.repaired_back_facing
    );
    if surface.albedo.is_some() {
        println!("colour map   yes (built in)");
    }
    Ok(())
}
