// gsaa-hdrp (hdrp.rs): v_g = 0.1 S, alpha'^2 = sat(alpha^2 + min(2 (v_t + v_g), 0.2^2)),
// on HDRP's texture rule alpha = its MIP's and v_t = min(0.25 / kappa(r), 0.03125), else
// v_t = 0. gsaa-hdrp-projected shares the two helpers.

/// engine_rules::inv_kappa_from_length: (1 - r)(1 + r) / (r (3 - r^2)), 0 at r >= 1.
fn gsaa_inv_kappa(r_in: f32) -> f32 {
    let r = clamp(r_in, 0.0, 1.0);
    if r >= 1.0 {
        return 0.0;
    }
    if r <= 0.0 {
        return 3.4e38;
    }
    return (1.0 - r) * (1.0 + r) / (r * (3.0 - r * r));
}

/// alpha_and_texture_variance: (alpha to widen, v_t).
fn gsaa_hdrp_alpha_and_variance(g: GsaaIn) -> vec2f {
    if g.hdrp {
        let v_t = min(gsaa_inv_kappa(g.r) * 0.25, 0.03125);
        return vec2f(gsaa_unit_alpha(g.alpha_mip), v_t);
    }
    return vec2f(gsaa_unit_alpha(g.alpha), 0.0);
}

/// geometric_variance: v_g = 0.1 S.
fn gsaa_hdrp_geometric(g: GsaaIn) -> f32 {
    return 0.1 * (gsaa_spread(g.dndx2) + gsaa_spread(g.dndy2));
}

fn gsaa_hdrp(g: GsaaIn) -> f32 {
    let av = gsaa_hdrp_alpha_and_variance(g);
    let v_g = gsaa_hdrp_geometric(g);
    return gsaa_floored(sqrt(gsaa_sat(av.x * av.x + min(2.0 * (av.y + v_g), 0.2 * 0.2))));
}
