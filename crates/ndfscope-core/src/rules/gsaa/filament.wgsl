// gsaa-filament (filament.rs): alpha'^2 = sat(alpha^2 + min(2 * 0.15 S, 0.2^2)).
fn gsaa_filament(g: GsaaIn) -> f32 {
    return gsaa_on_alpha2(g, 2.0 * 0.15, 0.2 * 0.2);
}
