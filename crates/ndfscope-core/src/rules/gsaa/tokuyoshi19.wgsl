// gsaa-tokuyoshi19 (tokuyoshi19.rs): alpha'^2 = sat(alpha^2 + min(2 * 0.25 S, 0.18)).
fn gsaa_tokuyoshi19(g: GsaaIn) -> f32 {
    return gsaa_on_alpha2(g, 2.0 * 0.25, 0.18);
}
