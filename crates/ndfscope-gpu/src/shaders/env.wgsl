// An environment on the GPU (lighting::Lighting), for the method panes' and the ground
// truth's environment passes: the clipped texels (direction and power E dOmega), the SH
// coefficients of E', and the prefilter ladder (every level's equirectangular image one
// after the other, then E' itself), each read as the CPU reads it. Every function
// follows its Rust counterpart (named in its comment) operation for operation.

/// Mirrors `EnvUniforms` in uniforms.rs (a test compares the two).
struct EnvUniforms {
    // The clipped texels with non-zero power.
    texels: u32,
    // The ladder's levels (kappa 0, 1, 2, ..., the top), E' itself after them.
    levels: u32,
    // The top level's kappa (Ladder::top_kappa).
    top_kappa: f32,
    pad0: u32,
}

/// lighting::EnvTexel: the direction of the texel's centre and its power E dOmega.
struct EnvTexel {
    dir: vec4f,
    power: vec4f,
}

/// Mirrors `EnvPass` in uniforms.rs: one pass of a pane lit by the environment. The
/// sums over the environment's texels are cut into chunks, one pass each, added up in
/// `env_acc` (the pane's or the map's texels, two vec4 each) and written by the last
/// pass: lavapipe ends every loop of a shader invocation after 65535 iterations in all
/// (LP_MAX_TGSI_LOOP_ITERATIONS), silently, and a whole quadrature in one invocation
/// passes that (the renderer sizes the chunks to stay well below it).
struct EnvPass {
    // The texels of this pass: first .. end.
    first: u32,
    end: u32,
    // The pass's index (the terms without a sum over the texels are added by pass 0).
    chunk: u32,
    // The last pass writes the radiance.
    last: u32,
}

@group(0) @binding(10) var<uniform> EU: EnvUniforms;
@group(0) @binding(11) var<storage, read> env_texels: array<EnvTexel>;
/// e_i of Lighting::sh, bands 0..=12.
@group(0) @binding(12) var<storage, read> env_coeffs: array<vec4f>;
/// Every level's texels, row-major, each level from its offset.
@group(0) @binding(13) var<storage, read> env_ladder: array<vec4f>;
/// Per level (then E' itself): offset, width, height.
@group(0) @binding(14) var<storage, read> env_levels: array<vec4u>;
@group(0) @binding(15) var<uniform> EP: EnvPass;
@group(0) @binding(16) var<storage, read_write> env_acc: array<vec4f>;

/// Add this pass's part (d, and the part s that is clamped at 0 before it is added, times
/// k_s) to texel i's sums; the last pass writes d + k_s max(s, 0) to `xy` of the
/// radiance.
fn env_accumulate(xy: vec2u, i: u32, d_in: vec3f, s_in: vec3f) {
    var d = d_in;
    var s = s_in;
    if EP.chunk > 0u {
        d = env_acc[2u * i].xyz + d;
        s = env_acc[2u * i + 1u].xyz + s;
    }
    if EP.last != 0u {
        textureStore(out_radiance, xy, vec4f(d + U.ks * max(s, vec3f(0.0)), 1.0));
    } else {
        env_acc[2u * i] = vec4f(d, 0.0);
        env_acc[2u * i + 1u] = vec4f(s, 0.0);
    }
}

/// Vec3::lerp: a (1 - t) + b t.
fn env_lerp(a: vec3f, b: vec3f, t: f32) -> vec3f {
    return a * (1.0 - t) + b * t;
}

/// image::direction_uv (acos(z) as atan2 of sqrt((1 - z)(1 + z)) and z, which f32
/// keeps accurate near the poles).
fn env_direction_uv(d: vec3f) -> vec2f {
    let phi = atan2(d.y, d.x);
    var u = (PI - phi) / (2.0 * PI);
    u = u - floor(u);
    let z = clamp(d.z, -1.0, 1.0);
    let v = atan2(sqrt(max((1.0 - z) * (1.0 + z), 0.0)), z) / PI;
    return vec2f(u, v);
}

fn env_texel_at(info: vec4u, i: u32, j: u32) -> vec3f {
    return env_ladder[info.x + j * info.y + i].xyz;
}

/// Environment::lookup of level i (i = EU.levels: E' itself): bilinear, wrapping in u,
/// clamped in v.
fn env_level_lookup(i: u32, d: vec3f) -> vec3f {
    let info = env_levels[i];
    let w = info.y;
    let h = info.z;
    let uv = env_direction_uv(d);
    let x = uv.x * f32(w) - 0.5;
    let y = clamp(uv.y * f32(h) - 0.5, 0.0, f32(h - 1u));
    let x0 = floor(x);
    let y0 = floor(y);
    let fx = x - x0;
    let fy = y - y0;
    let wi = i32(w);
    let i0 = u32(((i32(x0) % wi) + wi) % wi);
    let i1 = (i0 + 1u) % w;
    let j0 = u32(y0);
    let j1 = min(j0 + 1u, h - 1u);
    let a = env_lerp(env_texel_at(info, i0, j0), env_texel_at(info, i1, j0), fx);
    let b = env_lerp(env_texel_at(info, i0, j1), env_texel_at(info, i1, j1), fx);
    return env_lerp(a, b, fy);
}

/// Ladder::lookup: E'_kappa at d.
fn env_prefiltered(d: vec3f, kappa: f32) -> vec3f {
    let n = EU.levels;
    let mean = env_ladder[env_levels[0].x].xyz;
    if !(kappa > 0.0) || n == 1u {
        return mean;
    }
    let top = EU.top_kappa;
    if kappa >= top {
        let t = top / kappa;
        let a = env_level_lookup(n - 1u, d);
        if t >= 1.0 {
            return a;
        }
        return a * t + env_level_lookup(n, d) * (1.0 - t);
    }
    if kappa < 1.0 {
        return env_lerp(mean, env_level_lookup(1u, d), kappa);
    }
    let lk = log2(kappa);
    let i = min(u32(floor(lk)), max(n, 3u) - 3u);
    let f = lk - f32(i);
    return env_lerp(env_level_lookup(i + 1u, d), env_level_lookup(i + 2u, d), f);
}

/// glam's normalize_or(fallback).
fn env_normalize_or(v: vec3f, fallback: vec3f) -> vec3f {
    let len = length(v);
    if len > 0.0 && len < BIG {
        return v * (1.0 / len);
    }
    return fallback;
}

/// Lighting::warped_lobe: a lobe about `axis` of vMF concentration kappa and mean
/// cosine c moved to the reflection direction, kappa / (4 mu . v), times its mass
/// 4 c (mu . v).
fn env_warped_lobe(v: vec3f, axis: vec3f, kappa: f32, mean_cos: f32) -> vec3f {
    let mv = dot(axis, v);
    if mv <= 0.0 {
        return vec3f(0.0);
    }
    let r = env_normalize_or(2.0 * mv * axis - v, axis);
    return env_prefiltered(r, kappa / (4.0 * mv)) * (4.0 * mean_cos * mv);
}

/// lighting::ggx_mean_cos: (1 - alpha^2 artanh(b) / b) / b^2, b^2 = 1 - alpha^2; the CPU
/// has f64, so where f32 would cancel (b^2 < 1/4) its series,
/// sum_(n >= 1) 2 b^(2(n - 1)) / ((2n - 1)(2n + 1)), to below 1e-8.
fn env_ggx_mean_cos(alpha: f32) -> f32 {
    let a = clamp(alpha, 1e-6, 1.0);
    let a2 = a * a;
    let b2 = 1.0 - a2;
    if b2 < 0.25 {
        var s = 0.0;
        var t = 1.0;
        for (var n = 1u; n <= 14u; n++) {
            let nf = f32(n);
            s += 2.0 * t / ((2.0 * nf - 1.0) * (2.0 * nf + 1.0));
            t *= b2;
        }
        return s;
    }
    let b = sqrt(b2);
    return (1.0 - a2 * atanh(b) / b) / b2;
}
