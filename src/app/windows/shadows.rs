//! The Shadows window: the controls (shadows on the panes, the visibility method of
//! every pane or of one, the light's elevation), the true lit fraction and every
//! visibility method's side by side as grey pictures with their errors, the table of
//! figures, and for the inspected texel the histogram of its footprint's horizon
//! angles, the lit fraction over elevation as each method reconstructs it, and a polar
//! plot of its horizon.

use crate::app::jobs::data::DataId;
use crate::app::jobs::shadows::{FigureKey, ShadowOutcome, ShadowsState};
use egui::{Color32, RichText};
use egui_plot::{Bar, BarChart, Legend, Line, Plot, VLine};
use ndfscope_core::lobes::Shading;
use ndfscope_core::measure::shadow_inspect::TexelShadows;
use ndfscope_core::methods::METHODS;
use ndfscope_core::shadows::vis::{VIS_METHODS, vis_by_id};

const INDEPENDENCE: &str = "The independence floor: the exact lit fraction times the exact \
unshadowed shading, against the shadowed ground truth. It is the error of filtering \
visibility apart from shading even when each is exact: the texels in shadow are the ones \
that already face away from the light, so the product of the two means is not the mean of \
the product. A method that multiplies the filtered shading falls below it only where its own \
error happens to lean the other way.";

const NOT_MODELLED: &str = "Masking towards the viewer and parallax are not modelled: \
the surface shadows itself from the light only.";

/// The colour of a method's curve (by VIS_METHODS index).
fn color_of(id: &str) -> Color32 {
    let i = VIS_METHODS.iter().position(|m| m.id == id).unwrap_or(0);
    crate::app::widgets::series_color(i)
}

/// The light at elevation `e` degrees, keeping its azimuth.
fn with_elevation(l: glam::Vec3, e: f32) -> glam::Vec3 {
    let phi = l.y.atan2(l.x);
    let e = e.to_radians();
    glam::Vec3::new(e.cos() * phi.cos(), e.cos() * phi.sin(), e.sin())
}

impl ShadowsState {
    /// The window's contents (in the dock, while open). `shading`: its light's
    /// elevation is the slider's; `panes`: the METHODS indices of the shown panes;
    /// `level_view`: the panes are texel-aligned. The first time it is shown, a light
    /// still at the default shading's (too high to shadow anything) is lowered to
    /// `start_elevation`, keeping its azimuth.
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        shading: &mut Shading,
        fk: Option<&FigureKey>,
        panes: &[usize],
        level_view: bool,
        timings: bool,
    ) {
        if !self.started {
            self.started = true;
            if shading.light == Shading::default().light {
                self.lowered_from = Some(shading.light);
                shading.light = with_elevation(shading.light, self.start_elevation);
            }
        }
        self.controls(ui, shading, panes, level_view);
        ui.separator();
        self.contents(ui, fk, timings);
    }

    fn controls(
        &mut self,
        ui: &mut egui::Ui,
        shading: &mut Shading,
        panes: &[usize],
        level_view: bool,
    ) {
        let shape = self.on_shape;
        ui.horizontal_wrapped(|ui| {
            ui.add_enabled(
                shape.is_none(),
                egui::Checkbox::new(&mut self.on, "Shadows on the panes"),
            )
            .on_hover_text(
                "Each method's pane shows its shading times its visibility method's lit \
                 fraction; the reference shows the shadowed ground truth (on the GPU \
                 panes as on the CPU's)",
            )
            .on_disabled_hover_text(format!(
                "shadows are on the plane only, not on the {}: View > Shape > Plane",
                shape.unwrap_or("shape").to_lowercase()
            ));
            egui::ComboBox::from_label("visibility (every pane)")
                .selected_text(self.method)
                .show_ui(ui, |ui| {
                    for id in ShadowsState::choices() {
                        let m = vis_by_id(id).expect("listed");
                        ui.selectable_value(&mut self.method, id, id)
                            .on_hover_text(format!("{}: {}", m.name, m.teaching));
                    }
                });
        });
        let l = shading.l();
        let mut e = l.z.clamp(-1.0, 1.0).asin().to_degrees();
        let slider = egui::Slider::new(&mut e, 1.0..=89.0)
            .text("light elevation, degrees")
            .step_by(0.5)
            // Rounded to the step only when moved: shown, the light stays as it is.
            .clamping(egui::SliderClamping::Edits);
        if ui
            .add(slider)
            .on_hover_text("Sweeps the shadows across the surface (the light keeps its azimuth)")
            .changed()
        {
            shading.light = with_elevation(l, e);
        }
        if let Some(before) = self.lowered_from {
            let was = before.z.clamp(-1.0, 1.0).asin().to_degrees();
            ui.horizontal_wrapped(|ui| {
                ui.weak(format!(
                    "The light was lowered from {was:.0}° to {:.0}° when this window opened, \
                     so that the relief shadows itself; the panes are lit by it too.",
                    self.start_elevation
                ));
                if ui.small_button(format!("back to {was:.0}°")).clicked() {
                    shading.light = before;
                    self.lowered_from = None;
                }
            });
            if shading.light != before
                && shading.light != with_elevation(before, self.start_elevation)
            {
                // The user moved the light: nothing to go back to.
                self.lowered_from = None;
            }
        }
        if let Some(name) = shape {
            ui.weak(format!(
                "The perspective view is on the {}: its panes are unshadowed (shadows are the \
                 plane's); the figures below are the plane's, texel-aligned.",
                name.to_lowercase()
            ));
        }
        if self.on && !level_view && shape.is_none() {
            ui.label(
                "Perspective view: the reference shades each sample's texel with its true \
                 visibility, and every pane is its shading times its visibility method (the \
                 every-pane one, or its own below) at its taps.",
            );
        }
        if self.on && !panes.is_empty() {
            egui::CollapsingHeader::new("Visibility method per pane").show(ui, |ui| {
                egui::Grid::new("per-pane").show(ui, |ui| {
                    for &i in panes {
                        let id = METHODS[i].id();
                        ui.label(METHODS[i].info.name);
                        let mut pick = self.per_pane.get(id).copied();
                        egui::ComboBox::from_id_salt(("vis", id))
                            .selected_text(pick.unwrap_or("(every pane's)"))
                            .show_ui(ui, |ui| {
                                ui.selectable_value(&mut pick, None, "(every pane's)");
                                for v in ShadowsState::choices() {
                                    ui.selectable_value(&mut pick, Some(v), v);
                                }
                            });
                        match pick {
                            Some(v) => self.per_pane.insert(id.to_string(), v),
                            None => self.per_pane.remove(id),
                        };
                        ui.end_row();
                    }
                });
            });
        }
    }

    fn contents(&mut self, ui: &mut egui::Ui, fk: Option<&FigureKey>, timings: bool) {
        if self.busy() {
            let (text, f) = self.progress();
            ui.horizontal(|ui| {
                ui.spinner();
                ui.add(egui::ProgressBar::new(f).desired_width(240.0).text(text));
            });
        }
        let o = match (&self.result, fk) {
            (None, None) => {
                ui.label("no map loaded");
                return;
            }
            (None, Some(_)) => {
                ui.label("measuring…");
                return;
            }
            (Some(Err(e)), _) => {
                ui.colored_label(ui.visuals().error_fg_color, e);
                return;
            }
            (Some(Ok(o)), _) => o,
        };
        if fk.is_some_and(|k| *k != o.key.figures) {
            ui.weak("(the figures below are of the previous light or level; the new ones are being measured)");
        }
        let f = &o.figures;
        let el = o
            .key
            .figures
            .shading
            .l()
            .z
            .clamp(-1.0, 1.0)
            .asin()
            .to_degrees();
        ui.label(format!("Heights: {}.", o.heights));
        let took = if timings {
            format!(" measured in {:.2} s.", o.seconds)
        } else {
            String::new()
        };
        ui.label(format!(
            "Level {}, light elevation {el:.1}°: lit fraction {:.3}; independence floor \
             {:.3}.{took}",
            o.key.figures.level, f.lit_fraction, f.independence_floor
        ))
        .on_hover_text(INDEPENDENCE);
        if let Some(m) = &f.shadow_map {
            ui.label(format!(
                "Shadow map (the surface rasterised along the light): its level-0 test is off \
                 the true visibility on {:.1}% of the texels (rel. RMSE {:.3}).",
                100.0 * m.level0_mismatch,
                m.level0_rel_rmse
            ));
        }
        ui.weak(NOT_MODELLED);
        ui.add_space(4.0);
        pictures(ui, &mut self.textures, o);
        ui.add_space(4.0);
        egui::CollapsingHeader::new("The figures as a table")
            .default_open(false)
            .show(ui, |ui| {
                figures_table(ui, o, timings);
                ui.weak(INDEPENDENCE);
            });
        if let Some(t) = &o.texel {
            ui.separator();
            match t {
                Ok(t) => texel_plots(ui, t, o),
                Err(e) => {
                    ui.colored_label(ui.visuals().error_fg_color, e);
                }
            }
        } else {
            ui.separator();
            ui.weak("Click a texel of a pane to see its footprint's horizon here.");
        }
    }
}

/// The truth and every method's lit fraction as grey pictures, with their errors.
fn pictures(
    ui: &mut egui::Ui,
    textures: &mut Option<(DataId, Vec<egui::TextureHandle>)>,
    o: &ShadowOutcome,
) {
    let stale = textures.as_ref().is_none_or(|(id, _)| *id != o.id);
    if stale {
        let tex = o
            .images
            .iter()
            .enumerate()
            .map(|(i, img)| {
                ui.ctx().load_texture(
                    format!("shadows-{i}"),
                    img.clone(),
                    egui::TextureOptions::NEAREST,
                )
            })
            .collect();
        *textures = Some((o.id, tex));
    }
    let Some((_, tex)) = &*textures else { return };
    // Six cells and the five gaps between them in the width there is (wider, the dock
    // would grow to fit them).
    let gap = ui.spacing().item_spacing.x;
    let side = ((ui.available_width() - 5.0 * gap) / 6.0 - 1.0).clamp(72.0, 160.0);
    let f = &o.figures;
    ui.strong("Lit fraction at the level (white: lit), the truth and each method's");
    let cell =
        |ui: &mut egui::Ui, t: &egui::TextureHandle, head: String, sub: String, tip: String| {
            ui.vertical(|ui| {
                ui.set_width(side);
                ui.add(egui::Image::new(t).fit_to_exact_size(egui::vec2(side, side)))
                    .on_hover_text(tip);
                ui.label(RichText::new(head).small().strong());
                ui.label(RichText::new(sub).small());
            });
        };
    let mut cells: Vec<(&egui::TextureHandle, String, String, String)> = vec![(
        &tex[0],
        "truth V_k".into(),
        format!("lit {:.3}", f.lit_fraction),
        "The true lit fraction R_k[V_x]: the footprint's share of level-0 texels whose \
         horizon at the light's azimuth is below the light"
            .into(),
    )];
    for (m, t) in f.methods.iter().zip(&tex[1..]) {
        let vm = vis_by_id(m.id).expect("listed");
        cells.push((
            t,
            m.id.to_string(),
            format!("vis {:.3} · shaded {:.3}", m.rel_rmse, m.shaded_rel_rmse),
            format!(
                "{} ({}, {} floats a texel)\n{}\nvis: rel. RMSE of its lit fraction against \
                 the truth; shaded: its lit fraction times the unshadowed ground truth against \
                 the shadowed ground truth",
                vm.name,
                vm.kind_label(),
                m.floats,
                vm.teaching
            ),
        ));
    }
    for row in cells.chunks(6) {
        ui.horizontal_top(|ui| {
            for (t, head, sub, tip) in row {
                cell(ui, t, head.clone(), sub.clone(), tip.clone());
            }
        });
    }
}

/// One row per method: kind, storage, errors, time.
fn figures_table(ui: &mut egui::Ui, o: &ShadowOutcome, timings: bool) {
    egui::Grid::new("shadow-figures")
        .striped(true)
        .show(ui, |ui| {
            let heads = [
                "method",
                "kind",
                "floats",
                "visibility",
                "shaded",
                "bumpy receiver",
                "ms",
            ];
            for h in &heads[..heads.len() - usize::from(!timings)] {
                ui.strong(*h);
            }
            ui.end_row();
            for m in &o.figures.methods {
                let vm = vis_by_id(m.id).expect("listed");
                ui.label(m.id).on_hover_text(vm.teaching);
                ui.label(vm.kind_label());
                ui.label(m.floats.to_string());
                ui.label(format!("{:.4}", m.rel_rmse));
                ui.label(format!("{:.4}", m.shaded_rel_rmse));
                ui.label(m.bumpy_receiver.map_or("-".into(), |b| format!("{b:.4}")));
                if timings {
                    ui.label(format!("{:.1}", m.seconds * 1e3));
                }
                ui.end_row();
            }
        });
    ui.weak(
        "visibility: rel. RMSE of the lit fraction against the truth; shaded: times the \
         unshadowed ground truth, against the shadowed one; bumpy receiver: a filtered \
         shadow map tested at the footprint's mean depth against each texel tested at its \
         own; floats of a shadow-map method: its map's per texel plus 2 for the receiver",
    );
}

/// The inspected texel: histogram of its footprint's horizon angles at the light's
/// azimuth, the lit fraction over elevation, and the polar plot of its horizon.
fn texel_plots(ui: &mut egui::Ui, t: &TexelShadows, o: &ShadowOutcome) {
    let el = t.light_elevation.to_degrees();
    ui.strong(format!(
        "Texel {},{} at level {}: {} level-0 texels, lit fraction {:.3} at the light \
         (elevation {el:.1}°, azimuth {:.0}°)",
        t.texel[0],
        t.texel[1],
        t.level,
        t.angles.len(),
        t.lit,
        t.light_azimuth.to_degrees()
    ));
    let w = ui.available_width();
    ui.horizontal_top(|ui| {
        ui.vertical(|ui| {
            ui.set_width((w * 0.5 - 8.0).max(200.0));
            ui.label("Horizon angles of the footprint at the light's azimuth (share per degree)");
            histogram(ui, t);
        });
        ui.vertical(|ui| {
            ui.set_width((w * 0.5 - 8.0).max(200.0));
            ui.label(
                "Lit fraction over the light's elevation, at its azimuth (dots: the shadow-map \
                 methods at the light)",
            );
            curves(ui, t, o);
        });
    });
    ui.label("The footprint's horizon towards every azimuth (centre: zenith; rim: 0°)");
    polar(ui, t);
}

fn histogram(ui: &mut egui::Ui, t: &TexelShadows) {
    const BINS: usize = 45;
    let mut bins = [0.0f64; BINS];
    for &(a, wt) in &t.angles {
        let d = a.to_degrees().clamp(0.0, 89.999);
        bins[(d / 2.0) as usize] += wt as f64 / 2.0;
    }
    let bars: Vec<Bar> = bins
        .iter()
        .enumerate()
        .map(|(i, &v)| Bar::new(2.0 * i as f64 + 1.0, v).width(2.0))
        .collect();
    Plot::new("horizon-histogram")
        .height(180.0)
        .allow_drag(false)
        .allow_zoom(false)
        .allow_scroll(false)
        .include_x(0.0)
        .include_x(90.0)
        .include_y(0.0)
        .x_axis_label("horizon angle, degrees")
        .legend(Legend::default())
        .show(ui, |p| {
            p.bar_chart(BarChart::new("footprint texels", bars).color(Color32::from_gray(150)));
            p.vline(
                VLine::new("light elevation", t.light_elevation.to_degrees())
                    .color(Color32::from_rgb(250, 200, 40)),
            );
        });
}

fn curves(ui: &mut egui::Ui, t: &TexelShadows, o: &ShadowOutcome) {
    let deg: Vec<f64> = t.elevations.iter().map(|e| e.to_degrees() as f64).collect();
    let series =
        |v: &[f32]| -> Vec<[f64; 2]> { deg.iter().zip(v).map(|(d, y)| [*d, *y as f64]).collect() };
    Plot::new("lit-over-elevation")
        .height(180.0)
        .allow_drag(false)
        .allow_zoom(false)
        .allow_scroll(false)
        .include_y(0.0)
        .include_y(1.0)
        .x_axis_label("light elevation, degrees")
        .legend(Legend::default().position(egui_plot::Corner::RightBottom))
        .show(ui, |p| {
            p.line(
                Line::new("truth", series(&t.truth_curve))
                    .color(Color32::WHITE)
                    .width(2.5),
            );
            for (id, v) in &t.curves {
                p.line(Line::new(*id, series(v)).color(color_of(id)).width(1.5));
            }
            p.vline(
                VLine::new("light", t.light_elevation.to_degrees())
                    .color(Color32::from_rgb(250, 200, 40)),
            );
            // The shadow-map methods hold one light: their value at it, as a point.
            let (k, [i, j]) = (t.level, t.texel);
            if k == o.key.figures.level {
                for m in &o.figures.methods {
                    if vis_by_id(m.id).is_some_and(|v| v.shadow_map().is_some())
                        && i < m.visibility.width
                        && j < m.visibility.height
                    {
                        let v = m.visibility.texel(i, j)[0] as f64;
                        // Unnamed: the legend lists the curves only.
                        p.points(
                            egui_plot::Points::new(
                                "",
                                vec![[t.light_elevation.to_degrees() as f64, v]],
                            )
                            .color(color_of(m.id))
                            .radius(4.0),
                        );
                    }
                }
            }
        });
}

/// Zenith at the centre, the horizon (0°) on the rim; the footprint's mean horizon
/// towards each azimuth as a closed curve, its lowest and highest as thin ones, and the
/// light as a dot: inside the mean curve the sky is seen by the mean texel.
fn polar(ui: &mut egui::Ui, t: &TexelShadows) {
    let size = 220.0f32.min(ui.available_width());
    let (rect, _) = ui.allocate_exact_size(egui::vec2(size, size), egui::Sense::hover());
    let p = ui.painter_at(rect);
    let c = rect.center();
    let r = size * 0.45;
    let at = |phi: f32, elev: f32| {
        let rho = r * (1.0 - elev / std::f32::consts::FRAC_PI_2).clamp(0.0, 1.0);
        // +x right, +y up on the screen.
        c + egui::vec2(rho * phi.cos(), -rho * phi.sin())
    };
    let grid = egui::Stroke::new(1.0, ui.visuals().weak_text_color());
    for e in [0.0f32, 30.0, 60.0] {
        p.circle_stroke(c, r * (1.0 - e / 90.0), grid);
    }
    let k = t.polar.len();
    let ring = |which: usize| -> Vec<egui::Pos2> {
        (0..=k)
            .map(|i| {
                let phi = std::f32::consts::TAU * (i % k) as f32 / k as f32;
                at(phi, t.polar[i % k][which])
            })
            .collect()
    };
    let thin = egui::Stroke::new(1.0, Color32::from_gray(140));
    p.add(egui::Shape::line(ring(1), thin));
    p.add(egui::Shape::line(ring(2), thin));
    p.add(egui::Shape::line(
        ring(0),
        egui::Stroke::new(2.0, Color32::WHITE),
    ));
    p.circle_filled(
        at(t.light_azimuth, t.light_elevation),
        5.0,
        Color32::from_rgb(250, 200, 40),
    );
    let text = ui.visuals().text_color();
    p.text(
        rect.right_center() - egui::vec2(4.0, 0.0),
        egui::Align2::RIGHT_CENTER,
        "+x",
        egui::FontId::proportional(11.0),
        text,
    );
    p.text(
        rect.center_top() + egui::vec2(0.0, 4.0),
        egui::Align2::CENTER_TOP,
        "+y",
        egui::FontId::proportional(11.0),
        text,
    );
    ui.weak("white: mean horizon; grey: lowest and highest; yellow: the light");
}
