// gsaa-tokuyoshi21 (tokuyoshi21.rs): alpha'^2 = sat(alpha^2 + min(S / (2 pi), 0.18)).
fn gsaa_tokuyoshi21(g: GsaaIn) -> f32 {
    return gsaa_on_alpha2(g, 0.15915494, 0.18);
}
