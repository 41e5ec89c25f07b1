//! horizon-vsm (Donnelly & Lauritzen 2006 on u = sin Theta): per azimuth E[u] and
//! E[u^2]; mu, sigma^2 = max(E[u^2] - mu^2, VARIANCE_FLOOR), u_l = sin e_l;
//! V^_i = 1 if u_l >= mu, else sigma^2 / (sigma^2 + (mu - u_l)^2): the one-tailed
//! Chebyshev bound, an upper bound on the lit fraction (over-lighting is its "light
//! bleeding").

use super::{HorizonMethod, HorizonSettings, VisExpect, VisKind, VisMethod, between_azimuths};

/// The floor of the variance: a level-0 texel has none, and 1e-6 (a spread of 0.001 in
/// sin Theta) keeps V^ a hard step there while a light just under the horizon stays
/// finite.
pub const VARIANCE_FLOOR: f32 = 1e-6;

pub static METHOD: VisMethod = VisMethod {
    id: "horizon-vsm",
    name: "Horizon variance map (VSM on sin of the horizon)",
    teaching: "Stores the mean and mean square of sin(horizon) for each azimuth. Chebyshev's \
inequality turns them into a bound on the lit fraction, never below it: a footprint with \
a few high occluders over a low mean looks lit wherever the light is above the mean.",
    wgsl: include_str!("horizon_vsm.wgsl"),
    expect: VisExpect {
        exact_at_level0: true,
        upper_bound: true,
        near_at_level3: false,
    },
    kind: VisKind::Horizon(HorizonMethod {
        floats: |s| 2 * s.azimuths,
        encode: |_, t, out| {
            for (i, th) in t.theta.iter().enumerate() {
                let u = th.sin();
                out[2 * i] = u;
                out[2 * i + 1] = u * u;
            }
        },
        eval,
    }),
};

fn at_azimuth(t: &[f32], i: usize, u: f32) -> f32 {
    let mu = t[2 * i];
    if u >= mu {
        return 1.0;
    }
    let var = (t[2 * i + 1] - mu * mu).max(VARIANCE_FLOOR);
    var / (var + (mu - u) * (mu - u))
}

fn eval(s: &HorizonSettings, t: &[f32], e: f32, a: f32) -> f32 {
    let u = e.sin();
    between_azimuths(s, a, |i| at_azimuth(t, i, u))
}
