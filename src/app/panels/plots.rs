//! The error-versus-MIP-level plot: relative RMSE of every method against the exact
//! ground truth in the texel-aligned view, at the current shading, per level
//! (computed in the background with the CPU renderer); on a map with colour, the
//! independent floor's curve beside them (dashed).

use crate::app::jobs::compute::ErrorCurves;
use ndfscope_core::methods::METHODS;

/// The plot panel; the curves themselves are background work (`Work::curves`).
#[derive(Default)]
pub struct PlotPanel {
    pub open: bool,
}

impl PlotPanel {
    /// `busy`: the curves are being computed; `level`: the level shown in the panes.
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        curves: Option<&ErrorCurves>,
        busy: bool,
        level: usize,
    ) {
        ui.horizontal(|ui| {
            ui.strong("Relative RMSE versus MIP level");
            ui.weak("(texel-aligned, every texel of each level, current shading)");
            if busy {
                ui.spinner();
            }
        });
        let Some(c) = curves else {
            ui.label("baking every method and computing the curves…");
            return;
        };
        egui_plot::Plot::new("error-vs-level")
            .legend(egui_plot::Legend::default())
            .x_axis_label("MIP level")
            .y_axis_label("relative RMSE")
            .allow_scroll(false)
            .show(ui, |p| {
                for (i, pts) in &c.curves {
                    p.line(egui_plot::Line::new(METHODS[*i].info.name, pts.clone()).width(2.0));
                    p.points(
                        egui_plot::Points::new(METHODS[*i].info.name, pts.clone()).radius(3.0),
                    );
                }
                if let Some(f) = &c.floor {
                    // The least error of any method that filters the albedo on its own.
                    let name = "independent floor (R_k albedo × exact shading)";
                    p.line(
                        egui_plot::Line::new(name, f.clone())
                            .width(2.0)
                            .style(egui_plot::LineStyle::dashed_loose()),
                    );
                }
                p.vline(egui_plot::VLine::new("current level", level as f64));
            });
    }
}
