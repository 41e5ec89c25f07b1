// horizon-table (horizon_table.rs): the tabulated lit fraction, linear in u = sin e
// between thresholds (clamped at both ends), then in azimuth.

fn vis_table_at(i: u32, u: f32) -> f32 {
    let n = vis_thresholds();
    let base = i * n;
    let x = u * f32(n) - 0.5;
    if x <= 0.0 {
        return vis_load(base);
    }
    let j = u32(floor(x));
    if j + 1u >= n {
        return vis_load(base + n - 1u);
    }
    let f = x - f32(j);
    return vis_load(base + j) * (1.0 - f) + vis_load(base + j + 1u) * f;
}

fn vis_eval(e: f32, a: f32) -> f32 {
    let u = sin(e);
    let r = vis_around(a);
    return vis_table_at(r.i0, u) * (1.0 - r.w) + vis_table_at(r.i1, u) * r.w;
}
