// Godot (src/methods/godot.rs): alpha' = min(1, alpha + min(0.75 / kappa, 0.16)).
fn rule_alpha_prime(a: f32, r: f32) -> f32 {
    return min(1.0, a + min(0.75 * rule_inv_kappa(r), 0.16));
}
