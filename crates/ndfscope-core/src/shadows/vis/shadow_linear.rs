//! shadow-linear: the occluder depth z = 1 - S of the shadow map, MIPped like a colour,
//! read bilinearly at the footprint's mean light-space coordinate and tested once
//! against its mean receiver depth: [z_bar <= z_k].

use super::{Lookup, ShadowMapMethod, ShadowMapSettings, VisExpect, VisKind, VisMethod};

pub static METHOD: VisMethod = VisMethod {
    id: "shadow-linear",
    name: "Shadow map, MIP of the depth (one hard test)",
    teaching: "MIPs the shadow map's depths like a colour and tests the footprint's mean \
depth against the mean occluder depth. As with the mean horizon, a footprint is lit or \
dark, never in part, and the mean of an occluder's depth and the floor's is the depth of \
nothing: where the two mix, the test says \"dark\" or \"lit\" by which one wins the mean.",
    wgsl: include_str!("shadow_linear.wgsl"),
    expect: VisExpect {
        exact_at_level0: false,
        upper_bound: false,
        near_at_level3: false,
    },
    kind: VisKind::ShadowMap(ShadowMapMethod {
        floats: 1,
        biased: true,
        lookup: Lookup::Filtered,
        encode: |_, z, out| out[0] = z,
        eval: depth_test,
    }),
};

/// The hard test [z_r <= z] of a receiver depth `z_r` (bias included) against the
/// stored occluder depth.
pub fn depth_test(_: &ShadowMapSettings, t: &[f32], z_r: f32) -> f32 {
    if z_r <= t[0] { 1.0 } else { 0.0 }
}
