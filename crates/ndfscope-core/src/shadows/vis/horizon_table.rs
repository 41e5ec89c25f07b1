//! horizon-table (the seed's brute force: precompute for every light): per azimuth i and
//! E thresholds u_j = (j + 1/2) / E in u = sin e, the indicator c_ij = [sin Theta_i < u_j];
//! R_k c_ij is exactly the lit fraction at (phi_i, u_j). V^ is linear in u_l = sin e_l
//! between thresholds (clamped at both ends), then in azimuth. K E floats: exact up to
//! interpolation, and large.

use super::{
    HorizonMethod, HorizonSettings, TexelInput, VisExpect, VisKind, VisMethod, between_azimuths,
};

pub static METHOD: VisMethod = VisMethod {
    id: "horizon-table",
    name: "Horizon table (lit fraction per azimuth and elevation)",
    teaching: "Stores, for K azimuths and E elevations, whether the light is seen: 1 or 0, \
MIPped. A reduced entry is exactly the fraction of the footprint lit from there, so the \
only error is the interpolation between the tabulated lights; the price is K x E floats a \
texel (128 by default).",
    wgsl: include_str!("horizon_table.wgsl"),
    expect: VisExpect {
        exact_at_level0: true,
        upper_bound: false,
        near_at_level3: true,
    },
    kind: VisKind::Horizon(HorizonMethod {
        floats: |s| s.azimuths * s.thresholds,
        encode,
        eval,
    }),
};

/// The threshold u_j.
fn threshold(s: &HorizonSettings, j: usize) -> f32 {
    (j as f32 + 0.5) / s.thresholds as f32
}

fn encode(s: &HorizonSettings, t: &TexelInput, out: &mut [f32]) {
    for (i, th) in t.theta.iter().enumerate() {
        let u = th.sin();
        for j in 0..s.thresholds {
            out[i * s.thresholds + j] = if u < threshold(s, j) { 1.0 } else { 0.0 };
        }
    }
}

/// Azimuth i's lit fraction at u, linear between thresholds, clamped at both ends.
fn at_azimuth(s: &HorizonSettings, t: &[f32], i: usize, u: f32) -> f32 {
    let row = &t[i * s.thresholds..(i + 1) * s.thresholds];
    let x = u * s.thresholds as f32 - 0.5;
    if x <= 0.0 {
        return row[0];
    }
    let j = x.floor() as usize;
    if j + 1 >= s.thresholds {
        return row[s.thresholds - 1];
    }
    let f = x - j as f32;
    row[j] * (1.0 - f) + row[j + 1] * f
}

fn eval(s: &HorizonSettings, t: &[f32], e: f32, a: f32) -> f32 {
    let u = e.sin();
    between_azimuths(s, a, |i| at_azimuth(s, t, i, u))
}
