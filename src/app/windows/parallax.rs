//! The Parallax window (MATH.md, "Parallax and masking towards the viewer"): the
//! elevations of the viewer and of the light and the relief factor; the heights and
//! the truth's split at the panes' level (the base-plane floor, where, which, the seen
//! area); a table of every pane's method read under every parallax method against the
//! truth with parallax GT*_k, beside today's figure (none vs GT) and each parallax
//! method's coordinate error; and GT_k, GT*_k and a method under `none` and under a
//! chosen parallax method as pictures. The job is jobs/parallax.rs's.

use crate::app::jobs::parallax::{ParallaxOutcome, ParallaxState};
use crate::app::widgets::budget;
use crate::app::widgets::pictures::{Picture, auto_exposure};
use egui::RichText;
use ndfscope_core::lobes::Shading;
use ndfscope_core::methods::METHODS;

/// What the floor means (MATH.md, "The split").
pub const FLOOR: &str = "the error of exact shading at the base points, which no method \
shading the base footprint with base-area weights removes";

const FLOOR_MORE: &str = "GT_k is exact shading at the base points: every texel under the \
pixel's base-plane footprint with its own normal, weighted by its base area. GT*_k is the \
truth with relief: each ray from the eye shades the texel it meets, so it reaches texels \
away from the footprint (parallax) and never a hidden one (masking). The floor is the \
error of the best answer of today's class, not a bound: a method erring the other way \
can fall below it.";

const CELLS: &str = "Each cell: rel. RMSE of the pane's method, read as the parallax \
method says (its NDF at the texture point uv', its kernel moved by uv' - y; its normals \
weighted by what the viewer sees, where the method masks), against GT*_k (the truth with \
parallax and masking). none vs GT: the method as today against today's \
truth GT_k, the pane's own figure. Coordinate error: RMS over the level's texels of \
|uv' - (y + o_T)|, o_T the truth's mean landing shift, in level-0 texels.";

/// The lowest and highest elevation the sliders sweep, degrees.
pub const ELEVATIONS: std::ops::RangeInclusive<f32> = 5.0..=89.0;

/// Direction `d` at elevation `e` degrees, keeping its azimuth (straight up: azimuth 0).
pub fn with_elevation(d: glam::Vec3, e: f32) -> glam::Vec3 {
    let phi = if d.x == 0.0 && d.y == 0.0 {
        0.0
    } else {
        d.y.atan2(d.x)
    };
    let e = e.to_radians();
    glam::Vec3::new(e.cos() * phi.cos(), e.cos() * phi.sin(), e.sin())
}

/// The elevation of direction `d`, degrees.
pub fn elevation(d: glam::Vec3) -> f32 {
    d.normalize_or_zero().z.clamp(-1.0, 1.0).asin().to_degrees()
}

/// An elevation slider for `d`; true when moved.
fn elevation_slider(ui: &mut egui::Ui, d: &mut glam::Vec3, text: &str, tip: &str) -> bool {
    let mut e = elevation(*d);
    let slider = egui::Slider::new(&mut e, ELEVATIONS)
        .text(text)
        .step_by(0.5)
        .fixed_decimals(1)
        // Rounded to the step only when moved: shown, the direction stays as it is.
        .clamping(egui::SliderClamping::Edits);
    let moved = ui.add(slider).on_hover_text(tip).changed();
    if moved {
        *d = with_elevation(*d, e);
    }
    moved
}

impl ParallaxState {
    /// The window's contents (in the dock, while open). `shading`: its view's and
    /// light's elevations are the sliders'; `level_view`: the panes are texel-aligned;
    /// `shadows`: the panes show shadows; `on_shape`: the perspective view's shape, when
    /// it is not the plane.
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        shading: &mut Shading,
        level_view: bool,
        shadows: bool,
        on_shape: Option<&str>,
        timings: bool,
    ) {
        if let Some((e, _)) = &self.asking
            && let Some(a) = budget::dialog(ui.ctx(), "parallax", e)
        {
            self.answer(a);
        }
        self.controls(ui, shading, level_view, shadows, on_shape);
        ui.separator();
        self.contents(ui, timings);
    }

    fn controls(
        &mut self,
        ui: &mut egui::Ui,
        shading: &mut Shading,
        level_view: bool,
        shadows: bool,
        on_shape: Option<&str>,
    ) {
        elevation_slider(
            ui,
            &mut shading.view,
            "view elevation, degrees",
            "The viewer's elevation (it keeps its azimuth): the distant viewer of the \
             texel-aligned view, whose rays the figures march (the panes' view too)",
        );
        elevation_slider(
            ui,
            &mut shading.light,
            "light elevation, degrees",
            "The light's elevation (it keeps its azimuth)",
        );
        ui.add(
            egui::Slider::new(&mut self.relief, 0.0..=3.0)
                .text("relief factor")
                .step_by(0.05),
        )
        .on_hover_text(
            "The heights are multiplied by this: 1 as read, 0 the base plane (GT* = GT: the \
             floor is 0 and the methods that move the texture point read at the base point, \
             as today; the masking ones still weight the normals by what the viewer sees \
             of their slopes)",
        );
        if !level_view || on_shape.is_some() {
            ui.weak(
                "The figures are the texel-aligned view's (on the plane, the distant viewer \
                 above): the perspective view's camera and shape do not enter them.",
            );
        }
        if shadows {
            ui.weak(
                "The figures are unshadowed: the truth with parallax under the light's \
                 visibility is not built yet.",
            );
        }
    }

    fn contents(&mut self, ui: &mut egui::Ui, timings: bool) {
        if self.busy() {
            let (text, f) = self.progress();
            ui.horizontal(|ui| {
                ui.spinner();
                ui.add(egui::ProgressBar::new(f).desired_width(320.0).text(text));
            });
        }
        if let Some(e) = &self.declined {
            ui.weak(format!("Not computed: {}", e.line()));
        }
        let o = match &self.result {
            None => {
                if self.declined.is_none() {
                    ui.label("measuring…");
                }
                return;
            }
            Some(Err(e)) => {
                ui.colored_label(ui.visuals().error_fg_color, e);
                return;
            }
            Some(Ok(o)) => o,
        };
        if self.submitted_differs(o) {
            ui.weak(
                "(the figures below are of the previous view, light, level, relief or \
                 methods; the new ones are being measured)",
            );
        }
        summary(ui, o, timings);
        ui.add_space(4.0);
        table(ui, o, &mut self.picked);
        ui.add_space(4.0);
        self.pictures_ui(ui);
    }

    /// The pictures: GT_k, GT*_k, the picked method under `none` and under the chosen
    /// parallax method.
    fn pictures_ui(&mut self, ui: &mut egui::Ui) {
        let Some(Ok(o)) = &self.result else { return };
        if o.rows.is_empty() {
            ui.weak("No pane shows a method: the table and the pictures need one.");
            return;
        }
        let row = self
            .picked
            .and_then(|m| o.rows.iter().position(|r| r.method == m))
            .unwrap_or(0);
        let mut picked = o.rows[row].method;
        if o.columns.len() < 2 {
            return;
        }
        self.chosen = self.chosen.clamp(1, o.columns.len() - 1);
        ui.horizontal_wrapped(|ui| {
            egui::ComboBox::from_label("under none and under")
                .selected_text(METHODS[picked].id())
                .show_ui(ui, |ui| {
                    for r in &o.rows {
                        ui.selectable_value(&mut picked, r.method, METHODS[r.method].id())
                            .on_hover_text(METHODS[r.method].info.name);
                    }
                });
            egui::ComboBox::from_label("beside GT*_k")
                .selected_text(o.columns[self.chosen].method.id)
                .show_ui(ui, |ui| {
                    for (c, col) in o.columns.iter().enumerate().skip(1) {
                        ui.selectable_value(&mut self.chosen, c, col.method.id)
                            .on_hover_text(format!("{}: {}", col.method.name, col.method.summary));
                    }
                });
        });
        self.picked = Some(picked);
        let row = o.rows.iter().position(|r| r.method == picked).unwrap_or(0);
        let want = (o.id, row, self.chosen);
        if self.pictures.as_ref().is_none_or(|p| p.0 != want) {
            let r = &o.rows[row];
            let m = METHODS[r.method].id();
            let c = &o.columns[self.chosen];
            let exposure = auto_exposure(&o.truth);
            let pictures = vec![
                Picture::radiance(
                    &o.gt,
                    exposure,
                    "GT_k (today's truth)",
                    "Exact shading at the base points: the footprint's texels with their \
                     own normals, base-area weights, no relief",
                ),
                Picture::radiance(
                    &o.truth,
                    exposure,
                    &format!("GT*_k · floor {:.4}", o.figures.floor),
                    format!(
                        "The truth with parallax and masking: each ray from the eye shades \
                         the texel it meets on the relief. floor = rel. RMSE of GT_k against \
                         it: {FLOOR}"
                    ),
                ),
                Picture::radiance(
                    &r.images[0],
                    exposure,
                    &format!("{m} + {} · {:.4}", o.columns[0].method.id, r.rel_rmse[0]),
                    format!(
                        "{} as today ({}); rel. RMSE against GT*_k",
                        METHODS[r.method].info.name, o.columns[0].method.summary
                    ),
                ),
                Picture::radiance(
                    &r.images[self.chosen],
                    exposure,
                    &format!("{m} + {} · {:.4}", c.method.id, r.rel_rmse[self.chosen]),
                    format!(
                        "{} read by {} ({}); rel. RMSE against GT*_k",
                        METHODS[r.method].info.name, c.method.name, c.method.summary
                    ),
                ),
            ];
            self.pictures = Some((want, crate::app::jobs::data::DataId::fresh(), pictures));
        }
        let Some((_, id, pictures)) = &self.pictures else {
            return;
        };
        ui.label(
            RichText::new(
                "Level-k pictures at one exposure (GT*_k's), each with its rel. RMSE against \
                 GT*_k",
            )
            .small(),
        );
        self.textures.row(ui, "parallax", *id, pictures, 4, 1.0);
    }

    /// The figures shown are not those of the last request.
    fn submitted_differs(&self, o: &ParallaxOutcome) -> bool {
        self.busy() || self.asking.as_ref().is_some_and(|a| a.1 != o.key)
    }
}

/// The heights, the view and the truth's split.
fn summary(ui: &mut egui::Ui, o: &ParallaxOutcome, timings: bool) {
    let tk = &o.key.truth;
    ui.label(format!("Heights: {}.", o.heights));
    ui.label(format!(
        "Relief factor {:.2}: H_lo {:.2}, H_hi {:.2} level-0 texels (their mean removed: \
         the base plane every method shades is the mean plane).",
        tk.relief, o.lo, o.hi
    ));
    ui.label(format!(
        "Level {}, view elevation {:.1}°, light elevation {:.1}°; {} x {} rays a texel.",
        tk.level,
        elevation(tk.shading.view),
        elevation(tk.shading.light),
        tk.rays,
        tk.rays
    ));
    if o.straight_down {
        ui.weak(
            "The view looks straight down: every ray lands at its own point, so parallax \
             and masking vanish (GT* = GT).",
        );
    }
    let f = &o.figures;
    ui.label(RichText::new(format!("Floor (GT vs GT*) {:.4}: {FLOOR}.", f.floor)).strong())
        .on_hover_text(FLOOR_MORE);
    ui.label(format!(
        "Where (GT vs GT^shift: the footprint moved by the mean landing shift, parallax \
         alone) {:.4}; which (GT vs GT^vis: the footprint's own texels weighted by how much \
         each is seen, masking alone) {:.4}; RMS landing shift {:.2} level-0 texels.",
        f.where_only, f.which_only, f.rms_offset
    ));
    ui.label(format!(
        "Seen area a (the base-plane area of the rays landing in a level-0 texel, mean 1): \
         {:.2} to {:.2}; hidden (a = 0): {:.2}% of the level-0 texels, {} of the level's {} \
         texels wholly.",
        o.seen.min,
        o.seen.max,
        100.0 * o.seen.hidden_fraction(),
        f.all_hidden,
        f.texels
    ));
    if timings {
        ui.weak(format!(
            "A built in {:.2} s (estimated {:.2} s), the truth in {:.2} s.",
            o.landing_seconds, o.estimate, o.truth_seconds
        ));
    }
}

/// The table: a row per pane method, a column per parallax method.
fn table(ui: &mut egui::Ui, o: &ParallaxOutcome, picked: &mut Option<usize>) {
    ui.strong("Each pane's method under each parallax method, rel. RMSE against GT*_k");
    // Scrolled sideways where the dock is narrower than the table (wider, it would
    // widen the dock's contents and clip the text below).
    egui::ScrollArea::horizontal()
        .id_salt("parallax-table-scroll")
        .show(ui, |ui| grid(ui, o, picked));
    ui.label(RichText::new(CELLS).small());
}

/// A column's head: its id, broken after each hyphen (narrower columns).
fn head(id: &str) -> String {
    id.replace('-', "-\n")
}

fn grid(ui: &mut egui::Ui, o: &ParallaxOutcome, picked: &mut Option<usize>) {
    egui::Grid::new("parallax-table")
        .striped(true)
        .spacing(egui::vec2(10.0, 4.0))
        .show(ui, |ui| {
            ui.strong("method");
            for c in &o.columns {
                ui.strong(head(c.method.id))
                    .on_hover_text(format!("{}: {}", c.method.name, c.method.summary));
            }
            ui.strong("none\nvs GT")
                .on_hover_text("the method as today against today's truth GT_k");
            ui.end_row();
            for r in &o.rows {
                let m = &METHODS[r.method];
                if ui
                    .selectable_label(*picked == Some(r.method), m.id())
                    .on_hover_text(format!("{} (a click shows its pictures)", m.info.name))
                    .clicked()
                {
                    *picked = Some(r.method);
                }
                for e in &r.rel_rmse {
                    ui.monospace(format!("{e:.4}"));
                }
                ui.monospace(format!("{:.4}", r.vs_gt));
                ui.end_row();
            }
            ui.label("coord. error")
                .on_hover_text("RMS |uv' - (y + o_T)| over the level's texels, level-0 texels");
            for c in &o.columns {
                ui.monospace(format!("{:.3}", c.coordinate_error));
            }
            ui.end_row();
        });
}
