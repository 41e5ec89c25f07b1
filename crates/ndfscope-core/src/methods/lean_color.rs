//! **LEAN with colour** (Olano & Baker's moments, and the colour-weighted moments of the
//! slopes).
//!
//! Stores: the lean method's B and M (5 numbers; 6 under GGX), then the colour-weighted
//! moments of the slopes B = n.xy / n.z (n.z clamped to at least 1e-3 as lean does):
//! E[c], E[c Bx], E[c By], E[c Bx^2], E[c By^2], E[c Bx By], one RGB triple each: 18
//! more numbers, all averaged by the MIP reduction (23 in all).
//!
//! Evaluates: the specular lobe and the NDF as lean; the diffuse term per channel from
//! the colour-weighted distribution of slopes. R_k[c max(0, n.l)] / pi = E[c] times the
//! mean of max(0, n.l) / pi over the footprint's slopes weighted by c / E[c]; that
//! distribution's mean E[c B] / E[c] and second moments E[c B B^T] / E[c] are what the
//! channels give, and lean-colour takes it to be the Gaussian of those moments (lean's
//! own model of the slopes, applied to the colour-weighted ones):
//! D_A = E[c] sum_ij w_i w_j max(0, n(b_ij) . l) / pi, over the 3x3 Gauss-Hermite nodes
//! b_ij = B_c + e_1 u_i sqrt(s_1) + e_2 u_j sqrt(s_2) of that Gaussian (B_c its mean, s
//! and e its covariance's eigenvalues and eigenvectors, u = -sqrt 3, 0, sqrt 3 with
//! weights 1/6, 2/3, 1/6; n(b) = normalize(b.x, b.y, 1)). Each texel weighs by its
//! colour and its share of the footprint, as in the truth: no 1/n.z.
//! Exact at level 0 (the covariance is 0, every node is the texel's slope); exact for
//! any footprint whose colour-weighted slopes are all on the lit side (the cosine is
//! linear in n, and 3 nodes integrate a smooth function of a Gaussian to 5th order).
//!
//! Gets right: colour correlated with the slope's direction (a dark groove wall tilted
//! towards +x moves the mean towards it) and with its size (dark walls on both sides of
//! a groove narrow the Gaussian of the bright faces), and the clamp: a wall turned away
//! from the light counts zero at its nodes instead of subtracting.
//!
//! Gets wrong: slopes that are not Gaussian (a flat face and steep walls in one
//! footprint), seen through 9 nodes. Without colour (albedo 1) it is not lean: lean's
//! diffuse term is the Lambert term of the mean slope's normal, lean-colour's the
//! Gaussian's (docs/colour.md measures both with and without the colour). The earlier
//! formula, max(0, E[c] l.z + E[c B] . l.xy) / (pi sqrt(1 + |B_bar|^2)) from E[c] and
//! E[c B] (9 numbers), weighed steep walls by 1 / n.z and took the clamp after the
//! average: worse than lean on the brick map at every level.
//!
//! Source: MATH.md's cross moments, extended to second order; M. Olano and D. Baker,
//! "LEAN mapping", I3D 2010; E. Heitz, D. Nowrouzezahrai, P. Poulin and F. Neyret,
//! "Filtering color mapped textures and surfaces", I3D 2013 (colour as a function on the
//! microsurface: the colour-weighted distribution of its normals).

use super::colored::{ColorPart, Colored};
use super::lean::{Lean, MIN_NZ};
use super::{ColorInfo, EnvRead, MethodEntry, MethodInfo, MethodSettings, Stat, TableRow, Texel};
use glam::{Vec2, Vec3};
use std::f32::consts::PI;
use std::sync::Arc;

pub static INFO: MethodInfo = MethodInfo {
    id: "lean-colour",
    name: "LEAN with colour-slope moments",
    source: include_str!("lean_color.rs"),
    wgsl: concat!(
        "const MAX_LAYERS: u32 = 6u;\n",
        include_str!("lean.wgsl"),
        include_str!("lean_color.wgsl")
    ),
    settings: &[],
    default_pane: false,
    color: Some(ColorInfo {
        base: &super::lean::INFO,
        carries: "per slope, to second order",
        floats: FLOATS,
        exact_at_level0: true,
        below_base: true,
    }),
    expect: super::lean::EXPECT,
    table: TableRow {
        stores: "lean's moments, E[c], E[c B], E[c B B^T] (5 + 18 = 23)",
        right: "colour correlated with the slope's direction and size, and the clamp, through the colour-weighted Gaussian of slopes; exact at level 0; below lean at levels 1 to 6 of the brick map and the tiles",
        wrong: "slopes far from a Gaussian, seen through 9 nodes; without colour its diffuse term is the Gaussian's, not lean's",
    },
    env: EnvRead::Quadrature,
    rule: None,
};

pub const ENTRY: MethodEntry = MethodEntry {
    info: &INFO,
    make: |_s: &MethodSettings| Arc::new(Colored::new(&INFO, Arc::new(Lean), SlopeMoments)),
};

/// The moments per channel: E[c], E[c Bx], E[c By], E[c Bx^2], E[c By^2], E[c Bx By].
const MOMENTS: [&str; 6] = ["c", "cBx", "cBy", "cBxx", "cByy", "cBxy"];
const FLOATS: usize = 3 * MOMENTS.len();

/// E[c B^i B^j] up to second order, one RGB triple per moment.
#[derive(Clone, Copy, Debug)]
pub struct SlopeMoments;

/// Gauss-Hermite nodes (in standard deviations) and weights, 3 points.
const GH: [(f32, f32); 3] = [
    (-1.732_050_8, 1.0 / 6.0),
    (0.0, 2.0 / 3.0),
    (1.732_050_8, 1.0 / 6.0),
];

/// A variance from a second moment and the squared mean; 0 where what is left is f32
/// rounding of the second moment (a level-0 texel, one slope).
fn central(second: f32, mean_sq: f32) -> f32 {
    let v = second - mean_sq;
    if v <= 1e-6 * second.abs() { 0.0 } else { v }
}

/// The 9 nodes (unit normals) and weights of channel `c`'s colour-weighted slope
/// Gaussian, and E[c]; None where E[c] is not positive.
fn nodes(color: &[f32], c: usize) -> Option<(f32, [(Vec3, f32); 9])> {
    let m = |i: usize| color[3 * i + c];
    let e = m(0);
    if e.is_nan() || e <= 0.0 {
        return None;
    }
    let b = Vec2::new(m(1), m(2)) / e;
    let sxx = central(m(3) / e, b.x * b.x);
    let syy = central(m(4) / e, b.y * b.y);
    let sxy = if sxx > 0.0 && syy > 0.0 {
        m(5) / e - b.x * b.y
    } else {
        0.0
    };
    // Eigen decomposition of [[sxx, sxy], [sxy, syy]].
    let theta = if sxy != 0.0 || sxx != syy {
        0.5 * (2.0 * sxy).atan2(sxx - syy)
    } else {
        0.0
    };
    let e1 = Vec2::new(theta.cos(), theta.sin());
    let e2 = Vec2::new(-e1.y, e1.x);
    let (tr, d) = (
        0.5 * (sxx + syy),
        (0.25 * (sxx - syy).powi(2) + sxy * sxy).sqrt(),
    );
    let (r1, r2) = ((tr + d).max(0.0).sqrt(), (tr - d).max(0.0).sqrt());
    let mut out = [(Vec3::Z, 0.0); 9];
    for (i, (u, wu)) in GH.into_iter().enumerate() {
        for (j, (v, wv)) in GH.into_iter().enumerate() {
            let s = b + e1 * (u * r1) + e2 * (v * r2);
            out[3 * i + j] = (Vec3::new(s.x, s.y, 1.0).normalize(), wu * wv);
        }
    }
    Some((e, out))
}

impl ColorPart for SlopeMoments {
    fn floats(&self) -> usize {
        FLOATS
    }
    fn channel_names(&self) -> Vec<String> {
        MOMENTS
            .iter()
            .flat_map(|p| ["r", "g", "b"].map(|c| format!("{p}.{c}")))
            .collect()
    }
    fn encode(&self, n: Vec3, albedo: Vec3, out: &mut [f32]) {
        let nz = n.z.max(MIN_NZ);
        let b = Vec2::new(n.x / nz, n.y / nz);
        let m = [1.0, b.x, b.y, b.x * b.x, b.y * b.y, b.x * b.y];
        for (o, m) in out.chunks_exact_mut(3).zip(m) {
            o.copy_from_slice(&(albedo * m).to_array());
        }
    }
    /// D_A = E[c] sum w max(0, n.l) / pi over the nodes of the colour-weighted Gaussian.
    fn diffuse(
        &self,
        _t: &dyn Texel,
        _base: &[f32],
        color: &[f32],
        _albedo: Vec3,
        l: Vec3,
    ) -> Vec3 {
        let mut d = Vec3::ZERO;
        for c in 0..3 {
            if let Some((e, nodes)) = nodes(color, c) {
                d[c] = e * nodes
                    .iter()
                    .map(|(n, w)| w * n.dot(l).max(0.0))
                    .sum::<f32>()
                    / PI;
            }
        }
        d
    }
    /// The quadrature of [`ColorPart::diffuse`] over the environment's texels, the nodes
    /// made once.
    fn env_diffuse(
        &self,
        _t: &dyn Texel,
        _base: &[f32],
        color: &[f32],
        _albedo: Vec3,
        env: &crate::lighting::Lighting,
    ) -> Vec3 {
        let mut d = Vec3::ZERO;
        for c in 0..3 {
            if let Some((e, nodes)) = nodes(color, c) {
                let s: f32 = env
                    .texels()
                    .iter()
                    .map(|t| {
                        t.power[c]
                            * nodes
                                .iter()
                                .map(|(n, w)| w * n.dot(t.dir).max(0.0))
                                .sum::<f32>()
                    })
                    .sum();
                d[c] = e * s / PI;
            }
        }
        d
    }
    fn stats(&self, color: &[f32]) -> Vec<Stat> {
        let (mut mean, mut sd) = (Vec::new(), Vec::new());
        for c in 0..3 {
            let m = |i: usize| color[3 * i + c];
            let e = m(0);
            let b = if e > 0.0 {
                Vec2::new(m(1), m(2)) / e
            } else {
                Vec2::ZERO
            };
            mean.extend([b.x, b.y]);
            sd.extend(if e > 0.0 {
                [
                    central(m(3) / e, b.x * b.x).sqrt(),
                    central(m(4) / e, b.y * b.y).sqrt(),
                ]
            } else {
                [0.0; 2]
            });
        }
        vec![
            Stat::new("mean colour E[c]", color[..3].to_vec()),
            Stat::new("colour-weighted mean slope (x, y per r, g, b)", mean),
            Stat::new("colour-weighted slope deviation (x, y per r, g, b)", sd),
        ]
    }
}
