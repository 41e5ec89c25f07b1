//! The small windows: keyboard shortcuts (help) and a method's full explanation.

use ndfscope_core::methods::METHODS;

pub const SHORTCUTS: &[(&str, &str)] = &[
    ("Ctrl+O", "open a normal map"),
    ("Ctrl+S", "save the panes as PNG"),
    ("Ctrl+E", "save the panes' float values as EXR"),
    ("] / PageDown", "next (coarser) MIP level"),
    ("[ / PageUp", "previous (finer) MIP level"),
    ("V", "toggle texel-aligned / perspective view"),
    ("H", "toggle error heatmaps"),
    ("I", "show or hide the lobe inspector"),
    ("P", "show or hide the error-versus-level plot"),
    (
        "C",
        "show or hide supersampling's cost curve (perspective view)",
    ),
    ("F1", "this help"),
];

/// The help window: the shortcuts, how to navigate, and continuous redraw.
#[derive(Default)]
pub struct HelpWindow {
    pub open: bool,
    /// Redraw every frame, to measure the frame rate.
    pub continuous: bool,
}

impl HelpWindow {
    pub fn ui(&mut self, ctx: &egui::Context) {
        let mut open = self.open;
        egui::Window::new("Keyboard shortcuts")
            .open(&mut open)
            .resizable(false)
            .show(ctx, |ui| {
                egui::Grid::new("shortcuts").striped(true).show(ui, |ui| {
                    for (k, what) in SHORTCUTS {
                        ui.monospace(*k);
                        ui.label(*what);
                        ui.end_row();
                    }
                });
                ui.separator();
                ui.label(
                    "Scroll on a pane to zoom, drag to pan (all panes together); click a \
                     pane to inspect the texel under the pointer. Drop a file on the window \
                     to open it.",
                );
                ui.checkbox(&mut self.continuous, "redraw every frame")
                    .on_hover_text("to measure the frame rate: see the interval in the status bar");
            });
        self.open = open;
    }
}

/// A method's explanation, opened by a click on its pane's label.
#[derive(Default)]
pub struct MethodInfoWindow {
    /// Index into METHODS of the method shown.
    pub method: Option<usize>,
}

impl MethodInfoWindow {
    pub fn ui(&mut self, ctx: &egui::Context) {
        let Some(i) = self.method else { return };
        let Some(m) = METHODS.get(i) else {
            self.method = None;
            return;
        };
        let mut open = true;
        egui::Window::new(m.info.name)
            .id(egui::Id::unique("method-info"))
            .open(&mut open)
            .default_width(460.0)
            .show(ctx, |ui| {
                egui::ScrollArea::vertical()
                    .max_height(480.0)
                    .show(ui, |ui| {
                        ui.label(m.info.doc());
                    });
            });
        if !open {
            self.method = None;
        }
    }
}
