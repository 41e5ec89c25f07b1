// LEAN with colour (src/methods/lean_color.rs): after lean's channels, E[c], E[c Bx],
// E[c By], E[c Bx^2], E[c By^2], E[c Bx By] (r, g, b each). Per channel the diffuse term
// is E[c] times max(0, n.l) / pi over the 3x3 Gauss-Hermite nodes of the Gaussian of
// the colour-weighted slope moments (SlopeMoments::diffuse, the same steps).

/// A variance from a second moment and the squared mean; 0 where what is left is f32
/// rounding of the second moment.
fn lean_color_central(second: f32, mean_sq: f32) -> f32 {
    let v = second - mean_sq;
    if v <= 1e-6 * abs(second) {
        return 0.0;
    }
    return v;
}

fn lean_color_channel(p: ptr<function, Params>, l: vec3f, c: u32) -> f32 {
    let o = channels() + c;
    let e = par(p, o);
    if !(e > 0.0) {
        return 0.0;
    }
    let b = vec2f(par(p, o + 3u), par(p, o + 6u)) / e;
    let sxx = lean_color_central(par(p, o + 9u) / e, b.x * b.x);
    let syy = lean_color_central(par(p, o + 12u) / e, b.y * b.y);
    var sxy = 0.0;
    if sxx > 0.0 && syy > 0.0 {
        sxy = par(p, o + 15u) / e - b.x * b.y;
    }
    var theta = 0.0;
    if sxy != 0.0 || sxx != syy {
        theta = 0.5 * atan2(2.0 * sxy, sxx - syy);
    }
    let e1 = vec2f(cos(theta), sin(theta));
    let e2 = vec2f(-e1.y, e1.x);
    let tr = 0.5 * (sxx + syy);
    let d = sqrt(0.25 * (sxx - syy) * (sxx - syy) + sxy * sxy);
    let r1 = sqrt(max(tr + d, 0.0));
    let r2 = sqrt(max(tr - d, 0.0));
    let u = array<f32, 3>(-1.7320508, 0.0, 1.7320508);
    let w = array<f32, 3>(1.0 / 6.0, 2.0 / 3.0, 1.0 / 6.0);
    var s = 0.0;
    for (var i = 0u; i < 3u; i++) {
        for (var j = 0u; j < 3u; j++) {
            let q = b + e1 * (u[i] * r1) + e2 * (u[j] * r2);
            s += w[i] * w[j] * max(dot(normalize(vec3f(q, 1.0)), l), 0.0);
        }
    }
    return e * s / PI;
}

fn method_diffuse_albedo(p: ptr<function, Params>, l: vec3f, albedo: vec3f) -> vec3f {
    return vec3f(
        lean_color_channel(p, l, 0u),
        lean_color_channel(p, l, 1u),
        lean_color_channel(p, l, 2u),
    );
}
