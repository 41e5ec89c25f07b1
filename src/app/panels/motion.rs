//! The perspective view's transport bar, above the panes: play and pause (Space), a step
//! either way (, and .), the scrubber over the path's frames, the path, its speed and the
//! reference pane's samples per pixel a frame while playing (MATH.md, "Motion: shimmer,
//! measured"). Every pane shows the same frame: frame t's camera is the path's camera t
//! of the settings' camera, on the CPU renders and the GPU panes alike. `Playback`
//! counts the frames shown while playing, for the rate the bar shows.

use crate::app::panels::shell::{SC_FRAME_NEXT, SC_FRAME_PREV, SC_PLAY, shortcut_text};
use crate::app::settings::{Motion, PLAY_SPP};
use egui::{Button, Slider};
use ndfscope_core::render::paths::PathKind;
use std::collections::VecDeque;
use web_time::Instant;

/// The frames shown while playing: the rate of the last seconds, and the whole run's.
#[derive(Default)]
pub struct Playback {
    /// When playing started and how many frames were shown since.
    run: Option<(Instant, u64)>,
    /// When each of the latest frames was shown.
    recent: VecDeque<Instant>,
    /// The last whole run: frames shown and seconds, once paused.
    pub last: Option<(u64, f64)>,
}

/// The rate is taken over the frames of the last this many seconds.
const WINDOW_S: f64 = 2.0;

impl Playback {
    /// Playing is on (`playing`) this frame: start or end a run.
    pub fn track(&mut self, playing: bool) {
        match (playing, self.run) {
            (true, None) => {
                self.run = Some((Instant::now(), 0));
                self.recent.clear();
            }
            (false, Some((t, n))) => {
                self.run = None;
                self.last = Some((n, t.elapsed().as_secs_f64()));
            }
            _ => {}
        }
    }

    /// A new frame is shown.
    pub fn shown(&mut self) {
        let now = Instant::now();
        if let Some((_, n)) = &mut self.run {
            *n += 1;
        }
        self.recent.push_back(now);
        while self
            .recent
            .front()
            .is_some_and(|t| now.duration_since(*t).as_secs_f64() > WINDOW_S)
        {
            self.recent.pop_front();
        }
    }

    /// Frames a second over the last seconds of playing (None before two frames).
    pub fn rate(&self) -> Option<f64> {
        self.run?;
        let (first, last) = (self.recent.front()?, self.recent.back()?);
        let dt = last.duration_since(*first).as_secs_f64();
        (self.recent.len() >= 2 && dt > 0.0).then(|| (self.recent.len() - 1) as f64 / dt)
    }
}

/// What the bar says of the panes' renderer while playing.
pub struct BarInfo {
    /// Frames a second reached while playing.
    pub rate: Option<f64>,
    /// The GPU draws the panes (they move at the display's rate where it keeps up).
    pub gpu: bool,
    /// Show the rate (off for reproducible pictures).
    pub timings: bool,
}

/// A button labelled for the screen reader as `label`.
fn labelled(ui: &mut egui::Ui, b: Button, label: &str, tip: String) -> bool {
    let r = ui.add(b);
    r.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Button, true, label));
    r.on_hover_text(tip).clicked()
}

/// The transport bar: one row where the panes' space is wide, else two; whatever does
/// not fit is clipped (the panes below keep their width).
pub fn bar(ui: &mut egui::Ui, m: &mut Motion, info: &BarInfo) {
    let rect = ui.available_rect_before_wrap();
    let mut child = ui.new_child(
        egui::UiBuilder::new()
            .max_rect(rect)
            .layout(egui::Layout::top_down(egui::Align::Min)),
    );
    child.shrink_clip_rect(rect);
    let one_row = rect.width() >= 900.0;
    child.spacing_mut().slider_width = if one_row {
        160.0
    } else {
        (rect.width() - 260.0).clamp(80.0, 300.0)
    };
    if one_row {
        child.horizontal(|ui| {
            transport(ui, m, info);
            ui.separator();
            path_controls(ui, m, info);
        });
    } else {
        child.horizontal(|ui| transport(ui, m, info));
        child.spacing_mut().slider_width = 90.0;
        child.horizontal(|ui| path_controls(ui, m, info));
    }
    let used = child.min_rect();
    ui.advance_cursor_after_rect(egui::Rect::from_min_max(
        rect.min,
        egui::pos2(rect.max.x, used.max.y.min(rect.max.y)),
    ));
}

/// Play or pause, a step either way, the scrubber.
fn transport(ui: &mut egui::Ui, m: &mut Motion, info: &BarInfo) {
    let ctx = ui.ctx().clone();
    let text = if m.playing { "Pause" } else { "Play" };
    let how = if info.gpu {
        "the GPU panes move at the display's rate where the GPU keeps up"
    } else {
        "each frame is drawn on the CPU and shown once every pane has it"
    };
    if labelled(
        ui,
        Button::new(text).selected(m.playing),
        text,
        format!(
            "move the camera along its path, every pane in step ({}); {how}",
            shortcut_text(&ctx, &SC_PLAY)
        ),
    ) {
        m.playing = !m.playing;
    }
    if labelled(
        ui,
        Button::new("‹").small(),
        "previous frame",
        format!(
            "the previous frame ({})",
            shortcut_text(&ctx, &SC_FRAME_PREV)
        ),
    ) {
        m.playing = false;
        m.step(-1);
    }
    if labelled(
        ui,
        Button::new("›").small(),
        "next frame",
        format!("the next frame ({})", shortcut_text(&ctx, &SC_FRAME_NEXT)),
    ) {
        m.playing = false;
        m.step(1);
    }
    let frames = m.path().frames;
    let mut t = m.frame;
    let r = ui
        .add(
            Slider::new(&mut t, 0..=frames - 1)
                .text(format!("of {frames}"))
                .prefix("frame "),
        )
        .on_hover_text("the scrubber: every pane at this frame of the path");
    if r.changed() {
        m.playing = false;
        m.frame = t;
    }
    if m.playing
        && info.timings
        && let Some(r) = info.rate
    {
        ui.weak(format!("{r:.1} frames/s"))
            .on_hover_text("frames shown a second while playing, over the last 2 s");
    }
}

/// The path, its speed and the reference pane's samples a frame while playing.
fn path_controls(ui: &mut egui::Ui, m: &mut Motion, _info: &BarInfo) {
    let mut kind = m.path;
    egui::ComboBox::from_id_salt("camera path")
        .selected_text(kind.name())
        .width(90.0)
        .show_ui(ui, |ui| {
            for k in PathKind::ALL {
                ui.selectable_value(&mut kind, k, k.name())
                    .on_hover_text(k.describe());
            }
        })
        .response
        .on_hover_text(format!("the camera path: {}", m.path.describe()));
    m.set_kind(kind);
    let mut speed = m.speed;
    if ui
        .add(
            Slider::new(&mut speed, 0.25..=4.0)
                .logarithmic(true)
                .max_decimals(2)
                .text("speed"),
        )
        .on_hover_text(
            "the path's step: pan moves this many tiles a loop, subpixel this many pixels, \
             dolly 2 x this many MIP levels, orbit 5° x this a frame",
        )
        .changed()
    {
        m.speed = speed;
        m.sanitize();
    }
    egui::ComboBox::from_id_salt("reference while playing")
        .selected_text(format!("reference {} spp a frame", m.play_spp))
        .show_ui(ui, |ui| {
            for n in PLAY_SPP {
                ui.selectable_value(&mut m.play_spp, n, format!("{n} spp a frame"));
            }
        })
        .response
        .on_hover_text(
            "while playing, the reference pane is supersampled with this many fresh samples \
             per pixel in every frame (noisy); paused, it converges",
        );
}
