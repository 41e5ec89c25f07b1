//! The Shadows window and the shadows on the panes, driven headless.

use crate::app::jobs::data::Source;
use crate::app::settings::{Settings, ViewMode};
use crate::app::tests::{harness, picture_harness, settle, small_settings, vulkan_setup};
use egui_kittest::kittest::Queryable;
use ndfscope_core::map::MapSpec;
use ndfscope_core::methods::METHODS;
use ndfscope_core::render;
use ndfscope_core::shadows::vis::VIS_METHODS;

/// The builtin tiles at level 1 under a light 20 degrees high, with diffuse shading so
/// that the shadows show.
fn shadow_settings() -> Settings {
    let mut s = Settings {
        map: MapSpec::builtin("tiles@128x128"),
        ..small_settings()
    };
    let e = 20f32.to_radians();
    s.shading.light = glam::Vec3::new(e.cos() * 0.8, e.cos() * 0.6, e.sin());
    s.shading.kd = 0.6;
    s
}

/// With shadows on, the window lists every visibility method with its errors, the
/// reference pane is the shadowed ground truth and a method's pane its radiance times
/// its visibility method's lit fraction (horizon-table for every pane, vsm for the
/// linear pane), drawn on the CPU; a click inspects the texel's horizon.
#[test]
fn shadows_on_the_panes_multiply_each_shading_by_its_visibility() {
    let mut h = harness(shadow_settings());
    settle(&mut h);
    {
        let app = h.state_mut();
        app.shadows.open = true;
        app.shadows.on = true;
        app.shadows.per_pane.insert("linear".into(), "vsm");
    }
    settle(&mut h);
    assert!(!h.state().gpu_drawn(), "shadows are drawn on the CPU");
    let app = h.state();
    let o = match &app.shadows.result {
        Some(Ok(o)) => o,
        Some(Err(e)) => panic!("{e}"),
        None => panic!("no shadows measured"),
    };
    assert_eq!(o.figures.methods.len(), VIS_METHODS.len());
    let lit = o.figures.lit_fraction;
    assert!(
        lit > 0.3 && lit < 0.99,
        "lit {lit}: the light must shadow part of the tiles"
    );
    assert!(o.heights.starts_with("integrated"), "{}", o.heights);
    for m in VIS_METHODS {
        assert!(
            h.query_all_by_label(m.id).count() >= 1,
            "{} is not shown",
            m.id
        );
    }
    assert!(h.query_all_by_label_contains("independence floor").count() >= 1);
    let r = app.work.rendered.as_ref().expect("rendered");
    let shadows = r.shadows.as_ref().expect("the panes show the shadows");
    let planes = |src: Source| {
        r.panes
            .iter()
            .find(|p| p.source == src)
            .and_then(|p| p.planes.clone())
            .expect("a picture")
    };
    assert_eq!(
        planes(Source::GroundTruth).data,
        o.figures.shaded_truth.data
    );
    let l = app.work.loaded.as_ref().unwrap();
    for (i, want_vis) in [(0usize, "vsm"), (2, "horizon-table")] {
        let src = Source::Method(i);
        assert!(
            app.settings.pane_sources().contains(&src),
            "{}",
            METHODS[i].id()
        );
        assert_eq!(shadows.vis_ids[i], want_vis);
        let plain = render::method_texel_aligned(
            &l.prepared,
            l.baked(i).unwrap(),
            &app.settings.shading,
            1,
        );
        let vis = &o
            .figures
            .methods
            .iter()
            .find(|m| m.id == want_vis)
            .unwrap()
            .visibility;
        let got = planes(src);
        for (t, (g, p)) in got.data.chunks(3).zip(plain.data.chunks(3)).enumerate() {
            for c in 0..3 {
                assert!((g[c] - p[c] * vis.data[t]).abs() <= 1e-6 * p[c].abs().max(1.0));
            }
        }
    }
    // A texel selected (as a click on a pane selects it) has its horizon inspected.
    h.state_mut().select([64.0, 64.0], 1);
    settle(&mut h);
    let o = match &h.state().shadows.result {
        Some(Ok(o)) => o,
        _ => panic!("no shadows"),
    };
    let t = o
        .texel
        .as_ref()
        .expect("a texel")
        .as_ref()
        .expect("inspected");
    assert_eq!(t.level, 1);
    assert_eq!(t.angles.len(), 4);
    h.get_by_label_contains("Horizon angles of the footprint");
    h.get_by_label_contains("The footprint's horizon towards every azimuth");
    // Off again: the panes show their plain shading.
    h.state_mut().shadows.on = false;
    settle(&mut h);
    assert!(h.state().work.rendered.as_ref().unwrap().shadows.is_none());
}

/// In the perspective view with shadows on, the panes render the shadowed surface: a
/// method's pane is its plain render times the every-pane visibility method at its taps
/// (never brighter, darker somewhere), and the reference is keyed by that surface.
#[test]
fn the_perspective_view_renders_the_shadowed_surface() {
    let mut s = shadow_settings();
    s.view = ViewMode::Perspective;
    s.perspective_resolution = 64;
    s.reference_cap = 64;
    let mut h = harness(s);
    {
        let app = h.state_mut();
        app.shadows.open = true;
        app.shadows.on = true;
    }
    settle(&mut h);
    h.get_by_label_contains("Perspective view: the reference shades");
    let app = h.state();
    let l = app.work.loaded.as_ref().unwrap();
    assert_ne!(
        app.work.surface_id(),
        Some(l.map_id),
        "the shadowed surface"
    );
    let r = app.work.rendered.as_ref().expect("rendered");
    let src = Source::Method(0);
    let got = r
        .panes
        .iter()
        .find(|p| p.source == src)
        .and_then(|p| p.planes.clone())
        .expect("a picture");
    let cam = app.settings.render_camera();
    let plain = render::method_perspective(
        &l.prepared,
        l.baked(0).unwrap(),
        &app.settings.shading,
        &cam,
    );
    let mut darker = 0;
    for (g, p) in got.data.iter().zip(&plain.data) {
        assert!(*g <= p * (1.0 + 1e-5) + 1e-7, "{g} > {p}");
        darker += (*g < 0.9 * p) as usize;
    }
    assert!(darker > 0, "no pixel is shadowed");
}

#[test]
fn snapshot_of_the_shadows_window() {
    let Some(setup) = vulkan_setup() else {
        ndfscope_core::skip::skip("no software Vulkan adapter (lavapipe) for the snapshot");
        return;
    };
    // The shipped bricks (their height map beside them) at level 2.
    let mut s = shadow_settings();
    s.map = Settings::default().map;
    s.level = 2;
    let mut h = picture_harness(s, egui::vec2(1400.0, 1000.0), Some(setup));
    settle(&mut h);
    {
        let app = h.state_mut();
        app.shadows.open = true;
        app.shadows.on = true;
    }
    settle(&mut h);
    h.get_by_label(&format!("pane: {}", Source::Method(0).name()))
        .click();
    settle(&mut h);
    // The window in front of the inspector's panel: close the panel, keep the texel.
    h.state_mut().inspector.open = false;
    settle(&mut h);
    h.remove_cursor();
    h.step();
    h.snapshot("app_shadows");
}

/// The GPU panes with shadows on (lavapipe, the app's own device request): in the level
/// view each method's pane is drawn lit with its own visibility method (vsm for the
/// linear pane, the every-pane method for the others), the reference with V_x, and each
/// pane's radiance is the CPU's shadowed picture, texel for texel, to tests/gpu.rs's
/// tolerance (1e-3 peak + 1e-4).
#[test]
fn the_gpu_panes_draw_the_shadows() {
    use crate::app::panes::gpu::{GpuPanes, pane_index, wgpu_options};
    use std::time::{Duration, Instant};
    let rs = vulkan_setup().and_then(|_| {
        let egui_wgpu::WgpuSetup::CreateNew(mut setup) = wgpu_options().wgpu_setup else {
            return None;
        };
        setup.instance_descriptor.backends = egui_wgpu::wgpu::Backends::VULKAN;
        Some(egui_kittest::wgpu::create_render_state(
            egui_wgpu::WgpuSetup::CreateNew(setup),
            egui_wgpu::RendererOptions::PREDICTABLE,
        ))
    });
    let Some(rs) = rs else {
        ndfscope_core::skip::skip("no software Vulkan adapter (lavapipe) for the GPU panes");
        return;
    };
    let b = egui_kittest::Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .with_max_steps(1000)
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(
            rs.clone(),
        ));
    let settings = shadow_settings();
    let mut h = crate::app::tests::build_app(b, move |ctx| {
        let mut app = crate::app::NdfApp::new(ctx, settings);
        app.status.show_timings = false;
        app.gpu = GpuPanes::new(Some(&rs));
        app.shadows.open = true;
        app.shadows.on = true;
        app.shadows.per_pane.insert(METHODS[0].id().into(), "vsm");
        app
    });
    settle(&mut h);
    let start = Instant::now();
    while !h.state().gpu_drawn() {
        h.step();
        h.render().expect("a frame");
        assert!(
            start.elapsed() < Duration::from_secs(300),
            "no GPU pipelines"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    settle(&mut h);
    h.render().expect("a frame");
    h.step();
    h.render().expect("a frame");
    let app = h.state();
    let r = app.work.rendered.as_ref().expect("rendered");
    assert!(r.shadows.is_some(), "the CPU's panes show the shadows");
    let g = app.gpu.as_ref().expect("GPU panes");
    let (mw, mh) = (128.0f32, 128.0f32);
    for src in app.settings.pane_sources() {
        let (desc, got) = g.last_drawn(pane_index(src)).expect("drawn on the GPU");
        let want_vis = src.method().map(|i| app.shadows.method_of(i));
        match (desc.light, want_vis) {
            (ndfscope_gpu::Light::Shadowed { vis }, Some(w)) => assert_eq!(vis, w),
            (ndfscope_gpu::Light::Shadowed { .. }, None) => {}
            (l, _) => panic!("{}: lit as {l:?}", src.name()),
        }
        let cpu = r
            .panes
            .iter()
            .find(|p| p.source == src)
            .and_then(|p| p.planes.clone())
            .expect("a CPU picture");
        let ndfscope_gpu::View::TexelAligned {
            level: 1,
            center,
            zoom,
        } = desc.view
        else {
            panic!("the level view at level 1: {:?}", desc.view);
        };
        let (kw, kh) = (cpu.width as f32, cpu.height as f32);
        let c = glam::Vec2::new(center.x * kw / mw, center.y * kh / mh);
        let half = glam::Vec2::new(got.width as f32, got.height as f32) * 0.5;
        let (mut worst, mut peak) = (0.0f32, 0.0f32);
        for py in 0..got.height {
            for px in 0..got.width {
                let t = c + (glam::Vec2::new(px as f32, py as f32) + 0.5 - half) / zoom;
                let x = (t.x.floor() as i64).rem_euclid(cpu.width as i64) as usize;
                let y = (t.y.floor() as i64).rem_euclid(cpu.height as i64) as usize;
                let want = cpu.texel(x, y);
                for (ch, w) in want.iter().enumerate() {
                    let a = got.data[(py * got.width + px) * 3 + ch];
                    worst = worst.max((a - w).abs());
                    peak = peak.max(w.abs());
                }
            }
        }
        println!(
            "{} on the GPU under shadows: max abs error {worst:.3e} against the CPU (peak {peak:.3})",
            src.name()
        );
        assert!(
            peak > 0.0 && worst <= 1e-3 * peak + 1e-4,
            "{}: {worst}",
            src.name()
        );
    }
    // The perspective view: each method's pane is its own visibility method's shadowed
    // surface, as the CPU renders it at the pane's camera.
    h.state_mut().settings.view = ViewMode::Perspective;
    settle(&mut h);
    for _ in 0..3 {
        h.render().expect("a frame");
        h.step();
    }
    settle(&mut h);
    h.render().expect("a frame");
    let ps = {
        let app = h.state_mut();
        let fk = app.shadow_figure_key().expect("a map");
        app.shadows.pane_shadows(&fk).expect("shadows on the panes")
    };
    let app = h.state();
    let l = app.work.loaded.as_ref().unwrap();
    let g = app.gpu.as_ref().expect("GPU panes");
    for i in app
        .settings
        .pane_sources()
        .iter()
        .filter_map(|s| s.method())
    {
        let (desc, got) = g.last_drawn(i).expect("drawn on the GPU");
        assert_eq!(
            desc.light,
            ndfscope_gpu::Light::Shadowed {
                vis: app.shadows.method_of(i)
            }
        );
        let ndfscope_gpu::View::Perspective(cam) = desc.view else {
            panic!("the perspective view: {:?}", desc.view);
        };
        let cam = render::Perspective {
            width: got.width,
            height: got.height,
            ..cam
        };
        let surface = ps.surface_of(i).expect("the pane's shadowed surface");
        let want = render::method_perspective(surface, l.baked(i).unwrap(), &desc.shading, &cam);
        let (mut worst, mut peak) = (0.0f32, 0.0f32);
        for (a, b) in got.data.iter().zip(&want.data) {
            worst = worst.max((a - b).abs());
            peak = peak.max(b.abs());
        }
        println!(
            "{} on the GPU under {} (perspective): max abs error {worst:.3e} (peak {peak:.3})",
            METHODS[i].info.name,
            app.shadows.method_of(i)
        );
        assert!(peak > 0.0 && worst <= 1e-3 * peak + 1e-4, "{i}: {worst}");
    }
}

/// A closed window's measurement stops (a lesson goes on past windows whose figures take
/// long on the 2k bricks): closing the Shadows window while it measures leaves nothing
/// running and no result, and opening it again measures again, to a result.
#[test]
fn closing_the_shadows_window_stops_its_measurement() {
    let mut h = harness(shadow_settings());
    settle(&mut h);
    h.state_mut().shadows.open = true;
    h.step();
    assert!(h.state().shadows.busy(), "the open window measures");
    h.state_mut().shadows.open = false;
    h.step();
    let app = h.state();
    assert!(!app.shadows.busy(), "the closed window still measures");
    assert!(
        app.shadows.result.is_none(),
        "a result of a stopped measurement"
    );
    h.state_mut().shadows.open = true;
    settle(&mut h);
    assert!(matches!(h.state().shadows.result, Some(Ok(_))));
}
