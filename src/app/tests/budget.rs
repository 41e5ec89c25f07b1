//! Long work says what it costs: a window's job estimated past the app's budget asks in
//! a dialog first; Cancel keeps what the window showed and starts nothing, Start anyway
//! runs it. (A budget of a microsecond makes any job ask.)

use crate::app::NdfApp;
use crate::app::tests::{
    TestApp, build_app, harness, perspective_settings, settle, small_settings,
};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use ndfscope_core::render::paths::PathKind;

const TINY: f64 = 1e-6;

/// Frames after an answer, for the dialog to go and the job, if any, to come.
fn answered(h: &mut Harness<'_, TestApp>) {
    for _ in 0..3 {
        h.step();
    }
    settle(h);
}

/// The Environment window: a larger environment past the budget asks; Cancel puts the
/// environment shown back in the controls, keeps its figures and does not ask again; the
/// same request again and Start anyway computes it.
#[test]
fn the_environment_window_asks_past_the_budget_cancel_keeps_start_runs() {
    let mut h = harness(small_settings());
    settle(&mut h);
    {
        let app = h.state_mut();
        app.env.open = true;
        app.env.choice.size = (32, 16);
    }
    settle(&mut h);
    let first = h.state().env.result.as_ref().expect("measured").id;
    assert!(h.state().env.asking.is_none(), "under the default budget");
    assert!(h.query_by_label("Start anyway").is_none());
    {
        let app = h.state_mut();
        app.budget_seconds = TINY;
        app.env.choice.size = (64, 32);
    }
    settle(&mut h);
    let (e, key) = h.state().env.asking.clone().expect("the dialog asks");
    assert_eq!(key.env.size, (64, 32));
    assert!(e.seconds > TINY && e.budget == TINY, "{e:?}");
    // One line: what the job is and the estimate.
    h.get_by_label_contains(
        "The truth and the methods under a 64x32 environment (128x128 texels) would take about",
    );
    h.get_by_label("Start anyway");
    h.get_by_label("Cancel").click();
    answered(&mut h);
    let app = h.state();
    assert!(app.env.asking.is_none());
    assert!(!app.env.busy(), "nothing started");
    assert_eq!(
        app.env.result.as_ref().unwrap().id,
        first,
        "the figures stay"
    );
    assert_eq!(
        app.env.choice.size,
        (32, 16),
        "the controls show them again"
    );
    assert!(
        h.query_by_label("Start anyway").is_none(),
        "it does not ask again"
    );
    h.get_by_label_contains("Not computed: The truth and the methods under a 64x32");
    // Asked again: Start anyway computes it.
    h.state_mut().env.choice.size = (64, 32);
    settle(&mut h);
    assert!(h.state().env.asking.is_some());
    h.get_by_label("Start anyway").click();
    answered(&mut h);
    let app = h.state();
    assert!(app.env.asking.is_none());
    let o = app.env.result.as_ref().expect("measured");
    assert_ne!(o.id, first);
    assert_eq!(o.key.env.size, (64, 32));
    assert!(h.query_by_label("Start anyway").is_none());
}

/// The Shimmer window: opened past the budget it asks before its first measurement;
/// Cancel leaves it unmeasured and says so; Measure asks again, and Start anyway
/// measures.
#[test]
fn the_shimmer_window_asks_past_the_budget_before_it_measures() {
    let b = Harness::builder()
        .with_size(egui::vec2(1280.0, 900.0))
        .with_max_steps(1000);
    let mut h = build_app(b, move |ctx| {
        let mut s = perspective_settings();
        s.motion.set_kind(PathKind::Subpixel);
        let mut app = NdfApp::new(ctx, s);
        app.shimmer.width = 32;
        app.shimmer.spp = 8;
        app.budget_seconds = TINY;
        app
    });
    settle(&mut h);
    h.key_press(egui::Key::M);
    settle(&mut h);
    let (e, _) = h.state().shimmer.asking.clone().expect("the dialog asks");
    assert!(e.seconds > TINY, "{e:?}");
    h.get_by_label_contains(
        "The shimmer measurement (8 frames of 32x24 pixels, 8 spp a frame) would take about",
    );
    h.get_by_label("Cancel").click();
    answered(&mut h);
    let app = h.state();
    assert!(app.shimmer.asking.is_none() && !app.shimmer.busy());
    assert!(app.shimmer.result.is_none(), "nothing measured");
    assert!(h.query_by_label("Start anyway").is_none());
    h.get_by_label_contains("Not measured: The shimmer measurement");
    h.get_by_label("Measure").click();
    settle(&mut h);
    assert!(h.state().shimmer.asking.is_some(), "Measure asks again");
    h.get_by_label("Start anyway").click();
    answered(&mut h);
    let app = h.state();
    assert!(app.shimmer.asking.is_none());
    match app.shimmer.result.as_ref().expect("measured") {
        Ok(m) => assert_eq!((m.key.camera.width, m.key.spp), (32, 8)),
        Err(e) => panic!("the measurement failed: {e}"),
    }
}
