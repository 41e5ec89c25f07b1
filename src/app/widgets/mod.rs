//! Small painted widgets: a direction picker on the hemisphere, a density image on the
//! inspector's hemisphere grid, and a rotatable 3D view of a lobe; the budget's dialog
//! (budget.rs) and the pictures' rows (pictures.rs).

pub mod budget;
pub mod pictures;

use egui::{Color32, Pos2, Sense, Stroke, vec2};
use glam::Vec3;

/// Drag on a disk (the hemisphere seen from above) to set a unit direction with z > 0.
/// Returns true when the direction changed.
pub fn direction_picker(ui: &mut egui::Ui, label: &str, dir: &mut Vec3, size: f32) -> bool {
    let (rect, resp) = ui.allocate_exact_size(vec2(size, size), Sense::click_and_drag());
    resp.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Slider, true, label));
    let c = rect.center();
    let r = size * 0.5 - 4.0;
    let painter = ui.painter_at(rect);
    let visuals = ui.visuals();
    painter.circle_filled(c, r, visuals.extreme_bg_color);
    for f in [1.0 / 3.0, 2.0 / 3.0] {
        // Elevation circles at 60 and 30 degrees above the horizon.
        let e = (90.0f32 * (1.0 - f)).to_radians();
        painter.circle_stroke(c, r * e.cos(), Stroke::new(0.5, visuals.weak_text_color()));
    }
    painter.circle_stroke(c, r, Stroke::new(1.0, visuals.text_color()));
    painter.line_segment(
        [c - vec2(r, 0.0), c + vec2(r, 0.0)],
        Stroke::new(0.5, visuals.weak_text_color()),
    );
    painter.line_segment(
        [c - vec2(0.0, r), c + vec2(0.0, r)],
        Stroke::new(0.5, visuals.weak_text_color()),
    );
    let mut changed = false;
    if (resp.dragged() || resp.clicked())
        && let Some(p) = resp.interact_pointer_pos()
    {
        let mut d = (p - c) / r;
        d.y = -d.y;
        let len = d.length();
        if len > 0.995 {
            d *= 0.995 / len;
        }
        let z = (1.0 - d.length_sq()).max(0.0).sqrt();
        let n = Vec3::new(d.x, d.y, z).normalize();
        if n != *dir {
            *dir = n;
            changed = true;
        }
    }
    let d = dir.normalize_or(Vec3::Z);
    let p = c + vec2(d.x, -d.y) * r;
    painter.circle_filled(p, 5.0, Color32::from_rgb(255, 200, 40));
    painter.text(
        rect.left_top() + vec2(2.0, 0.0),
        egui::Align2::LEFT_TOP,
        label,
        egui::FontId::proportional(11.0),
        visuals.text_color(),
    );
    let elev = d.z.clamp(-1.0, 1.0).asin().to_degrees();
    let az = d.y.atan2(d.x).to_degrees();
    resp.on_hover_text(format!(
        "{label}: ({:.2}, {:.2}, {:.2}), elevation {elev:.0}°, azimuth {az:.0}°\nDrag to move it (seen from above; +y is up the map).",
        d.x, d.y, d.z
    ));
    changed
}

/// A density on the hemisphere grid (n x n, NaN outside) as a colour image, `max`
/// mapping to the top of the scale.
pub fn density_image(values: &[f32], n: usize, max: f32) -> egui::ColorImage {
    let mut img = egui::ColorImage::filled([n, n], Color32::TRANSPARENT);
    for (px, v) in img.pixels.iter_mut().zip(values) {
        let [r, g, b] = ndfscope_core::export::color::density_color(*v, max);
        *px = Color32::from_rgb(r, g, b);
    }
    img
}

/// Rotation of the 3D lobe view (yaw and pitch, radians).
#[derive(Clone, Copy, Debug)]
pub struct LobeView {
    pub yaw: f32,
    pub pitch: f32,
    /// Which lobe: None = ground truth, Some(i) = i-th method of the inspection.
    pub which: Option<usize>,
}

impl Default for LobeView {
    fn default() -> Self {
        LobeView {
            yaw: 0.6,
            pitch: 0.9,
            which: None,
        }
    }
}

/// The lobe r(h) = f(h) / max f over the grid as a wireframe surface over the upper
/// hemisphere, rotated by dragging.
pub fn lobe_3d(ui: &mut egui::Ui, view: &mut LobeView, values: &[f32], n: usize, size: f32) {
    let (rect, resp) = ui.allocate_exact_size(vec2(size, size), Sense::drag());
    resp.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Image, true, "3D lobe view"));
    if resp.dragged() {
        let d = resp.drag_delta();
        view.yaw += d.x * 0.01;
        view.pitch = (view.pitch + d.y * 0.01).clamp(-1.5, 1.5);
    }
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 4.0, ui.visuals().extreme_bg_color);
    let max = values
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(0.0f32, f32::max);
    if max <= 0.0 {
        return;
    }
    let grid = ndfscope_core::measure::inspect::HemiGrid::new(n);
    let (cy, sy, cp, sp) = (
        view.yaw.cos(),
        view.yaw.sin(),
        view.pitch.cos(),
        view.pitch.sin(),
    );
    let c = rect.center() + vec2(0.0, size * 0.18);
    let scale = size * 0.42;
    let project = |p: Vec3| -> Pos2 {
        // Yaw about z, then pitch about the screen x axis; z up on screen.
        let x = p.x * cy - p.y * sy;
        let y = p.x * sy + p.y * cy;
        let z = p.z;
        let yy = y * sp + z * cp;
        c + vec2(x, -yy) * scale
    };
    let point = |cx: usize, cyy: usize| -> Option<(Vec3, f32)> {
        let v = values[cyy * n + cx];
        let d = ndfscope_core::measure::inspect::HemiGrid::direction(grid.cell_centre(cx, cyy))?;
        v.is_finite().then_some((d * (v / max), v / max))
    };
    // Axes and the unit rim for orientation.
    let axis = Stroke::new(1.0, Color32::from_gray(110));
    painter.line_segment(
        [project(Vec3::ZERO), project(Vec3::X * 0.5)],
        Stroke::new(1.0, Color32::from_rgb(200, 80, 80)),
    );
    painter.line_segment(
        [project(Vec3::ZERO), project(Vec3::Y * 0.5)],
        Stroke::new(1.0, Color32::from_rgb(80, 200, 80)),
    );
    painter.line_segment(
        [project(Vec3::ZERO), project(Vec3::Z * 1.1)],
        Stroke::new(1.0, Color32::from_rgb(90, 120, 230)),
    );
    let rim: Vec<Pos2> = (0..=64)
        .map(|i| {
            let a = i as f32 / 64.0 * std::f32::consts::TAU;
            project(Vec3::new(a.cos(), a.sin(), 0.0) * 0.5)
        })
        .collect();
    painter.add(egui::Shape::line(rim, axis));
    let step = (n / 32).max(1);
    for cyy in (0..n).step_by(step) {
        for cx in (0..n).step_by(step) {
            let Some((p, t)) = point(cx, cyy) else {
                continue;
            };
            let [r, g, b] = ndfscope_core::export::color::sequential(0.25 + 0.75 * t);
            let col = Color32::from_rgb(r, g, b);
            for (nx, ny) in [(cx + step, cyy), (cx, cyy + step)] {
                if nx < n
                    && ny < n
                    && let Some((q, _)) = point(nx, ny)
                {
                    painter.line_segment([project(p), project(q)], Stroke::new(1.0, col));
                }
            }
        }
    }
    painter.text(
        rect.left_bottom() + vec2(4.0, -4.0),
        egui::Align2::LEFT_BOTTOM,
        "drag to rotate",
        egui::FontId::proportional(10.0),
        ui.visuals().weak_text_color(),
    );
}

/// Colours for series told apart by index (plots' methods), distinct from grey.
pub const SERIES: [egui::Color32; 10] = [
    egui::Color32::from_rgb(230, 85, 13),
    egui::Color32::from_rgb(49, 130, 189),
    egui::Color32::from_rgb(49, 163, 84),
    egui::Color32::from_rgb(156, 39, 176),
    egui::Color32::from_rgb(214, 39, 40),
    egui::Color32::from_rgb(23, 190, 207),
    egui::Color32::from_rgb(188, 189, 34),
    egui::Color32::from_rgb(140, 86, 75),
    egui::Color32::from_rgb(227, 119, 194),
    egui::Color32::from_rgb(127, 127, 127),
];

/// The colour of series `i`.
pub fn series_color(i: usize) -> egui::Color32 {
    SERIES[i % SERIES.len()]
}
