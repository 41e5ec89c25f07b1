//! The perspective view on a shape driven headless (docs/curved.md): View > Shape >
//! Sphere renders the four panes (the reference and three methods), each lit and unlike
//! the plane's; a drag over a pane turns the orbit camera (the plane's stays) and a
//! scroll brings it closer; a click inspects the texel under the pixel's centre hit; the
//! geometric AA rule of every pane or of one, GGX only; a snapshot of the sphere.

use crate::app::NdfApp;
use crate::app::jobs::compute::ViewKey;
use crate::app::jobs::data::Source;
use crate::app::settings::Settings;
use crate::app::tests::{
    TestApp, harness, perspective_settings, picture_harness, settle, sized_harness,
};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use ndfscope_core::lobes::Lobe;
use ndfscope_core::methods::{METHODS, fit, gaussian, linear};
use ndfscope_core::planes::Planes;
use ndfscope_core::rules::gsaa::tokuyoshi21;
use std::sync::Arc;

/// Every pane's float image: the methods' renders and the converging reference's mean.
pub(super) fn pane_images(app: &NdfApp) -> Vec<(Source, Arc<Planes>)> {
    let r = app.work.rendered.as_ref().expect("a render");
    let mut v: Vec<(Source, Arc<Planes>)> = r
        .panes
        .iter()
        .filter_map(|p| Some((p.source, p.planes.clone()?)))
        .collect();
    let sh = app.work.shown.as_ref().expect("a reference");
    v.push((Source::GroundTruth, Arc::new(sh.accum.image.mean.clone())));
    v
}

/// The fraction of pixels brighter than a thousandth of the image's peak.
pub(super) fn lit(p: &Planes) -> f64 {
    let peak = p.data.iter().fold(0.0f32, |m, &v| m.max(v));
    let n = p
        .data
        .chunks(p.channels)
        .filter(|c| c.iter().any(|&v| v > 1e-3 * peak))
        .count();
    if peak > 0.0 {
        n as f64 / (p.width * p.height) as f64
    } else {
        0.0
    }
}

/// Click the menu bar's View, then its Shape, then `shape`.
pub(super) fn choose_shape(h: &mut Harness<'_, TestApp>, shape: &str) {
    h.query_all_by_label("View")
        .min_by(|a, b| a.rect().top().total_cmp(&b.rect().top()))
        .expect("the View menu")
        .click();
    h.step();
    h.step();
    h.get_by_label("Shape").click();
    h.step();
    h.step();
    h.get_by_label(shape).click();
    h.step();
}

/// A flat map: its pixels all the sphere's own shading (no relief to hide it).
fn flat_settings() -> Settings {
    Settings {
        map: ndfscope_core::map::MapSpec::builtin("flat@64x64"),
        ..perspective_settings()
    }
}

#[test]
fn the_sphere_renders_four_panes_unlike_the_planes() {
    let mut s = perspective_settings();
    // A diffuse part, so that the whole sphere is lit (not only its highlight).
    s.shading.kd = 0.3;
    let mut h = harness(s);
    settle(&mut h);
    assert!(
        !h.state().settings.on_shape(),
        "the first view is the plane"
    );
    let plane = pane_images(h.state());
    let plane_cam = h.state().settings.camera;
    choose_shape(&mut h, "Sphere");
    settle(&mut h);
    let app = h.state();
    assert_eq!(app.settings.shape().map(|s| s.info.id), Some("sphere"));
    let r = app.work.rendered.as_ref().unwrap();
    assert!(matches!(&r.view, ViewKey::Shape(v) if v.shape.info.id == "sphere"));
    let sh = app.work.shown.as_ref().unwrap();
    assert_eq!(
        sh.accum.key.shape.as_ref().map(|s| s.info.id),
        Some("sphere")
    );
    assert_eq!(sh.accum.spp(), 256);
    let sphere = pane_images(app);
    assert_eq!(sphere.len(), 4, "the reference and three methods");
    for (src, img) in &sphere {
        let f = lit(img);
        // The sphere covers about a fifth of the 64x48 render; the background is black.
        assert!(
            f > 0.05 && f < 0.5,
            "{} lit on {f} of its pixels",
            src.name()
        );
        assert_eq!(
            img.data[..3],
            [0.0; 3],
            "{}: the corner is background",
            src.name()
        );
        let before = &plane.iter().find(|p| p.0 == *src).unwrap().1;
        assert_eq!((img.width, img.height), (before.width, before.height));
        assert_ne!(img.data, before.data, "{} is the plane's", src.name());
    }
    // The figures and the geometric part are measured on the shape.
    let fig = sh.figures.as_ref().expect("figures");
    assert_eq!(fig.methods.len(), 3);
    for m in &fig.methods {
        assert!(m.total.is_finite() && m.ndf.is_finite(), "{m:?}");
    }
    assert!(
        sh.accum
            .geometric
            .is_some_and(|g| g.is_finite() && g >= 0.0)
    );
    assert!(
        fig.horizon_pixels > sh.accum.horizon.len() / 3,
        "the background"
    );
    // The plane's camera is kept for the way back, and Plane brings today's view back.
    assert_eq!(app.settings.camera, plane_cam);
    choose_shape(&mut h, "Plane");
    settle(&mut h);
    let app = h.state();
    assert!(!app.settings.on_shape());
    let back = pane_images(app);
    for (src, img) in &back {
        let before = &plane.iter().find(|p| p.0 == *src).unwrap().1;
        assert_eq!(img.data, before.data, "{} is the plane's again", src.name());
    }
}

#[test]
fn a_drag_turns_the_orbit_and_a_scroll_brings_it_closer() {
    let mut h = harness(flat_settings());
    settle(&mut h);
    choose_shape(&mut h, "Sphere");
    settle(&mut h);
    let (orbit, plane_cam) = {
        let s = &h.state().settings;
        (s.shape.orbit, s.camera)
    };
    let pane = h
        .get_by_label(&format!("pane: {}", linear::INFO.name))
        .rect();
    let from = pane.center();
    h.drag_at(from);
    h.step();
    h.hover_at(from + egui::vec2(30.0, 10.0));
    h.step();
    h.hover_at(from + egui::vec2(60.0, 20.0));
    h.step();
    h.drop_at(from + egui::vec2(60.0, 20.0));
    h.step();
    let s = &h.state().settings;
    let turned = s.shape.orbit;
    assert!(
        turned.azimuth_deg > orbit.azimuth_deg + 5.0,
        "{orbit:?} -> {turned:?}"
    );
    assert!(turned.elevation_deg > orbit.elevation_deg + 1.0);
    assert_eq!(turned.distance, orbit.distance);
    assert_eq!(s.camera, plane_cam, "the plane's camera stays");
    assert_eq!(s.render_camera().azimuth_deg, turned.azimuth_deg);
    // A scroll comes closer, never inside the shape.
    let ppp = h.ctx.pixels_per_point();
    h.state_mut().apply(crate::app::Action::Navigate {
        drag: egui::Vec2::ZERO,
        scroll: 200.0,
        ppp,
    });
    let closer = h.state().settings.shape.orbit.distance;
    assert!(closer < turned.distance, "{closer}");
    for _ in 0..20 {
        h.state_mut().apply(crate::app::Action::Navigate {
            drag: egui::Vec2::ZERO,
            scroll: 2000.0,
            ppp,
        });
    }
    let s = &h.state().settings;
    assert_eq!(s.shape.orbit.distance, s.orbit_min_distance());
    assert!((s.orbit_min_distance() - 1.2).abs() < 1e-3, "1.2 R");
    // The new view renders.
    settle(&mut h);
    assert!(matches!(
        &h.state().work.rendered.as_ref().unwrap().view,
        ViewKey::Shape(v) if v.cam.distance == h.state().settings.shape.orbit.distance
    ));
}

#[test]
fn a_click_inspects_the_texel_under_the_centre_hit() {
    let mut h = harness(flat_settings());
    settle(&mut h);
    choose_shape(&mut h, "Sphere");
    settle(&mut h);
    h.get_by_label(&format!("pane: {}", linear::INFO.name))
        .click();
    settle(&mut h);
    let app = h.state();
    let sel = app.inspector.selection.expect("a texel is selected");
    // The pane's centre is the render's centre pixel: the sphere's point facing the eye.
    let view = app.settings.shape_view().unwrap();
    let p = &app.work.loaded.as_ref().unwrap().prepared;
    let (w, hh) = (view.cam.width as f32, view.cam.height as f32);
    let (pos, level) =
        crate::app::panes::shape::texel_at(&view, p, w / 2.0, hh / 2.0).expect("a hit");
    assert_eq!(sel.level, level);
    let d = (sel.pos[0] - pos[0]).abs().max((sel.pos[1] - pos[1]).abs());
    assert!(d < 2.0, "{sel:?} against {pos:?}");
    // At 4 tiles round a sphere 30 pixels across, a pixel spans a few texels of 64.
    assert!(level >= 1, "{level}");
    let insp = match app.work.inspection.as_ref().expect("inspected") {
        Ok(i) => i,
        Err(e) => panic!("inspection failed: {e}"),
    };
    assert_eq!(insp.inspection.texel, app.selected_texel(sel));
    assert_eq!(insp.inspection.level, level);
}

/// A rule for every pane and one pane's own (none): the pane's name says its rule, the
/// ruled image changes and the others do not (linear has none of its own, the Gaussian's
/// lobes are not GGX's); under Blinn-Phong no rule applies, and the choice says why.
#[test]
fn the_geometric_aa_rule_of_every_pane_or_of_one() {
    let mut s = flat_settings();
    s.shading.lobe = Lobe::Ggx;
    s.shading.roughness = 0.2;
    s.shown = [linear::INFO.id, gaussian::INFO.id, fit::INFO.id]
        .map(String::from)
        .to_vec();
    // Tall enough for the whole side panel to show.
    let mut h = sized_harness(s, egui::vec2(1280.0, 1600.0));
    settle(&mut h);
    choose_shape(&mut h, "Sphere");
    settle(&mut h);
    let before = pane_images(h.state());
    let rule = tokuyoshi21::RULE.id;
    {
        let sh = &mut h.state_mut().settings.shape;
        sh.gsaa = Some(rule.to_string());
        sh.set_rule_of(linear::INFO.id, Some(None));
    }
    settle(&mut h);
    let after = pane_images(h.state());
    let app = h.state();
    let changed: Vec<&str> = after
        .iter()
        .filter_map(|(src, img)| {
            let Source::Method(i) = *src else { return None };
            let old = &before.iter().find(|p| p.0 == *src).unwrap().1;
            (img.data != old.data).then_some(METHODS[i].info.id)
        })
        .collect();
    assert_eq!(changed, [fit::INFO.id]);
    let index = |id: &str| METHODS.iter().position(|m| m.info.id == id).unwrap();
    assert!(app.settings.gsaa_of(index(linear::INFO.id)).is_none());
    assert_eq!(
        app.settings.gsaa_of(index(gaussian::INFO.id)).map(|r| r.id),
        Some(rule),
        "asked for"
    );
    let r = app.work.rendered.as_ref().unwrap();
    let applied = |id: &str| {
        r.panes
            .iter()
            .find(|p| p.source == Source::Method(index(id)))
            .unwrap()
            .gsaa
    };
    assert_eq!(applied(fit::INFO.id), Some(rule));
    assert_eq!(applied(gaussian::INFO.id), None, "not GGX lobes");
    assert_eq!(applied(linear::INFO.id), None);
    h.get_by_label_contains(&format!(" — {} + tokuyoshi21", fit::INFO.name));
    // Under Blinn-Phong the rules do not apply, and the choice says why.
    h.state_mut().settings.shading.lobe = Lobe::BlinnPhong;
    h.state_mut().apply(crate::app::Action::Rebake);
    settle(&mut h);
    let app = h.state();
    assert!((0..METHODS.len()).all(|i| app.settings.gsaa_of(i).is_none()));
    h.get_by_label("(geometric AA: GGX only)");
}

/// The sphere with four panes as a person sees it (docs/curved-app.png is the same view
/// from a real run): the shipped bricks, the reference converged at its cap.
#[test]
fn snapshot_of_the_sphere_with_four_panes() {
    let Some(setup) = crate::app::tests::vulkan_setup() else {
        ndfscope_core::skip::skip("no software Vulkan adapter (lavapipe) for the snapshot");
        return;
    };
    let mut s = Settings {
        reference_cap: 128,
        perspective_resolution: 192,
        ..Default::default()
    };
    s.shading.kd = 0.2;
    let mut h = picture_harness(s, egui::vec2(1280.0, 800.0), Some(setup));
    settle(&mut h);
    choose_shape(&mut h, "Sphere");
    settle(&mut h);
    assert_eq!(h.state().settings.pane_sources().len(), 4);
    assert!(h.state().panes.complete);
    h.remove_cursor();
    h.step();
    h.snapshot("app_sphere_four_panes");
}

/// The shape's settings survive a round trip and are brought back into what the controls
/// allow; the default is the plane, on which nothing of the view changes.
#[test]
fn shape_settings_are_sanitised_and_the_default_is_the_plane() {
    let d = Settings::default();
    assert!(!d.on_shape() && d.shape_view().is_none());
    assert_eq!(
        d.render_camera(),
        d.sized(d.frame_camera(), d.perspective_resolution)
    );
    let mut s = d.clone();
    s.shape.id = "no-such-shape".into();
    s.shape.gsaa = Some("gsaa-none-such".into());
    s.shape.gsaa_panes = vec![
        ("no-such-method".into(), None),
        (fit::INFO.id.into(), Some(tokuyoshi21::RULE.id.into())),
    ];
    s.shape.orbit.elevation_deg = 120.0;
    s.shape.orbit.azimuth_deg = 540.0;
    s.shape.tiles_u = 0;
    let json = serde_json::to_string(&s).unwrap();
    let mut back: Settings = serde_json::from_str(&json).unwrap();
    back.sanitize();
    assert_eq!(back.shape.id, "plane");
    assert_eq!(back.shape.gsaa, None);
    assert_eq!(
        back.shape.gsaa_panes,
        [(
            fit::INFO.id.to_string(),
            Some(tokuyoshi21::RULE.id.to_string())
        )]
    );
    assert_eq!(back.shape.orbit.elevation_deg, 89.0);
    assert_eq!(back.shape.orbit.azimuth_deg, 180.0);
    assert_eq!(back.shape.tiles_u, 1);
    // On the torus the orbit stays outside its outer rim (R + r = 1.4).
    back.shape.id = "torus".into();
    back.shape.orbit.distance = 0.5;
    back.sanitize();
    assert!((back.shape.orbit.distance - 1.2 * 1.4).abs() < 1e-3);
    let cam = back.render_camera();
    assert_eq!(
        (cam.target, cam.distance),
        (glam::Vec2::ZERO, back.shape.orbit.distance)
    );
}
