//! **Spherical harmonics with colour** (Han et al. 2007's coefficients, and the
//! colour-weighted coefficients of the normals for the diffuse term).
//!
//! Stores: the sh method's p_lm (64 numbers at L = 7), then g_lm = albedo Y_lm(n) for
//! bands 0..2, one RGB triple per coefficient: 27 more numbers (91 in all at L = 7), all
//! averaged by the MIP reduction. R_k g_lm = R_k[albedo_x Y_lm(n_x)] are exactly the
//! bands 0..2 of the footprint's colour-weighted distribution of normals.
//!
//! Evaluates: the specular lobe and the NDF as sh; the diffuse term from the colour
//! bands, D_A = sum_lm lambda_l g_lm Y_lm(l) with the clamped cosine's Funk-Hecke
//! factors lambda = 1, 2/3, 1/4, NOT clamped at 0, instead of R_k albedo times sh's D_A.
//! Exactly linear: it equals R_k of each texel's albedo times the band-2 clamped cosine
//! at every level, and its only error is that truncation (the band-2 kernel peaks at
//! 4.25 / (4 pi) = 0.338 instead of 1/pi = 0.318, 6% high, and dips to about -0.013 at
//! n.l = -0.53; Ramamoorthi & Hanrahan 2001's 9-coefficient irradiance).
//!
//! Gets right: any correlation of colour with the direction of the normals, at any
//! level, for the cost of 27 floats and with nothing fitted: it filters exactly as MIP
//! hardware filters.
//!
//! Gets wrong: sharp diffuse detail. Under one directional light the band-2 cosine is
//! too bright where the light is straight on, and still lights normals just past the
//! horizon; so at level 0, where independent filtering is exact, it is worse than sh's
//! own diffuse term (which keeps all L bands). Its advantage is under broad light, and
//! at the levels where colour and shading are correlated.
//!
//! Source: MATH.md's colour-weighted SH; C. Han, B. Sun, R. Ramamoorthi and E. Grinspun,
//! "Frequency domain normal map filtering", SIGGRAPH 2007; R. Ramamoorthi and P.
//! Hanrahan, "An efficient representation for irradiance environment maps", SIGGRAPH
//! 2001.

use super::colored::{ColorPart, Colored};
use super::sh::{SH_ORDER, Sh};
use super::{ColorInfo, EnvRead, MethodEntry, MethodInfo, MethodSettings, Stat, TableRow};
use crate::lobes::brdf::diffuse_lambdas;
use crate::lobes::sh;
use glam::Vec3;
use std::sync::Arc;

/// Bands 0..=COLOR_ORDER carry the colour.
pub const COLOR_ORDER: usize = 2;
/// Coefficients per colour channel: (COLOR_ORDER + 1)^2.
pub const COLOR_COEFFS: usize = (COLOR_ORDER + 1) * (COLOR_ORDER + 1);

pub static INFO: MethodInfo = MethodInfo {
    id: "sh-colour",
    name: "Spherical harmonics with colour bands 0..2",
    source: include_str!("sh_color.rs"),
    wgsl: concat!(
        "const MAX_LAYERS: u32 = 52u;\n",
        include_str!("sh.wgsl"),
        include_str!("sh_color.wgsl")
    ),
    settings: &[&SH_ORDER],
    default_pane: false,
    color: Some(ColorInfo {
        base: &super::sh::INFO,
        carries: "per direction in bands 0..2",
        floats: 3 * COLOR_COEFFS,
        exact_at_level0: false,
        below_base: true,
    }),
    expect: super::sh::EXPECT,
    table: TableRow {
        stores: "sh's coefficients and colour-weighted bands 0..2, albedo Y_lm(n) (64 + 27 = 91)",
        right: "any correlation of colour with direction, exactly linear, nothing fitted; below independent filtering at levels 1 to 7 of the brick map; one SH product per channel under an environment",
        wrong: "its diffuse term is the band-2 clamped cosine: 6% high straight on, 3.9% RMSE at level 0 of the bricks, where independence is exact, and 0.7% at the top levels",
    },
    env: EnvRead::ShProduct,
    rule: None,
};

pub const ENTRY: MethodEntry = MethodEntry {
    info: &INFO,
    make: |s: &MethodSettings| {
        Arc::new(Colored::new(
            &INFO,
            Arc::new(Sh::new(s.get(&SH_ORDER))),
            ColorBands,
        ))
    },
};

/// g_lm = albedo Y_lm(n), bands 0..2: the 9 coefficients of red, then green, then blue.
#[derive(Clone, Copy, Debug)]
pub struct ColorBands;

/// The band-2 clamped-cosine factors, spread over each band's coefficients.
fn lambdas() -> [f32; COLOR_COEFFS] {
    let lam = diffuse_lambdas(COLOR_ORDER);
    std::array::from_fn(|i| lam[sh::band_of(i)] as f32)
}

impl ColorPart for ColorBands {
    fn floats(&self) -> usize {
        3 * COLOR_COEFFS
    }
    fn channel_names(&self) -> Vec<String> {
        ["r", "g", "b"]
            .iter()
            .flat_map(|c| (0..COLOR_COEFFS).map(move |i| format!("g{i:02}.{c}")))
            .collect()
    }
    fn encode(&self, n: Vec3, albedo: Vec3, out: &mut [f32]) {
        let mut y = [0.0f32; COLOR_COEFFS];
        sh::eval(COLOR_ORDER, n, &mut y);
        for (c, o) in out.chunks_exact_mut(COLOR_COEFFS).enumerate() {
            for (o, y) in o.iter_mut().zip(y) {
                *o = albedo[c] * y;
            }
        }
    }
    fn diffuse(&self, _base: &[f32], color: &[f32], l: Vec3) -> Vec3 {
        let mut y = [0.0f32; COLOR_COEFFS];
        sh::eval(COLOR_ORDER, l, &mut y);
        let lam = lambdas();
        let mut d = Vec3::ZERO;
        for (c, g) in color.chunks_exact(COLOR_COEFFS).enumerate() {
            d[c] = g
                .iter()
                .zip(y)
                .zip(lam)
                .map(|((g, y), lam)| g * lam * y)
                .sum();
        }
        d
    }
    /// Under an environment, one SH product per channel (Ramamoorthi & Hanrahan 2001's
    /// irradiance): sum_lm lambda_l e_lm g_lm with e_lm the clipped environment's SH,
    /// exact for bands 0..2 of the colour-weighted distribution.
    fn env_diffuse(&self, _base: &[f32], color: &[f32], env: &crate::lighting::Lighting) -> Vec3 {
        let e = env.sh();
        let lam = lambdas();
        let mut d = Vec3::ZERO;
        for (c, g) in color.chunks_exact(COLOR_COEFFS).enumerate() {
            d[c] = (0..COLOR_COEFFS).map(|i| g[i] * lam[i] * e[i][c]).sum();
        }
        d
    }
    fn stats(&self, color: &[f32]) -> Vec<Stat> {
        // Band energies of the colour-weighted distribution, per channel.
        let mut e = vec![0.0f32; 3 * (COLOR_ORDER + 1)];
        for (c, g) in color.chunks_exact(COLOR_COEFFS).enumerate() {
            for (i, g) in g.iter().enumerate() {
                e[sh::band_of(i) * 3 + c] += g * g;
            }
        }
        let band0 = (0..3).map(|c| color[c * COLOR_COEFFS]).collect();
        vec![
            Stat::new("colour, band 0 (r, g, b)", band0),
            Stat::new("colour band energies (r, g, b per band 0..2)", e),
        ]
    }
}
