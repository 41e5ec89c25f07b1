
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
