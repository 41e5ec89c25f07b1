//! The perspective view driven headless through egui_kittest: the labels' figures
//! (finite, and independent of the window's size), the converging reference (grows while
//! the view rests, restarts when it changes), the anisotropy, lookup and pixel filter
//! controls, the heatmap
//! selector, the first start, and a snapshot.

use crate::app::NdfApp;
use crate::app::jobs::compute::ViewKey;
use crate::app::jobs::converge::RefKey;
use crate::app::jobs::data::Source;
use crate::app::settings::{HeatKind, Settings, ViewMode, default_panes};
use crate::app::tests::{
    TestApp, build_app, harness, label_text, perspective_settings, settle, sized_harness,
    vulkan_setup,
};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use ndfscope_core::{render::Lookup, render::PixelFilter};
use std::time::{Duration, Instant};

/// The number before the "%" that follows `word ` in `text`.
fn percent_after(text: &str, word: &str) -> Option<f64> {
    let rest = &text[text.find(&format!("{word} "))? + word.len() + 1..];
    rest[..rest.find('%')?].trim().parse().ok()
}

#[test]
fn perspective_labels_carry_total_and_ndf_figures() {
    let mut h = harness(perspective_settings());
    settle(&mut h);
    let app = h.state();
    let shown = app.work.shown.as_ref().expect("a reference");
    assert_eq!(shown.accum.spp(), 256);
    let figures = shown.figures.as_ref().expect("figures");
    assert_eq!(figures.methods.len(), default_panes().count());
    for e in default_panes() {
        let text = label_text(&h, e.info.name);
        let total = percent_after(&text, "total").unwrap_or_else(|| panic!("{text}"));
        let ndf = percent_after(&text, "NDF").unwrap_or_else(|| panic!("{text}"));
        assert!(total.is_finite() && ndf.is_finite() && total >= 0.0 && ndf >= 0.0);
        let i = ndfscope_core::methods::METHODS
            .iter()
            .position(|m| m.info.id == e.info.id)
            .unwrap();
        let f = figures.of(Source::Method(i)).expect("the method's figures");
        assert!(f.total.is_finite() && f.ndf.is_finite(), "{f:?}");
        // The label shows the figures, rounded to whole percents or one decimal.
        assert!((total - f.total * 100.0).abs() <= 0.51, "{text} {f:?}");
        assert!((ndf - f.ndf * 100.0).abs() <= 0.51, "{text} {f:?}");
    }
    let gt = label_text(&h, Source::GroundTruth.name());
    assert!(gt.starts_with("reference 256 spp ±"), "{gt}");
    assert!(figures.footprint.is_finite() && figures.horizon_pixels > 0);
}

/// The same view in windows of two sizes: the panes differ on screen, the figures are
/// equal to the last digit (they are computed at the view's render size).
#[test]
fn perspective_figures_do_not_depend_on_the_window_size() {
    let run = |size: egui::Vec2| {
        let mut h = sized_harness(perspective_settings(), size);
        settle(&mut h);
        let app = h.state();
        let shown = app.work.shown.as_ref().expect("a reference");
        let labels: Vec<String> = default_panes()
            .map(|e| label_text(&h, e.info.name))
            .collect();
        (
            app.panes.pane_size,
            shown.figures.clone().expect("figures"),
            shown.accum.rel_std_error,
            labels,
        )
    };
    let (size_a, mut fig_a, se_a, labels_a) = run(egui::vec2(1280.0, 800.0));
    let (size_b, mut fig_b, se_b, labels_b) = run(egui::vec2(900.0, 620.0));
    // (Only the time the footprint-matched reference took may differ.)
    fig_a.footprint_seconds = 0.0;
    fig_b.footprint_seconds = 0.0;
    assert!(size_a.x > size_b.x + 50.0, "{size_a:?} {size_b:?}");
    assert_eq!(fig_a, fig_b);
    assert_eq!(se_a, se_b);
    assert_eq!(labels_a, labels_b);
}

/// While the view rests the reference takes batch after batch (its spp grows and its
/// standard error falls); a change of view starts it again from its first batch.
#[test]
fn the_reference_grows_while_the_view_rests_and_restarts_when_it_changes() {
    let mut s = perspective_settings();
    s.reference_cap = 16384;
    let mut h = harness(s);
    let start = Instant::now();
    let mut seen: Vec<(usize, f64)> = Vec::new();
    let done = |h: &Harness<'_, TestApp>| {
        let s = &h.state().settings;
        let sh = h.state().work.shown.as_ref();
        sh.is_some_and(|sh| sh.accum.done(s.reference_target, s.reference_cap))
    };
    // Four states, or as many as the UI saw before the reference was done: a UI thread
    // slower than the batches (a loaded machine) sees only the newest of them (once, with
    // the app tests sharing 2 cores, the UI saw 16144 spp first, then the cap).
    while seen.len() < 4 && !(seen.len() >= 2 && done(&h)) {
        h.step();
        if let Some(sh) = &h.state().work.shown
            && seen.last().is_none_or(|l| l.0 != sh.accum.spp())
        {
            seen.push((sh.accum.spp(), sh.accum.rel_std_error));
        }
        assert!(start.elapsed() < Duration::from_secs(300), "{seen:?}");
        std::thread::sleep(Duration::from_millis(5));
    }
    // The first batch is 8 spp; a UI thread slower than the batches first sees a later
    // state, as the app keeps only the newest.
    assert!(seen[0].0 >= 8, "{seen:?}");
    for w in seen.windows(2) {
        assert!(w[1].0 > w[0].0 && w[1].1 < w[0].1, "{seen:?}");
    }
    // Still refining, unless the batches reached the target first (on a loaded machine
    // the UI sees fewer of them: CI once failed here while another build ran).
    assert!(h.state().work.converging() || done(&h), "{seen:?}");
    h.state_mut().settings.camera.elevation_deg = 25.0;
    let changed = Instant::now();
    let key = {
        let app = h.state();
        RefKey::new(
            app.work.surface_id().unwrap(),
            app.settings.shading,
            app.settings.render_camera(),
        )
    };
    let (spp, batches, seconds) = loop {
        h.step();
        if let Some(sh) = h.state().work.shown_for(&key) {
            break (sh.accum.spp(), sh.accum.batches, sh.accum.seconds);
        }
        assert!(start.elapsed() < Duration::from_secs(300));
        std::thread::sleep(Duration::from_millis(5));
    };
    // Restarted: a reference of the new view whose batches all ran after the change (8
    // spp in one batch when the UI keeps up).
    assert!(batches >= 1 && spp >= 8, "{spp} spp in {batches} batches");
    let since = changed.elapsed().as_secs_f64();
    assert!(
        seconds <= since,
        "{seconds} s of batches, {since} s since the change"
    );
}

/// The anisotropy buttons set Perspective.aniso, which the CPU render and the figures
/// take (the GPU panes read the same camera); the NDF figures change with the kernel.
#[test]
fn the_aniso_control_sets_the_cameras_anisotropy() {
    let mut s = perspective_settings();
    s.reference_cap = 64;
    // Tall enough for the whole side panel to show (the buttons are near its end).
    let mut h = sized_harness(s, egui::vec2(1280.0, 1600.0));
    settle(&mut h);
    let before = h
        .state()
        .work
        .shown
        .as_ref()
        .unwrap()
        .figures
        .clone()
        .unwrap();
    let reference = h.state().work.shown.as_ref().unwrap().accum.clone();
    assert_eq!(before.aniso, 1);
    h.get_by_label("8x").click();
    settle(&mut h);
    let app = h.state();
    assert_eq!(app.settings.camera.aniso, 8);
    assert_eq!(app.settings.render_camera().aniso, 8);
    let r = app.work.rendered.as_ref().unwrap();
    assert!(matches!(r.view, ViewKey::Perspective(c) if c.aniso == 8));
    let after = app.work.shown.as_ref().unwrap().figures.clone().unwrap();
    assert_eq!(after.aniso, 8);
    // The pixel reference did not restart (the anisotropy is not part of it).
    assert!(std::sync::Arc::ptr_eq(
        &reference,
        &app.work.shown.as_ref().unwrap().accum
    ));
    assert_ne!(before.footprint, after.footprint);
    assert_ne!(before.methods, after.methods);
}

/// The lookup buttons set Perspective.lookup, the kernel of the methods and of the
/// footprint-matched reference (the figures change, the pixel reference does not
/// restart); the pixel filter is the reference's own weight, so choosing the Gaussian
/// restarts it.
#[test]
fn the_lookup_and_pixel_filter_controls() {
    let mut s = perspective_settings();
    s.reference_cap = 64;
    let mut h = sized_harness(s, egui::vec2(1280.0, 1600.0));
    settle(&mut h);
    let shown = |h: &Harness<'_, crate::app::tests::TestApp>| {
        let sh = h.state().work.shown.as_ref().unwrap();
        (sh.accum.clone(), sh.figures.clone().unwrap())
    };
    let (accum, fig) = shown(&h);
    assert_eq!(fig.lookup, Lookup::Probes);
    h.get_by_label("EWA").click();
    settle(&mut h);
    let app = h.state();
    assert_eq!(app.settings.render_camera().lookup, Lookup::Ewa);
    let r = app.work.rendered.as_ref().unwrap();
    assert!(matches!(r.view, ViewKey::Perspective(c) if c.lookup == Lookup::Ewa));
    let (ewa_accum, ewa) = shown(&h);
    assert_eq!(ewa.lookup, Lookup::Ewa);
    assert!(std::sync::Arc::ptr_eq(&accum, &ewa_accum));
    assert_ne!(fig.footprint, ewa.footprint);
    h.get_by_label("Gaussian σ ½").click();
    settle(&mut h);
    assert_eq!(
        h.state().settings.render_camera().pixel_filter,
        PixelFilter::Gaussian
    );
    let (gauss_accum, _) = shown(&h);
    assert!(!std::sync::Arc::ptr_eq(&ewa_accum, &gauss_accum));
}

/// The heatmap selector switches between the total and the NDF error's pictures.
#[test]
fn the_heatmap_shows_the_total_or_the_ndf_error() {
    let mut s = perspective_settings();
    s.reference_cap = 64;
    s.heatmap = true;
    let mut h = harness(s);
    settle(&mut h);
    h.get_by_label("NDF error").click();
    h.step();
    assert_eq!(h.state().settings.heat_kind, HeatKind::Ndf);
    let app = h.state();
    let sh = app.work.shown.as_ref().unwrap();
    let (_, total, ndf) = &sh.heat[0];
    assert_eq!(total.size, ndf.size);
    assert_ne!(total.pixels, ndf.pixels);
    // A saved heatmap is the chosen one.
    let view = ViewKey::Perspective(app.settings.render_camera());
    let out = app.work.for_export(&app.settings, &view).unwrap();
    let saved = out.panes.iter().find(|p| p.source == sh.heat[0].0).unwrap();
    assert_eq!(saved.heat.as_ref().unwrap().pixels, ndf.pixels);
}

/// The first start: the perspective view at a grazing angle on the shipped brick map,
/// where linear MIP is far off; a missing map file falls back to a builtin, saying so.
#[test]
fn the_first_view_is_the_bricks_at_a_grazing_angle() {
    let d = Settings::default();
    assert_eq!(d.view, ViewMode::Perspective);
    assert_eq!(d.camera.elevation_deg, 15.0);
    assert!(
        d.map
            .spec
            .ends_with("assets/maps/adsk_bricks_10_normal_256.exr")
    );
    let mut s = d.clone();
    s.perspective_resolution = 96;
    s.reference_cap = 256;
    let mut h = harness(s);
    settle(&mut h);
    let app = h.state();
    assert_eq!(app.work.loaded.as_ref().unwrap().spec.spec, d.map.spec);
    let figures = app.work.shown.as_ref().unwrap().figures.clone().unwrap();
    let linear = figures.methods[0];
    assert_eq!(linear.source, Source::Method(0));
    assert_eq!(ndfscope_core::methods::METHODS[0].info.id, "linear");
    // Measured 0.8 at 256x192 and 256 spp (ndfscope render); far above any noise.
    assert!(linear.total > 0.3, "{linear:?}");
    let (spec, note) = crate::app::settings::map_or_builtin("/no/such/dir/map.exr");
    assert!(spec.is_builtin());
    assert!(note.unwrap().contains("/no/such/dir/map.exr"));
}

/// The perspective start view (a small builtin map, a reference stopped at its cap):
/// the labels' figures and the reference's progress line (the panes drawn from the CPU
/// renders: the harness makes no GPU pane renderer).
#[test]
fn snapshot_of_the_perspective_start_view() {
    let Some(setup) = vulkan_setup() else {
        ndfscope_core::skip::skip("no software Vulkan adapter (lavapipe) for the snapshot");
        return;
    };
    let b = Harness::builder()
        .with_size(egui::vec2(1200.0, 760.0))
        .with_max_steps(1000)
        .wgpu_setup(setup);
    let mut h = build_app(b, move |ctx| {
        let mut app = NdfApp::new(ctx, perspective_settings());
        app.status.show_timings = false;
        app.inspector.open = false;
        app
    });
    settle(&mut h);
    h.remove_cursor();
    h.step();
    h.snapshot("app_start_perspective");
}

/// A method label's tooltip gives the footprint error of its kernel, the reference's
/// spp and standard error, and the horizon pixels left out; the reference's label its
/// own figures.
#[test]
fn the_tooltips_give_the_footprint_error_the_reference_and_the_horizon() {
    let mut h = harness(perspective_settings());
    settle(&mut h);
    let (fp, horizon) = {
        let f = h
            .state()
            .work
            .shown
            .as_ref()
            .unwrap()
            .figures
            .clone()
            .unwrap();
        (f.footprint, f.horizon_pixels)
    };
    h.get_by_label_contains(" — Linear MIP").hover();
    for _ in 0..4 {
        h.step();
    }
    let fp_text = format!(
        "Footprint error of the kernel (trilinear): {}",
        crate::app::panes::perspective::percent(fp)
    );
    h.get_by_label_contains(&fp_text);
    h.get_by_label_contains("Reference: 256 samples per pixel, relative standard error");
    h.get_by_label(&format!("{horizon} horizon pixels left out (of 3072)."));
    h.get_by_label_contains(" — Supersampled").hover();
    for _ in 0..4 {
        h.step();
    }
    h.get_by_label_contains("The pixel reference: the box average");
}
