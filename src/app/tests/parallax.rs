//! The Parallax window driven headless: it opens from the Windows menu, its job
//! finishes with a row per pane method and a column per parallax method, its floor
//! is `texel_aligned`'s for the same inputs, the relief at 0 gives a floor of 0, the
//! elevation sliders keep the azimuths, the window's size changes nothing; a snapshot.

use crate::app::NdfApp;
use crate::app::jobs::parallax::ParallaxOutcome;
use crate::app::settings::Settings;
use crate::app::tests::{TestApp, harness, picture_harness, settle, small_settings, vulkan_setup};
use crate::app::windows::parallax::{FLOOR, elevation, with_elevation};
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable};
use ndfscope_core::measure::parallax::{Relief, texel_aligned};
use ndfscope_core::methods::METHODS;
use ndfscope_core::parallax::methods::{Mask, PARALLAX_METHODS};

/// The view's elevation of these tests, degrees: grazing enough that the tiles' relief
/// hides and shifts part of what a texel shows.
const VIEW_ELEVATION: f32 = 20.0;

/// The builtin tiles (their heights integrated from the normals) at level 1, the view
/// at 20 degrees.
fn parallax_settings() -> Settings {
    let mut s = small_settings();
    s.shading.view = with_elevation(s.shading.view, VIEW_ELEVATION);
    s
}

/// The window's result, which must be there and without error.
fn outcome(app: &NdfApp) -> &ParallaxOutcome {
    match &app.parallax.result {
        Some(Ok(o)) => o,
        Some(Err(e)) => panic!("{e}"),
        None => panic!("no parallax measured"),
    }
}

/// The METHODS indices of the panes' methods.
fn pane_methods(app: &NdfApp) -> Vec<usize> {
    app.settings
        .pane_sources()
        .iter()
        .filter_map(|s| s.method())
        .collect()
}

/// The floor `texel_aligned` gives for the app's map, shading, level, relief and rays.
fn direct_floor(app: &NdfApp) -> f64 {
    let l = app.work.loaded.as_ref().expect("a map");
    let o = outcome(app);
    let tk = &o.key.truth;
    let relief = Relief::of_map(&l.spec.spec, &l.spec.options, &l.prepared.map, tk.relief).unwrap();
    texel_aligned(&l.prepared, &tk.shading, &relief.field, tk.level, tk.rays)
        .figures
        .floor
}

/// Whether some node's label holds `text`.
fn shown(h: &Harness<'_, TestApp>, text: &str) -> bool {
    h.query_all_by_label_contains(text).next().is_some()
}

/// Drag the slider labelled `label` to its left end.
fn slide_to_the_left_end(h: &mut Harness<'_, TestApp>, label: &str) {
    let r = h
        .query_all_by_label(label)
        .find(|n| n.accesskit_node().role() == egui::accesskit::Role::Slider)
        .unwrap_or_else(|| panic!("no slider {label}"))
        .rect();
    h.drag_at(r.center());
    h.step();
    h.hover_at(r.left_center() - egui::vec2(400.0, 0.0));
    h.step();
    h.drop_at(r.left_center() - egui::vec2(400.0, 0.0));
    h.step();
}

/// Open the Parallax window from the Windows menu and wait for its figures.
fn open_from_the_menu(h: &mut Harness<'_, TestApp>) {
    h.query_all_by_label("Windows")
        .min_by(|a, b| a.rect().top().total_cmp(&b.rect().top()))
        .expect("the Windows menu")
        .click();
    h.step();
    h.step();
    h.query_all_by_label_contains("Parallax")
        .find(|n| {
            n.accesskit_node()
                .label()
                .is_some_and(|l| l.starts_with("Parallax "))
        })
        .expect("the Windows menu's Parallax item")
        .click();
    h.step();
    settle(h);
}

/// From the menu: the figures of every pane's method under every parallax method,
/// finite and shown; the floor is `texel_aligned`'s (bit for bit: the same inputs and
/// the same deterministic steps) and the line that shows it says what it means; `none`
/// vs GT is the pane's own figure.
#[test]
fn the_window_opens_from_the_menu_and_measures_every_pane_method() {
    let mut h = harness(parallax_settings());
    settle(&mut h);
    assert!(!h.state().parallax.open);
    open_from_the_menu(&mut h);
    let app = h.state();
    assert!(app.parallax.open, "the menu item opens the window");
    let o = outcome(app);
    let panes = pane_methods(app);
    assert!(!panes.is_empty());
    // A row per pane method, in pane order.
    assert_eq!(
        o.rows.iter().map(|r| r.method).collect::<Vec<_>>(),
        panes,
        "a row per pane method"
    );
    // A column per parallax method, in the list's order, `none` first.
    assert_eq!(
        o.columns.iter().map(|c| c.method.id).collect::<Vec<_>>(),
        PARALLAX_METHODS.iter().map(|m| m.id).collect::<Vec<_>>()
    );
    for c in &o.columns {
        assert!(c.coordinate_error.is_finite(), "{}", c.method.id);
        let head = c.method.id.replace('-', "-\n");
        assert!(
            h.query_all_by_label(&head).count() >= 1,
            "no column {}",
            c.method.id
        );
        let e = format!("{:.3}", c.coordinate_error);
        assert!(shown(&h, &e), "{}'s coordinate error {e}", c.method.id);
    }
    h.get_by_label("none\nvs GT");
    let rendered = app.work.rendered.as_ref().expect("the panes");
    for r in &o.rows {
        assert_eq!(r.rel_rmse.len(), o.columns.len());
        assert_eq!(r.images.len(), o.columns.len());
        let id = METHODS[r.method].id();
        assert!(h.query_all_by_label(id).count() >= 1, "no row {id}");
        for e in r.rel_rmse.iter().chain([&r.vs_gt]) {
            assert!(e.is_finite() && *e >= 0.0, "{id}: {e}");
            assert!(shown(&h, &format!("{e:.4}")), "{id}: {e:.4} is not shown");
        }
        // None vs GT is today's figure: the pane's own.
        let pane = rendered
            .panes
            .iter()
            .find(|p| p.source.method() == Some(r.method))
            .and_then(|p| p.metrics)
            .expect("the pane's figures");
        assert!(
            (pane.rel_rmse - r.vs_gt).abs() <= 1e-9 * pane.rel_rmse.max(1.0),
            "{id}: pane {} against none vs GT {}",
            pane.rel_rmse,
            r.vs_gt
        );
    }
    // The view the figures read is the shading's.
    let tk = &o.key.truth;
    assert_eq!(tk.shading, app.settings.shading);
    assert_eq!(tk.level, app.settings.level);
    assert!((elevation(tk.shading.view) - VIEW_ELEVATION).abs() < 1e-3);
    // The floor, as texel_aligned gives it, and its line with its meaning.
    let f = o.figures;
    assert!(
        f.floor > 0.01,
        "a relief at 20 degrees has a floor: {}",
        f.floor
    );
    assert_eq!(
        f.floor,
        direct_floor(app),
        "the floor shown is texel_aligned's"
    );
    let want = format!("Floor (GT vs GT*) {:.4}", f.floor);
    let line = h.get_by_label_contains(&want);
    let node = line.accesskit_node();
    let text = format!(
        "{}{}",
        node.label().unwrap_or_default(),
        node.value().unwrap_or_default()
    );
    assert!(text.contains(FLOOR), "{text}");
    assert!(shown(&h, &format!("{:.4}", f.where_only)));
    assert!(shown(&h, &format!("{:.4}", f.which_only)));
    assert!(shown(&h, "Heights: integrated from the normals"));
    // The window's size changes nothing: no new measurement, the same figures.
    let (id, floor) = (o.id, f.floor);
    h.set_size(egui::vec2(1024.0, 700.0));
    settle(&mut h);
    let o = outcome(h.state());
    assert_eq!((o.id, o.figures.floor), (id, floor));
}

/// The relief slider dragged to its left end (0: the base plane) gives a floor of 0
/// (GT* is GT bit for bit: every ray lands in its own texel), no shift, where and which
/// 0 up to rounding, and the figures of the parallax methods that move the texture
/// point today's.
#[test]
fn the_relief_at_zero_gives_a_floor_of_zero() {
    let mut h = harness(parallax_settings());
    settle(&mut h);
    h.state_mut().parallax.open = true;
    settle(&mut h);
    assert!(outcome(h.state()).figures.floor > 0.01);
    slide_to_the_left_end(&mut h, "relief factor");
    assert_eq!(h.state().parallax.relief, 0.0, "the slider's left end");
    settle(&mut h);
    let app = h.state();
    let o = outcome(app);
    assert_eq!(o.key.truth.relief, 0.0);
    assert_eq!(o.figures.floor, 0.0);
    // The partial truths are sums of their own (over overlaps and seen areas): 0 up
    // to rounding.
    assert!(o.figures.where_only < 1e-6, "{}", o.figures.where_only);
    assert!(o.figures.which_only < 1e-6, "{}", o.figures.which_only);
    assert_eq!(o.figures.rms_offset, 0.0);
    assert_eq!(o.seen.hidden, 0);
    assert_eq!(direct_floor(app), 0.0);
    assert!(shown(&h, "Floor (GT vs GT*) 0.0000"));
    // The methods that move the texture point read at the base point (H_k = 0), so
    // they are today's; the masking ones still weight the normals towards the viewer
    // (the normals' own slopes, whatever the heights).
    let mut moved = 0;
    for r in &o.rows {
        for (e, c) in r.rel_rmse.iter().zip(&o.columns) {
            assert!(e.is_finite());
            if c.method.mask == Mask::None {
                assert!(
                    (e - r.vs_gt).abs() <= 1e-12,
                    "{}: {e} against {}",
                    c.method.id,
                    r.vs_gt
                );
                moved += 1;
            }
        }
    }
    assert!(
        moved >= 2 * o.rows.len(),
        "none and at least one point method"
    );
}

/// The elevation sliders move the view and the light, each keeping its azimuth, and
/// the figures follow the view.
#[test]
fn the_elevation_sliders_keep_the_azimuths() {
    let d = glam::Vec3::new(0.4, -0.3, 0.866);
    for e in [5.0f32, 15.0, 45.0, 89.0] {
        let v = with_elevation(d, e);
        assert!((v.length() - 1.0).abs() < 1e-6);
        assert!((elevation(v) - e).abs() < 1e-3, "{e}");
        assert!((v.y.atan2(v.x) - d.y.atan2(d.x)).abs() < 1e-5);
    }
    // Straight up has no azimuth: +x.
    let v = with_elevation(glam::Vec3::Z, 30.0);
    assert!(v.y.abs() < 1e-7 && v.x > 0.0);

    let mut h = harness(parallax_settings());
    settle(&mut h);
    h.state_mut().parallax.open = true;
    settle(&mut h);
    let before = h.state().settings.shading;
    for label in ["view elevation, degrees", "light elevation, degrees"] {
        // Left end: the lowest elevation the sliders sweep.
        slide_to_the_left_end(&mut h, label);
    }
    settle(&mut h);
    let app = h.state();
    let s = app.settings.shading;
    let low = *crate::app::windows::parallax::ELEVATIONS.start();
    for (now, was) in [(s.view, before.view), (s.light, before.light)] {
        assert!((elevation(now) - low).abs() < 1e-3, "{now:?}");
        assert!((now.y.atan2(now.x) - was.y.atan2(was.x)).abs() < 1e-5);
    }
    let o = outcome(app);
    assert_eq!(
        o.key.truth.shading, s,
        "the figures are of the new view and light"
    );
    assert_eq!(o.figures.floor, direct_floor(app));
}

/// The window in the dock at 1280x800 on the tiles at 20 degrees.
#[test]
fn snapshot_of_the_parallax_window() {
    let Some(setup) = vulkan_setup() else {
        ndfscope_core::skip::skip("no software Vulkan adapter (lavapipe) for the snapshot");
        return;
    };
    let mut h = picture_harness(parallax_settings(), egui::vec2(1280.0, 800.0), Some(setup));
    settle(&mut h);
    h.state_mut().parallax.open = true;
    settle(&mut h);
    outcome(h.state());
    h.remove_cursor();
    h.step();
    h.snapshot("app_parallax");
}

/// Past the app's budget (a microsecond: any march is past it) the window asks before it
/// marches: Cancel keeps the figures shown and says what was not computed; Start anyway
/// marches.
#[test]
fn the_march_past_the_budget_asks_first() {
    let mut h = harness(parallax_settings());
    settle(&mut h);
    h.state_mut().parallax.open = true;
    settle(&mut h);
    let first = outcome(h.state()).id;
    assert!(
        h.state().parallax.asking.is_none(),
        "under the default budget"
    );
    {
        let app = h.state_mut();
        app.budget_seconds = 1e-6;
        app.parallax.relief = 0.5;
    }
    settle(&mut h);
    let (e, key) = h.state().parallax.asking.clone().expect("the dialog asks");
    assert_eq!(key.truth.relief, 0.5);
    assert!(e.seconds > 1e-6, "{e:?}");
    assert!(shown(
        &h,
        "Marching the parallax's rays (4 x 4 a texel of 128x128)"
    ));
    h.get_by_label("Cancel").click();
    for _ in 0..3 {
        h.step();
    }
    settle(&mut h);
    let app = h.state();
    assert!(app.parallax.asking.is_none() && !app.parallax.busy());
    assert_eq!(outcome(app).id, first, "the figures stay");
    assert!(shown(&h, "Not computed: Marching the parallax's rays"));
    // Asked again (another relief): Start anyway marches.
    h.state_mut().parallax.relief = 0.25;
    settle(&mut h);
    assert!(h.state().parallax.asking.is_some());
    h.get_by_label("Start anyway").click();
    for _ in 0..3 {
        h.step();
    }
    settle(&mut h);
    let o = outcome(h.state());
    assert_eq!(o.key.truth.relief, 0.25);
    assert!(o.figures.floor.is_finite());
}
