// horizon-msm (horizon_msm.rs): Hamburger's four-moment bound on z = 1 - sin(horizon).

fn vis_msm_at(i: u32, u: f32) -> f32 {
    let m = vec4f(vis_load(4u * i), vis_load(4u * i + 1u), vis_load(4u * i + 2u), vis_load(4u * i + 3u));
    return 1.0 - vis_hamburger_4msm(vis_moments_of_one_minus(m), 1.0 - u);
}

fn vis_eval(e: f32, a: f32) -> f32 {
    let u = sin(e);
    let r = vis_around(a);
    return vis_msm_at(r.i0, u) * (1.0 - r.w) + vis_msm_at(r.i1, u) * r.w;
}
