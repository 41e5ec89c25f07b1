// smith (smith.rs): Smith's shadowing of the footprint's slope distribution along the
// light's azimuth, from lean's five slope moments.

/// smith::erfc (Numerical Recipes' erfcc).
fn vis_erfc(x: f32) -> f32 {
    let z = abs(x);
    let t = 1.0 / (1.0 + 0.5 * z);
    let poly = -z * z - 1.26551223 + t * (1.00002368 + t * (0.37409196 + t * (0.09678418
        + t * (-0.18628806 + t * (0.27886807 + t * (-1.13520398 + t * (1.48851587
        + t * (-0.82215223 + t * 0.17087277))))))));
    let ans = t * exp(poly);
    return select(2.0 - ans, ans, x >= 0.0);
}

fn vis_eval(e: f32, a: f32) -> f32 {
    let phi = 6.283185307 * a / f32(vis_azimuths());
    let d = vec2f(cos(phi), sin(phi));
    let b = vec2f(vis_load(0u), vis_load(1u));
    let cxx = vis_load(2u) - b.x * b.x;
    let cxy = vis_load(3u) - b.x * b.y;
    let cyy = vis_load(4u) - b.y * b.y;
    let mu = tan(e);
    let m = -dot(b, d);
    if mu <= m {
        return 0.0;
    }
    let v = max(d.x * d.x * cxx + 2.0 * d.x * d.y * cxy + d.y * d.y * cyy, 0.0);
    if v < 1e-12 {
        return 1.0;
    }
    let nu = (mu - m) / (1.414213562 * sqrt(v));
    let ec = vis_erfc(nu);
    let lambda = (exp(-nu * nu) / (nu * 1.772453851) - ec) / 2.0;
    return (1.0 - ec / 2.0) / (1.0 + lambda);
}
