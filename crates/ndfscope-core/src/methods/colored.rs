//! What the methods that carry the albedo with the normals share (MATH.md, "Colour that
//! follows the normals"): each is the method it extends (its base: the same parameters,
//! the same specular lobe, the same NDF) with colour parameters appended to every texel,
//! from which it makes its own coloured diffuse term instead of R_k albedo times D_A.
//! Colour multiplies the diffuse term only, so a colour method and its base share their
//! specular term and NDF. vmf-colour and sh-colour are their base wherever the colour
//! does not follow the normals (vmf-colour's lobe colours are then all R_k albedo,
//! sh-colour's covariance series is 0); lean-colour's diffuse term integrates the cosine
//! over its Gaussian of slopes, where lean takes the mean slope's Lambert term, so it
//! differs from lean even without colour (docs/colour.md measures both).
//!
//! A part's diffuse term gets the base's texel made ready (sh-colour adds its covariance
//! series to the base's own D_A) and the filtered albedo R_k albedo.
//!
//! A colour part whose parameters filter linearly is baked with them (R_k of the level-0
//! encoding, the base's and the colour's side by side); a part fitted per level (vmf's
//! per-lobe colours) is made from the base's levels ([`ColorPart::fit_level`]).

use super::{
    BakeKey, Base, Evaluator, GgxLobe, Method, MethodInfo, PhongLobe, Source, Stat, Texel,
};
use crate::planes::Planes;
use crate::pyramid::Footprints;
use glam::Vec3;
use std::ops::RangeInclusive;
use std::sync::Arc;

/// The colour a method adds to its base's parameters.
pub trait ColorPart: Clone + Send + Sync + 'static {
    /// Floats per texel.
    fn floats(&self) -> usize;
    /// Names of its channels, for exports.
    fn channel_names(&self) -> Vec<String>;
    /// Level-0 colour parameters of a texel of unit normal `n` and albedo `albedo`.
    fn encode(&self, n: Vec3, albedo: Vec3, out: &mut [f32]);
    /// The coloured diffuse term (what multiplies k_d) towards `l`, from the base's
    /// texel made ready (`texel`, its own uncoloured terms), the base's parameters
    /// `base`, the colour parameters `color` and the filtered albedo R_k albedo
    /// (`albedo`, what the base multiplies its D_A by).
    fn diffuse(
        &self,
        texel: &dyn Texel,
        base: &[f32],
        color: &[f32],
        albedo: Vec3,
        l: Vec3,
    ) -> Vec3;
    /// Numbers that describe the colour parameters, for the inspector.
    fn stats(&self, color: &[f32]) -> Vec<Stat>;
    /// The coloured diffuse term under the clipped environment: the quadrature of
    /// [`ColorPart::diffuse`] over its texels, sum_j E'_j dOmega_j D_A(omega_j) per
    /// channel, unless the part has a closed form (sh-colour's SH product).
    fn env_diffuse(
        &self,
        texel: &dyn Texel,
        base: &[f32],
        color: &[f32],
        albedo: Vec3,
        env: &crate::lighting::Lighting,
    ) -> Vec3 {
        env.texels()
            .iter()
            .map(|t| t.power * self.diffuse(texel, base, color, albedo, t.dir))
            .sum()
    }
    /// A part fitted per level: the colour parameters of level `k` of the surface
    /// `src`, given that level of the base (`base`). None: the part filters linearly
    /// (it is R_k of [`ColorPart::encode`]).
    fn fit_level(
        &self,
        base: &Planes,
        src: &Source,
        footprints: &Footprints,
        k: usize,
    ) -> Option<Planes> {
        let _ = (base, src, footprints, k);
        None
    }
}

/// A method that carries colour: `base`'s parameters, then `part`'s.
pub struct Colored<P: ColorPart> {
    pub info: &'static MethodInfo,
    pub base: Arc<dyn Method>,
    pub part: P,
}

impl<P: ColorPart> Colored<P> {
    pub fn new(info: &'static MethodInfo, base: Arc<dyn Method>, part: P) -> Self {
        Colored { info, base, part }
    }

    fn base_channels(&self) -> usize {
        self.base.channels()
    }
}

impl<P: ColorPart> Method for Colored<P> {
    fn info(&self) -> &'static MethodInfo {
        self.info
    }
    fn base(&self) -> Base {
        self.base.base()
    }
    fn with_base(self: Arc<Self>, base: Base) -> Arc<dyn Method> {
        Arc::new(Colored {
            info: self.info,
            base: self.base.clone().with_base(base),
            part: self.part.clone(),
        })
    }
    fn channels(&self) -> usize {
        self.base_channels() + self.part.floats()
    }
    fn color_channels(&self) -> usize {
        self.part.floats()
    }
    fn bake_key(&self) -> BakeKey {
        BakeKey {
            id: self.info.id,
            values: self.base.bake_key().values,
        }
    }
    fn channel_names(&self) -> Vec<String> {
        let mut v = self.base.channel_names();
        v.extend(self.part.channel_names());
        v
    }
    fn encode(&self, n: Vec3, out: &mut [f32]) {
        let b = self.base_channels();
        self.base.encode(n, &mut out[..b]);
        self.part.encode(n, Vec3::ONE, &mut out[b..]);
    }
    fn encode_texel(&self, n: Vec3, r: f32, out: &mut [f32]) {
        self.encode_surface(n, r, Vec3::ONE, out)
    }
    fn encode_surface(&self, n: Vec3, r: f32, albedo: Vec3, out: &mut [f32]) {
        let b = self.base_channels();
        self.base.encode_texel(n, r, &mut out[..b]);
        self.part.encode(n, albedo, &mut out[b..]);
    }
    fn linear(&self) -> bool {
        self.base.linear()
    }
    fn bake_levels(
        &self,
        src: &Source,
        footprints: &Footprints,
        levels: RangeInclusive<usize>,
        progress: &(dyn Fn(f32) + Sync),
    ) -> Vec<Planes> {
        if self.base.linear() {
            return super::bake_encoded(self, src, footprints, levels, progress);
        }
        let first = *levels.start();
        let base = self.base.bake_levels(src, footprints, levels, progress);
        let (b, c) = (self.base_channels(), self.part.floats());
        base.into_iter()
            .enumerate()
            .map(|(i, lv)| {
                let k = first.max(1) + i;
                let col = self
                    .part
                    .fit_level(&lv, src, footprints, k)
                    .expect("a colour part over a non-linear base is fitted per level");
                let mut out = Planes::new(lv.width, lv.height, b + c);
                for ((o, t), q) in out
                    .data
                    .chunks_exact_mut(b + c)
                    .zip(lv.data.chunks_exact(b))
                    .zip(col.data.chunks_exact(c))
                {
                    o[..b].copy_from_slice(t);
                    o[b..].copy_from_slice(q);
                }
                out
            })
            .collect()
    }
    fn evaluator(&self, alpha: f32) -> Box<dyn Evaluator> {
        Box::new(ColoredEval {
            base: self.base.evaluator(alpha),
            channels: self.base_channels(),
            part: self.part.clone(),
        })
    }
}

struct ColoredEval<P> {
    base: Box<dyn Evaluator>,
    channels: usize,
    part: P,
}

impl<P: ColorPart> Evaluator for ColoredEval<P> {
    fn prepare<'a>(&'a self, p: &'a [f32]) -> Box<dyn Texel + 'a> {
        let (base, color) = p.split_at(self.channels);
        Box::new(ColoredTexel {
            texel: self.base.prepare(base),
            base,
            color,
            part: &self.part,
        })
    }
    fn stats(&self, p: &[f32]) -> Vec<Stat> {
        let (base, color) = p.split_at(self.channels);
        let mut v = self.base.stats(base);
        v.extend(self.part.stats(color));
        v
    }
}

struct ColoredTexel<'a, P> {
    texel: Box<dyn Texel + 'a>,
    base: &'a [f32],
    color: &'a [f32],
    part: &'a P,
}

impl<P: ColorPart> Texel for ColoredTexel<'_, P> {
    fn specular(&self, h: Vec3) -> f32 {
        self.texel.specular(h)
    }
    fn diffuse(&self, l: Vec3) -> f32 {
        self.texel.diffuse(l)
    }
    fn diffuse_albedo(&self, l: Vec3, albedo: Vec3) -> Vec3 {
        self.part
            .diffuse(self.texel.as_ref(), self.base, self.color, albedo, l)
    }
    fn ndf(&self, n: Vec3, blur: f32) -> f32 {
        self.texel.ndf(n, blur)
    }
    fn ggx_lobes(&self) -> Option<Vec<GgxLobe>> {
        self.texel.ggx_lobes()
    }
    fn phong_lobes(&self) -> Option<Vec<PhongLobe>> {
        self.texel.phong_lobes()
    }
    fn env_diffuse(&self, env: &crate::lighting::Lighting) -> Vec3 {
        self.texel.env_diffuse(env)
    }
    fn env_diffuse_albedo(&self, env: &crate::lighting::Lighting, albedo: Vec3) -> Vec3 {
        self.part
            .env_diffuse(self.texel.as_ref(), self.base, self.color, albedo, env)
    }
    fn env_specular(&self, env: &crate::lighting::Lighting, v: Vec3) -> Vec3 {
        self.texel.env_specular(env, v)
    }
}

/// Names "c00.r", "c00.g", "c00.b", ... for `n` colours.
pub fn rgb_names(prefix: &str, n: usize) -> Vec<String> {
    (0..n)
        .flat_map(|i| ["r", "g", "b"].map(|c| format!("{prefix}{i:02}.{c}")))
        .collect()
}
