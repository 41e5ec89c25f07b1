//! A surface made ready for rendering: the map, its colour pyramid, its roughness map
//! and its footprints, and the bakes of methods over it (whole pyramids or only the
//! levels a view reads).

use crate::map::{NormalMap, RoughnessMap, Surface};
use crate::methods::{Baked, Base, Method, Roughness};
use crate::planes::Planes;
use crate::pyramid::{self, Footprints};
use crate::render::Perspective;
use crate::render::pixel_kernel;
use crate::render::shadowed::Shadowing;
use glam::Vec3;
use rayon::prelude::*;
use std::sync::Arc;

/// A surface made ready for rendering: the map, its colour pyramid and its footprints.
pub struct Prepared {
    pub map: Arc<NormalMap>,
    /// Albedo pyramid, level 0 included (R_k of the colour map); None = albedo 1.
    pub albedo: Option<Arc<Vec<Planes>>>,
    /// Level-0 perceptual roughness of the GGX lobe; None = the shading's constant.
    pub roughness: Option<Arc<RoughnessMap>>,
    pub footprints: Footprints,
    /// Shadows under the light: every reference shades a level-0 texel with its true
    /// visibility, every method's render multiplies by its visibility method's
    /// ([`crate::render::shadowed`]). None: no shadows.
    pub shadowing: Option<Arc<Shadowing>>,
    /// Light from an environment instead of the shading's direction: every reference
    /// sums each level-0 texel's shading over its texels, every method's render reads
    /// it its own way ([`crate::methods::Texel::env_radiance`]). None: one direction.
    pub environment: Option<Arc<crate::lighting::Lighting>>,
}

impl Prepared {
    pub fn new(surface: Surface) -> Self {
        let map = Arc::new(surface.normals);
        let albedo = surface.albedo.map(|c| {
            let flat: Vec<f32> = c.texels.iter().flat_map(|t| t.to_array()).collect();
            Arc::new(pyramid::pyramid(Planes {
                width: c.width,
                height: c.height,
                channels: 3,
                data: flat,
            }))
        });
        let footprints = Footprints::new(map.width, map.height);
        Prepared {
            map,
            albedo,
            roughness: surface.roughness.map(Arc::new),
            footprints,
            shadowing: None,
            environment: None,
        }
    }

    /// This surface lit by the environment `env` (see [`Prepared::environment`]),
    /// sharing the map and its pyramids' storage.
    pub fn lit_by(&self, env: Arc<crate::lighting::Lighting>) -> Prepared {
        Prepared {
            environment: Some(env),
            ..self.without_shadowing()
        }
    }

    /// This surface with shadows (see [`Prepared::shadowing`]).
    ///
    /// Panics if the truth is not of the map's size (a caller's mistake).
    pub fn with_shadowing(mut self, s: Shadowing) -> Self {
        assert_eq!(
            s.truth.len(),
            self.map.width * self.map.height,
            "V_x of the map's size"
        );
        self.shadowing = Some(Arc::new(s));
        self
    }

    /// The surface, unshadowed, sharing the map and its pyramids' storage where it can.
    pub fn without_shadowing(&self) -> Prepared {
        Prepared {
            map: self.map.clone(),
            albedo: self.albedo.clone(),
            roughness: self.roughness.clone(),
            footprints: self.footprints.clone(),
            shadowing: None,
            environment: self.environment.clone(),
        }
    }

    /// The surface without its colour (albedo 1), sharing the rest.
    pub fn uncoloured(&self) -> Prepared {
        Prepared {
            map: self.map.clone(),
            albedo: None,
            roughness: self.roughness.clone(),
            footprints: self.footprints.clone(),
            shadowing: self.shadowing.clone(),
            environment: self.environment.clone(),
        }
    }

    pub fn level_count(&self) -> usize {
        pyramid::level_count(self.map.width, self.map.height)
    }

    pub fn level_size(&self, k: usize) -> (usize, usize) {
        pyramid::level_size(self.map.width, self.map.height, k)
    }

    /// Filtered albedo of texel (x, y) at level k (1 without a colour map).
    #[inline]
    pub fn albedo_at(&self, k: usize, x: usize, y: usize) -> Vec3 {
        crate::methods::base::albedo_of(self.albedo.as_ref().map(|p| &p[k]), x, y)
    }

    /// The roughness a GGX texel reads: the roughness map, else the constant `r`.
    pub fn roughness_source(&self, r: f32) -> Roughness {
        Roughness::of(self.roughness.as_ref(), r)
    }

    /// Perceptual roughness of level-0 texel (x, y): the map's, else the constant `r`.
    #[inline]
    pub fn roughness_at(&self, x: usize, y: usize, r: f32) -> f32 {
        match &self.roughness {
            Some(m) => m.at(x, y),
            None => r,
        }
    }

    /// Bake one method's whole pyramid over this surface.
    pub fn bake(&self, method: Arc<dyn Method>, progress: &(dyn Fn(f32) + Sync)) -> Baked {
        self.bake_to(method, usize::MAX, progress)
    }

    /// Bake one method's levels 0..=max_level.
    pub fn bake_to(
        &self,
        method: Arc<dyn Method>,
        max_level: usize,
        progress: &(dyn Fn(f32) + Sync),
    ) -> Baked {
        self.bake_levels(method, 0..=max_level, progress)
    }

    /// Bake only the levels `levels` of one method (and level 0, which is never stored):
    /// what a view of those levels reads. Linear methods build the first straight from
    /// level 0, so `k..=k` holds level k alone.
    pub fn bake_levels(
        &self,
        method: Arc<dyn Method>,
        levels: std::ops::RangeInclusive<usize>,
        progress: &(dyn Fn(f32) + Sync),
    ) -> Baked {
        let roughness = match method.base() {
            Base::Ggx { roughness } => self.roughness_source(roughness),
            Base::BlinnPhong => Roughness::default(),
        };
        Baked::of_surface(
            method,
            self.map.clone(),
            roughness,
            self.albedo.clone(),
            &self.footprints,
            levels,
            progress,
        )
    }

    /// The levels [`method_perspective`] reads for this camera, from the lowest one any
    /// pixel reads (the same pixel centres, level of detail and taps) to the top (so the
    /// bake spans the whole pyramid's clamping); an empty range when no pixel sees the
    /// plane.
    pub fn perspective_levels(&self, cam: &Perspective) -> std::ops::RangeInclusive<usize> {
        let (mw, mh) = (self.map.width, self.map.height);
        let levels = self.level_count();
        let lo = (0..cam.height)
            .into_par_iter()
            .map(|py| {
                let mut lo = usize::MAX;
                for px in 0..cam.width {
                    let Some(kern) = pixel_kernel(
                        cam,
                        px as f32 + 0.5,
                        py as f32 + 0.5,
                        mw,
                        mh,
                        levels,
                        cam.aniso,
                    ) else {
                        continue;
                    };
                    lo = kern.taps.iter().fold(lo, |m, t| m.min(t.0));
                }
                lo
            })
            .min()
            .unwrap_or(usize::MAX);
        if lo == usize::MAX {
            // No level: an empty range (1..=0 on purpose).
            std::ops::RangeInclusive::new(1, 0)
        } else {
            lo..=levels - 1
        }
    }

    /// Check a level index against this surface.
    pub fn check_level(&self, k: usize) -> crate::Result<()> {
        if k >= self.level_count() {
            return Err(crate::Error::invalid(format!(
                "level {k} does not exist: a {}x{} map has levels 0..={}",
                self.map.width,
                self.map.height,
                self.level_count() - 1
            )));
        }
        Ok(())
    }
}
