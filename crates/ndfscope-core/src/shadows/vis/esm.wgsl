// esm (esm.rs): exp(-c z_r) times the mean of exp(c z).

fn vis_eval(z: f32) -> f32 {
    return min(1.0, exp(-vis_esm_c() * z) * vis_load(0u));
}
