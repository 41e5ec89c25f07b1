//! horizon-msm (Peters & Klein 2015, the Hamburger four-moment reconstruction, on
//! u = sin Theta): per azimuth E[u], .., E[u^4]. Occluding is u > u_l, so the
//! reconstruction runs on z = 1 - u (its moments by the binomial expansion) with the
//! receiver at z_f = 1 - u_l: V^_i = 1 - G, an upper bound on the lit fraction, on the
//! same side as horizon-vsm and much closer to it. The moments are biased as the paper
//! does ([`MOMENT_BIAS`](crate::shadows::moments::MOMENT_BIAS)).

use super::{HorizonMethod, HorizonSettings, VisExpect, VisKind, VisMethod, between_azimuths};
use crate::shadows::moments::{hamburger_4msm, moments_of_one_minus};

pub static METHOD: VisMethod = VisMethod {
    id: "horizon-msm",
    name: "Horizon moment map (4 moments of sin of the horizon, Hamburger)",
    teaching: "Stores four moments of sin(horizon) for each azimuth and reconstructs the \
sharpest bound they allow on the lit fraction. A footprint of two horizons comes back \
almost exactly; a wider spread still over-lights, but far less than the variance map.",
    wgsl: include_str!("horizon_msm.wgsl"),
    expect: VisExpect {
        exact_at_level0: true,
        upper_bound: true,
        near_at_level3: false,
    },
    kind: VisKind::Horizon(HorizonMethod {
        floats: |s| 4 * s.azimuths,
        encode: |_, t, out| {
            for (i, th) in t.theta.iter().enumerate() {
                let u = th.sin();
                out[4 * i] = u;
                out[4 * i + 1] = u * u;
                out[4 * i + 2] = u * u * u;
                out[4 * i + 3] = u * u * u * u;
            }
        },
        eval,
    }),
};

fn at_azimuth(t: &[f32], i: usize, u: f32) -> f32 {
    let m = [t[4 * i], t[4 * i + 1], t[4 * i + 2], t[4 * i + 3]];
    1.0 - hamburger_4msm(moments_of_one_minus(m), 1.0 - u)
}

fn eval(s: &HorizonSettings, t: &[f32], e: f32, a: f32) -> f32 {
    let u = e.sin();
    between_azimuths(s, a, |i| at_azimuth(t, i, u))
}
