//! The parallax methods in the texel-aligned view (`View::TexelAlignedParallax`,
//! pane_parallax.wgsl): which WGSL branch draws each method of
//! `parallax::methods::PARALLAX_METHODS`, read from what the list declares (its `uv` and
//! its `mask`, not its id), what the GPU refuses ([`check`]), the level heights H_k on
//! the GPU ([`GpuHeights`]) and the pane's [`ParallaxUniforms`].
//!
//! The branches: a method that masks nothing and reads at `offset::none` (the base
//! point) is today's texel-aligned pane (`View::resolved`); at `offset::offset`,
//! `offset::offset_limited`, `offset::pom` the WGSL computes uv' as those functions do,
//! per pixel in f32 (the per-view constants, u, unit v, pom's J and step, in f64 here),
//! then reads the method at level k around uv' as `measure::parallax_methods::method_at`
//! does. A masking method (smith-slope, horizon-mask) or another `uv` is refused, named.

use crate::desc::{Light, PaneDesc, PaneSource, Parallax};
use crate::textures::float_texture;
use crate::uniforms::ParallaxUniforms;
use glam::{DVec2, DVec3, Vec3};
use ndfscope_core::parallax::HeightField;
use ndfscope_core::parallax::Ray;
use ndfscope_core::parallax::methods::{Mask, PARALLAX_METHODS, ParallaxMethod, parallax_by_id};
use ndfscope_core::parallax::offset::{self, LevelHeights, ParallaxSettings};

/// The WGSL branches (pane_parallax.wgsl's `PARALLAX_*`).
pub(crate) const KIND_NONE: u32 = 0;
pub(crate) const KIND_OFFSET: u32 = 1;
pub(crate) const KIND_OFFSET_LIMITED: u32 = 2;
pub(crate) const KIND_POM: u32 = 3;

/// A parallax method's `uv`.
type UvFn = fn(&LevelHeights, DVec2, Vec3, &ParallaxSettings) -> DVec2;

/// The WGSL branch of `m`, from its `uv` and `mask`; an error naming why the GPU does
/// not draw it.
pub(crate) fn kind_of(m: &ParallaxMethod) -> Result<u32, String> {
    match m.mask {
        Mask::None => {}
        Mask::SmithSlope => {
            return Err(format!(
                "parallax method {} masks by Smith's G1 from the footprint's slope moments: \
                 the GPU does not draw it (measure::parallax_methods draws it on the CPU)",
                m.id
            ));
        }
        Mask::Horizon => {
            return Err(format!(
                "parallax method {} masks the footprint's texels by the horizon map: the GPU \
                 does not draw it (measure::parallax_methods draws it on the CPU)",
                m.id
            ));
        }
    }
    let branches: [(UvFn, u32); 4] = [
        (offset::none, KIND_NONE),
        (offset::offset, KIND_OFFSET),
        (offset::offset_limited, KIND_OFFSET_LIMITED),
        (offset::pom, KIND_POM),
    ];
    branches
        .iter()
        .find(|(f, _)| std::ptr::fn_addr_eq(*f, m.uv))
        .map(|(_, k)| *k)
        .ok_or_else(|| {
            format!(
                "parallax method {} reads at a point pane_parallax.wgsl does not compute \
                 (its uv is none of offset::none, offset, offset_limited, pom)",
                m.id
            )
        })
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

impl ParallaxUniforms {
    /// The block of parallax `p` at level `k` of `heights` towards the viewer `v`.
    ///
    /// Panics for a method [`kind_of`] refuses ([`check`] comes first).
    pub fn new(p: &Parallax, heights: &GpuHeights, k: usize, v: Vec3) -> ParallaxUniforms {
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
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use wgpu::naga;

    /// Every method of the list maps to a WGSL branch or is refused with an error naming
    /// it; the point methods map to distinct branches (so the function pointers compare
    /// as they should), and the masking methods are refused.
    #[test]
    fn every_parallax_method_has_a_branch_or_is_refused() {
        let mut seen = Vec::new();
        for m in PARALLAX_METHODS {
            match kind_of(m) {
                Ok(k) => {
                    assert!(k <= KIND_POM, "{}: branch {k}", m.id);
                    assert!(!seen.contains(&k), "{}: branch {k} taken twice", m.id);
                    seen.push(k);
                }
                Err(e) => {
                    assert!(
                        e.contains(m.id),
                        "{}: the error does not name it: {e}",
                        m.id
                    );
                    assert_ne!(m.mask, Mask::None, "{}: a point method refused: {e}", m.id);
                }
            }
        }
        for (id, k) in [
            ("none", KIND_NONE),
            ("offset", KIND_OFFSET),
            ("offset-limited", KIND_OFFSET_LIMITED),
            ("pom", KIND_POM),
        ] {
            assert_eq!(kind_of_id(id), Ok(k), "{id}");
        }
        for id in ["smith-slope", "horizon-mask", "nonsense"] {
            let e = kind_of_id(id).unwrap_err();
            assert!(e.contains(id), "{e}");
        }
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
        ] {
            assert!(
                src.contains(&format!("const {name}: u32 = {k}u;")),
                "{name} is not {k} in pane_parallax.wgsl"
            );
        }
    }
}
