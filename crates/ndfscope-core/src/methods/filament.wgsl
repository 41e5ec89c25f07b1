// Filament (src/methods/filament.rs): alpha' = min(1, alpha + 2 / kappa).
fn rule_alpha_prime(a: f32, r: f32) -> f32 {
    return min(1.0, a + 2.0 * rule_inv_kappa(r));
}
