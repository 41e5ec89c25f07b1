//! The panes on a shape (docs/curved.md): the orbit camera a drag turns and a scroll
//! brings closer, the texel a click inspects (the centre hit's), the line above the
//! panes in place of the plane's transport bar, and what the reference's tooltip adds
//! there: the geometric part, curvature's share of the pixel's spread.

use crate::app::jobs::data::Source;
use crate::app::panes::view::AppView;
use crate::app::settings::{ORBIT_MAX_DISTANCE, Orbit, wrap_degrees};
use ndfscope_core::lobes::Lobe;
use ndfscope_core::methods::METHODS;
use ndfscope_core::render::Prepared;
use ndfscope_core::render::curved::ShapeView;
use ndfscope_core::rules::gsaa::GsaaRule;

/// Degrees the orbit turns for a point dragged.
const DEGREES_PER_POINT: f32 = 0.4;

/// Turn the orbit by a drag (screen points: right turns the shape with the pointer, down
/// shows more of its top) and bring it closer by a scroll, the distance kept between
/// `min` (the eye outside the shape) and [`ORBIT_MAX_DISTANCE`].
pub fn orbit(o: &mut Orbit, drag: egui::Vec2, scroll: f32, min: f32) {
    o.azimuth_deg = wrap_degrees(o.azimuth_deg + drag.x * DEGREES_PER_POINT);
    o.elevation_deg = (o.elevation_deg + drag.y * DEGREES_PER_POINT).clamp(1.0, 89.0);
    if scroll != 0.0 {
        o.distance *= (-scroll * 0.003).exp();
    }
    o.distance = o.distance.clamp(min, ORBIT_MAX_DISTANCE.max(min));
}

/// The level-0 position and the level a click at image point (px, py) inspects: the
/// texel of the pixel's centre hit, wrapped, at the level of its footprint (log2 of the
/// longer of its one-pixel differences, as the plane's click takes it); None off the
/// shape.
pub fn texel_at(view: &ShapeView, p: &Prepared, px: f32, py: f32) -> Option<([f32; 2], usize)> {
    let (mw, mh) = (p.map.width, p.map.height);
    let c = view.pixel(&view.frame(), (mw, mh), px, py)?;
    let rho = c.dx.length().max(c.dy.length()).max(1e-6);
    let top = (p.level_count() - 1) as f32;
    let level = if rho.is_finite() {
        rho.log2().round().clamp(0.0, top)
    } else {
        top
    } as usize;
    Some((
        [
            c.texel.x.rem_euclid(mw as f32),
            c.texel.y.rem_euclid(mh as f32),
        ],
        level,
    ))
}

/// A relative figure as a percentage, one decimal.
fn percent(x: f64) -> String {
    format!("{:.1}%", x * 100.0)
}

/// A rule's id without its family's prefix ("tokuyoshi21"), for a pane's name.
pub fn rule_short(r: &GsaaRule) -> &'static str {
    r.id.strip_prefix("gsaa-").unwrap_or(r.id)
}

/// The line above the panes on a shape, where the plane has its transport bar.
pub fn orbit_line(ui: &mut egui::Ui, name: &str) {
    ui.horizontal_wrapped(|ui| {
        ui.label(egui::RichText::new(format!("On the {}:", name.to_lowercase())).strong());
        ui.weak("drag to turn, scroll to zoom, click to inspect a texel")
            .on_hover_text(
                "A drag over a pane turns the orbit camera about the shape, a scroll brings it \
                 closer, a click inspects the texel under the pixel's centre hit at the \
                 pixel's level. Camera paths, shadows and environment light are the plane's \
                 (View > Shape > Plane).",
            );
    });
}

/// What the reference's tooltip says on a shape: the geometric part and the edge pixels.
pub fn reference_lines(app: &AppView, ui: &mut egui::Ui) {
    let Some(v) = app.settings.shape_view() else {
        return;
    };
    let name = v.shape.info.name.to_lowercase();
    ui.label(format!(
        "On the {name} the reference's samples are rays from the eye, each shading the \
         level-0 texel under its hit in the tangent frame there, with its own view \
         direction (docs/curved.md)."
    ));
    if let Some(s) = app.shown {
        if let Some(g) = s.accum.geometric {
            ui.label(format!(
                "Geometric part (curvature's share) {}: the same samples shaded in the frame \
                 at the pixel's centre (P0) against the reference (P), debiased. No MIP \
                 sees it: the surface's own normal turns across the pixel; the geometric \
                 AA rules widen the roughness for it.",
                percent(g)
            ));
        }
        ui.weak(
            "(On a shape the horizon pixels are its edge pixels: the background, the \
             silhouettes, the poles.)",
        );
    }
}

/// What a method's tooltip says on a shape: its rule, or why it has none.
pub fn method_lines(app: &AppView, ui: &mut egui::Ui, i: usize) {
    if !app.on_shape() {
        return;
    }
    let asked = app.settings.shape.rule_id_of(METHODS[i].info.id);
    match (app.rule_of(Source::Method(i)), app.settings.gsaa_of(i)) {
        (Some(r), _) => {
            ui.label(format!(
                "Geometric AA: {} ({}), after the method's own texture rule.",
                r.name, r.formula
            ));
        }
        (None, Some(r)) => {
            ui.label(format!(
                "{} is asked for this pane but does not apply: its texels declare no GGX \
                 lobes for a rule to widen.",
                r.id
            ));
        }
        (None, None) if asked.is_some() && app.settings.shading.lobe != Lobe::Ggx => {
            ui.weak("No geometric AA under Blinn-Phong: the rules widen a GGX alpha.");
        }
        (None, None) => {
            ui.weak("No geometric AA rule on this pane (the side panel's View section).");
        }
    }
}
