//! The uniform blocks, as Rust structs that mirror their WGSL structs field for field
//! (same names, same order, same types, no implicit padding on either side): the pane
//! block of the radiance passes (common.wgsl's `PaneUniforms`), the display block
//! (display.wgsl's `DisplayUniforms`), the environment's block (env.wgsl's
//! `EnvUniforms`), the visibility passes' block (vis_bindings.wgsl's `VisUniform`) and
//! the parallax block (pane_parallax.wgsl's `ParallaxUniforms`). The tests below parse the WGSL and compare names,
//! order, offsets, types and size. Flags are `u32` (WGSL has no host-shareable bool).

use crate::desc::{Display, PaneDesc, View};
use crate::pyramids::SurfaceTextures;
use ndfscope_core::render::curved::NormalDerivative;
use ndfscope_core::rules::gsaa::GSAA_RULES;
use ndfscope_core::{render::Lookup, render::Perspective, render::PixelFilter};

/// Declares a `#[repr(C)]` uniform struct and, for the layout tests, its fields as
/// (name, offset, Rust type as written).
macro_rules! uniform_struct {
    ($(#[$m:meta])* pub(crate) struct $name:ident {
        $($(#[$fm:meta])* $field:ident : $ty:ty),* $(,)?
    }) => {
        $(#[$m])*
        #[repr(C)]
        #[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
        pub(crate) struct $name {
            $($(#[$fm])* pub $field: $ty),*
        }

        #[cfg(test)]
        impl $name {
            pub(crate) const FIELDS: &'static [(&'static str, usize, &'static str)] = &[
                $((stringify!($field), std::mem::offset_of!($name, $field), stringify!($ty))),*
            ];
        }
    };
}

uniform_struct! {
    /// One pane's settings for its radiance pass (method or ground truth).
    pub(crate) struct PaneUniforms {
        /// The perspective camera (`Perspective::frame`): eye position.
        eye: [f32; 3],
        /// tan(fov_y / 2).
        tan_half_fov_y: f32,
        right: [f32; 3],
        /// Width / height of the pane.
        aspect: f32,
        up: [f32; 3],
        /// World size of one tile of the map.
        tile: f32,
        forward: [f32; 3],
        /// 0: texel-aligned view, 1: perspective.
        view_kind: u32,
        /// Unit direction to the light.
        light_dir: [f32; 3],
        /// Blinn-Phong exponent.
        alpha: f32,
        /// Unit view direction of the texel-aligned view.
        view_dir: [f32; 3],
        /// Diffuse weight.
        kd: f32,
        /// Half vector of light and view.
        half_dir: [f32; 3],
        /// Specular weight.
        ks: f32,
        /// Texel-aligned view: level-k texel coordinates of the pane centre.
        center: [f32; 2],
        /// Texel-aligned view: screen pixels per texel.
        zoom: f32,
        /// Texel-aligned view: the level shown.
        level: u32,
        pane_size: [u32; 2],
        /// Level-0 map size.
        map_size: [u32; 2],
        /// Levels of the pyramid shown.
        levels: u32,
        /// Channels of the method's parameters (3 for the ground truth).
        channels: u32,
        /// Array layers of the parameter texture, channels / 4 rounded up.
        layers: u32,
        /// The parameters filter linearly: interpolate them, then evaluate once.
        linear_params: u32,
        /// An albedo map is bound (else albedo 1).
        has_albedo: u32,
        /// Supersampled ground truth: samples per pixel, at least 1.
        spp: u32,
        seed: u32,
        /// Row stride of the N-rooks pattern, coprime to spp.
        lattice_stride: u32,
        /// Anisotropic filtering: the most probes per pixel (Perspective::aniso).
        max_aniso: u32,
        /// The base lobe: 0 Blinn-Phong, 1 GGX (scene::Lobe).
        lobe: u32,
        /// GGX: the constant perceptual roughness where the surface has no roughness map.
        roughness: f32,
        /// Of `channels`, the last ones that carry colour (a method that carries colour
        /// with the normals, `Method::color_channels`); the method's WGSL reads its
        /// base's layout from the others.
        color_channels: u32,
        /// The methods' lookup (scene::Lookup): 0 probes, 1 EWA, 2 the sampler's own
        /// filtering.
        lookup: u32,
        /// The reference's pixel filter (scene::PixelFilter): 0 box, 1 Gaussian.
        pixel_filter: u32,
        /// A method pane shadowed by a horizon-map method's own `vis_eval`
        /// (pane_vis_eval.wgsl, src/vis_store.rs): the light's elevation and fractional
        /// azimuth index (`vis::light_index` of the method's settings); 0 otherwise.
        vis_elevation: f32,
        vis_azimuth: f32,
        /// A shape view (pane_shape.wgsl): level-0 texels per unit of (u, v),
        /// `Shape::texels_per_uv`.
        shape_per_uv: [f32; 2],
        /// The shape, its index in `shapes::SHAPES` (the plane's: the perspective pane of
        /// the plane, pane_plane.wgsl).
        shape: u32,
        /// Its settings: radius (the torus's R), the cylinder's height, the torus's tube.
        shape_radius: f32,
        shape_height: f32,
        shape_tube: f32,
        /// The geometric specular AA rule on the pane's GGX lobes: 0 none, else its index
        /// in `rules::gsaa::GSAA_RULES` plus 1.
        gsaa: u32,
        /// How its dN/dx is taken (`render::curved::NormalDerivative`): 0 analytic, 1
        /// one-pixel differences of N at the neighbours' hits.
        gsaa_dn: u32,
    }
}

/// The index of `shape` in `shapes::SHAPES`.
pub(crate) fn shape_index(shape: &ndfscope_core::shapes::Shape) -> Option<u32> {
    ndfscope_core::shapes::SHAPES
        .iter()
        .position(|s| std::ptr::eq(*s, shape.info))
        .map(|i| i as u32)
}

uniform_struct! {
    /// One pane's display pass: radiance to display colours.
    pub(crate) struct DisplayUniforms {
        /// Exposure in stops, before Reinhard.
        exposure: f32,
        /// The error display's scale (an error of `error_scale` is full colour).
        error_scale: f32,
        /// 0: tone-mapped radiance, 1: error against the reference pane.
        show_error: u32,
        /// The target is an sRGB format (the hardware encodes).
        srgb_target: u32,
    }
}

/// What the pane's radiance pass reads: the levels and channels of the pyramid it
/// shows, and whether its parameters filter linearly.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SourceShape {
    pub levels: usize,
    pub channels: usize,
    /// Of `channels`, the colour ones (`Method::color_channels`).
    pub color_channels: usize,
    pub linear: bool,
}

impl PaneUniforms {
    /// The block of pane `desc` on surface `s`, showing a pyramid of shape `src`.
    pub fn new(desc: &PaneDesc, s: &SurfaceTextures, src: SourceShape) -> PaneUniforms {
        let sh = &desc.shading;
        let (l, v, h) = (sh.l(), sh.v(), sh.h());
        let spp = desc.spp.max(1);
        let mut u = PaneUniforms {
            light_dir: l.to_array(),
            alpha: sh.alpha,
            view_dir: v.to_array(),
            kd: sh.kd,
            half_dir: h.to_array(),
            ks: sh.ks,
            pane_size: [desc.width, desc.height],
            map_size: [s.map_w, s.map_h],
            levels: src.levels as u32,
            channels: src.channels as u32,
            color_channels: src.color_channels as u32,
            layers: src.channels.div_ceil(4) as u32,
            linear_params: src.linear as u32,
            has_albedo: s.has_albedo as u32,
            spp,
            seed: desc.seed,
            lattice_stride: crate::renderers::ground_truth::lattice_stride(spp),
            lobe: (sh.lobe == ndfscope_core::lobes::Lobe::Ggx) as u32,
            roughness: sh.roughness,
            ..Default::default()
        };
        match desc.view.clone() {
            View::TexelAligned {
                level,
                center,
                zoom,
            }
            | View::TexelAlignedParallax {
                level,
                center,
                zoom,
                ..
            } => {
                let k = level.min(src.levels.saturating_sub(1));
                let (kw, kh) =
                    ndfscope_core::pyramid::level_size(s.map_w as usize, s.map_h as usize, k);
                u.view_kind = 0;
                u.level = k as u32;
                u.center = [
                    center.x * kw as f32 / s.map_w as f32,
                    center.y * kh as f32 / s.map_h as f32,
                ];
                u.zoom = if zoom > 0.0 { zoom } else { 1.0 };
            }
            View::Perspective(cam) => u.perspective(desc, cam),
            View::Shape { view, gsaa } => {
                u.perspective(desc, view.cam);
                let sh = &view.shape;
                u.tile = sh.tile;
                u.gsaa = gsaa
                    .and_then(|id| GSAA_RULES.iter().position(|r| r.id == id))
                    .map_or(0, |i| i as u32 + 1);
                let per_uv = sh.texels_per_uv(s.map_w as usize, s.map_h as usize);
                u.shape_per_uv = per_uv.to_array();
                u.shape = shape_index(sh).unwrap_or(0);
                u.shape_radius = sh.radius;
                u.shape_height = sh.height;
                u.shape_tube = sh.tube;
                u.gsaa_dn = match view.dn {
                    NormalDerivative::Analytic => 0,
                    NormalDerivative::PixelDifference => 1,
                };
            }
        }
        u
    }

    /// The perspective camera `cam` of pane `desc` (its size the pane's).
    fn perspective(&mut self, desc: &PaneDesc, cam: Perspective) {
        let mut cam = cam;
        cam.width = desc.width as usize;
        cam.height = desc.height as usize;
        let (eye, right, up, forward) = cam.frame();
        self.view_kind = 1;
        self.level = 0;
        self.eye = eye.to_array();
        self.right = right.to_array();
        self.up = up.to_array();
        self.forward = forward.to_array();
        self.tan_half_fov_y = (cam.fov_y_deg.to_radians() * 0.5).tan();
        self.aspect = cam.width as f32 / cam.height as f32;
        self.tile = cam.tile;
        self.max_aniso = cam.aniso.max(1);
        self.lookup = match cam.lookup {
            Lookup::Probes => 0,
            Lookup::Ewa => 1,
            Lookup::Hardware => 2,
        };
        self.pixel_filter = match cam.pixel_filter {
            PixelFilter::Box => 0,
            PixelFilter::Gaussian => 1,
        };
    }
}

uniform_struct! {
    /// A visibility pass's settings (src/vis.rs).
    pub(crate) struct VisUniform {
        /// Floats a stored texel holds.
        floats: u32,
        /// K, the horizon maps' azimuths.
        azimuths: u32,
        /// E, horizon-table's thresholds.
        thresholds: u32,
        /// Texels in the batch.
        count: u32,
        /// esm's c.
        esm_c: f32,
        /// vsm's light-bleeding reduction.
        vsm_bleeding: f32,
        pad0: u32,
        pad1: u32,
    }
}

uniform_struct! {
    /// A texel-aligned pane's parallax (pane_parallax.wgsl, src/parallax.rs): what the
    /// parallax method reads besides the level's heights, computed on the CPU in f64 as
    /// `parallax::offset` computes it.
    pub(crate) struct ParallaxUniforms {
        /// The method's WGSL branch (`parallax::KIND_*`).
        kind: u32,
        /// pom's J (`offset::pom_steps`).
        steps: u32,
        /// H_lo, H_hi of the heights read (`LevelHeights::range`).
        h_lo: f32,
        h_hi: f32,
        /// u = v.xy / v.z on the image (`Ray::u`).
        u: [f32; 2],
        /// Unit v's (v.x, -v.y): offset-limited's shift per unit height.
        vxy: [f32; 2],
        /// (W_k / W, H_k / H): level-k texels per level-0 texel (`LevelHeights::scale`).
        scale: [f32; 2],
        /// pom's step in height, (H_hi - H_lo) / J.
        dz: f32,
        pad0: u32,
        /// smith-slope: unit v in the tangent frame (x right, y up; normalised in f64 as
        /// `ViewMasking::new` does).
        view: [f32; 3],
        /// smith-slope: lean's base variance e (`parallax_masks::base_variance`).
        extra: f32,
    }
}

uniform_struct! {
    /// An environment's sizes (src/env.rs).
    pub(crate) struct EnvUniforms {
        /// The clipped texels with non-zero power.
        texels: u32,
        /// The prefilter ladder's levels (E' itself after them).
        levels: u32,
        /// The top level's kappa.
        top_kappa: f32,
        pad0: u32,
    }
}

uniform_struct! {
    /// One pass of a pane lit by an environment (src/lights.rs): its chunk of the
    /// environment's texels.
    pub(crate) struct EnvPass {
        /// The texels of this pass: first .. end.
        first: u32,
        end: u32,
        /// The pass's index.
        chunk: u32,
        /// The last pass writes the radiance.
        last: u32,
    }
}

impl DisplayUniforms {
    /// The display block of pane `desc` drawn into an sRGB target or not.
    pub fn new(desc: &PaneDesc, srgb_target: bool) -> DisplayUniforms {
        let (show_error, error_scale) = match desc.display {
            Display::Radiance => (0, 0.0),
            Display::ErrorAgainst { scale, .. } => (1, scale),
        };
        DisplayUniforms {
            exposure: desc.exposure,
            error_scale,
            show_error,
            srgb_target: srgb_target as u32,
        }
    }
}

#[cfg(test)]
mod layout_tests;
