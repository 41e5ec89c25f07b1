//! Long work says what it costs (as the command line does with `--force`): before a
//! window's job starts (the Environment window's truth, the Shimmer window's loop, the
//! cost curve), its worker estimates the time from the work's size and a probe of the
//! real work (`ndfscope_core::measure::budget`), and past the app's budget it answers
//! with the estimate instead of starting. The window then asks in a modal dialog, one
//! line and Start anyway / Cancel; Cancel keeps what the window showed before.

use ndfscope_core::measure::budget::duration;

/// What a job would cost, said before it started.
#[derive(Clone, Debug, PartialEq)]
pub struct Estimate {
    /// The job, in words ("the truth under a 4096x2048 environment ...").
    pub what: String,
    pub seconds: f64,
    /// The budget it is past.
    pub budget: f64,
}

impl Estimate {
    /// The dialog's one line.
    pub fn line(&self) -> String {
        format!(
            "{} would take about {} on this machine, past the {} budget.",
            capitalised(&self.what),
            duration(self.seconds),
            duration(self.budget)
        )
    }
}

fn capitalised(s: &str) -> String {
    let mut c = s.chars();
    match c.next() {
        Some(f) => f.to_uppercase().chain(c).collect(),
        None => String::new(),
    }
}

/// A gated job's answer: its result, or its estimate past the budget (it did not start).
pub enum Gated<R> {
    Done(R),
    Over(Estimate),
}

/// Estimate the job (`estimate` gives what it is and its seconds) and answer
/// [`Gated::Over`] past `budget`; None when it may start (under the budget, or `budget`
/// None: the user said start anyway).
pub fn over_budget(
    budget: Option<f64>,
    estimate: impl FnOnce() -> (String, f64),
) -> Option<Estimate> {
    let budget = budget?;
    let (what, seconds) = estimate();
    (seconds > budget).then_some(Estimate {
        what,
        seconds,
        budget,
    })
}

/// The user's answer in the dialog.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Answer {
    Start,
    Cancel,
}

/// The modal dialog for `e` (drawn each frame while it is asked); Some once answered
/// (Escape or a click beside it is Cancel).
pub fn dialog(ctx: &egui::Context, id: &str, e: &Estimate) -> Option<Answer> {
    let r = egui::Modal::new(egui::Id::unique(("budget-dialog", id))).show(ctx, |ui| {
        ui.set_max_width(560.0);
        ui.heading("Long work");
        ui.label(e.line());
        ui.add_space(8.0);
        ui.horizontal(|ui| {
            if ui
                .button("Start anyway")
                .on_hover_text("run it; its progress bar says the time left")
                .clicked()
            {
                Some(Answer::Start)
            } else if ui
                .button("Cancel")
                .on_hover_text("do not run it: the window keeps what it showed")
                .clicked()
            {
                Some(Answer::Cancel)
            } else {
                None
            }
        })
        .inner
    });
    r.inner
        .or_else(|| r.should_close().then_some(Answer::Cancel))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_job_under_the_budget_or_forced_starts_and_one_past_it_is_said() {
        assert_eq!(over_budget(None, || unreachable!()), None);
        assert_eq!(over_budget(Some(600.0), || ("x".into(), 10.0)), None);
        let e = over_budget(Some(600.0), || ("the loop".into(), 1800.0)).unwrap();
        assert_eq!(
            e.line(),
            "The loop would take about 30 min on this machine, past the 10 min budget."
        );
    }
}
