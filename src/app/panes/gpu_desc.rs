//! What a GPU pane draws: the renderer's description of a pane (its view, source,
//! shading, size and, in the texel-aligned view, the parallax method it is read under)
//! from the settings, and the paint callback that hands it to the renderer. A part of
//! panes/mod.rs (the grid), in a file of its own.

use super::view::{AppView, fit};
use super::{ViewMode, pane_parallax, play_reference};
use crate::app::jobs::data::Source;
use crate::app::settings::Settings;
use egui::Rect;
use ndfscope_core::parallax::methods::ParallaxMethod;

/// A pane as a paint callback of the GPU renderer.
pub(super) fn gpu_pane(app: &AppView, painter: &egui::Painter, rect: Rect, src: Source, ppp: f32) {
    use crate::app::panes::gpu as g;
    let peak = app.rendered.as_ref().map(|r| r.peak).unwrap_or(1.0);
    let parallax = pane_parallax(app, src);
    let (desc, target) = gpu_desc_under(app.settings, app.center(), src, rect, ppp, peak, parallax);
    painter.add(egui_wgpu::Callback::new_paint_callback(
        target,
        g::PaneCallback {
            index: g::pane_index(src),
            desc,
        },
    ));
}

/// What a GPU pane draws in `rect` (`center`: the texel-aligned view's centre, `peak`:
/// the reference's, for the heatmaps), and where. In the perspective view every pane
/// takes the camera of the path's current frame; while it plays, the reference pane is
/// supersampled with the play's samples a frame, fresh in every frame.
#[cfg(test)]
pub fn gpu_desc(
    s: &Settings,
    center: [f32; 2],
    src: Source,
    rect: Rect,
    ppp: f32,
    peak: f32,
) -> (ndfscope_gpu::PaneDesc, Rect) {
    gpu_desc_under(s, center, src, rect, ppp, peak, None)
}

/// [`gpu_desc`] with the texel-aligned view read under parallax method `parallax` (None:
/// `none`, today's pane); a pane the GPU would refuse under it (`PaneDesc::check`) is
/// today's.
fn gpu_desc_under(
    s: &Settings,
    center: [f32; 2],
    src: Source,
    rect: Rect,
    ppp: f32,
    peak: f32,
    parallax: Option<&'static ParallaxMethod>,
) -> (ndfscope_gpu::PaneDesc, Rect) {
    use crate::app::panes::gpu as g;
    let (view, target) = match s.view {
        ViewMode::TexelAligned => (
            ndfscope_gpu::View::TexelAligned {
                level: s.level,
                center: glam::Vec2::from(center),
                zoom: s.zoom,
            },
            rect,
        ),
        ViewMode::Perspective => {
            // The render camera's shape; the GPU renders it at the pane's pixels.
            let target = fit(rect, &s.render_camera());
            (ndfscope_gpu::View::Perspective(s.frame_camera()), target)
        }
    };
    let (spp, seed) = match play_reference(s) {
        Some((spp, seed)) => (spp, seed as u32),
        None => (s.spp, 0x5eed),
    };
    let heat = s.heatmap && src != Source::GroundTruth;
    let desc = ndfscope_gpu::PaneDesc {
        source: g::source_of(src),
        view,
        shading: s.shading,
        spp,
        seed,
        exposure: s.exposure,
        display: g::display(heat, s.heat_scale, peak),
        width: (target.width() * ppp).round().max(1.0) as u32,
        height: (target.height() * ppp).round().max(1.0) as u32,
        light: ndfscope_gpu::Light::Direction,
    };
    if let (
        Some(p),
        ndfscope_gpu::View::TexelAligned {
            level,
            center,
            zoom,
        },
    ) = (parallax, &desc.view)
    {
        let under = ndfscope_gpu::PaneDesc {
            view: ndfscope_gpu::View::TexelAlignedParallax {
                level: *level,
                center: *center,
                zoom: *zoom,
                parallax: ndfscope_gpu::Parallax::new(p.id),
            },
            ..desc.clone()
        };
        if under.check().is_ok() {
            return (under, target);
        }
    }
    (desc, target)
}
