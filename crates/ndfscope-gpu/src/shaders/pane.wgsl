// The radiance pass of a method's pane: common.wgsl + the method's file + this file.
// The method's file defines `const MAX_LAYERS: u32`, `fn method_specular(p, h)` and
// `fn method_diffuse(p, l)`, with `p: ptr<function, Params>` the texel's parameters
// (channel c at p[c / 4][c % 4]); it reads `alpha()`, `ggx()` and `channels()` from
// here.

@group(0) @binding(0) var<uniform> U: PaneUniforms;
@group(0) @binding(1) var out_radiance: texture_storage_2d<rgba32float, write>;
@group(0) @binding(2) var params: texture_2d_array<f32>;
@group(0) @binding(3) var albedo_tex: texture_2d<f32>;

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

/// render::radiance: kd * albedo * D_A(l) + ks * f_A(h).
fn radiance(p: ptr<function, Params>, albedo: vec3f, l: vec3f, h: vec3f) -> vec3f {
    var v = vec3f(0.0);
    let kd = U.kd;
    let ks = U.ks;
    if kd != 0.0 {
        v += kd * method_diffuse_albedo(p, l, albedo);
    }
    if ks != 0.0 {
        v += vec3f(ks * method_specular(p, h));
    }
    return v;
}

/// render::method_texel_aligned for one pixel.
fn texel_aligned(px: u32, py: u32) -> vec3f {
    let k = U.level;
    let xy = texel_aligned_texel(U, px, py, k);
    var p: Params;
    load_params(k, xy, &p);
    return radiance(&p, albedo_at(k, xy), U.light_dir, U.half_dir);
}

/// render::method_perspective for one pixel: the taps of every probe of the kernel
/// (render::pixel_kernel), each trilinear with weight 1/N.
fn perspective(px: u32, py: u32) -> vec3f {
    let fx = f32(px) + 0.5;
    let fy = f32(py) + 0.5;
    let c = ray_hit(U, fx, fy);
    if !c.ok {
        return vec3f(0.0);
    }
    let pr = probes_at(U, c, fx, fy);
    let share = 1.0 / f32(pr.count);
    let l = U.light_dir;
    let h = half_vector(l, c.to_eye);
    var albedo = vec3f(0.0);
    for (var j = 0u; j < pr.count; j++) {
        let taps = trilinear_taps(U, c.texel + pr.first + pr.step * f32(j), pr.lod);
        for (var i = 0u; i < taps.n; i++) {
            albedo += albedo_at(taps.level[i], taps.xy[i]) * (taps.w[i] * share);
        }
    }
    if U.linear_params != 0u {
        // Parameters that filter linearly: interpolate, then evaluate once.
        var acc: Params;
        for (var j = 0u; j < pr.count; j++) {
            let taps = trilinear_taps(U, c.texel + pr.first + pr.step * f32(j), pr.lod);
            for (var i = 0u; i < taps.n; i++) {
                add_params(taps.level[i], taps.xy[i], taps.w[i] * share, &acc);
            }
        }
        return radiance(&acc, albedo, l, h);
    }
    // Otherwise blend the evaluated taps (shading is linear in the NDF).
    var v = vec3f(0.0);
    for (var j = 0u; j < pr.count; j++) {
        let taps = trilinear_taps(U, c.texel + pr.first + pr.step * f32(j), pr.lod);
        for (var i = 0u; i < taps.n; i++) {
            var p: Params;
            load_params(taps.level[i], taps.xy[i], &p);
            v += radiance(&p, albedo, l, h) * (taps.w[i] * share);
        }
    }
    return v;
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
