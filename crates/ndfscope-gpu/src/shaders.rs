//! The WGSL of every pass, composed from the files in `shaders/` and the methods' own
//! files: `common.wgsl` (the pane uniform block, camera rays, the footprint's
//! derivatives and probes, lobes, tone mapping; no bindings) is prepended to every pass but the
//! reduction step.

use ndfscope_core::methods::MethodInfo;

/// Shared WGSL (no bindings), prepended to every pass.
pub const COMMON_WGSL: &str = include_str!("shaders/common.wgsl");
const PANE_WGSL: &str = include_str!("shaders/pane.wgsl");
const KERNELS_WGSL: &str = include_str!("shaders/kernels.wgsl");
const SUPERSAMPLED_WGSL: &str = include_str!("shaders/supersampled.wgsl");
const REDUCE_WGSL: &str = include_str!("shaders/reduce.wgsl");
const DISPLAY_WGSL: &str = include_str!("shaders/display.wgsl");
const BLIT_WGSL: &str = include_str!("shaders/blit.wgsl");

/// The WGSL of a method's radiance pass: common + the method's own WGSL (declared in
/// its `MethodInfo`) + the pane entry + the lookup kernels. A method that does not carry colour gets the
/// diffuse term with the albedo filtered on its own ([`DIFFUSE_ALBEDO_WGSL`]).
pub fn method_shader_source(info: &MethodInfo) -> String {
    let albedo = if info.wgsl.contains("fn method_diffuse_albedo(") {
        ""
    } else {
        DIFFUSE_ALBEDO_WGSL
    };
    format!(
        "{COMMON_WGSL}\n{}\n{albedo}\n{PANE_WGSL}\n{KERNELS_WGSL}",
        info.wgsl
    )
}

/// `Texel::diffuse_albedo`'s default: the albedo (R_k albedo) times D_A(l).
const DIFFUSE_ALBEDO_WGSL: &str = "
fn method_diffuse_albedo(p: ptr<function, Params>, l: vec3f, albedo: vec3f) -> vec3f {
    return albedo * method_diffuse(p, l);
}
";

/// The ground truth's passes (`gt_shade`, `gt_main`).
pub(crate) fn ground_truth_source() -> String {
    format!("{COMMON_WGSL}\n{SUPERSAMPLED_WGSL}")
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
            ("ground truth".to_string(), ground_truth_source()),
            ("reduce".to_string(), reduce_source().to_string()),
            ("display".to_string(), display_source()),
            ("blit".to_string(), blit_source()),
        ];
        for e in METHODS {
            sources.push((e.id().to_string(), method_shader_source(e.info)));
        }
        for m in ndfscope_core::shadows::vis::VIS_METHODS {
            sources.push((m.id.to_string(), crate::vis::vis_shader_source(m)));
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
