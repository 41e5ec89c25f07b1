//! `--parallax` of `compare` (the texel-aligned view): the truth with parallax and
//! masking towards the viewer at the command's level and view (GT*_k, MATH.md's
//! "Parallax and masking towards the viewer"), its split, and every method against it
//! beside today's ground truth, read at the base point (`none`) and at each parallax
//! method's texture point uv' (offset, offset-limited, pom: "m + p", with p's coordinate
//! error): report.json's "parallax" block, a table on stdout and GT*_k as
//! OUT/ground_truth_parallax.exr (and .png, at the run's exposure). With --shadows the
//! truths and the methods are shadowed by the relief (the truth's V_x(l) at the texel
//! each ray lands in, the panes by the default visibility method) and the lit shares
//! (exact, today's independent, Smith's G2) are reported.
//!
//! The truth and the parallax methods' texture points are made before compare bakes the
//! methods ([`Parallax::prepare`]); each method's images at those points are read from
//! its bake while compare holds it ([`ParallaxView::images`]).

use super::args::MapArgs;
use super::output::write_radiance;
use anyhow::{Result, bail};
use clap::Args;
use ndfscope_core::lobes::Shading;
use ndfscope_core::measure::parallax::{
    Relief, TexelAligned, march_seconds, straight_down, texel_aligned,
};
use ndfscope_core::measure::parallax_methods::{Oracles, ParallaxReads};
use ndfscope_core::measure::parallax_shadows::{LitShares, lit_shares};
use ndfscope_core::methods::Baked;
use ndfscope_core::parallax::methods::{ParallaxMethod, parse_parallax_methods};
use ndfscope_core::parallax::offset::{ParallaxSettings, pom_steps};
use ndfscope_core::parallax::{
    DEFAULT_BISECTIONS, DEFAULT_DELTA, DEFAULT_RAYS_PER_SIDE, FINE_DELTA, MarchSettings,
    texel_change_fraction,
};
use ndfscope_core::planes::Planes;
use ndfscope_core::render::Prepared;
use ndfscope_core::render::shadowed::Shadowing;
use ndfscope_core::shadows::vis::{DEFAULT_VIS, HorizonSettings, ShadowMapSettings};
use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The file GT*_k is written to (with .exr and .png).
const IMAGE: &str = "ground_truth_parallax";

/// The most rays per side of a texel `--parallax-rays` takes.
const MAX_RAYS_PER_SIDE: usize = 16;

/// The parallax's flags (MATH.md, "Parallax and masking towards the viewer"): the
/// truth with relief at compare's level and view, heights as the shadows read them.
#[derive(Args, Debug, Clone)]
pub struct ParallaxArgs {
    /// Parallax and masking towards the viewer at --view: the truth where each ray from
    /// the eye shades the texel it meets on the relief (GT*, written as
    /// ground_truth_parallax.exr), its split (the base-plane floor GT vs GT*, where and
    /// which) and every method's rel_rmse against GT* beside its rel_rmse against GT.
    /// Heights as --shadows reads them: the height map's (--height), the one beside the
    /// normal map, else integrated from the normals. With --shadows, shadowed by the same
    /// relief (the light's side too). Not yet with --env.
    #[arg(long)]
    pub parallax: bool,
    /// With --parallax: multiply the heights by this (>= 0; 0 is the base plane, where
    /// GT* is today's GT and every figure today's but the masking methods', which read
    /// the normals' slopes).
    #[arg(
        long,
        value_name = "F",
        default_value_t = 1.0,
        requires = "parallax",
        allow_hyphen_values = true
    )]
    pub parallax_relief: f32,
    /// With --parallax: S, the rays per side of a level-0 texel (S x S rays each), 1..=16.
    #[arg(long, value_name = "S", default_value_t = DEFAULT_RAYS_PER_SIDE, requires = "parallax")]
    pub parallax_rays: usize,
    /// With --parallax: the parallax methods to read every method under, comma-separated
    /// (none, offset, offset-limited, pom, smith-slope, horizon-mask, or all); none is
    /// always read (the others are against it).
    #[arg(
        long,
        value_name = "LIST",
        default_value = "all",
        requires = "parallax"
    )]
    pub parallax_methods: String,
}

/// What `compare --parallax` works with, made before any output: the relief and S.
pub struct Parallax {
    relief: Relief,
    rays: usize,
    methods: Vec<&'static ParallaxMethod>,
    /// With --shadows: the horizon settings the light's visibility is made with.
    shadows: Option<HorizonSettings>,
}

impl ParallaxArgs {
    /// Refuses in one line, before any work, values out of range and what --parallax
    /// does not take (yet): shadows, an environment, a view not above the surface.
    pub fn check(&self, s: &Shading, env: bool) -> Result<()> {
        if !self.parallax {
            return Ok(());
        }
        if env {
            bail!(
                "--parallax and --env: not yet (the truth with parallax is made under the \
                 directional light, --light)"
            );
        }
        if !(self.parallax_relief.is_finite() && self.parallax_relief >= 0.0) {
            bail!(
                "--parallax-relief {}: a factor >= 0 (0 is the base plane)",
                self.parallax_relief
            );
        }
        if let Err(e) = parse_parallax_methods(&self.parallax_methods) {
            bail!("--parallax-methods {:?}: {e}", self.parallax_methods);
        }
        if !(1..=MAX_RAYS_PER_SIDE).contains(&self.parallax_rays) {
            bail!(
                "--parallax-rays {}: 1..={MAX_RAYS_PER_SIDE}",
                self.parallax_rays
            );
        }
        let v = s.v();
        if v.z.is_nan() || v.z <= 0.0 {
            bail!("--parallax needs a view above the surface (--view with z > 0)");
        }
        Ok(())
    }

    /// The relief of the map (`p` its surface) and the cost of the work said on stderr,
    /// refused past the budget unless `force`; None without --parallax.
    pub fn setup(
        &self,
        map: &MapArgs,
        p: &Prepared,
        s: &Shading,
        shadows: Option<HorizonSettings>,
        force: bool,
    ) -> Result<Option<Parallax>> {
        if !self.parallax {
            return Ok(None);
        }
        let spec = map.spec();
        let relief = Relief::of_map(&spec.spec, &spec.options, &p.map, self.parallax_relief)?;
        let (v, rays) = (s.v(), self.parallax_rays);
        // A marches S^2 rays a texel; the texel changes march them again at Delta = 1/2
        // and at 1/8.
        let coarse = march_seconds(&relief.field, v, rays, &MarchSettings::default());
        let fine = march_seconds(
            &relief.field,
            v,
            rays,
            &MarchSettings::with_delta(FINE_DELTA),
        );
        super::budget::check(
            &format!(
                "the parallax's rays ({rays} x {rays} a texel of {}x{}, marched three times)",
                p.map.width, p.map.height
            ),
            2.0 * coarse + fine,
            force,
        )?;
        let methods = parse_parallax_methods(&self.parallax_methods).map_err(anyhow::Error::msg)?;
        Ok(Some(Parallax {
            relief,
            rays,
            methods,
            shadows,
        }))
    }
}

/// The truth at compare's level and view, made before the methods are baked, and the
/// parallax methods' texture points: each method's images at those points are made from
/// its bake while compare holds it ([`ParallaxView::images`]).
pub struct ParallaxView {
    started: Instant,
    k: usize,
    t: TexelAligned,
    /// Every parallax method's reads at the level (texture points, masks).
    reads: ParallaxReads,
    /// The method's own split: read with the truth's where and with its which.
    oracles: Oracles,
    /// With --shadows: the surface shadowed by the relief's heights (the truth's V_x(l)
    /// at the texel each ray lands in, the methods' panes by [`DEFAULT_VIS`]) and the
    /// lit shares.
    shadowed: Option<(Prepared, LitShares)>,
    /// The parallax methods asked for, `none` first.
    methods: Vec<&'static ParallaxMethod>,
    settings: ParallaxSettings,
}

impl ParallaxView {
    /// Baked method `b` under every parallax method asked for, `none` first (compare's
    /// own image bit for bit where the map's sides halve exactly; shadowed with
    /// --shadows), in their order, then read with the truth's where and with its which
    /// ([`Oracles`]).
    pub fn images(&self, p: &Prepared, b: &Baked, s: &Shading) -> Vec<Planes> {
        let p = self.shadowed.as_ref().map_or(p, |(q, _)| q);
        let mut out = self.reads.images(&self.methods, p, b, s);
        out.push(self.oracles.where_image(p, b, s));
        out.push(self.oracles.which_image(p, b, s, &out[0]));
        out
    }
}

impl Parallax {
    /// The truth at level `k` of `p` shaded by `s` (its view) and the parallax methods'
    /// texture points there.
    pub fn prepare(&self, p: &Prepared, s: &Shading, k: usize) -> Result<ParallaxView> {
        let started = Instant::now();
        let field = &self.relief.field;
        let shadowed = match &self.shadows {
            Some(hs) => {
                // The relief's heights (times its factor) cast the shadows.
                let mut heights = self.relief.heights.clone();
                heights.h.clone_from(&field.h);
                let sh = Shadowing::with_panes(
                    DEFAULT_VIS,
                    hs,
                    &ShadowMapSettings::default(),
                    &heights,
                    &p.map.normals,
                    None,
                    s.l(),
                )?;
                Some(p.without_shadowing().with_shadowing(sh))
            }
            None => None,
        };
        let q = shadowed.as_ref().unwrap_or(p);
        let t = texel_aligned(q, s, field, k, self.rays);
        let settings = ParallaxSettings::default();
        let reads = ParallaxReads::new(q, &self.relief, s, k, &t.split.offsets, &settings);
        let oracles = Oracles::new(q, &t.landing, &t.split.offsets, k);
        let shadowed = shadowed.map(|q| {
            let truth = &q.shadowing.as_ref().expect("shadowed").truth;
            let lit = lit_shares(&t, truth, field, &reads.moments, s, k);
            (q, lit)
        });
        Ok(ParallaxView {
            started,
            k,
            t,
            reads,
            oracles,
            shadowed,
            methods: self.methods.clone(),
            settings,
        })
    }

    /// The parallax of `view`: writes GT*_k, prints the figures and returns report.json's
    /// "parallax" block, with each of `results` (the methods' level-k images, as compare
    /// made them) and its `images` at the parallax methods' points
    /// ([`ParallaxView::images`], in `results`' order) against GT*_k and GT_k.
    #[allow(clippy::too_many_arguments)]
    pub fn compare(
        &self,
        view: ParallaxView,
        p: &Prepared,
        s: &Shading,
        results: &[(&'static str, Planes, f64, f64)],
        images: &[Vec<Planes>],
        out: &Path,
        exposure: f32,
        inputs: &[PathBuf],
    ) -> Result<Value> {
        let ParallaxView {
            started,
            k,
            t,
            reads,
            shadowed,
            methods,
            settings,
            ..
        } = view;
        let (field, heights) = (&self.relief.field, &self.relief.heights);
        let v = s.v();
        let down = straight_down(v);
        let changes_started = Instant::now();
        let changes = if down {
            0.0
        } else {
            texel_change_fraction(
                field,
                v,
                self.rays,
                &MarchSettings::default(),
                &MarchSettings::with_delta(FINE_DELTA),
            )
        };
        let changes_seconds = changes_started.elapsed().as_secs_f64();
        let texels = p.map.width * p.map.height;
        let rays = texels * self.rays * self.rays;
        eprintln!(
            "parallax: A of {}x{} texels at S = {} ({rays} rays) in {:.2} s, the march's \
             texel changes in {changes_seconds:.2} s",
            p.map.width, p.map.height, self.rays, t.landing_seconds
        );
        write_radiance(out, IMAGE, t.truth(), exposure, inputs)?;
        let elevation = v.z.clamp(-1.0, 1.0).asin().to_degrees();
        let f = &t.figures;
        println!(
            "parallax at level {k}, view elevation {elevation:.1} deg: heights {}; times {}: \
             H_lo {:.2}, H_hi {:.2} texels",
            heights.describe(),
            self.relief.factor,
            field.lo,
            field.hi
        );
        if down {
            println!(
                "  the view looks straight down (v.z = 1): every ray lands at its own point, \
                 so parallax and masking vanish (GT* = GT)"
            );
        }
        println!(
            "  S = {} ({rays} rays), {:.2} texels a row of A; the march's texel changes \
             (Delta 1/2 against 1/8): {:.3}% of the rays",
            self.rays,
            t.landing.entries() as f64 / texels as f64,
            100.0 * changes
        );
        println!(
            "  floor (GT vs GT*) {:.4}; where (GT vs GT^shift) {:.4}, which (GT vs GT^vis) \
             {:.4}; GT^shift vs GT* {:.4}, GT^vis vs GT* {:.4}; RMS offset {:.2} texels",
            f.floor, f.where_only, f.which_only, f.shift_vs_truth, f.vis_vs_truth, f.rms_offset
        );
        println!(
            "  seen area {:.3}..{:.3} (mean {:.3}); hidden: {:.2}% of the level-0 texels, {} \
             of the level's {} texels wholly",
            t.seen.min,
            t.seen.max,
            t.seen.mean,
            100.0 * t.seen.hidden_fraction(),
            f.all_hidden,
            f.texels
        );
        print!("{:<12}", "rel_rmse");
        for m in &methods {
            print!(" {:>14}", format!("vs GT* {}", m.id));
        }
        println!(" {:>12}", "none vs GT");
        let mut per = serde_json::Map::new();
        let mut split_rows = Vec::new();
        for ((id, ..), images) in results.iter().zip(images) {
            let (at, oracles) = images.split_at(methods.len());
            let (row, mut figures) = with_parallax(&t, &methods, at);
            let (w, h) = (t.method(&oracles[0]), t.method(&oracles[1]));
            figures["split"] = json!({"where": w, "which": h});
            split_rows.push((*id, row[0], w.rel_rmse, h.rel_rmse));
            print!("{id:<12}");
            for f in &row {
                print!(" {f:>14.4}");
            }
            println!(" {:>12.4}", t.method(&at[0]).rel_rmse_vs_gt);
            per.insert(id.to_string(), figures);
        }
        println!(
            "{:<12} {:>14} {:>14} {:>14}   (each method read with the truth's where: at the \
             landing points' centroid; with its which: its normals weighted by their seen area)",
            "rel_rmse", "vs GT* none", "truth's where", "truth's which"
        );
        for (id, none, w, h) in &split_rows {
            println!("{id:<12} {none:>14.4} {w:>14.4} {h:>14.4}");
        }
        print!("{:<12}", "coord. error");
        for m in &methods {
            print!(" {:>14.3}", reads.points_of(m).coordinate_error);
        }
        println!("   (RMS |uv' - (y + o_T)|, level-0 texels)");
        let c = &reads.counts;
        println!(
            "  smith-slope: Z_v = 0 (unmasked kept) at {} and the diffuse guard at {} of \
             the level's {} texels; horizon-mask: seen fraction F_v {:.3} (the horizon map \
             towards the viewer), {} texels wholly hidden (the method's own value kept)",
            c.faces_away,
            c.diffuse_guarded,
            c.texels,
            reads.horizon.seen_fraction,
            reads.horizon.all_hidden
        );
        let shadows_json = shadowed.as_ref().map(|(_, lit)| {
            let f = &lit.figures;
            println!(
                "  shadows (the relief's, V_x(l) at the texel each ray lands in; panes: {}): \
                 lit share of what is seen {:.3}; today's lit fraction {:.3} (rel_rmse {:.4} \
                 against it), Smith's G2 {:.3} (rel_rmse {:.4}); the march towards the light \
                 from the landing point disagrees with the landing texel's V at {:.2}% of {} \
                 probed rays",
                DEFAULT_VIS.id,
                f.mean_exact,
                f.mean_independent,
                f.independent_vs_exact,
                f.mean_g2,
                f.g2_vs_exact,
                100.0 * f.march_disagreement,
                f.probe_rays
            );
            json!({
                "pane_visibility": DEFAULT_VIS.id,
                "lit_share": f,
            })
        });
        let parallax_methods: serde_json::Map<_, _> = methods
            .iter()
            .map(|m| {
                let info = json!({
                    "name": m.name,
                    "coordinate_error": reads.points_of(m).coordinate_error,
                });
                (m.id.to_string(), info)
            })
            .collect();
        Ok(json!({
            "level": k,
            "view": v.to_array(),
            "view_elevation_deg": elevation,
            "straight_down": down,
            "height": height_json(&self.relief),
            "rays_per_side": self.rays,
            "rays": rays,
            "march": {
                "delta": DEFAULT_DELTA,
                "bisections": DEFAULT_BISECTIONS,
                "fine_delta": FINE_DELTA,
                "texel_change_fraction": changes,
                "sliver_bound": (!down).then(|| field.sliver_bound(v, DEFAULT_DELTA)),
                "seconds": changes_seconds,
            },
            "landing": {
                "seconds": t.landing_seconds,
                "entries_per_texel": t.landing.entries() as f64 / texels as f64,
            },
            "split": f,
            "floor_rmse": t.method(&t.gt).rmse,
            "seen_area": {
                "mean": t.seen.mean,
                "min": t.seen.min,
                "max": t.seen.max,
                "hidden": t.seen.hidden,
                "hidden_fraction": t.seen.hidden_fraction(),
            },
            "image": format!("{IMAGE}.exr"),
            "methods": per,
            "parallax_methods": parallax_methods,
            "smith_slope": {
                "faces_away": c.faces_away,
                "diffuse_guarded": c.diffuse_guarded,
                "texels": c.texels,
            },
            "shadows": shadows_json,
            "horizon_mask": {
                "seen_fraction": reads.horizon.seen_fraction,
                "all_hidden": reads.horizon.all_hidden,
            },
            "pom_steps": pom_steps(v, &settings),
            "seconds": started.elapsed().as_secs_f64(),
            "measures": "texel-aligned view at the level, distant viewer v (the shading's view). With --shadows every image is shadowed: the truths by the relief's V_x(l) of the texel each ray lands in (the Shadows truth, heights as here), the methods by the visibility method shadows.pane_visibility; shadows.lit_share: mean_exact = mean of R_k[sum_x' A(x, x') V_x'(l)] (the lit share of what is seen), mean_independent = mean of R_k[V_x(l)] (today's), mean_g2 = mean of Smith's height-correlated (1 + Lambda(v)) / (1 + Lambda(v) + Lambda(l)) from the footprints' slope moments, independent_vs_exact and g2_vs_exact their rel_rmse against the exact; march_disagreement: of probe_rays rays, the share whose landing texel's V_x'(l) disagrees with a march from the landing point towards the light. Heights H in level-0 texel units (height.source, strength, residual as the shadows read them), times height.relief, minus their mean (mean_removed): the base plane z = 0 is the mean plane; lo, hi: H_lo, H_hi. A(x, x'): the share of the S x S rays (rays_per_side) through base texel x that land in texel x' (marched: samples delta texels of travel apart, then bisections; march.texel_change_fraction: the rays whose landing texel changes from delta to fine_delta; sliver_bound: the deepest crossing the march can miss, texels). GT*: R_k of the mean shading of each base texel's rays, each ray shading the texel it lands in (ground_truth_parallax.exr); GT: today's ground truth. split: floor = rel_rmse(GT vs GT*), where_only = rel_rmse(GT vs GT^shift) (the footprint moved rigidly by o_T = u zbar*), which_only = rel_rmse(GT vs GT^vis) (the footprint's own texels weighted by their seen area), shift_vs_truth = rel_rmse(GT^shift vs GT*), vis_vs_truth = rel_rmse(GT^vis vs GT*), rms_offset: RMS |o_T| in level-0 texels, all_hidden: the level's texels whose texels are all hidden (GT^vis = GT there) of texels; floor_rmse: the RMSE of GT against GT*. seen_area: a(x') = sum_x A(x, x'), the base-plane area of the rays landing in texel x' (mean 1; hidden: 0). methods.<id>.none: the method as today, read at the base point: rel_rmse (and rmse) against GT* and rel_rmse_vs_gt against GT (today's figure); methods.<id>.<p> for the parallax methods p asked for: the same figures of the method read at p's texture point uv' (offset, offset-limited, pom: its level-k kernel moved by uv' - y, bilinear at the level) or masked (smith-slope: the specular term times rho_v and the diffuse term times d(Bbar_v, l) / d(Bbar, l) from the footprint's slope moments; horizon-mask: the method's level-0 parameters over the footprint weighted by V_x(v) max(0, v.n_x) / n_x.z, or its level-0 shading so weighted where its parameters do not filter linearly (vmf)), from the method's own bake (the one compare renders). methods.<id>.split: the method read with the truth's answer to one question at a time, against GT*: where = its NDF read at y + o_T (the landing points' centroid: a perfect rigid offset), which = its footprint's normals weighted by their seen area a(x) (a perfect masking, no offset; read as horizon-mask reads its weights). parallax_methods.<p>.coordinate_error: RMS over the level's texels of |uv' - (y + o_T)|, level-0 texels (none's is split.rms_offset); pom_steps: pom's J at the view; smith_slope: the level's texels where Z_v = 0 (the unmasked lobe kept) and where the diffuse factor's guard (d(Bbar, l) < 0.01) kept D_A; horizon_mask.seen_fraction: F_v, the mean of R_k[V_x(v)]; all_hidden: texels with every W_x = 0 (the method's own value kept). a vs b: a's relative RMSE against b",
        }))
    }
}

/// A method's figures under parallax: `at`, its level-k images under each parallax
/// method (`none` first), each against GT*_k: its rel_rmse per parallax method (the
/// table's row) and its block.
fn with_parallax(
    t: &TexelAligned,
    methods: &[&'static ParallaxMethod],
    at: &[Planes],
) -> (Vec<f64>, Value) {
    let mut figures = serde_json::Map::new();
    let mut row = Vec::new();
    for (p, image) in methods.iter().zip(at) {
        let m = t.method(image);
        row.push(m.rel_rmse);
        figures.insert(p.id.into(), json!(m));
    }
    (row, Value::Object(figures))
}

/// report.json's "height" of a parallax block: the heights' source, strength and
/// residual as the shadows read them, the relief factor, H_lo, H_hi and the mean removed.
pub fn height_json(relief: &Relief) -> Value {
    let (h, field) = (&relief.heights, &relief.field);
    json!({
        "source": h.source.label(),
        "strength": h.strength,
        "residual": h.residual,
        "file": h.companion.as_ref().map(|f| f.display().to_string()),
        "relief": relief.factor,
        "lo": field.lo,
        "hi": field.hi,
        "mean_removed": field.mean,
    })
}
