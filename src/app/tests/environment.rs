//! The Environment window, driven headless.

use crate::app::tests::{harness, picture_harness, settle, small_settings, vulkan_setup};
use crate::app::windows::environment::PARK;
use egui_kittest::kittest::Queryable;
use ndfscope_core::methods::METHODS;

/// Under the builtin sky the window measures every method against the quadrature truth
/// at the panes' level; a file that cannot be read is named and the sky stays; turning
/// the environment changes the truth.
#[test]
fn the_environment_window_measures_every_method_and_keeps_the_last_good_light() {
    let mut s = small_settings();
    s.shading.kd = 0.5;
    let mut h = harness(s);
    settle(&mut h);
    {
        let app = h.state_mut();
        app.env.open = true;
        app.env.choice.size = (32, 16);
    }
    settle(&mut h);
    let o = h.state().env.result.as_ref().expect("measured");
    assert_eq!(o.errors.len(), METHODS.len());
    assert_eq!(o.pictures.len(), 1 + METHODS.len());
    for (id, e) in &o.errors {
        assert!(e.is_finite() && *e >= 0.0, "{id}: {e}");
    }
    let sky = o.id;
    let first = o.pictures[0].image.clone();
    h.get_by_label_contains("The ground truth and every method under it");
    // A bad file: named, and the sky stays.
    h.state_mut().env.choice.spec = "/no/such/sky.exr".into();
    settle(&mut h);
    let app = h.state();
    let e = app.env.error.as_ref().expect("an error");
    assert!(e.contains("sky.exr"), "{e}");
    assert_eq!(app.env.result.as_ref().unwrap().id, sky);
    assert_eq!(app.env.choice.spec, "builtin:sky");
    // The shipped park, turned: another truth.
    {
        let app = h.state_mut();
        app.env.choice.spec = PARK.into();
        app.env.choice.rotate = 90.0;
    }
    settle(&mut h);
    let app = h.state();
    assert!(app.env.error.is_none(), "{:?}", app.env.error);
    let o = app.env.result.as_ref().unwrap();
    assert!(o.source.contains("rooitou"), "{}", o.source);
    assert_ne!(o.pictures[0].image, first);
}

#[test]
fn snapshot_of_the_environment_window() {
    let Some(setup) = vulkan_setup() else {
        ndfscope_core::skip::skip("no software Vulkan adapter (lavapipe) for the snapshot");
        return;
    };
    let mut s = small_settings();
    s.shading.kd = 0.5;
    let mut h = picture_harness(s, egui::vec2(1400.0, 1000.0), Some(setup));
    settle(&mut h);
    {
        let app = h.state_mut();
        app.env.open = true;
        app.env.choice.size = (32, 16);
    }
    settle(&mut h);
    h.remove_cursor();
    h.step();
    h.snapshot("app_environment");
}
