// The entry of a visibility pass: texel i's stored values start at i * floats, and
// vis_call (composed in src/vis.rs for the method's kind) calls the method's vis_eval
// with args[i]: (elevation, fractional azimuth index) for a horizon-map method, (the
// receiver's tested depth, 0) for a shadow-map method.

@compute @workgroup_size(64)
fn vis_main(@builtin(global_invocation_id) id: vec3u) {
    let i = id.x;
    if i >= vu.count {
        return;
    }
    vis_base = i * vu.floats;
    result[i] = vis_call(args[i]);
}
