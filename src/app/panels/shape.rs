//! The shape the perspective view puts the map on (docs/curved.md): the View menu's
//! Shape choice, and the side panel's settings on a shape: its orbit camera, its tiles,
//! how the rules read dN/dx, and the geometric specular AA rule of every pane or of one
//! pane (GGX only: under Blinn-Phong the choice is disabled and says why).

use crate::app::settings::{ORBIT_MAX_DISTANCE, Settings, ViewMode};
use egui::{Button, Slider};
use ndfscope_core::lobes::Lobe;
use ndfscope_core::methods::METHODS;
use ndfscope_core::render::curved::NormalDerivative;
use ndfscope_core::rules::gsaa::GSAA_RULES;
use ndfscope_core::shapes::{SHAPES, ShapeInfo, torus};

/// Why the rule choice is off under Blinn-Phong.
const GGX_ONLY: &str = "the geometric AA rules widen a GGX alpha: choose the GGX base lobe \
                        under Shading";

/// What stays on the plane, said where a shape is chosen.
pub const PLANE_ONLY: &str = "shadows, environment light and camera paths are the plane's";

/// Put the map on `info` (the plane: today's view): the perspective view, paused, its
/// orbit camera outside the shape.
pub fn choose(s: &mut Settings, info: &'static ShapeInfo) {
    s.shape.id = info.id.to_string();
    s.view = ViewMode::Perspective;
    s.motion.playing = false;
    let min = s.orbit_min_distance();
    s.shape.orbit.distance = s
        .shape
        .orbit
        .distance
        .clamp(min, ORBIT_MAX_DISTANCE.max(min));
}

/// The shape shown, as the menu marks it (the plane in the texel-aligned view too).
fn chosen(s: &Settings) -> &str {
    &s.shape.id
}

/// The View menu's Shape submenu: one item a shape.
pub fn menu(ui: &mut egui::Ui, s: &mut Settings) {
    ui.menu_button("Shape", |ui| {
        for &info in SHAPES {
            let on = s.view == ViewMode::Perspective && chosen(s) == info.id;
            if ui
                .add(Button::selectable(on, info.name))
                .on_hover_text(info.about)
                .clicked()
            {
                choose(s, info);
                ui.close();
            }
        }
        ui.separator();
        ui.weak(PLANE_ONLY);
    })
    .response
    .on_hover_text(
        "the surface of the perspective view: the plane, a sphere, a cylinder or a torus",
    );
}

/// The side panel's shape choice, and on a shape its settings (in place of the plane's
/// camera sliders).
pub fn controls(ui: &mut egui::Ui, s: &mut Settings) {
    let current = SHAPES
        .iter()
        .find(|i| i.id == chosen(s))
        .map_or("Plane", |i| i.name);
    let mut pick = None;
    egui::ComboBox::new("shape", "shape")
        .selected_text(current)
        .show_ui(ui, |ui| {
            for &info in SHAPES {
                if ui
                    .selectable_label(info.id == chosen(s), info.name)
                    .on_hover_text(info.about)
                    .clicked()
                {
                    pick = Some(info);
                }
            }
        })
        .response
        .on_hover_text("the surface the map is on (also View > Shape)");
    if let Some(info) = pick {
        choose(s, info);
    }
    if !s.on_shape() {
        return;
    }
    ui.weak(PLANE_ONLY);
    let min = s.orbit_min_distance();
    let o = &mut s.shape.orbit;
    ui.add(
        Slider::new(&mut o.distance, min..=ORBIT_MAX_DISTANCE.max(min))
            .logarithmic(true)
            .text("distance"),
    )
    .on_hover_text("from the eye to the shape's centre (scroll over a pane)");
    ui.add(Slider::new(&mut o.elevation_deg, 1.0..=89.0).text("elevation °"))
        .on_hover_text("above the shape's equator (drag a pane up or down)");
    ui.add(Slider::new(&mut o.azimuth_deg, -180.0..=180.0).text("azimuth °"))
        .on_hover_text("round the shape's axis (drag a pane sideways)");
    ui.add(Slider::new(&mut s.shape.tiles_u, 1..=16).text("tiles round"))
        .on_hover_text("the map's tiles per revolution (an integer: the seam matches)");
    if s.shape.id == torus::INFO.id {
        ui.add(Slider::new(&mut s.shape.tube, 0.05..=0.9).text("tube radius"))
            .on_hover_text("the torus's tube radius r (its major radius is 1)");
    }
    rules(ui, s);
}

/// A rule's choice: every pane's (`None`, where `inherit` is offered), no rule, or a rule.
type Choice = Option<Option<String>>;

/// The text of a choice.
fn choice_text(c: &Choice) -> &str {
    match c {
        None => "(every pane's)",
        Some(None) => "none",
        Some(Some(id)) => id,
    }
}

/// A combo of the rules (and none, and every pane's where `inherit`), labelled `label`;
/// true when `c` changed.
fn rule_combo(ui: &mut egui::Ui, salt: &str, label: &str, inherit: bool, c: &mut Choice) -> bool {
    let before = c.clone();
    egui::ComboBox::new(salt, label)
        .selected_text(choice_text(c).to_string())
        .show_ui(ui, |ui| {
            if inherit {
                ui.selectable_value(c, None, "(every pane's)");
            }
            ui.selectable_value(c, Some(None), "none");
            for r in GSAA_RULES {
                ui.selectable_value(c, Some(Some(r.id.to_string())), r.id)
                    .on_hover_text(format!("{}: {}", r.name, r.formula));
            }
        });
    *c != before
}

/// The geometric AA rule of every pane, and the panes with their own.
fn rules(ui: &mut egui::Ui, s: &mut Settings) {
    let ggx = s.shading.lobe == Lobe::Ggx;
    ui.add_enabled_ui(ggx, |ui| {
        let mut all = Some(s.shape.gsaa.clone());
        let r = ui.scope(|ui| rule_combo(ui, "gsaa all", "geometric AA", false, &mut all));
        if r.inner {
            s.shape.gsaa = all.flatten();
        }
        r.response
            .on_hover_text(
                "a geometric specular AA rule on every method pane: the GGX alpha widened \
                 from the screen derivatives of the surface normal, as its engine writes it \
                 (docs/curved.md); a method whose texels declare no GGX lobes is drawn as it \
                 is",
            )
            .on_disabled_hover_text(GGX_ONLY);
        ui.horizontal(|ui| {
            ui.label("dN/dx");
            for d in NormalDerivative::ALL {
                ui.selectable_value(&mut s.shape.dn, d, d.name())
                    .on_hover_text(match d {
                        NormalDerivative::Analytic => "the shape's own derivative (default)",
                        NormalDerivative::PixelDifference => {
                            "N's one-pixel difference at the neighbours' hits, as a GPU's ddx"
                        }
                    });
            }
        })
        .response
        .on_disabled_hover_text(GGX_ONLY);
        egui::CollapsingHeader::new("geometric AA per pane")
            .id_salt("gsaa per pane")
            .show(ui, |ui| {
                let shown: Vec<_> = METHODS.iter().filter(|e| s.is_shown(e.info.id)).collect();
                for e in shown {
                    let id = e.info.id;
                    let mut c: Choice = s
                        .shape
                        .gsaa_panes
                        .iter()
                        .find(|(m, _)| m == id)
                        .map(|(_, r)| r.clone());
                    if rule_combo(ui, &format!("gsaa {id}"), e.info.name, true, &mut c) {
                        s.shape.set_rule_of(id, c);
                    }
                }
            });
    });
    if !ggx {
        ui.weak("(geometric AA: GGX only)");
    }
}
