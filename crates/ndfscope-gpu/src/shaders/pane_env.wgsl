// How a method's pane is lit, part of its radiance pass (after pane.wgsl and env.wgsl):
// by the environment, Texel::env_radiance for the viewer v (the texel-aligned view's, or
// the direction to the eye: the perspective view passes it as `h`). The method's
// `env_specular` and `env_diffuse_albedo` are composed in shaders.rs from its
// declaration (EnvRead) and the functions its WGSL defines.

fn vis_tap(k: u32, xy: vec2i) -> f32 {
    return 1.0;
}

fn env_sh(i: u32) -> vec3f {
    return env_coeffs[i].xyz;
}

/// Of the last `env_part`, the specular sum that is clamped at 0 once whole (the SH
/// product's), which the passes add up apart.
var<private> env_clamped: vec3f;

/// Texel::env_radiance, this pass's part of it: k_d env_diffuse_albedo + k_s env_specular
/// (a specular sum clamped once whole goes to `env_clamped` instead).
fn env_part(p: ptr<function, Params>, albedo: vec3f, v: vec3f) -> vec3f {
    var out = vec3f(0.0);
    let kd = U.kd;
    let ks = U.ks;
    if kd != 0.0 {
        out += kd * env_diffuse_albedo(p, albedo);
    }
    if ks != 0.0 {
        out += ks * env_specular(p, v);
    }
    return out;
}

fn lit_texel(p: ptr<function, Params>, albedo: vec3f, k: u32, xy: vec2i) -> vec3f {
    return env_part(p, albedo, U.view_dir);
}

fn lit_radiance(p: ptr<function, Params>, albedo: vec3f, l: vec3f, v: vec3f) -> vec3f {
    return env_part(p, albedo, v);
}

fn lit_h(l: vec3f, to_eye: vec3f) -> vec3f {
    return to_eye;
}

fn lit_kernel(v: vec3f, c: Hit, d: Derivs, l: vec3f, h: vec3f) -> vec3f {
    return v;
}

/// pane_main, over this pass's texels of the environment. A method whose specular sum is
/// clamped once whole (EnvRead::ShProduct) evaluates once per pixel (its parameters
/// filter linearly), so `env_clamped` is the pixel's.
@compute @workgroup_size(8, 8)
fn pane_env_main(@builtin(global_invocation_id) gid: vec3u) {
    if gid.x >= U.pane_size.x || gid.y >= U.pane_size.y {
        return;
    }
    env_clamped = vec3f(0.0);
    var c: vec3f;
    if U.view_kind == 0u {
        c = texel_aligned(gid.x, gid.y);
    } else {
        c = perspective(gid.x, gid.y);
    }
    env_accumulate(gid.xy, gid.y * U.pane_size.x + gid.x, c, env_clamped);
}
