// gsaa-godot (godot.rs): alpha' = min(1, alpha + min(2 * 0.25 S_n, 0.18)), S_n the
// one-pixel differences of the mapped shading normal (which a pane must supply in g.s_n).
fn gsaa_godot(g: GsaaIn) -> f32 {
    let a = gsaa_unit_alpha(g.alpha);
    let variance = 0.25 * gsaa_spread(g.s_n);
    return gsaa_floored(min(a + min(2.0 * variance, 0.18), 1.0));
}
