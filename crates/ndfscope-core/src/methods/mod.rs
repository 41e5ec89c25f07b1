//! The NDF methods, one .rs and one .wgsl each, and the list METHODS. Uses: error, parse, planes, pyramid, numerics, lobes, map, lighting, rules.
//!
//! The methods: per-texel parameters that filter linearly (or, for vmf, are fitted per
//! level), and their non-linear evaluation (MATH.md, "The methods").
//!
//! A method is one file in this folder with one `ENTRY`, and one line in [`METHODS`].
//! The UI, the command line, the exports and the tests iterate over [`METHODS`]: no
//! method is named anywhere else. Each method is built for a base lobe ([`base`]):
//! Blinn-Phong ([`MethodEntry::build`]) or GGX with each texel's roughness in its
//! parameters ([`MethodEntry::build_for`]).

use crate::map::NormalMap;
use crate::planes::Planes;
use crate::pyramid::{self, Footprints};
use crate::rules::engine_rules::RuleInfo;
use glam::Vec3;
use std::ops::RangeInclusive;
use std::sync::Arc;

pub mod base;
pub mod colored;
pub mod filament;
pub mod fit;
pub mod gaussian;
pub mod godot;
pub mod hdrp;
pub mod info;
pub mod lean;
pub mod lean_color;
pub mod linear;
pub mod neubelt;
#[cfg(feature = "test-method")]
pub mod probe;
pub mod rule;
pub mod sh;
pub mod sh_color;
pub mod toksvig;
pub mod unreal;
pub mod vmf;
pub mod vmf_aniso;
pub mod vmf_color;

pub use crate::lobes::{GgxLobe, PhongLobe};
pub use base::{Base, Roughness, Source};
pub use info::{ColorInfo, EnvRead, Expect, MethodInfo, TableRow, VGroove, doc_of};

/// Every method, in the order the UI and reports show them.
pub static METHODS: &[MethodEntry] = &[
    linear::ENTRY,
    toksvig::ENTRY,
    gaussian::ENTRY,
    lean::ENTRY,
    sh::ENTRY,
    vmf::ENTRY,
    vmf_aniso::ENTRY,
    filament::ENTRY,
    neubelt::ENTRY,
    hdrp::ENTRY,
    godot::ENTRY,
    unreal::ENTRY,
    fit::ENTRY,
    vmf_color::ENTRY,
    sh_color::ENTRY,
    lean_color::ENTRY,
    #[cfg(feature = "test-method")]
    probe::ENTRY,
];

/// The engines' roughness rules: each method that declares one, in [`METHODS`]' order.
pub fn engine_rules() -> impl Iterator<Item = (&'static MethodInfo, &'static RuleInfo)> {
    METHODS
        .iter()
        .filter_map(|e| e.info.rule.map(|r| (e.info, r)))
}

/// One integer setting a method reads: the command line's flag (`--` + the key with
/// `-` for `_`), the app's slider, the JSON key and the range are all made from this.
/// A change of a setting re-bakes the methods that declare it (alpha does not).
#[derive(Debug)]
pub struct Setting {
    /// JSON and persistence key, `snake_case`: "sh_order".
    pub key: &'static str,
    /// The app's label: "SH order L".
    pub label: &'static str,
    /// One line for `--help` and the app's tooltip.
    pub help: &'static str,
    pub min: usize,
    pub max: usize,
    pub default: usize,
}

impl Setting {
    /// The command-line flag without its dashes: "sh-order".
    pub fn flag(&self) -> String {
        self.key.replace('_', "-")
    }

    /// `v` clamped to the declared range.
    pub fn clamp(&self, v: usize) -> usize {
        v.clamp(self.min, self.max)
    }
}

/// Every setting of every method in [`METHODS`], in list order (a setting shared by two
/// methods appears once).
pub fn all_settings() -> Vec<&'static Setting> {
    let mut out: Vec<&'static Setting> = Vec::new();
    for e in METHODS {
        for s in e.info.settings {
            if !out.iter().any(|o| o.key == s.key) {
                out.push(s);
            }
        }
    }
    out
}

/// The values of the methods' settings, by key. A key that is absent reads as the
/// setting's default; keys no method declares are ignored (an old settings file).
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(transparent)]
pub struct MethodSettings {
    values: std::collections::BTreeMap<String, usize>,
}

impl Default for MethodSettings {
    /// Every declared setting at its default.
    fn default() -> Self {
        let mut s = MethodSettings {
            values: Default::default(),
        };
        for d in all_settings() {
            s.set(d, d.default);
        }
        s
    }
}

impl MethodSettings {
    /// The value of `s` (its default when unset), clamped to its range.
    pub fn get(&self, s: &Setting) -> usize {
        s.clamp(self.values.get(s.key).copied().unwrap_or(s.default))
    }

    pub fn set(&mut self, s: &Setting, v: usize) {
        self.values.insert(s.key.to_string(), v);
    }

    /// The defaults with `s` set to `v`.
    pub fn with(s: &Setting, v: usize) -> Self {
        let mut out = Self::default();
        out.set(s, v);
        out
    }

    /// An error naming the first value outside its setting's range.
    pub fn validate(&self) -> crate::Result<()> {
        for d in all_settings() {
            if let Some(&v) = self.values.get(d.key)
                && !(d.min..=d.max).contains(&v)
            {
                return Err(crate::Error::invalid(format!(
                    "{} {v} is out of range {}..={}",
                    d.label, d.min, d.max
                )));
            }
        }
        Ok(())
    }

    /// The values of every declared setting, by key, for reports.
    pub fn to_json_pairs(&self) -> Vec<(&'static str, usize)> {
        all_settings()
            .iter()
            .map(|d| (d.key, self.get(d)))
            .collect()
    }
}

/// What a bake depends on besides the map: the method's id and the values of the
/// settings it reads. Two methods with equal keys bake the same pyramid from one map.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct BakeKey {
    pub id: &'static str,
    pub values: Vec<usize>,
}

impl std::fmt::Display for BakeKey {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.id)?;
        for v in &self.values {
            write!(f, " {v}")?;
        }
        Ok(())
    }
}

/// One entry of the list of methods.
pub struct MethodEntry {
    pub info: &'static MethodInfo,
    pub make: fn(&MethodSettings) -> Arc<dyn Method>,
}

impl MethodEntry {
    pub fn id(&self) -> &'static str {
        self.info.id
    }

    /// The method configured by `s`, for the Blinn-Phong lobe.
    pub fn build(&self, s: &MethodSettings) -> Arc<dyn Method> {
        (self.make)(s)
    }

    /// The method configured by `s`, for the base lobe `base`.
    pub fn build_for(&self, s: &MethodSettings, base: Base) -> Arc<dyn Method> {
        (self.make)(s).with_base(base)
    }
}

/// The method with this id.
/// The method a geometric AA rule pairs with by default: the one of its engine's
/// texture rule, or fit.
pub fn gsaa_pairing(r: &crate::rules::gsaa::GsaaRule) -> &'static MethodEntry {
    METHODS
        .iter()
        .find(|e| r.pairs_with.is_some() && e.info.rule.map(|i| i.rule) == r.pairs_with)
        .unwrap_or(&fit::ENTRY)
}

pub fn by_id(id: &str) -> Option<&'static MethodEntry> {
    METHODS.iter().find(|m| m.info.id == id)
}

/// Parse a comma-separated list of ids ("all" or empty = every method).
pub fn parse_list(list: &str) -> crate::Result<Vec<&'static MethodEntry>> {
    let list = list.trim();
    if list.is_empty() || list == "all" {
        return Ok(METHODS.iter().collect());
    }
    let mut out = Vec::new();
    for id in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        match by_id(id) {
            Some(m) => {
                if !out.iter().any(|e: &&MethodEntry| e.id() == id) {
                    out.push(m)
                }
            }
            None => {
                let known: Vec<_> = METHODS.iter().map(|m| m.id()).collect();
                return Err(crate::Error::invalid(format!(
                    "unknown method '{id}' (known: {})",
                    known.join(", ")
                )));
            }
        }
    }
    Ok(out)
}

/// A named group of numbers about one texel's parameters, for the inspector and JSON.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Stat {
    pub name: String,
    pub values: Vec<f32>,
}

impl Stat {
    pub fn new(name: &str, values: Vec<f32>) -> Self {
        Stat {
            name: name.to_string(),
            values,
        }
    }
}

/// A configured method: how to encode one normal, how to build its pyramid, and an
/// evaluator for a given Blinn-Phong exponent (or, built for GGX, for the roughness its
/// parameters carry).
pub trait Method: Send + Sync {
    fn info(&self) -> &'static MethodInfo;

    /// The base lobe this method is built for (Blinn-Phong unless made by
    /// [`Method::with_base`]).
    fn base(&self) -> Base {
        match self.ggx_roughness() {
            Some(roughness) => Base::Ggx { roughness },
            None => Base::BlinnPhong,
        }
    }

    /// Built for GGX, the constant roughness of its base (None under Blinn-Phong). A
    /// method whose bake reads no setting says only this, and [`Method::base`] and
    /// [`Method::bake_key`] follow from it.
    fn ggx_roughness(&self) -> Option<f32> {
        None
    }

    /// This method, built for the base lobe `base` (itself when it already is).
    fn with_base(self: Arc<Self>, base: Base) -> Arc<dyn Method>;

    /// Parameters per texel.
    fn channels(&self) -> usize;

    /// Of [`Method::channels`], the last ones that carry colour (0 unless the method
    /// carries colour with the normals: [`MethodInfo::color`]).
    fn color_channels(&self) -> usize {
        0
    }

    /// What the bake depends on besides the map: the id and the values of the settings
    /// this method reads, in the order of `MethodInfo::settings`.
    fn bake_key(&self) -> BakeKey {
        match self.ggx_roughness() {
            Some(r) => base::ggx_key(self.info().id, Vec::new(), r),
            None => BakeKey {
                id: self.info().id,
                values: Vec::new(),
            },
        }
    }

    /// Names of the channels, for exports ("p00", "p01", ... unless a method says better).
    fn channel_names(&self) -> Vec<String> {
        (0..self.channels()).map(|i| format!("p{i:02}")).collect()
    }

    /// Level-0 parameters of one unit normal, written into `out` (`channels()` long).
    /// Built for GGX, the roughness is the base's constant.
    fn encode(&self, n: Vec3, out: &mut [f32]);

    /// Level-0 parameters of a texel of unit normal `n` and perceptual roughness `r`
    /// (read under GGX only; the default ignores it).
    fn encode_texel(&self, n: Vec3, r: f32, out: &mut [f32]) {
        let _ = r;
        self.encode(n, out)
    }

    /// Level-0 parameters of a texel of normal `n`, roughness `r` and albedo `albedo`
    /// (read by a method that carries colour; the default ignores it).
    fn encode_surface(&self, n: Vec3, r: f32, albedo: Vec3, out: &mut [f32]) {
        let _ = albedo;
        self.encode_texel(n, r, out)
    }

    /// False when a 16-bit float cannot hold its parameters (vmf-aniso's packed
    /// integers): a half-float export of its bake is refused.
    fn half_floats_hold_it(&self) -> bool {
        true
    }

    /// True when the parameters filter linearly: the pyramid is R_k of the encoding,
    /// and between texels the parameters are interpolated before evaluation. False
    /// (vmf) means blend evaluated lobes instead.
    fn linear(&self) -> bool {
        true
    }

    /// The stored levels `levels` of the pyramid, in order, clamped to 1..=the top level
    /// (level 0 is `encode` of the map, never stored); nothing else is kept. The default
    /// is R_k of the encoding, the first level of the range built straight from level 0
    /// ([`pyramid::build_range`]); a non-linear method overrides it.
    fn bake_levels(
        &self,
        src: &Source,
        footprints: &Footprints,
        levels: RangeInclusive<usize>,
        progress: &(dyn Fn(f32) + Sync),
    ) -> Vec<Planes> {
        bake_encoded(self, src, footprints, levels, progress)
    }

    /// The evaluator for Blinn-Phong exponent `alpha` (per-alpha tables are made here);
    /// built for GGX, `alpha` is unused (the roughness is in the parameters).
    fn evaluator(&self, alpha: f32) -> Box<dyn Evaluator>;
}

/// R_k of `m`'s level-0 encoding of `src` (each texel's normal, roughness and albedo),
/// levels `levels`: the bake of a method whose parameters filter linearly.
pub fn bake_encoded<M: Method + ?Sized>(
    m: &M,
    src: &Source,
    footprints: &Footprints,
    levels: RangeInclusive<usize>,
    progress: &(dyn Fn(f32) + Sync),
) -> Vec<Planes> {
    pyramid::build_range(
        footprints,
        m.channels(),
        levels,
        |x, y, out| {
            let (n, r) = src.at(x, y);
            m.encode_surface(n, r, src.albedo(x, y), out)
        },
        progress,
    )
}

/// Evaluation for one Blinn-Phong exponent. A texel's (possibly interpolated)
/// parameters `p` are first made ready by [`Evaluator::prepare`], which does the work
/// that depends on the texel alone (an eigen-system and a normalisation, exponents, a
/// normal) once, so that evaluating many directions costs only the per-direction part.
pub trait Evaluator: Send + Sync {
    /// The texel of parameters `p`, ready to evaluate in any number of directions.
    fn prepare<'a>(&'a self, p: &'a [f32]) -> Box<dyn Texel + 'a>;
    /// Numbers that describe the parameters (alpha', lobes, band energies, ...).
    fn stats(&self, p: &[f32]) -> Vec<Stat>;

    /// [`Texel::specular`] of `p` in one direction (prepare once for several).
    fn specular(&self, p: &[f32], h: Vec3) -> f32 {
        self.prepare(p).specular(h)
    }
    /// [`Texel::diffuse`] of `p` in one direction.
    fn diffuse(&self, p: &[f32], l: Vec3) -> f32 {
        self.prepare(p).diffuse(l)
    }
    /// [`Texel::ndf`] of `p` in one direction.
    fn ndf(&self, p: &[f32], n: Vec3, blur: f32) -> f32 {
        self.prepare(p).ndf(n, blur)
    }
}

/// One texel's parameters made ready by [`Evaluator::prepare`].
pub trait Texel {
    /// The filtered specular lobe f_A(h), a density over the sphere of half vectors.
    fn specular(&self, h: Vec3) -> f32;
    /// The filtered diffuse term D_A(l).
    fn diffuse(&self, l: Vec3) -> f32;
    /// The diffuse term with its colour: `albedo` (R_k albedo, filtered on its own)
    /// times D_A(l), unless the method carries colour with the normals, which then
    /// ignores `albedo` for its own.
    fn diffuse_albedo(&self, l: Vec3, albedo: Vec3) -> Vec3 {
        albedo * self.diffuse(l)
    }
    /// The method's model of the distribution of normals at direction `n`, a density
    /// per steradian, widened by an extra variance `blur` (squared radians; 0 = as is)
    /// so that a delta shows as a spot of that size on a finite grid. Work that depends
    /// on `blur` is kept for the next call with the same `blur`.
    fn ndf(&self, n: Vec3, blur: f32) -> f32;
    /// The specular lobe as a mixture of GGX lobes (axis, alpha, weight), where it is one
    /// (a GGX base lobe at one or more axes): its L2 distance to the exact footprint lobe
    /// is then computed exactly ([`crate::measure::lobe_error`]). None for other lobes.
    fn ggx_lobes(&self) -> Option<Vec<GgxLobe>> {
        None
    }
    /// The engine's texture rule that made this texel's alpha, with the alpha before it
    /// and the mean normal's length r (the engines' rule methods): what HDRP's geometric
    /// AA reads ([`crate::rules::gsaa`]). None for other methods.
    fn texture_rule(&self) -> Option<crate::rules::gsaa::TextureRule> {
        None
    }

    // Light from an environment (MATH.md, "Light from an environment"; [`crate::lighting`]).

    /// The specular lobe as a mixture of Blinn-Phong lobes, where it is one: the
    /// environment then reads it from the prefiltered environment. None for other lobes.
    fn phong_lobes(&self) -> Option<Vec<PhongLobe>> {
        None
    }
    /// The diffuse term under the clipped environment, before albedo and k_d:
    /// sum_j E'_j dOmega_j D_A(omega_j), the quadrature of the method's own D_A (exact
    /// for its model; an engine reads an irradiance map instead).
    fn env_diffuse(&self, env: &crate::lighting::Lighting) -> Vec3 {
        env.over_l(|l| self.diffuse(l))
    }
    /// The specular term under the clipped environment for the viewer `v`, before k_s:
    /// the declared Blinn-Phong or GGX lobes warped to the reflection direction and
    /// read from the prefiltered environment ([`crate::lighting::Lighting::phong`],
    /// [`crate::lighting::Lighting::ggx`]); else the quadrature of the method's own f_A
    /// over the clipped texels, sum_j E'_j dOmega_j f_A(normalize(omega_j + v)).
    fn env_specular(&self, env: &crate::lighting::Lighting, v: Vec3) -> Vec3 {
        if let Some(l) = self.phong_lobes() {
            env.phong(v, &l)
        } else if let Some(l) = self.ggx_lobes() {
            env.ggx(v, &l)
        } else {
            env.over_h(v, |h| self.specular(h))
        }
    }
    /// The diffuse term with its colour under the environment: `albedo` (R_k albedo)
    /// times [`Texel::env_diffuse`], unless the method carries colour with the normals
    /// (as [`Texel::diffuse_albedo`]).
    fn env_diffuse_albedo(&self, env: &crate::lighting::Lighting, albedo: Vec3) -> Vec3 {
        albedo * self.env_diffuse(env)
    }
    /// Radiance under the environment: k_d env_diffuse_albedo + k_s env_specular.
    fn env_radiance(
        &self,
        env: &crate::lighting::Lighting,
        v: Vec3,
        albedo: Vec3,
        kd: f32,
        ks: f32,
    ) -> Vec3 {
        let mut out = Vec3::ZERO;
        if kd != 0.0 {
            out += kd * self.env_diffuse_albedo(env, albedo);
        }
        if ks != 0.0 {
            out += ks * self.env_specular(env, v);
        }
        out
    }
}

/// A baked pyramid of one method over one map, or the part of it a view reads: level 0
/// (the encoding of `map`, never stored) and the stored levels `first..level_count()`.
pub struct Baked {
    pub method: Arc<dyn Method>,
    pub map: Arc<NormalMap>,
    /// `levels[k - first]` is level k.
    pub levels: Vec<Planes>,
    /// The lowest stored level: 1 for a whole pyramid.
    pub first: usize,
    /// Each level-0 texel's perceptual roughness, read by a method built for GGX.
    pub roughness: Roughness,
    /// The surface's albedo pyramid (level 0 is read by a method that carries colour).
    pub albedo: Option<Arc<Vec<Planes>>>,
}

impl Baked {
    /// Bake levels 1..=max_level (use `usize::MAX` for the whole pyramid).
    pub fn new(
        method: Arc<dyn Method>,
        map: Arc<NormalMap>,
        footprints: &Footprints,
        max_level: usize,
        progress: &(dyn Fn(f32) + Sync),
    ) -> Self {
        Self::with_levels(method, map, footprints, 1..=max_level, progress)
    }

    /// Bake only the levels `levels` (clamped to the pyramid; level 0 is always there).
    pub fn with_levels(
        method: Arc<dyn Method>,
        map: Arc<NormalMap>,
        footprints: &Footprints,
        levels: RangeInclusive<usize>,
        progress: &(dyn Fn(f32) + Sync),
    ) -> Self {
        let roughness = match method.base() {
            Base::Ggx { roughness } => Roughness::Constant(roughness),
            Base::BlinnPhong => Roughness::default(),
        };
        Self::with_roughness(method, map, roughness, footprints, levels, progress)
    }

    /// [`Baked::with_levels`] with each level-0 texel's roughness read from `roughness`
    /// (a method built for GGX reads it).
    pub fn with_roughness(
        method: Arc<dyn Method>,
        map: Arc<NormalMap>,
        roughness: Roughness,
        footprints: &Footprints,
        levels: RangeInclusive<usize>,
        progress: &(dyn Fn(f32) + Sync),
    ) -> Self {
        Self::of_surface(method, map, roughness, None, footprints, levels, progress)
    }

    /// [`Baked::with_roughness`] with the surface's albedo pyramid (None = albedo 1),
    /// whose level 0 a method that carries colour reads.
    pub fn of_surface(
        method: Arc<dyn Method>,
        map: Arc<NormalMap>,
        roughness: Roughness,
        albedo: Option<Arc<Vec<Planes>>>,
        footprints: &Footprints,
        levels: RangeInclusive<usize>,
        progress: &(dyn Fn(f32) + Sync),
    ) -> Self {
        let (lo, hi) = pyramid::clamp_range(map.width, map.height, levels);
        let src = Source {
            map: &map,
            roughness: &roughness,
            albedo: albedo.as_ref().map(|a| &a[0]),
        };
        let stored = if lo <= hi {
            method.bake_levels(&src, footprints, lo..=hi, progress)
        } else {
            progress(1.0);
            Vec::new()
        };
        let want = (hi + 1).saturating_sub(lo);
        assert_eq!(
            stored.len(),
            want,
            "{}: bake of levels {lo}..={hi} returned {} levels",
            method.info().id,
            stored.len()
        );
        Baked {
            method,
            map,
            levels: stored,
            first: lo.min(hi + 1),
            roughness,
            albedo,
        }
    }

    /// One past the highest level this bake covers, level 0 included (the number of
    /// levels of a whole pyramid); the levels below `first`, but 0, are not held.
    pub fn level_count(&self) -> usize {
        self.first + self.levels.len()
    }

    /// Whether level k can be read.
    pub fn holds(&self, k: usize) -> bool {
        k == 0 || (self.first..self.level_count()).contains(&k)
    }

    pub fn size(&self, k: usize) -> (usize, usize) {
        pyramid::level_size(self.map.width, self.map.height, k)
    }

    pub fn channels(&self) -> usize {
        self.method.channels()
    }

    #[cold]
    #[inline(never)]
    fn not_held(&self, k: usize) -> ! {
        panic!(
            "level {k} is not in this bake of {}: it holds level 0 and levels {}..{}",
            self.method.info().id,
            self.first,
            self.level_count()
        )
    }

    /// Stored level k (k >= 1); panics naming the levels held when it is not.
    #[inline]
    fn stored(&self, k: usize) -> &Planes {
        match k.checked_sub(self.first).and_then(|i| self.levels.get(i)) {
            Some(p) => p,
            None => self.not_held(k),
        }
    }

    /// Parameters of texel (x, y) at level k (a level this bake holds).
    #[inline]
    pub fn params(&self, k: usize, x: usize, y: usize, out: &mut [f32]) {
        if k == 0 {
            self.encode0(x, y, out)
        } else {
            out.copy_from_slice(self.stored(k).texel(x, y))
        }
    }

    /// Level k as stored planes (level 0 is encoded on demand; a level this bake holds).
    pub fn level(&self, k: usize) -> std::borrow::Cow<'_, Planes> {
        if k == 0 {
            let c = self.channels();
            std::borrow::Cow::Owned(Planes::from_fn(
                self.map.width,
                self.map.height,
                c,
                |x, y, out| self.encode0(x, y, out),
            ))
        } else {
            std::borrow::Cow::Borrowed(self.stored(k))
        }
    }

    /// Level-0 parameters of texel (x, y): its normal, roughness and albedo, encoded.
    #[inline]
    fn encode0(&self, x: usize, y: usize, out: &mut [f32]) {
        let albedo = base::albedo_of(self.albedo.as_ref().map(|a| &a[0]), x, y);
        self.method
            .encode_surface(self.map.at(x, y), self.roughness.at(x, y), albedo, out)
    }

    /// Bytes held by the stored levels.
    pub fn bytes(&self) -> usize {
        self.levels.iter().map(Planes::bytes).sum()
    }
}

/// Largest concentration used anywhere (MATH.md: the vMF cap), also the sharpest a
/// blurred delta gets when `blur` is 0.
pub const KAPPA_CAP: f32 = 1e6;

/// A unit mass at direction `mu`, widened to a vMF of variance `blur` (kappa = 1/blur,
/// capped at [`KAPPA_CAP`]): the NDF of a single normal on a finite grid.
#[inline]
pub fn blurred_delta(mu: Vec3, n: Vec3, blur: f32) -> f32 {
    let kappa = if blur > 0.0 {
        (1.0 / blur).min(KAPPA_CAP)
    } else {
        KAPPA_CAP
    };
    crate::lobes::brdf::vmf_density(mu.dot(n), kappa)
}
