//! `ndfscope render --shape sphere|cylinder|torus`: the map on a curved surface (MATH.md,
//! "Curved surfaces and geometric specular antialiasing"), every method against the
//! truth there with the error split into its geometric, footprint and NDF parts, and
//! with `--geometric-aa` every engine's geometric specular AA rule on every method, the
//! family's fitted floor, and the same figures with a flat map (the plain case, where
//! curvature alone spreads the normals).

use super::args::{MapArgs, MethodArgs, bake_one, load_surface, shading_json};
use super::output::{map_json, out_dir, print_table, write_comparison, write_json, write_radiance};
use anyhow::{Result, bail};
use clap::Args;
use ndfscope_core::lobes::{Lobe, Shading};
use ndfscope_core::map::Surface;
use ndfscope_core::measure::curved::{
    self, Floor, ShapeMethodFigures, ShapeReference, Widen, debiased_rel_rms_of_difference,
    family_floor, method_figures, shading_normal_spread, shape_footprint_reference,
    shape_reference, widened_image,
};
use ndfscope_core::methods::{Base, MethodEntry, MethodSettings};
use ndfscope_core::planes::Planes;
use ndfscope_core::render::curved::{NormalDerivative, POLE_DEG, ShapeView};
use ndfscope_core::render::{Perspective, Prepared};
use ndfscope_core::rules::gsaa::GsaaRule;
use ndfscope_core::shapes::mesh::Mesh;
use ndfscope_core::shapes::{SHAPES, Shape, ShapeInfo, shape_by_id};
use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

/// The shape's flags of `render`.
#[derive(Args, Debug, Clone)]
pub struct ShapeArgs {
    /// The surface the map is put on: plane (today's view), sphere, cylinder or torus
    /// (docs/curved.md). Its centre is the camera's target.
    #[arg(long, value_name = "SHAPE", value_parser = parse_shape, group = "on_shape")]
    pub shape: Option<&'static ShapeInfo>,
    /// A glTF 2.0 mesh (.gltf or .glb) to put the map on, in place of --shape: centred
    /// and scaled to a farthest point 1 from the camera's target, mapped by its first
    /// texture coordinates; without --map its material's own normal texture is the map
    /// (docs/curved.md, "Meshes"). The --radius, --tube and --tiles flags do not apply.
    #[arg(
        long,
        value_name = "PATH",
        group = "on_shape",
        conflicts_with = "shape"
    )]
    pub mesh: Option<PathBuf>,
    /// The sphere's and the cylinder's radius, the torus's major radius R.
    #[arg(long, default_value_t = 1.0)]
    pub radius: f32,
    /// The cylinder's height.
    #[arg(long, default_value_t = 2.0)]
    pub shape_height: f32,
    /// The torus's tube radius r (< --radius).
    #[arg(long, default_value_t = 0.4)]
    pub tube: f32,
    /// Tiles of the map per revolution (an integer: the seam matches).
    #[arg(long, default_value_t = 4)]
    pub tiles_u: u32,
    /// Tiles along v (default: square texels; docs/curved.md).
    #[arg(long)]
    pub tiles_v: Option<f32>,
    /// Geometric specular AA: none, all, or comma-separated rule ids (gsaa-filament,
    /// gsaa-hdrp, gsaa-hdrp-projected, gsaa-godot, gsaa-unreal, gsaa-tokuyoshi19,
    /// gsaa-tokuyoshi21); every rule on every method, with the family's fitted floor and
    /// the plain case (a flat map). GGX only.
    #[arg(
        long,
        value_name = "LIST",
        default_value = "none",
        requires = "on_shape"
    )]
    pub geometric_aa: String,
    /// How the rules' dN/dx is taken: analytic (the shape's own derivative), or
    /// pixel-difference (N's one-pixel difference at the neighbours' hits, as a GPU's ddx).
    #[arg(long, default_value = "analytic", requires = "on_shape")]
    pub normal_derivative: NormalDerivative,
    /// A pixel with a hit this close to a pole of the sphere, degrees, is left out.
    #[arg(long, default_value_t = POLE_DEG, requires = "on_shape")]
    pub pole_margin: f32,
}

fn parse_shape(s: &str) -> std::result::Result<&'static ShapeInfo, String> {
    shape_by_id(s.trim()).ok_or_else(|| {
        let ids: Vec<_> = SHAPES.iter().map(|s| s.id).collect();
        format!("unknown shape '{s}' ({})", ids.join(", "))
    })
}

impl ShapeArgs {
    /// The --mesh file read, centred and scaled ([`Mesh::normalise`]), its notes said on
    /// stderr; None without --mesh. A bad file is refused naming it.
    pub fn load_mesh(&self) -> Result<Option<Arc<Mesh>>> {
        let Some(path) = &self.mesh else {
            return Ok(None);
        };
        let t = Instant::now();
        let mut m = Mesh::load(path)?;
        m.normalise();
        eprintln!(
            "{}: {} triangles, {} vertices ({:.2} s)",
            path.display(),
            m.triangle_count(),
            m.vertex_count(),
            t.elapsed().as_secs_f64()
        );
        for n in &m.notes {
            eprintln!("  {n}");
        }
        Ok(Some(Arc::new(m)))
    }

    /// The shape and the view of `cam`, checked; None for today's plane (no --shape nor
    /// --mesh, or --shape plane without rules). `mesh`: [`ShapeArgs::load_mesh`]'s.
    pub fn view(
        &self,
        cam: Perspective,
        mesh: Option<Arc<Mesh>>,
    ) -> Result<Option<(ShapeView, Vec<&'static GsaaRule>)>> {
        let shape = match (self.shape, mesh) {
            (_, Some(m)) => Shape::mesh(m),
            (Some(info), None) => Shape {
                info,
                tile: cam.tile,
                radius: self.radius,
                height: self.shape_height,
                tube: self.tube,
                tiles_u: self.tiles_u,
                tiles_v: self.tiles_v,
                mesh: None,
            },
            (None, None) => return Ok(None),
        };
        let rules = curved::parse_rules(&self.geometric_aa)?;
        let mut cam = cam;
        if !shape.is_plane() {
            // The camera looks at the shape's centre.
            cam.target = glam::Vec2::ZERO;
        }
        let view = ShapeView {
            shape,
            cam,
            pole_deg: self.pole_margin,
            dn: self.normal_derivative,
        };
        view.validate()?;
        Ok(Some((view, rules)))
    }
}

/// The surface `render` draws: --map's, or without it the --mesh's own normal texture
/// (the texture's file, or the mesh's, among the inputs that are never overwritten).
pub fn load_surface_or_mesh_texture(
    map: &MapArgs,
    mesh: Option<&Mesh>,
) -> Result<(Surface, Vec<PathBuf>)> {
    let mut inputs: Vec<PathBuf> = mesh.map(|m| m.path.clone()).into_iter().collect();
    if !map.map.is_empty() {
        let (s, i) = load_surface(map)?;
        inputs.extend(i);
        return Ok((s, inputs));
    }
    let Some(m) = mesh else {
        bail!(
            "--map is needed (a normal map file or builtin:NAME), or --mesh with a normal texture of its own"
        );
    };
    let Some(tex) = &m.normal_texture else {
        bail!(
            "{}: its material has no normal texture; give the map with --map",
            m.path.display()
        );
    };
    let surface = tex.open(&m.path)?;
    eprintln!(
        "the map: {}'s own normal texture, {}",
        m.path.display(),
        tex.label(&m.path).display()
    );
    inputs.push(tex.label(&m.path));
    Ok((surface, inputs))
}

/// What `render --shape` reads of `render`'s flags.
pub struct ShapeRun<'a> {
    pub map: &'a MapArgs,
    pub methods: &'a MethodArgs,
    pub spp: usize,
    pub footprint_spp: usize,
    pub seed: u64,
    pub force: bool,
    pub exposure: Option<f32>,
    pub out: &'a Path,
}

/// The figures of one map on the view.
struct MapFigures {
    reference: ShapeReference,
    reference_seconds: f64,
    geometric: ndfscope_core::measure::noisy::Debiased,
    footprint_se: f64,
    methods: Vec<ShapeMethodFigures>,
    floor: Option<Floor>,
    images: Vec<(&'static str, Planes, f64, f64)>,
    rule_images: Vec<(String, Planes)>,
}

#[allow(clippy::too_many_arguments)]
fn figures(
    prepared: &Prepared,
    s: &Shading,
    view: &ShapeView,
    list: &[&'static MethodEntry],
    settings: &MethodSettings,
    rules: &[&'static GsaaRule],
    r: &ShapeRun,
    what: &str,
) -> MapFigures {
    eprintln!("{what}: the reference, {} samples a pixel", r.spp);
    let t = Instant::now();
    let reference = shape_reference(prepared, s, view, r.spp, r.seed);
    let reference_seconds = t.elapsed().as_secs_f64();
    let mask = reference.mask();
    let se = reference.image.rel_std_error(Some(&mask));
    eprintln!(
        "{what}: reference {} spp in {reference_seconds:.2} s, relative standard error {se:.4}",
        reference.spp
    );
    let fp = shape_footprint_reference(prepared, s, view, r.footprint_spp, r.seed ^ 0xF00D);
    let geometric = debiased_rel_rms_of_difference(&reference.geometric, &reference.image, &mask);
    let all_levels = 0..=prepared.level_count() - 1;
    let base = Base::of(s);
    let size = (view.cam.width, view.cam.height);
    let mut methods = Vec::new();
    let mut images = Vec::new();
    let mut rule_images = Vec::new();
    let mut fit_lobes = None;
    for e in list {
        let (b, bake_s) = bake_one(prepared, e, settings, base, all_levels.clone());
        let (f, lobes) = method_figures(prepared, s, view, &reference, &fp, &b, rules);
        if !f.geometric_aa.is_empty() {
            let s_n = shading_normal_spread(&lobes, size.0);
            for rule in rules {
                if let Some(img) = widened_image(&lobes, &s_n, size, s.ks, Widen::Rule(rule)) {
                    rule_images.push((format!("{}+{}", e.info.id, rule.id), img));
                }
            }
        }
        images.push((
            e.info.id,
            curved::own_image(&lobes, size),
            bake_s + f.seconds,
            bake_s,
        ));
        if std::ptr::eq(e.info, &ndfscope_core::methods::fit::INFO) {
            fit_lobes = Some(lobes);
        }
        methods.push(f);
    }
    let floor = if rules.is_empty() || s.lobe != Lobe::Ggx {
        None
    } else {
        let lobes = match fit_lobes {
            Some(l) => l,
            None => {
                let (b, _) = bake_one(
                    prepared,
                    &ndfscope_core::methods::fit::ENTRY,
                    settings,
                    base,
                    all_levels,
                );
                curved::method_lobes(prepared, &b, s, view)
            }
        };
        family_floor(&lobes, size, s.ks, &reference.image, &fp, &mask)
    };
    MapFigures {
        footprint_se: fp.rel_std_error(Some(&mask)),
        reference,
        reference_seconds,
        geometric,
        methods,
        floor,
        images,
        rule_images,
    }
}

fn figures_json(f: &MapFigures) -> Value {
    let edges: serde_json::Map<String, Value> = f
        .reference
        .edge_counts()
        .into_iter()
        .map(|(e, n)| (e.name().to_string(), json!(n)))
        .collect();
    let methods: serde_json::Map<String, Value> = f
        .methods
        .iter()
        .map(|m| {
            let rules: serde_json::Map<String, Value> = m
                .geometric_aa
                .iter()
                .map(|g| {
                    (
                        g.rule.to_string(),
                        json!({
                            "rel_rmse": g.total.rel_rmse,
                            "rel_rmse_ndf": g.ndf.rel_rmse,
                            "rmse_over_max": g.rmse_over_max,
                            "seconds": g.seconds,
                        }),
                    )
                })
                .collect();
            (
                m.id.to_string(),
                json!({
                    "rel_rmse": m.total.rel_rmse,
                    "rel_rmse_raw": m.total.rel_rmse_raw,
                    "rel_rmse_ndf": m.ndf.rel_rmse,
                    "rel_rmse_footprint": m.footprint.rel_rmse,
                    "rmse_over_max": m.rmse_over_max,
                    "render_seconds": m.seconds,
                    "geometric_aa": rules,
                }),
            )
        })
        .collect();
    json!({
        "reference": {
            "spp": f.reference.spp,
            "rel_std_error": f.reference.image.rel_std_error(Some(&f.reference.mask())),
            "seconds": f.reference_seconds,
        },
        "footprint_rel_std_error": f.footprint_se,
        "pixels": f.reference.edge.iter().filter(|e| e.is_none()).count(),
        "edge_pixels": edges,
        "geometric": f.geometric.rel_rmse,
        "methods": methods,
        "floor": f.floor.map(|fl| json!({
            "c": fl.c,
            "rel_rmse": fl.total.rel_rmse,
            "rel_rmse_ndf": fl.ndf.rel_rmse,
            "form": "alpha'^2 = alpha^2 + c S on fit, no clamp",
        })),
    })
}

/// `render --shape`: the figures on the shape (and, with rules, the plain case), the
/// images and report.json.
#[allow(clippy::too_many_arguments)]
pub fn render_shape(
    r: &ShapeRun,
    view: ShapeView,
    rules: Vec<&'static GsaaRule>,
    surface: Surface,
    inputs: &[PathBuf],
    s: &Shading,
    list: &[&'static MethodEntry],
    settings: &MethodSettings,
) -> Result<()> {
    if !rules.is_empty() && s.lobe != Lobe::Ggx {
        bail!("--geometric-aa: the rules widen a GGX alpha; use --lobe ggx");
    }
    let prepared = Prepared::new(surface);
    view.check_lighting(&prepared)?;
    // What the references will cost: a probe of the real reference at 2 samples a
    // pixel, times the samples asked for (the reference, the footprint-matched one), and
    // again for the plain case.
    let t = Instant::now();
    let _ = shape_reference(&prepared, s, &view, 2, r.seed ^ 0x9B0B);
    let per_spp = t.elapsed().as_secs_f64() / 2.0;
    let runs = if rules.is_empty() { 1.0 } else { 2.0 };
    let estimate = per_spp * (r.spp + r.footprint_spp / 4) as f64 * runs;
    super::budget::check(
        &format!(
            "the references on the {} ({}x{} pixels, {} samples a pixel{})",
            view.shape.info.name,
            view.cam.width,
            view.cam.height,
            r.spp,
            if rules.is_empty() {
                ""
            } else {
                ", and the plain case"
            }
        ),
        estimate,
        r.force,
    )?;
    out_dir(r.out, inputs)?;
    let main = figures(&prepared, s, &view, list, settings, &rules, r, "map");
    let plain = if rules.is_empty() {
        None
    } else {
        let (w, h) = (prepared.map.width, prepared.map.height);
        let flat = ndfscope_core::map::open(&format!("builtin:flat@{w}x{h}"), &Default::default())?;
        let p = Prepared::new(flat);
        Some(figures(
            &p,
            s,
            &view,
            list,
            settings,
            &rules,
            r,
            "plain (a flat map)",
        ))
    };
    let gt = main.reference.image.mean.clone();
    let (mut report, scale, exposure) =
        write_comparison(r.out, "supersampled", &gt, &main.images, r.exposure, inputs)?;
    for m in &main.methods {
        if let Some(e) = report.get_mut(m.id) {
            e["rel_rmse_raw"] = e["rel_rmse"].clone();
            e["rel_rmse"] = json!(m.total.rel_rmse);
            e["rel_rmse_ndf"] = json!(m.ndf.rel_rmse);
        }
    }
    if !main.rule_images.is_empty() {
        let dir = r.out.join("geometric_aa");
        out_dir(&dir, inputs)?;
        for (name, img) in &main.rule_images {
            write_radiance(&dir, name, img, exposure, inputs)?;
        }
    }
    let mut report_json = json!({
        "view": "perspective",
        "camera": view.cam,
        "shape": shape_json(&view, &prepared),
        "figures": figures_json(&main),
        "geometric_aa_rules": rules.iter().map(|g| json!({
            "id": g.id, "name": g.name, "source": g.source, "formula": g.formula,
            "pairs_with": ndfscope_core::methods::gsaa_pairing(g).info.id,
        })).collect::<Vec<_>>(),
        "methods": report,
        "shading": shading_json(s, r.map),
        "settings": settings,
        "heatmap_scale": scale,
        "exposure": exposure,
        "map": map_json(&prepared),
    });
    if let Some(p) = &plain {
        report_json["plain"] = figures_json(p);
    }
    write_json(&r.out.join("report.json"), &report_json)?;
    println!(
        "{} on the {}: reference {} spp, geometric part {:.4}, {} pixels counted",
        prepared.map.report.source,
        view.shape.info.name,
        main.reference.spp,
        main.geometric.rel_rmse,
        main.reference.edge.iter().filter(|e| e.is_none()).count()
    );
    print_table(&report);
    print_rules("map", &main);
    if let Some(p) = &plain {
        print_rules("plain", p);
    }
    eprintln!("wrote {}", r.out.display());
    let _ = r.methods;
    Ok(())
}

/// report.json's shape: its id and settings (a mesh's file and placement instead of
/// radii and tiles).
fn shape_json(view: &ShapeView, prepared: &Prepared) -> Value {
    let sh = &view.shape;
    let mut v = match &sh.mesh {
        Some(m) => json!({ "id": sh.info.id, "mesh": mesh_json(m) }),
        None => json!({
            "id": sh.info.id,
            "radius": sh.radius,
            "height": sh.height,
            "tube": sh.tube,
            "tiles_u": sh.tiles_u,
            "tiles_v": sh.tiles_v(prepared.map.width, prepared.map.height),
        }),
    };
    v["pole_margin_deg"] = json!(view.pole_deg);
    v["normal_derivative"] = json!(view.dn.name());
    v
}

/// report.json's account of a mesh: its file, size, placement, notes and normal texture.
fn mesh_json(m: &Mesh) -> Value {
    let (centre, scale) = m.placement().unwrap_or((glam::Vec3::ZERO, 1.0));
    json!({
        "file": m.path.display().to_string(),
        "triangles": m.triangle_count(),
        "vertices": m.vertex_count(),
        "centre": centre.to_array(),
        "scale": scale,
        "notes": m.notes,
        "normal_texture": m.normal_texture.as_ref().map(|t| t.label(&m.path).display().to_string()),
    })
}

/// The rules' total errors, a row a method.
fn print_rules(what: &str, f: &MapFigures) {
    let Some(first) = f.methods.iter().find(|m| !m.geometric_aa.is_empty()) else {
        return;
    };
    let head: Vec<_> = first.geometric_aa.iter().map(|g| g.rule).collect();
    println!(
        "{what}: rel_rmse with each geometric AA rule (geometric part {:.4})",
        f.geometric.rel_rmse
    );
    println!(
        "{:<12}{}",
        "",
        head.iter().map(|h| format!("{h:>18}")).collect::<String>()
    );
    for m in &f.methods {
        if m.geometric_aa.is_empty() {
            continue;
        }
        let row: String = m
            .geometric_aa
            .iter()
            .map(|g| format!("{:>18.4}", g.total.rel_rmse))
            .collect();
        println!("{:<12}{row}", m.id);
    }
    if let Some(fl) = f.floor {
        println!("floor: c* = {:.4}, rel_rmse {:.4}", fl.c, fl.total.rel_rmse);
    }
}
