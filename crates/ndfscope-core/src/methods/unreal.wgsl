// Unreal (src/methods/unreal.rs): V = (1 - r) / r - 0.00004,
// alpha'^2 = (alpha^2 + 2 V (1 - alpha^2)) / (1 + 2 V (1 - alpha^2)).
fn rule_alpha_prime(a: f32, r_in: f32) -> f32 {
    let r = clamp(r_in, 0.0, 1.0);
    if r <= 0.0 {
        return 1.0;
    }
    let v = (1.0 - r) / r - 0.00004;
    if v <= 0.0 {
        return a;
    }
    let a2 = a * a;
    let c = 2.0 * v * (1.0 - a2);
    return sqrt(clamp((a2 + c) / (1.0 + c), 0.0, 1.0));
}
