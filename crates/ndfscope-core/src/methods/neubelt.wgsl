// Neubelt & Pettineo (src/methods/neubelt.rs): alpha'^2 = alpha^2 + 1 / kappa.
fn rule_alpha_prime(a: f32, r: f32) -> f32 {
    return sqrt(min(1.0, a * a + rule_inv_kappa(r)));
}
