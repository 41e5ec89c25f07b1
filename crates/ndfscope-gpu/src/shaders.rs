//! The WGSL of every pass, composed from the files in `shaders/` and the methods' own
//! files: `common.wgsl` (the pane uniform block, camera rays, the footprint's
//! derivatives and probes, lobes, tone mapping; no bindings) is prepended to every pass but the
//! reduction step. The method panes and the ground truth come in three lights
//! ([`LightKind`]): the shading's light as before, with shadows, and under an environment;
//! each is its own pipeline, made when first drawn. A method pane with shadows reads its
//! V^ from a pyramid made on the CPU, or evaluates it with a horizon-map visibility
//! method's own WGSL ([`method_source_vis`]: one pipeline per method and visibility
//! method).

use ndfscope_core::methods::{EnvRead, MethodInfo};
use ndfscope_core::shadows::vis::{VIS_COMMON_WGSL, VisMethod};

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
/// its `MethodInfo`) + the pane entry + the lookup kernels. A method that does not carry colour gets the
/// diffuse term with the albedo filtered on its own ([`DIFFUSE_ALBEDO_WGSL`]).
pub fn method_shader_source(info: &MethodInfo) -> String {
    method_source(info, LightKind::Direction)
}

/// The WGSL of a method's radiance pass lit as `light`: common + the method's WGSL +
/// the pane entry + the light's file (for an environment: env.wgsl and the method's
/// reads of it, [`env_reads`]) + the lookup kernels.
pub(crate) fn method_source(info: &MethodInfo, light: LightKind) -> String {
    method_source_lit(info, light, None)
}

/// The WGSL of a method's radiance pass with shadows whose V^ horizon-map method `vis`
/// evaluates at the taps with its own WGSL (`VisMethod::wgsl`): common + the method's
/// WGSL + the pane entry + pane_shadowed.wgsl + pane_vis_eval.wgsl (`vis_load` over the
/// stored values, `vis_tap`) + the core's `VIS_COMMON_WGSL` + `vis`'s WGSL + the lookup
/// kernels.
pub(crate) fn method_source_vis(info: &MethodInfo, vis: &VisMethod) -> String {
    method_source_lit(info, LightKind::Shadowed, Some(vis))
}

fn method_source_lit(info: &MethodInfo, light: LightKind, vis: Option<&VisMethod>) -> String {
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
        "{COMMON_WGSL}\n{}\n{albedo}\n{PANE_WGSL}\n{lit}\n{KERNELS_WGSL}",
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
