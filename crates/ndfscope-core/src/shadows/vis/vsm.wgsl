// vsm (vsm.rs): the one-tailed Chebyshev bound on the occluder depth, with the
// optional light-bleeding reduction.

const VIS_VSM_VARIANCE_FLOOR: f32 = 1e-6;

fn vis_eval(z: f32) -> f32 {
    let mu = vis_load(0u);
    var v = 1.0;
    if z > mu {
        let var_ = max(vis_load(1u) - mu * mu, VIS_VSM_VARIANCE_FLOOR);
        v = var_ / (var_ + (z - mu) * (z - mu));
    }
    let a = vis_vsm_bleeding();
    if a > 0.0 {
        v = clamp((v - a) / (1.0 - a), 0.0, 1.0);
    }
    return v;
}
