// Shared code of the geometric specular AA rules' WGSL (GsaaRule::wgsl, rules/gsaa/mod.rs):
// the input a rule reads and the helpers the Rust rules share (unit_alpha, spread, sat,
// floored, on_alpha2), in f32 where the Rust computes in f64 (the rules are a few
// operations: they agree to f32 rounding). No bindings. A rule's file, named as its Rust
// file, defines `fn gsaa_ID(g: GsaaIn) -> f32`, ID its id after "gsaa-" with '-' as '_':
// GsaaRule::apply.

/// GsaaInput: the alpha the texture's rule left, |dN/dx|^2, |dN/dy|^2, Godot's S_n, and
/// the texture rule under it where it is HDRP's (TextureRule: alpha_mip and r).
struct GsaaIn {
    alpha: f32,
    dndx2: f32,
    dndy2: f32,
    s_n: f32,
    hdrp: bool,
    alpha_mip: f32,
    r: f32,
}

/// ggx::ALPHA_MIN, the floor of every rule.
const GSAA_ALPHA_MIN: f32 = 0.002;

/// unit_alpha: clamped to [0, 1], NaN read as 0.
fn gsaa_unit_alpha(a: f32) -> f32 {
    if a != a {
        return 0.0;
    }
    return clamp(a, 0.0, 1.0);
}

/// spread: a derivative term, NaN and negative read as 0.
fn gsaa_spread(x: f32) -> f32 {
    if x != x || x < 0.0 {
        return 0.0;
    }
    return x;
}

fn gsaa_sat(t: f32) -> f32 {
    return clamp(t, 0.0, 1.0);
}

fn gsaa_floored(a: f32) -> f32 {
    return max(a, GSAA_ALPHA_MIN);
}

/// on_alpha2: alpha' = sqrt(sat(alpha^2 + min(c S, cap))), floored.
fn gsaa_on_alpha2(g: GsaaIn, c: f32, cap: f32) -> f32 {
    let a = gsaa_unit_alpha(g.alpha);
    let s = gsaa_spread(g.dndx2) + gsaa_spread(g.dndy2);
    return gsaa_floored(sqrt(gsaa_sat(a * a + min(c * s, cap))));
}
