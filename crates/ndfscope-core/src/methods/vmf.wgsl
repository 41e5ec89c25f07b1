// vMF mixtures (src/methods/vmf.rs): K lobes (a, mu, kappa), 5 channels each; each lobe
// convolved with Blinn-Phong (alpha' = kappa alpha / (kappa + alpha)), the diffuse term
// scaled by the lobe's mean length A(kappa). The parameters do not filter linearly:
// pane.wgsl blends the evaluated taps.

// MAX_LAYERS (declared before this file by vmf.rs and vmf_color.rs): 40 channels at the
// most lobes, 8 (41 under GGX: the mean alpha^2 last).

/// vmf::ggx_lobe_alpha.
fn vmf_ggx_alpha(a2: f32, kappa: f32) -> f32 {
    var v = 1.0;
    if kappa > 0.0 {
        v = max(a2, 0.0) + 2.0 / kappa;
    }
    return clamp(sqrt(v), GGX_ALPHA_MIN, 1.0);
}

/// vmf::convolved_alpha.
fn vmf_convolved_alpha(kappa: f32, a: f32) -> f32 {
    let d = kappa + a;
    if d > 0.0 {
        return kappa * a / d;
    }
    return 0.0;
}

// vmf_mean_length (vmf::mean_length) is in common.wgsl: aniso reads it too.

fn method_specular(p: ptr<function, Params>, h: vec3f) -> f32 {
    var s = 0.0;
    let a2 = par(p, channels() - 1u);
    for (var j = 0u; j < channels() / 5u; j++) {
        let w = par(p, 5u * j);
        if w > 0.0 {
            let mu = vec3f(par(p, 5u * j + 1u), par(p, 5u * j + 2u), par(p, 5u * j + 3u));
            let kappa = par(p, 5u * j + 4u);
            if ggx() {
                s += w * ggx_lobe(dot(mu, h), vmf_ggx_alpha(a2, kappa));
            } else {
                s += w * blinn_phong(dot(mu, h), vmf_convolved_alpha(kappa, alpha()));
            }
        }
    }
    return s;
}

fn method_diffuse(p: ptr<function, Params>, l: vec3f) -> f32 {
    var s = 0.0;
    for (var j = 0u; j < channels() / 5u; j++) {
        let w = par(p, 5u * j);
        if w > 0.0 {
            let mu = vec3f(par(p, 5u * j + 1u), par(p, 5u * j + 2u), par(p, 5u * j + 3u));
            s += w * vmf_mean_length(par(p, 5u * j + 4u)) * max(dot(mu, l), 0.0);
        }
    }
    return s / PI;
}

// Under an environment (EnvRead::Lobes, read by the GPU renderer's environment pass):
// Texel::phong_lobes / ggx_lobes, the K lobes (those of weight 0 are not read).

fn method_lobe_count(p: ptr<function, Params>) -> u32 {
    return channels() / 5u;
}

/// Lobe j: mean mu_j, Blinn-Phong exponent alpha_j' (or GGX alpha_j' under GGX),
/// weight a_j.
fn method_lobe(p: ptr<function, Params>, j: u32) -> EnvLobe {
    let mu = vec3f(par(p, 5u * j + 1u), par(p, 5u * j + 2u), par(p, 5u * j + 3u));
    let kappa = par(p, 5u * j + 4u);
    if ggx() {
        return EnvLobe(mu, vmf_ggx_alpha(par(p, channels() - 1u), kappa), par(p, 5u * j));
    }
    return EnvLobe(mu, vmf_convolved_alpha(kappa, alpha()), par(p, 5u * j));
}
