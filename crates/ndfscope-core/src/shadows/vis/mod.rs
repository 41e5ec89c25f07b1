//! The visibility methods: what is stored so that one lookup at level k gives a
//! texel's lit fraction under a directional light (MATH.md, "Shadows"), a family beside
//! the NDF methods. A method is one file declaring its storage (in floats), how the
//! stored values are made, how a stored (reduced) value gives back V^, its WGSL and its
//! teaching text; and one line in [`VIS_METHODS`]. There are two kinds:
//!
//! - Horizon-map methods ([`HorizonMethod`]): per texel, from its horizon angles and
//!   normal, for every light at once. They read K azimuths phi_i = 2 pi i / K from +x
//!   towards +y (default 16); a light between two azimuths interpolates linearly
//!   between the two azimuths' visibilities (horizon-linear, alone, interpolates the
//!   angle).
//! - Shadow-map methods ([`ShadowMapMethod`]): per shadow-map texel, from the occluder
//!   depth z of the shadow map of the surface under one light
//!   ([`ShadowMap`](crate::shadows::shadow_map::ShadowMap)), and tested against a
//!   receiver depth.

mod esm;
mod horizon_linear;
mod horizon_msm;
mod horizon_table;
mod horizon_vsm;
mod msm;
mod shadow_linear;
mod shadow_pcf;
mod smith;
mod vsm;

/// The complementary error function the smith method uses (also the parallax masking
/// functions').
pub use smith::erfc;

use glam::Vec3;
use rayon::prelude::*;

use super::heights::Heights;
use super::horizon::{horizon_angle, light_angles};
use crate::planes::Planes;

/// The settings of the horizon maps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HorizonSettings {
    /// K, the azimuths.
    pub azimuths: usize,
    /// E, the thresholds in u = sin e of horizon-table.
    pub thresholds: usize,
    /// R, the radius of the horizon search in texels.
    pub radius: usize,
}

impl Default for HorizonSettings {
    fn default() -> Self {
        HorizonSettings {
            azimuths: 16,
            thresholds: 8,
            radius: super::horizon::DEFAULT_RADIUS,
        }
    }
}

/// The settings of the shadow maps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadowMapSettings {
    /// c of esm, E[exp(c z)]: 80 keeps e^80 (5.5e34) inside a float.
    pub esm_c: f32,
    /// vsm's light-bleeding reduction a, V^ -> clamp((V^ - a) / (1 - a), 0, 1); 0 is
    /// none (the default: the plain bound).
    pub vsm_bleeding: f32,
}

impl Default for ShadowMapSettings {
    fn default() -> Self {
        ShadowMapSettings {
            esm_c: 80.0,
            vsm_bleeding: 0.0,
        }
    }
}

/// One visibility method.
pub struct VisMethod {
    pub id: &'static str,
    pub name: &'static str,
    /// What it gets right and wrong, for the user.
    pub teaching: &'static str,
    /// Its evaluation in WGSL: `fn vis_eval(e: f32, a: f32) -> f32` for a horizon-map
    /// method, `fn vis_eval(z: f32) -> f32` for a shadow-map method, reading the stored
    /// values through `vis_load(i: u32) -> f32` and the settings through `vis_azimuths()`,
    /// `vis_thresholds()`, `vis_esm_c()`, `vis_vsm_bleeding()`, which the caller defines.
    pub wgsl: &'static str,
    pub kind: VisKind,
    /// What the shared tests hold it to.
    pub expect: VisExpect,
}

/// What the shared tests (`vis/expect_tests.rs`) hold a visibility method to, both
/// ways: a property declared is checked, and one not declared is checked to fail
/// somewhere (the tests read this instead of matching ids).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct VisExpect {
    /// At level 0, under a light at one of the K azimuths and thresholds, it gives the
    /// truth V_x (mean absolute difference at most 0.01).
    pub exact_at_level0: bool,
    /// It never falls below the true lit fraction (1e-3 for the f32 sums) at levels 0
    /// to 4 under those lights: an upper bound, like the one-tailed bounds.
    pub upper_bound: bool,
    /// It filters its answer, not its input: at level 3 within 0.05 of the true lit
    /// fraction on average under those lights.
    pub near_at_level3: bool,
}

/// The WGSL every method's own may call ([`VisMethod::wgsl`]): the azimuth
/// interpolation and the Hamburger four-moment reconstruction.
pub const VIS_COMMON_WGSL: &str = include_str!("common.wgsl");

/// The two kinds of visibility method.
pub enum VisKind {
    Horizon(HorizonMethod),
    ShadowMap(ShadowMapMethod),
}

/// A horizon-map method: per texel, for every light.
pub struct HorizonMethod {
    /// Floats a texel stores.
    pub floats: fn(&HorizonSettings) -> usize,
    /// A level-0 texel's stored values from what is known of it.
    pub encode: fn(&HorizonSettings, &TexelInput, &mut [f32]),
    /// V^ of a stored (reduced) texel under the light of elevation `e` at the
    /// fractional azimuth index `a` in [0, K).
    pub eval: fn(&HorizonSettings, &[f32], f32, f32) -> f32,
}

/// A shadow-map method: per shadow-map texel, for one light.
pub struct ShadowMapMethod {
    /// Floats a shadow-map texel stores.
    pub floats: usize,
    /// How a level-k texel reads the shadow map.
    pub lookup: Lookup,
    /// Whether the receiver is moved towards the light by its depth bias before the
    /// test (esm's exponential is its own bias: a receiver at its own depth is lit).
    pub biased: bool,
    /// A shadow-map texel's stored values from its occluder depth z.
    pub encode: fn(&ShadowMapSettings, f32, &mut [f32]),
    /// V^ of stored (reduced, bilinearly read) values against the receiver depth.
    pub eval: fn(&ShadowMapSettings, &[f32], f32) -> f32,
}

/// How a shadow-map method reads the map for a level-k texel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Lookup {
    /// Every texel of the footprint is tested at level 0 with its own depth and the
    /// results averaged (shadow-pcf): the filtered answer, at the footprint's cost.
    Footprint,
    /// One bilinear read of level k of the stored values at the footprint's mean
    /// light-space coordinate, tested against its mean receiver depth.
    Filtered,
}

/// Floats a surface texel stores for the receiver of a shadow-map method: its height
/// and its depth bias, reduced by R_k (the texel's position is known to any renderer).
pub const RECEIVER_FLOATS: usize = 2;

impl VisMethod {
    /// Floats a texel stores: a horizon-map method's own, or a shadow-map method's
    /// per shadow-map texel plus the receiver's [`RECEIVER_FLOATS`].
    pub fn floats(&self, s: &HorizonSettings) -> usize {
        match &self.kind {
            VisKind::Horizon(h) => (h.floats)(s),
            VisKind::ShadowMap(m) => m.floats + RECEIVER_FLOATS,
        }
    }

    /// The horizon-map method, if it is one.
    pub fn horizon(&self) -> Option<&HorizonMethod> {
        match &self.kind {
            VisKind::Horizon(h) => Some(h),
            VisKind::ShadowMap(_) => None,
        }
    }

    /// The shadow-map method, if it is one.
    pub fn shadow_map(&self) -> Option<&ShadowMapMethod> {
        match &self.kind {
            VisKind::Horizon(_) => None,
            VisKind::ShadowMap(m) => Some(m),
        }
    }

    /// "horizon map" or "shadow map".
    pub fn kind_label(&self) -> &'static str {
        match &self.kind {
            VisKind::Horizon(_) => "horizon map",
            VisKind::ShadowMap(_) => "shadow map",
        }
    }
}

/// What a level-0 texel's encoding reads: its horizon angles theta[i] (radians, one per
/// azimuth) and its normal.
pub struct TexelInput<'a> {
    pub theta: &'a [f32],
    pub normal: Vec3,
}

/// Every visibility method, in the order the figures list them.
pub static VIS_METHODS: &[&VisMethod] = &[
    &horizon_linear::METHOD,
    &horizon_table::METHOD,
    &horizon_vsm::METHOD,
    &horizon_msm::METHOD,
    &smith::METHOD,
    &shadow_pcf::METHOD,
    &shadow_linear::METHOD,
    &vsm::METHOD,
    &esm::METHOD,
    &msm::METHOD,
];

/// The family's default: the visibility method the app and the command line start with
/// (the closest of the horizon maps to the true visibility in docs/shadows.md's table).
pub static DEFAULT_VIS: &VisMethod = &horizon_table::METHOD;

/// The method of id `id`.
pub fn vis_by_id(id: &str) -> Option<&'static VisMethod> {
    VIS_METHODS.iter().copied().find(|m| m.id == id)
}

/// The horizon angles of every texel towards the K azimuths: a K-channel plane.
pub fn horizon_map(h: &Heights, s: &HorizonSettings) -> Planes {
    let k = s.azimuths;
    let mut p = Planes::new(h.width, h.height, k);
    p.data.par_chunks_mut(k).enumerate().for_each(|(i, out)| {
        let (c, r) = (i % h.width, i / h.width);
        for (a, o) in out.iter_mut().enumerate() {
            *o = horizon_angle(h, c, r, azimuth(s, a), s.radius);
        }
    });
    p
}

/// The horizon map of `s` given, or made from `h` when None.
pub fn horizon_or_make<'a>(
    given: Option<&'a Planes>,
    h: &Heights,
    s: &HorizonSettings,
) -> std::borrow::Cow<'a, Planes> {
    match given {
        Some(p) => std::borrow::Cow::Borrowed(p),
        None => std::borrow::Cow::Owned(horizon_map(h, s)),
    }
}

/// How horizon-map method `m` stores level-0 texel (x, y): its encoding of the texel's
/// horizon angles (`horizon`, of `s`) and normal (`normals`, row-major), in the shape
/// [`pyramid::level_of`](crate::pyramid::level_of) and its kin fetch a texel.
pub fn horizon_fetch<'a>(
    m: &'a HorizonMethod,
    s: &'a HorizonSettings,
    horizon: &'a Planes,
    normals: &'a [Vec3],
) -> impl Fn(usize, usize, &mut [f32]) + Sync + 'a {
    move |x, y, o| {
        let input = TexelInput {
            theta: horizon.texel(x, y),
            normal: normals[y * horizon.width + x],
        };
        (m.encode)(s, &input, o)
    }
}

/// The azimuth phi_i of index `i`.
pub fn azimuth(s: &HorizonSettings, i: usize) -> f32 {
    std::f32::consts::TAU * i as f32 / s.azimuths as f32
}

/// A light's elevation and fractional azimuth index in [0, K).
pub fn light_index(s: &HorizonSettings, light: Vec3) -> (f32, f32) {
    let (e, phi) = light_angles(light);
    let a = (phi / std::f32::consts::TAU * s.azimuths as f32).rem_euclid(s.azimuths as f32);
    // rem_euclid can round up to K itself.
    (e, if a >= s.azimuths as f32 { 0.0 } else { a })
}

/// The two azimuth indices around `a` and the weight of the second.
#[inline]
pub fn around(s: &HorizonSettings, a: f32) -> (usize, usize, f32) {
    let i0 = (a.floor() as usize).min(s.azimuths - 1);
    ((i0), (i0 + 1) % s.azimuths, a - i0 as f32)
}

/// A visibility reconstructed at each azimuth, `at(i)`, interpolated linearly to the
/// light's fractional azimuth index `a` (MATH.md: after each azimuth's visibility).
#[inline]
pub fn between_azimuths(s: &HorizonSettings, a: f32, at: impl Fn(usize) -> f32) -> f32 {
    let (i0, i1, w) = around(s, a);
    at(i0) * (1.0 - w) + at(i1) * w
}

/// A method's level-0 plane: every texel's stored values from the horizon map and the
/// normals (row-major, of the horizon map's size).
pub fn encode_level0(
    m: &HorizonMethod,
    s: &HorizonSettings,
    horizon: &Planes,
    normals: &[Vec3],
) -> Planes {
    assert_eq!(
        normals.len(),
        horizon.len_texels(),
        "normals of the map's size"
    );
    let n = (m.floats)(s);
    let mut p = Planes::new(horizon.width, horizon.height, n);
    p.data
        .par_chunks_mut(n)
        .zip(horizon.data.par_chunks(s.azimuths))
        .zip(normals.par_iter())
        .for_each(|((out, theta), &normal)| (m.encode)(s, &TexelInput { theta, normal }, out));
    p
}

/// Bytes of horizon-map method `m`'s stored pyramid of a `w` x `h` map in f32, every
/// level (level 0 alone is `floats` x w x h x 4): what a renderer that evaluates V^
/// itself from [`stored_levels`] holds, for every light at once.
pub fn stored_bytes(m: &HorizonMethod, s: &HorizonSettings, (w, h): (usize, usize)) -> u64 {
    let texels: u64 = (0..crate::pyramid::level_count(w, h))
        .map(|k| {
            let (a, b) = crate::pyramid::level_size(w, h, k);
            (a * b) as u64
        })
        .sum();
    texels * (m.floats)(s) as u64 * 4
}

/// Horizon-map method `m`'s stored, light-independent values at every level of the
/// map, level 0 first, handed to `f(k, level)` as each is made: level 0 encoded from
/// the horizon map (of `s`) and the normals ([`encode_level0`], what [`horizon_fetch`]
/// gives texel by texel), each level above reduced from the one before
/// (`pyramid::reduce`). These are the levels
/// [`visibility_pyramid`](crate::render::shadowed::visibility_pyramid) evaluates under
/// a light (the same sums in the same order: the same bits), so that [`evaluate`] of
/// level k under any light is its V^_k. At most two levels are held at a time; level 0
/// is stored whole ([`stored_bytes`]).
pub fn stored_levels(
    m: &HorizonMethod,
    s: &HorizonSettings,
    horizon: &Planes,
    normals: &[Vec3],
    mut f: impl FnMut(usize, &Planes),
) {
    let n = crate::pyramid::level_count(horizon.width, horizon.height);
    let mut level = encode_level0(m, s, horizon, normals);
    f(0, &level);
    for k in 1..n {
        level = crate::pyramid::reduce(&level);
        f(k, &level);
    }
}

/// V^ of every texel of a stored level under `light`: one channel.
pub fn evaluate(m: &HorizonMethod, s: &HorizonSettings, level: &Planes, light: Vec3) -> Planes {
    let (e, a) = light_index(s, light);
    let mut v = Planes::new(level.width, level.height, 1);
    v.data
        .par_iter_mut()
        .zip(level.data.par_chunks(level.channels))
        .for_each(|(o, t)| *o = (m.eval)(s, t, e, a));
    v
}

#[cfg(test)]
mod expect_tests;
#[cfg(test)]
mod tests;
