//! vsm (Donnelly & Lauritzen 2006): E[z] and E[z^2] of the occluder depth, MIPped;
//! mu, sigma^2 = max(E[z^2] - mu^2, VARIANCE_FLOOR); V^ = 1 if z_bar <= mu, else
//! sigma^2 / (sigma^2 + (z_bar - mu)^2), the one-tailed Chebyshev bound (an upper bound
//! on the lit fraction of a planar receiver); then the optional light-bleeding
//! reduction clamp((V^ - a) / (1 - a), 0, 1) with a = `vsm_bleeding` (0: none).

use super::{Lookup, ShadowMapMethod, ShadowMapSettings, VisExpect, VisKind, VisMethod};

/// The variance floor: 1e-6, a spread of 0.001 in depth (a thousandth of the map's
/// height range), keeps a level-0 texel's step hard and finite.
pub const VARIANCE_FLOOR: f32 = 1e-6;

pub static METHOD: VisMethod = VisMethod {
    id: "vsm",
    name: "Variance shadow map (Donnelly & Lauritzen 2006)",
    teaching: "Stores the mean and mean square of the depth and bounds the lit fraction \
with Chebyshev's inequality: smooth, filterable, and never darker than the truth. Where \
occluders of different depths overlap, the bound is loose and light bleeds through; a \
bumpy receiver is tested at its mean depth only.",
    wgsl: include_str!("vsm.wgsl"),
    expect: VisExpect {
        exact_at_level0: false,
        upper_bound: false,
        near_at_level3: false,
    },
    kind: VisKind::ShadowMap(ShadowMapMethod {
        floats: 2,
        biased: true,
        lookup: Lookup::Filtered,
        encode: |_, z, out| {
            out[0] = z;
            out[1] = z * z;
        },
        eval,
    }),
};

fn eval(s: &ShadowMapSettings, t: &[f32], z: f32) -> f32 {
    let mu = t[0];
    let v = if z <= mu {
        1.0
    } else {
        let var = (t[1] - mu * mu).max(VARIANCE_FLOOR);
        var / (var + (z - mu) * (z - mu))
    };
    if s.vsm_bleeding > 0.0 {
        ((v - s.vsm_bleeding) / (1.0 - s.vsm_bleeding)).clamp(0.0, 1.0)
    } else {
        v
    }
}
