//! esm (Annen, Mertens, Seidel, Flerackers & Kautz 2008): E[exp(c z)] of the occluder
//! depth, MIPped; V^ = min(1, exp(-c z_bar) E[exp(c z)]). Exact for a planar receiver
//! behind every occluder; where the receiver is close behind an occluder the
//! exponential is not yet a step, and the edge glows. The receiver is tested at its
//! own depth, without the bias: a receiver at the depth the map stores for it gets
//! exp(0) = 1, lit, and a bias b would multiply every answer by exp(c b).

use super::{Lookup, ShadowMapMethod, VisExpect, VisKind, VisMethod};

pub static METHOD: VisMethod = VisMethod {
    id: "esm",
    name: "Exponential shadow map (Annen et al. 2008)",
    teaching: "Stores exp(c z) of the depth, which filters linearly, and reads the test as \
exp(-c z_r) times its mean: right where the receiver is well behind every occluder, too \
light close behind one (the exponential is not a step), and c (80) is as large as a \
float allows.",
    wgsl: include_str!("esm.wgsl"),
    expect: VisExpect {
        exact_at_level0: false,
        upper_bound: false,
        near_at_level3: false,
    },
    kind: VisKind::ShadowMap(ShadowMapMethod {
        floats: 1,
        biased: false,
        lookup: Lookup::Filtered,
        encode: |s, z, out| out[0] = (s.esm_c * z).exp(),
        eval: |s, t, z| ((-s.esm_c * z).exp() * t[0]).min(1.0),
    }),
};
