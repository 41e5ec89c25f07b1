// Linear MIP (src/methods/linear.rs): the renormalised mean normal under Blinn-Phong
// and Lambert; under GGX (channel 3 the mean perceptual roughness) GGX of
// max(r_A^2, 0.002).

const MAX_LAYERS: u32 = 1u;

fn linear_mean_normal(p: ptr<function, Params>) -> vec3f {
    return normalize_or_z((*p)[0].xyz);
}

fn method_specular(p: ptr<function, Params>, h: vec3f) -> f32 {
    if ggx() {
        return ggx_lobe(dot(linear_mean_normal(p), h), ggx_alpha_from_roughness((*p)[0].w));
    }
    return blinn_phong(dot(linear_mean_normal(p), h), alpha());
}

fn method_diffuse(p: ptr<function, Params>, l: vec3f) -> f32 {
    return lambert(dot(linear_mean_normal(p), l));
}

// Under an environment (EnvRead::Lobes, read by the GPU renderer's environment pass):
// Texel::phong_lobes / ggx_lobes, one lobe at the mean normal.

fn method_lobe_count(p: ptr<function, Params>) -> u32 {
    return 1u;
}

/// The lobe: axis, Blinn-Phong exponent (or GGX alpha under GGX), weight.
fn method_lobe(p: ptr<function, Params>, j: u32) -> EnvLobe {
    if ggx() {
        return EnvLobe(linear_mean_normal(p), ggx_alpha_from_roughness((*p)[0].w), 1.0);
    }
    return EnvLobe(linear_mean_normal(p), alpha(), 1.0);
}
