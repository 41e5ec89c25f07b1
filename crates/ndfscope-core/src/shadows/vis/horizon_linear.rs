//! horizon-linear (Max 1988 with a plain MIP): the K horizon angles themselves, reduced
//! like any linear quantity; V^ = [e_l > Theta_bar(phi_l)], the mean angle interpolated
//! in azimuth: a hard test against the mean horizon. At level 0 its only error is the
//! azimuth interpolation; above, a footprint half in shadow is all lit or all dark.

use super::{HorizonMethod, HorizonSettings, VisExpect, VisKind, VisMethod, around};

pub static METHOD: VisMethod = VisMethod {
    id: "horizon-linear",
    name: "Horizon map, mean angle (Max 1988, plain MIP)",
    teaching: "Stores the horizon angle towards each of K azimuths and MIPs it like a \
colour. The mean of the angles is not the angle of any texel: the light is tested against \
the mean horizon, so a footprint is either lit or dark, never in part. Exact at level 0 \
where the light is at one of the K azimuths.",
    wgsl: include_str!("horizon_linear.wgsl"),
    expect: VisExpect {
        exact_at_level0: true,
        upper_bound: false,
        near_at_level3: false,
    },
    kind: VisKind::Horizon(HorizonMethod {
        floats: |s| s.azimuths,
        encode: |_, t, out| out.copy_from_slice(t.theta),
        eval,
    }),
};

fn eval(s: &HorizonSettings, t: &[f32], e: f32, a: f32) -> f32 {
    let (i0, i1, w) = around(s, a);
    let theta = t[i0] * (1.0 - w) + t[i1] * w;
    if e > theta { 1.0 } else { 0.0 }
}
