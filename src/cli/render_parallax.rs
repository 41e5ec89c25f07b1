//! `--parallax` of `render` (the perspective view on the plane): the pixel reference
//! marched from the eye, P* (MATH.md, "Parallax and masking towards the viewer",
//! "Perspective": P with each sample's ray marched to the relief instead of stopped at
//! z = 0, the same samples, filter, halves and horizon rule), beside today's P. The
//! figures: P vs P* (the base plane's floor in perspective), debiased with the variance of
//! P* - P estimated per sample from its own halves (much smaller than P*'s or P's, the
//! two sharing their samples), and every method (read at its base point, `none`) against
//! P* beside its figure against P. Writes reference_parallax.exr/.png (P*) and
//! parallax_change.exr/.png (|P* - P|).
//!
//! Every method is also read under each parallax method asked for that this view reads
//! (`--parallax-methods`, `all` by default: offset, offset-limited, pom, each pixel's
//! kernel moved to the method's point for its own view direction, and smith-slope, from
//! the slope moments at the kernel's taps: `measure::parallax_perspective`), against P*
//! beside P. horizon-mask is measured in the texel-aligned view (`compare --parallax`):
//! named it is refused; `all` leaves it out, said in report.json's parallax_methods.

use super::args::MapArgs;
use super::output::write_radiance;
use anyhow::{Result, bail};
use clap::Args;
use glam::Vec3;
use ndfscope_core::lobes::Shading;
use ndfscope_core::measure::noisy::{Debiased, Noisy, debiased_rel_rmse};
use ndfscope_core::measure::parallax::{EyeReference, Relief, eye_reference, march_seconds};
use ndfscope_core::measure::parallax_perspective::{
    PyramidHeights, SlopePyramid, method_perspective_at, supports,
};
use ndfscope_core::measure::reference::PixelReference;
use ndfscope_core::methods::Baked;
use ndfscope_core::parallax::MarchSettings;
use ndfscope_core::parallax::methods::{
    Mask, PARALLAX_METHODS, ParallaxMethod, parse_parallax_methods,
};
use ndfscope_core::parallax::offset::ParallaxSettings;
use ndfscope_core::planes::Planes;
use ndfscope_core::render::{Perspective, Prepared};
use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The file P* is written to (with .exr and .png).
const IMAGE: &str = "reference_parallax";
/// |P* - P|.
const CHANGE: &str = "parallax_change";

/// render's parallax flags.
#[derive(Args, Debug, Clone)]
pub struct RenderParallaxArgs {
    /// Parallax and masking towards the viewer in the perspective view: the pixel
    /// reference with each sample's ray marched from the eye to the relief (P*, written
    /// as reference_parallax.exr), P vs P* (the base plane's floor, debiased) and every
    /// method against P* beside its figure against P. Heights as --shadows reads them.
    /// The plane, the CPU and one light: not with --shadows, --env, --path, --converge,
    /// --shape, --mesh or --renderer gpu.
    #[arg(long)]
    pub parallax: bool,
    /// With --parallax: multiply the heights by this (>= 0; 0 is the base plane, where
    /// P* is P).
    #[arg(
        long,
        value_name = "F",
        default_value_t = 1.0,
        requires = "parallax",
        allow_hyphen_values = true
    )]
    pub parallax_relief: f32,
    /// With --parallax: the parallax methods every method is read under, comma-separated
    /// (none, offset, offset-limited, pom, smith-slope, or all: those; none is always
    /// read). horizon-mask is measured by compare --parallax.
    #[arg(
        long,
        value_name = "LIST",
        default_value = "all",
        requires = "parallax"
    )]
    pub parallax_methods: String,
}

/// What `render --parallax` works with, made before any output.
pub struct RenderParallax {
    relief: Relief,
    methods: Vec<&'static ParallaxMethod>,
    heights: PyramidHeights,
    /// smith-slope's slope moments at every level, when it is asked for.
    slopes: Option<SlopePyramid>,
}

/// The rendering render --parallax is asked to join: each flag it does not take, on or
/// off.
pub struct Others {
    pub flags: Vec<(bool, &'static str)>,
}

impl RenderParallaxArgs {
    /// Refuses in one line, before any work, values out of range, the parallax methods
    /// the perspective view does not read and the flags --parallax does not take.
    pub fn check(&self, s: &Shading, others: &Others) -> Result<()> {
        if !self.parallax {
            return Ok(());
        }
        if let Some((_, flag)) = others.flags.iter().find(|(on, _)| *on) {
            bail!(
                "render --parallax does not take {flag} (the perspective view's parallax is \
                 made on the plane, on the CPU, under one light, from one run of the pixel \
                 reference)"
            );
        }
        if !(self.parallax_relief.is_finite() && self.parallax_relief >= 0.0) {
            bail!(
                "--parallax-relief {}: a factor >= 0 (0 is the base plane)",
                self.parallax_relief
            );
        }
        self.methods()?;
        if !(s.light.z > 0.0) {
            bail!("--parallax needs a light above the surface (--light with z > 0)");
        }
        Ok(())
    }

    /// The relief of the map and the march's cost said (refused past the budget unless
    /// `force`); None without --parallax.
    pub fn setup(
        &self,
        map: &MapArgs,
        p: &Prepared,
        cam: &Perspective,
        spp: usize,
        force: bool,
    ) -> Result<Option<RenderParallax>> {
        if !self.parallax {
            return Ok(None);
        }
        let spec = map.spec();
        let relief = Relief::of_map(&spec.spec, &spec.options, &p.map, self.parallax_relief)?;
        // A ray's cost is its steps, (H_hi - H_lo) cot e / Delta: probed at the camera's
        // elevation (the pixels above the target are more grazing, those below less).
        let e = cam
            .elevation_deg
            .to_radians()
            .clamp(0.01, std::f32::consts::FRAC_PI_2);
        let v = Vec3::new(e.cos(), 0.0, e.sin());
        let texels = (p.map.width * p.map.height) as f64;
        let per_ray = march_seconds(&relief.field, v, 1, &MarchSettings::default()) / texels;
        let rays = (cam.width * cam.height * spp) as f64;
        super::budget::check(
            &format!(
                "the parallax's reference ({}x{} pixels, {spp} samples a pixel marched from \
                 the eye)",
                cam.width, cam.height
            ),
            per_ray * rays,
            force,
        )?;
        let heights = PyramidHeights::new(&relief.field, p.level_count());
        let methods = self.methods()?;
        let slopes = methods
            .iter()
            .any(|m| m.mask == Mask::SmithSlope)
            .then(|| SlopePyramid::new(p));
        Ok(Some(RenderParallax {
            relief,
            methods,
            heights,
            slopes,
        }))
    }

    /// The parallax methods asked for that the perspective view reads (`all`: those),
    /// `none` first; a masking method named is refused.
    fn methods(&self) -> Result<Vec<&'static ParallaxMethod>> {
        let list = &self.parallax_methods;
        let methods = parse_parallax_methods(list)
            .map_err(|e| anyhow::anyhow!("--parallax-methods {list:?}: {e}"))?;
        let named = |id: &str| list.split(',').any(|x| x.trim() == id);
        if let Some(m) = methods.iter().find(|m| !supports(m) && named(m.id)) {
            let read: Vec<&str> = PARALLAX_METHODS
                .iter()
                .filter(|m| supports(m))
                .map(|m| m.id)
                .collect();
            bail!(
                "--parallax-methods {list:?}: {} is measured in the texel-aligned view (compare \
                 --parallax: its weights belong to one view, and every pixel has its own); \
                 the perspective view reads {}",
                m.id,
                read.join(", ")
            );
        }
        Ok(methods.into_iter().filter(|m| supports(m)).collect())
    }
}

/// P vs P*, debiased: sqrt(max(0, mean[D^2 - V_D]) / mean[P*^2 - V_P*]), D = P* - P
/// estimated per sample, V_D its variance from its halves, over `mask`.
fn floor(e: &EyeReference, mask: &[bool]) -> Debiased {
    let (mut pixels, mut sd, mut svd, mut sp, mut svp) = (0usize, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let c = e.star.mean.channels;
    for (px, keep) in mask.iter().enumerate() {
        if !keep {
            continue;
        }
        pixels += 1;
        for i in px * c..(px + 1) * c {
            let dm = e.difference.mean.data[i] as f64;
            sd += dm * dm;
            svd += e.difference.variance.data[i] as f64;
            let pm = e.star.mean.data[i] as f64;
            sp += pm * pm;
            svp += e.star.variance.data[i] as f64;
        }
    }
    let ratio = |a: f64, b: f64| {
        if b > 0.0 {
            (a / b).sqrt()
        } else if a == 0.0 {
            0.0
        } else {
            f64::INFINITY
        }
    };
    Debiased {
        rel_rmse: ratio((sd - svd).max(0.0), (sp - svp).max(0.0)),
        rel_rmse_raw: ratio(sd, sp),
        pixels,
    }
}

impl RenderParallax {
    /// Baked method `b`'s perspective images under every parallax method asked for but
    /// `none` (render's own image), in their order.
    pub fn images(&self, p: &Prepared, b: &Baked, s: &Shading, cam: &Perspective) -> Vec<Planes> {
        let settings = ParallaxSettings::default();
        self.methods[1..]
            .iter()
            .map(|m| {
                method_perspective_at(
                    p,
                    b,
                    s,
                    cam,
                    m,
                    &self.heights,
                    self.slopes.as_ref(),
                    &settings,
                )
            })
            .collect()
    }

    /// P* of `cam`'s view of `p` shaded by `s`, from the samples `pixel` was made of
    /// (`spp`, `seed`), the figures printed, the images written and report.json's
    /// "parallax" block returned; `results` are the methods' images as render made them,
    /// with their figure against P in `against_p`.
    #[allow(clippy::too_many_arguments)]
    pub fn figures(
        &self,
        p: &Prepared,
        s: &Shading,
        cam: &Perspective,
        pixel: &PixelReference,
        seed: u64,
        results: &[(&'static str, Planes, f64, f64)],
        images: &[Vec<Planes>],
        against_p: &[f64],
        out: &Path,
        exposure: f32,
        inputs: &[PathBuf],
    ) -> Result<Value> {
        let started = Instant::now();
        let e = eye_reference(p, s, cam, &self.relief.field, pixel.spp, seed);
        let seconds = started.elapsed().as_secs_f64();
        let mask = pixel.mask();
        let f = floor(&e, &mask);
        write_radiance(out, IMAGE, &e.star.mean, exposure, inputs)?;
        let mut change = e.difference.mean.clone();
        change.data.iter_mut().for_each(|v| *v = v.abs());
        write_radiance(out, CHANGE, &change, exposure, inputs)?;
        let (field, heights) = (&self.relief.field, &self.relief.heights);
        let star_se = e.star.rel_std_error(Some(&mask));
        println!(
            "parallax (perspective): heights {}; times {}: H_lo {:.2}, H_hi {:.2} texels; \
             {} samples marched in {seconds:.2} s, {:.2}% landed in another texel",
            heights.describe(),
            self.relief.factor,
            field.lo,
            field.hi,
            e.marched,
            100.0 * e.moved_fraction()
        );
        println!(
            "  floor (P vs P*) {:.4} (raw {:.4}; P*'s relative standard error {star_se:.4})",
            f.rel_rmse, f.rel_rmse_raw
        );
        print!("{:<12}", "rel_rmse");
        for m in &self.methods {
            print!(" {:>14}", format!("vs P* {}", m.id));
        }
        println!(" {:>12}", "none vs P");
        let mut per = serde_json::Map::new();
        for (((id, img, ..), at), vs_p) in results.iter().zip(images).zip(against_p) {
            let mut block = serde_json::Map::new();
            print!("{id:<12}");
            for (m, image) in self.methods.iter().zip(std::iter::once(img).chain(at)) {
                let d = debiased_rel_rmse(&Noisy::exact(image.clone()), &e.star, Some(&mask));
                print!(" {:>14.4}", d.rel_rmse);
                block.insert(
                    m.id.to_string(),
                    json!({"rel_rmse": d.rel_rmse, "rel_rmse_raw": d.rel_rmse_raw}),
                );
            }
            println!(" {vs_p:>12.4}");
            block.insert("rel_rmse_vs_p".into(), json!(vs_p));
            per.insert(id.to_string(), Value::Object(block));
        }
        Ok(json!({
            "view": "perspective",
            "height": super::parallax::height_json(&self.relief),
            "spp": pixel.spp,
            "marched": e.marched,
            "moved_fraction": e.moved_fraction(),
            "steps_per_sample": e.steps as f64 / e.marched.max(1) as f64,
            "floor": f,
            "reference_rel_std_error": star_se,
            "image": format!("{IMAGE}.exr"),
            "change_image": format!("{CHANGE}.exr"),
            "methods": per,
            "parallax_methods": self.methods.iter().map(|m| m.id).collect::<Vec<_>>(),
            "seconds": seconds,
            "measures": "perspective view on the plane. P: today's pixel reference (supersampled.exr); P*: the same samples, each ray marched from the eye to the relief (heights as the shadows read them, times height.relief, mean removed) and shading the level-0 texel it lands in (reference_parallax.exr); parallax_change.exr: |P* - P| per pixel, estimated per sample. floor.rel_rmse: rel_rmse(P vs P*), debiased: sqrt(max(0, mean[D^2 - V_D]) / mean[P*^2 - V_P*]) with D = P* - P and V_D its variance from its own halves (rel_rmse_raw: without the correction), over the pixels the reference counts (the horizon left out). methods.<id>.none.rel_rmse: the method as render drew it, debiased against P*; methods.<id>.<p> for the parallax methods p this view reads (parallax_methods): the same of the method with each pixel's kernel moved to p's point for the pixel's own view (offset, offset-limited, pom; heights of level floor(log2 max(|dx|, |dy|))) or masked by smith-slope (the slope moments at the kernel's taps, the pixel's own view); rel_rmse_vs_p: its figure against P (methods.<id>.rel_rmse). moved_fraction: the marched samples landing in another texel than the one under their base point; steps_per_sample: the march's samples of g a ray.",
        }))
    }
}
