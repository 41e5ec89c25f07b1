//! The geometric specular antialiasing rules (MATH.md, "Curved surfaces and geometric
//! specular antialiasing", ids gsaa-*): one file each and one line in [`GSAA_RULES`].
//!
//! On a curved surface the macro normal turns across a pixel and spreads its NDF. Engines
//! estimate that spread from the screen derivatives of a normal and widen the GGX alpha
//! that the texture's own rule left (the roughness MIP, the engines' rules of
//! [`crate::rules::engine_rules`], or fit). A rule maps that alpha, with the pixel's
//! derivatives, to alpha' >= [`ALPHA_MIN`] ([`GsaaRule::apply`]); a method that blends
//! evaluated lobes maps each tap's. GGX only.
//!
//! Each rule is written as its engine writes it, with the engine's defaults: constants,
//! caps, saturates. Most are alpha'^2 = alpha^2 + c S before their caps, S = |dN/dx|^2 +
//! |dN/dy|^2 (filament c = 0.3, hdrp 0.2, tokuyoshi19 0.5, tokuyoshi21 1 / (2 pi)); godot
//! adds 0.5 S_n to alpha itself, and unreal is a floor on sqrt(alpha). [`widened`] is that
//! family's form without the caps, and [`fit_coefficient`] finds its best c on a view: the
//! floor of the family ("Floor of the family"), which no rule of this form beats there.
//!
//! Inputs are read leniently, as the engine rules do: alpha is clamped to [0, 1] (NaN reads
//! as 0), a NaN or negative derivative term as 0. Uses: lobes (and the engines' rules).

pub mod filament;
pub mod godot;
pub mod hdrp;
pub mod hdrp_projected;
pub mod tokuyoshi19;
pub mod tokuyoshi21;
pub mod unreal;

#[cfg(test)]
mod tests;

use crate::lobes::ggx::ALPHA_MIN;
use crate::rules::engine_rules::{Param, Rule};

/// Every rule, in MATH.md's order (the order of its known values).
pub const GSAA_RULES: &[&GsaaRule] = &[
    &filament::RULE,
    &hdrp::RULE,
    &hdrp_projected::RULE,
    &godot::RULE,
    &unreal::RULE,
    &tokuyoshi19::RULE,
    &tokuyoshi21::RULE,
];

/// The rule of `id` ("gsaa-filament", ...).
pub fn gsaa_by_id(id: &str) -> Option<&'static GsaaRule> {
    GSAA_RULES.iter().copied().find(|r| r.id == id)
}

/// What a rule reads at one pixel (or one tap): the alpha the texture's rule left and the
/// pixel's normal derivatives, as one-pixel screen steps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GsaaInput {
    /// The GGX alpha after the texture's own rule (what the roughness MIP holds).
    pub alpha: f32,
    /// The texture rule under it: Some on the engines' rule methods, None elsewhere (fit,
    /// and the plain case). Only gsaa-hdrp and gsaa-hdrp-projected read it.
    pub texture: Option<TextureRule>,
    /// |dN/dx|^2 of the interpolated (geometric) normal N at the pixel's centre.
    pub dndx2: f32,
    /// |dN/dy|^2 of N.
    pub dndy2: f32,
    /// Godot's S_n = |n_r - n|^2 + |n_d - n|^2: one-pixel differences of the world shading
    /// normal after the normal map (n at this pixel's centre, n_r, n_d at its right and
    /// lower neighbours'; backward where a neighbour's centre ray misses).
    pub s_n: f32,
}

/// The texture rule under a pixel's alpha, for the rules that combine the two variances
/// under one clamp (HDRP's NormalFiltering).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TextureRule {
    /// Which engine rule made [`GsaaInput::alpha`].
    pub rule: Rule,
    /// The roughness MIP's alpha before the texture rule.
    pub alpha_mip: f32,
    /// r = min(1, |R_k n|), the mean normal's length the texture rule read.
    pub r: f32,
}

impl GsaaInput {
    /// S = |dN/dx|^2 + |dN/dy|^2, the geometric normal's spread over the pixel.
    pub fn s(&self) -> f32 {
        self.dndx2 + self.dndy2
    }
}

/// One rule: its id, its source and the engine's defaults, and the map alpha -> alpha'.
#[derive(Debug)]
pub struct GsaaRule {
    /// "gsaa-filament", ...: files, the command line and JSON.
    pub id: &'static str,
    /// Human name.
    pub name: &'static str,
    /// Citation: repository, file and lines, or the paper.
    pub source: &'static str,
    /// The rule, as its source computes it (S, S_n, v_t as above).
    pub formula: &'static str,
    /// Its constants with the engine's defaults (the ones `apply` uses).
    pub defaults: &'static [Param],
    /// The texture method it pairs with by default: its engine's texture rule, or None
    /// for fit (the Tokuyoshi rules, so that their figure is the rule's alone;
    /// [`crate::methods::gsaa_pairing`] names the method). Any pairing works.
    pub pairs_with: Option<Rule>,
    /// alpha' from the pixel's input, in [ALPHA_MIN, 1].
    pub apply: fn(&GsaaInput) -> f32,
    /// `apply` in WGSL, in the file beside the rule's Rust file (`fn gsaa_ID(g: GsaaIn)
    /// -> f32`, as [`GSAA_COMMON_WGSL`] describes it): the GPU renderer's panes on a
    /// shape.
    pub wgsl: &'static str,
}

/// The WGSL every rule's own calls and the GPU renderer composes before them: the
/// input struct and the helpers the rules share.
pub const GSAA_COMMON_WGSL: &str = include_str!("common.wgsl");

/// The family's form: alpha' = sqrt(alpha^2 + c S), without any rule's cap or saturate
/// (GGX's D stays normalised above alpha = 1), floored at [`ALPHA_MIN`]. A negative sum
/// (c < 0) reads as 0, so it gives the floor.
pub fn widened(alpha: f32, c: f32, s: f32) -> f32 {
    let a = f64::from(alpha);
    let sum = a * a + f64::from(c) * f64::from(s);
    let out = if sum > 0.0 { sum.sqrt() as f32 } else { 0.0 };
    out.max(ALPHA_MIN)
}

/// The grid's exponents: c = 2^(k/4), k = -48..=8 (2^-12 to 4), after c = 0.
const GRID_K: std::ops::RangeInclusive<i32> = -48..=8;

/// Golden-section search stops once its bracket is narrower than this fraction of the
/// bracket's upper end.
const GOLDEN_REL_TOL: f64 = 1e-4;

/// At most this many golden-section steps (the tolerance needs about 17 from a grid
/// bracket; this only guards a degenerate one).
const GOLDEN_MAX_STEPS: usize = 60;

/// The floor of the family (MATH.md, "Floor of the family"): the c that minimises
/// `err(c)`, with err the view's sum_p (m_p(c) - P_p)^2 of the method whose alpha'^2 =
/// alpha^2 + c S ([`widened`]), the texture method under it fit. Returns (c*, err(c*)).
///
/// The search: err at c = 0 and at c = 2^(k/4), k = -48..8 (58 values, 2^-12 to 4, a
/// quarter octave apart); then golden-section search in the bracket of the best grid
/// point's neighbours ([0, 2^-12] if c = 0 is best, [2^1.75, 4] if 4 is), until the
/// bracket is under 1e-4 of its upper end (about 17 steps, one err each, so about 77
/// evaluations in all). err is assumed unimodal within that bracket; whatever it does,
/// the result is the best c evaluated (grid or search), so it is never worse than the
/// grid's best. The search does not leave [0, 4]: a best c at 4 says the grid's end
/// bound it. A NaN err reads as +infinity (never chosen unless every value is NaN, when
/// c* = 0 and its err, NaN, are returned).
pub fn fit_coefficient(err: impl Fn(f32) -> f64) -> (f32, f64) {
    let score = |v: f64| if v.is_nan() { f64::INFINITY } else { v };
    let grid: Vec<f32> = std::iter::once(0.0)
        .chain(GRID_K.map(|k| 2f64.powf(f64::from(k) / 4.0) as f32))
        .collect();
    let values: Vec<f64> = grid.iter().map(|&c| err(c)).collect();
    let mut best_i = 0;
    for (i, &v) in values.iter().enumerate() {
        if score(v) < score(values[best_i]) {
            best_i = i;
        }
    }
    let mut best = (grid[best_i], values[best_i]);
    // err at c, kept as the best if it beats it.
    let consider = |c: f32, best: &mut (f32, f64)| {
        let v = err(c);
        if score(v) < score(best.1) {
            *best = (c, v);
        }
        v
    };
    let mut lo = f64::from(grid[best_i.saturating_sub(1)]);
    let mut hi = f64::from(grid[(best_i + 1).min(grid.len() - 1)]);
    // 1 / golden ratio.
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let mut x1 = hi - g * (hi - lo);
    let mut x2 = lo + g * (hi - lo);
    let mut e1 = consider(x1 as f32, &mut best);
    let mut e2 = consider(x2 as f32, &mut best);
    for _ in 0..GOLDEN_MAX_STEPS {
        if hi - lo <= GOLDEN_REL_TOL * hi {
            break;
        }
        if score(e1) <= score(e2) {
            hi = x2;
            x2 = x1;
            e2 = e1;
            x1 = hi - g * (hi - lo);
            e1 = consider(x1 as f32, &mut best);
        } else {
            lo = x1;
            x1 = x2;
            e1 = e2;
            x2 = lo + g * (hi - lo);
            e2 = consider(x2 as f32, &mut best);
        }
    }
    best
}

/// The input alpha, clamped to [0, 1] (NaN reads as 0), in f64.
fn unit_alpha(alpha: f32) -> f64 {
    if alpha.is_nan() {
        0.0
    } else {
        f64::from(alpha.clamp(0.0, 1.0))
    }
}

/// A derivative term, >= 0 (NaN and negative read as 0; +infinity stays, for the caps).
fn spread(x: f32) -> f64 {
    if x.is_nan() || x < 0.0 {
        0.0
    } else {
        f64::from(x)
    }
}

/// sat(t) = clamp(t, 0, 1).
fn sat(t: f64) -> f64 {
    t.clamp(0.0, 1.0)
}

/// alpha' floored at [`ALPHA_MIN`], as every rule ends.
fn floored(alpha: f64) -> f32 {
    (alpha as f32).max(ALPHA_MIN)
}

/// The alpha^2 + min(c S, cap) rules (filament, tokuyoshi19, tokuyoshi21): alpha' =
/// sqrt(sat(alpha^2 + min(c S, cap))), floored.
fn on_alpha2(input: &GsaaInput, c: f64, cap: f64) -> f32 {
    let a = unit_alpha(input.alpha);
    let s = spread(input.dndx2) + spread(input.dndy2);
    floored(sat(a * a + (c * s).min(cap)).sqrt())
}
