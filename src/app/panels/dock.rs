//! The dock: the app's windows (cost curve, shadows, parallax, colour, environment, the shortcuts,
//! a method's explanation, the engine export, shimmer) open in a side panel beside the
//! panes, as the inspector does, so that no window covers the panes or their labels.
//! Several open at once stack in it, the one opened last on top, each under a header
//! with its title and a close button.

/// A window of the dock.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Tool {
    Cost,
    Shadows,
    Parallax,
    Colour,
    Environment,
    Shortcuts,
    Method,
    Export,
    Shimmer,
}

impl Tool {
    pub const ALL: [Tool; 9] = [
        Tool::Cost,
        Tool::Shadows,
        Tool::Parallax,
        Tool::Colour,
        Tool::Environment,
        Tool::Shortcuts,
        Tool::Method,
        Tool::Export,
        Tool::Shimmer,
    ];

    /// The title of its header (a method's explanation is titled by its method).
    pub fn title(self) -> &'static str {
        match self {
            Tool::Cost => "Cost curve",
            Tool::Shadows => "Shadows",
            Tool::Parallax => "Parallax and masking towards the viewer",
            Tool::Colour => "Colour that follows the normals",
            Tool::Environment => "Environment light",
            Tool::Shortcuts => "Keyboard shortcuts",
            Tool::Method => "Method",
            Tool::Export => "Export for engine",
            Tool::Shimmer => "Shimmer",
        }
    }
}

/// Which windows are in the dock, the one opened last first.
#[derive(Default)]
pub struct Dock {
    order: Vec<Tool>,
}

impl Dock {
    /// Bring the order up to date with which windows are open (each opened since the
    /// last frame goes on top); the windows to show, top first.
    pub fn sync(&mut self, open: &[(Tool, bool)]) -> Vec<Tool> {
        self.order
            .retain(|t| open.iter().any(|(o, is)| o == t && *is));
        for (t, is) in open {
            if *is && !self.order.contains(t) {
                self.order.insert(0, *t);
            }
        }
        self.order.clone()
    }

    /// The dock's first width: about half of what the side panel leaves, so that the
    /// panes keep the other half.
    pub fn default_width(ctx: &egui::Context) -> f32 {
        ((ctx.content_rect().width() - 280.0) * 0.5).clamp(340.0, 640.0)
    }
}

/// A window's header in the dock: its title and a close button. True when closed.
pub fn header(ui: &mut egui::Ui, title: &str) -> bool {
    ui.horizontal(|ui| {
        ui.heading(title);
        ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
            let r = ui.small_button("close");
            r.widget_info(|| {
                egui::WidgetInfo::labeled(egui::Role::Button, true, format!("close {title}"))
            });
            r.on_hover_text(format!("close {title}")).clicked()
        })
        .inner
    })
    .inner
}
