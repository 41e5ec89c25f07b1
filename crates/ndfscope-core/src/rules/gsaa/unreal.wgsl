// gsaa-unreal (unreal.rs): rho' = max(rho, sat(max(|dN/dx|^2, |dN/dy|^2)^0.333)),
// alpha' = rho'^2 (scale 1, bias 0).
fn gsaa_unreal(g: GsaaIn) -> f32 {
    let rho = sqrt(gsaa_unit_alpha(g.alpha));
    let m = max(gsaa_spread(g.dndx2), gsaa_spread(g.dndy2));
    // pow(0, y) is exp2(y log2(0)): 0 written out.
    var curvature = 0.0;
    if m > 0.0 {
        curvature = pow(m, 0.333);
    }
    let rho2 = max(rho, gsaa_sat(1.0 * curvature + 0.0));
    return gsaa_floored(rho2 * rho2);
}
