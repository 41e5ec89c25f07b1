//! The base lobe a method is built for, and the per-texel roughness that reaches its
//! encoding (MATH.md, "GGX base lobe and roughness maps").
//!
//! Under Blinn-Phong a method's parameters hold the normals only and the exponent is the
//! evaluator's argument, as before. Under GGX each texel's perceptual roughness r (from
//! the surface's roughness map, else the shading's constant) enters the texel's
//! parameters at level 0, so that it is filtered with them (R_k, or the vmf fit) and
//! reaches the evaluator through them: the GGX variant of a method has its own
//! parameter layout (a few more channels, each method's file says which), and its
//! evaluator ignores the exponent. One method, two layouts, one list: [`super::METHODS`]
//! builds either with [`super::MethodEntry::build_for`].

use crate::lobes::ggx::alpha_from_roughness;
use crate::map::{NormalMap, RoughnessMap};
use crate::planes::Planes;
use crate::{lobes::Lobe, lobes::Shading};
use glam::Vec3;
use std::sync::Arc;

/// The base lobe a method's bake and evaluator are for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Base {
    /// Blinn-Phong: parameters of the normals only, the exponent given to the evaluator.
    BlinnPhong,
    /// GGX: each texel's perceptual roughness enters its parameters; `roughness` is the
    /// constant used where the surface has no roughness map.
    Ggx { roughness: f32 },
}

impl Base {
    /// The base lobe of a shading.
    pub fn of(s: &Shading) -> Base {
        match s.lobe {
            Lobe::BlinnPhong => Base::BlinnPhong,
            Lobe::Ggx => Base::Ggx {
                roughness: s.roughness,
            },
        }
    }

    pub fn lobe(&self) -> Lobe {
        match self {
            Base::BlinnPhong => Lobe::BlinnPhong,
            Base::Ggx { .. } => Lobe::Ggx,
        }
    }

    pub fn is_ggx(&self) -> bool {
        matches!(self, Base::Ggx { .. })
    }
}

/// Where a bake reads each level-0 texel's perceptual roughness.
#[derive(Clone, Debug)]
pub enum Roughness {
    /// The same for every texel.
    Constant(f32),
    /// The surface's roughness map (the normal map's size).
    Map(Arc<RoughnessMap>),
}

impl Default for Roughness {
    fn default() -> Self {
        Roughness::Constant(crate::lobes::DEFAULT_ROUGHNESS)
    }
}

impl Roughness {
    /// Perceptual roughness of level-0 texel (x, y).
    #[inline]
    pub fn at(&self, x: usize, y: usize) -> f32 {
        match self {
            Roughness::Constant(r) => *r,
            Roughness::Map(m) => m.at(x, y),
        }
    }

    /// GGX alpha of level-0 texel (x, y): max(r^2, 0.002).
    #[inline]
    pub fn alpha_at(&self, x: usize, y: usize) -> f32 {
        alpha_from_roughness(self.at(x, y))
    }

    /// The least and the greatest perceptual roughness of any texel (a map's non-finite
    /// values left out; (1, 0) for an empty map).
    pub fn range(&self) -> (f32, f32) {
        match self {
            Roughness::Constant(r) => (*r, *r),
            Roughness::Map(m) => m
                .texels
                .iter()
                .fold((1.0f32, 0.0f32), |(lo, hi), &r| (lo.min(r), hi.max(r))),
        }
    }

    /// The roughness of a surface's map, else the constant `r`.
    pub fn of(map: Option<&Arc<RoughnessMap>>, r: f32) -> Roughness {
        match map {
            Some(m) => Roughness::Map(m.clone()),
            None => Roughness::Constant(r),
        }
    }
}

/// What a bake reads of the surface at level 0: the normals, their roughness and their
/// albedo (read by the methods that carry colour with the normals).
#[derive(Clone, Copy)]
pub struct Source<'a> {
    pub map: &'a NormalMap,
    pub roughness: &'a Roughness,
    /// Level-0 albedo (3 channels, the map's size); None = albedo 1.
    pub albedo: Option<&'a Planes>,
}

impl Source<'_> {
    /// Normal and perceptual roughness of level-0 texel (x, y).
    #[inline]
    pub fn at(&self, x: usize, y: usize) -> (Vec3, f32) {
        (self.map.at(x, y), self.roughness.at(x, y))
    }

    /// Albedo of level-0 texel (x, y) (1 without a colour map).
    #[inline]
    pub fn albedo(&self, x: usize, y: usize) -> Vec3 {
        albedo_of(self.albedo, x, y)
    }
}

/// Albedo of texel (x, y) of a 3-channel level, 1 where there is none.
#[inline]
pub fn albedo_of(level: Option<&Planes>, x: usize, y: usize) -> Vec3 {
    match level {
        Some(p) => Vec3::from_slice(p.texel(x, y)),
        None => Vec3::ONE,
    }
}

/// The bake key of a method built for GGX: its Blinn-Phong values, then 1 and the bits
/// of the constant roughness (so that the two layouts never share a bake).
pub fn ggx_key(id: &'static str, mut values: Vec<usize>, roughness: f32) -> super::BakeKey {
    values.push(1);
    values.push(roughness.to_bits() as usize);
    super::BakeKey { id, values }
}

/// The fitted levels `lobes` (levels `levels` of `src`'s pyramid) with the footprint's
/// mean alpha^2 (R_k of each texel's alpha^2, as the linear methods filter it) appended
/// to every texel: the GGX layout of the methods that fit lobes (vmf, vmf-aniso).
pub fn with_mean_alpha2(
    lobes: Vec<Planes>,
    src: &super::Source,
    footprints: &crate::pyramid::Footprints,
    levels: std::ops::RangeInclusive<usize>,
) -> Vec<Planes> {
    let a2 = crate::pyramid::build_range(
        footprints,
        1,
        levels,
        |x, y, out| out[0] = src.roughness.alpha_at(x, y).powi(2),
        &|_| {},
    );
    lobes
        .into_iter()
        .zip(a2)
        .map(|(l, a)| {
            let c = l.channels;
            let mut out = Planes::new(l.width, l.height, c + 1);
            for ((o, t), v) in out
                .data
                .chunks_exact_mut(c + 1)
                .zip(l.data.chunks_exact(c))
                .zip(&a.data)
            {
                o[..c].copy_from_slice(t);
                o[c] = *v;
            }
            out
        })
        .collect()
}
