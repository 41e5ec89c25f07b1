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
