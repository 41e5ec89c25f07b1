// Spherical harmonics with colour (src/methods/sh_color.rs): after sh's channels, the
// colour-weighted coefficients g_lm of bands 0..2, 9 for red, 9 for green, 9 for blue.
// The diffuse term is sh's own times E[c] = g_00 / p_00, plus the band-2 series of
// g_lm - E[c] p_lm (the covariance of colour and the cosine), clamped at 0 once.

/// Where sh's own bands 0..2 for the diffuse term start: 0, or after the (L + 1)^2
/// specular channels under GGX (its 9 unweighted bands).
fn sh_color_plain_bands() -> u32 {
    if ggx() {
        return (sh_order() + 1u) * (sh_order() + 1u);
    }
    return 0u;
}

/// The last band of the residual: 2, or sh's order L where it is below 2 (Blinn-Phong;
/// ColorBands' residual_coeffs).
fn sh_color_band() -> u32 {
    if ggx() {
        return 2u;
    }
    return min(sh_order(), 2u);
}

fn sh_color_mean(p: ptr<function, Params>, c: u32) -> f32 {
    let p00 = par(p, sh_color_plain_bands());
    if p00 > 0.0 {
        return par(p, channels() + 9u * c) / p00;
    }
    return 0.0;
}

fn method_diffuse_albedo(p: ptr<function, Params>, l: vec3f, albedo: vec3f) -> vec3f {
    let o = channels();
    let da = method_diffuse(p, l);
    let b = sh_color_band();
    let plain = sh_series(p, l, 1.0, b, sh_color_plain_bands());
    var d = vec3f(0.0);
    for (var c = 0u; c < 3u; c++) {
        let ec = sh_color_mean(p, c);
        d[c] = max(ec * da + sh_series(p, l, 1.0, b, o + 9u * c) - ec * plain, 0.0);
    }
    return d;
}

/// Under an environment (ColorBands::env_diffuse): sh's closed form times E[c], plus one
/// SH product per channel, sum_lm lambda_l (g_lm - E[c] p_lm) e_lm, clamped at 0 once.
fn method_env_diffuse_albedo(p: ptr<function, Params>, albedo: vec3f) -> vec3f {
    let o = channels();
    let q = sh_color_plain_bands();
    let da = method_env_diffuse(p);
    let k = (sh_color_band() + 1u) * (sh_color_band() + 1u);
    var d = vec3f(0.0);
    for (var c = 0u; c < 3u; c++) {
        let ec = sh_color_mean(p, c);
        var s = 0.0;
        for (var i = 0u; i < k; i++) {
            var lam = 1.0;
            if i >= 4u {
                lam = 0.25;
            } else if i >= 1u {
                lam = 2.0 / 3.0;
            }
            s += (par(p, o + 9u * c + i) - ec * par(p, q + i)) * lam * env_sh(i)[c];
        }
        d[c] = max(ec * da[c] + s, 0.0);
    }
    return d;
}
