//! The grid of panes: each method and the ground truth at the current view, labelled
//! with its name and its relative RMSE, optionally as an error heatmap. Scroll zooms and
//! drag pans every pane at once; a click selects the texel under the pointer.
//!
//! Panes are drawn from images of the CPU reference renderer (computed in the
//! background, uploaded as textures); `PaneDraw` is the one place that knows how, so
//! another renderer (paint callbacks) only changes it. `PanesView` owns the textures and
//! the pane size; what it reads of the rest of the app is an `AppView`, and what it
//! changes goes back as actions.

pub mod gpu;
pub mod perspective;
pub mod saving;
pub mod shape;
pub mod view;

use view::{AppView, ReferenceTextures, Textures, fit};

mod solo;
// What a GPU pane draws: its description for the renderer (a part of this module).
mod gpu_desc;

#[cfg(test)]
pub use gpu_desc::gpu_desc;
use gpu_desc::gpu_pane;
pub use solo::Solo;
use solo::show_solo;

use crate::app::action::Action;
use crate::app::jobs::compute::{Loaded, Rendered, ViewKey};
use crate::app::jobs::converge::RefKey;
use crate::app::jobs::data::Source;
use crate::app::panels::inspector::Selection;
use crate::app::settings::{Settings, ViewMode};
use crate::app::work::Work;
use egui::emath::GuiRounding as _;
use egui::{Color32, Rect, Sense, Vec2, pos2, vec2};
use ndfscope_core::methods::METHODS;
use ndfscope_core::parallax::methods::ParallaxMethod;
use ndfscope_core::render::curved::ShapeView;

/// The panes' part of the app: textures of the latest CPU render and the pane size.
pub struct PanesView {
    textures: Textures,
    reference: ReferenceTextures,
    /// The reference state the reference textures show.
    shown_generation: Option<u64>,
    /// The render generation the textures show.
    generation: Option<u64>,
    /// Pane size in points from the last frame.
    pub pane_size: Vec2,
    /// One pane alone (double click), with its wipe.
    pub solo: Solo,
    /// A click that selects a texel once no second click follows.
    pub pending: PendingClick,
    /// Every pane had its picture in the last frame.
    pub complete: bool,
}

impl Default for PanesView {
    fn default() -> Self {
        PanesView {
            textures: Textures::default(),
            reference: ReferenceTextures::default(),
            shown_generation: None,
            generation: None,
            pane_size: vec2(320.0, 320.0),
            solo: Solo::default(),
            pending: PendingClick::default(),
            complete: false,
        }
    }
}

impl PanesView {
    /// Draw the panes; a click, a drag or a scroll becomes an action.
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        settings: &Settings,
        work: &Work,
        selection: Option<Selection>,
        gpu_drawn: bool,
        parallax: Option<&'static ParallaxMethod>,
        out: &mut Vec<Action>,
    ) {
        if self.generation != Some(work.rendered_generation) {
            self.generation = Some(work.rendered_generation);
            if let Some(r) = &work.rendered {
                self.textures.update(ui.ctx(), r);
            }
        }
        if self.shown_generation != Some(work.shown_generation) {
            self.shown_generation = Some(work.shown_generation);
            if let Some(s) = &work.shown {
                self.reference.update(ui.ctx(), s);
            }
        }
        let key = work.surface_id().map(|id| {
            RefKey::new(id, settings.shading, settings.render_camera()).on(settings.shape())
        });
        let app = AppView {
            settings,
            loaded: work.loaded.as_ref(),
            rendered: work.rendered.as_ref(),
            shown: key.and_then(|k| work.shown_for(&k)),
            any_shown: work.shown.is_some(),
            reference_error: work.reference_error.as_deref(),
            selection,
            // A shape's panes are the CPU's (the GPU draws the plane).
            gpu: gpu_drawn && !settings.on_shape(),
            parallax: parallax.filter(|_| gpu_drawn && settings.view == ViewMode::TexelAligned),
            textures: &self.textures,
            reference: &self.reference,
        };
        self.complete = settings.pane_sources().iter().all(|&s| app.has_picture(s));
        if let Some(size) = show(&app, &mut self.solo, &mut self.pending, ui, out) {
            self.pane_size = size;
        }
    }
}

/// How a pane's picture maps to the screen.
enum PaneDraw {
    /// Texel-aligned: the UV rectangle of the level image shown in the pane.
    Texel { uv: Rect },
    /// Perspective: the image fitted in this rectangle.
    Fit { image: Rect },
}

/// Height of a pane's label: the method's name on one line, its figures on the next.
const LABEL_H: f32 = 36.0;
/// Space between panes.
const GAP: f32 = 6.0;

/// The grid of `n` cells of width over height `aspect`, each with its label above,
/// as large as `avail` allows: (columns, picture size).
pub fn grid(n: usize, avail: Vec2, aspect: f32) -> (usize, Vec2) {
    let mut best = (1, vec2(32.0, 32.0 / aspect), 0.0f32);
    for cols in 1..=n.max(1) {
        let rows = n.div_ceil(cols);
        let w = (avail.x - GAP * (cols - 1) as f32) / cols as f32;
        let h = (avail.y - GAP * (rows - 1) as f32) / rows as f32 - LABEL_H;
        let pic_w = w.min(h * aspect);
        if pic_w <= 0.0 {
            continue;
        }
        let size = vec2(pic_w, pic_w / aspect);
        if size.x * size.y > best.2 {
            best = (cols, size, size.x * size.y);
        }
    }
    (
        best.0,
        vec2(best.1.x.max(32.0), best.1.y.max(32.0 / aspect)),
    )
}

/// What the grid of panes and the single pane share of one frame's interaction.
#[derive(Default)]
struct Input {
    drag: Vec2,
    scroll: f32,
    /// A click on a picture (its rect, where).
    clicked: Option<(Rect, egui::Pos2)>,
    /// A double click on a pane.
    double: Option<Source>,
}

/// One pane: its label above `rect`'s top and its picture in `rect`, clipped to `clip`
/// (the whole picture, or one side of a wipe); a click, a double click, a drag or a
/// scroll goes into `input`.
fn one_pane(
    app: &AppView,
    ui: &mut egui::Ui,
    rect: Rect,
    src: Source,
    ppp: f32,
    input: &mut Input,
    out: &mut Vec<Action>,
) {
    let label_rect =
        Rect::from_min_size(rect.min - vec2(0.0, LABEL_H), vec2(rect.width(), LABEL_H));
    pane_label(app, ui, label_rect, src, out);
    let resp = ui
        .allocate_rect(rect, Sense::click_and_drag())
        .on_hover_cursor(egui::CursorIcon::Crosshair);
    resp.widget_info(|| {
        egui::WidgetInfo::labeled(egui::Role::Image, true, format!("pane: {}", src.name()))
    });
    draw_pane(app, ui, rect, rect, src, ppp);
    interact(ui, &resp, rect, src, input);
    selection_marker(app, ui, rect, ppp);
}

fn interact(ui: &egui::Ui, resp: &egui::Response, rect: Rect, src: Source, input: &mut Input) {
    if resp.dragged() {
        input.drag += resp.drag_delta();
    }
    if resp.hovered() {
        input.scroll += ui.input(|i| i.smooth_scroll_delta.y);
    }
    if resp.double_clicked() {
        input.double = Some(src);
    } else if resp.clicked()
        && let Some(p) = resp.interact_pointer_pos()
    {
        input.clicked = Some((rect, p));
    }
}

fn selection_marker(app: &AppView, ui: &egui::Ui, rect: Rect, ppp: f32) {
    if let Some(sel) = app.selection
        && let Some(p) = selection_on_screen(app, rect, sel.pos, ppp)
    {
        let painter = ui.painter_at(rect);
        painter.circle_stroke(p, 5.0, (1.5, Color32::from_rgb(0, 220, 255)));
    }
}

/// Draw the panes; returns their picture size (None when no pane is switched on).
fn show(
    app: &AppView,
    solo: &mut Solo,
    pending: &mut PendingClick,
    ui: &mut egui::Ui,
    out: &mut Vec<Action>,
) -> Option<Vec2> {
    let sources = app.settings.pane_sources();
    if sources.is_empty() {
        ui.label("No pane is switched on: tick a method in the side panel.");
        return None;
    }
    if solo.source.is_some_and(|s| !sources.contains(&s)) {
        *solo = Solo::default();
    }
    if solo.against.is_some_and(|s| !sources.contains(&s)) {
        solo.against = None;
    }
    let ppp = ui.ctx().pixels_per_point();
    let aspect = app.settings.aspect.value();
    let mut input = Input::default();
    let size = match solo.source {
        Some(src) => show_solo(app, solo, src, &sources, ui, ppp, &mut input, out),
        None => {
            let start = ui.cursor().min;
            let avail = ui.available_size();
            let n = sources.len();
            let (cols, pic) = grid(n, avail, aspect);
            let rows = n.div_ceil(cols);
            let used = vec2(
                cols as f32 * pic.x + GAP * (cols - 1) as f32,
                rows as f32 * (pic.y + LABEL_H) + GAP * (rows - 1) as f32,
            );
            // The grid centred in the space the panes have.
            let origin = start + ((avail - used) * 0.5).max(Vec2::ZERO);
            // The ground truth first: the GPU's error displays read its current image.
            let mut order: Vec<usize> = (0..n).collect();
            order.sort_by_key(|&i| sources[i] != Source::GroundTruth);
            for idx in order {
                let (c, r) = (idx % cols, idx / cols);
                let top_left = origin
                    + vec2(
                        c as f32 * (pic.x + GAP),
                        r as f32 * (pic.y + LABEL_H + GAP) + LABEL_H,
                    );
                // Rounded as egui rounds the rect it allocates: the picture is drawn,
                // and a click mapped to a texel, in the rect the pointer hits.
                let rect = Rect::from_min_size(top_left, pic).round_ui();
                one_pane(app, ui, rect, sources[idx], ppp, &mut input, out);
            }
            ui.allocate_rect(Rect::from_min_size(start, avail), Sense::hover());
            pic
        }
    };
    if input.drag != Vec2::ZERO || input.scroll != 0.0 {
        out.push(Action::Navigate {
            drag: input.drag,
            scroll: input.scroll,
            ppp,
        });
    }
    if let Some(src) = input.double {
        // A double click opens the pane alone, and in it goes back to the grid.
        *solo = match solo.source {
            Some(_) => Solo::default(),
            None => Solo {
                source: Some(src),
                against: (src != Source::GroundTruth).then_some(Source::GroundTruth),
                at: 0.5,
            },
        };
        pending.click = None;
    } else if let Some((rect, p)) = input.clicked
        && let Some((pos, level)) = screen_to_texel(app, rect, p, ppp)
    {
        // A click selects once it is clear that it is not the first of a double click
        // (the inspector it opens moves the panes under the pointer).
        let now = ui.input(|i| i.time);
        pending.click = Some((now, pos, level));
    }
    if let Some((t, pos, level)) = pending.click {
        let now = ui.input(|i| i.time);
        let delay = ui.ctx().options(|o| o.input_options.max_double_click_delay);
        if now - t > delay {
            pending.click = None;
            out.push(Action::Select { pos, level });
        } else {
            ui.ctx()
                .request_repaint_after(std::time::Duration::from_secs_f64(
                    delay - (now - t) + 0.01,
                ));
        }
    }
    Some(size)
}

/// A click on a picture, waiting to be a selection: (when, level-0 position, level).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PendingClick {
    pub click: Option<(f64, [f32; 2], usize)>,
}

/// The figures of a pane's label, e.g. "rel. RMSE 12.3%" or "total 41% · NDF 8%".
fn figures(app: &AppView, src: Source) -> String {
    if let Source::Method(i) = src
        && let Some(l) = app.loaded
    {
        match &l.bakes[i] {
            None => return "baking…".into(),
            Some(Err(_)) => return "unavailable".into(),
            Some(Ok(_)) => {}
        }
    }
    if app.perspective() {
        return crate::app::panes::perspective::figures_text(app, src);
    }
    let pane = app
        .rendered
        .and_then(|r| r.panes.iter().find(|p| p.source == src));
    match (src, pane.and_then(|p| p.metrics)) {
        (Source::GroundTruth, _) => "reference (exact)".to_string(),
        (_, Some(m)) => match pane.and_then(|p| p.flip).filter(|_| app.settings.flip) {
            Some(f) => format!("rel. RMSE {:.1}% · FLIP {f:.3}", m.rel_rmse * 100.0),
            None => format!("rel. RMSE {:.1}%", m.rel_rmse * 100.0),
        },
        (_, None) => match pane.and_then(|p| p.error.as_ref()) {
            Some(_) => "unavailable".into(),
            None => "…".into(),
        },
    }
}

/// The pane's name, or its method's id where the name is wider than the pane; on a
/// shape with a geometric AA rule, the rule after it ("Fit + tokuyoshi21").
fn fitting_name(ui: &egui::Ui, app: &AppView, src: Source, width: f32) -> String {
    let rule = app
        .rule_of(src)
        .map(shape::rule_short)
        .or(parallax_of(app, src));
    let with = |n: &str| match rule {
        Some(r) => format!("{n} + {r}"),
        None => n.to_string(),
    };
    let full = with(src.name());
    let font = egui::TextStyle::Body.resolve(ui.style());
    let w = ui.ctx().fonts_mut(|f| {
        f.layout_no_wrap(full.clone(), font, Color32::WHITE)
            .size()
            .x
    });
    match src {
        _ if w <= width => full,
        Source::Method(i) => with(METHODS[i].info.id),
        Source::GroundTruth => "reference".to_string(),
    }
}

/// The parallax method a method pane is drawn under (None: `none`, and the ground
/// truth, which stays GT).
fn pane_parallax(app: &AppView, src: Source) -> Option<&'static ParallaxMethod> {
    app.parallax.filter(|_| src != Source::GroundTruth)
}

/// [`pane_parallax`]'s id.
fn parallax_of(app: &AppView, src: Source) -> Option<&'static str> {
    pane_parallax(app, src).map(|m| m.id)
}

/// A pane's label: its name on the first line, its figures on the second; the full
/// text, the figures' meaning and the method's explanation in the tooltip.
fn pane_label(app: &AppView, ui: &mut egui::Ui, rect: Rect, src: Source, out: &mut Vec<Action>) {
    let fig = figures(app, src);
    let mut child = ui.new_child(
        egui::UiBuilder::new()
            .max_rect(rect)
            .layout(egui::Layout::top_down(egui::Align::Min)),
    );
    child.spacing_mut().item_spacing.y = 0.0;
    let resp = child
        .add(
            egui::Label::new(
                egui::RichText::new(fitting_name(ui, app, src, rect.width())).strong(),
            )
            .truncate()
            .sense(Sense::click()),
        )
        .union(
            child.add(
                egui::Label::new(egui::RichText::new(&fig).monospace())
                    .truncate()
                    .sense(Sense::click()),
            ),
        );
    resp.widget_info(|| {
        // (On a shape the rule follows the name, as the pane's name line shows it; in
        // the texel-aligned view the parallax method.)
        let rule = app
            .rule_of(src)
            .map(shape::rule_short)
            .or(parallax_of(app, src))
            .map(|r| format!(" + {r}"));
        egui::WidgetInfo::labeled(
            egui::Role::Label,
            true,
            format!("{fig} — {}{}", src.name(), rule.unwrap_or_default()),
        )
    });
    if app.perspective() {
        return crate::app::panes::perspective::label_tooltip(app, resp, src, &fig, out);
    }
    let pane = app
        .rendered
        .and_then(|r| r.panes.iter().find(|p| p.source == src));
    let how = metrics_note(app);
    let resp = match src {
        Source::Method(i) => {
            let doc = METHODS[i].info.doc();
            let m = pane.and_then(|p| p.metrics);
            let extra = pane.and_then(|p| p.error.clone());
            resp.on_hover_ui(|ui| {
                ui.set_max_width(440.0);
                ui.strong(format!("{} — {fig}", src.name()));
                if let Some(s) = app.rendered.and_then(|r| r.shadows.as_ref()) {
                    ui.label(format!("shadowed by {}", s.vis_ids[i]));
                }
                if let Some(m) = m {
                    ui.label(format!(
                        "RMSE {:.4}, RMSE / peak {:.2}%, mean ratio {:.3}",
                        m.rmse,
                        m.peak_rmse * 100.0,
                        m.mean_ratio
                    ));
                }
                if let Some(f) = pane.and_then(|p| p.flip).filter(|_| app.settings.flip) {
                    ui.label(format!(
                        "FLIP {f:.4}: NVIDIA's perceptual difference (LDR) of this pane against \
                         the ground truth's, both as shown (exposure {:+.1} EV, Reinhard, sRGB), \
                         the mean over the pane's pixels in [0, 1] (0: no visible difference), \
                         at FLIP's default of 67 pixels per degree (a 0.7 m, 3840 pixel wide \
                         monitor seen from 0.7 m), one texel a pixel",
                        app.settings.exposure
                    ));
                }
                if let Some(e) = extra {
                    ui.colored_label(ui.visuals().error_fg_color, e);
                }
                if let Some(p) = app.parallax {
                    ui.label(format!(
                        "read under parallax method {} ({}); the figures are the method's \
                         without parallax (the Parallax window puts it against GT*)",
                        p.id, p.name
                    ));
                }
                ui.weak(&how);
                ui.separator();
                ui.label(doc);
                ui.weak("(click for the full text in a window; double-click the picture to view it alone)");
            })
        }
        Source::GroundTruth => resp.on_hover_text(format!(
            "{}\nGround truth: R_k of the shaded level-0 texels, exact.\n{how}{}",
            src.name(),
            match app.parallax {
                Some(p) => format!(
                    "\nThe ground truth stays GT under {}: the truth with parallax and \
                     masking (GT*) is in the Parallax window.",
                    p.id
                ),
                None => String::new(),
            }
        )),
    };
    if resp.clicked()
        && let Source::Method(i) = src
    {
        out.push(Action::MethodInfo(i));
    }
}

fn metrics_note(app: &AppView) -> String {
    match app.rendered.as_ref().map(|r| r.view.clone()) {
        Some(ViewKey::Shape(v)) => format!(
            "Errors over the pixels of the {} that are not edge pixels, computed at {}x{} \
             pixels, against the supersampled reference on the shape.",
            v.shape.info.name.to_lowercase(),
            v.cam.width,
            v.cam.height
        ),
        Some(ViewKey::Perspective(cam)) => format!(
            "Errors over the whole perspective image, computed at {}x{} pixels (reduced \
             resolution; the pane shows that image scaled), against the supersampled \
             ground truth.",
            cam.width, cam.height
        ),
        Some(ViewKey::TexelAligned { level }) => {
            let base = format!(
                "Errors over every texel of level {level}, against the exact ground truth."
            );
            match app.rendered.and_then(|r| r.shadows.as_ref()) {
                Some(_) => format!(
                    "{base} With shadows: each method's shading times its visibility method's \
                     lit fraction, against the shadowed ground truth R_k[V_x shade_x] (the \
                     Shadows window has the figures of the visibility alone)."
                ),
                None => base,
            }
        }
        None => String::new(),
    }
}

/// A pane's picture in `rect`, drawn only inside `clip`; while the camera path plays,
/// the reference pane's caption says that it is a few samples a frame.
fn draw_pane(app: &AppView, ui: &egui::Ui, rect: Rect, clip: Rect, src: Source, ppp: f32) {
    draw_picture(app, ui, rect, clip, src, ppp);
    if app.playing() && src == Source::GroundTruth {
        let image = fit(rect, &app.settings.render_camera());
        crate::app::panes::perspective::playing_caption(app, &ui.painter_at(clip), image);
    }
}

fn draw_picture(app: &AppView, ui: &egui::Ui, rect: Rect, clip: Rect, src: Source, ppp: f32) {
    let painter = ui.painter_at(clip);
    painter.rect_filled(clip, 0.0, Color32::from_gray(12));
    let note = |text: &str| {
        painter.text(
            clip.center(),
            egui::Align2::CENTER_CENTER,
            text,
            egui::FontId::proportional(13.0),
            Color32::GRAY,
        );
    };
    if let (Source::Method(i), Some(l)) = (src, app.loaded) {
        match &l.bakes[i] {
            None => return note("baking…"),
            Some(Err(e)) => return note(e),
            Some(Ok(_)) => {}
        }
    }
    // While playing, the reference pane and the heatmaps are the frame's own renders
    // (drawn as in the other view); paused, the converging reference's.
    if app.perspective()
        && !app.playing()
        && crate::app::panes::perspective::draw(app, &painter, rect, src)
    {
        return;
    }
    if app.gpu_drawn() && app.loaded.is_some() {
        return gpu_pane(app, &painter, rect, src, ppp);
    }
    let Some(r) = &app.rendered else {
        return note("rendering…");
    };
    let heat = app.settings.heatmap && src != Source::GroundTruth;
    let Some(tex) = app.textures.get(src, heat) else {
        let msg = r
            .panes
            .iter()
            .find(|p| p.source == src)
            .and_then(|p| p.error.clone())
            .unwrap_or_else(|| "rendering…".into());
        return note(&msg);
    };
    match pane_draw(app, r, rect, ppp) {
        PaneDraw::Texel { uv } => {
            painter.image(tex.id(), rect, uv, Color32::WHITE);
        }
        PaneDraw::Fit { image } => {
            painter.image(
                tex.id(),
                image,
                Rect::from_min_max(pos2(0.0, 0.0), pos2(1.0, 1.0)),
                Color32::WHITE,
            );
        }
    }
}

fn pane_draw(app: &AppView, r: &Rendered, rect: Rect, ppp: f32) -> PaneDraw {
    match r.view {
        ViewKey::TexelAligned { level } => {
            let Some(l) = &app.loaded else {
                return PaneDraw::Texel {
                    uv: Rect::from_min_max(pos2(0.0, 0.0), pos2(1.0, 1.0)),
                };
            };
            let (mw, mh) = (l.prepared.map.width as f32, l.prepared.map.height as f32);
            let (w, h) = l.prepared.level_size(level);
            let c = app.center();
            let z = app.settings.zoom;
            // Pane half size in level-k texels.
            let hx = rect.width() * 0.5 * ppp / z;
            let hy = rect.height() * 0.5 * ppp / z;
            let (cu, cv) = (c[0] / mw, c[1] / mh);
            PaneDraw::Texel {
                uv: Rect::from_min_max(
                    pos2(cu - hx / w as f32, cv - hy / h as f32),
                    pos2(cu + hx / w as f32, cv + hy / h as f32),
                ),
            }
        }
        ViewKey::Perspective(cam) | ViewKey::Shape(ShapeView { cam, .. }) => PaneDraw::Fit {
            image: fit(rect, &cam),
        },
    }
}

/// Pan and zoom by a drag and a scroll over the panes (screen points, `ppp` pixels per
/// point).
pub fn navigate(s: &mut Settings, loaded: Option<&Loaded>, drag: Vec2, scroll: f32, ppp: f32) {
    if drag == Vec2::ZERO && scroll == 0.0 {
        return;
    }
    let Some(l) = loaded else { return };
    if s.on_shape() {
        // A shape turns under an orbit camera.
        let min = s.orbit_min_distance();
        return shape::orbit(&mut s.shape.orbit, drag, scroll, min);
    }
    match s.view {
        ViewMode::TexelAligned => {
            let (w, _) = l.prepared.level_size(s.level);
            let texel0 = l.prepared.map.width as f32 / w as f32;
            let mut c = s.center.unwrap_or([
                l.prepared.map.width as f32 / 2.0,
                l.prepared.map.height as f32 / 2.0,
            ]);
            c[0] -= drag.x * ppp / s.zoom * texel0;
            c[1] -= drag.y * ppp / s.zoom * texel0;
            s.center = Some(c);
            if scroll != 0.0 {
                s.zoom = (s.zoom * (scroll * 0.005).exp()).clamp(0.05, 64.0);
            }
        }
        ViewMode::Perspective => {
            let cam = &mut s.camera;
            let az = cam.azimuth_deg.to_radians();
            let k = cam.distance * 0.003 * cam.tile;
            let (right, fwd) = (
                glam::Vec2::new(az.cos(), -az.sin()),
                glam::Vec2::new(az.sin(), az.cos()),
            );
            cam.target += -right * drag.x * k + fwd * drag.y * k;
            if scroll != 0.0 {
                cam.distance = (cam.distance * (-scroll * 0.003).exp()).clamp(0.05, 200.0);
            }
        }
    }
}

/// Where a level-0 position shows in a pane (texel-aligned view only).
fn selection_on_screen(app: &AppView, rect: Rect, pos: [f32; 2], ppp: f32) -> Option<egui::Pos2> {
    let r = app.rendered.as_ref()?;
    let ViewKey::TexelAligned { level } = r.view else {
        return None;
    };
    let l = app.loaded.as_ref()?;
    let (w, _) = l.prepared.level_size(level);
    let texel0 = l.prepared.map.width as f32 / w as f32;
    let c = app.center();
    let s = app.settings.zoom / (ppp * texel0);
    let p = rect.center() + vec2((pos[0] - c[0]) * s, (pos[1] - c[1]) * s);
    rect.contains(p).then_some(p)
}

/// The level-0 position and the level under a screen point of a pane.
fn screen_to_texel(
    app: &AppView,
    rect: Rect,
    p: egui::Pos2,
    ppp: f32,
) -> Option<([f32; 2], usize)> {
    let r = app.rendered.as_ref()?;
    let l = app.loaded.as_ref()?;
    let (mw, mh) = (l.prepared.map.width, l.prepared.map.height);
    match pane_draw(app, r, rect, ppp) {
        PaneDraw::Texel { .. } => {
            let ViewKey::TexelAligned { level } = r.view else {
                return None;
            };
            let (w, _) = l.prepared.level_size(level);
            let texel0 = mw as f32 / w as f32;
            let d = (p - rect.center()) * ppp / app.settings.zoom * texel0;
            let c = app.center();
            Some((
                [
                    (c[0] + d.x).rem_euclid(mw as f32),
                    (c[1] + d.y).rem_euclid(mh as f32),
                ],
                level,
            ))
        }
        PaneDraw::Fit { image } => {
            let cam = r.view.camera()?;
            if !image.contains(p) {
                return None;
            }
            let px = (p.x - image.min.x) / image.width() * cam.width as f32;
            let py = (p.y - image.min.y) / image.height() * cam.height as f32;
            if let ViewKey::Shape(view) = &r.view {
                return shape::texel_at(view, &l.prepared, px, py);
            }
            let (t, _, lod) = ndfscope_core::render::lod_at(&cam, px, py, mw, mh)?;
            let level = lod
                .round()
                .clamp(0.0, (l.prepared.level_count() - 1) as f32) as usize;
            Some((
                [t.x.rem_euclid(mw as f32), t.y.rem_euclid(mh as f32)],
                level,
            ))
        }
    }
}

/// While the perspective view's camera path plays: the reference pane's samples per
/// pixel and the seed of the current frame (fresh samples every frame).
pub fn play_reference(s: &Settings) -> Option<(u32, u64)> {
    (s.view == ViewMode::Perspective && s.motion.playing && !s.on_shape()).then(|| {
        (
            s.motion.play_spp,
            ndfscope_core::measure::temporal::frame_seed(0x5eed, s.motion.frame),
        )
    })
}
