//! The app driven headless through egui_kittest: start-up panes, a click that selects a
//! texel, a corrupt file refused (through the drop path), a level change, settings; the
//! perspective view's own tests are in perspective_tests.rs.

mod budget;
mod colour;
mod environment;
mod flip;
mod lessons;
mod menu;
mod mesh;
mod motion;
mod parallax;
mod parallax_panes;
mod perspective;
mod shadows;
mod shapes;

use crate::app::NdfApp;
use crate::app::jobs::compute::ViewKey;
use crate::app::jobs::data::Source;
use crate::app::settings::{HeatKind, Settings, ViewMode, default_panes};
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable};
use ndfscope_core::map::MapSpec;
use std::time::{Duration, Instant};

pub(super) fn small_settings() -> Settings {
    Settings {
        map: MapSpec::builtin("tiles@128x128"),
        view: ViewMode::TexelAligned,
        level: 1,
        ..Default::default()
    }
}

/// A small perspective view at the default grazing angle whose reference stops at the
/// cap (the target, the smallest the slider offers, is below what 256 spp reach).
pub(super) fn perspective_settings() -> Settings {
    Settings {
        map: MapSpec::builtin("bumps@64x64"),
        view: ViewMode::Perspective,
        perspective_resolution: 64,
        reference_cap: 256,
        reference_target: 0.002,
        ..Default::default()
    }
}

/// The app as the tests drive it: made in the harness's first frame with the harness's
/// context, and shown each frame as eframe shows it, on a Ui covering the whole window
/// (the harness's own Ui has a margin). It derefs to the app.
pub(super) struct TestApp {
    app: Option<NdfApp>,
    make: Option<Box<dyn FnOnce(&egui::Context) -> NdfApp>>,
}

impl std::ops::Deref for TestApp {
    type Target = NdfApp;
    fn deref(&self) -> &NdfApp {
        self.app
            .as_ref()
            .expect("the app is made in the harness's first frame")
    }
}

impl std::ops::DerefMut for TestApp {
    fn deref_mut(&mut self) -> &mut NdfApp {
        self.app
            .as_mut()
            .expect("the app is made in the harness's first frame")
    }
}

/// The harness of the app `make` builds, from the builder `b`.
pub(super) fn build_app(
    b: egui_kittest::HarnessBuilder<TestApp>,
    make: impl FnOnce(&egui::Context) -> NdfApp + 'static,
) -> Harness<'static, TestApp> {
    let state = TestApp {
        app: None,
        make: Some(Box::new(make)),
    };
    b.build_ui_state(
        |ui, t: &mut TestApp| {
            let ctx = ui.ctx().clone();
            if let Some(make) = t.make.take() {
                t.app = Some(make(&ctx));
            }
            let mut root = egui::Ui::new(
                ctx.clone(),
                egui::Id::unique("ndfscope test root"),
                egui::UiBuilder::new()
                    .layer_id(egui::LayerId::background())
                    .max_rect(ctx.viewport_rect()),
            );
            if let Some(app) = &mut t.app {
                app.show(&mut root);
            }
        },
        state,
    )
}

pub(super) fn harness(settings: Settings) -> Harness<'static, TestApp> {
    sized_harness(settings, egui::vec2(1280.0, 800.0))
}

pub(super) fn sized_harness(settings: Settings, size: egui::Vec2) -> Harness<'static, TestApp> {
    build_app(
        Harness::builder().with_size(size).with_max_steps(1000),
        move |ctx| NdfApp::new(ctx, settings),
    )
}

/// Step frames until every background job is done (and the result is drawn).
pub(super) fn settle(h: &mut Harness<'_, TestApp>) {
    let start = Instant::now();
    loop {
        h.step();
        if !h.state().busy() {
            break;
        }
        assert!(
            start.elapsed() < Duration::from_secs(300),
            "background work did not finish"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    // Draw the results, then let the accessibility tree catch up.
    h.step();
    h.step();
}

/// The text of the label of the pane named `name`: "figures — name".
pub(super) fn label_text(h: &Harness<'_, TestApp>, name: &str) -> String {
    let query = format!(" — {name}");
    let label = h.get_by_label_contains(&query);
    let node = label.accesskit_node();
    format!(
        "{}{}",
        node.label().unwrap_or_default(),
        node.value().unwrap_or_default()
    )
}

fn pane_names() -> Vec<&'static str> {
    let mut v: Vec<&str> = default_panes().map(|e| e.info.name).collect();
    v.push(Source::GroundTruth.name());
    v
}

#[test]
fn starts_on_the_builtin_map_with_four_panes() {
    let mut h = harness(small_settings());
    settle(&mut h);
    let app = h.state();
    let loaded = app.work.loaded.as_ref().expect("the builtin map is loaded");
    assert_eq!(loaded.spec.spec, "builtin:tiles@128x128");
    assert_eq!(app.settings.pane_sources().len(), 4);
    for name in pane_names() {
        h.get_by_label(&format!("pane: {name}"));
        // The label carries the name and, for a method, its live error.
        let text = label_text(&h, name);
        if name != Source::GroundTruth.name() {
            assert!(text.contains("rel. RMSE"), "{text}");
        }
    }
    // Every method pane has metrics against the ground truth.
    let r = h.state().work.rendered.as_ref().unwrap();
    for p in &r.panes {
        if let Source::Method(_) = p.source {
            let m = p.metrics.expect("metrics");
            assert!(m.rel_rmse.is_finite() && m.rel_rmse >= 0.0);
        }
    }
}

#[test]
fn a_click_on_a_pane_selects_a_texel_for_the_inspector() {
    let mut h = harness(small_settings());
    settle(&mut h);
    assert!(h.state().inspector.selection.is_none());
    h.get_by_label(&format!("pane: {}", Source::GroundTruth.name()))
        .click();
    settle(&mut h);
    let app = h.state();
    let sel = app.inspector.selection.expect("a texel is selected");
    assert_eq!(sel.level, 1);
    let texel = app.selected_texel(sel);
    let insp = match app.work.inspection.as_ref().expect("inspected") {
        Ok(i) => i,
        Err(e) => panic!("inspection failed: {e}"),
    };
    assert_eq!(insp.inspection.texel, texel);
    assert_eq!(insp.inspection.level, 1);
    // The pane centre is the map centre at start: texel (32, 32) of the 64x64 level 1.
    assert_eq!(texel, [32, 32]);
    assert_eq!(insp.inspection.footprint_count, 4);
    h.get_by_label(&format!("Texel ({}, {}) at level 1", texel[0], texel[1]));
    h.get_by_label("footprint: 4 texels");
}

#[derive(Debug)]
pub(super) struct Dropped(pub(super) std::path::PathBuf);

impl egui::DroppedFile for Dropped {
    fn path(&self) -> &std::path::Path {
        &self.0
    }
    fn bytes(&self) -> Result<Vec<u8>, String> {
        std::fs::read(&self.0).map_err(|e| e.to_string())
    }
}

#[test]
fn a_corrupt_file_is_refused_and_the_previous_map_stays() {
    let mut h = harness(small_settings());
    settle(&mut h);
    let dir = std::env::temp_dir().join(format!("ndfscope-app-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("corrupt.png");
    let mut rng = ndfscope_core::render::Rng::new(7);
    let bytes: Vec<u8> = (0..4096).map(|_| rng.next_u64() as u8).collect();
    std::fs::write(&path, bytes).unwrap();
    // Dropped on the window: the same path as the open dialog (`open_path`).
    h.input_mut()
        .dropped_files
        .push(std::sync::Arc::new(Dropped(path.clone())));
    settle(&mut h);
    let app = h.state();
    let status = app.status.status.clone().expect("a message");
    assert!(status.error);
    assert!(status.text.contains("corrupt.png"), "{}", status.text);
    assert!(
        status.text.contains("previous map stays"),
        "{}",
        status.text
    );
    assert!(app.status.modal.is_some());
    assert_eq!(app.settings.map.spec, "builtin:tiles@128x128");
    assert_eq!(
        app.work.loaded.as_ref().unwrap().spec.spec,
        "builtin:tiles@128x128"
    );
    assert!(h.query_all_by_label_contains("corrupt.png").count() >= 1);
    h.get_by_label("OK").click();
    h.step();
    h.step();
    assert!(h.state().status.modal.is_none());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn changing_the_level_changes_the_panes() {
    let mut h = harness(small_settings());
    settle(&mut h);
    let before = h.state().work.rendered.as_ref().unwrap();
    assert_eq!(before.view, ViewKey::TexelAligned { level: 1 });
    let size_before = before.panes[0].radiance.as_ref().unwrap().size;
    let rmse_before: Vec<f64> = before
        .panes
        .iter()
        .filter_map(|p| p.metrics.map(|m| m.rel_rmse))
        .collect();
    h.key_press(egui::Key::CloseBracket);
    settle(&mut h);
    let after = h.state().work.rendered.as_ref().unwrap();
    assert_eq!(h.state().settings.level, 2);
    assert_eq!(after.view, ViewKey::TexelAligned { level: 2 });
    let size_after = after.panes[0].radiance.as_ref().unwrap().size;
    assert_eq!(size_before, [64, 64]);
    assert_eq!(size_after, [32, 32]);
    let rmse_after: Vec<f64> = after
        .panes
        .iter()
        .filter_map(|p| p.metrics.map(|m| m.rel_rmse))
        .collect();
    assert_ne!(rmse_before, rmse_after);
}

#[test]
fn settings_survive_a_round_trip_and_are_sanitised() {
    let mut s = small_settings();
    s.spp = 5000;
    s.shown.push("no-such-method".into());
    s.map.options.directx = true;
    s.map.options.height_strength = Some(2.5);
    let json = serde_json::to_string(&s).unwrap();
    let mut back: Settings = serde_json::from_str(&json).unwrap();
    back.sanitize();
    assert_eq!(back.spp, 1024);
    assert!(!back.shown.iter().any(|m| m == "no-such-method"));
    assert_eq!(back.map, s.map);
}

/// A settings file of the earlier shape (the map's options as separate fields) still
/// loads: the fields it shares keep their values, the rest take their defaults.
#[test]
fn settings_of_the_earlier_shape_still_load() {
    let old = r#"{"map":{"spec":"maps/rock.png","directx":true,"height":true,
        "height_strength":8.0,"color":"maps/rock_albedo.png"},"spp":8,"level":3}"#;
    let s: Settings = serde_json::from_str(old).unwrap();
    assert_eq!(s.map.spec, "maps/rock.png");
    assert_eq!(
        s.map.color.as_deref(),
        Some(std::path::Path::new("maps/rock_albedo.png"))
    );
    assert_eq!(s.map.options, ndfscope_core::map::LoadOptions::default());
    assert_eq!((s.spp, s.level), (8, 3));
    // Fields added since take their defaults, the camera without its anisotropy too.
    assert_eq!(s.reference_cap, crate::app::settings::REFERENCE_CAP_MAX);
    assert_eq!(s.heat_kind, HeatKind::Total);
    let cam: ndfscope_core::render::Perspective = serde_json::from_str(
        r#"{"width":512,"height":512,"elevation_deg":20.0,"azimuth_deg":0.0,"distance":4.0,
        "fov_y_deg":50.0,"tile":1.0,"target":[0.0,0.0]}"#,
    )
    .unwrap();
    assert_eq!(cam.aniso, 1);
    // A strength outside the slider's range is brought back into it.
    let mut s = small_settings();
    s.map.options.height_strength = Some(f32::INFINITY);
    s.sanitize();
    assert_eq!(s.map.options.height_strength, Some(4.0));
    s.map.options.height_strength = Some(1000.0);
    s.sanitize();
    assert_eq!(s.map.options.height_strength, Some(64.0));
}

/// A harness on the GPU (`setup`, for snapshots) or without, timings hidden so that
/// pictures repeat.
pub(super) fn picture_harness(
    settings: Settings,
    size: egui::Vec2,
    setup: Option<egui_wgpu::WgpuSetup>,
) -> Harness<'static, TestApp> {
    let mut b = Harness::builder().with_size(size).with_max_steps(1000);
    if let Some(s) = setup {
        b = b.wgpu_setup(s);
    }
    build_app(b, move |ctx| {
        let mut app = NdfApp::new(ctx, settings);
        app.status.show_timings = false;
        app
    })
}

/// A Vulkan adapter (lavapipe here), or None: the snapshot is only taken on Vulkan, where
/// lavapipe's output is stable; GL on llvmpipe would differ.
pub(super) fn vulkan_setup() -> Option<egui_wgpu::WgpuSetup> {
    let mut setup = egui_wgpu::WgpuSetupCreateNew::without_display_handle();
    setup.instance_descriptor.backends = egui_wgpu::wgpu::Backends::VULKAN;
    let mut desc = egui_wgpu::wgpu::InstanceDescriptor::new_without_display_handle();
    desc.backends = egui_wgpu::wgpu::Backends::VULKAN;
    let instance = egui_wgpu::wgpu::Instance::new(desc);
    let adapter = pollster::block_on(instance.request_adapter(&Default::default())).ok()?;
    (adapter.get_info().device_type == egui_wgpu::wgpu::DeviceType::Cpu)
        .then_some(egui_wgpu::WgpuSetup::CreateNew(setup))
}

#[test]
fn snapshot_of_the_start_view_with_an_inspected_texel() {
    let Some(setup) = vulkan_setup() else {
        ndfscope_core::skip::skip("no software Vulkan adapter (lavapipe) for the snapshot");
        return;
    };
    let mut h = picture_harness(small_settings(), egui::vec2(1200.0, 760.0), Some(setup));
    settle(&mut h);
    h.get_by_label(&format!("pane: {}", Source::GroundTruth.name()))
        .click();
    settle(&mut h);
    h.remove_cursor();
    h.step();
    h.snapshot("app_start_inspector");
}

#[test]
fn saves_the_panes_and_never_overwrites_the_input_map() {
    let dir = std::env::temp_dir().join(format!("ndfscope-app-save-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // A small flat normal map as the input file.
    let input = dir.join("flat.png");
    let rgb: Vec<u8> = (0..16 * 16).flat_map(|_| [128u8, 128, 255]).collect();
    ndfscope_core::export::write_png_rgb8(&input, 16, 16, &rgb).unwrap();
    let before = std::fs::read(&input).unwrap();
    let mut h = harness(small_settings());
    settle(&mut h);
    h.state_mut().open_path(&input);
    settle(&mut h);
    assert_eq!(h.state().settings.map.spec, input.display().to_string());
    assert_eq!(h.state().settings.recent[0], input.display().to_string());

    let out = dir.join("panes.png");
    h.state_mut().save_png(Some(out.clone()));
    let status = h.state().status.status.clone().unwrap();
    assert!(!status.error, "{}", status.text);
    let img = image::open(&out).unwrap();
    let r = h.state().work.rendered.as_ref().unwrap();
    let n = r.panes.len();
    let w: usize = r
        .panes
        .iter()
        .map(|p| p.radiance.as_ref().unwrap().size[0])
        .sum();
    assert_eq!(img.width() as usize, w + 4 * (n - 1));
    // Each pane's picture where it belongs, the gaps dark grey as the command line's.
    let img = img.to_rgb8();
    let mut x0 = 0;
    for p in &r.panes {
        let rad = p.radiance.as_ref().unwrap();
        for (x, y) in [(0, 0), (rad.size[0] - 1, rad.size[1] - 1), (3, 5)] {
            let c = rad.pixels[y * rad.size[0] + x];
            let got = img.get_pixel((x0 + x) as u32, y as u32).0;
            assert_eq!(got, [c.r(), c.g(), c.b()], "pane pixel ({x}, {y})");
        }
        if x0 + rad.size[0] < img.width() as usize {
            let gap = img.get_pixel((x0 + rad.size[0] + 1) as u32, 0).0;
            assert_eq!(gap, [32, 32, 32]);
        }
        x0 += rad.size[0] + 4;
    }

    let exr = dir.join("panes.exr");
    h.state_mut().save_exr(Some(exr.clone()));
    assert!(!h.state().status.status.as_ref().unwrap().error);
    let layers = ndfscope_core::export::read_exr_layers(&exr).unwrap();
    assert_eq!(layers.len(), n);

    h.state_mut().save_png(Some(input.clone()));
    let status = h.state().status.status.clone().unwrap();
    assert!(
        status.error && status.text.contains("refusing"),
        "{}",
        status.text
    );
    assert_eq!(std::fs::read(&input).unwrap(), before);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Every setting the methods declare has its slider in the controls, the test method's
/// too (its declaration is the only place it is named).
#[test]
fn every_declared_setting_has_a_slider() {
    let mut h = harness(small_settings());
    settle(&mut h);
    let settings = ndfscope_core::methods::all_settings();
    assert!(settings.iter().any(|d| d.key == "probe_gain"));
    for d in settings {
        assert!(
            h.query_all_by_label_contains(d.label).next().is_some(),
            "no control labelled {}",
            d.label
        );
    }
}

/// The METHODS indices of the panes' methods, in pane order.
fn pane_methods(app: &NdfApp) -> Vec<usize> {
    app.settings
        .pane_sources()
        .iter()
        .filter_map(|s| s.method())
        .collect()
}

/// Pixels first: the panes' methods bake first, in pane order, and the others only when
/// something needs them (here the error-versus-level plot).
#[test]
fn the_panes_bake_first_and_other_methods_only_when_needed() {
    use ndfscope_core::methods::METHODS;
    let mut h = harness(small_settings());
    settle(&mut h);
    let app = h.state();
    let panes = pane_methods(app);
    assert_eq!(panes.len(), 3);
    assert_eq!(
        app.work.bake_order, panes,
        "only the panes' methods, in pane order"
    );
    let l = app.work.loaded.as_ref().unwrap();
    for (i, m) in METHODS.iter().enumerate() {
        assert_eq!(l.bakes[i].is_some(), panes.contains(&i), "{}", m.info.id);
    }
    assert!(app.panes.complete, "every pane has its picture");
    assert!(app.first_view.is_some());
    // A click opens the inspector on the panes' methods: nothing more to bake.
    assert!(
        !app.inspector.open,
        "the inspector takes no room until it is opened"
    );
    h.get_by_label(&format!("pane: {}", Source::GroundTruth.name()))
        .click();
    settle(&mut h);
    assert!(h.state().inspector.open);
    assert_eq!(h.state().work.bake_order, panes);
    let insp = inspection(&h);
    assert_eq!(insp.method_index, panes);
    // The plot has a curve for every method: the others bake for it, after the panes'.
    h.state_mut().plot.open = true;
    settle(&mut h);
    let app = h.state();
    assert_eq!(app.work.bake_order.len(), METHODS.len());
    assert_eq!(&app.work.bake_order[..panes.len()], &panes[..]);
    let curves = app.work.curves.as_ref().expect("the error curves");
    assert_eq!(curves.curves.len(), METHODS.len());
    // "every method" in the inspector shows them all.
    h.get_by_label("every method").click();
    settle(&mut h);
    let insp = inspection(&h);
    assert_eq!(insp.method_index.len(), METHODS.len());
}

/// The inspection the app holds (after a click, once settled).
fn inspection<'h>(h: &'h Harness<'_, TestApp>) -> &'h crate::app::jobs::compute::Inspected {
    h.state()
        .work
        .inspection
        .as_ref()
        .expect("an inspection")
        .as_ref()
        .expect("an inspection without error")
}

/// A change of a method setting makes only the bakes that read it again, when needed.
#[test]
fn a_setting_change_rebakes_only_what_reads_it() {
    let mut h = harness(small_settings());
    settle(&mut h);
    let before = h.state().work.loaded.as_ref().unwrap().bake_ids.clone();
    let panes = pane_methods(h.state());
    let sh = ndfscope_core::methods::METHODS
        .iter()
        .position(|m| m.info.id == "sh")
        .unwrap();
    assert!(panes.contains(&sh));
    let app = h.state_mut();
    let d = ndfscope_core::methods::all_settings()
        .into_iter()
        .find(|d| d.key == "sh_order")
        .expect("sh declares its order");
    let v = app.settings.methods.get(d);
    app.settings
        .methods
        .set(d, if v > d.min { v - 1 } else { v + 1 });
    let (m, b) = (
        app.settings.methods.clone(),
        ndfscope_core::methods::Base::of(&app.settings.shading),
    );
    app.work.rebake(&m, b);
    settle(&mut h);
    let after = h.state().work.loaded.as_ref().unwrap().bake_ids.clone();
    for &i in &panes {
        assert!(after[i].is_some());
        assert_eq!(after[i] != before[i], i == sh, "method {i}");
    }
}

/// The window sizes the inspector must fit whole.
const SIZES: [(f32, f32); 2] = [(1280.0, 800.0), (1024.0, 700.0)];

/// Click a pane and check that the inspector's lobe grid and slice plot lie inside the
/// window, at a usable width.
fn inspector_after_a_click(h: &mut Harness<'_, TestApp>, size: egui::Vec2) {
    settle(h);
    assert!(h.query_by_label("lobe grid").is_none());
    h.get_by_label(&format!("pane: {}", Source::GroundTruth.name()))
        .click();
    settle(h);
    let window = egui::Rect::from_min_size(egui::Pos2::ZERO, size);
    for what in ["lobe grid", "slice through the peak", "3D lobe view"] {
        let r = h.get_by_label(what).rect();
        assert!(
            window.contains_rect(r),
            "{what} at {r:?} is not inside the {size:?} window"
        );
        assert!(r.width() >= 150.0, "{what} is squeezed: {r:?}");
    }
    // Every pane keeps a picture of the render's shape.
    let aspect = h.state().settings.aspect.value();
    for name in pane_names() {
        let r = h.get_by_label(&format!("pane: {name}")).rect();
        assert!(window.contains_rect(r), "{name}: {r:?}");
        assert!(
            (r.width() / r.height() - aspect).abs() < 0.02,
            "{name}: {r:?}"
        );
    }
}

#[test]
fn the_inspector_is_whole_after_a_click_at_every_size() {
    for (w, hh) in SIZES {
        let size = egui::vec2(w, hh);
        let mut h = sized_harness(small_settings(), size);
        inspector_after_a_click(&mut h, size);
    }
}

#[test]
fn snapshots_of_the_inspector_at_1280x800_and_1024x700() {
    let Some(setup) = vulkan_setup() else {
        ndfscope_core::skip::skip("no software Vulkan adapter (lavapipe) for the snapshot");
        return;
    };
    let mut results = egui_kittest::SnapshotResults::new();
    for (w, hh) in SIZES {
        let size = egui::vec2(w, hh);
        let mut h = picture_harness(small_settings(), size, Some(setup.clone()));
        inspector_after_a_click(&mut h, size);
        h.remove_cursor();
        h.step();
        h.snapshot(&format!("app_inspector_{w}x{hh}"));
        results.extend(h.take_snapshot_results());
    }
}

/// The panes fill their cells: the grid's pictures have the render's shape and use the
/// space they have (in width or in height), at every aspect.
#[test]
fn the_grid_fills_the_space_at_the_render_shape() {
    use crate::app::panes::grid;
    use crate::app::settings::Aspect;
    for a in Aspect::ALL {
        for (w, hh) in [(900.0, 700.0), (600.0, 700.0), (1400.0, 500.0)] {
            let avail = egui::vec2(w, hh);
            for n in 1..=9 {
                let (cols, pic) = grid(n, avail, a.value());
                let rows = n.div_ceil(cols);
                assert!((pic.x / pic.y - a.value()).abs() < 1e-3);
                let used_w = cols as f32 * pic.x + 6.0 * (cols - 1) as f32;
                let used_h = rows as f32 * (pic.y + 36.0) + 6.0 * (rows - 1) as f32;
                assert!(
                    used_w <= w + 0.5 && used_h <= hh + 0.5,
                    "{n} panes, {a:?}, {avail:?}"
                );
                // No other column count gives larger pictures.
                for c in 1..=n {
                    let r = n.div_ceil(c);
                    let cw = (w - 6.0 * (c - 1) as f32) / c as f32;
                    let ch = (hh - 6.0 * (r - 1) as f32) / r as f32 - 36.0;
                    assert!(cw.min(ch * a.value()) <= pic.x + 1e-3);
                }
                // And it fills one of the two directions.
                assert!(
                    used_w >= w - 1.0 || used_h >= hh - 1.0,
                    "{n} panes, {a:?}, {avail:?}"
                );
            }
        }
    }
}

/// A double click shows one pane alone with a wipe against the reference; the divider
/// drags; a double click goes back to the grid.
#[test]
fn a_double_click_shows_a_pane_alone_with_a_wipe() {
    // Each input event is a step of its own: short steps, so that two clicks are a
    // double click (within egui's 0.3 s).
    let mut h = build_app(
        Harness::builder()
            .with_size(egui::vec2(1280.0, 800.0))
            .with_max_steps(1000)
            .with_step_dt(0.05),
        move |ctx| NdfApp::new(ctx, small_settings()),
    );
    settle(&mut h);
    let first = h.state().settings.pane_sources()[0];
    let label = format!("pane: {}", first.name());
    let node = h.get_by_label(&label);
    node.click();
    node.click();
    settle(&mut h);
    assert!(
        !h.state().inspector.open,
        "the first click of a double click selects nothing"
    );
    let solo = h.state().panes.solo;
    assert_eq!(solo.source, Some(first));
    assert_eq!(solo.against, Some(Source::GroundTruth));
    let wiped = h.get_by_label_contains("wiped against").rect();
    let window = egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(1280.0, 800.0));
    assert!(window.contains_rect(wiped));
    let grid_pane = crate::app::panes::grid(4, egui::vec2(900.0, 700.0), 4.0 / 3.0).1;
    assert!(
        wiped.width() > 1.5 * grid_pane.x,
        "the pane alone is large: {wiped:?}"
    );
    // Drag the divider to the left.
    let divider = h.get_by_label("wipe divider").rect().center();
    h.drag_at(divider);
    h.step();
    h.hover_at(divider - egui::vec2(100.0, 0.0));
    h.step();
    h.drop_at(divider - egui::vec2(100.0, 0.0));
    h.step();
    let at = h.state().panes.solo.at;
    assert!(at < 0.45, "the divider moved left: {at}");
    h.get_by_label("back to all panes").click();
    h.step();
    h.step();
    assert_eq!(h.state().panes.solo.source, None);
}

/// The first start as a user sees it (the shipped map, the perspective view, 1280x800):
/// four panes, each picture of the render's shape inside the window, every label's name
/// and figures whole (no line wider than its pane); a snapshot where lavapipe runs.
#[test]
fn the_first_view_fills_the_window_with_whole_labels() {
    let settings = Settings {
        // The reference stops early so that the view settles.
        reference_cap: 128,
        ..Default::default()
    };
    let size = egui::vec2(1280.0, 800.0);
    let setup = vulkan_setup();
    let gpu = setup.is_some();
    let mut h = picture_harness(settings, size, setup);
    settle(&mut h);
    let window = egui::Rect::from_min_size(egui::Pos2::ZERO, size);
    let app = h.state();
    assert_eq!(app.settings.view, ViewMode::Perspective);
    assert!(app.panes.complete);
    let aspect = app.settings.aspect.value();
    let font = egui::FontId::proportional(14.0);
    let mut areas = 0.0;
    for name in pane_names() {
        let r = h.get_by_label(&format!("pane: {name}")).rect();
        assert!(window.contains_rect(r), "{name}: {r:?}");
        assert!(
            (r.width() / r.height() - aspect).abs() < 0.02,
            "{name}: {r:?}"
        );
        areas += r.area();
        let text = label_text(&h, name);
        let (fig, _) = text
            .split_once(" — ")
            .unwrap_or_else(|| panic!("the label of {name} reads '{text}'"));
        for line in [fig, name] {
            let w = h
                .ctx
                .fonts_mut(|f| {
                    f.layout_no_wrap(line.to_string(), font.clone(), egui::Color32::WHITE)
                })
                .size()
                .x;
            assert!(
                w <= r.width(),
                "'{line}' ({w}) is wider than its pane {r:?}"
            );
        }
    }
    // The pictures take most of the space right of the controls.
    assert!(areas > 0.5 * (size.x - 300.0) * (size.y - 60.0), "{areas}");
    if gpu {
        h.remove_cursor();
        h.step();
        h.snapshot("app_first_view");
    } else {
        ndfscope_core::skip::skip("no software Vulkan adapter (lavapipe) for the snapshot");
    }
}
