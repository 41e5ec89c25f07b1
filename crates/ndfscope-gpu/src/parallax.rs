//! The parallax methods in the texel-aligned view (`View::TexelAlignedParallax`,
//! pane_parallax.wgsl): which WGSL branch draws each method of
//! `parallax::methods::PARALLAX_METHODS`, read from what the list declares (its `point`
//! and its `mask`, not its id: a function's address is not a method's identity, the
//! compiler may give one function several), what the GPU refuses ([`check`]), the level
//! heights H_k on the GPU ([`GpuHeights`]) and the pane's [`ParallaxUniforms`].
//!
//! The branches: a method that masks nothing and reads at `Point::Base` is today's
//! texel-aligned pane (`View::resolved`); at `Point::Offset`, `Point::OffsetLimited`,
//! `Point::Pom` the WGSL computes uv' as `offset::offset`, `offset::offset_limited` and
//! `offset::pom` do, per pixel in f32 (the per-view constants, u, unit v, pom's J and
//! step, in f64 here), then reads the method at level k around uv' as
//! `measure::parallax_methods::method_at` does. smith-slope (`Mask::SmithSlope` at the
//! base point) masks it by the footprint's slope moments ([`GpuSlopeMoments`],
//! pane_parallax.wgsl: `measure::parallax_masks::smith_factors` in f32, shaded as
//! `smith_at_taps`). horizon-mask (`Mask::Horizon` at the base point) reads level-k texel
//! T's level-0 texels with R_k's weights times W_x ([`GpuHorizonMask`]) as
//! `HorizonMask::image` does. A masking method away from the base point is refused, named.

use crate::desc::{Light, PaneDesc, PaneSource, Parallax};
use crate::textures::float_texture;
use crate::uniforms::ParallaxUniforms;
use glam::{DVec2, DVec3, Vec3};
use ndfscope_core::lobes::Shading;
use ndfscope_core::measure::parallax::Relief;
use ndfscope_core::measure::parallax_masks::{HorizonMask, SlopeMoments, base_variance};
use ndfscope_core::parallax::HeightField;
use ndfscope_core::parallax::Ray;
use ndfscope_core::parallax::methods::{
    Mask, PARALLAX_METHODS, ParallaxMethod, Point, parallax_by_id,
};
use ndfscope_core::parallax::offset::{self, LevelHeights};
use ndfscope_core::pyramid::Footprints;

/// The WGSL branches (pane_parallax.wgsl's `PARALLAX_*`).
pub(crate) const KIND_NONE: u32 = 0;
pub(crate) const KIND_OFFSET: u32 = 1;
pub(crate) const KIND_OFFSET_LIMITED: u32 = 2;
pub(crate) const KIND_POM: u32 = 3;
pub(crate) const KIND_SMITH_SLOPE: u32 = 4;
pub(crate) const KIND_HORIZON_MASK: u32 = 5;

/// The WGSL branch of `m`, from the point and the mask it declares; an error naming why
/// the GPU does not draw it.
pub(crate) fn kind_of(m: &ParallaxMethod) -> Result<u32, String> {
    match (m.point, m.mask) {
        (Point::Base, Mask::None) => Ok(KIND_NONE),
        (Point::Offset, Mask::None) => Ok(KIND_OFFSET),
        (Point::OffsetLimited, Mask::None) => Ok(KIND_OFFSET_LIMITED),
        (Point::Pom, Mask::None) => Ok(KIND_POM),
        (Point::Base, Mask::SmithSlope) => Ok(KIND_SMITH_SLOPE),
        (Point::Base, Mask::Horizon) => Ok(KIND_HORIZON_MASK),
        (_, Mask::SmithSlope) => Err(format!(
            "parallax method {} masks by Smith's G1 from the footprint's slope moments \
             away from the base point: the GPU draws smith-slope at the base point only \
             (measure::parallax_methods draws it on the CPU)",
            m.id
        )),
        (_, Mask::Horizon) => Err(format!(
            "parallax method {} masks the footprint's texels by the horizon map away from \
             the base point: the GPU draws horizon-mask at the base point only \
             (measure::parallax_methods draws it on the CPU)",
            m.id
        )),
    }
}

/// The WGSL branch of the method of id `id` ([`kind_of`]), or an error naming it and the
/// ids known.
pub(crate) fn kind_of_id(id: &str) -> Result<u32, String> {
    let Some(m) = parallax_by_id(id) else {
        let known: Vec<&str> = PARALLAX_METHODS.iter().map(|m| m.id).collect();
        return Err(format!(
            "unknown parallax method {id:?} (known: {})",
            known.join(", ")
        ));
    };
    kind_of(m)
}

/// Whether pane `d` with parallax `p` is drawn: a method pane lit by the shading's
/// light, from above the plane, with a parallax method the WGSL computes.
pub(crate) fn check(p: &Parallax, d: &PaneDesc) -> Result<(), String> {
    kind_of_id(p.method)?;
    if d.source == PaneSource::GroundTruth {
        return Err(
            "the truth with parallax and masking (GT*) is the CPU's (parallax::truth_level): \
             the GPU draws no ground-truth pane with a parallax method"
                .into(),
        );
    }
    if d.light != Light::Direction {
        return Err(format!(
            "parallax method {} is drawn under the shading's light only (no shadows, no \
             environment)",
            p.method
        ));
    }
    let vz = d.shading.v().z;
    if vz.is_nan() || vz <= 0.0 {
        return Err(format!(
            "parallax method {} needs a view from above the plane (v.z > 0)",
            p.method
        ));
    }
    Ok(())
}

/// The level heights on the GPU: H_k = R_k H of every level of the surface's pyramid
/// (`LevelHeights::new`), one `rgba32float` texture, H_k in x of mip k, with each
/// level's extremes.
pub(crate) struct GpuHeights {
    pub view: wgpu::TextureView,
    /// `LevelHeights::range` and `scale` per level.
    pub levels: Vec<((f64, f64), DVec2)>,
}

impl GpuHeights {
    /// The heights `field` (level 0, the surface's size) at `levels` levels.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        field: &HeightField,
        levels: usize,
    ) -> GpuHeights {
        let (w, h) = (field.width as u32, field.height as u32);
        let levels = levels.max(1);
        let tex = float_texture(
            device,
            "parallax heights",
            (w, h, 1),
            levels as u32,
            wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        );
        let mut out = Vec::with_capacity(levels);
        for k in 0..levels {
            let lh = LevelHeights::new(field, k);
            let f = &lh.field;
            let rgba: Vec<f32> = f.h.iter().flat_map(|&v| [v, 0.0, 0.0, 0.0]).collect();
            crate::textures::write_level(
                queue,
                &tex,
                k as u32,
                0,
                (f.width as u32, f.height as u32),
                &rgba,
            );
            out.push((lh.range(), lh.scale));
        }
        GpuHeights {
            view: tex.create_view(&Default::default()),
            levels: out,
        }
    }
}

/// smith-slope's slope moments on the GPU: `SlopeMoments::new(p, k)` (Bx, By, Bx^2, By^2,
/// Bx By, averaged by R_k in f32) of every level k, one two-layer `rgba32float` array,
/// mip k = level k: layer 0 (Bx, By, Bx^2, By^2), layer 1 (Bx By, 0, 0, 0).
pub(crate) struct GpuSlopeMoments {
    pub view: wgpu::TextureView,
}

impl GpuSlopeMoments {
    /// The moments of `p`'s map at `levels` levels.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        p: &ndfscope_core::render::Prepared,
        levels: usize,
    ) -> GpuSlopeMoments {
        let (w, h) = (p.map.width as u32, p.map.height as u32);
        let levels = levels.max(1);
        let tex = float_texture(
            device,
            "slope moments",
            (w, h, 2),
            levels as u32,
            wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        );
        for k in 0..levels {
            let m = SlopeMoments::new(p, k).moments;
            let size = (m.width as u32, m.height as u32);
            let first: Vec<f32> = m
                .data
                .chunks(5)
                .flat_map(|t| [t[0], t[1], t[2], t[3]])
                .collect();
            let second: Vec<f32> = m
                .data
                .chunks(5)
                .flat_map(|t| [t[4], 0.0, 0.0, 0.0])
                .collect();
            crate::textures::write_level(queue, &tex, k as u32, 0, size, &first);
            crate::textures::write_level(queue, &tex, k as u32, 1, size, &second);
        }
        GpuSlopeMoments {
            view: tex.create_view(&wgpu::TextureViewDescriptor {
                dimension: Some(wgpu::TextureViewDimension::D2Array),
                ..Default::default()
            }),
        }
    }

    /// A 1 x 1 stand-in bound where a pane reads no moments.
    pub fn dummy(device: &wgpu::Device) -> wgpu::TextureView {
        let tex = float_texture(
            device,
            "no slope moments",
            (1, 1, 2),
            1,
            wgpu::TextureUsages::TEXTURE_BINDING,
        );
        tex.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..Default::default()
        })
    }
}

/// horizon-mask's weights on the GPU: `HorizonMask::new(..).weights` (W_x = V_x(v)
/// max(0, v . n_x) / n_x.z per level-0 texel, V_x from the relief's heights as
/// `ParallaxReads::new` passes them) for one view v, in x of an `rgba32float` texture,
/// and the map's footprints (`pyramid::Footprints`: R_k's level-0 taps per axis).
pub(crate) struct GpuHorizonMask {
    pub view: wgpu::TextureView,
    /// The view the weights are for (unnormalised, as the shading's `v()` gives it).
    pub towards: Vec3,
    footprints: Footprints,
}

impl GpuHorizonMask {
    /// The weights of `p`'s level-0 texels towards `s`'s view over `relief`.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        p: &ndfscope_core::render::Prepared,
        relief: &Relief,
        s: &Shading,
    ) -> GpuHorizonMask {
        let mut heights = relief.heights.clone();
        heights.h.clone_from(&relief.field.h);
        let mask = HorizonMask::new(p, s, &heights, 0);
        let (w, h) = (p.map.width, p.map.height);
        let tex = float_texture(
            device,
            "horizon-mask weights",
            (w as u32, h as u32, 1),
            1,
            wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        );
        let rgba: Vec<f32> = mask
            .weights
            .iter()
            .flat_map(|&v| [v, 0.0, 0.0, 0.0])
            .collect();
        crate::textures::write_level(queue, &tex, 0, 0, (w as u32, h as u32), &rgba);
        GpuHorizonMask {
            view: tex.create_view(&Default::default()),
            towards: s.v(),
            footprints: Footprints::new(w, h),
        }
    }

    /// Level k's footprints packed for pane_parallax.wgsl's `horizon_taps`: a header of
    /// the offsets of the x starts, x taps, y starts, y taps, then each: starts (one per
    /// level-k column / row, and the end), taps as (level-0 index, weight's bits).
    pub fn taps(&self, k: usize) -> Vec<u32> {
        let k = k.min(self.footprints.x.len() - 1);
        let mut out = vec![0u32; 4];
        for (a, axis) in [&self.footprints.x[k], &self.footprints.y[k]]
            .into_iter()
            .enumerate()
        {
            out[2 * a] = out.len() as u32;
            out.extend_from_slice(&axis.start);
            out[2 * a + 1] = out.len() as u32;
            for (i, w) in axis.idx.iter().zip(&axis.w) {
                out.extend_from_slice(&[*i, w.to_bits()]);
            }
        }
        out
    }

    /// A 1 x 1 stand-in bound where a pane reads no weights.
    pub fn dummy(device: &wgpu::Device) -> wgpu::TextureView {
        float_texture(
            device,
            "no horizon-mask weights",
            (1, 1, 1),
            1,
            wgpu::TextureUsages::TEXTURE_BINDING,
        )
        .create_view(&Default::default())
    }
}

/// Whether parallax `p` reads horizon-mask's weights.
pub(crate) fn reads_horizon_weights(p: &Parallax) -> bool {
    kind_of_id(p.method) == Ok(KIND_HORIZON_MASK)
}

/// Whether parallax `p` reads the slope moments (smith-slope).
pub(crate) fn reads_moments(p: &Parallax) -> bool {
    kind_of_id(p.method) == Ok(KIND_SMITH_SLOPE)
}

impl ParallaxUniforms {
    /// The block of parallax `p` at level `k` of `heights` for shading `s` (its view v;
    /// smith-slope's base variance).
    ///
    /// Panics for a method [`kind_of`] refuses ([`check`] comes first).
    pub fn new(p: &Parallax, heights: &GpuHeights, k: usize, s: &Shading) -> ParallaxUniforms {
        let v = s.v();
        let kind = kind_of_id(p.method).expect("checked by PaneDesc::check");
        let ((lo, hi), scale) = heights.levels[k.min(heights.levels.len() - 1)];
        // As parallax::offset: v normalised in f64, Ray::u, pom_steps.
        let unit = DVec3::new(v.x as f64, v.y as f64, v.z as f64).normalize();
        let ray = Ray::new(DVec2::ZERO, v);
        let steps = offset::pom_steps(v, &p.settings);
        ParallaxUniforms {
            kind,
            steps: steps as u32,
            h_lo: lo as f32,
            h_hi: hi as f32,
            u: ray.u.as_vec2().to_array(),
            vxy: [unit.x as f32, -unit.y as f32],
            scale: scale.as_vec2().to_array(),
            dz: ((hi - lo) / steps as f64) as f32,
            pad0: 0,
            view: unit.as_vec3().to_array(),
            extra: base_variance(s) as f32,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use wgpu::naga;

    /// Every method of the list maps to a WGSL branch of its own (so the function
    /// pointers compare as they should); an unknown id is refused, named.
    #[test]
    fn every_parallax_method_has_a_branch_or_is_refused() {
        let mut seen = Vec::new();
        for m in PARALLAX_METHODS {
            let k = kind_of(m).unwrap_or_else(|e| panic!("{}: refused: {e}", m.id));
            assert!(k <= KIND_HORIZON_MASK, "{}: branch {k}", m.id);
            assert!(!seen.contains(&k), "{}: branch {k} taken twice", m.id);
            seen.push(k);
        }
        for (id, k) in [
            ("none", KIND_NONE),
            ("offset", KIND_OFFSET),
            ("offset-limited", KIND_OFFSET_LIMITED),
            ("pom", KIND_POM),
            ("smith-slope", KIND_SMITH_SLOPE),
            ("horizon-mask", KIND_HORIZON_MASK),
        ] {
            assert_eq!(kind_of_id(id), Ok(k), "{id}");
        }
        let e = kind_of_id("nonsense").unwrap_err();
        assert!(e.contains("nonsense"), "{e}");
    }

    /// The composed pass parses and validates for every method (as pipeline creation
    /// does), and its branch constants are the ones above.
    #[test]
    fn the_parallax_pass_validates_and_names_the_branches() {
        for e in ndfscope_core::methods::METHODS {
            let src = crate::shaders::method_source_parallax(e.info);
            let module = naga::front::wgsl::parse_str(&src)
                .unwrap_or_else(|err| panic!("{}: {}", e.id(), err.emit_to_string(&src)));
            naga::valid::Validator::new(
                naga::valid::ValidationFlags::all(),
                naga::valid::Capabilities::default(),
            )
            .validate(&module)
            .unwrap_or_else(|err| panic!("{}: {}", e.id(), err.emit_to_string(&src)));
        }
        let src = include_str!("shaders/pane_parallax.wgsl");
        for (name, k) in [
            ("PARALLAX_NONE", KIND_NONE),
            ("PARALLAX_OFFSET", KIND_OFFSET),
            ("PARALLAX_OFFSET_LIMITED", KIND_OFFSET_LIMITED),
            ("PARALLAX_POM", KIND_POM),
            ("PARALLAX_SMITH_SLOPE", KIND_SMITH_SLOPE),
            ("PARALLAX_HORIZON_MASK", KIND_HORIZON_MASK),
        ] {
            assert!(
                src.contains(&format!("const {name}: u32 = {k}u;")),
                "{name} is not {k} in pane_parallax.wgsl"
            );
        }
    }
}
