//! **Spherical harmonics with colour** (Han et al. 2007's coefficients, and the
//! colour-weighted coefficients of the normals for the diffuse term).
//!
//! Stores: the sh method's p_lm (64 numbers at L = 7), then g_lm = albedo Y_lm(n) for
//! bands 0..2, one RGB triple per coefficient: 27 more numbers (91 in all at L = 7), all
//! averaged by the MIP reduction. R_k g_lm = R_k[albedo_x Y_lm(n_x)] are exactly the
//! bands 0..2 of the footprint's colour-weighted distribution of normals.
//!
//! Evaluates: the specular lobe and the NDF as sh; the diffuse term is sh's own, E[c]
//! D_sh(l) (E[c] = g_00 / p_00 = R_k albedo, D_sh sh's clamped order-L series), plus
//! the band-0..2 series of what the colour adds to it, per channel:
//! D_A = max(0, E[c] D_sh(l) + sum_lm lambda_l (g_lm - E[c] p_lm) Y_lm(l)), with the
//! clamped cosine's Funk-Hecke factors lambda = 1, 2/3, 1/4 and p_lm sh's own bands 0..2
//! (under GGX its 9 unweighted diffuse bands; under Blinn-Phong at an order L below 2,
//! sh's own bands 0..L only, so the residual stops at band L). g_lm - E[c] p_lm = R_k[(albedo_x - E[c])
//! Y_lm(n_x)] is the footprint's covariance of colour and Y_lm, so the added series is
//! exactly the band-2 part of the covariance of colour and the clamped cosine, and it
//! vanishes wherever colour does not follow the normals: there sh-colour is sh. Under an
//! environment the series become SH products with the environment's coefficients and
//! D_sh sh's own closed form (ColorBands::env_diffuse).
//!
//! Gets right: any correlation of colour with the direction of the normals, at any
//! level, for the cost of 27 floats and with nothing fitted: it filters exactly as MIP
//! hardware filters. It keeps sh's order-L diffuse term for the part that colour does
//! not touch, so at level 0 it is sh (the residual is 0 there).
//!
//! Gets wrong: the covariance past band 2 (sharp colour-shading detail under a grazing
//! light) and the clamp, taken once after the sum. The earlier formula, the band-2
//! series of g_lm alone (sum_lm lambda_l g_lm Y_lm(l), exactly linear), put the band-2
//! cosine's truncation (6% high straight on, -0.013 past the horizon) on the whole term:
//! 3.9% at level 0 of the bricks where independence is exact, and worse than sh on the
//! builtin tiles under a light 30 degrees high (docs/colour.md).
//!
//! Source: MATH.md's colour-weighted SH; C. Han, B. Sun, R. Ramamoorthi and E. Grinspun,
//! "Frequency domain normal map filtering", SIGGRAPH 2007; R. Ramamoorthi and P.
//! Hanrahan, "An efficient representation for irradiance environment maps", SIGGRAPH
//! 2001.

use super::colored::{ColorPart, Colored};
use super::sh::{SH_ORDER, Sh};
use super::{ColorInfo, EnvRead, MethodEntry, MethodInfo, MethodSettings, Stat, TableRow, Texel};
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
        right: "sh's diffuse term plus the band-2 covariance of colour and the cosine: linear, nothing fitted, sh itself where colour does not follow the normals; below sh at levels 1 to 6 of the brick map and the tiles",
        wrong: "the covariance past band 2 and the clamp, taken after the sum",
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

/// Where the base's bands 0..2 for the diffuse term start: sh's own p_lm under
/// Blinn-Phong ((L+1)^2 channels, a square), sh::ggx's unweighted bands under GGX
/// ((L+1)^2 + 10 channels: 9 bands, then the mean roughness).
fn diffuse_bands(n: usize) -> usize {
    let r = (n as f64).sqrt().round() as usize;
    if r * r == n { 0 } else { n - 10 }
}

/// How many of bands 0..2 the residual takes: all 9 coefficients, or under Blinn-Phong
/// at an SH order L below 2 the (L + 1)^2 that sh has (so that sh-colour stays sh where
/// the colour does not follow the normals).
fn residual_coeffs(n: usize) -> usize {
    if diffuse_bands(n) == 0 {
        n.min(COLOR_COEFFS)
    } else {
        COLOR_COEFFS
    }
}

/// E[c] of one channel: g_00 / p_00 (p_00 = R_k Y_00 = 1 / (2 sqrt(pi)), a constant).
fn mean_colour(g: &[f32], p: &[f32]) -> f32 {
    if p[0] > 0.0 { g[0] / p[0] } else { 0.0 }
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
    /// D_A = max(0, E[c] D_sh(l) + sum_lm lambda_l (g_lm - E[c] p_lm) Y_lm(l)) per
    /// channel, E[c] = g_00 / p_00.
    fn diffuse(&self, t: &dyn Texel, base: &[f32], color: &[f32], _albedo: Vec3, l: Vec3) -> Vec3 {
        let mut y = [0.0f32; COLOR_COEFFS];
        sh::eval(COLOR_ORDER, l, &mut y);
        let lam = lambdas();
        let k = residual_coeffs(base.len());
        let p = &base[diffuse_bands(base.len())..][..k];
        let series = |g: &[f32]| -> f32 { (0..k).map(|i| lam[i] * g[i] * y[i]).sum() };
        let (da, plain) = (t.diffuse(l), series(p));
        let mut d = Vec3::ZERO;
        for (c, g) in color.chunks_exact(COLOR_COEFFS).enumerate() {
            let ec = mean_colour(g, p);
            d[c] = (ec * da + series(g) - ec * plain).max(0.0);
        }
        d
    }
    /// Under an environment, the same with one SH product per band-2 series
    /// (Ramamoorthi & Hanrahan 2001's irradiance): sum_lm lambda_l e_lm g_lm with e_lm
    /// the clipped environment's SH, and sh's own closed form for D_sh.
    fn env_diffuse(
        &self,
        t: &dyn Texel,
        base: &[f32],
        color: &[f32],
        _albedo: Vec3,
        env: &crate::lighting::Lighting,
    ) -> Vec3 {
        let e = env.sh();
        let lam = lambdas();
        let k = residual_coeffs(base.len());
        let p = &base[diffuse_bands(base.len())..][..k];
        let plain: Vec3 = (0..k).map(|i| e[i] * (lam[i] * p[i])).sum();
        let da = t.env_diffuse(env);
        let mut d = Vec3::ZERO;
        for (c, g) in color.chunks_exact(COLOR_COEFFS).enumerate() {
            let series: f32 = (0..k).map(|i| g[i] * lam[i] * e[i][c]).sum();
            let ec = mean_colour(g, p);
            d[c] = (ec * da[c] + series - ec * plain[c]).max(0.0);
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
