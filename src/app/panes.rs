//! The grid of panes: each method and the ground truth at the current view, labelled
//! with its name and its relative RMSE, optionally as an error heatmap. Scroll zooms and
//! drag pans every pane at once; a click selects the texel under the pointer.
//!
//! Panes are drawn from images of the CPU reference renderer (computed in the
//! background, uploaded as textures); `PaneDraw` is the one place that knows how, so
//! another renderer (paint callbacks) only changes it. `PanesView` owns the textures and
//! the pane size; what it reads of the rest of the app is an `AppView`, and what it
//! changes goes back as actions.

use super::Action;
use super::compute::{Loaded, Rendered, Source, ViewKey};
use super::converge::{RefKey, Shown};
use super::inspector::Selection;
use super::perspective::ReferenceTextures;
use super::settings::{Settings, ViewMode};
use super::work::Work;
use egui::{Color32, Rect, Sense, TextureHandle, TextureOptions, Vec2, pos2, vec2};
use ndfscope_core::methods::METHODS;

/// Textures of the latest rendered panes.
#[derive(Default)]
pub struct Textures {
    radiance: Vec<(Source, Option<TextureHandle>, Option<TextureHandle>)>,
}

impl Textures {
    pub fn update(&mut self, ctx: &egui::Context, r: &Rendered) {
        let opts = TextureOptions {
            magnification: egui::TextureFilter::Nearest,
            minification: egui::TextureFilter::Linear,
            wrap_mode: match r.view {
                ViewKey::TexelAligned { .. } => egui::TextureWrapMode::Repeat,
                ViewKey::Perspective(_) => egui::TextureWrapMode::ClampToEdge,
            },
            mipmap_mode: None,
        };
        self.radiance = r
            .panes
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let load = |img: &Option<egui::ColorImage>, what: &str| {
                    img.as_ref()
                        .map(|c| ctx.load_texture(format!("pane-{i}-{what}"), c.clone(), opts))
                };
                (p.source, load(&p.radiance, "rad"), load(&p.heat, "heat"))
            })
            .collect();
    }

    fn get(&self, src: Source, heat: bool) -> Option<&TextureHandle> {
        self.radiance
            .iter()
            .find(|t| t.0 == src)
            .and_then(|t| if heat { t.2.as_ref() } else { t.1.as_ref() })
    }
}

/// The panes' part of the app: textures of the latest CPU render and the pane size.
pub struct PanesView {
    textures: Textures,
    reference: ReferenceTextures,
    /// The reference state the reference textures show.
    shown_generation: Option<u64>,
    /// The render generation the textures show.
    generation: Option<u64>,
    /// Pane size in points from the last frame (sizes the perspective renders).
    pub pane_size: Vec2,
}

impl Default for PanesView {
    fn default() -> Self {
        PanesView {
            textures: Textures::default(),
            reference: ReferenceTextures::default(),
            shown_generation: None,
            generation: None,
            pane_size: vec2(320.0, 320.0),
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
        let key = work
            .loaded
            .as_ref()
            .map(|l| RefKey::new(l.map_id, settings.shading, settings.render_camera()));
        let app = AppView {
            settings,
            loaded: work.loaded.as_ref(),
            rendered: work.rendered.as_ref(),
            shown: key.and_then(|k| work.shown_for(&k)),
            any_shown: work.shown.is_some(),
            reference_error: work.reference_error.as_deref(),
            selection,
            gpu: gpu_drawn,
            textures: &self.textures,
            reference: &self.reference,
        };
        if let Some(size) = show(&app, ui, out) {
            self.pane_size = size;
        }
    }
}

/// What drawing the panes reads of the app, for one frame.
pub struct AppView<'a> {
    pub settings: &'a Settings,
    pub loaded: Option<&'a Loaded>,
    pub rendered: Option<&'a Rendered>,
    /// The perspective view's reference and figures, when they are of the current view.
    pub shown: Option<&'a Shown>,
    /// Some reference state is there (perhaps of an earlier view, shown while the new
    /// one starts).
    pub any_shown: bool,
    pub reference_error: Option<&'a str>,
    pub selection: Option<Selection>,
    gpu: bool,
    textures: &'a Textures,
    pub reference: &'a ReferenceTextures,
}

impl AppView<'_> {
    /// Panes are drawn by the GPU renderer (else from the CPU renders).
    pub fn gpu_drawn(&self) -> bool {
        self.gpu
    }

    /// Level-0 texel coordinates at the centre of the panes.
    pub fn center(&self) -> [f32; 2] {
        center(self.settings, self.loaded)
    }

    pub fn perspective(&self) -> bool {
        self.settings.view == ViewMode::Perspective
    }
}

/// Level-0 texel coordinates at the centre of the panes: the settings' centre, or the
/// map's.
pub fn center(settings: &Settings, loaded: Option<&Loaded>) -> [f32; 2] {
    settings.center.unwrap_or_else(|| match loaded {
        Some(l) => [
            l.prepared.map.width as f32 / 2.0,
            l.prepared.map.height as f32 / 2.0,
        ],
        None => [0.0, 0.0],
    })
}

/// How a pane's picture maps to the screen.
enum PaneDraw {
    /// Texel-aligned: the UV rectangle of the level image shown in the pane.
    Texel { uv: Rect },
    /// Perspective: the image fitted in this rectangle.
    Fit { image: Rect },
}

/// Draw the panes; returns their size (None when no pane is switched on).
fn show(app: &AppView, ui: &mut egui::Ui, out: &mut Vec<Action>) -> Option<Vec2> {
    let sources = app.settings.pane_sources();
    if sources.is_empty() {
        ui.label("No pane is switched on: tick a method in the side panel.");
        return None;
    }
    let avail = ui.available_size();
    let n = sources.len();
    // Columns that make the panes as large (and as square) as possible.
    let gap = 6.0;
    let label_h = 22.0;
    let mut best = (1, 0.0f32);
    for cols in 1..=n {
        let rows = n.div_ceil(cols);
        let w = (avail.x - gap * (cols - 1) as f32) / cols as f32;
        let h = (avail.y - gap * (rows - 1) as f32) / rows as f32 - label_h;
        let side = w.min(h);
        if side > best.1 {
            best = (cols, side);
        }
    }
    let cols = best.0;
    let rows = n.div_ceil(cols);
    let pane_w = ((avail.x - gap * (cols - 1) as f32) / cols as f32).max(32.0);
    let pane_h = ((avail.y - gap * (rows - 1) as f32) / rows as f32 - label_h).max(32.0);
    let origin = ui.cursor().min;
    let ppp = ui.ctx().pixels_per_point();

    // One interaction for all panes: zoom and pan are shared.
    let mut drag = Vec2::ZERO;
    let mut scroll = 0.0;
    let mut clicked: Option<(usize, egui::Pos2)> = None;
    // The ground truth first: the GPU's error displays read its current image.
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by_key(|&i| sources[i] != Source::GroundTruth);
    for idx in order {
        let src = sources[idx];
        let (c, r) = (idx % cols, idx / cols);
        let top_left = origin
            + vec2(
                c as f32 * (pane_w + gap),
                r as f32 * (pane_h + label_h + gap),
            );
        let label_rect = Rect::from_min_size(top_left, vec2(pane_w, label_h));
        let rect = Rect::from_min_size(top_left + vec2(0.0, label_h), vec2(pane_w, pane_h));
        pane_label(app, ui, label_rect, src, out);
        let resp = ui
            .allocate_rect(rect, Sense::click_and_drag())
            .on_hover_cursor(egui::CursorIcon::Crosshair);
        resp.widget_info(|| {
            egui::WidgetInfo::labeled(egui::Role::Image, true, format!("pane: {}", src.name()))
        });
        draw_pane(app, ui, rect, src, ppp);
        if resp.dragged() {
            drag += resp.drag_delta();
        }
        if resp.hovered() {
            scroll += ui.input(|i| i.smooth_scroll_delta.y);
        }
        if resp.clicked()
            && let Some(p) = resp.interact_pointer_pos()
        {
            clicked = Some((idx, p));
        }
        if let Some(sel) = app.selection
            && let Some(p) = selection_on_screen(app, rect, sel.pos, ppp)
        {
            let painter = ui.painter_at(rect);
            painter.circle_stroke(p, 5.0, (1.5, Color32::from_rgb(0, 220, 255)));
        }
    }
    ui.allocate_rect(
        Rect::from_min_size(origin, vec2(avail.x, avail.y)),
        Sense::hover(),
    );
    if drag != Vec2::ZERO || scroll != 0.0 {
        out.push(Action::Navigate { drag, scroll, ppp });
    }
    if let Some((idx, p)) = clicked {
        let (c, r) = (idx % cols, idx / cols);
        let top_left = origin
            + vec2(
                c as f32 * (pane_w + gap),
                r as f32 * (pane_h + label_h + gap),
            );
        let rect = Rect::from_min_size(top_left + vec2(0.0, label_h), vec2(pane_w, pane_h));
        if let Some((pos, level)) = screen_to_texel(app, rect, p, ppp) {
            out.push(Action::Select { pos, level });
        }
    }
    Some(vec2(pane_w, pane_h))
}

fn pane_label(app: &AppView, ui: &mut egui::Ui, rect: Rect, src: Source, out: &mut Vec<Action>) {
    if app.perspective() {
        return super::perspective::label(app, ui, rect, src, out);
    }
    let pane = app
        .rendered
        .and_then(|r| r.panes.iter().find(|p| p.source == src));
    let err = match (src, pane.and_then(|p| p.metrics)) {
        (Source::GroundTruth, _) => "reference".to_string(),
        (_, Some(m)) => format!("rel. RMSE {:.1}%", m.rel_rmse * 100.0),
        (_, None) => match pane.and_then(|p| p.error.as_ref()) {
            Some(_) => "unavailable".into(),
            None => "…".into(),
        },
    };
    let text = format!("{err} — {}", src.name());
    let mut child = ui.new_child(egui::UiBuilder::new().max_rect(rect));
    let resp = child.add(
        egui::Label::new(egui::RichText::new(text).strong())
            .truncate()
            .sense(Sense::click()),
    );
    let how = metrics_note(app);
    let resp = match src {
        Source::Method(i) => {
            let doc = METHODS[i].info.doc();
            let m = pane.and_then(|p| p.metrics);
            let extra = pane.and_then(|p| p.error.clone());
            resp.on_hover_ui(|ui| {
                ui.set_max_width(440.0);
                if let Some(m) = m {
                    ui.label(format!(
                        "RMSE {:.4}, RMSE / peak {:.2}%, mean ratio {:.3}",
                        m.rmse,
                        m.peak_rmse * 100.0,
                        m.mean_ratio
                    ));
                }
                if let Some(e) = extra {
                    ui.colored_label(ui.visuals().error_fg_color, e);
                }
                ui.weak(&how);
                ui.separator();
                ui.label(doc);
                ui.weak("(click for the full text in a window)");
            })
        }
        Source::GroundTruth => resp.on_hover_text(format!(
            "Ground truth: R_k of the shaded level-0 texels, exact.\n{how}"
        )),
    };
    if resp.clicked()
        && let Source::Method(i) = src
    {
        out.push(Action::MethodInfo(i));
    }
}

fn metrics_note(app: &AppView) -> String {
    match app.rendered.as_ref().map(|r| r.view) {
        Some(ViewKey::Perspective(cam)) => format!(
            "Errors over the whole perspective image, computed at {}x{} pixels (reduced \
             resolution; the pane shows that image scaled), against the supersampled \
             ground truth.",
            cam.width, cam.height
        ),
        Some(ViewKey::TexelAligned { level }) => {
            format!("Errors over every texel of level {level}, against the exact ground truth.")
        }
        None => String::new(),
    }
}

fn draw_pane(app: &AppView, ui: &egui::Ui, rect: Rect, src: Source, ppp: f32) {
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 0.0, Color32::from_gray(12));
    if app.perspective() && super::perspective::draw(app, &painter, rect, src) {
        return;
    }
    if app.gpu_drawn() && app.loaded.is_some() {
        return gpu_pane(app, &painter, rect, src, ppp);
    }
    let Some(r) = &app.rendered else {
        painter.text(
            rect.center(),
            egui::Align2::CENTER_CENTER,
            "rendering…",
            egui::FontId::proportional(14.0),
            Color32::GRAY,
        );
        return;
    };
    let heat = app.settings.heatmap && src != Source::GroundTruth;
    let Some(tex) = app.textures.get(src, heat) else {
        let msg = r
            .panes
            .iter()
            .find(|p| p.source == src)
            .and_then(|p| p.error.clone())
            .unwrap_or_else(|| "rendering…".into());
        painter.text(
            rect.center(),
            egui::Align2::CENTER_CENTER,
            msg,
            egui::FontId::proportional(13.0),
            Color32::GRAY,
        );
        return;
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
        ViewKey::Perspective(cam) => PaneDraw::Fit {
            image: fit(rect, &cam),
        },
    }
}

/// The rectangle in which a perspective image of camera `cam` is drawn in `rect`.
pub fn fit(rect: Rect, cam: &ndfscope_core::scene::Perspective) -> Rect {
    let aspect = cam.width as f32 / cam.height as f32;
    let size = if rect.width() / rect.height() > aspect {
        vec2(rect.height() * aspect, rect.height())
    } else {
        vec2(rect.width(), rect.width() / aspect)
    };
    Rect::from_center_size(rect.center(), size)
}

/// Pan and zoom by a drag and a scroll over the panes (screen points, `ppp` pixels per
/// point).
pub fn navigate(s: &mut Settings, loaded: Option<&Loaded>, drag: Vec2, scroll: f32, ppp: f32) {
    if drag == Vec2::ZERO && scroll == 0.0 {
        return;
    }
    let Some(l) = loaded else { return };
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
            let ViewKey::Perspective(cam) = r.view else {
                return None;
            };
            if !image.contains(p) {
                return None;
            }
            let px = (p.x - image.min.x) / image.width() * cam.width as f32;
            let py = (p.y - image.min.y) / image.height() * cam.height as f32;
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

/// A pane as a paint callback of the GPU renderer.
fn gpu_pane(app: &AppView, painter: &egui::Painter, rect: Rect, src: Source, ppp: f32) {
    use super::gpu_panes as g;
    let s = &app.settings;
    let (view, target) = match s.view {
        ViewMode::TexelAligned => (
            ndfscope_gpu::View::TexelAligned {
                level: s.level,
                center: glam::Vec2::from(app.center()),
                zoom: s.zoom,
            },
            rect,
        ),
        ViewMode::Perspective => {
            // The render camera's shape; the GPU renders it at the pane's pixels.
            let target = fit(rect, &s.render_camera());
            (ndfscope_gpu::View::Perspective(s.camera), target)
        }
    };
    let peak = app.rendered.as_ref().map(|r| r.peak).unwrap_or(1.0);
    let heat = s.heatmap && src != Source::GroundTruth;
    let desc = ndfscope_gpu::PaneDesc {
        source: g::source_of(src),
        view,
        shading: s.shading,
        spp: s.spp,
        seed: 0x5eed,
        exposure: s.exposure,
        display: g::display(heat, s.heat_scale, peak),
        width: (target.width() * ppp).round().max(1.0) as u32,
        height: (target.height() * ppp).round().max(1.0) as u32,
    };
    painter.add(egui_wgpu::Callback::new_paint_callback(
        target,
        g::PaneCallback {
            index: g::pane_index(src),
            desc,
        },
    ));
}
