// The radiance pass of a method's pane: common.wgsl + the method's file + this file +
// the light's file (pane_light.wgsl, pane_shadowed.wgsl or pane_env.wgsl: how the pane is
// lit, through the `lit_*` functions and `vis_tap` this file calls) + the view's file
// (pane_plane.wgsl, or the shapes' WGSL and pane_shape.wgsl: `view_pixel`, where a
// perspective pixel's centre is) + kernels.wgsl.
// The method's file defines `const MAX_LAYERS: u32`, `fn method_specular(p, h)` and
// `fn method_diffuse(p, l)`, with `p: ptr<function, Params>` the texel's parameters
// (channel c at p[c / 4][c % 4]); it reads `alpha()`, `ggx()` and `channels()` from
// here.

@group(0) @binding(0) var<uniform> U: PaneUniforms;
@group(0) @binding(1) var out_radiance: texture_storage_2d<rgba32float, write>;
@group(0) @binding(2) var params: texture_2d_array<f32>;
@group(0) @binding(3) var albedo_tex: texture_2d<f32>;
/// Trilinear, anisotropic up to the camera's `aniso`, repeating (the hardware lookup).
@group(0) @binding(4) var filtered: sampler;

/// A texel's parameters, four channels per element.
alias Params = array<vec4f, MAX_LAYERS>;

/// The Blinn-Phong exponent of the shading.
fn alpha() -> f32 {
    return U.alpha;
}

/// The base lobe is GGX: the method's parameters carry the roughness (its GGX layout)
/// and `alpha()` is unused.
fn ggx() -> bool {
    return U.lobe == 1u;
}

/// The number of channels of the method's parameters, but for those that carry colour
/// (what the base method's layout is read from; the colour follows).
fn channels() -> u32 {
    return U.channels - U.color_channels;
}

/// Channel c of the parameters.
fn par(p: ptr<function, Params>, c: u32) -> f32 {
    return (*p)[c / 4u][c % 4u];
}

fn layers() -> u32 {
    return min(U.layers, MAX_LAYERS);
}

fn load_params(k: u32, xy: vec2i, p: ptr<function, Params>) {
    for (var i = 0u; i < layers(); i++) {
        (*p)[i] = textureLoad(params, xy, i, i32(k));
    }
}

fn add_params(k: u32, xy: vec2i, w: f32, p: ptr<function, Params>) {
    for (var i = 0u; i < layers(); i++) {
        (*p)[i] += w * textureLoad(params, xy, i, i32(k));
    }
}

/// Prepared::albedo_at.
fn albedo_at(k: u32, xy: vec2i) -> vec3f {
    if U.has_albedo == 0u {
        return vec3f(1.0);
    }
    return textureLoad(albedo_tex, xy, i32(k)).xyz;
}

/// render::radiance: kd * albedo * D_A(l) + ks * f_A(h) (f_A the view's file's
/// `view_specular`: the method's own, or on a shape widened by a geometric AA rule).
fn radiance(p: ptr<function, Params>, albedo: vec3f, l: vec3f, h: vec3f) -> vec3f {
    var v = vec3f(0.0);
    let kd = U.kd;
    let ks = U.ks;
    if kd != 0.0 {
        v += kd * method_diffuse_albedo(p, l, albedo);
    }
    if ks != 0.0 {
        v += vec3f(ks * view_specular(p, h));
    }
    return v;
}

/// render::method_texel_aligned for one pixel.
fn texel_aligned(px: u32, py: u32) -> vec3f {
    let k = U.level;
    let xy = texel_aligned_texel(U, px, py, k);
    var p: Params;
    load_params(k, xy, &p);
    return lit_texel(&p, albedo_at(k, xy), k, xy);
}

// What `visit` does with one tap of a kernel (kernels.wgsl walks them).
const ADD_ALBEDO: u32 = 0u;
const ADD_PARAMS: u32 = 1u;
const ADD_RADIANCE: u32 = 2u;
const ADD_VISIBILITY: u32 = 3u;

/// One tap (level k, texel xy, weight w): add its albedo, its parameters, its
/// visibility (into v.x), or its evaluated radiance at the albedo already filtered.
fn visit(
    mode: u32,
    k: u32,
    xy: vec2i,
    w: f32,
    l: vec3f,
    h: vec3f,
    p: ptr<function, Params>,
    v: ptr<function, vec3f>,
    albedo: ptr<function, vec3f>,
) {
    if mode == ADD_ALBEDO {
        *albedo += albedo_at(k, xy) * w;
    } else if mode == ADD_PARAMS {
        add_params(k, xy, w, p);
    } else if mode == ADD_VISIBILITY {
        (*v).x += w * vis_tap(k, xy);
    } else {
        var q: Params;
        load_params(k, xy, &q);
        *v += lit_radiance(&q, *albedo, l, h) * w;
    }
}

/// The sampler's own filtering (scene::Lookup::Hardware): one filtered fetch per
/// texture with the footprint's derivatives in texture coordinates; an unbounded
/// footprint reads the top level.
fn hardware_fetch(c: Hit, d: Derivs, p: ptr<function, Params>, albedo: ptr<function, vec3f>) {
    let inv = 1.0 / vec2f(U.map_size);
    let uv = c.texel * inv;
    let ddx = d.dx * inv;
    let ddy = d.dy * inv;
    let top = f32(U.levels - 1u);
    for (var i = 0u; i < layers(); i++) {
        if d.ok {
            (*p)[i] = textureSampleGrad(params, filtered, uv, i, ddx, ddy);
        } else {
            (*p)[i] = textureSampleLevel(params, filtered, uv, i, top);
        }
    }
    if U.has_albedo != 0u {
        if d.ok {
            *albedo = textureSampleGrad(albedo_tex, filtered, uv, ddx, ddy).xyz;
        } else {
            *albedo = textureSampleLevel(albedo_tex, filtered, uv, top).xyz;
        }
    }
}

/// render::method_perspective for one pixel: the taps of the kernel
/// (render::pixel_kernel: probes or EWA, kernels.wgsl), or the sampler's own filtering,
/// at the pixel's centre as the view's file finds it (`view_pixel`: pane_plane.wgsl, or
/// pane_shape.wgsl for render::curved::method_on_shape), the light and the viewer in
/// the frame the method evaluates in.
fn perspective(px: u32, py: u32) -> vec3f {
    let vp = view_pixel(f32(px) + 0.5, f32(py) + 0.5);
    let c = vp.c;
    if !c.ok {
        return vec3f(0.0);
    }
    let d = vp.d;
    let l = vp.l;
    let h = lit_h(l, c.to_eye);
    var acc: Params;
    var v = vec3f(0.0);
    var albedo = vec3f(1.0);
    // (One call site of `radiance` per path: a method's evaluation is inlined into each.)
    if U.linear_params != 0u && U.lookup == 2u {
        hardware_fetch(c, d, &acc, &albedo);
    } else if U.has_albedo != 0u {
        albedo = vec3f(0.0);
        kernel_walk(ADD_ALBEDO, c, d, l, h, &acc, &v, &albedo);
    }
    if U.linear_params != 0u {
        // Parameters that filter linearly: interpolate, then evaluate once.
        if U.lookup != 2u {
            kernel_walk(ADD_PARAMS, c, d, l, h, &acc, &v, &albedo);
        }
        return lit_kernel(lit_radiance(&acc, albedo, l, h), c, d, l, h);
    }
    // Otherwise blend the evaluated taps (shading is linear in the NDF).
    kernel_walk(ADD_RADIANCE, c, d, l, h, &acc, &v, &albedo);
    return lit_kernel(v, c, d, l, h);
}

@compute @workgroup_size(8, 8)
fn pane_main(@builtin(global_invocation_id) gid: vec3u) {
    if gid.x >= U.pane_size.x || gid.y >= U.pane_size.y {
        return;
    }
    var c: vec3f;
    if U.view_kind == 0u {
        c = texel_aligned(gid.x, gid.y);
    } else {
        c = perspective(gid.x, gid.y);
    }
    textureStore(out_radiance, gid.xy, vec4f(c, 1.0));
}
