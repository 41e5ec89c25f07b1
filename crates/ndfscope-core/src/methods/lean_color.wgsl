
// LEAN with colour (src/methods/lean_color.rs): after lean's channels, E[c], E[c Bx] and
// E[c By] (r, g, b each); D_A = max(0, E[c] l.z + E[c B] . l.xy) / (pi sqrt(1 + |B|^2)).

fn method_diffuse_albedo(p: ptr<function, Params>, l: vec3f, albedo: vec3f) -> vec3f {
    let o = channels();
    let c = vec3f(par(p, o), par(p, o + 1u), par(p, o + 2u));
    let cx = vec3f(par(p, o + 3u), par(p, o + 4u), par(p, o + 5u));
    let cy = vec3f(par(p, o + 6u), par(p, o + 7u), par(p, o + 8u));
    let b = (*p)[0].xy;
    return max(c * l.z + cx * l.x + cy * l.y, vec3f(0.0)) / (PI * sqrt(1.0 + dot(b, b)));
}
