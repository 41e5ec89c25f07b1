// A tap's V^ read from a V^ pyramid made on the CPU for the light (after
// pane_shadowed.wgsl; render::shadowed::visibility_pyramid): the shadow-map methods,
// and a horizon-map method whose stored values are not uploaded (src/vis_store.rs).

/// V^_k, mip k of the texture level k of the visibility method's pyramid.
@group(0) @binding(5) var vis_levels: texture_2d<f32>;

fn vis_tap(k: u32, xy: vec2i) -> f32 {
    let kk = min(k, textureNumLevels(vis_levels) - 1u);
    return textureLoad(vis_levels, xy, i32(kk)).x;
}
