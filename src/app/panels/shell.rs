//! The app's shell: the menu bar (File, View with its Shape, Windows, Lessons, Help),
//! the one-row toolbar of window toggles below it, and the keyboard shortcuts both show.
//! The shortcuts are handled where the app handles keys (mod.rs), from the same
//! constants, so what a menu item shows is what the key does.

use crate::app::action::Action;
use crate::app::settings::{Aspect, Settings, ViewMode};
use egui::{Button, Key, KeyboardShortcut, Modifiers};
use ndfscope_core::methods::METHODS;

pub const SC_OPEN: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::O);
pub const SC_SAVE: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::S);
pub const SC_EXR: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::E);
pub const SC_EXPORT: KeyboardShortcut =
    KeyboardShortcut::new(Modifiers::COMMAND.plus(Modifiers::SHIFT), Key::E);
pub const SC_QUIT: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::Q);
/// Keys without modifiers (handled only while no text field has the focus).
const fn key(k: Key) -> KeyboardShortcut {
    KeyboardShortcut::new(Modifiers::NONE, k)
}
pub const SC_NEXT: KeyboardShortcut = key(Key::CloseBracket);
pub const SC_NEXT_ALT: KeyboardShortcut = key(Key::PageDown);
pub const SC_PREV: KeyboardShortcut = key(Key::OpenBracket);
pub const SC_PREV_ALT: KeyboardShortcut = key(Key::PageUp);
pub const SC_VIEW: KeyboardShortcut = key(Key::V);
pub const SC_HEAT: KeyboardShortcut = key(Key::H);
pub const SC_INSPECTOR: KeyboardShortcut = key(Key::I);
pub const SC_PLOT: KeyboardShortcut = key(Key::P);
pub const SC_COST: KeyboardShortcut = key(Key::C);
pub const SC_SHADOWS: KeyboardShortcut = key(Key::L);
/// The Parallax window (R: the relief).
pub const SC_PARALLAX: KeyboardShortcut = key(Key::R);
pub const SC_COLOUR: KeyboardShortcut = key(Key::A);
pub const SC_ENV: KeyboardShortcut = key(Key::E);
pub const SC_HELP: KeyboardShortcut = key(Key::F1);
pub const SC_SHIMMER: KeyboardShortcut = key(Key::M);
/// Play and pause the perspective view's camera path; step a frame either way.
pub const SC_PLAY: KeyboardShortcut = key(Key::Space);
pub const SC_FRAME_PREV: KeyboardShortcut = key(Key::Comma);
pub const SC_FRAME_NEXT: KeyboardShortcut = key(Key::Period);

/// A shortcut as the menus and the help show it: egui's `format_shortcut` (Ctrl or ⌘
/// as the platform has it), with the brackets as the keys read.
pub fn shortcut_text(ctx: &egui::Context, s: &KeyboardShortcut) -> String {
    ctx.format_shortcut(s)
        .replace("CloseBracket", "]")
        .replace("OpenBracket", "[")
}

/// Every shortcut with what it does, in the help window's order.
pub const SHORTCUTS: &[(&[KeyboardShortcut], &str)] = &[
    (&[SC_OPEN], "open a normal map"),
    (&[SC_SAVE], "save the panes as PNG"),
    (&[SC_EXR], "save the panes' float values as EXR"),
    (&[SC_EXPORT], "export mip chains for an engine"),
    (&[SC_QUIT], "quit"),
    (&[SC_NEXT, SC_NEXT_ALT], "next (coarser) MIP level"),
    (&[SC_PREV, SC_PREV_ALT], "previous (finer) MIP level"),
    (&[SC_VIEW], "toggle texel-aligned / perspective view"),
    (&[SC_HEAT], "toggle error heatmaps"),
    (
        &[SC_PLAY],
        "play or pause the perspective view's camera path",
    ),
    (&[SC_FRAME_PREV], "the path's previous frame"),
    (&[SC_FRAME_NEXT], "the path's next frame"),
    (&[SC_INSPECTOR], "show or hide the lobe inspector"),
    (&[SC_PLOT], "show or hide the error-versus-level plot"),
    (
        &[SC_COST],
        "show or hide the cost curve (supersampling against every method)",
    ),
    (&[SC_SHADOWS], "show or hide the shadows"),
    (
        &[SC_PARALLAX],
        "show or hide parallax and masking towards the viewer",
    ),
    (&[SC_COLOUR], "show or hide colour that follows the normals"),
    (&[SC_ENV], "show or hide the environment light"),
    (
        &[SC_SHIMMER],
        "show or hide the shimmer of the camera path, measured",
    ),
    (&[SC_HELP], "the keyboard shortcuts"),
];

/// The windows the shell shows or hides (each flag: open).
pub struct Toggles<'a> {
    pub inspector: &'a mut bool,
    pub plot: &'a mut bool,
    pub cost: &'a mut bool,
    pub shadows: &'a mut bool,
    /// The Parallax window (in the Windows menu, not in the toolbar).
    pub parallax: &'a mut bool,
    pub colour: &'a mut bool,
    pub env: &'a mut bool,
    pub shimmer: &'a mut bool,
    pub help: &'a mut bool,
}

/// One window toggle: its label, shortcut and tooltip.
struct WindowToggle<'a> {
    label: &'static str,
    shortcut: KeyboardShortcut,
    tip: &'static str,
    open: &'a mut bool,
}

impl Toggles<'_> {
    /// The windows of the Windows menu and of the toolbar, in their order.
    fn windows(&mut self) -> [WindowToggle<'_>; 8] {
        [
            WindowToggle {
                label: "Inspector",
                shortcut: SC_INSPECTOR,
                tip: "the selected texel's footprint, its lobes and every method's lobe \
                      (a click on a pane selects a texel)",
                open: self.inspector,
            },
            WindowToggle {
                label: "Error plot",
                shortcut: SC_PLOT,
                tip: "every method's error against the MIP level",
                open: self.plot,
            },
            WindowToggle {
                label: "Cost curve",
                shortcut: SC_COST,
                tip: "supersampling's error against time, with every method",
                open: self.cost,
            },
            WindowToggle {
                label: "Shadows",
                shortcut: SC_SHADOWS,
                tip: "the surface shadowing itself: the true lit fraction and every \
                      horizon-map and shadow-map method, the shadows on the panes, the \
                      light's elevation",
                open: self.shadows,
            },
            WindowToggle {
                label: "Colour",
                shortcut: SC_COLOUR,
                tip: "colour that follows the normals: the ground truth, the albedo filtered \
                      on its own, the methods that carry colour, the colour-shading covariance",
                open: self.colour,
            },
            WindowToggle {
                label: "Environment",
                shortcut: SC_ENV,
                tip: "light from an environment (a sky, a park, your own HDR): its quadrature \
                      ground truth and every method's one-lookup answer",
                open: self.env,
            },
            WindowToggle {
                label: "Shimmer",
                shortcut: SC_SHIMMER,
                tip: "the camera path's frames measured: every method's temporal-difference \
                      error against supersampling's, fresh and fixed, and a flicker map",
                open: self.shimmer,
            },
            WindowToggle {
                label: "Parallax",
                shortcut: SC_PARALLAX,
                tip: "parallax and masking towards the viewer: the truth where each ray meets \
                      the relief, its floor, and every method under every parallax method",
                open: self.parallax,
            },
        ]
    }
}

/// What the shell reads and changes this frame.
pub struct Shell<'a> {
    pub settings: &'a mut Settings,
    /// Name of the GPU renderer's adapter, when there is one.
    pub gpu: Option<&'a str>,
    pub toggles: Toggles<'a>,
    pub out: &'a mut Vec<Action>,
}

/// A menu item: a button with its shortcut on the right; true when clicked (the menu
/// closes then).
fn item(ui: &mut egui::Ui, text: &str, shortcut: Option<&KeyboardShortcut>) -> bool {
    let mut b = Button::new(text);
    if let Some(s) = shortcut {
        b = b.shortcut_text(shortcut_text(ui.ctx(), s));
    }
    let clicked = ui.add(b).clicked();
    if clicked {
        ui.close();
    }
    clicked
}

/// A menu item that is checked when `on`; a click flips `on`.
fn check_item(ui: &mut egui::Ui, on: &mut bool, text: &str, shortcut: &KeyboardShortcut) {
    let b = Button::selectable(*on, text).shortcut_text(shortcut_text(ui.ctx(), shortcut));
    if ui.add(b).clicked() {
        *on = !*on;
        ui.close();
    }
}

impl Shell<'_> {
    /// The menu bar.
    pub fn menu_bar(&mut self, ui: &mut egui::Ui) {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| self.file_menu(ui));
            ui.menu_button("View", |ui| self.view_menu(ui));
            ui.menu_button("Windows", |ui| {
                for w in self.toggles.windows() {
                    check_item(ui, w.open, w.label, &w.shortcut);
                }
            });
            ui.menu_button("Lessons", |ui| {
                // The argument of the survey, one step at a time (windows/lessons.rs).
                for (i, s) in crate::app::lessons::STEPS.iter().enumerate() {
                    if ui.button(s.title).clicked() {
                        self.out.push(Action::Lesson(i));
                        ui.close();
                    }
                }
            });
            ui.menu_button("Help", |ui| self.help_menu(ui));
        });
    }

    fn file_menu(&mut self, ui: &mut egui::Ui) {
        if item(ui, "Open…", Some(&SC_OPEN)) {
            self.out.push(Action::OpenDialog);
        }
        let recent = &self.settings.recent;
        ui.add_enabled_ui(!recent.is_empty(), |ui| {
            ui.menu_button("Open recent", |ui| {
                for r in recent {
                    if item(ui, &crate::app::settings::shown_path(r), None) {
                        self.out.push(Action::OpenPath(r.into()));
                    }
                }
            })
            .response
            .on_disabled_hover_text("no file opened yet");
        });
        ui.separator();
        // A builtin is made with its own heights and no colour or roughness map.
        let file = !self.settings.map.is_builtin();
        let why = "the current map is a builtin: open a file first";
        for (text, action) in [
            ("Colour map…", Action::PickColourMap),
            ("Roughness map…", Action::PickRoughnessMap),
        ] {
            if ui
                .add_enabled(file, Button::new(text))
                .on_disabled_hover_text(why)
                .clicked()
            {
                self.out.push(action);
                ui.close();
            }
        }
        if ui
            .button("Height map…")
            .on_hover_text("open a file of heights: the normals come from its slopes")
            .clicked()
        {
            self.out.push(Action::PickHeightMap);
            ui.close();
        }
        ui.separator();
        if item(ui, "Save PNG", Some(&SC_SAVE)) {
            self.out.push(Action::SavePng);
        }
        if item(ui, "Save EXR", Some(&SC_EXR)) {
            self.out.push(Action::SaveExr);
        }
        if item(ui, "Export for engine…", Some(&SC_EXPORT)) {
            self.out.push(Action::ExportEngine);
        }
        ui.separator();
        if item(ui, "Quit", Some(&SC_QUIT)) {
            ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
        }
    }

    fn view_menu(&mut self, ui: &mut egui::Ui) {
        let s = &mut *self.settings;
        let view = shortcut_text(ui.ctx(), &SC_VIEW);
        for (mode, text) in [
            (ViewMode::TexelAligned, "Texel-aligned"),
            (ViewMode::Perspective, "Perspective"),
        ] {
            let b = Button::selectable(s.view == mode, text).shortcut_text(view.as_str());
            if ui.add(b).clicked() {
                s.view = mode;
                ui.close();
            }
        }
        crate::app::panels::shape::menu(ui, s, self.out);
        if item(ui, "Coarser MIP level", Some(&SC_NEXT)) {
            self.out.push(Action::StepLevel(1));
        }
        if item(ui, "Finer MIP level", Some(&SC_PREV)) {
            self.out.push(Action::StepLevel(-1));
        }
        ui.separator();
        self.motion_items(ui);
        ui.separator();
        let s = &mut *self.settings;
        check_item(ui, &mut s.heatmap, "Error heatmaps", &SC_HEAT);
        let flip = ui
            .add(Button::selectable(s.flip, "FLIP in the labels"))
            .on_hover_text(
                "the texel-aligned view's labels give NVIDIA's perceptual difference beside \
                 the relative RMSE: each pane against the ground truth, both tone-mapped as \
                 shown, at FLIP's default viewing (67 pixels per degree); see docs/flip.md",
            );
        if flip.clicked() {
            s.flip = !s.flip;
            ui.close();
        }
        ui.menu_button("Aspect", |ui| {
            for a in Aspect::ALL {
                if ui
                    .add(Button::selectable(s.aspect == a, a.label()))
                    .clicked()
                {
                    s.aspect = a;
                    ui.close();
                }
            }
        });
        ui.add_enabled_ui(self.gpu.is_some(), |ui| {
            let b = Button::selectable(s.gpu_panes, "Draw panes on the GPU");
            let r = ui
                .add(b)
                .on_disabled_hover_text("no GPU renderer: the panes are drawn from CPU renders");
            if r.clicked() {
                s.gpu_panes = !s.gpu_panes;
                ui.close();
            }
        });
    }

    /// The View menu's playback: play or pause, a step either way, the path and its
    /// speed (the perspective view's; the transport bar above its panes has the same).
    fn motion_items(&mut self, ui: &mut egui::Ui) {
        let s = &mut *self.settings;
        let perspective = s.view == ViewMode::Perspective && !s.on_shape();
        let why = if s.on_shape() {
            "camera paths are the plane's: a shape turns under its orbit camera (View > Shape > \
             Plane for the paths)"
        } else {
            "the camera path moves the perspective view's camera: switch to it (V)"
        };
        ui.add_enabled_ui(perspective, |ui| {
            let m = &mut s.motion;
            let text = if m.playing { "Pause" } else { "Play" };
            let b = Button::selectable(m.playing, text)
                .shortcut_text(shortcut_text(ui.ctx(), &SC_PLAY));
            if ui.add(b).on_disabled_hover_text(why).clicked() {
                m.playing = !m.playing;
                ui.close();
            }
            for (text, sc, d) in [
                ("Previous frame", &SC_FRAME_PREV, -1),
                ("Next frame", &SC_FRAME_NEXT, 1),
            ] {
                let b = Button::new(text).shortcut_text(shortcut_text(ui.ctx(), sc));
                if ui.add(b).on_disabled_hover_text(why).clicked() {
                    m.playing = false;
                    m.step(d);
                    ui.close();
                }
            }
            ui.menu_button("Camera path", |ui| {
                for k in ndfscope_core::render::paths::PathKind::ALL {
                    let b = Button::selectable(m.path == k, k.name());
                    if ui.add(b).on_hover_text(k.describe()).clicked() {
                        m.set_kind(k);
                        ui.close();
                    }
                }
                ui.separator();
                let mut speed = m.speed;
                if ui
                    .add(
                        egui::Slider::new(&mut speed, 0.25..=4.0)
                            .logarithmic(true)
                            .text("speed"),
                    )
                    .changed()
                {
                    m.speed = speed;
                    m.sanitize();
                }
            })
            .response
            .on_disabled_hover_text(why);
        });
    }

    fn help_menu(&mut self, ui: &mut egui::Ui) {
        check_item(ui, self.toggles.help, "Shortcuts", &SC_HELP);
        ui.separator();
        ui.label(egui::RichText::new("The methods").weak());
        for (i, m) in METHODS.iter().enumerate() {
            if ui
                .button(m.info.name)
                .on_hover_text("its explanation")
                .clicked()
            {
                self.out.push(Action::MethodInfo(i));
                ui.close();
            }
        }
    }
}

/// The toolbar: one toggle per window, each reachable in one click.
pub fn toolbar(ui: &mut egui::Ui, mut toggles: Toggles) {
    ui.horizontal(|ui| {
        for w in toggles.windows() {
            let tip = format!("{} ({})", w.tip, shortcut_text(ui.ctx(), &w.shortcut));
            ui.toggle_value(w.open, w.label).on_hover_text(tip);
        }
        ui.separator();
        ui.toggle_value(toggles.help, "Shortcuts")
            .on_hover_text(format!(
                "the keyboard shortcuts ({})",
                shortcut_text(ui.ctx(), &SC_HELP)
            ));
    });
}
