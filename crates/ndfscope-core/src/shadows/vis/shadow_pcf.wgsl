// shadow-pcf (shadow_pcf.rs): one tap's test; the caller averages the footprint's.

fn vis_eval(z: f32) -> f32 {
    return select(0.0, 1.0, z <= vis_load(0u));
}
