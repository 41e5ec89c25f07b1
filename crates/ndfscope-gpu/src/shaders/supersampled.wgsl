// The ground truth: common.wgsl + this file + the light's file (gt_light.wgsl,
// gt_shadowed.wgsl or gt_env.wgsl: `gt_texel`, a level-0 texel's radiance).
//
// `gt_shade` shades every level-0 texel (render::shade_texel: Blinn-Phong, or GGX of the
// texel's own roughness) into a map-sized image;
// reduce.wgsl then applies R_k to it step by step, which is
// render::ground_truth_texel_aligned; `gt_main` shows that level-k image in the
// texel-aligned view (nearest, wrapping), or supersamples the perspective view as
// render::supersampled_perspective: spp jittered N-rooks samples per pixel (column i,
// row (i g + o) mod spp with g coprime to spp and o a per-pixel hash: a jittered rank-1
// lattice, stratified like the CPU's shuffled pattern but not the same numbers), each
// shading the level-0 texel it lands in with its own view direction, averaged with the
// pixel filter's weight (the points moved to its distribution: a box, or the Gaussian).

@group(0) @binding(0) var<uniform> U: PaneUniforms;
@group(0) @binding(1) var out_radiance: texture_storage_2d<rgba32float, write>;
@group(0) @binding(3) var albedo_tex: texture_2d<f32>;
@group(0) @binding(4) var normals: texture_2d<f32>;
@group(0) @binding(5) var gt_level: texture_2d<f32>;

fn albedo0(xy: vec2i) -> vec3f {
    if U.has_albedo == 0u {
        return vec3f(1.0);
    }
    return textureLoad(albedo_tex, xy, 0).xyz;
}

/// render::shade_normal.
fn shade_normal(n: vec3f, albedo: vec3f, l: vec3f, h: vec3f) -> vec3f {
    let kd = U.kd;
    let ks = U.ks;
    return albedo * (kd * lambert(dot(n, l))) + vec3f(ks * blinn_phong(dot(n, h), U.alpha));
}

/// render::shade_rough_normal under GGX, perceptual roughness r.
fn shade_ggx(n: vec3f, r: f32, albedo: vec3f, l: vec3f, h: vec3f) -> vec3f {
    let a = ggx_alpha_from_roughness(r);
    return albedo * (U.kd * lambert(dot(n, l))) + vec3f(U.ks * ggx_lobe(dot(n, h), a));
}

/// render::shade_texel: the normals texture holds the roughness map in w (negative
/// without a map: the shading's constant). `ggx` is the shading's lobe, passed in so that
/// the callers' loops are compiled once per lobe (no branch inside them).
fn shade_texel(xy: vec2i, l: vec3f, h: vec3f, ggx: bool) -> vec3f {
    let t = textureLoad(normals, xy, 0);
    if ggx {
        var r = U.roughness;
        if t.w >= 0.0 {
            r = t.w;
        }
        return shade_ggx(t.xyz, r, albedo0(xy), l, h);
    }
    return shade_normal(t.xyz, albedo0(xy), l, h);
}

@compute @workgroup_size(8, 8)
fn gt_shade(@builtin(global_invocation_id) gid: vec3u) {
    if gid.x >= U.map_size.x || gid.y >= U.map_size.y {
        return;
    }
    let c = gt_texel(vec2i(gid.xy), U.light_dir, U.half_dir, U.lobe == 1u);
    textureStore(out_radiance, gid.xy, vec4f(c, 1.0));
}

/// The lobe and the pixel filter are passed to the sampling loop as constants, so that
/// it is compiled once per pair with no branch inside it (a software rasteriser runs
/// both sides of a branch it cannot prove uniform: the Gaussian's logarithm and sine
/// cost a box-filtered reference 12% when left in the loop).
fn supersampled(px: u32, py: u32) -> vec3f {
    let gauss = U.pixel_filter == 1u;
    if U.lobe == 1u {
        if gauss {
            return supersampled_with(px, py, true, true);
        }
        return supersampled_with(px, py, true, false);
    }
    if gauss {
        return supersampled_with(px, py, false, true);
    }
    return supersampled_with(px, py, false, false);
}

fn supersampled_with(px: u32, py: u32, ggx: bool, gauss: bool) -> vec3f {
    let n = max(U.spp, 1u);
    let g = U.lattice_stride;
    let pixel = pcg(U.seed ^ pcg(px ^ pcg(py + 0x9e3779b9u)));
    let o = pixel % n;
    let l = U.light_dir;
    let mw = U.map_size;
    var acc = vec3f(0.0);
    for (var i = 0u; i < n; i++) {
        let row = (i * g + o) % n;
        let r = pcg(pixel + i * 2u);
        let r2 = pcg(r);
        let qx = (f32(i) + unit_float(r)) / f32(n);
        let qy = (f32(row) + unit_float(r2)) / f32(n);
        let q = pixel_warp(vec2f(qx, qy), gauss);
        let hit = ray_hit(U, f32(px) + q.x, f32(py) + q.y);
        if !hit.ok {
            continue;
        }
        let xy = wrap(vec2i(floor(hit.texel)), mw);
        let h = half_vector(l, hit.to_eye);
        acc += gt_texel(xy, l, h, ggx);
    }
    return acc / f32(n);
}

@compute @workgroup_size(8, 8)
fn gt_main(@builtin(global_invocation_id) gid: vec3u) {
    if gid.x >= U.pane_size.x || gid.y >= U.pane_size.y {
        return;
    }
    var c: vec3f;
    if U.view_kind == 0u {
        let xy = texel_aligned_texel(U, gid.x, gid.y, U.level);
        c = textureLoad(gt_level, xy, 0).xyz;
    } else {
        c = supersampled(gid.x, gid.y);
    }
    textureStore(out_radiance, gid.xy, vec4f(c, 1.0));
}
