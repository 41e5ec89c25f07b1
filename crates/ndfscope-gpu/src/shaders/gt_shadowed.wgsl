// How the ground truth is lit (after supersampled.wgsl): by the shading's light, each
// level-0 texel times its true visibility V_x (render::shade_texel on a shadowed
// surface).

/// V_x of every level-0 texel.
@group(0) @binding(6) var vis_truth: texture_2d<f32>;

fn gt_texel(xy: vec2i, l: vec3f, h: vec3f, ggx: bool) -> vec3f {
    return shade_texel(xy, l, h, ggx) * textureLoad(vis_truth, xy, 0).x;
}
