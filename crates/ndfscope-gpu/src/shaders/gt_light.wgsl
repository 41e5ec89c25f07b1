// How the ground truth is lit (after supersampled.wgsl): by the shading's light,
// unshadowed (render::shade_texel).

fn gt_texel(xy: vec2i, l: vec3f, h: vec3f, ggx: bool) -> vec3f {
    return shade_texel(xy, l, h, ggx);
}
