// How the ground truth is lit (after supersampled.wgsl and env.wgsl): by the environment
// (render::shade_texel on a surface lit by one): the sum over its clipped texels of
// E_j dOmega_j times the texel's shading towards omega_j, for the viewer
// v = 2 (h . l) h - l that l and h stand for (render::shade_lit): over this pass's texels
// (env.wgsl's EnvPass), `gt_env_shade` and `gt_env_main` adding up the passes.

fn gt_texel(xy: vec2i, l: vec3f, h: vec3f, ggx: bool) -> vec3f {
    let e = 2.0 * dot(h, l) * h - l;
    let eye = e * (1.0 / length(e));
    let t = textureLoad(normals, xy, 0);
    let albedo = albedo0(xy);
    var r = U.roughness;
    if t.w >= 0.0 {
        r = t.w;
    }
    var acc = vec3f(0.0);
    for (var j = EP.first; j < EP.end; j++) {
        let et = env_texels[j];
        let d = et.dir.xyz;
        let hj = half_vector(d, eye);
        if ggx {
            acc += et.power.xyz * shade_ggx(t.xyz, r, albedo, d, hj);
        } else {
            acc += et.power.xyz * shade_normal(t.xyz, albedo, d, hj);
        }
    }
    return acc;
}

/// gt_shade, over this pass's texels.
@compute @workgroup_size(8, 8)
fn gt_env_shade(@builtin(global_invocation_id) gid: vec3u) {
    if gid.x >= U.map_size.x || gid.y >= U.map_size.y {
        return;
    }
    let c = gt_texel(vec2i(gid.xy), U.light_dir, U.half_dir, U.lobe == 1u);
    env_accumulate(gid.xy, gid.y * U.map_size.x + gid.x, c, vec3f(0.0));
}

/// The perspective view's supersampling (gt_main), over this pass's texels.
@compute @workgroup_size(8, 8)
fn gt_env_main(@builtin(global_invocation_id) gid: vec3u) {
    if gid.x >= U.pane_size.x || gid.y >= U.pane_size.y {
        return;
    }
    let c = supersampled(gid.x, gid.y);
    env_accumulate(gid.xy, gid.y * U.pane_size.x + gid.x, c, vec3f(0.0));
}
