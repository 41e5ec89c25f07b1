//! The WGSL of every pass, composed from the files in `shaders/` and the methods' own
//! files: `common.wgsl` (the pane uniform block, camera rays, the footprint's
//! derivatives and probes, lobes, tone mapping; no bindings) is prepended to every pass but the
//! reduction step. The method panes and the ground truth come in three lights
//! ([`LightKind`]): the shading's light as before, with shadows, and under an environment;
//! each is its own pipeline, made when first drawn. A method pane with shadows reads its
//! V^ from a pyramid made on the CPU, or evaluates it with a horizon-map visibility
//! method's own WGSL ([`method_source_vis`]: one pipeline per method and visibility
//! method). The method passes end with the view's file: pane_plane.wgsl (the tiled
//! plane), or on a shape the shapes' and the geometric AA rules' WGSL, composed from the
//! core's files ([`method_source_shape`]: one pipeline per method).

use ndfscope_core::methods::{EnvRead, MethodInfo};
use ndfscope_core::rules::engine_rules::Rule;
use ndfscope_core::rules::gsaa::{GSAA_COMMON_WGSL, GSAA_RULES};
use ndfscope_core::shadows::vis::{VIS_COMMON_WGSL, VisMethod};
use ndfscope_core::shapes::{SHAPES, SHAPES_COMMON_WGSL};

/// Shared WGSL (no bindings), prepended to every pass.
pub const COMMON_WGSL: &str = include_str!("shaders/common.wgsl");
const PANE_WGSL: &str = include_str!("shaders/pane.wgsl");
const KERNELS_WGSL: &str = include_str!("shaders/kernels.wgsl");
const SUPERSAMPLED_WGSL: &str = include_str!("shaders/supersampled.wgsl");
const REDUCE_WGSL: &str = include_str!("shaders/reduce.wgsl");
const DISPLAY_WGSL: &str = include_str!("shaders/display.wgsl");
const BLIT_WGSL: &str = include_str!("shaders/blit.wgsl");
const PANE_LIGHT_WGSL: &str = include_str!("shaders/pane_light.wgsl");
const PANE_SHADOWED_WGSL: &str = include_str!("shaders/pane_shadowed.wgsl");
const PANE_VIS_TEXTURE_WGSL: &str = include_str!("shaders/pane_vis_texture.wgsl");
const PANE_VIS_EVAL_WGSL: &str = include_str!("shaders/pane_vis_eval.wgsl");
const PANE_ENV_WGSL: &str = include_str!("shaders/pane_env.wgsl");
const ENV_WGSL: &str = include_str!("shaders/env.wgsl");
const GT_LIGHT_WGSL: &str = include_str!("shaders/gt_light.wgsl");
const GT_SHADOWED_WGSL: &str = include_str!("shaders/gt_shadowed.wgsl");
const GT_ENV_WGSL: &str = include_str!("shaders/gt_env.wgsl");
const PANE_PLANE_WGSL: &str = include_str!("shaders/pane_plane.wgsl");
const PANE_SHAPE_WGSL: &str = include_str!("shaders/pane_shape.wgsl");
const PANE_GSAA_WGSL: &str = include_str!("shaders/pane_gsaa.wgsl");
const PANE_PARALLAX_WGSL: &str = include_str!("shaders/pane_parallax.wgsl");

/// How a pass is lit: which light file it is composed with (and which bindings it has).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum LightKind {
    /// The shading's light.
    Direction,
    /// The shading's light with shadows.
    Shadowed,
    /// An environment.
    Environment,
}

impl LightKind {
    pub const ALL: [LightKind; 3] = [
        LightKind::Direction,
        LightKind::Shadowed,
        LightKind::Environment,
    ];
}

/// The WGSL of a method's radiance pass: common + the method's own WGSL (declared in
/// its `MethodInfo`) + the pane entry + the light's file + the plane's view file + the
/// lookup kernels. A method that does not carry colour gets the
/// diffuse term with the albedo filtered on its own ([`DIFFUSE_ALBEDO_WGSL`]).
pub fn method_shader_source(info: &MethodInfo) -> String {
    method_source(info, LightKind::Direction)
}

/// The WGSL of a method's radiance pass lit as `light`: common + the method's WGSL +
/// the pane entry + the light's file (for an environment: env.wgsl and the method's
/// reads of it, [`env_reads`]) + pane_plane.wgsl + the lookup kernels.
pub(crate) fn method_source(info: &MethodInfo, light: LightKind) -> String {
    method_source_lit(info, light, None, PANE_PLANE_WGSL)
}

/// The WGSL of a method's radiance pass on a shape (`View::Shape`), lit by the shading's
/// light: common + the method's WGSL + the pane entry + pane_light.wgsl + the shapes'
/// WGSL ([`shapes_source`]) + the geometric AA rules' ([`gsaa_source`]) + the lookup
/// kernels.
pub(crate) fn method_source_shape(info: &MethodInfo) -> String {
    let view = format!("{}\n{}", shapes_source(), gsaa_source(info));
    method_source_lit(info, LightKind::Direction, None, &view)
}

/// The WGSL of a method's texel-aligned pane with a parallax method
/// (`View::TexelAlignedParallax`), lit by the shading's light: the plane's method pass
/// ([`method_source`]) + pane_parallax.wgsl (its bindings, uv' and the entry
/// `pane_parallax_main`, which reads the method through the kernels' trilinear taps).
pub(crate) fn method_source_parallax(info: &MethodInfo) -> String {
    format!(
        "{}\n{PANE_PARALLAX_WGSL}",
        method_source(info, LightKind::Direction)
    )
}

/// Whether the method's WGSL gives its GGX lobes (`method_lobe`, Texel::ggx_lobes): the
/// geometric AA rules widen them.
pub(crate) fn has_lobes(info: &MethodInfo) -> bool {
    info.wgsl.contains("fn method_lobe(")
}

/// The specular term of a method's pane on a shape (`view_specular`): for a method that
/// gives its GGX lobes, the core's `GSAA_COMMON_WGSL`, every rule's own WGSL
/// (`GsaaRule::wgsl`), their dispatch on `U.gsaa` (the index in `GSAA_RULES` plus 1), the
/// method's texture rule where it is HDRP's (`method_texture_rule`, which HDRP's rules
/// read) and pane_gsaa.wgsl; for the others the method's own term (a rule is refused
/// there: `PaneDesc::check`). A new rule needs its WGSL file and its line in
/// `GSAA_RULES`, nothing here.
pub(crate) fn gsaa_source(info: &MethodInfo) -> String {
    if !has_lobes(info) {
        return "fn view_specular(p: ptr<function, Params>, h: vec3f) -> f32 {\n    \
                return method_specular(p, h);\n}\n"
            .to_string();
    }
    let mut own = String::new();
    let mut dispatch = String::from("fn gsaa_alpha(g: GsaaIn) -> f32 {\n");
    for (i, rule) in GSAA_RULES.iter().enumerate() {
        own.push_str(rule.wgsl);
        own.push('\n');
        let name = rule.id.replace('-', "_");
        dispatch.push_str(&format!(
            "    if U.gsaa == {}u {{\n        return {name}(g);\n    }}\n",
            i + 1
        ));
    }
    dispatch.push_str("    return g.alpha;\n}\n");
    let texture = if info.rule.is_some_and(|r| r.rule == Rule::Hdrp) {
        "let t = method_texture_rule(p);\n    return vec3f(1.0, t.x, t.y);"
    } else {
        "return vec3f(0.0);"
    };
    format!(
        "{GSAA_COMMON_WGSL}\n{own}\n// The rules of GSAA_RULES by U.gsaa.\n{dispatch}\n\
         /// The texture rule under the lobes' alpha: (1, alpha_mip, r) where it is HDRP's.\n\
         fn gsaa_texture(p: ptr<function, Params>) -> vec3f {{\n    {texture}\n}}\n\
         {PANE_GSAA_WGSL}"
    )
}

/// Where a pixel's centre is on a shape: the core's `SHAPES_COMMON_WGSL`, every shape's
/// own WGSL (`ShapeInfo::wgsl`), their dispatch on `U.shape` (the index in `SHAPES`) and
/// pane_shape.wgsl. A new shape needs its WGSL file beside its Rust file and its line in
/// `SHAPES`, nothing here (one whose `wgsl` is empty is not drawn on the GPU).
pub(crate) fn shapes_source() -> String {
    let mut own = String::new();
    // (name, arguments, type, argument names, what a shape without WGSL gives).
    let mut dispatch = [
        (
            "intersect",
            "o: vec3f, d: vec3f",
            "f32",
            "o, d",
            "return SHAPE_MISS;",
        ),
        ("uv", "p: vec3f", "vec2f", "p", "return vec2f(0.0);"),
        (
            "surface",
            "u: f32, v: f32",
            "ShapeSurface",
            "u, v",
            "var out: ShapeSurface;\n    return out;",
        ),
    ]
    .map(|(f, args, ty, names, none)| {
        (
            format!("fn shape_{f}(s: ShapeSettings, {args}) -> {ty} {{\n"),
            f,
            names,
            none,
        )
    });
    for (i, shape) in SHAPES.iter().enumerate() {
        // A shape without WGSL is refused (PaneDesc::check).
        if shape.wgsl.is_empty() {
            continue;
        }
        own.push_str(shape.wgsl);
        own.push('\n');
        for (text, f, names, _) in &mut dispatch {
            text.push_str(&format!(
                "    if U.shape == {i}u {{\n        return {}_{f}(s, {names});\n    }}\n",
                shape.id
            ));
        }
    }
    let dispatch: String = dispatch
        .iter()
        .map(|(t, _, _, none)| format!("{t}    {none}\n}}\n"))
        .collect();
    format!(
        "{SHAPES_COMMON_WGSL}\n{own}\n// The shapes of SHAPES by U.shape.\n{dispatch}\n{PANE_SHAPE_WGSL}"
    )
}

/// The WGSL of a method's radiance pass with shadows whose V^ horizon-map method `vis`
/// evaluates at the taps with its own WGSL (`VisMethod::wgsl`): common + the method's
/// WGSL + the pane entry + pane_shadowed.wgsl + pane_vis_eval.wgsl (`vis_load` over the
/// stored values, `vis_tap`) + the core's `VIS_COMMON_WGSL` + `vis`'s WGSL + the lookup
/// kernels.
pub(crate) fn method_source_vis(info: &MethodInfo, vis: &VisMethod) -> String {
    method_source_lit(info, LightKind::Shadowed, Some(vis), PANE_PLANE_WGSL)
}

/// The method pass lit as `light` (`vis` evaluating the shadows' V^ when given) with
/// `view`, the view's file (`view_pixel`).
fn method_source_lit(
    info: &MethodInfo,
    light: LightKind,
    vis: Option<&VisMethod>,
    view: &str,
) -> String {
    let albedo = if carries_colour(info) {
        ""
    } else {
        DIFFUSE_ALBEDO_WGSL
    };
    let lit = match light {
        LightKind::Direction => PANE_LIGHT_WGSL.to_string(),
        LightKind::Shadowed => match vis {
            Some(m) => format!(
                "{PANE_SHADOWED_WGSL}\n{PANE_VIS_EVAL_WGSL}\n{VIS_COMMON_WGSL}\n{}",
                m.wgsl
            ),
            None => format!("{PANE_SHADOWED_WGSL}\n{PANE_VIS_TEXTURE_WGSL}"),
        },
        LightKind::Environment => format!("{ENV_WGSL}\n{PANE_ENV_WGSL}\n{}", env_reads(info)),
    };
    format!(
        "{COMMON_WGSL}\n{}\n{albedo}\n{PANE_WGSL}\n{lit}\n{view}\n{KERNELS_WGSL}",
        info.wgsl
    )
}

/// The method's WGSL makes its own coloured diffuse term (it carries colour with the
/// normals).
fn carries_colour(info: &MethodInfo) -> bool {
    info.wgsl.contains("fn method_diffuse_albedo(")
}

/// A method's reads of the environment, `env_specular(p, v)` and
/// `env_diffuse_albedo(p, albedo)` (Texel::env_specular, Texel::env_diffuse_albedo):
/// the specular term as its declaration says (its lobes' prefiltered lookups, its SH
/// series over the texels, or the quadrature of its own lobe); the diffuse term its own
/// closed form where its WGSL has one (`method_env_diffuse_albedo`, or
/// `method_env_diffuse` times the albedo), else the quadrature of its own coloured term
/// (a method that carries colour) or of D_A times the albedo.
fn env_reads(info: &MethodInfo) -> String {
    let specular = match info.env {
        EnvRead::Lobes => ENV_SPECULAR_LOBES,
        EnvRead::ShProduct => ENV_SPECULAR_SH,
        EnvRead::Quadrature => ENV_SPECULAR_QUADRATURE,
    };
    let diffuse = if info.wgsl.contains("fn method_env_diffuse_albedo(") {
        ENV_DIFFUSE_OWN_COLOUR
    } else if info.wgsl.contains("fn method_env_diffuse(") {
        ENV_DIFFUSE_OWN
    } else if carries_colour(info) {
        ENV_DIFFUSE_COLOUR_QUADRATURE
    } else {
        ENV_DIFFUSE_QUADRATURE
    };
    format!("{specular}\n{diffuse}")
}

/// Lighting::phong / Lighting::ggx over the method's lobes (EnvRead::Lobes), in the first
/// pass (no sum over the texels); lobes of weight 0 are not read (vmf's unused lobes,
/// which its CPU evaluation leaves out).
const ENV_SPECULAR_LOBES: &str = "
fn env_specular(p: ptr<function, Params>, v: vec3f) -> vec3f {
    var s = vec3f(0.0);
    if EP.chunk != 0u {
        return s;
    }
    let n = method_lobe_count(p);
    for (var j = 0u; j < n; j++) {
        let lb = method_lobe(p, j);
        if !(lb.w > 0.0) {
            continue;
        }
        if ggx() {
            let a = max(lb.sharpness, GGX_ALPHA_MIN);
            s += env_warped_lobe(v, lb.axis, 2.0 / (a * a), env_ggx_mean_cos(a)) * lb.w;
        } else {
            let a = max(lb.sharpness, 0.0);
            s += env_warped_lobe(v, lb.axis, a, (a + 1.0) / (a + 2.0)) * lb.w;
        }
    }
    return s;
}
";

/// The SH product with the environment's half-vector projection (EnvRead::ShProduct):
/// sum_j E_j dOmega_j times the unclamped series at h_j = normalize(omega_j + v) is
/// sum_lm lambda_l p_lm g_lm(v) (Lighting::half_sh, summed the other way round), then
/// clamped at 0 once the passes are added up (pane_env.wgsl's `env_clamped`).
const ENV_SPECULAR_SH: &str = "
fn env_specular(p: ptr<function, Params>, v: vec3f) -> vec3f {
    var s = vec3f(0.0);
    for (var j = EP.first; j < EP.end; j++) {
        let t = env_texels[j];
        s += t.power.xyz * method_specular_unclamped(p, half_vector(t.dir.xyz, v));
    }
    env_clamped = s;
    return vec3f(0.0);
}
";

/// Lighting::over_h of the method's own f_A (EnvRead::Quadrature).
const ENV_SPECULAR_QUADRATURE: &str = "
fn env_specular(p: ptr<function, Params>, v: vec3f) -> vec3f {
    var s = vec3f(0.0);
    for (var j = EP.first; j < EP.end; j++) {
        let t = env_texels[j];
        s += t.power.xyz * method_specular(p, half_vector(t.dir.xyz, v));
    }
    return s;
}
";

/// The method's own coloured closed form (sh-colour's SH product per channel), in the
/// first pass.
const ENV_DIFFUSE_OWN_COLOUR: &str = "
fn env_diffuse_albedo(p: ptr<function, Params>, albedo: vec3f) -> vec3f {
    if EP.chunk != 0u {
        return vec3f(0.0);
    }
    return method_env_diffuse_albedo(p, albedo);
}
";

/// The albedo times the method's own closed form (sh's SH product), in the first pass.
const ENV_DIFFUSE_OWN: &str = "
fn env_diffuse_albedo(p: ptr<function, Params>, albedo: vec3f) -> vec3f {
    if EP.chunk != 0u {
        return vec3f(0.0);
    }
    return albedo * method_env_diffuse(p);
}
";

/// ColorPart::env_diffuse: the quadrature of the method's coloured diffuse term.
const ENV_DIFFUSE_COLOUR_QUADRATURE: &str = "
fn env_diffuse_albedo(p: ptr<function, Params>, albedo: vec3f) -> vec3f {
    var s = vec3f(0.0);
    for (var j = EP.first; j < EP.end; j++) {
        let t = env_texels[j];
        s += t.power.xyz * method_diffuse_albedo(p, t.dir.xyz, albedo);
    }
    return s;
}
";

/// Texel::env_diffuse_albedo's default: the albedo times Lighting::over_l of D_A.
const ENV_DIFFUSE_QUADRATURE: &str = "
fn env_diffuse_albedo(p: ptr<function, Params>, albedo: vec3f) -> vec3f {
    var s = vec3f(0.0);
    for (var j = EP.first; j < EP.end; j++) {
        let t = env_texels[j];
        s += t.power.xyz * method_diffuse(p, t.dir.xyz);
    }
    return albedo * s;
}
";

/// `Texel::diffuse_albedo`'s default: the albedo (R_k albedo) times D_A(l).
const DIFFUSE_ALBEDO_WGSL: &str = "
fn method_diffuse_albedo(p: ptr<function, Params>, l: vec3f, albedo: vec3f) -> vec3f {
    return albedo * method_diffuse(p, l);
}
";

/// The ground truth's passes (`gt_shade`, `gt_main`), lit as `light`.
pub(crate) fn ground_truth_source(light: LightKind) -> String {
    let lit = match light {
        LightKind::Direction => GT_LIGHT_WGSL.to_string(),
        LightKind::Shadowed => GT_SHADOWED_WGSL.to_string(),
        LightKind::Environment => format!("{ENV_WGSL}\n{GT_ENV_WGSL}"),
    };
    format!("{COMMON_WGSL}\n{SUPERSAMPLED_WGSL}\n{lit}")
}

/// One step of the reduction operator (`reduce_main`), on its own.
pub(crate) fn reduce_source() -> &'static str {
    REDUCE_WGSL
}

/// The display pass (`fullscreen`, `display_main`).
pub(crate) fn display_source() -> String {
    format!("{COMMON_WGSL}\n{DISPLAY_WGSL}")
}

/// The blit (`fullscreen`, `blit_main`).
pub(crate) fn blit_source() -> String {
    format!("{COMMON_WGSL}\n{BLIT_WGSL}")
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndfscope_core::methods::METHODS;
    use wgpu::naga;

    /// Every composed pass parses and passes naga's validation (as wgpu runs it at
    /// pipeline creation), without a device: a WGSL error shows here first.
    #[test]
    fn every_pass_parses_and_validates() {
        let mut sources = vec![
            ("reduce".to_string(), reduce_source().to_string()),
            ("display".to_string(), display_source()),
            ("blit".to_string(), blit_source()),
        ];
        for light in LightKind::ALL {
            sources.push((
                format!("ground truth {light:?}"),
                ground_truth_source(light),
            ));
            for e in METHODS {
                sources.push((
                    format!("{} {light:?}", e.id()),
                    method_source(e.info, light),
                ));
            }
        }
        for e in METHODS {
            sources.push((
                format!("{} on a shape", e.id()),
                method_source_shape(e.info),
            ));
        }
        for m in ndfscope_core::shadows::vis::VIS_METHODS {
            sources.push((m.id.to_string(), crate::vis::vis_shader_source(m)));
            if m.horizon().is_some() {
                for e in METHODS {
                    sources.push((
                        format!("{} shadowed by {}", e.id(), m.id),
                        method_source_vis(e.info, m),
                    ));
                }
            }
        }
        for (name, src) in sources {
            let module = naga::front::wgsl::parse_str(&src)
                .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(&src)));
            naga::valid::Validator::new(
                naga::valid::ValidationFlags::all(),
                naga::valid::Capabilities::default(),
            )
            .validate(&module)
            .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(&src)));
        }
    }
}
