// HDRP (src/methods/hdrp.rs): v = min(1 / (4 kappa), 0.03125),
// alpha'^2 = min(1, alpha^2 + min(2 v, 0.2^2)).
fn rule_alpha_prime(a: f32, r: f32) -> f32 {
    let v = min(0.25 * rule_inv_kappa(r), 0.03125);
    return sqrt(min(1.0, a * a + min(2.0 * v, 0.04)));
}
