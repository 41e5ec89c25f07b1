//! The small windows: keyboard shortcuts (help) and a method's full explanation, both
//! shown in the dock.

use crate::app::panels::shell::{SHORTCUTS, shortcut_text};
use ndfscope_core::methods::METHODS;

/// The help window: the shortcuts, how to navigate, and continuous redraw.
#[derive(Default)]
pub struct HelpWindow {
    pub open: bool,
    /// Redraw every frame, to measure the frame rate.
    pub continuous: bool,
}

impl HelpWindow {
    /// The window's contents (in the dock, while open).
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        egui::Grid::new("shortcuts").striped(true).show(ui, |ui| {
            for (keys, what) in SHORTCUTS {
                let keys: Vec<String> = keys.iter().map(|k| shortcut_text(ui.ctx(), k)).collect();
                ui.monospace(keys.join(" / "));
                ui.label(*what);
                ui.end_row();
            }
        });
        ui.separator();
        ui.label(
            "Scroll on a pane to zoom, drag to pan (all panes together); click a pane to \
             inspect the texel under the pointer. Drop a file on the window to open it.",
        );
        ui.checkbox(&mut self.continuous, "redraw every frame")
            .on_hover_text("to measure the frame rate: see the interval in the status bar");
    }
}

/// A method's explanation, opened by a click on its pane's label or from the Help menu.
#[derive(Default)]
pub struct MethodInfoWindow {
    /// Index into METHODS of the method shown.
    pub method: Option<usize>,
}

impl MethodInfoWindow {
    /// The window's contents (in the dock, while a method is chosen).
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        let Some(i) = self.method else { return };
        let Some(m) = METHODS.get(i) else {
            self.method = None;
            return;
        };
        ui.label(reflow(&m.info.doc()));
    }
}

/// A method's explanation with its paragraphs' lines joined, so that they wrap at the
/// dock's width (a line that starts a list item or is indented stays a line).
fn reflow(doc: &str) -> String {
    let mut out = String::new();
    let mut after_break = true;
    for line in doc.lines() {
        if line.trim().is_empty() {
            out.push_str("\n\n");
            after_break = true;
            continue;
        }
        if !after_break {
            let own_line = line.starts_with([' ', '-', '*', '|']);
            out.push(if own_line { '\n' } else { ' ' });
        }
        out.push_str(line);
        after_break = false;
    }
    out.trim().to_string()
}
