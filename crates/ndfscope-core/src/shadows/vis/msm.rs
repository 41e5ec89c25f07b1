//! msm (Peters & Klein 2015): E[z], .., E[z^4] of the occluder depth, MIPped, and
//! Hamburger's four-moment reconstruction with z_f = z_bar and the paper's bias
//! ([`MOMENT_BIAS`](crate::shadows::moments::MOMENT_BIAS)): V^ = 1 - G, G the sharp
//! lower bound of the part of the footprint in front of the receiver.

use super::{Lookup, ShadowMapMethod, VisExpect, VisKind, VisMethod};
use crate::shadows::moments::hamburger_4msm;

pub static METHOD: VisMethod = VisMethod {
    id: "msm",
    name: "Moment shadow map (Peters & Klein 2015, Hamburger 4MSM)",
    teaching: "Stores four moments of the depth and reconstructs the sharpest bound they \
allow: two occluder depths under one footprint come back almost exactly, where vsm \
bleeds. Still a bound (never darker than the truth) and still tested at the receiver's \
mean depth.",
    wgsl: include_str!("msm.wgsl"),
    expect: VisExpect {
        exact_at_level0: false,
        upper_bound: false,
        near_at_level3: false,
    },
    kind: VisKind::ShadowMap(ShadowMapMethod {
        floats: 4,
        biased: true,
        lookup: Lookup::Filtered,
        encode: |_, z, out| {
            out.copy_from_slice(&[z, z * z, z * z * z, z * z * z * z]);
        },
        eval: |_, t, z| 1.0 - hamburger_4msm([t[0], t[1], t[2], t[3]], z),
    }),
};
