//! shadow-pcf (percentage-closer filtering, Reeves, Salesin & Cook 1987): every texel
//! of the footprint tested with its own light-space coordinate and receiver depth
//! against the level-0 shadow map, four bilinear taps each as a comparison sampler
//! does, and the results averaged: the filtered answer up to the shadow map's own
//! error, at the footprint's cost (4^k tests at level k).

use super::shadow_linear::depth_test;
use super::{Lookup, ShadowMapMethod, VisExpect, VisKind, VisMethod};

pub static METHOD: VisMethod = VisMethod {
    id: "shadow-pcf",
    name: "Shadow map, percentage-closer filtering over the footprint",
    teaching: "Tests every texel under the footprint against the full-resolution shadow \
map and averages the answers: filtering the result of the test, not its input, which is \
right. Its only error is the shadow map's own (its resolution and its bias); its price is \
one test per texel of the footprint, which is supersampling by another name.",
    wgsl: include_str!("shadow_pcf.wgsl"),
    expect: VisExpect {
        exact_at_level0: false,
        upper_bound: false,
        near_at_level3: true,
    },
    kind: VisKind::ShadowMap(ShadowMapMethod {
        floats: 1,
        biased: true,
        lookup: Lookup::Footprint,
        encode: |_, z, out| out[0] = z,
        eval: depth_test,
    }),
};
