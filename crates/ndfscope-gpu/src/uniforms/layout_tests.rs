//! The Rust uniform structs against their WGSL structs, as naga lays them out for the
//! uniform address space: the same fields in the same order, at the same offsets, of the
//! same types, and the same total size (so `bytes_of` fills the block exactly).

use super::{DisplayUniforms, EnvPass, EnvUniforms, PaneUniforms, ParallaxUniforms, VisUniform};
use crate::shaders;
use wgpu::naga;

/// (name, offset, type as Rust writes it) of each member of WGSL struct `name`, and the
/// struct's size.
fn wgsl_struct(source: &str, name: &str) -> (Vec<(String, usize, String)>, usize) {
    let module = naga::front::wgsl::parse_str(source)
        .unwrap_or_else(|e| panic!("{}", e.emit_to_string(source)));
    let (_, ty) = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no struct {name} in the WGSL"));
    let naga::TypeInner::Struct { members, span } = &ty.inner else {
        panic!("{name} is not a struct");
    };
    let fields = members
        .iter()
        .map(|m| {
            let ty = rust_spelling(&module.types[m.ty].inner);
            (m.name.clone().unwrap_or_default(), m.offset as usize, ty)
        })
        .collect();
    (fields, *span as usize)
}

/// How the Rust struct spells a WGSL member type (`vec3f` is `[f32; 3]`).
fn rust_spelling(inner: &naga::TypeInner) -> String {
    let scalar = |s: &naga::Scalar| match (s.kind, s.width) {
        (naga::ScalarKind::Float, 4) => "f32".to_string(),
        (naga::ScalarKind::Uint, 4) => "u32".to_string(),
        (naga::ScalarKind::Sint, 4) => "i32".to_string(),
        other => format!("{other:?}"),
    };
    match inner {
        naga::TypeInner::Scalar(s) => scalar(s),
        naga::TypeInner::Vector { size, scalar: s } => format!("[{};{}]", scalar(s), *size as u8),
        other => format!("{other:?}"),
    }
}

fn assert_mirrors(
    rust_name: &str,
    rust_fields: &[(&str, usize, &str)],
    rust_size: usize,
    source: &str,
) {
    let (wgsl, wgsl_size) = wgsl_struct(source, rust_name);
    let rust: Vec<(String, usize, String)> = rust_fields
        .iter()
        .map(|(n, o, t)| (n.to_string(), *o, t.replace(' ', "")))
        .collect();
    for (i, (r, w)) in rust.iter().zip(&wgsl).enumerate() {
        assert_eq!(
            r, w,
            "{rust_name} field {i}: Rust (name, offset, type) vs WGSL"
        );
    }
    assert_eq!(
        rust.len(),
        wgsl.len(),
        "{rust_name}: {} Rust fields, {} WGSL members",
        rust.len(),
        wgsl.len()
    );
    assert_eq!(
        rust_size, wgsl_size,
        "{rust_name}: size_of vs the WGSL size"
    );
}

#[test]
fn pane_uniforms_mirror_common_wgsl() {
    assert_mirrors(
        "PaneUniforms",
        PaneUniforms::FIELDS,
        std::mem::size_of::<PaneUniforms>(),
        shaders::COMMON_WGSL,
    );
}

#[test]
fn display_uniforms_mirror_display_wgsl() {
    assert_mirrors(
        "DisplayUniforms",
        DisplayUniforms::FIELDS,
        std::mem::size_of::<DisplayUniforms>(),
        &shaders::display_source(),
    );
}

#[test]
fn vis_uniforms_mirror_vis_bindings_wgsl() {
    assert_mirrors(
        "VisUniform",
        VisUniform::FIELDS,
        std::mem::size_of::<VisUniform>(),
        &crate::vis::vis_shader_source(ndfscope_core::shadows::vis::VIS_METHODS[0]),
    );
}

#[test]
fn env_uniforms_mirror_env_wgsl() {
    assert_mirrors(
        "EnvUniforms",
        EnvUniforms::FIELDS,
        std::mem::size_of::<EnvUniforms>(),
        &shaders::ground_truth_source(shaders::LightKind::Environment),
    );
}

#[test]
fn env_pass_mirrors_env_wgsl() {
    assert_mirrors(
        "EnvPass",
        EnvPass::FIELDS,
        std::mem::size_of::<EnvPass>(),
        &shaders::ground_truth_source(shaders::LightKind::Environment),
    );
}

#[test]
fn parallax_uniforms_mirror_pane_parallax_wgsl() {
    let info = ndfscope_core::methods::METHODS[0].info;
    assert_mirrors(
        "ParallaxUniforms",
        ParallaxUniforms::FIELDS,
        std::mem::size_of::<ParallaxUniforms>(),
        &shaders::method_source_parallax(info),
    );
}

/// The comparison itself catches a reordering, a renamed field and a changed type (so
/// the tests above could fail).
#[test]
fn a_mismatch_is_caught() {
    let wgsl = "struct S { a: vec3f, b: f32, c: vec2u }";
    let ok = [
        ("a", 0, "[f32; 3]"),
        ("b", 12, "f32"),
        ("c", 16, "[u32; 2]"),
    ];
    assert_mirrors("S", &ok, 32, wgsl);
    let cases: [&[(&str, usize, &str)]; 3] = [
        &[("b", 0, "f32"), ("a", 4, "[f32; 3]"), ("c", 16, "[u32; 2]")],
        &[
            ("a", 0, "[f32; 3]"),
            ("bb", 12, "f32"),
            ("c", 16, "[u32; 2]"),
        ],
        &[
            ("a", 0, "[f32; 3]"),
            ("b", 12, "u32"),
            ("c", 16, "[u32; 2]"),
        ],
    ];
    for bad in cases {
        let r = std::panic::catch_unwind(|| assert_mirrors("S", bad, 32, wgsl));
        assert!(r.is_err(), "{bad:?} passed");
    }
    // A vec3 after a vec3 is padded in WGSL, not in a Rust array: offsets differ.
    let padded = "struct T { a: vec3f, b: vec3f }";
    let r = std::panic::catch_unwind(|| {
        assert_mirrors(
            "T",
            &[("a", 0, "[f32; 3]"), ("b", 12, "[f32; 3]")],
            24,
            padded,
        )
    });
    assert!(r.is_err(), "implicit WGSL padding passed");
}
