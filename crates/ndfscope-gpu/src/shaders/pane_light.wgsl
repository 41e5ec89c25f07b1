// How a method's pane is lit, part of its radiance pass (after pane.wgsl): by the
// shading's light, unshadowed (render::texel_radiance).

/// The texel-aligned view's texel k, xy of parameters p and albedo `albedo`.
fn lit_texel(p: ptr<function, Params>, albedo: vec3f, k: u32, xy: vec2i) -> vec3f {
    return radiance(p, albedo, U.light_dir, U.half_dir);
}

/// The perspective view's parameters towards light l and half vector h.
fn lit_radiance(p: ptr<function, Params>, albedo: vec3f, l: vec3f, h: vec3f) -> vec3f {
    return radiance(p, albedo, l, h);
}

/// What the perspective view passes as `h` for the direction to the eye.
fn lit_h(l: vec3f, to_eye: vec3f) -> vec3f {
    return half_vector(l, to_eye);
}

/// A perspective pixel's radiance v, of the kernel at hit c with derivatives d.
fn lit_kernel(v: vec3f, c: Hit, d: Derivs, l: vec3f, h: vec3f) -> vec3f {
    return v;
}

/// A tap's visibility (not read without shadows).
fn vis_tap(k: u32, xy: vec2i) -> f32 {
    return 1.0;
}

/// The environment's SH coefficient i (a method's environment functions read it; not
/// called without an environment).
fn env_sh(i: u32) -> vec3f {
    return vec3f(0.0);
}
