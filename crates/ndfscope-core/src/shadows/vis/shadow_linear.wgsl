// shadow-linear (shadow_linear.rs): one hard test against the MIPped depth.

fn vis_eval(z: f32) -> f32 {
    return select(0.0, 1.0, z <= vis_load(0u));
}
