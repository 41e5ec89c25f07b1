//! The Shimmer window's plot (TDE against spp on log-log axes: supersampling's fresh
//! and fixed curves, each method a horizontal line with its band) and its lines of
//! figures per method: the drawing of a [`Measured`], apart from the window's state.

use super::Measured;
use crate::app::windows::cost_curve::{axis_label, log_marks, pow10};
use egui::Color32;
use egui_plot::{HoverPosition, Line, LineStyle, Plot, Points, Polygon, Text};
use ndfscope_core::measure::cost_curve::Equivalent;
use ndfscope_core::measure::temporal::{self, Pattern};
use ndfscope_core::methods::METHODS;

const FRESH: Color32 = Color32::from_rgb(150, 150, 150);
const FIXED: Color32 = Color32::from_rgb(200, 170, 110);

pub fn method_color(i: usize) -> Color32 {
    crate::app::widgets::series_color(i)
}

/// The plot: supersampling's fresh and fixed curves, each method a horizontal line at its
/// TDE with a band of ±2 standard errors. Returns the points left out (TDE 0).
pub fn plot(ui: &mut egui::Ui, m: &Measured) -> usize {
    let mut left_out = 0;
    let curve = |pat: Pattern, left_out: &mut usize| -> Vec<(usize, [f64; 2])> {
        m.curve
            .iter()
            .filter(|p| p.pattern == pat)
            .filter_map(|p| {
                let q = [(p.spp as f64).log10(), p.tde.log10()];
                let ok = q[1].is_finite();
                if !ok {
                    *left_out += 1;
                }
                ok.then_some((p.spp, q))
            })
            .collect()
    };
    let fresh = curve(Pattern::Fresh, &mut left_out);
    let fixed = curve(Pattern::Fixed, &mut left_out);
    let x_hi = m
        .curve
        .iter()
        .map(|p| (p.spp as f64).log10())
        .fold(0.0f64, f64::max)
        .max(0.5);
    let lines: Vec<(usize, f64, Option<[f64; 2]>)> = m
        .methods
        .iter()
        .filter_map(|x| {
            let y = x.figures.tde.log10();
            if !y.is_finite() {
                left_out += 1;
                return None;
            }
            let (lo, hi) = (x.figures.tde_low.log10(), x.figures.tde_high.log10());
            Some((
                x.index,
                y,
                (lo.is_finite() && hi.is_finite()).then_some([lo, hi]),
            ))
        })
        .collect();
    let fmt = |h: &HoverPosition<'_>| {
        let p = match h {
            HoverPosition::NearDataPoint { position, .. } => position,
            HoverPosition::Elsewhere { position } => position,
        };
        Some(format!("{} spp\nTDE {}", pow10(p.x), pow10(p.y)))
    };
    // A few pixels from the dock's edge: the y axis's label is drawn at the plot's edge,
    // and the dock's clip would cut its letters' tops.
    let margin = egui::Margin {
        left: 4,
        ..Default::default()
    };
    egui::Frame::NONE.inner_margin(margin).show(ui, |ui| {
        Plot::new("shimmer")
            .height(300.0)
            .legend(egui_plot::Legend::default().position(egui_plot::Corner::RightTop))
            .x_axis_label("supersampling's samples per pixel (log scale)")
            .y_axis_label("TDE, debiased (log scale)")
            .x_grid_spacer(log_marks)
            .y_grid_spacer(log_marks)
            .x_axis_formatter(axis_label)
            .y_axis_formatter(axis_label)
            .label_formatter(fmt)
            .allow_scroll(false)
            .show(ui, |p| {
                for (name, pts, col, style) in [
                    (
                        "supersampling, fresh samples",
                        &fresh,
                        FRESH,
                        LineStyle::Solid,
                    ),
                    (
                        "supersampling, fixed samples",
                        &fixed,
                        FIXED,
                        LineStyle::dashed_loose(),
                    ),
                ] {
                    let v: Vec<[f64; 2]> = pts.iter().map(|c| c.1).collect();
                    p.line(
                        Line::new(name, v.clone())
                            .color(col)
                            .width(2.0)
                            .style(style),
                    );
                    p.points(Points::new(name, v).color(col).radius(3.0));
                }
                for (n, q) in &fresh {
                    p.text(
                        Text::new("", (*q).into(), format!("{n}"))
                            .color(FRESH)
                            .anchor(egui::Align2::LEFT_BOTTOM),
                    );
                }
                // Each method's name on its line, side by side from the left (where the
                // curves are far above: the methods' lines lie close together).
                for (k, (i, y, band)) in lines.iter().enumerate() {
                    let info = &METHODS[*i].info;
                    let col = method_color(*i);
                    if let Some([lo, hi]) = band {
                        p.polygon(
                            Polygon::new(
                                "",
                                vec![[0.0, *lo], [x_hi, *lo], [x_hi, *hi], [0.0, *hi]],
                            )
                            .fill_color(col.gamma_multiply(0.15))
                            .stroke(egui::Stroke::NONE),
                        );
                    }
                    p.line(
                        Line::new(info.name, vec![[0.0, *y], [x_hi, *y]])
                            .color(col)
                            .width(2.0),
                    );
                    let x = x_hi * (0.03 + 0.16 * k as f64);
                    p.text(
                        Text::new("", [x, *y].into(), info.id)
                            .color(col)
                            .anchor(egui::Align2::LEFT_BOTTOM),
                    );
                }
            });
    });
    left_out
}

/// One line per method: TDE ± its standard error, the still error, static and shimmer
/// where defined, and its temporal equivalent spp on each curve.
pub fn method_lines(ui: &mut egui::Ui, m: &Measured, timings: bool) {
    let eq = |q: &Option<Equivalent>, what: &str| match q {
        Some(q) => format!(
            "{:.1} spp {what}{}",
            q.equivalent_spp,
            if q.extrapolated {
                " (extrapolated)"
            } else {
                ""
            }
        ),
        None => format!("no {what} equivalent"),
    };
    for x in &m.methods {
        let f = &x.figures;
        let info = &METHODS[x.index].info;
        let split = match (f.static_, f.shimmer) {
            (Some(st), Some(sh)) => format!(
                ", static {st:.3} · shimmer {sh:.3}{}",
                if f.split_clamped {
                    " (a clamp acted)"
                } else {
                    ""
                }
            ),
            _ => String::new(),
        };
        let time = if timings {
            format!(", {:.1} ms a frame", x.seconds_per_frame * 1e3)
        } else {
            String::new()
        };
        ui.colored_label(
            method_color(x.index),
            format!(
                "{}: TDE {:.3} ± {:.3} (2 SE: {:.3} to {:.3}), still {:.3}{split}{time}; \
                 shimmers like {} and {} supersampling",
                info.name,
                f.tde,
                f.tde_std_error,
                f.tde_low,
                f.tde_high,
                f.still_rel_rmse_mean,
                eq(&x.fresh, "fresh"),
                eq(&x.fixed, "fixed"),
            ),
        );
    }
    for e in &m.failed {
        ui.colored_label(ui.visuals().error_fg_color, format!("not rendered: {e}"));
    }
    if !temporal::falls_monotonically(&m.curve, Pattern::Fixed) {
        ui.weak(
            "The fixed pattern's TDE does not fall at every N (a fixed pattern's aliasing \
             need not): its equivalent is the first crossing.",
        );
    }
}
