
// Spherical harmonics with colour (src/methods/sh_color.rs): after sh's channels, the
// colour-weighted coefficients of bands 0..2, 9 for red, 9 for green, 9 for blue; the
// diffuse term is their clamped-cosine series, not clamped at 0.

fn method_diffuse_albedo(p: ptr<function, Params>, l: vec3f, albedo: vec3f) -> vec3f {
    let o = channels();
    return vec3f(
        sh_series(p, l, 1.0, 2u, o),
        sh_series(p, l, 1.0, 2u, o + 9u),
        sh_series(p, l, 1.0, 2u, o + 18u),
    );
}

/// Under an environment (ColorBands::env_diffuse): one SH product per channel,
/// sum_lm lambda_l g_lm e_lm with the environment's coefficients, not clamped.
fn method_env_diffuse_albedo(p: ptr<function, Params>, albedo: vec3f) -> vec3f {
    let o = channels();
    var d = vec3f(0.0);
    for (var c = 0u; c < 3u; c++) {
        var s = 0.0;
        for (var i = 0u; i < 9u; i++) {
            var lam = 1.0;
            if i >= 4u {
                lam = 0.25;
            } else if i >= 1u {
                lam = 2.0 / 3.0;
            }
            s += par(p, o + 9u * c + i) * lam * env_sh(i)[c];
        }
        d[c] = s;
    }
    return d;
}
