//! What a method declares about itself: its id, name, teaching text, WGSL, settings,
//! colour, engine rule, row of the methods table, how it reads an environment, and what
//! the shared tests expect of it ([`MethodInfo`]). The list that registers the methods is
//! [`super::METHODS`].

use super::{METHODS, Setting};
use crate::rules::engine_rules::RuleInfo;

/// What the shared tests hold a method to (tests/ read this instead of matching ids).
#[derive(Clone, Copy, Debug)]
pub struct Expect {
    /// Equal to the exact ground truth at level 0 (up to f32 rounding).
    pub exact_at_level0: bool,
    /// The specular lobe as evaluated is a density (integral 1 over the sphere); false
    /// for sh, whose clamp to >= 0 adds back the ringing's negative area (it integrates
    /// to 1 before the clamp).
    pub lobe_is_density: bool,
    /// Its specular lobe over a symmetric V-groove of two facets.
    pub vgroove: VGroove,
    /// It filters the distribution of normals: at a distance on a bumpy map it is closer
    /// to the ground truth than averaged normals (false for averaged normals themselves).
    pub filters_the_ndf: bool,
}

/// What a method makes of a V-groove (two facets, half the weight each).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VGroove {
    /// One peak between the facets, where the ground truth is dark.
    OnePeakBetween,
    /// One peak between the facets, elongated across the groove.
    ElongatedAcross,
    /// Two equal peaks at the facets, as the ground truth.
    TwoPeaks,
    /// Whatever the lobe, it is symmetric (the order cannot resolve it).
    Symmetric,
}

/// What a method is, for lists, labels and teaching text.
#[derive(Debug)]
pub struct MethodInfo {
    /// Short id used in files, the command line and JSON: "linear", "sh", ...
    pub id: &'static str,
    /// Human name: "Spherical harmonics (Han et al. 2007)".
    pub name: &'static str,
    /// The method's source file; its leading `//!` lines are the user documentation.
    pub source: &'static str,
    /// The method's WGSL (its file beside the Rust file): `const MAX_LAYERS`,
    /// `fn method_specular(p, h)`, `fn method_diffuse(p, l)`, on the shared code of the
    /// GPU renderer (ndfscope-gpu's common.wgsl); under an environment, as `env` says:
    /// `fn method_lobe_count(p)` and `fn method_lobe(p, j) -> EnvLobe` (Lobes), or
    /// `fn method_specular_unclamped(p, h)` and `fn method_env_diffuse(p)` (ShProduct).
    pub wgsl: &'static str,
    /// The settings it reads (its bake depends on them).
    pub settings: &'static [&'static Setting],
    /// Whether the app shows its pane when it starts.
    pub default_pane: bool,
    /// Some: it carries the albedo with the normals (MATH.md, "Colour that follows the
    /// normals"); None: the albedo is filtered on its own (R_k albedo).
    pub color: Option<ColorInfo>,
    /// What the tests hold it to.
    pub expect: Expect,
    /// Some: it is an engine's roughness rule (its source, formula and defaults), which the
    /// engine export offers by the method's id.
    pub rule: Option<&'static RuleInfo>,
    /// Its row of the methods table (README.md and docs/guide.md, made by `ndfscope info
    /// --list --markdown`).
    pub table: TableRow,
    /// How it reads light from an environment (MATH.md, "Light from an environment").
    pub env: EnvRead,
}

/// A method's row of the methods table, in plain text.
#[derive(Clone, Copy, Debug)]
pub struct TableRow {
    /// What a texel stores, with the float count.
    pub stores: &'static str,
    pub right: &'static str,
    pub wrong: &'static str,
}

/// How a method reads an environment: what [`super::Texel::env_specular`] does with its texel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EnvRead {
    /// One or more Blinn-Phong or GGX lobes, each moved to the reflection direction and
    /// read from the environment prefiltered at its concentration.
    Lobes,
    /// Its SH coefficients multiplied with the environment's (Han et al. 2007).
    ShProduct,
    /// No one-lookup form: its own lobe summed over the environment's texels.
    Quadrature,
}

impl EnvRead {
    pub const ALL: [EnvRead; 3] = [EnvRead::Lobes, EnvRead::ShProduct, EnvRead::Quadrature];

    /// What it does, for the Environment window and report.json.
    pub fn describe(self) -> &'static str {
        match self {
            EnvRead::Lobes => {
                "Blinn-Phong or GGX lobes moved to the reflection direction and read from the \
                 environment prefiltered at their concentration"
            }
            EnvRead::ShProduct => "SH inner products with the environment's coefficients",
            EnvRead::Quadrature => "quadrature of their own lobe over the environment",
        }
    }

    /// The ids of the methods that read an environment this way, in METHODS' order.
    pub fn ids(self) -> Vec<&'static str> {
        METHODS
            .iter()
            .filter(|e| e.info.env == self)
            .map(|e| e.info.id)
            .collect()
    }
}

/// What a method that carries colour with the normals declares.
#[derive(Clone, Copy, Debug)]
pub struct ColorInfo {
    /// The method it extends, which filters the albedo on its own: the same specular
    /// term, so the two differ by the colour alone.
    pub base: &'static MethodInfo,
    /// How it keeps the colour, for the Colour window: "per lobe", ...
    pub carries: &'static str,
    /// Floats its colour adds per texel (at its default settings).
    pub floats: usize,
    /// Equal to the coupled ground truth's diffuse term at level 0 (up to f32 rounding
    /// and the vMF cap).
    pub exact_at_level0: bool,
    /// Closer to the coupled ground truth than its base at every level above 0 where
    /// colour follows the relief (the builtin tiles' dark grout on the grooves' walls);
    /// false: it may do no better than its base there.
    pub below_base: bool,
}

impl MethodInfo {
    /// The teaching text: the `//!` header of the method's own file (one source).
    pub fn doc(&self) -> String {
        doc_of(self.source)
    }
}

/// The leading `//!` lines of a Rust source file, without the markers.
pub fn doc_of(source: &str) -> String {
    let mut out = String::new();
    for line in source.lines() {
        let t = line.trim_start();
        if let Some(rest) = t.strip_prefix("//!") {
            out.push_str(rest.strip_prefix(' ').unwrap_or(rest));
            out.push('\n');
        } else if !t.is_empty() {
            break;
        }
    }
    out.trim_end().to_string()
}
