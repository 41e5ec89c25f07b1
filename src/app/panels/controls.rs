//! The side panel: map, conventions, shading, method settings, view and display.
//! A control that changes what is shown only re-renders; the map and the method
//! settings (SH order, vMF lobes) re-bake.

use crate::app::action::Action;
use crate::app::jobs::compute::Loaded;
use crate::app::panes::gpu::ParallaxPanes;
use crate::app::settings::{
    HEIGHT_STRENGTH_DEFAULT, HEIGHT_STRENGTH_RANGE, HeatKind, REFERENCE_CAP_MAX, Settings, ViewMode,
};
use egui::Slider;
use ndfscope_core::map::{BUILTINS, MapSpec, RoughnessChannel};
use ndfscope_core::methods::{METHODS, all_settings};
use ndfscope_core::parallax::methods::PARALLAX_METHODS;
use ndfscope_core::render::aniso::ANISO_LEVELS;
use ndfscope_core::{lobes::Lobe, render::Lookup, render::PixelFilter};

/// The side panel. Its own state: the height-map strength last set, kept while the map
/// is not read as a height map so that ticking the box again brings it back.
pub struct ControlPanel {
    height_strength: f32,
}

impl Default for ControlPanel {
    fn default() -> Self {
        ControlPanel {
            height_strength: HEIGHT_STRENGTH_DEFAULT,
        }
    }
}

/// What the panel reads and changes this frame.
struct Cx<'a> {
    settings: &'a mut Settings,
    loaded: Option<&'a Loaded>,
    /// Name of the GPU renderer's adapter, when there is one.
    gpu: Option<&'a str>,
    /// How the panes are drawn under the parallax choice.
    parallax: &'a ParallaxPanes,
    out: &'a mut Vec<Action>,
}

impl ControlPanel {
    /// The controls; what cannot be done here (opening, baking, saving) becomes actions.
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        settings: &mut Settings,
        loaded: Option<&Loaded>,
        gpu: Option<&str>,
        parallax: &ParallaxPanes,
        out: &mut Vec<Action>,
    ) {
        if let Some(h) = settings.map.options.height_strength {
            self.height_strength = h;
        }
        let mut cx = Cx {
            settings,
            loaded,
            gpu,
            parallax,
            out,
        };
        show(self, &mut cx, ui);
    }
}

fn show(panel: &mut ControlPanel, app: &mut Cx, ui: &mut egui::Ui) {
    map_section(panel, app, ui);
    ui.separator();
    panes_section(app, ui);
    ui.separator();
    shading_section(app, ui);
    ui.separator();
    view_section(app, ui);
    ui.separator();
    ui.horizontal_wrapped(|ui| {
        if ui
            .button("Save PNG")
            .on_hover_text("the panes side by side (Ctrl+S)")
            .clicked()
        {
            app.out.push(Action::SavePng);
        }
        if ui
            .button("Save EXR")
            .on_hover_text("the panes' linear values, one layer each (Ctrl+E)")
            .clicked()
        {
            app.out.push(Action::SaveExr);
        }
        if ui
            .button("Export for engine...")
            .on_hover_text("mip chains of normals and roughness, DDS, KTX2 or PNG")
            .clicked()
        {
            app.out.push(Action::ExportEngine);
        }
    });
}

fn map_section(panel: &mut ControlPanel, app: &mut Cx, ui: &mut egui::Ui) {
    ui.heading("Map");
    let current = app.settings.map.spec.clone();
    let shown = crate::app::settings::shown_path(&current);
    ui.add(egui::Label::new(egui::RichText::new(shown).monospace()).truncate())
        .on_hover_text(&current);
    if let Some(l) = app.loaded {
        let m = &l.prepared.map;
        ui.weak(format!(
            "{}x{}, {} levels{}",
            m.width,
            m.height,
            l.prepared.level_count(),
            if l.prepared.albedo.is_some() {
                ", colour map"
            } else {
                ""
            }
        ));
    }
    ui.horizontal(|ui| {
        if ui
            .button("Open…")
            .on_hover_text("a normal or height map (Ctrl+O); or drop a file on the window")
            .clicked()
        {
            app.out.push(Action::OpenDialog);
        }
        let mut pick: Option<String> = None;
        egui::ComboBox::new("builtin", "built-in")
            .selected_text("choose")
            .show_ui(ui, |ui| {
                for b in BUILTINS {
                    if ui
                        .selectable_label(current == MapSpec::builtin(b.name).spec, b.name)
                        .on_hover_text(b.description)
                        .clicked()
                    {
                        pick = Some(b.name.to_string());
                    }
                }
            });
        if let Some(name) = pick {
            app.out.push(Action::Open(MapSpec::builtin(&name)));
        }
    });
    if !app.settings.recent.is_empty() {
        let mut pick = None;
        egui::ComboBox::new("recent", "recent")
            .selected_text("choose a file")
            .width(170.0)
            .show_ui(ui, |ui| {
                for r in &app.settings.recent {
                    if ui.selectable_label(false, r).clicked() {
                        pick = Some(r.clone());
                    }
                }
            });
        if let Some(p) = pick {
            app.out.push(Action::OpenPath(p.into()));
        }
    }
    let mut reload = false;
    let s = &mut app.settings.map;
    let mesh_texture = crate::app::jobs::mesh::mesh_of_texture(&s.spec).is_some();
    if mesh_texture {
        ui.weak("a glTF mesh's own normal texture (+Y up, its scale applied)");
    }
    if !s.is_builtin() && !mesh_texture {
        ui.horizontal(|ui| {
            ui.label("Green:");
            reload |= ui
                .radio_value(&mut s.options.directx, false, "OpenGL (+Y)")
                .changed();
            reload |= ui
                .radio_value(&mut s.options.directx, true, "DirectX (−Y)")
                .changed();
        });
        let mut height = s.options.height_strength.is_some();
        if ui
            .checkbox(&mut height, "height map")
            .on_hover_text("the file holds heights; normals come from its slopes")
            .changed()
        {
            s.options.height_strength = height.then_some(panel.height_strength);
            reload = true;
        }
        if let Some(strength) = &mut s.options.height_strength {
            let (lo, hi) = HEIGHT_STRENGTH_RANGE;
            let r = ui
                .add(
                    Slider::new(strength, lo..=hi)
                        .logarithmic(true)
                        .text("strength"),
                )
                .on_hover_text("height range in texel units; the map is re-read when you let go");
            panel.height_strength = *strength;
            // Re-read when a drag ends or a value is typed, not on every step of a drag.
            reload |= r.drag_stopped() || (r.changed() && !r.dragged());
        }
    }
    if !s.is_builtin() {
        ui.horizontal(|ui| {
            if ui.button("Colour map…").clicked() {
                app.out.push(Action::PickColourMap);
            }
            if s.color.is_some() && ui.button("no colour").clicked() {
                s.color = None;
                reload = true;
            }
        });
        ui.horizontal(|ui| {
            if ui
                .button("Roughness map…")
                .on_hover_text(
                    "perceptual roughness per texel for the GGX lobe (linear values, the \
                     normal map's size)",
                )
                .clicked()
            {
                app.out.push(Action::PickRoughnessMap);
            }
            if s.roughness.is_some() {
                let mut ch = s.roughness_channel;
                egui::ComboBox::from_id_salt("roughness channel")
                    .selected_text(format!("channel {}", channel_name(ch)))
                    .show_ui(ui, |ui| {
                        for c in [
                            None,
                            Some(RoughnessChannel::R),
                            Some(RoughnessChannel::G),
                            Some(RoughnessChannel::B),
                            Some(RoughnessChannel::A),
                            Some(RoughnessChannel::Grey),
                        ] {
                            ui.selectable_value(&mut ch, c, channel_name(c));
                        }
                    });
                if ch != s.roughness_channel {
                    s.roughness_channel = ch;
                    reload = true;
                }
                reload |= ui
                    .checkbox(&mut s.gloss, "gloss")
                    .on_hover_text("the map stores 1 - roughness")
                    .changed();
                if ui.button("no roughness map").clicked() {
                    s.roughness = None;
                    reload = true;
                }
            }
        });
    }
    if reload {
        app.out.push(Action::Reload);
    }
}

fn panes_section(app: &mut Cx, ui: &mut egui::Ui) {
    ui.heading("Panes");
    for m in METHODS {
        let mut on = app.settings.is_shown(m.info.id);
        if ui
            .checkbox(&mut on, m.info.name)
            .on_hover_text(m.info.doc())
            .changed()
        {
            app.settings.set_shown(m.info.id, on);
        }
    }
    ui.checkbox(
        &mut app.settings.show_ground_truth,
        "Supersampled (ground truth)",
    );
    match app.gpu {
        Some(adapter) => {
            ui.checkbox(&mut app.settings.gpu_panes, "draw panes on the GPU")
                .on_hover_text(format!(
                    "wgpu renderer on {}; the errors in the labels come from the CPU reference renderer either way",
                    adapter
                ));
        }
        None => {
            ui.weak("panes drawn from CPU renders (no GPU renderer)");
        }
    }
    ui.horizontal(|ui| {
        ui.checkbox(&mut app.settings.heatmap, "error heatmaps (H)");
        if app.settings.heatmap {
            ui.add(Slider::new(&mut app.settings.heat_scale, 0.01..=1.0).logarithmic(true).text("scale"))
                .on_hover_text("full colour at this fraction of the ground truth's peak; red = too bright, blue = too dark");
        }
    });
    if app.settings.heatmap && app.settings.view == ViewMode::Perspective {
        ui.horizontal(|ui| {
            ui.label("heatmap of");
            let k = &mut app.settings.heat_kind;
            ui.selectable_value(k, HeatKind::Total, "total error")
                .on_hover_text("each method against the pixel reference (supersampling)");
            ui.selectable_value(k, HeatKind::Ndf, "NDF error")
                .on_hover_text(
                    "each method against the footprint-matched reference of its own kernel",
                );
        });
    }
}

fn shading_section(app: &mut Cx, ui: &mut egui::Ui) {
    ui.heading("Shading");
    let s = &mut app.settings;
    let before = (s.shading.lobe, s.shading.roughness);
    ui.horizontal(|ui| {
        ui.label("base lobe");
        for lobe in Lobe::ALL {
            ui.selectable_value(&mut s.shading.lobe, lobe, lobe.name())
                .on_hover_text(match lobe {
                    Lobe::BlinnPhong => "normalised Blinn-Phong of exponent α",
                    Lobe::Ggx => {
                        "GGX (glTF): alpha = max(r², 0.002) of each texel's perceptual roughness r \
                         (the roughness map, else the constant below); re-bakes"
                    }
                });
        }
    });
    match s.shading.lobe {
        Lobe::BlinnPhong => {
            ui.add(
                Slider::new(&mut s.shading.alpha, 1.0..=4096.0)
                    .logarithmic(true)
                    .text("exponent α"),
            )
            .on_hover_text("Blinn-Phong exponent of the base lobe");
        }
        Lobe::Ggx => {
            let has_map = app.loaded.is_some_and(|l| l.prepared.roughness.is_some());
            ui.add_enabled(
                !has_map,
                Slider::new(&mut s.shading.roughness, 0.0..=1.0).text("roughness r"),
            )
            .on_hover_text(if has_map {
                "the map's roughness map sets each texel's roughness"
            } else {
                "constant perceptual roughness of every texel; re-bakes"
            })
            .on_disabled_hover_text("the map's roughness map sets each texel's roughness");
        }
    }
    // The GGX bakes carry the roughness: a change of lobe or roughness re-bakes.
    let lobe_changed = (s.shading.lobe, s.shading.roughness) != before;
    ui.add(Slider::new(&mut s.shading.ks, 0.0..=1.0).text("specular k_s"));
    ui.add(Slider::new(&mut s.shading.kd, 0.0..=1.0).text("diffuse k_d"));
    let mut rebake = false;
    let mut m = s.methods.clone();
    // One slider per setting the methods declare (a checkbox for a 0/1 setting).
    for d in all_settings() {
        let mut v = m.get(d);
        let changed = if (d.min, d.max) == (0, 1) {
            let mut on = v == 1;
            let r = ui.checkbox(&mut on, d.label);
            v = usize::from(on);
            r
        } else {
            ui.add(Slider::new(&mut v, d.min..=d.max).text(d.label))
        }
        .on_hover_text(format!("{}; re-bakes", d.help))
        .changed();
        if changed {
            m.set(d, v);
            rebake = true;
        }
    }
    ui.horizontal(|ui| {
        let mut l = s.shading.light;
        if crate::app::widgets::direction_picker(ui, "light", &mut l, 120.0) {
            s.shading.light = l;
        }
        let mut v = s.shading.view;
        if crate::app::widgets::direction_picker(ui, "view", &mut v, 120.0) {
            s.shading.view = v;
        }
    });
    if s.view == ViewMode::Perspective {
        ui.weak("(the perspective view uses the camera's view directions)");
    }
    if rebake || lobe_changed {
        s.methods = m;
        app.out.push(Action::Rebake);
    }
}

fn view_section(app: &mut Cx, ui: &mut egui::Ui) {
    ui.heading("View");
    let levels = app.loaded.map_or(1, |l| l.prepared.level_count());
    let s = &mut app.settings;
    ui.horizontal(|ui| {
        ui.selectable_value(&mut s.view, ViewMode::TexelAligned, "Texel-aligned")
            .on_hover_text("one pixel = one texel of the chosen MIP level: the quantitative view");
        ui.selectable_value(&mut s.view, ViewMode::Perspective, "Perspective")
            .on_hover_text("the tiled plane at a grazing angle");
    });
    ui.horizontal(|ui| {
        ui.label("panes");
        for a in crate::app::settings::Aspect::ALL {
            ui.selectable_value(&mut s.aspect, a, a.label())
                .on_hover_text(
                    "the shape of every pane, and of the perspective view's render (its figures \
                 are computed at that shape)",
                );
        }
    });
    match s.view {
        ViewMode::TexelAligned => {
            if app.loaded.is_some() {
                // (A slider clamps its value: show it only once the levels are known.)
                ui.add(Slider::new(&mut s.level, 0..=levels - 1).text("MIP level"))
                    .on_hover_text("[ and ] step through the levels");
            } else {
                ui.label(format!("MIP level {}", s.level));
            }
            ui.add(
                Slider::new(&mut s.zoom, 0.05..=64.0)
                    .logarithmic(true)
                    .text("zoom (px/texel)"),
            );
            if ui.button("1:1, centred").clicked() {
                s.zoom = 1.0;
                if let Some(l) = app.loaded {
                    s.center = Some([
                        l.prepared.map.width as f32 / 2.0,
                        l.prepared.map.height as f32 / 2.0,
                    ]);
                }
            }
            parallax_choice(ui, s, app.parallax);
        }
        ViewMode::Perspective => {
            // The plane or a shape; a shape has its own orbit camera and settings.
            crate::app::panels::shape::controls(ui, s, app.out);
            if !s.on_shape() {
                let c = &mut s.camera;
                ui.add(
                    Slider::new(&mut c.distance, 0.1..=100.0)
                        .logarithmic(true)
                        .text("distance"),
                );
                ui.add(Slider::new(&mut c.elevation_deg, 2.0..=90.0).text("elevation °"));
                ui.add(Slider::new(&mut c.azimuth_deg, -180.0..=180.0).text("azimuth °"));
                ui.add(
                    Slider::new(&mut c.tile, 0.05..=10.0)
                        .logarithmic(true)
                        .text("tile size"),
                );
            }
            let c = &mut s.camera;
            ui.add(Slider::new(&mut s.perspective_resolution, 64..=768).text("render size"))
                .on_hover_text(
                    "width of the CPU render, in pixels (its height follows from the aspect): \
                     every figure of the view is computed at this size, whatever the panes' \
                     size on screen",
                );
            ui.horizontal(|ui| {
                ui.label("anisotropy");
                for n in ANISO_LEVELS {
                    ui.selectable_value(&mut c.aniso, n, format!("{n}x"))
                        .on_hover_text(format!(
                            "the methods' lookups: up to {n} trilinear probes along the \
                             footprint (1x = isotropic trilinear), or EWA's eccentricity up \
                             to {n}:1, on the CPU and GPU alike"
                        ));
                }
            });
            ui.horizontal(|ui| {
                ui.label("lookup");
                for l in Lookup::ALL {
                    let tip = match l {
                        Lookup::Probes => {
                            "trilinear probes in software (the EXT rule), CPU and GPU"
                        }
                        Lookup::Ewa => {
                            "EWA: an elliptical Gaussian over the MIP pyramid, the pixel's \
                             Gaussian mapped to the texture (Heckbert 1989), CPU and GPU"
                        }
                        Lookup::Hardware => {
                            "the GPU sampler's own trilinear and anisotropic filtering, for \
                             methods whose parameters filter linearly; GPU panes only: the CPU \
                             renders and the figures use the probes of the rule it approximates"
                        }
                    };
                    let label = match l {
                        Lookup::Probes => "probes",
                        Lookup::Ewa => "EWA",
                        Lookup::Hardware => "hardware",
                    };
                    ui.selectable_value(&mut c.lookup, l, label)
                        .on_hover_text(tip);
                }
            });
            ui.horizontal(|ui| {
                ui.label("pixel filter");
                for f in PixelFilter::ALL {
                    let tip = match f {
                        PixelFilter::Box => "the reference averages the pixel's square",
                        PixelFilter::Gaussian => {
                            "the reference weights the pixel by a Gaussian (sigma 0.5 pixel, \
                             cut at 1 pixel): the weight EWA lookups match"
                        }
                    };
                    let label = match f {
                        PixelFilter::Box => "box",
                        PixelFilter::Gaussian => "Gaussian σ ½",
                    };
                    ui.selectable_value(&mut c.pixel_filter, f, label)
                        .on_hover_text(tip);
                }
            });
            ui.add(
                Slider::new(&mut s.reference_target, 0.002..=0.1)
                    .logarithmic(true)
                    .custom_formatter(|v, _| format!("{:.1}%", v * 100.0))
                    .text("reference target"),
            )
            .on_hover_text(
                "the reference refines while the view rests until its relative standard \
                 error is this small",
            );
            ui.add(
                Slider::new(&mut s.reference_cap, 64..=REFERENCE_CAP_MAX)
                    .logarithmic(true)
                    .text("reference cap (spp)"),
            )
            .on_hover_text("... or until it has this many samples per pixel");
            if s.parallax_method().id != ndfscope_core::parallax::methods::NONE.id {
                ui.weak(format!(
                    "parallax {}: drawn in the texel-aligned view only",
                    s.parallax_method().id
                ));
            }
        }
    }
    ui.add(Slider::new(&mut s.exposure, -12.0..=6.0).text("exposure (stops)"));
}

/// The texel-aligned panes' parallax method: every method of PARALLAX_METHODS; below
/// it, in one line, why the panes are drawn as under `none` when they are.
fn parallax_choice(ui: &mut egui::Ui, s: &mut Settings, how: &ParallaxPanes) {
    let chosen = s.parallax_method();
    egui::ComboBox::new("parallax", "parallax")
        .selected_text(chosen.id)
        .show_ui(ui, |ui| {
            for m in PARALLAX_METHODS {
                if ui
                    .selectable_label(m.id == chosen.id, m.id)
                    .on_hover_text(format!("{}: {}", m.name, m.summary))
                    .clicked()
                {
                    s.parallax = m.id.to_string();
                }
            }
        })
        .response
        .on_hover_text(
            "every method pane read where this parallax method reads it, from the map's \
             heights times the Parallax window's relief factor (GPU panes)",
        );
    match how {
        ParallaxPanes::Off => {}
        ParallaxPanes::Drawn(m) => {
            ui.weak(format!(
                "method panes under {}; the ground truth stays GT (GT* is in the Parallax \
                 window)",
                m.id
            ));
        }
        ParallaxPanes::AsNone(why) => {
            ui.add(egui::Label::new(
                egui::RichText::new(why).color(ui.visuals().warn_fg_color),
            ))
            .on_hover_text("the panes are drawn as under none");
        }
    }
}

/// A roughness channel's name for the map panel (None: the loader's default, G of
/// RGB(A) or the grey channel).
fn channel_name(c: Option<RoughnessChannel>) -> &'static str {
    match c {
        None => "default",
        Some(RoughnessChannel::R) => "r",
        Some(RoughnessChannel::G) => "g",
        Some(RoughnessChannel::B) => "b",
        Some(RoughnessChannel::A) => "a",
        Some(RoughnessChannel::Grey) => "grey",
    }
}
