// A horizon-map method's entry: args[i] = (elevation, fractional azimuth index).

@compute @workgroup_size(64)
fn vis_main(@builtin(global_invocation_id) id: vec3u) {
    let i = id.x;
    if i >= vu.count {
        return;
    }
    vis_base = i * vu.floats;
    result[i] = vis_eval(args[i].x, args[i].y);
}
