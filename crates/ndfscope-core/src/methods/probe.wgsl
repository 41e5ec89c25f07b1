// Probe (src/methods/probe.rs, a test method): linear MIP with the exponent times the
// gain stored in channel 3.

/// 5 channels under GGX (n, gain, roughness).
const MAX_LAYERS: u32 = 2u;

fn probe_mean_normal(p: ptr<function, Params>) -> vec3f {
    return normalize_or_z((*p)[0].xyz);
}

fn method_specular(p: ptr<function, Params>, h: vec3f) -> f32 {
    if ggx() {
        let a = ggx_alpha_from_roughness((*p)[1].x) / max((*p)[0].w, 1.0);
        return ggx_lobe(dot(probe_mean_normal(p), h), a);
    }
    return blinn_phong(dot(probe_mean_normal(p), h), alpha() * (*p)[0].w);
}

fn method_diffuse(p: ptr<function, Params>, l: vec3f) -> f32 {
    return lambert(dot(probe_mean_normal(p), l));
}

// Under an environment (EnvRead::Lobes, read by the GPU renderer's environment pass):
// Texel::phong_lobes / ggx_lobes, one lobe at the mean normal.

fn method_lobe_count(p: ptr<function, Params>) -> u32 {
    return 1u;
}

/// The lobe: axis, Blinn-Phong exponent (or GGX alpha under GGX), weight.
fn method_lobe(p: ptr<function, Params>, j: u32) -> EnvLobe {
    if ggx() {
        let a = ggx_alpha_from_roughness((*p)[1].x) / max((*p)[0].w, 1.0);
        return EnvLobe(probe_mean_normal(p), a, 1.0);
    }
    return EnvLobe(probe_mean_normal(p), alpha() * (*p)[0].w, 1.0);
}
