// gsaa-hdrp-projected (hdrp_projected.rs): zeta = alpha^2 / (1 - alpha^2),
// f = sat(zeta + min(2 (v_t + v_g), 0.2^2)), alpha'^2 = f / (f + 1); hdrp.wgsl's helpers.
fn gsaa_hdrp_projected(g: GsaaIn) -> f32 {
    let av = gsaa_hdrp_alpha_and_variance(g);
    let v_g = gsaa_hdrp_geometric(g);
    let a2 = av.x * av.x;
    // alpha = 1 gives zeta = +infinity, which sat takes to 1.
    var zeta = 3.4e38;
    if a2 < 1.0 {
        zeta = a2 / (1.0 - a2);
    }
    let f = gsaa_sat(zeta + min(2.0 * (av.y + v_g), 0.2 * 0.2));
    return gsaa_floored(sqrt(f / (f + 1.0)));
}
