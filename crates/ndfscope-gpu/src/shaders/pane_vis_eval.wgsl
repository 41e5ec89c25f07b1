// A tap's V^ evaluated by a horizon-map visibility method's own WGSL (after
// pane_shadowed.wgsl, before the core's VIS_COMMON_WGSL and the method's file, which
// call what this file defines: vis_load and the settings). The stored values of every
// level are in `vis_stored` (src/vis_store.rs: vis::stored_levels, level k from float
// offsets[k], `floats` a texel, rows of the level's width), the settings and the
// offsets in `vis_table`; the light's elevation and fractional azimuth index
// (vis::light_index) in the pane's uniforms. So V^ of texel xy of level k is
// vis::evaluate's, for the pane's own light, at the taps of Shadowing::at_taps.

@group(0) @binding(5) var<storage, read> vis_stored: array<f32>;
/// [floats, K, E, levels, esm_c bits, vsm_bleeding bits, 0, 0, offsets[0..levels]].
@group(0) @binding(6) var<storage, read> vis_table: array<u32>;

/// The first float of the texel being evaluated.
var<private> vis_base: u32;

fn vis_load(i: u32) -> f32 {
    return vis_stored[vis_base + i];
}

fn vis_azimuths() -> u32 {
    return vis_table[1];
}

fn vis_thresholds() -> u32 {
    return vis_table[2];
}

fn vis_esm_c() -> f32 {
    return bitcast<f32>(vis_table[4]);
}

fn vis_vsm_bleeding() -> f32 {
    return bitcast<f32>(vis_table[5]);
}

/// V^ of texel xy of level k (the top level beyond it) under the pane's light.
fn vis_tap(k: u32, xy: vec2i) -> f32 {
    let kk = min(k, vis_table[3] - 1u);
    let size = level_size(U, kk);
    vis_base = vis_table[8u + kk] + (u32(xy.y) * size.x + u32(xy.x)) * vis_table[0];
    return vis_eval(U.vis_elevation, U.vis_azimuth);
}
