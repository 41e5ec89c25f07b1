// horizon-vsm (horizon_vsm.rs): the one-tailed Chebyshev bound on sin of the horizon.

const VIS_VARIANCE_FLOOR: f32 = 1e-6;

fn vis_vsm_at(i: u32, u: f32) -> f32 {
    let mu = vis_load(2u * i);
    if u >= mu {
        return 1.0;
    }
    let v = max(vis_load(2u * i + 1u) - mu * mu, VIS_VARIANCE_FLOOR);
    return v / (v + (mu - u) * (mu - u));
}

fn vis_eval(e: f32, a: f32) -> f32 {
    let u = sin(e);
    let r = vis_around(a);
    return vis_vsm_at(r.i0, u) * (1.0 - r.w) + vis_vsm_at(r.i1, u) * r.w;
}
