// Toksvig (src/methods/toksvig.rs): the exponent shrinks with the length r of the mean
// normal, alpha' = alpha r / (r + alpha (1 - r)).

const MAX_LAYERS: u32 = 1u;

/// toksvig::toksvig_alpha.
fn toksvig_alpha(a: f32, r_in: f32) -> f32 {
    let r = clamp(r_in, 0.0, 1.0);
    let d = r + a * (1.0 - r);
    if d <= 0.0 {
        return 0.0;
    }
    return a * r / d;
}

/// toksvig::toksvig_ggx_alpha.
fn toksvig_ggx_alpha(a2_in: f32, r_in: f32) -> f32 {
    let r = clamp(r_in, 0.0, 1.0);
    var a2 = 1.0;
    if r > 0.0 {
        a2 = max(a2_in, 0.0) + 2.0 * (1.0 - r) / r;
    }
    return clamp(sqrt(a2), GGX_ALPHA_MIN, 1.0);
}

fn method_specular(p: ptr<function, Params>, h: vec3f) -> f32 {
    let m = (*p)[0].xyz;
    let r = min(length(m), 1.0);
    if ggx() {
        return ggx_lobe(dot(normalize_or_z(m), h), toksvig_ggx_alpha((*p)[0].w, r));
    }
    let a = toksvig_alpha(alpha(), r);
    return blinn_phong(dot(normalize_or_z(m), h), a);
}

fn method_diffuse(p: ptr<function, Params>, l: vec3f) -> f32 {
    return max(dot((*p)[0].xyz, l), 0.0) / PI;
}

// Under an environment (EnvRead::Lobes, read by the GPU renderer's environment pass):
// Texel::phong_lobes / ggx_lobes, one lobe of alpha' at the mean normal.

fn method_lobe_count(p: ptr<function, Params>) -> u32 {
    return 1u;
}

/// The lobe: axis, Blinn-Phong exponent alpha' (or GGX alpha' under GGX), weight.
fn method_lobe(p: ptr<function, Params>, j: u32) -> EnvLobe {
    let m = (*p)[0].xyz;
    let r = min(length(m), 1.0);
    if ggx() {
        return EnvLobe(normalize_or_z(m), toksvig_ggx_alpha((*p)[0].w, r), 1.0);
    }
    return EnvLobe(normalize_or_z(m), toksvig_alpha(alpha(), r), 1.0);
}
