// How a method's pane is lit, part of its radiance pass (after pane.wgsl): by the
// shading's light, with shadows (render::shadowed): the method's shading times its
// visibility method's V^, of texel k, xy in the texel-aligned view
// (Shadowing::at_level), and in the perspective view the V^ at the pixel's taps with
// the taps' weights (Shadowing::at_taps: the kernel of the methods' lookup; the
// probes under the sampler's own filtering). A tap's V^ is `vis_tap(k, xy)`, which the
// file after this one defines: pane_vis_eval.wgsl (a horizon-map method's own
// `vis_eval` over its stored values, for the pane's light) or pane_vis_texture.wgsl (a
// V^ pyramid made on the CPU for one light: the shadow-map methods, or a store too
// large to upload).

fn lit_texel(p: ptr<function, Params>, albedo: vec3f, k: u32, xy: vec2i) -> vec3f {
    return radiance(p, albedo, U.light_dir, U.half_dir) * vis_tap(k, xy);
}

fn lit_radiance(p: ptr<function, Params>, albedo: vec3f, l: vec3f, h: vec3f) -> vec3f {
    return radiance(p, albedo, l, h);
}

fn lit_h(l: vec3f, to_eye: vec3f) -> vec3f {
    return half_vector(l, to_eye);
}

fn lit_kernel(v: vec3f, c: Hit, d: Derivs, l: vec3f, h: vec3f) -> vec3f {
    var q: Params;
    var vis = vec3f(0.0);
    var albedo = vec3f(0.0);
    kernel_walk(ADD_VISIBILITY, c, d, l, h, &q, &vis, &albedo);
    return v * vis.x;
}

fn env_sh(i: u32) -> vec3f {
    return vec3f(0.0);
}
