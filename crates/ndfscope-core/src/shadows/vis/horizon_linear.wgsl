// horizon-linear (horizon_linear.rs): the hard test against the mean horizon angle,
// interpolated in azimuth.

fn vis_eval(e: f32, a: f32) -> f32 {
    let r = vis_around(a);
    let theta = vis_load(r.i0) * (1.0 - r.w) + vis_load(r.i1) * r.w;
    return select(0.0, 1.0, e > theta);
}
