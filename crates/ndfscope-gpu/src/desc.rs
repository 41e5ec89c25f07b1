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
}
