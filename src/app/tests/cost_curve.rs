//! The cost-curve window driven headless: opened with its shortcut on a small
//! perspective view, it measures in the background and plots supersampling's curve and
//! one point per method.

use super::{CostCurveWindow, CostKey, CostRequest, measure};
use crate::app::NdfApp;
use crate::app::jobs::Token;
use crate::app::panes::gpu::GpuDevice;
use crate::app::settings::{Settings, ViewMode};
use crate::app::tests::{TestApp, build_app};
use crate::app::widgets::budget::Gated;
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable};
use ndfscope_core::map::MapSpec;
use ndfscope_core::methods::METHODS;
use std::time::{Duration, Instant};

/// Step frames until every background job, the measurement's too, is done (and the
/// result is drawn).
fn settle(h: &mut Harness<'_, TestApp>) {
    let start = Instant::now();
    loop {
        h.step();
        if !h.state().busy() && !h.state().cost.busy() {
            break;
        }
        assert!(
            start.elapsed() < Duration::from_secs(300),
            "background work did not finish"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    h.step();
    h.step();
}

/// The window's line of METHODS[i] (its figures, equivalent spp and speedup).
fn method_line(h: &Harness<'_, TestApp>, i: usize) -> String {
    let query = format!("{}: error", METHODS[i].info.name);
    let line = h.get_by_label_contains(&query);
    let node = line.accesskit_node();
    format!(
        "{} {}",
        node.label().unwrap_or_default(),
        node.value().unwrap_or_default()
    )
}

/// The app on a 64-pixel perspective view of a small builtin, its cost curve up to 16
/// spp.
fn small_view() -> Harness<'static, TestApp> {
    let settings = Settings {
        map: MapSpec::builtin("bumps@64x64"),
        view: ViewMode::Perspective,
        perspective_resolution: 64,
        spp: 4,
        ..Default::default()
    };
    let b = Harness::builder()
        .with_size(egui::vec2(1280.0, 900.0))
        .with_max_steps(1000);
    let h = build_app(b, move |ctx| {
        let mut app = NdfApp::new(ctx, settings);
        app.cost = CostCurveWindow {
            cap: 16,
            ..Default::default()
        };
        app
    });
    h
}

/// A 64-pixel perspective view of a small builtin, a curve up to 16 spp.
#[test]
fn the_window_measures_and_plots_the_curve_and_every_method() {
    let mut h = small_view();
    settle(&mut h);
    assert!(!h.state().cost.open);
    h.key_press(egui::Key::C);
    settle(&mut h);
    let app = h.state();
    assert!(app.cost.open);
    let m = match app.cost.result.as_ref().expect("a measurement") {
        Ok(m) => m,
        Err(e) => panic!("the measurement failed: {e}"),
    };
    // The perspective view's own camera, as the panes render it.
    assert_eq!(m.key.camera, app.settings.render_camera());
    assert_eq!(m.key.cap, 16);
    // The reference refines up to 2 x 16 samples (it starts there: fewer than 64), so
    // the curve is N = 1, 2, 4, 8, 16.
    assert_eq!(m.reference_spp, 32);
    let spp: Vec<usize> = m.curve.iter().map(|c| c.spp).collect();
    assert_eq!(spp, [1, 2, 4, 8, 16]);
    let d = m.plot_data();
    assert_eq!(d.left_out, 0, "{m:?}");
    assert_eq!(d.curve.len(), 5);
    let baked = app
        .work
        .loaded
        .as_ref()
        .unwrap()
        .bakes
        .iter()
        .filter(|b| matches!(b, Some(Ok(_))))
        .count();
    assert_eq!(baked, METHODS.len());
    assert_eq!(d.methods.len(), baked, "one point per method");
    for (_, p) in &d.curve {
        assert!(p[0].is_finite() && p[1].is_finite(), "{p:?}");
    }
    for (i, p, same) in &d.methods {
        assert!(p[0].is_finite() && p[1].is_finite(), "{i}: {p:?}");
        // Where the curve has the method's error: the same height, to the right by the
        // speedup.
        let s = same.expect("every method has an equivalent");
        assert!((s[1] - p[1]).abs() < 1e-12);
    }
    // Monte Carlo: e ~ N^-1/2, so 16 spp has a quarter of the error of 1 spp; half is
    // allowed for the noise of the points.
    assert!(
        m.curve[4].rel_rmse < 0.5 * m.curve[0].rel_rmse,
        "{:?}",
        m.curve
    );
    // The window says it per method, and what the axes measure.
    h.get_by_label("Relative RMSE (debiased) vs. render time, s");
    for (i, f) in &m.methods {
        let q = f.equivalent.unwrap();
        let text = method_line(&h, *i);
        assert!(text.contains("spp supersampling"), "{text}");
        assert!(text.contains("(timed on the CPU)"), "{text}");
        assert_eq!(text.contains("extrapolated"), q.extrapolated, "{text}");
    }
}

/// On the GPU renderer (what the window measures with when the GPU draws the panes; a
/// headless device here, lavapipe in CI): supersampling's curve and every method's point
/// are GPU passes, and the window says so and names the adapter and the clock. Without
/// a Vulkan device this fails, unless NDFSCOPE_SKIP_GPU=1.
#[test]
fn on_the_gpu_renderer_the_curve_is_timed_on_the_gpu() {
    let gpu = match ndfscope_gpu::GpuContext::headless() {
        Ok(c) => c,
        Err(e) if std::env::var("NDFSCOPE_SKIP_GPU").is_ok_and(|v| v == "1") => {
            ndfscope_core::skip::skip(&format!("NDFSCOPE_SKIP_GPU=1 and no device: {e}"));
            return;
        }
        Err(e) => panic!("{e} (set NDFSCOPE_SKIP_GPU=1 to skip the GPU tests)"),
    };
    let mut h = small_view();
    settle(&mut h);
    h.key_press(egui::Key::C);
    settle(&mut h);
    let app = h.state();
    let cpu = app.cost.result.clone().expect("a measurement").unwrap();
    assert!(cpu.key.gpu.is_none() && cpu.timed_on == "the CPU renderer");
    let l = app.work.loaded.as_ref().unwrap();
    let q = CostRequest {
        key: CostKey {
            gpu: Some(gpu.info.name.clone()),
            ..cpu.key.clone()
        },
        prepared: l.prepared.clone(),
        bakes: (0..METHODS.len())
            .filter_map(|i| Some((i, l.baked(i)?.clone())))
            .collect(),
        progress: std::sync::Arc::new(Default::default()),
        gpu: Some(GpuDevice {
            device: gpu.device.clone(),
            queue: gpu.queue.clone(),
            info: gpu.info.clone(),
        }),
        budget: None,
    };
    let Some(Gated::Done(m)) = measure(q, &Token::fresh()) else {
        panic!("superseded, or past no budget")
    };
    let m = m.unwrap();
    assert!(m.timed_on.contains("the GPU renderer on"), "{}", m.timed_on);
    let spp: Vec<usize> = m.curve.iter().map(|c| c.spp).collect();
    assert_eq!(spp, [1, 2, 4, 8, 16]);
    assert!(m.curve.iter().all(|c| c.seconds > 0.0 && c.rel_rmse > 0.0));
    // The same reference: the GPU's supersampling converges to the CPU's.
    assert_eq!(m.reference_spp, cpu.reference_spp);
    assert!(
        m.curve[4].rel_rmse < 0.5 * m.curve[0].rel_rmse,
        "{:?}",
        m.curve
    );
    assert_eq!(m.methods.len(), METHODS.len(), "{:?}", m.failed);
    for ((i, g), (_, c)) in m.methods.iter().zip(&cpu.methods) {
        // The GPU draws what the CPU draws (tests/gpu.rs: to 1e-3), so the figures agree.
        assert!(
            g.seconds > 0.0 && (g.rel_rmse - c.rel_rmse).abs() < 1e-2,
            "{i}: {g:?} {c:?}"
        );
    }
    let (i, _) = m.methods[0];
    let timed_on = m.timed_on.clone();
    h.state_mut().cost.result = Some(Ok(m));
    h.step();
    h.step();
    let text = method_line(&h, i);
    assert!(text.contains("(timed on the GPU)"), "{text}");
    h.get_by_label_contains(&format!("timed on {timed_on}"));
}

/// On a shape the window says that its curve is the plane's (the camera's settings over
/// the tiled plane), and on the plane it says nothing of the kind.
#[test]
fn on_a_shape_the_window_says_the_curve_is_the_planes() {
    use ndfscope_core::lobes::Shading;
    use ndfscope_core::render::Perspective;
    for (shape, said) in [(Some("Sphere"), true), (None, false)] {
        let w = CostCurveWindow {
            open: true,
            on_shape: shape,
            ..Default::default()
        };
        let mut h = Harness::new_ui_state(
            |ui, w: &mut CostCurveWindow| {
                w.ui(
                    ui,
                    None,
                    Shading::default(),
                    Perspective::default(),
                    None,
                    60.0,
                );
            },
            w,
        );
        h.run();
        let found = h
            .query_by_label_contains("Measured on the plane, not on the sphere")
            .is_some();
        assert_eq!(found, said, "{shape:?}");
    }
}
