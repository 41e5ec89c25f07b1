//! The lessons: every step applies its state and shows its text; the menu, Next and Back
//! reach them.

use crate::app::NdfApp;
use crate::app::lessons::{LESSON_VIEW_ELEVATION, STEPS};
use crate::app::settings::{Settings, ViewMode};
use crate::app::tests::{TestApp, harness, settle};
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable};
use ndfscope_core::lobes::Lobe;
use ndfscope_core::methods::{METHODS, fit, gaussian, linear, sh};
use ndfscope_core::render::paths::PathKind;
use ndfscope_core::rules::gsaa::tokuyoshi21;

/// A few frames (a playing step keeps the app busy, so no settling).
fn frames(h: &mut Harness<'_, TestApp>, n: usize) {
    for _ in 0..n {
        h.step();
    }
}

/// Wait for the map that a step asked for, with everything its panes need. The windows'
/// measurements a step starts (the colour window's on the 2k bricks, the shadows
/// window's horizon maps) are not waited for: the steps assert what the lesson set, and
/// a later step goes on while they run, as a person clicking Next does.
fn loaded(h: &mut Harness<'_, TestApp>, spec_contains: &str) {
    let start = std::time::Instant::now();
    loop {
        h.step();
        let app = h.state();
        let ok = app
            .work
            .loaded
            .as_ref()
            .is_some_and(|l| l.spec.spec.contains(spec_contains))
            && !app.work.busy()
            && app.panes.pending.click.is_none();
        if ok {
            break;
        }
        assert!(
            start.elapsed().as_secs() < 300,
            "the map {spec_contains} did not load"
        );
    }
}

fn shown(app: &NdfApp) -> Vec<&str> {
    app.settings.shown.iter().map(|s| s.as_str()).collect()
}

#[test]
fn every_lesson_step_applies() {
    let settings = Settings {
        reference_cap: 64,
        perspective_resolution: 64,
        ..Default::default()
    };
    let mut h = harness(settings);
    settle(&mut h);
    // Step 1 from the Lessons menu.
    h.get_by_label("Lessons").click();
    frames(&mut h, 2);
    h.get_by_label(STEPS[0].title).click();
    frames(&mut h, 3);
    {
        let app = h.state();
        assert_eq!(app.lessons.step, Some(0));
        assert_eq!(app.settings.view, ViewMode::Perspective);
        assert_eq!(shown(app), [linear::INFO.id]);
        assert!(app.settings.motion.playing);
        assert_eq!(app.settings.motion.path, PathKind::Pan);
    }
    h.get_by_label(STEPS[0].title);
    // Every other step by Next.
    for i in 1..STEPS.len() {
        h.get_by_label("Next").click();
        frames(&mut h, 2);
        assert_eq!(h.state().lessons.step, Some(i), "Next from step {i}");
        h.get_by_label(STEPS[i].title);
        let app = h.state();
        assert!(!app.settings.motion.playing, "step {i} is still");
        match i {
            1 => assert!(app.cost.open),
            2 => {
                assert_eq!(app.settings.view, ViewMode::TexelAligned);
                assert_eq!(app.settings.level, 3);
                assert_eq!(
                    (app.settings.shading.kd, app.settings.shading.ks),
                    (1.0, 0.0)
                );
                assert_eq!(shown(app), [linear::INFO.id]);
                loaded(&mut h, "materialx_brick_normal_2k");
                assert!(
                    h.state()
                        .work
                        .loaded
                        .as_ref()
                        .unwrap()
                        .prepared
                        .albedo
                        .is_some()
                );
            }
            3 => {
                assert_eq!(app.settings.level, 5);
                assert!(app.inspector.open);
                loaded(&mut h, "vgrooves");
                frames(&mut h, 2);
                let sel = h.state().inspector.selection.expect("a texel inspected");
                assert_eq!(sel.level, 5);
            }
            4 => assert!(app.plot.open && app.inspector.selection.is_some()),
            5 => assert_eq!(shown(app), [linear::INFO.id, gaussian::INFO.id]),
            6 => {
                assert_eq!(app.settings.view, ViewMode::Perspective);
                assert_eq!(shown(app), [gaussian::INFO.id, sh::INFO.id]);
            }
            7 => {
                assert!(app.colour.open && !app.inspector.open);
                loaded(&mut h, "materialx_brick_normal_2k");
            }
            8 => {
                assert!(app.shadows.open);
                frames(&mut h, 3);
                // The Shadows window lowers the default light to a grazing one.
                let e = h
                    .state()
                    .settings
                    .shading
                    .light
                    .normalize()
                    .z
                    .asin()
                    .to_degrees();
                assert!(e < 30.0, "light elevation {e}");
            }
            9 => {
                // Curvature's share: a flat map on the sphere, GGX, Fit with a rule.
                assert_eq!(app.settings.shape().map(|s| s.info.id), Some("sphere"));
                assert_eq!(app.settings.shading.lobe, Lobe::Ggx);
                assert_eq!(shown(app), [linear::INFO.id, fit::INFO.id]);
                let fit_i = METHODS.iter().position(|m| m.info.id == fit::INFO.id);
                assert_eq!(
                    app.settings.gsaa_of(fit_i.unwrap()).map(|r| r.id),
                    Some(tokuyoshi21::RULE.id)
                );
                assert!(app.settings.gsaa_of(0).is_none());
                loaded(&mut h, "builtin:flat");
                let app = h.state();
                let g = app.work.shown.as_ref().and_then(|s| s.accum.geometric);
                assert!(g.is_some_and(|g| g > 0.0), "the geometric part: {g:?}");
            }
            10 => {
                // Parallax: the bricks at a grazing view, the Parallax window open.
                assert!(app.parallax.open);
                assert_eq!(app.settings.view, ViewMode::TexelAligned);
                assert!(!app.settings.on_shape(), "back on the plane");
                assert_eq!(app.settings.shading.lobe, Lobe::BlinnPhong);
                let e = app.settings.shading.view.normalize().z.asin().to_degrees();
                assert!(
                    (e - LESSON_VIEW_ELEVATION).abs() < 1e-3,
                    "view elevation {e}"
                );
            }
            _ => unreachable!(),
        }
    }
    assert!(
        !h.query_all_by_label("Next")
            .any(|n| !n.accesskit_node().is_disabled()),
        "no Next after the last step"
    );
    h.get_by_label("Back").click();
    frames(&mut h, 2);
    assert_eq!(h.state().lessons.step, Some(STEPS.len() - 2));
    h.get_by_label("Close").click();
    frames(&mut h, 2);
    assert_eq!(h.state().lessons.step, None);
}

/// One step as a person sees it (docs/lesson.png is this snapshot): "Normal MIPs are not",
/// the V-grooves at level 5 with the inspector on a texel.
#[test]
fn snapshot_of_a_lesson_step() {
    let Some(setup) = crate::app::tests::vulkan_setup() else {
        ndfscope_core::skip::skip("no software Vulkan adapter (lavapipe) for the snapshot");
        return;
    };
    let settings = Settings {
        reference_cap: 64,
        ..Default::default()
    };
    let mut h =
        crate::app::tests::picture_harness(settings, egui::vec2(1280.0, 800.0), Some(setup));
    settle(&mut h);
    h.state_mut().lesson(3);
    loaded(&mut h, "vgrooves");
    settle(&mut h);
    h.remove_cursor();
    h.step();
    h.snapshot("app_lesson_step4");
}
