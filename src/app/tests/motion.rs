//! The perspective view's camera path driven headless: a step moves every pane to the
//! next frame together (the CPU renders, the converging reference and the GPU panes'
//! descriptions take the frame's camera), Space plays and pauses, and the Shimmer window
//! measures the loop in the background and gives every shown method its TDE.

use crate::app::NdfApp;
use crate::app::jobs::compute::ViewKey;
use crate::app::jobs::data::Source;
use crate::app::settings::Settings;
use crate::app::tests::{
    TestApp, build_app, harness, label_text, perspective_settings, picture_harness, settle,
    vulkan_setup,
};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use ndfscope_core::methods::METHODS;
use ndfscope_core::render::paths::PathKind;
use std::time::{Duration, Instant};

/// What every pane shows at one frame: the camera of the CPU render, of the converging
/// reference and of each GPU pane's description, and the pictures.
struct Frame {
    render_camera: ndfscope_core::render::Perspective,
    methods: Vec<(Source, Vec<egui::Color32>)>,
    reference: Vec<egui::Color32>,
}

/// The frame the app shows, checked to be the same frame in every pane: the path's
/// camera `t` of the settings' camera.
fn frame_shown(h: &Harness<'_, TestApp>, t: usize) -> Frame {
    let app = h.state();
    let s = &app.settings;
    assert_eq!(s.motion.frame, t);
    let path = s.motion.path();
    let cam = path.camera(&s.camera, t);
    assert_eq!(s.frame_camera(), cam);
    let render_camera = s.sized(cam, s.perspective_resolution);
    assert_eq!(s.render_camera(), render_camera);
    // The CPU render of every method pane is of that camera...
    let r = app.work.rendered.as_ref().expect("a render");
    assert_eq!(r.view, ViewKey::Perspective(render_camera));
    // ... so is the converging reference of the reference pane...
    let shown = app.work.shown.as_ref().expect("a reference");
    assert_eq!(shown.accum.key.cam, render_camera.reference_camera());
    // ... and every GPU pane's description.
    let center = crate::app::panes::view::center(s, app.work.loaded.as_ref());
    let rect = egui::Rect::from_min_size(egui::pos2(0.0, 0.0), egui::vec2(320.0, 240.0));
    for src in s.pane_sources() {
        let (desc, _) = crate::app::panes::gpu_desc(s, center, src, rect, 1.0, 1.0);
        assert_eq!(desc.view, ndfscope_gpu::View::Perspective(cam), "{src:?}");
    }
    let methods = r
        .panes
        .iter()
        .filter(|p| p.source != Source::GroundTruth)
        .map(|p| {
            let img = p.radiance.as_ref().expect("a picture");
            (p.source, img.pixels.clone())
        })
        .collect();
    Frame {
        render_camera,
        methods,
        reference: shown.radiance.pixels.clone(),
    }
}

/// A step (the bar's button, then the keys) moves every pane to the next frame of the
/// path: each picture changes, and every pane shows the frame's camera; a step back
/// shows the same pictures as before.
#[test]
fn a_step_moves_every_pane_to_the_next_frame_together() {
    let mut h = harness(perspective_settings());
    settle(&mut h);
    assert_eq!(h.state().settings.motion.path, PathKind::Pan);
    let f0 = frame_shown(&h, 0);
    assert_eq!(f0.render_camera, {
        let s = &h.state().settings;
        s.sized(s.camera, s.perspective_resolution)
    });
    h.get_by_label("next frame").click();
    settle(&mut h);
    let f1 = frame_shown(&h, 1);
    assert_ne!(f0.render_camera, f1.render_camera);
    let differ = |a: &Frame, b: &Frame| {
        assert_eq!(a.methods.len(), 3);
        for ((sa, pa), (sb, pb)) in a.methods.iter().zip(&b.methods) {
            assert_eq!(sa, sb);
            assert_ne!(pa, pb, "{sa:?}: the picture moved with the frame");
        }
        assert_ne!(
            a.reference, b.reference,
            "the reference moved with the frame"
        );
    };
    differ(&f0, &f1);
    h.key_press(egui::Key::Period);
    settle(&mut h);
    let f2 = frame_shown(&h, 2);
    differ(&f1, &f2);
    // Back a frame: the same pictures as frame 1's (the frame, not the history, makes
    // them).
    h.key_press(egui::Key::Comma);
    settle(&mut h);
    let back = frame_shown(&h, 1);
    for ((_, a), (_, b)) in back.methods.iter().zip(&f1.methods) {
        assert_eq!(a, b);
    }
    assert_eq!(back.reference, f1.reference);
    // The path's last frame steps on to frame 0, the camera itself.
    let frames = h.state().settings.motion.path().frames;
    h.state_mut().settings.motion.frame = frames - 1;
    h.key_press(egui::Key::Period);
    settle(&mut h);
    let again = frame_shown(&h, 0);
    assert_eq!(again.render_camera, f0.render_camera);
}

/// Space plays (the frames advance, every pane in step, the reference pane a frame's 16
/// spp) and pauses (the reference converges at the frame shown); in the texel-aligned
/// view it says why it does not play.
#[test]
fn space_plays_and_pauses() {
    let mut h = harness(perspective_settings());
    settle(&mut h);
    assert!(!h.state().settings.motion.playing);
    h.key_press(egui::Key::Space);
    h.step();
    assert!(h.state().settings.motion.playing);
    h.get_by_label("Pause");
    let start = Instant::now();
    let mut reference_seen = false;
    while h.state().settings.motion.frame < 3 {
        h.step();
        let app = h.state();
        let s = &app.settings;
        // Whatever the CPU render shows is one frame of the path, every pane of it.
        if let Some(r) = &app.work.rendered
            && let ViewKey::Perspective(cam) = r.view
            && r.panes
                .iter()
                .any(|p| p.source == Source::GroundTruth && p.radiance.is_some())
        {
            let path = s.motion.path();
            assert!(
                (0..path.frames)
                    .any(|t| s.sized(path.camera(&s.camera, t), s.perspective_resolution) == cam),
                "{cam:?}"
            );
            reference_seen = true;
        }
        assert!(start.elapsed() < Duration::from_secs(120), "no frames came");
        std::thread::sleep(Duration::from_millis(5));
    }
    assert!(
        reference_seen,
        "the reference pane is rendered with the frame"
    );
    assert_eq!(
        label_text(&h, Source::GroundTruth.name()),
        format!(
            "playing: 16 spp a frame, noisy — {}",
            Source::GroundTruth.name()
        )
    );
    assert!(label_text(&h, METHODS[0].info.name).starts_with("playing · frame"));
    h.key_press(egui::Key::Space);
    h.step();
    let app = h.state();
    assert!(!app.settings.motion.playing);
    let (n, secs) = app.playback.last.expect("the run's frames");
    assert!(n >= 3 && secs > 0.0, "{n} frames in {secs} s");
    let t = app.settings.motion.frame;
    settle(&mut h);
    // Paused: the reference converges at the frame shown, the labels have figures.
    frame_shown(&h, t);
    assert!(label_text(&h, Source::GroundTruth.name()).starts_with("reference 256 spp"));
    // The bar's button plays too.
    h.get_by_label("Play").click();
    h.step();
    h.step();
    assert!(h.state().settings.motion.playing);
    h.get_by_label("Pause").click();
    h.step();
    assert!(!h.state().settings.motion.playing);
    // The texel-aligned view has no camera path: Space says so.
    h.key_press(egui::Key::V);
    h.step();
    h.key_press(egui::Key::Space);
    h.step();
    let app = h.state();
    assert!(!app.settings.motion.playing);
    assert!(
        app.status
            .status
            .as_ref()
            .is_some_and(|s| s.text.contains("perspective view")),
    );
}

/// The app on a small perspective view whose Shimmer window measures the sub-pixel
/// loop (8 frames) at `width` pixels across with `spp` a frame.
fn shimmer_settings() -> Settings {
    let mut s = perspective_settings();
    s.motion.set_kind(PathKind::Subpixel);
    s
}

/// Step frames until every background job, the shimmer measurement's too, is done.
fn settle_shimmer(h: &mut Harness<'_, TestApp>) {
    settle(h);
    assert!(!h.state().shimmer.busy());
}

/// The Shimmer window, opened with its key on a tiny view, measures the loop in the
/// background and shows a TDE with its standard error for every shown method, with
/// supersampling's fresh and fixed curves.
#[test]
fn the_shimmer_window_measures_a_tde_per_method() {
    let b = Harness::builder()
        .with_size(egui::vec2(1280.0, 900.0))
        .with_max_steps(1000);
    let mut h = build_app(b, move |ctx| {
        let mut app = NdfApp::new(ctx, shimmer_settings());
        app.shimmer.width = 32;
        app.shimmer.spp = 8;
        app
    });
    settle(&mut h);
    assert!(!h.state().shimmer.open);
    h.key_press(egui::Key::M);
    settle_shimmer(&mut h);
    let app = h.state();
    assert!(app.shimmer.open);
    let m = match app.shimmer.result.as_ref().expect("a measurement") {
        Ok(m) => m.clone(),
        Err(e) => panic!("the measurement failed: {e}"),
    };
    let k = &m.key;
    assert_eq!((k.camera.width, k.camera.height), (32, 24));
    assert_eq!(k.path.kind, PathKind::Subpixel);
    assert_eq!(k.path.frames, 8);
    assert_eq!(k.spp, 8);
    assert!(m.loops);
    // Frame 0 is the perspective view's own camera, at the window's size.
    let s = &app.settings;
    assert_eq!(k.camera, s.sized(s.camera, 32));
    // Supersampling's curve: N = 1, 2, 4 below the reference's 8, fresh and fixed.
    let spp: Vec<(usize, &str)> = m.curve.iter().map(|p| (p.spp, p.pattern.name())).collect();
    assert_eq!(
        spp,
        [
            (1, "fresh"),
            (2, "fresh"),
            (4, "fresh"),
            (1, "fixed"),
            (2, "fixed"),
            (4, "fixed")
        ]
    );
    assert!(m.curve.iter().all(|p| p.tde.is_finite() && p.tde >= 0.0));
    // Fresh noise flickers: 4 spp shimmers less than 1 spp.
    assert!(m.curve[2].tde < m.curve[0].tde, "{:?}", m.curve);
    let panes: Vec<usize> = s.pane_sources().iter().filter_map(|p| p.method()).collect();
    let measured: Vec<usize> = m.methods.iter().map(|x| x.index).collect();
    assert_eq!(measured, panes, "every shown method");
    assert!(m.failed.is_empty(), "{:?}", m.failed);
    for x in &m.methods {
        let f = &x.figures;
        assert!(f.tde.is_finite() && f.tde >= 0.0, "{f:?}");
        assert!(
            f.tde_std_error.is_finite() && f.tde_std_error >= 0.0,
            "{f:?}"
        );
        assert!(f.tde_low <= f.tde && f.tde <= f.tde_high, "{f:?}");
        // The sub-pixel loop keeps one viewing geometry: static and shimmer are defined.
        assert!(f.static_.is_some() && f.shimmer.is_some(), "{f:?}");
        assert_eq!(x.flicker.len(), 32 * 24);
        // The window says it: TDE ± its standard error.
        let name = METHODS[x.index].info.name;
        h.get_by_label_contains(&format!(
            "{name}: TDE {:.3} ± {:.3}",
            f.tde, f.tde_std_error
        ));
    }
    h.get_by_label("Temporal-difference error (TDE) vs. samples per pixel");
    h.get_by_label_contains("TDE is the change of the error from frame to frame");
    h.get_by_label_contains("32x24 pixels (the window's size)");
    // The flicker map of another method.
    let second = METHODS[m.methods[1].index].info.id;
    h.get_by_label(second).click();
    h.step();
    assert_eq!(h.state().shimmer.selected, Some(m.methods[1].index));
}

/// The Shimmer window docked at 1280x800 on the sub-pixel loop, at its default size
/// (128x96, 32 spp a frame): the plot of TDE against spp with every method's line, and
/// a flicker map.
#[test]
fn snapshot_of_the_shimmer_window_at_1280x800() {
    let Some(setup) = vulkan_setup() else {
        ndfscope_core::skip::skip("no software Vulkan adapter (lavapipe) for the snapshot");
        return;
    };
    let mut h = picture_harness(shimmer_settings(), egui::vec2(1280.0, 800.0), Some(setup));
    settle(&mut h);
    h.state_mut().shimmer.open = true;
    settle_shimmer(&mut h);
    let m = h.state().shimmer.result.clone().expect("a measurement");
    let m = m.expect("measured");
    assert_eq!((m.key.camera.width, m.key.camera.height), (128, 96));
    h.remove_cursor();
    h.step();
    h.snapshot("app_shimmer_1280x800");
}

/// A render state on lavapipe with the device the GPU panes need (the app's own device
/// request), or None where there is no software Vulkan adapter.
fn gpu_render_state() -> Option<egui_wgpu::RenderState> {
    vulkan_setup()?;
    let egui_wgpu::WgpuSetup::CreateNew(mut setup) =
        crate::app::panes::gpu::wgpu_options().wgpu_setup
    else {
        return None;
    };
    setup.instance_descriptor.backends = egui_wgpu::wgpu::Backends::VULKAN;
    Some(egui_kittest::wgpu::create_render_state(
        egui_wgpu::WgpuSetup::CreateNew(setup),
        egui_wgpu::RendererOptions::PREDICTABLE,
    ))
}

/// The app with GPU panes on the harness's own device (the panes' paint callbacks run
/// when the harness renders), stepped until the GPU draws the panes.
fn gpu_harness(settings: Settings, size: egui::Vec2) -> Option<Harness<'static, TestApp>> {
    let rs = gpu_render_state()?;
    let b = Harness::builder()
        .with_size(size)
        .with_max_steps(1000)
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(
            rs.clone(),
        ));
    let mut h = build_app(b, move |ctx| {
        let mut app = NdfApp::new(ctx, settings);
        app.status.show_timings = false;
        app.gpu = crate::app::panes::gpu::GpuPanes::new(Some(&rs));
        assert!(
            app.gpu.is_some(),
            "lavapipe has the features the panes need"
        );
        app
    });
    settle(&mut h);
    let start = Instant::now();
    while !h.state().gpu_drawn() {
        h.step();
        h.render().expect("a frame");
        assert!(
            start.elapsed() < Duration::from_secs(300),
            "the GPU panes' pipelines were not built"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    settle(&mut h);
    h.render().expect("a frame");
    Some(h)
}

/// The pixels of the picture of pane `name` in a rendered frame.
fn pane_pixels(h: &Harness<'_, TestApp>, img: &image::RgbaImage, name: &str) -> Vec<u8> {
    let r = h.get_by_label(&format!("pane: {name}")).rect();
    let mut out = Vec::new();
    for y in r.top().ceil() as u32..r.bottom().floor() as u32 {
        for x in r.left().ceil() as u32..r.right().floor() as u32 {
            out.extend_from_slice(&img.get_pixel(x, y).0);
        }
    }
    out
}

/// Play with the GPU drawing the panes (lavapipe): every displayed frame is the path's
/// next, and every pane's picture (the reference's at its 16 spp a frame included)
/// changes from one to the next. The frames a second it reaches go to stderr.
#[test]
fn the_gpu_panes_play_one_path_frame_a_displayed_frame() {
    let Some(mut h) = gpu_harness(perspective_settings(), egui::vec2(960.0, 640.0)) else {
        ndfscope_core::skip::skip("no software Vulkan adapter (lavapipe) for the GPU panes");
        return;
    };
    let names: Vec<&str> = h
        .state()
        .settings
        .pane_sources()
        .iter()
        .map(|s| s.name())
        .collect();
    h.key_press(egui::Key::Space);
    h.step();
    assert!(h.state().settings.motion.playing);
    let mut last: Option<(usize, Vec<Vec<u8>>)> = None;
    let start = Instant::now();
    let n = 6;
    for _ in 0..n {
        let t = h.state().settings.motion.frame;
        h.step();
        let img = h.render().expect("a frame");
        // The frame drawn is t (the step then moves on to t + 1).
        assert_eq!(h.state().settings.motion.frame, t + 1, "one frame a step");
        let pics: Vec<Vec<u8>> = names.iter().map(|n| pane_pixels(&h, &img, n)).collect();
        if let Some((lt, lp)) = &last {
            assert_eq!(*lt + 1, t);
            for ((a, b), name) in lp.iter().zip(&pics).zip(&names) {
                assert_ne!(a, b, "{name} did not move from frame {lt} to {t}");
            }
        }
        last = Some((t, pics));
    }
    let secs = start.elapsed().as_secs_f64();
    eprintln!(
        "GPU panes on lavapipe, {} panes in a 960x640 window: {n} frames in {secs:.2} s, \
         {:.1} frames a second",
        names.len(),
        n as f64 / secs
    );
    assert_eq!(
        label_text(&h, Source::GroundTruth.name()),
        format!(
            "playing: 16 spp a frame, noisy — {}",
            Source::GroundTruth.name()
        )
    );
}
