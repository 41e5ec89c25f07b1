// What the engines' rules share (src/methods/rule.rs): the mean normal n_A and the rule's
// alpha' = rule_alpha_prime(alpha, r) of the engine's own file (engine_rules.rs).
// GGX: alpha = max(p_A^2, 0.002) of channel 3. Blinn-Phong: the exponent through GGX,
// alpha = sqrt(2 / (power + 2)) and back, power' = 2 / alpha'^2 - 2.

const MAX_LAYERS: u32 = 1u;

/// engine_rules::inv_kappa_from_length: (1 - r^2) / (r (3 - r^2)), 0 at r >= 1.
fn rule_inv_kappa(r_in: f32) -> f32 {
    let r = clamp(r_in, 0.0, 1.0);
    if r >= 1.0 {
        return 0.0;
    }
    if r <= 0.0 {
        return BIG;
    }
    return (1.0 - r) * (1.0 + r) / (r * (3.0 - r * r));
}

fn rule_lobe_alpha(p: ptr<function, Params>) -> f32 {
    let r = min(length((*p)[0].xyz), 1.0);
    var a = sqrt(2.0 / (max(alpha(), 0.0) + 2.0));
    if ggx() {
        a = ggx_alpha_from_roughness((*p)[0].w);
    }
    return clamp(rule_alpha_prime(clamp(a, 0.0, 1.0), r), GGX_ALPHA_MIN, 1.0);
}

fn method_specular(p: ptr<function, Params>, h: vec3f) -> f32 {
    let a = max(rule_lobe_alpha(p), GGX_ALPHA_MIN);
    if ggx() {
        return ggx_lobe(dot(normalize_or_z((*p)[0].xyz), h), a);
    }
    let power = max(2.0 / (a * a) - 2.0, 0.0);
    return blinn_phong(dot(normalize_or_z((*p)[0].xyz), h), power);
}

fn method_diffuse(p: ptr<function, Params>, l: vec3f) -> f32 {
    return lambert(dot(normalize_or_z((*p)[0].xyz), l));
}

// Under an environment (EnvRead::Lobes, read by the GPU renderer's environment pass):
// Texel::phong_lobes / ggx_lobes, the rule's one lobe at the mean normal.

fn method_lobe_count(p: ptr<function, Params>) -> u32 {
    return 1u;
}

/// The lobe: axis, Blinn-Phong exponent power' (or GGX alpha' under GGX), weight.
fn method_lobe(p: ptr<function, Params>, j: u32) -> EnvLobe {
    let a = max(rule_lobe_alpha(p), GGX_ALPHA_MIN);
    let n = normalize_or_z((*p)[0].xyz);
    if ggx() {
        return EnvLobe(n, a, 1.0);
    }
    return EnvLobe(n, max(2.0 / (a * a) - 2.0, 0.0), 1.0);
}

// On a shape with a geometric specular AA rule (the GPU renderer's pane_gsaa.wgsl): the
// texel's texture rule (Texel::texture_rule under GGX), alpha before the rule and r.

fn method_texture_rule(p: ptr<function, Params>) -> vec2f {
    return vec2f(ggx_alpha_from_roughness((*p)[0].w), min(length((*p)[0].xyz), 1.0));
}
