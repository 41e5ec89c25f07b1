//! A glTF mesh as the shape, driven headless: a UV sphere written by the test (off
//! centre and twice the size: normalised, it is framed as the unit sphere is) opened as
//! the dialog opens it (`open_mesh_path`, the dialog's choice) renders its panes lit on
//! a black background, a scroll stops outside it, per-pane geometric AA applies, a click
//! inspects the texel under the centre hit; a broken file is refused with its name and
//! the shape stays; the mesh's own normal texture is the map when no map was chosen, and
//! at the side panel's button; a mesh in restored settings is read again, or the plane
//! shown with a message.

use crate::app::NdfApp;
use crate::app::jobs::compute::ViewKey;
use crate::app::jobs::data::Source;
use crate::app::settings::{Settings, default_map};
use crate::app::tests::shapes::{choose_shape, pane_images};
use crate::app::tests::{TestApp, harness, perspective_settings, settle, sized_harness};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use glam::{Vec2, Vec3};
use ndfscope_core::lobes::Lobe;
use ndfscope_core::methods::{METHODS, fit, gaussian, linear};
use ndfscope_core::planes::Planes;
use ndfscope_core::render::curved::ShapeView;
use ndfscope_core::rules::gsaa::tokuyoshi21;
use std::path::{Path, PathBuf};
use std::sync::Arc;

fn base64(b: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in b.chunks(3) {
        let n = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            s.push(if k <= c.len() {
                A[(n >> (18 - 6 * k) & 63) as usize] as char
            } else {
                '='
            });
        }
    }
    s
}

/// A UV sphere of radius 2 about (3, -1, 0.5) in glTF's axes, its poles on z (`nu` x
/// `nv` quads, the pole rows one triangle each): positions, outward normals, texcoords (s, 1 - t) and u32 indices in
/// one buffer, a base64 data URI; `texture`: the material's normalTexture image URI.
fn sphere_gltf(nu: usize, nv: usize, texture: Option<&str>) -> String {
    let (r, c) = (2.0f32, Vec3::new(3.0, -1.0, 0.5));
    let (mut pos, mut nrm, mut tc, mut ix) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for j in 0..=nv {
        for i in 0..=nu {
            let (s, t) = (i as f32 / nu as f32, j as f32 / nv as f32);
            let (ph, th) = (std::f32::consts::TAU * s, std::f32::consts::PI * (t - 0.5));
            let n = Vec3::new(th.cos() * ph.cos(), th.cos() * ph.sin(), th.sin());
            pos.push(c + r * n);
            nrm.push(n);
            tc.push(Vec2::new(s, 1.0 - t));
        }
    }
    let at = |i: usize, j: usize| (j * (nu + 1) + i) as u32;
    for j in 0..nv {
        for i in 0..nu {
            let (a, b, cc, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            if j > 0 {
                ix.extend([a, b, cc]);
            }
            if j + 1 < nv {
                ix.extend([a, cc, d]);
            }
        }
    }
    let mut bin: Vec<u8> = Vec::new();
    let mut views = Vec::new();
    let mut accessors = Vec::new();
    let mut add = |data: Vec<u8>, count: usize, ty: &str, comp: u32, extra: String| {
        views.push(format!(
            r#"{{"buffer":0,"byteOffset":{},"byteLength":{}}}"#,
            bin.len(),
            data.len()
        ));
        bin.extend(data);
        accessors.push(format!(
            r#"{{"bufferView":{},"componentType":{comp},"count":{count},"type":"{ty}"{extra}}}"#,
            views.len() - 1
        ));
    };
    let floats = |v: &[f32]| -> Vec<u8> { v.iter().flat_map(|f| f.to_le_bytes()).collect() };
    let (lo, hi) = (c - Vec3::splat(r), c + Vec3::splat(r));
    let bounds = format!(
        r#","min":[{},{},{}],"max":[{},{},{}]"#,
        lo.x, lo.y, lo.z, hi.x, hi.y, hi.z
    );
    let n = pos.len();
    add(
        floats(&pos.iter().flat_map(|p| p.to_array()).collect::<Vec<_>>()),
        n,
        "VEC3",
        5126,
        bounds,
    );
    add(
        floats(&nrm.iter().flat_map(|p| p.to_array()).collect::<Vec<_>>()),
        n,
        "VEC3",
        5126,
        String::new(),
    );
    add(
        floats(&tc.iter().flat_map(|p| p.to_array()).collect::<Vec<_>>()),
        n,
        "VEC2",
        5126,
        String::new(),
    );
    let count = ix.len();
    add(
        ix.iter().flat_map(|i| i.to_le_bytes()).collect(),
        count,
        "SCALAR",
        5125,
        String::new(),
    );
    let material = match texture {
        Some(u) => format!(
            r#""materials":[{{"normalTexture":{{"index":0}}}}],"textures":[{{"source":0}}],"images":[{{"uri":"{u}"}}]"#
        ),
        None => r#""materials":[{}]"#.to_string(),
    };
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0,"NORMAL":1,"TEXCOORD_0":2}},"indices":3,"mode":4,"material":0}}]}}],"accessors":[{}],"bufferViews":[{}],"buffers":[{{"byteLength":{},"uri":"data:application/octet-stream;base64,{}"}}],{material}}}"#,
        accessors.join(","),
        views.join(","),
        bin.len(),
        base64(&bin)
    )
}

/// A 24 x 12 normal map as a PNG data URI: normals tilted along x by the column.
fn texture_uri() -> String {
    let img = image::RgbImage::from_fn(24, 12, |x, _| {
        let t = (x as f32 / 23.0 - 0.5) * 0.8;
        let n = Vec3::new(t, 0.0, 1.0).normalize();
        image::Rgb([0, 1, 2].map(|k| ((n[k] * 0.5 + 0.5) * 255.0).round() as u8))
    });
    let mut png = std::io::Cursor::new(Vec::new());
    img.write_to(&mut png, image::ImageFormat::Png).unwrap();
    format!("data:image/png;base64,{}", base64(png.get_ref()))
}

/// A fresh folder for one test's files.
fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ndfscope-app-mesh-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `text` written to `dir/name`.
fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Open `path` as the mesh dialog does once a file is chosen, and wait for it.
fn open_mesh(h: &mut Harness<'_, TestApp>, path: &Path) {
    h.state_mut().open_mesh_path(path);
    settle(h);
}

/// The status line's text and whether it is an error.
fn status(app: &NdfApp) -> (String, bool) {
    let s = app.status.status.clone().expect("a status line");
    (s.text, s.error)
}

/// The pixels `img` lights (brighter than a thousandth of its peak), as a mask.
fn lit_mask(img: &Planes) -> Vec<bool> {
    let peak = img.data.iter().fold(0.0f32, |m, &v| m.max(v));
    img.data
        .chunks(img.channels)
        .map(|c| c.iter().any(|&v| v > 1e-6 * peak))
        .collect()
}

/// The pixels of `view`'s render whose centre ray meets its shape.
fn covered(view: &ShapeView) -> Vec<bool> {
    let f = view.frame();
    let (w, h) = (view.cam.width, view.cam.height);
    (0..w * h)
        .map(|i| {
            let (x, y) = ((i % w) as f32 + 0.5, (i / w) as f32 + 0.5);
            view.pixel(&f, (64, 64), x, y).is_some()
        })
        .collect()
}

#[test]
fn a_gltf_sphere_is_the_shape_its_panes_lit_on_black() {
    let dir = temp_dir("sphere");
    let path = write(&dir, "ball.gltf", &sphere_gltf(48, 24, None));
    let mut s = perspective_settings();
    s.shading.kd = 0.3;
    s.shading.lobe = Lobe::Ggx;
    s.shading.roughness = 0.2;
    s.shown = [linear::INFO.id, gaussian::INFO.id, fit::INFO.id]
        .map(String::from)
        .to_vec();
    // Tall enough for the whole side panel to show.
    let mut h = sized_harness(s, egui::vec2(1280.0, 1600.0));
    settle(&mut h);
    // The menu offers the dialog.
    h.query_all_by_label("View")
        .min_by(|a, b| a.rect().top().total_cmp(&b.rect().top()))
        .unwrap()
        .click();
    h.step();
    h.step();
    h.get_by_label("Shape").click();
    h.step();
    h.step();
    h.get_by_label(crate::app::panels::shape::OPEN_MESH);
    h.key_press(egui::Key::Escape);
    h.step();
    // The analytic sphere first, for its silhouette.
    choose_shape(&mut h, "Sphere");
    settle(&mut h);
    assert!(h.query_all_by_label("tiles round").count() > 0);
    let sphere = pane_images(h.state());
    let sphere_view = h.state().settings.shape_view().unwrap();
    open_mesh(&mut h, &path);
    let app = h.state();
    let shape = app.settings.shape().expect("a shape");
    assert!(shape.is_mesh(), "{shape:?}");
    assert_eq!(shape.mesh.as_ref().unwrap().path, path);
    assert_eq!(app.settings.shape.id, "mesh");
    assert_eq!(app.settings.shape.mesh.as_deref(), Some(path.as_path()));
    let (text, error) = status(app);
    assert!(!error && text.contains("ball.gltf"), "{text}");
    assert!(
        text.contains(&format!("{} triangles", 2 * 48 * 23)),
        "{text}"
    );
    // The loader's note: the file has no tangents.
    assert!(text.contains("MikkTSpace"), "{text}");
    let r = app.work.rendered.as_ref().unwrap();
    assert!(matches!(&r.view, ViewKey::Shape(v) if v.shape.is_mesh()));
    let sh = app.work.shown.as_ref().unwrap();
    assert!(sh.accum.key.shape.as_ref().is_some_and(|s| s.is_mesh()));
    assert_eq!(sh.accum.spp(), 256);
    let mesh = pane_images(app);
    assert_eq!(mesh.len(), 4, "the reference and three methods");
    // Normalised, the mesh is framed as the unit sphere: the same pixels meet it, but
    // for some at the silhouette (its facets inside the sphere).
    let on_mesh = covered(&app.settings.shape_view().unwrap());
    let on_sphere = covered(&sphere_view);
    let n = on_mesh.iter().filter(|c| **c).count();
    let differ = on_mesh
        .iter()
        .zip(&on_sphere)
        .filter(|(a, b)| a != b)
        .count();
    assert!(n > 300 && differ * 10 < n, "{differ} of {n} pixels");
    for (src, img) in &mesh {
        // Lit on the mesh (but where its side is away from the light), black around it:
        // the methods' centre rays that miss it are background, and the reference's
        // samples reach past them only in the pixels at its silhouette.
        let m = lit_mask(img);
        let on = m.iter().zip(&on_mesh).filter(|(l, c)| **l && **c).count();
        assert!(on * 3 > n, "{}: {on} of {n}", src.name());
        let w = img.width;
        let near = |i: usize| {
            let (x, y) = ((i % w) as isize, (i / w) as isize);
            (-1..=1).any(|dy| {
                (-1..=1).any(|dx| {
                    let (u, v) = (x + dx, y + dy);
                    u >= 0
                        && v >= 0
                        && (u as usize) < w
                        && (v as usize) < img.height
                        && on_mesh[v as usize * w + u as usize]
                })
            })
        };
        let off: Vec<usize> = (0..m.len()).filter(|&i| m[i] && !on_mesh[i]).collect();
        if *src == Source::GroundTruth {
            assert!(off.iter().all(|&i| near(i)), "{}: {off:?}", src.name());
        } else {
            assert_eq!(off, [0usize; 0], "{}: lit off the mesh", src.name());
        }
        let (w, hh, c) = (img.width, img.height, img.channels);
        for (x, y) in [(0, 0), (w - 1, 0), (0, hh - 1), (w - 1, hh - 1)] {
            let i = (y * w + x) * c;
            assert_eq!(img.data[i..i + 3], [0.0; 3], "{}: background", src.name());
        }
        let other = &sphere.iter().find(|p| p.0 == *src).unwrap().1;
        assert_ne!(img.data, other.data, "{} is the sphere's", src.name());
    }
    // The side panel: the file, its triangles, the map; no tiles for a mesh.
    h.get_by_label("ball.gltf");
    h.get_by_label_contains(" triangles, ");
    h.get_by_label("map: builtin:bumps@64x64");
    h.get_by_label("(the mesh's material has no normal texture)");
    h.get_by_label("the loader's notes (1)");
    let note = h.state().settings.loaded_mesh().unwrap().notes[0].clone();
    assert!(note.ends_with("no TANGENT: MikkTSpace tangents"), "{note}");
    h.get_by_label(&note);
    assert_eq!(h.query_all_by_label("tiles round").count(), 0);
    // A rule on every pane, and linear's own none: the fit's image changes (the
    // Gaussian's lobes are not GGX's).
    let before = pane_images(h.state());
    {
        let sh = &mut h.state_mut().settings.shape;
        sh.gsaa = Some(tokuyoshi21::RULE.id.to_string());
        sh.set_rule_of(linear::INFO.id, Some(None));
    }
    settle(&mut h);
    let after = pane_images(h.state());
    let changed: Vec<&str> = after
        .iter()
        .filter_map(|(src, img)| {
            let Source::Method(i) = *src else { return None };
            let old = &before.iter().find(|p| p.0 == *src).unwrap().1;
            (img.data != old.data).then_some(METHODS[i].info.id)
        })
        .collect();
    assert_eq!(changed, [fit::INFO.id]);
    // A scroll comes closer, to 1.2 times the mesh's farthest point (1, normalised).
    let ppp = h.ctx.pixels_per_point();
    for _ in 0..20 {
        h.state_mut().apply(crate::app::Action::Navigate {
            drag: egui::Vec2::ZERO,
            scroll: 2000.0,
            ppp,
        });
    }
    assert!((h.state().settings.shape.orbit.distance - 1.2).abs() < 1e-4);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_click_on_the_mesh_inspects_the_texel_under_the_centre_hit() {
    let dir = temp_dir("click");
    let path = write(&dir, "ball.gltf", &sphere_gltf(32, 16, None));
    let mut h = harness(perspective_settings());
    settle(&mut h);
    open_mesh(&mut h, &path);
    assert!(h.state().settings.shape().is_some_and(|s| s.is_mesh()));
    h.get_by_label(&format!("pane: {}", linear::INFO.name))
        .click();
    settle(&mut h);
    let app = h.state();
    let sel = app.inspector.selection.expect("a texel is selected");
    let view = app.settings.shape_view().unwrap();
    let p = &app.work.loaded.as_ref().unwrap().prepared;
    let (w, hh) = (view.cam.width as f32, view.cam.height as f32);
    let (pos, level) =
        crate::app::panes::shape::texel_at(&view, p, w / 2.0, hh / 2.0).expect("a hit");
    assert_eq!(sel.level, level);
    let d = (sel.pos[0] - pos[0]).abs().max((sel.pos[1] - pos[1]).abs());
    assert!(d < 2.0, "{sel:?} against {pos:?}");
    // The centre ray goes through the centre: it meets the sphere at q towards the
    // eye, the file's point (q.x, q.z, -q.y) (glTF's +Y up turned to +Z up), whose
    // texcoords are (s, 1 - t), texels (W s, H (1 - t)) (up to the facets).
    let e = view.cam.frame().0.normalize();
    let q = Vec3::new(e.x, e.z, -e.y);
    let s = q.y.atan2(q.x).rem_euclid(std::f32::consts::TAU) / std::f32::consts::TAU;
    let t = q.z.asin() / std::f32::consts::PI + 0.5;
    let (mw, mh) = (p.map.width as f32, p.map.height as f32);
    let want = [s * mw, (1.0 - t) * mh];
    let dx = (pos[0] - want[0] + mw / 2.0).rem_euclid(mw) - mw / 2.0;
    assert!(
        dx.abs() < 2.0 && (pos[1] - want[1]).abs() < 2.0,
        "{pos:?} against {want:?}"
    );
    let insp = match app.work.inspection.as_ref().expect("inspected") {
        Ok(i) => i,
        Err(e) => panic!("inspection failed: {e}"),
    };
    assert_eq!(insp.inspection.texel, app.selected_texel(sel));
    assert_eq!(insp.inspection.level, level);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_broken_gltf_is_refused_by_name_and_the_shape_stays() {
    let dir = temp_dir("broken");
    let good = write(&dir, "ball.gltf", &sphere_gltf(16, 8, None));
    let json = sphere_gltf(16, 8, None);
    let broken = write(&dir, "broken.gltf", &json[..json.len() / 2]);
    let mut h = harness(perspective_settings());
    settle(&mut h);
    choose_shape(&mut h, "Sphere");
    settle(&mut h);
    open_mesh(&mut h, &broken);
    let app = h.state();
    let (text, error) = status(app);
    assert!(error, "{text}");
    assert!(text.contains("broken.gltf"), "{text}");
    assert!(text.contains("the shape stays"), "{text}");
    assert!(app.status.modal.is_some());
    assert_eq!(app.settings.shape.id, "sphere");
    assert!(app.settings.loaded_mesh().is_none());
    assert!(matches!(
        &app.work.rendered.as_ref().unwrap().view,
        ViewKey::Shape(v) if v.shape.info.id == "sphere"
    ));
    h.get_by_label("OK").click();
    h.step();
    h.step();
    // Dropped on the window, a glTF file is a mesh too; a broken one after it leaves
    // the mesh that is shown.
    h.input_mut()
        .dropped_files
        .push(Arc::new(crate::app::tests::Dropped(good.clone())));
    settle(&mut h);
    let shown = h.state().settings.loaded_mesh().cloned().expect("a mesh");
    assert_eq!(shown.path, good);
    open_mesh(&mut h, &broken);
    let app = h.state();
    assert!(status(app).1);
    assert!(Arc::ptr_eq(app.settings.loaded_mesh().unwrap(), &shown));
    assert!(app.settings.shape().is_some_and(|s| s.is_mesh()));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_meshs_texture_is_the_map_unless_one_was_chosen() {
    let dir = temp_dir("texture");
    let path = write(&dir, "tex.gltf", &sphere_gltf(16, 8, Some(&texture_uri())));
    let label = format!("{}#normalTexture", path.display());
    // The map the app starts with: the mesh's texture takes its place.
    let s = Settings {
        map: default_map().0,
        ..perspective_settings()
    };
    let mut h = harness(s);
    settle(&mut h);
    open_mesh(&mut h, &path);
    let app = h.state();
    assert_eq!(app.settings.map.spec, label);
    let m = &app.work.loaded.as_ref().unwrap().prepared.map;
    assert_eq!((m.width, m.height), (24, 12));
    assert!(m.normals[0].x < -0.3 && m.normals[23].x > 0.3);
    assert!(app.settings.shape().is_some_and(|s| s.is_mesh()));
    h.get_by_label_contains("map: the mesh's own normal texture");
    // A map chosen: it stays, and the side panel's button brings the texture.
    let mut h = sized_harness(perspective_settings(), egui::vec2(1280.0, 1600.0));
    settle(&mut h);
    open_mesh(&mut h, &path);
    assert_eq!(h.state().settings.map.spec, "builtin:bumps@64x64");
    h.get_by_label("map: builtin:bumps@64x64");
    h.get_by_label("Use the mesh's normal texture").click();
    settle(&mut h);
    let app = h.state();
    assert_eq!(app.settings.map.spec, label);
    assert_eq!(app.work.loaded.as_ref().unwrap().spec.spec, label);
    assert!(app.settings.shape().is_some_and(|s| s.is_mesh()));
    h.get_by_label_contains("map: the mesh's own normal texture");
    assert!(h.query_by_label("Use the mesh's normal texture").is_none());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_mesh_in_restored_settings_is_read_again_or_the_plane_shown() {
    let dir = temp_dir("restore");
    let path = write(&dir, "ball.gltf", &sphere_gltf(16, 8, None));
    let mut s = perspective_settings();
    s.shape.id = "mesh".into();
    s.shape.mesh = Some(path.clone());
    // The file is kept, not the mesh; settings without it still read.
    let json = serde_json::to_string(&s).unwrap();
    assert!(json.contains("ball.gltf"), "{json}");
    let back: Settings = serde_json::from_str(&json).unwrap();
    assert_eq!(back.shape.mesh.as_deref(), Some(path.as_path()));
    assert!(back.shape.loaded.is_none());
    let old: Settings = serde_json::from_str(r#"{"shape":{"id":"sphere"}}"#).unwrap();
    assert_eq!((old.shape.id.as_str(), old.shape.mesh), ("sphere", None));
    let mut h = harness(back);
    settle(&mut h);
    let app = h.state();
    let m = app.settings.loaded_mesh().expect("read again");
    assert_eq!(m.path, path);
    assert!(matches!(
        &app.work.rendered.as_ref().unwrap().view,
        ViewKey::Shape(v) if v.shape.is_mesh()
    ));
    // A broken file opened while the restored one is read: whichever is read last, the
    // shape the settings name is the one shown, and the message names the broken file.
    let restoring = {
        let mut s = perspective_settings();
        s.shape.id = "mesh".into();
        s.shape.mesh = Some(path.clone());
        s
    };
    let broken = write(&dir, "broken.glb", "glTF");
    let mut h = harness(restoring);
    h.step();
    h.state_mut().open_mesh_path(&broken);
    settle(&mut h);
    let app = h.state();
    // The error's dialog (the status line below may already tell of the map read after
    // it: the two reads race).
    let text = app.status.modal.clone().unwrap_or_default();
    assert!(text.contains("broken.glb"), "{text}");
    assert_eq!(
        app.settings.shape.id == "mesh",
        app.settings.loaded_mesh().is_some(),
        "{text}"
    );
    // Its file gone: the plane, and a message naming it, in the error's dialog (the
    // status line may already tell of the map, read at the same time: a CI run saw it).
    let mut s = perspective_settings();
    s.shape.id = "mesh".into();
    s.shape.mesh = Some(dir.join("gone.glb"));
    let mut h = harness(s);
    settle(&mut h);
    let app = h.state();
    assert_eq!(app.settings.shape.id, "plane");
    assert!(!app.settings.on_shape());
    let text = app.status.modal.clone().unwrap_or_default();
    assert!(text.contains("gone.glb"), "{text}");
    assert!(text.contains("showing the plane"), "{text}");
    assert!(matches!(
        &app.work.rendered.as_ref().unwrap().view,
        ViewKey::Perspective(_)
    ));
    let _ = std::fs::remove_dir_all(&dir);
}
