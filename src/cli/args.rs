//! The flags every command shares: the map and how to read it, the shading, the
//! methods and their settings (one flag per setting the methods declare), and the
//! helpers that turn them into core values.

use anyhow::Result;
use clap::Args;
use glam::Vec3;
use ndfscope_core::map::RoughnessChannel;
use ndfscope_core::map::{self, LoadOptions, MapSpec, Surface};
use ndfscope_core::methods::{self, Baked, Base, MethodEntry, MethodSettings};
use ndfscope_core::parse;
use ndfscope_core::planes::Planes;
use ndfscope_core::render::Prepared;
use ndfscope_core::shadows::vis::{HorizonSettings, VIS_METHODS, VisMethod, vis_by_id};
use ndfscope_core::{lobes::DEFAULT_ROUGHNESS, lobes::Lobe, lobes::Shading};
use std::ops::RangeInclusive;
use std::path::PathBuf;
use std::time::Instant;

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
    /// Roughness map (linear perceptual roughness) for --lobe ggx; same size as the
    /// normal map. Without it the GGX lobe uses the constant --roughness.
    #[arg(long, value_name = "PATH")]
    pub roughness_map: Option<PathBuf>,
    /// The roughness map's channel; default G of RGB(A) (glTF metallicRoughness), the
    /// grey channel of a grey image.
    #[arg(long, value_name = "r|g|b|a|grey", value_parser = parse_roughness_channel)]
    pub roughness_channel: Option<RoughnessChannel>,
    /// The roughness map holds gloss: roughness = 1 - value.
    #[arg(long)]
    pub gloss: bool,
}

fn parse_roughness_channel(s: &str) -> std::result::Result<RoughnessChannel, String> {
    RoughnessChannel::parse(s).map_err(|e| e.to_string())
}

impl BaseLobeArgs {
    /// The base lobe the methods are built for (the roughness checked).
    pub fn base(&self) -> Result<Base> {
        self.check()?;
        Ok(match self.lobe {
            Lobe::BlinnPhong => Base::BlinnPhong,
            Lobe::Ggx => Base::Ggx {
                roughness: self.roughness,
            },
        })
    }

    /// Refuses a roughness outside [0, 1].
    pub fn check(&self) -> Result<()> {
        if !(self.roughness.is_finite() && (0.0..=1.0).contains(&self.roughness)) {
            anyhow::bail!(
                "--roughness {} must be a perceptual roughness in [0, 1]",
                self.roughness
            );
        }
        Ok(())
    }
}

fn parse_lobe(s: &str) -> std::result::Result<Lobe, String> {
    Lobe::parse(s).map_err(|e| e.to_string())
}

/// The base lobe: Blinn-Phong (exponent --alpha) or GGX (roughness --roughness, or the
/// surface's --roughness-map).
#[derive(Args, Debug, Clone)]
pub struct BaseLobeArgs {
    /// The base lobe of one normal's shading.
    #[arg(long, value_name = "blinn-phong|ggx", value_parser = parse_lobe, default_value = "blinn-phong")]
    pub lobe: Lobe,
    /// GGX: constant perceptual roughness in [0, 1] where there is no roughness map
    /// (alpha = max(r^2, 0.002)).
    #[arg(long, value_name = "R", default_value_t = DEFAULT_ROUGHNESS, allow_hyphen_values = true)]
    pub roughness: f32,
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
    #[command(flatten)]
    pub base: BaseLobeArgs,
    /// Direction towards the light, X,Y,Z (tangent space, z up).
    #[arg(long, value_parser = parse::vec3, allow_hyphen_values = true, default_value = "-0.4,0.3,0.866")]
    pub light: Vec3,
    /// Direction towards the viewer, X,Y,Z (texel-aligned view and lobe).
    #[arg(long, value_parser = parse::vec3, allow_hyphen_values = true, default_value = "0.4,-0.3,0.866")]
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

/// What changes a method's bake: one flag per setting the methods declare
/// (`--sh-order`, `--vmf-lobes`, ...), made from the declarations in the list of methods.
#[derive(Debug, Clone)]
pub struct SettingsArgs {
    values: MethodSettings,
    /// The values as typed, by key, before clamping.
    raw: Vec<(&'static str, usize)>,
}

impl SettingsArgs {
    /// The settings, checked: a value outside its range is refused naming its flag.
    pub fn settings(&self) -> Result<MethodSettings> {
        for d in methods::all_settings() {
            let v = self.values.get(d);
            if self.raw.iter().any(|(k, r)| *k == d.key && *r != v) {
                let r = self.raw.iter().find(|(k, _)| *k == d.key).unwrap().1;
                anyhow::bail!(
                    "--{} {r} is out of range {}..={} ({})",
                    d.flag(),
                    d.min,
                    d.max,
                    d.label
                );
            }
        }
        self.values.validate()?;
        Ok(self.values.clone())
    }
}

/// A flag's name lives as long as the program (clap wants `&'static str`).
fn leak(s: String) -> &'static str {
    Box::leak(s.into_boxed_str())
}

impl clap::Args for SettingsArgs {
    fn augment_args(mut cmd: clap::Command) -> clap::Command {
        for d in methods::all_settings() {
            cmd = cmd.arg(
                clap::Arg::new(d.key)
                    .long(leak(d.flag()))
                    .value_name("N")
                    .value_parser(clap::value_parser!(usize))
                    .default_value(leak(d.default.to_string()))
                    .help(format!("{}, {}..={}", d.help, d.min, d.max)),
            );
        }
        cmd
    }
    fn augment_args_for_update(cmd: clap::Command) -> clap::Command {
        Self::augment_args(cmd)
    }
}

impl clap::FromArgMatches for SettingsArgs {
    fn from_arg_matches(m: &clap::ArgMatches) -> std::result::Result<Self, clap::Error> {
        let mut values = MethodSettings::default();
        let mut raw = Vec::new();
        for d in methods::all_settings() {
            if let Some(v) = m.get_one::<usize>(d.key) {
                values.set(d, *v);
                raw.push((d.key, *v));
            }
        }
        Ok(SettingsArgs { values, raw })
    }
    fn update_from_arg_matches(
        &mut self,
        m: &clap::ArgMatches,
    ) -> std::result::Result<(), clap::Error> {
        *self = Self::from_arg_matches(m)?;
        Ok(())
    }
}

pub fn load_options(f: &FormatArgs) -> LoadOptions {
    LoadOptions {
        directx: f.dx,
        float_encoding: f.float_encoding.as_deref().map(|e| match e {
            "signed" => map::FloatEncoding::Signed,
            _ => map::FloatEncoding::Encoded,
        }),
        height_strength: f.height,
        depth: f.depth,
        defer_convention_guess: false,
    }
}

impl MapArgs {
    /// The map spec these flags name.
    pub fn spec(&self) -> MapSpec {
        MapSpec {
            spec: self.map.clone(),
            options: load_options(&self.format),
            color: self.color.clone(),
            roughness: self.roughness_map.clone(),
            roughness_channel: self.roughness_channel,
            gloss: self.gloss,
        }
    }
}

/// The surface and the input files it was read from.
pub fn load_surface(a: &MapArgs) -> Result<(Surface, Vec<PathBuf>)> {
    let spec = a.spec();
    Ok((spec.open()?, spec.input_files()))
}

/// The shadows' flags (MATH.md, "Shadows"): the surface shadowing itself under the
/// light, with heights from `--height` (the height map's own) or integrated from the
/// normals.
#[derive(Args, Debug, Clone)]
pub struct ShadowArgs {
    /// Shadows under the light: the true lit fraction, the shadowed ground truth and
    /// every visibility method's figures. Heights: the height map's (--height), else
    /// integrated from the normals (`info` gives the residual).
    #[arg(long)]
    pub shadows: bool,
    /// Visibility methods, comma-separated ids (default: every one; `info --list`).
    #[arg(long, value_name = "LIST", requires = "shadows")]
    pub vis_methods: Option<String>,
    /// K, the horizon maps' azimuths, 1..=64.
    #[arg(long, value_name = "K", default_value_t = 16)]
    pub horizon_azimuths: usize,
    /// E, horizon-table's elevation thresholds, 1..=64.
    #[arg(long, value_name = "E", default_value_t = 8)]
    pub horizon_thresholds: usize,
    /// R, the horizon search's radius in texels, 1..=256.
    #[arg(long, value_name = "R", default_value_t = 32)]
    pub horizon_radius: usize,
}

impl ShadowArgs {
    /// The horizon settings, checked.
    pub fn settings(&self) -> Result<HorizonSettings> {
        for (flag, v, max) in [
            ("--horizon-azimuths", self.horizon_azimuths, 64),
            ("--horizon-thresholds", self.horizon_thresholds, 64),
            ("--horizon-radius", self.horizon_radius, 256),
        ] {
            if v == 0 || v > max {
                anyhow::bail!("{flag} {v}: 1..={max}");
            }
        }
        Ok(HorizonSettings {
            azimuths: self.horizon_azimuths,
            thresholds: self.horizon_thresholds,
            radius: self.horizon_radius,
        })
    }

    /// The visibility methods asked for, in the list's order when none are named.
    pub fn methods(&self) -> Result<Vec<&'static VisMethod>> {
        let Some(list) = &self.vis_methods else {
            return Ok(VIS_METHODS.to_vec());
        };
        list.split(',')
            .map(|id| {
                vis_by_id(id.trim()).ok_or_else(|| {
                    let ids: Vec<_> = VIS_METHODS.iter().map(|m| m.id).collect();
                    anyhow::anyhow!(
                        "--vis-methods: no visibility method '{}' (there are {})",
                        id.trim(),
                        ids.join(", ")
                    )
                })
            })
            .collect()
    }
}

/// [`load_surface`] for a command that checks the green convention while it works:
/// the load leaves the guess out (see [`with_convention_check`]).
pub fn load_surface_checked_later(a: &MapArgs) -> Result<(Surface, Vec<PathBuf>)> {
    let mut spec = a.spec();
    spec.options.defer_convention_guess = true;
    Ok((spec.open()?, spec.input_files()))
}

/// Runs `work` while the green convention of `map` (loaded with or without `--dx` as
/// `directx` says) is guessed from its data on another thread, then says on stderr when
/// the data look like the other convention: a map baked or exported with the wrong one
/// has its slopes along y turned over.
pub fn with_convention_check<R>(
    map: &map::NormalMap,
    directx: bool,
    work: impl FnOnce() -> R,
) -> R {
    let (out, guess) = std::thread::scope(|s| {
        let guess = map
            .report
            .convention_guess
            .is_none()
            .then(|| s.spawn(|| map::guess_convention_as_stored(map, directx)));
        let out = work();
        let guess = match guess {
            Some(t) => t.join().ok().flatten(),
            None => map.report.convention_guess,
        };
        (out, guess)
    });
    let applied = if directx {
        map::Convention::DirectX
    } else {
        map::Convention::OpenGl
    };
    if let Some(g) = guess
        && g != applied
        && map.report.convention.is_some()
    {
        let flag = if g == map::Convention::DirectX {
            "add --dx"
        } else {
            "drop --dx"
        };
        eprintln!(
            "note: {}: the data look like the {g:?} convention, not the {applied:?} one it was read as: if so, {flag}",
            map.report.source
        );
    }
    out
}

pub fn shading(a: &ShadingArgs) -> Result<Shading> {
    let s = Shading {
        alpha: a.alpha,
        light: a.light,
        view: a.view,
        kd: a.kd,
        ks: a.ks,
        lobe: a.base.lobe,
        roughness: a.base.roughness,
    };
    s.validate()?;
    Ok(s)
}

/// The shading as report.json records it: the fields of [`Shading`], with "roughness"
/// the roughness map's path where the surface has one (the constant is then unused).
pub fn shading_json(s: &Shading, map: &MapArgs) -> serde_json::Value {
    let mut v = serde_json::to_value(s).unwrap_or(serde_json::Value::Null);
    if let Some(p) = &map.roughness_map {
        v["roughness"] = serde_json::Value::String(p.display().to_string());
    }
    v
}

pub fn method_list(a: &MethodArgs) -> Result<(Vec<&'static MethodEntry>, MethodSettings)> {
    Ok((methods::parse_list(&a.methods)?, a.settings.settings()?))
}

/// Bake the levels `levels` of one method for the base lobe `base`, with progress on
/// stderr: (bake, seconds).
pub fn bake_one(
    prepared: &Prepared,
    e: &'static MethodEntry,
    settings: &MethodSettings,
    base: Base,
    levels: RangeInclusive<usize>,
) -> (Baked, f64) {
    let t = Instant::now();
    let id = e.id();
    let progress = |f: f32| eprint!("\rbaking {id:<9} {:>3.0}%", f * 100.0);
    let b = prepared.bake_levels(e.build_for(settings, base), levels, &progress);
    let s = t.elapsed().as_secs_f64();
    eprintln!("\rbaked  {id:<9} in {s:.3} s");
    (b, s)
}

/// Bake the levels `levels` of every listed method (and only those: a command keeps the
/// levels it reads), with progress on stderr.
pub fn bake_all(
    prepared: &Prepared,
    list: &[&'static MethodEntry],
    settings: &MethodSettings,
    base: Base,
    levels: RangeInclusive<usize>,
) -> Vec<(Baked, f64)> {
    list.iter()
        .map(|e| bake_one(prepared, e, settings, base, levels.clone()))
        .collect()
}

/// Bake the levels `levels` of each listed method in turn and render it with `render`,
/// holding one bake at a time: (id, image, bake + render seconds, bake seconds).
pub fn bake_and_render_each(
    prepared: &Prepared,
    list: &[&'static MethodEntry],
    settings: &MethodSettings,
    base: Base,
    levels: RangeInclusive<usize>,
    mut render: impl FnMut(&Baked) -> Planes,
) -> Vec<(&'static str, Planes, f64, f64)> {
    list.iter()
        .map(|e| {
            let (b, bake_s) = bake_one(prepared, e, settings, base, levels.clone());
            let t = Instant::now();
            let img = render(&b);
            let total = bake_s + t.elapsed().as_secs_f64();
            (b.method.info().id, img, total, bake_s)
        })
        .collect()
}
