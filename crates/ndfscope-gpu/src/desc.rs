//! What a pane draws: the description the app and the tests hand to
//! [`GpuRenderer::render`](crate::GpuRenderer::render). Panes only describe; the
//! renderers own the resources.

use ndfscope_core::{lobes::Shading, render::Perspective};

/// What a pane shows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PaneSource {
    /// A method, by `MethodInfo::id` (its pyramid must have been given to `set_bake`).
    Method(&'static str),
    /// The ground truth (exact in the texel-aligned view, supersampled in perspective).
    GroundTruth,
}

/// How the pane looks at the surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum View {
    /// One level-`level` texel per `zoom` screen pixels; `center` is in level-0 texel
    /// coordinates at the pane centre.
    TexelAligned {
        level: usize,
        center: glam::Vec2,
        zoom: f32,
    },
    /// The tiled plane through a pinhole camera (its size is replaced by the pane's).
    Perspective(Perspective),
}

/// How the pane is lit: as [`Prepared`](ndfscope_core::render::Prepared) says on the
/// CPU (its `shadowing` and `environment`), with the data uploaded to the renderer
/// beforehand. A pane whose data is not there is not drawn (black, `render_radiance`
/// false).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Light {
    /// The shading's light, unshadowed.
    #[default]
    Direction,
    /// The shading's light with shadows (`render::shadowed`): the ground truth shades
    /// each level-0 texel with its true visibility V_x
    /// ([`GpuRenderer::set_shadows`](crate::GpuRenderer::set_shadows)); a method's pane
    /// multiplies its shading by visibility method `vis`'s V^, at level k in the
    /// texel-aligned view, at the method's own taps in the perspective view: evaluated
    /// there by a horizon-map method's own WGSL for the pane's light from its stored
    /// values ([`GpuRenderer::set_vis_store`](crate::GpuRenderer::set_vis_store)), else
    /// read from its V^ pyramid for one light
    /// ([`GpuRenderer::set_visibility`](crate::GpuRenderer::set_visibility)).
    Shadowed { vis: &'static str },
    /// The environment of
    /// [`GpuRenderer::set_environment`](crate::GpuRenderer::set_environment) instead of
    /// the shading's light (`Prepared::lit_by`): the ground truth sums each texel's
    /// shading over the environment's texels, a method reads it its own way
    /// (`Texel::env_radiance`, as its `EnvRead` declares).
    Environment,
}

/// What colours the pane shows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Display {
    /// Tone-mapped radiance (`color::tonemap`).
    Radiance,
    /// `color::diverging` of the channel mean of (this - pane `reference`) / `scale`.
    ErrorAgainst { reference: usize, scale: f32 },
}

/// Everything one pane draws.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaneDesc {
    pub source: PaneSource,
    pub view: View,
    pub shading: Shading,
    /// Samples per pixel of the supersampled ground truth.
    pub spp: u32,
    pub seed: u32,
    pub exposure: f32,
    pub display: Display,
    pub width: u32,
    pub height: u32,
    /// How the pane is lit.
    pub light: Light,
}
