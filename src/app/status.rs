//! The status bar (progress of a load, the latest message, frame timings) and the modal
//! that shows an error until it is dismissed.

use crate::app::work::Work;
use std::collections::VecDeque;
use web_time::Instant;

/// A line in the status bar; errors are also shown in a modal until dismissed.
#[derive(Clone, Debug)]
pub struct Status {
    pub text: String,
    pub error: bool,
}

/// How long frames take, for the status bar.
#[derive(Default)]
pub struct FrameTimes {
    /// Time spent building the UI in the last frames, milliseconds.
    ui_ms: VecDeque<f32>,
    /// Intervals between frames drawn back to back (under 250 ms apart), milliseconds.
    intervals: VecDeque<f32>,
    last_start: Option<Instant>,
    /// eframe's CPU time of the previous whole frame (UI + tessellation + submit).
    pub cpu_ms: Option<f32>,
}

const KEPT: usize = 60;

fn push(v: &mut VecDeque<f32>, x: f32) {
    v.push_back(x);
    if v.len() > KEPT {
        v.pop_front();
    }
}

impl FrameTimes {
    /// A frame starts now.
    pub fn begin(&mut self, start: Instant) {
        if let Some(t) = self.last_start {
            let dt = (start - t).as_secs_f32() * 1000.0;
            if dt < 250.0 {
                push(&mut self.intervals, dt);
            }
        }
        self.last_start = Some(start);
    }

    /// The frame that began at `start` is built.
    pub fn end(&mut self, start: Instant) {
        push(&mut self.ui_ms, start.elapsed().as_secs_f32() * 1000.0);
    }

    /// Median time spent building the UI over the last 60 frames, milliseconds.
    pub fn ui_ms(&self) -> Option<f32> {
        median(&self.ui_ms)
    }
}

fn median(v: &VecDeque<f32>) -> Option<f32> {
    if v.is_empty() {
        return None;
    }
    let mut s: Vec<f32> = v.iter().copied().collect();
    s.sort_by(f32::total_cmp);
    Some(s[s.len() / 2])
}

pub struct StatusBar {
    pub status: Option<Status>,
    /// An error shown in a modal until dismissed.
    pub modal: Option<String>,
    /// Show timings (off for reproducible pictures).
    pub show_timings: bool,
    pub times: FrameTimes,
}

impl Default for StatusBar {
    fn default() -> Self {
        StatusBar {
            status: None,
            modal: None,
            show_timings: true,
            times: FrameTimes::default(),
        }
    }
}

impl StatusBar {
    pub fn set(&mut self, text: impl Into<String>, error: bool) {
        let text = text.into();
        // The web build also writes the status line to the page's console (an error as
        // a warning: the page itself has not failed).
        #[cfg(target_arch = "wasm32")]
        {
            let line = format!("ndfscope: {text}").into();
            if error {
                web_sys::console::warn_1(&line)
            } else {
                web_sys::console::info_1(&line)
            }
        }
        if error {
            self.modal = Some(text.clone());
        }
        self.status = Some(Status { text, error });
    }

    pub fn ui(&mut self, ui: &mut egui::Ui, work: &Work) {
        // The timings at the right first; the progress and the message take the rest
        // (cut with "…" rather than drawn over the timings; the whole line on hover).
        ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
            if self.show_timings {
                self.timings(ui, work);
            }
            ui.with_layout(egui::Layout::left_to_right(egui::Align::Center), |ui| {
                self.progress(ui, work);
                if let Some(s) = &self.status {
                    let color = if s.error {
                        ui.visuals().error_fg_color
                    } else {
                        ui.visuals().text_color()
                    };
                    ui.add(egui::Label::new(egui::RichText::new(&s.text).color(color)).truncate());
                }
            });
        });
    }

    /// What runs in the background, with its progress.
    fn progress(&self, ui: &mut egui::Ui, work: &Work) {
        let bar = |ui: &mut egui::Ui, f: f32| {
            ui.add(
                egui::ProgressBar::new(f)
                    .desired_width(160.0)
                    .show_percentage(),
            );
        };
        if let Some(spec) = work.loading() {
            let (text, f) = work.progress();
            bar(ui, f);
            ui.label(format!("{}: {text}", spec.spec));
        } else if work.baking().is_some() {
            let (text, f) = work.bake_progress();
            bar(ui, f);
            ui.label(text);
        } else if work.rendering() {
            ui.spinner();
            ui.label("rendering");
        } else if work.converging() {
            ui.spinner();
            ui.label("refining the reference").on_hover_text(
                "the perspective view's reference takes more samples while the view rests",
            );
        }
    }

    fn timings(&self, ui: &mut egui::Ui, work: &Work) {
        if let Some(ms) = self.times.ui_ms() {
            let cpu = self
                .times
                .cpu_ms
                .map(|c| format!(", whole frame on the CPU {c:.1} ms"))
                .unwrap_or_default();
            let fps = median(&self.times.intervals)
                .map(|m| format!(", interval {m:.1} ms"))
                .unwrap_or_default();
            ui.weak(format!("ui {ms:.1} ms{cpu}{fps}")).on_hover_text(
                "time to build the UI, median of the last 60 frames; the whole frame \
                 (UI, tessellation, submission) as eframe measures it; the median interval between \
                 frames drawn back to back (while something moves)",
            );
        }
        if let Some(r) = &work.rendered {
            ui.weak(format!("render {:.0} ms", r.seconds * 1000.0))
                .on_hover_text("CPU reference renderer, last update of the panes");
        }
    }

    /// The error modal, while there is one.
    pub fn modal(&mut self, ctx: &egui::Context) {
        let Some(msg) = self.modal.clone() else {
            return;
        };
        let r = egui::Modal::new(egui::Id::unique("error-modal")).show(ctx, |ui| {
            ui.set_max_width(520.0);
            ui.heading("Cannot do that");
            ui.label(&msg);
            ui.add_space(8.0);
            ui.button("OK").clicked()
        });
        if r.inner || r.should_close() {
            self.modal = None;
        }
    }
}
