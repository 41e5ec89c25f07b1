// Fitted GGX lobe (src/methods/fit.rs): (n', alpha') per texel, GGX of alpha' at n'; under Blinn-Phong the base
// lobe is added in GGX terms, alpha''^2 = 2 / (power + 2) + alpha'^2 - 0.002^2, and brought
// back as power'' = 2 / alpha''^2 - 2. The parameters do not filter linearly: pane.wgsl
// blends the evaluated taps.

const MAX_LAYERS: u32 = 1u;

fn method_specular(p: ptr<function, Params>, h: vec3f) -> f32 {
    let a_fit = (*p)[0].w;
    if ggx() {
        return ggx_lobe(dot(normalize_or_z((*p)[0].xyz), h), clamp(a_fit, GGX_ALPHA_MIN, 1.0));
    }
    let b2 = 2.0 / (max(alpha(), 0.0) + 2.0);
    let a2 = max(b2 + max(a_fit * a_fit - 0.000004, 0.0), 0.000004);
    let power = max(2.0 / a2 - 2.0, 0.0);
    return blinn_phong(dot(normalize_or_z((*p)[0].xyz), h), power);
}

fn method_diffuse(p: ptr<function, Params>, l: vec3f) -> f32 {
    return lambert(dot(normalize_or_z((*p)[0].xyz), l));
}

// Under an environment (EnvRead::Lobes, read by the GPU renderer's environment pass):
// Texel::phong_lobes / ggx_lobes, the fitted lobe.

fn method_lobe_count(p: ptr<function, Params>) -> u32 {
    return 1u;
}

/// The lobe: axis n', Blinn-Phong exponent power'' (or GGX alpha' under GGX), weight.
fn method_lobe(p: ptr<function, Params>, j: u32) -> EnvLobe {
    let n = normalize_or_z((*p)[0].xyz);
    let a_fit = (*p)[0].w;
    if ggx() {
        return EnvLobe(n, clamp(a_fit, GGX_ALPHA_MIN, 1.0), 1.0);
    }
    let b2 = 2.0 / (max(alpha(), 0.0) + 2.0);
    let a2 = max(b2 + max(a_fit * a_fit - 0.000004, 0.0), 0.000004);
    return EnvLobe(n, max(2.0 / a2 - 2.0, 0.0), 1.0);
}
