//! The perspective view's panes: labels with each method's total and NDF error (both
//! debiased, MATH.md "Perspective view: the references and the split of the error"),
//! their tooltips, the converging reference's pane with its progress line, and the
//! heatmaps of either error. The figures come from converge.rs, at the view's render
//! size; what is drawn on screen never changes them.

use crate::app::action::Action;
use crate::app::jobs::converge::Shown;
use crate::app::jobs::data::Source;
use crate::app::panes::view::{AppView, fit};
use crate::app::settings::HeatKind;
use egui::{Color32, Rect, pos2, vec2};
use ndfscope_core::methods::METHODS;
use ndfscope_core::render::Lookup;

/// A relative error as a percentage: whole percents from 10%, one decimal below.
pub fn percent(x: f64) -> String {
    if !x.is_finite() {
        "∞%".into()
    } else if x >= 0.1 {
        format!("{:.0}%", x * 100.0)
    } else {
        format!("{:.1}%", x * 100.0)
    }
}

/// The reference pane's line while the camera path plays: "playing: 16 spp a frame,
/// noisy".
pub fn playing_text(app: &AppView) -> String {
    format!(
        "playing: {} spp a frame, noisy",
        app.settings.motion.play_spp
    )
}

/// A method pane's line while the camera path plays: "playing · frame 3 of 32".
fn playing_method_text(app: &AppView) -> String {
    let m = &app.settings.motion;
    format!("playing · frame {} of {}", m.frame, m.path().frames)
}

/// The caption of the reference pane's picture while the camera path plays.
pub fn playing_caption(app: &AppView, painter: &egui::Painter, image: Rect) {
    caption(painter, image, &playing_text(app));
}

/// The label's figures of a pane: "total 41% · NDF 8%", "reference 1024 spp ±0.9%";
/// while the camera path plays, what the pane shows instead (the figures come back on a
/// pause).
pub fn figures_text(app: &AppView, src: Source) -> String {
    if app.playing() {
        return match src {
            Source::GroundTruth => playing_text(app),
            Source::Method(_) => playing_method_text(app),
        };
    }
    let unavailable = app
        .rendered
        .and_then(|r| r.panes.iter().find(|p| p.source == src))
        .is_some_and(|p| p.error.is_some());
    match (src, app.shown) {
        (Source::GroundTruth, Some(s)) => format!(
            "reference {} spp ±{}",
            s.accum.spp(),
            percent(s.accum.rel_std_error)
        ),
        (Source::GroundTruth, None) => "reference …".into(),
        (Source::Method(_), _) if unavailable => "unavailable".into(),
        (Source::Method(_), Some(s)) => match s.figures.as_ref().and_then(|f| f.of(src)) {
            Some(f) => {
                // The sampler's filtering has no CPU counterpart: the figures are of the
                // rule it approximates (the CPU renders the probes in its place).
                let rule = if app.settings.camera.lookup == Lookup::Hardware {
                    " (of the probes)"
                } else {
                    ""
                };
                format!("total {} · NDF {}{rule}", percent(f.total), percent(f.ndf))
            }
            None => "…".into(),
        },
        (Source::Method(_), None) => "…".into(),
    }
}

/// The tooltip of a perspective pane's label (`fig`: its figures); a click on a
/// method's opens its explanation.
pub fn label_tooltip(
    app: &AppView,
    resp: egui::Response,
    src: Source,
    fig: &str,
    out: &mut Vec<Action>,
) {
    let cam = app.settings.render_camera();
    let size = format!("{}x{}", cam.width, cam.height);
    if app.playing() {
        let m = &app.settings.motion;
        let path = m.path();
        let what = match src {
            Source::GroundTruth => format!(
                "While the camera path plays, the reference pane is supersampled with {}                  fresh samples per pixel in every frame: noisy, unlike the converged                  reference of a paused view. Pause (Space) and it converges at the frame                  shown.",
                m.play_spp
            ),
            Source::Method(_) => "While the camera path plays the figures wait: pause                  (Space) and the reference converges at the frame shown, or measure the                  whole loop in the Shimmer window (M)."
                .to_string(),
        };
        let path_line = format!(
            "{} path, frame {} of {}, speed {}: {}.",
            path.kind.name(),
            m.frame,
            path.frames,
            path.speed,
            path.kind.describe()
        );
        let resp = resp.on_hover_ui(|ui| {
            ui.set_max_width(460.0);
            ui.strong(format!("{} — {fig}", src.name()));
            ui.label(what);
            ui.label(path_line);
        });
        if resp.clicked()
            && let Source::Method(i) = src
        {
            out.push(Action::MethodInfo(i));
        }
        return;
    }
    let resp = match src {
        Source::Method(i) => resp.on_hover_ui(|ui| {
            ui.set_max_width(460.0);
            ui.strong(format!("{} — {fig}", src.name()));
            method_tooltip(app, ui, src, &size);
            crate::app::panes::shape::method_lines(app, ui, i);
            if cam.lookup == Lookup::Hardware {
                ui.label(
                    "The hardware lookup is the GPU sampler's own filtering, which the CPU \
                     cannot reproduce: these figures are of the software rule it \
                     approximates (the probes, as the CPU renders it), while a GPU pane \
                     shows the sampler's picture. `ndfscope render --renderer gpu --lookup \
                     hardware` measures the sampler itself.",
                );
            }
            ui.separator();
            ui.label(METHODS[i].info.doc());
            ui.weak(
                "(click for the full text in a window; double-click the picture to view it alone)",
            );
        }),
        Source::GroundTruth => resp.on_hover_ui(|ui| {
            ui.set_max_width(460.0);
            ui.strong(format!("{} — {fig}", src.name()));
            reference_tooltip(app, ui, &size);
        }),
    };
    if resp.clicked()
        && let Source::Method(i) = src
    {
        out.push(Action::MethodInfo(i));
    }
}

fn reference_line(s: &Shown) -> String {
    format!(
        "Reference: {} samples per pixel, relative standard error {}.",
        s.accum.spp(),
        percent(s.accum.rel_std_error)
    )
}

fn method_tooltip(app: &AppView, ui: &mut egui::Ui, src: Source, size: &str) {
    let Some(s) = app.shown else {
        ui.label("The figures come once the reference has its first samples.");
        return;
    };
    let Some((fig, f)) = s.figures.as_ref().and_then(|fig| Some((fig, fig.of(src)?))) else {
        ui.label("The figures come once this method's image is rendered.");
        ui.label(reference_line(s));
        return;
    };
    ui.label(format!(
        "Total error {}: against the pixel reference (what supersampling converges to).",
        percent(f.total)
    ));
    ui.label(format!(
        "NDF error {}: against the footprint-matched reference of its own kernel (what a \
         perfect NDF would give with the same MIP taps).",
        percent(f.ndf)
    ));
    let kernel = fig.lookup.describe(fig.aniso);
    ui.label(format!(
        "Footprint error of the kernel ({kernel}): {}, what no NDF can remove (its \
         reference: large taps sampled {} times a pixel, relative standard error {}, {:.1} s).",
        percent(fig.footprint),
        crate::app::jobs::converge::FOOTPRINT_SPP,
        percent(fig.footprint_rel_std_error),
        fig.footprint_seconds
    ));
    ui.label(reference_line(s));
    ui.label(format!(
        "{} horizon pixels left out (of {}).",
        fig.horizon_pixels,
        s.accum.horizon.len()
    ));
    ui.weak(format!(
        "Relative RMSE over the pixels off the horizon, debiased for the references' noise \
         (MATH.md). Measured at the view's render size, {size}, on the CPU renderer, \
         whatever the pane's size on screen{}.",
        if app.gpu_drawn() {
            "; the pane is drawn by the GPU renderer"
        } else {
            ""
        }
    ));
}

fn reference_tooltip(app: &AppView, ui: &mut egui::Ui, size: &str) {
    let st = app.settings;
    ui.label(format!(
        "The pixel reference: the box average over each pixel of the level-0 texels under \
         it, estimated by stratified supersampling in two independent halves (so its \
         variance is known). It refines while the view rests, up to a relative standard \
         error of {} or {} samples per pixel, and starts again when the view, the map or \
         the shading changes.",
        percent(st.reference_target),
        st.reference_cap
    ));
    if let Some(s) = app.shown {
        ui.label(reference_line(s));
        ui.label(format!(
            "{} batches in {:.1} s (the last {:.0} ms); {} horizon pixels left out.",
            s.accum.batches,
            s.accum.seconds,
            s.accum.last_batch_seconds * 1000.0,
            s.accum.horizon.iter().filter(|h| **h).count()
        ));
    }
    crate::app::panes::shape::reference_lines(app, ui);
    ui.weak(format!(
        "Computed on the CPU at the view's render size, {size}, and drawn scaled; the \
         method panes' figures come from it."
    ));
}

/// Draw what the perspective view draws itself: the reference pane, and a method's
/// heatmap. False when the pane is a method's picture (drawn as in the other view).
pub fn draw(app: &AppView, painter: &egui::Painter, rect: Rect, src: Source) -> bool {
    let st = app.settings;
    let heat = st.heatmap && src != Source::GroundTruth;
    if src != Source::GroundTruth && !heat {
        return false;
    }
    let image = fit(rect, &st.render_camera());
    let uv = Rect::from_min_max(pos2(0.0, 0.0), pos2(1.0, 1.0));
    let tex = match src {
        Source::GroundTruth => app.any_shown.then_some(app.reference.radiance.as_ref()),
        _ => app
            .shown
            .is_some()
            .then(|| app.reference.heat(src, st.heat_kind)),
    }
    .flatten();
    match tex {
        Some(t) => {
            // An earlier view's reference, while this one starts: dimmed.
            let tint = if app.shown.is_some() {
                Color32::WHITE
            } else {
                Color32::from_gray(110)
            };
            painter.image(t.id(), image, uv, tint);
        }
        None => {
            let msg = match app.reference_error {
                Some(e) if src == Source::GroundTruth => e.to_string(),
                _ => "starting the reference…".into(),
            };
            painter.text(
                rect.center(),
                egui::Align2::CENTER_CENTER,
                msg,
                egui::FontId::proportional(13.0),
                Color32::GRAY,
            );
        }
    }
    if src == Source::GroundTruth {
        progress_line(app, painter, image);
    } else if heat {
        let what = match st.heat_kind {
            HeatKind::Total => "total error",
            HeatKind::Ndf => "NDF error",
        };
        caption(painter, image, what);
    }
    true
}

/// A line of text at the bottom of the picture, on a dark band.
fn caption(painter: &egui::Painter, image: Rect, text: &str) {
    caption_fitting(painter, image, &[text]);
}

/// The first of `texts` (longest first) that fits on the picture's bottom band, on a
/// dark band; the last one cut with "…" where none does (a small pane).
fn caption_fitting(painter: &egui::Painter, image: Rect, texts: &[&str]) {
    let band = Rect::from_min_max(pos2(image.min.x, image.max.y - 18.0), image.max);
    painter.rect_filled(band, 0.0, Color32::from_black_alpha(150));
    let font = egui::FontId::proportional(12.0);
    let colour = Color32::from_gray(220);
    let room = (band.width() - 12.0).max(1.0);
    let fits = texts.iter().find(|t| {
        painter
            .layout_no_wrap(t.to_string(), font.clone(), colour)
            .size()
            .x
            <= room
    });
    let mut job = egui::text::LayoutJob::simple_singleline(
        fits.or(texts.last()).unwrap_or(&"").to_string(),
        font,
        colour,
    );
    job.wrap = egui::text::TextWrapping::truncate_at_width(room);
    let galley = painter.layout_job(job);
    let at = band.left_center() + vec2(6.0, -galley.size().y / 2.0);
    painter.galley(at, galley, colour);
}

/// The reference's progress: a thin bar towards its target and a line of text.
fn progress_line(app: &AppView, painter: &egui::Painter, image: Rect) {
    let st = app.settings;
    let (target, cap) = (st.reference_target, st.reference_cap);
    let Some(s) = app.shown else {
        caption(painter, image, "reference: waiting for the view to rest");
        return;
    };
    let a = &s.accum;
    let f = a.progress(target, cap);
    let (spp, se) = (a.spp(), percent(a.rel_std_error));
    // The whole line, and shorter ones for a narrow pane.
    let texts = if !a.done(target, cap) {
        vec![
            format!("converging: {spp} spp, ±{se} (target {})", percent(target)),
            format!("converging: {spp} spp, ±{se}"),
            format!("{spp} spp, ±{se}"),
        ]
    } else if a.spp() >= cap && a.rel_std_error > target {
        vec![
            format!("at the cap: {spp} spp, ±{se}"),
            format!("{spp} spp, ±{se}"),
        ]
    } else {
        vec![
            format!("converged: {spp} spp, ±{se}"),
            format!("{spp} spp, ±{se}"),
        ]
    };
    let texts: Vec<&str> = texts.iter().map(String::as_str).collect();
    caption_fitting(painter, image, &texts);
    let bar = Rect::from_min_size(
        pos2(image.min.x, image.max.y - 3.0),
        vec2(image.width() * f, 3.0),
    );
    painter.rect_filled(bar, 0.0, Color32::from_rgb(0, 200, 120));
}
