//! The side panel's parallax choice for the texel-aligned panes: its combo lists every
//! method of PARALLAX_METHODS; the choice survives the settings' round trip and older
//! settings load as `none`; on the GPU (lavapipe) pom redraws the method panes (their
//! captions say so, the ground truth stays GT) and `none` gives today's images back bit
//! for bit; with shadows on the panel says that the panes are none's, and they are.

use crate::app::jobs::data::Source;
use crate::app::panes::gpu::{GpuPanes, ParallaxPanes, pane_index, wgpu_options};
use crate::app::settings::Settings;
use crate::app::tests::{TestApp, settle, sized_harness, small_settings, vulkan_setup};
use crate::app::windows::parallax::with_elevation;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use ndfscope_core::parallax::methods::{NONE, PARALLAX_METHODS, POM};
use ndfscope_core::planes::Planes;
use std::time::{Duration, Instant};

/// The builtin tiles (their heights integrated from the normals) at level 1, the view
/// at a grazing 20 degrees, where pom moves what a texel shows.
fn grazing_settings() -> Settings {
    let mut s = small_settings();
    s.shading.view = with_elevation(s.shading.view, 20.0);
    s
}

/// Whether some node's label holds `text`.
fn shown(h: &Harness<'_, TestApp>, text: &str) -> bool {
    h.query_all_by_label_contains(text).next().is_some()
}

#[test]
fn the_parallax_combo_lists_every_method() {
    // Tall enough that the side panel's view section is on screen.
    let mut h = sized_harness(grazing_settings(), egui::vec2(1280.0, 2000.0));
    settle(&mut h);
    assert_eq!(h.state().settings.parallax, NONE.id, "none by default");
    h.get_by_label("parallax").click();
    h.step();
    h.step();
    for m in PARALLAX_METHODS {
        assert!(
            h.query_all_by_label(m.id).next().is_some(),
            "the combo lists {}",
            m.id
        );
    }
    h.get_by_label(POM.id).click();
    h.step();
    h.step();
    assert_eq!(h.state().settings.parallax, POM.id);
    // No GPU renderer here: the panel says that the CPU panes are none's.
    assert!(
        matches!(h.state().parallax_panes, ParallaxPanes::AsNone(_)),
        "{:?}",
        h.state().parallax_panes
    );
    assert!(shown(&h, "the CPU panes are none's"));
    assert!(!shown(&h, "+ pom"), "no caption claims pom on the CPU");
}

#[test]
fn the_settings_keep_the_parallax_choice() {
    let mut s = small_settings();
    s.parallax = POM.id.to_string();
    let json = serde_json::to_string(&s).unwrap();
    let mut back: Settings = serde_json::from_str(&json).unwrap();
    back.sanitize();
    assert_eq!(back.parallax, POM.id);
    assert_eq!(back.parallax_method().id, POM.id);
    // A settings file from before the choice loads as none.
    let old: Settings = serde_json::from_str(r#"{"spp":8,"level":3}"#).unwrap();
    assert_eq!(old.parallax, NONE.id);
    // An unknown id is none once sanitised.
    let mut odd: Settings = serde_json::from_str(r#"{"parallax":"no-such-parallax"}"#).unwrap();
    odd.sanitize();
    assert_eq!(odd.parallax, NONE.id);
}

/// A frame drawn (the panes' paint callbacks run in a render); a software GPU busy
/// building pipelines on a loaded machine may time out a frame's wait once.
fn frame(h: &mut Harness<'_, TestApp>) {
    h.step();
    if let Err(e) = h.render() {
        eprintln!("a frame again after: {e}");
        h.render().expect("a frame");
    }
}

/// Frames until the background work is done and the panes are drawn again.
fn redraw(h: &mut Harness<'_, TestApp>) {
    settle(h);
    for _ in 0..3 {
        frame(h);
    }
    settle(h);
    frame(h);
}

/// Every pane's description and image as the GPU last drew it, in pane order.
fn drawn(h: &Harness<'_, TestApp>) -> Vec<(Source, ndfscope_gpu::PaneDesc, Planes)> {
    let app = h.state();
    let g = app.gpu.as_ref().expect("GPU panes");
    app.settings
        .pane_sources()
        .into_iter()
        .map(|src| {
            let (d, p) = g.last_drawn(pane_index(src)).expect("drawn on the GPU");
            (src, d, p)
        })
        .collect()
}

fn is_today(d: &ndfscope_gpu::PaneDesc) -> bool {
    matches!(d.view, ndfscope_gpu::View::TexelAligned { .. })
}

#[test]
fn pom_redraws_the_panes_and_none_gives_them_back() {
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
    let settings = grazing_settings();
    let mut h = crate::app::tests::build_app(b, move |ctx| {
        let mut app = crate::app::NdfApp::new(ctx, settings);
        app.status.show_timings = false;
        app.gpu = GpuPanes::new(Some(&rs));
        app
    });
    settle(&mut h);
    let start = Instant::now();
    while !h.state().gpu_drawn() {
        // (While the pipelines build, a frame's wait may time out.)
        h.step();
        let _ = h.render();
        assert!(
            start.elapsed() < Duration::from_secs(300),
            "no GPU pipelines"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    redraw(&mut h);
    let before = drawn(&h);
    assert!(
        before.iter().all(|(_, d, _)| is_today(d)),
        "none: today's panes"
    );
    assert!(before.iter().any(|(s, _, _)| *s == Source::GroundTruth));

    // pom: every method pane read under it, its caption saying so; GT stays.
    h.state_mut().settings.parallax = POM.id.to_string();
    redraw(&mut h);
    assert_eq!(h.state().parallax_panes, ParallaxPanes::Drawn(&POM));
    let pom = drawn(&h);
    for ((src, _, was), (_, d, now)) in before.iter().zip(&pom) {
        assert!(
            now.data.iter().any(|v| *v > 0.0),
            "{}: not black under pom",
            src.name()
        );
        match src {
            Source::GroundTruth => {
                assert!(is_today(d), "the ground truth stays GT");
                assert_eq!(was.data, now.data, "the ground truth stays GT");
            }
            Source::Method(_) => {
                let ndfscope_gpu::View::TexelAlignedParallax { parallax, .. } = &d.view else {
                    panic!("{}: drawn as {:?}", src.name(), d.view);
                };
                assert_eq!(parallax.method, POM.id);
                assert_ne!(was.data, now.data, "{}: pom changes the pane", src.name());
                assert!(
                    shown(&h, &format!("{} + {}", src.name(), POM.id)),
                    "{}'s caption says pom",
                    src.name()
                );
            }
        }
    }
    assert!(shown(&h, "GT* is in the Parallax window"));

    // Back to none: today's images, bit for bit.
    h.state_mut().settings.parallax = NONE.id.to_string();
    redraw(&mut h);
    assert_eq!(h.state().parallax_panes, ParallaxPanes::Off);
    let back = drawn(&h);
    for ((src, d0, was), (_, d, now)) in before.iter().zip(&back) {
        assert_eq!(d0, d, "{}: today's description", src.name());
        assert_eq!(was.data, now.data, "{}: today's image", src.name());
    }
    assert!(!shown(&h, &format!("+ {}", POM.id)));

    // Shadows on: the panel says the panes are none's, and they are (shadowed).
    {
        let app = h.state_mut();
        app.shadows.open = true;
        app.shadows.on = true;
    }
    redraw(&mut h);
    let shadowed = drawn(&h);
    h.state_mut().settings.parallax = POM.id.to_string();
    redraw(&mut h);
    assert!(
        matches!(h.state().parallax_panes, ParallaxPanes::AsNone(_)),
        "{:?}",
        h.state().parallax_panes
    );
    assert!(shown(&h, "not with shadows on"));
    let under = drawn(&h);
    for ((src, d0, was), (_, d, now)) in shadowed.iter().zip(&under) {
        assert!(is_today(d), "{}: none's pane under shadows", src.name());
        assert_eq!(d0, d, "{}", src.name());
        assert_eq!(was.data, now.data, "{}: none's image", src.name());
    }
    assert!(!shown(&h, &format!("+ {}", POM.id)));
}
