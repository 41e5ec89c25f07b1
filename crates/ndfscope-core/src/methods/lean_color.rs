//! **LEAN with colour** (Olano & Baker's moments, and the cross moments of colour and
//! slopes).
//!
//! Stores: the lean method's B and M (5 numbers; 6 under GGX), then E[c] and
//! E[c B] = (E[c Bx], E[c By]) with B = n.xy / n.z (n.z clamped to at least 1e-3 as
//! lean does): 9 more numbers, one RGB triple each, all averaged by the MIP reduction.
//!
//! Evaluates: the specular lobe and the NDF as lean; the diffuse term from the cross
//! moments. Since n.l / n.z = l.z + B . l.xy, the numbers E[c] l.z + E[c B] . l.xy are
//! exactly R_k[albedo_x (n_x . l) / n_x.z]; MATH.md's rule divides them by
//! sqrt(1 + |B_bar|^2), the 1 / n.z of the mean slope:
//! D_A = max(0, E[c] l.z + E[c B] . l.xy) / (pi sqrt(1 + |B_bar|^2)), per channel.
//! Exact at level 0: it is albedo max(0, n.l) / pi.
//!
//! Gets right: colour correlated with the slope, linearly. A dark groove wall tilted
//! towards +x darkens the texel for a light from +x and not for one from -x, with five
//! numbers of LEAN and nine of colour, filtered by MIP hardware.
//!
//! Gets wrong: the clamp and n.z. The clamp is taken after the average, so a wall
//! turned away from the light subtracts instead of counting zero (too dark at grazing
//! light); and the average of c n.l / n.z divided by the mean slope's 1 / n.z is c n.l
//! only where n.z is the same over the footprint: steep walls (small n.z) weigh more in
//! E[c B] than their share of the surface. Its measured error, on the brick map of
//! assets/ with its colour, is in the README.
//!
//! Source: MATH.md's cross moments; M. Olano and D. Baker, "LEAN mapping", I3D 2010; E.
//! Heitz, D. Nowrouzezahrai, P. Poulin and F. Neyret, "Filtering color mapped textures
//! and surfaces", I3D 2013 (colour correlated with the microsurface's normals).

use super::colored::{ColorPart, Colored};
use super::lean::{Lean, MIN_NZ};
use super::{ColorInfo, EnvRead, MethodEntry, MethodInfo, MethodSettings, Stat, TableRow};
use glam::{Vec2, Vec3};
use std::f32::consts::PI;
use std::sync::Arc;

pub static INFO: MethodInfo = MethodInfo {
    id: "lean-colour",
    name: "LEAN with colour-slope moments",
    source: include_str!("lean_color.rs"),
    wgsl: concat!(
        "const MAX_LAYERS: u32 = 4u;\n",
        include_str!("lean.wgsl"),
        include_str!("lean_color.wgsl")
    ),
    settings: &[],
    default_pane: false,
    color: Some(ColorInfo {
        base: &super::lean::INFO,
        carries: "per slope",
        floats: 9,
        exact_at_level0: true,
        below_base: false,
    }),
    expect: super::lean::EXPECT,
    table: TableRow {
        stores: "lean's moments, E[c], E[c B] (5 + 9 = 14)",
        right: "colour correlated with the slope, linearly; exact at level 0",
        wrong: "colour correlated with the slope's size (grooves, both walls dark) is missed; n.z varying over the footprint weighs steep walls by 1/n.z: worse than lean on the brick map",
    },
    env: EnvRead::Quadrature,
    rule: None,
};

pub const ENTRY: MethodEntry = MethodEntry {
    info: &INFO,
    make: |_s: &MethodSettings| Arc::new(Colored::new(&INFO, Arc::new(Lean), SlopeMoments)),
};

/// E[c], E[c Bx], E[c By].
#[derive(Clone, Copy, Debug)]
pub struct SlopeMoments;

impl ColorPart for SlopeMoments {
    fn floats(&self) -> usize {
        9
    }
    fn channel_names(&self) -> Vec<String> {
        ["c", "cBx", "cBy"]
            .iter()
            .flat_map(|p| ["r", "g", "b"].map(|c| format!("{p}.{c}")))
            .collect()
    }
    fn encode(&self, n: Vec3, albedo: Vec3, out: &mut [f32]) {
        let nz = n.z.max(MIN_NZ);
        let b = Vec2::new(n.x / nz, n.y / nz);
        out[..3].copy_from_slice(&albedo.to_array());
        out[3..6].copy_from_slice(&(albedo * b.x).to_array());
        out[6..9].copy_from_slice(&(albedo * b.y).to_array());
    }
    fn diffuse(&self, base: &[f32], color: &[f32], l: Vec3) -> Vec3 {
        let b = Vec2::new(base[0], base[1]);
        let c = Vec3::from_slice(&color[..3]);
        let cx = Vec3::from_slice(&color[3..6]);
        let cy = Vec3::from_slice(&color[6..9]);
        let v = c * l.z + cx * l.x + cy * l.y;
        v.max(Vec3::ZERO) / (PI * (1.0 + b.length_squared()).sqrt())
    }
    fn stats(&self, color: &[f32]) -> Vec<Stat> {
        vec![
            Stat::new("mean colour E[c]", color[..3].to_vec()),
            Stat::new("E[c Bx] (r, g, b)", color[3..6].to_vec()),
            Stat::new("E[c By] (r, g, b)", color[6..9].to_vec()),
        ]
    }
}
