//! The shape the perspective view puts the map on (docs/curved.md): the View menu's
//! Shape choice, and the side panel's settings on a shape: its orbit camera, its tiles,
//! how the rules read dN/dx, and the geometric specular AA rule of every pane or of one
//! pane (GGX only: under Blinn-Phong the choice is disabled and says why); a glTF mesh
//! (Mesh (glTF)…: its file, triangles, the loader's notes, the map it shows and its own
//! normal texture).

use crate::app::action::Action;
use crate::app::jobs::mesh::{MESH_EXTENSIONS, MeshRead, texture_spec};
use crate::app::settings::{
    LoadedMesh, MESH_ID, ORBIT_MAX_DISTANCE, Settings, ViewMode, is_default_map, shown_path,
};
use egui::{Button, RichText, Slider};
use ndfscope_core::lobes::Lobe;
use ndfscope_core::map::MapSpec;
use ndfscope_core::methods::METHODS;
use ndfscope_core::render::curved::NormalDerivative;
use ndfscope_core::rules::gsaa::GSAA_RULES;
use ndfscope_core::shapes::mesh::{self, Mesh};
use ndfscope_core::shapes::{SHAPES, ShapeInfo, torus};
use std::path::{Path, PathBuf};

/// Why the rule choice is off under Blinn-Phong.
const GGX_ONLY: &str = "the geometric AA rules widen a GGX alpha: choose the GGX base lobe \
                        under Shading";

/// What stays on the plane, said where a shape is chosen.
pub const PLANE_ONLY: &str = "shadows, environment light and camera paths are the plane's";

/// Put the map on `info` (the plane: today's view): the perspective view, paused, its
/// orbit camera outside the shape.
pub fn choose(s: &mut Settings, info: &'static ShapeInfo) {
    s.shape.id = info.id.to_string();
    s.view = ViewMode::Perspective;
    s.motion.playing = false;
    let min = s.orbit_min_distance();
    s.shape.orbit.distance = s
        .shape
        .orbit
        .distance
        .clamp(min, ORBIT_MAX_DISTANCE.max(min));
}

/// The shape shown, as the menu marks it (the plane in the texel-aligned view too).
fn chosen(s: &Settings) -> &str {
    &s.shape.id
}

/// What the dialog's item says.
pub const OPEN_MESH: &str = "Mesh (glTF)…";

/// What the item of a glTF file says.
const OPEN_MESH_ABOUT: &str = "a glTF 2.0 mesh (.gltf or .glb; or drop one on the window), \
                               the map on its first texture coordinates";

/// A file's name (the whole path where it has none).
pub fn file_name(p: &Path) -> String {
    p.file_name().map_or_else(
        || p.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

/// The name of the mesh read, as the menu and the shape's choice list it.
fn mesh_item(m: &Mesh) -> String {
    format!("Mesh: {}", file_name(&m.path))
}

/// The View menu's Shape submenu: one item a shape, the mesh read (if any), and the
/// dialog for a glTF file.
pub fn menu(ui: &mut egui::Ui, s: &mut Settings, out: &mut Vec<Action>) {
    ui.menu_button("Shape", |ui| {
        for &info in SHAPES {
            let on = s.view == ViewMode::Perspective && chosen(s) == info.id;
            if ui
                .add(Button::selectable(on, info.name))
                .on_hover_text(info.about)
                .clicked()
            {
                choose(s, info);
                ui.close();
            }
        }
        if let Some(m) = s.loaded_mesh().cloned() {
            let on = s.view == ViewMode::Perspective && chosen(s) == MESH_ID;
            if ui
                .add(Button::selectable(on, mesh_item(&m)))
                .on_hover_text(m.path.display().to_string())
                .clicked()
            {
                choose(s, &mesh::info::INFO);
                ui.close();
            }
        }
        if ui
            .button(OPEN_MESH)
            .on_hover_text(OPEN_MESH_ABOUT)
            .clicked()
        {
            out.push(Action::OpenMeshDialog);
            ui.close();
        }
        ui.separator();
        ui.weak(PLANE_ONLY);
    })
    .response
    .on_hover_text(
        "the surface of the perspective view: the plane, a sphere, a cylinder, a torus or a \
         glTF mesh",
    );
}

/// The side panel's shape choice, and on a shape its settings (in place of the plane's
/// camera sliders).
pub fn controls(ui: &mut egui::Ui, s: &mut Settings, out: &mut Vec<Action>) {
    let loaded = s.loaded_mesh().cloned();
    let current = match (&loaded, chosen(s) == MESH_ID) {
        (Some(m), true) => mesh_item(m),
        _ => SHAPES
            .iter()
            .find(|i| i.id == chosen(s))
            .map_or("Plane", |i| i.name)
            .to_string(),
    };
    let mut pick = None;
    egui::ComboBox::new("shape", "shape")
        .selected_text(current)
        .show_ui(ui, |ui| {
            for &info in SHAPES {
                if ui
                    .selectable_label(info.id == chosen(s), info.name)
                    .on_hover_text(info.about)
                    .clicked()
                {
                    pick = Some(info);
                }
            }
            if let Some(m) = &loaded
                && ui
                    .selectable_label(chosen(s) == MESH_ID, mesh_item(m))
                    .on_hover_text(m.path.display().to_string())
                    .clicked()
            {
                pick = Some(&mesh::info::INFO);
            }
            if ui
                .selectable_label(false, OPEN_MESH)
                .on_hover_text(OPEN_MESH_ABOUT)
                .clicked()
            {
                out.push(Action::OpenMeshDialog);
            }
        })
        .response
        .on_hover_text("the surface the map is on (also View > Shape)");
    if let Some(info) = pick {
        choose(s, info);
    }
    if !s.on_shape() {
        return;
    }
    ui.weak(PLANE_ONLY);
    let min = s.orbit_min_distance();
    let o = &mut s.shape.orbit;
    ui.add(
        Slider::new(&mut o.distance, min..=ORBIT_MAX_DISTANCE.max(min))
            .logarithmic(true)
            .text("distance"),
    )
    .on_hover_text("from the eye to the shape's centre (scroll over a pane)");
    ui.add(Slider::new(&mut o.elevation_deg, 1.0..=89.0).text("elevation °"))
        .on_hover_text("above the shape's equator (drag a pane up or down)");
    ui.add(Slider::new(&mut o.azimuth_deg, -180.0..=180.0).text("azimuth °"))
        .on_hover_text("round the shape's axis (drag a pane sideways)");
    match s.shape().and_then(|sh| sh.mesh) {
        // A mesh's texcoords are the map's: no tiles, no radii.
        Some(m) => mesh_controls(ui, s, &m, out),
        None => {
            ui.add(Slider::new(&mut s.shape.tiles_u, 1..=16).text("tiles round"))
                .on_hover_text("the map's tiles per revolution (an integer: the seam matches)");
            if s.shape.id == torus::INFO.id {
                ui.add(Slider::new(&mut s.shape.tube, 0.05..=0.9).text("tube radius"))
                    .on_hover_text("the torus's tube radius r (its major radius is 1)");
            }
        }
    }
    rules(ui, s);
}

/// What the side panel says of the mesh shown: its file, its triangles, the loader's
/// notes, the map it shows, and its own normal texture to use as the map.
fn mesh_controls(ui: &mut egui::Ui, s: &Settings, m: &Mesh, out: &mut Vec<Action>) {
    ui.add(egui::Label::new(RichText::new(file_name(&m.path)).monospace()).truncate())
        .on_hover_text(m.path.display().to_string());
    ui.weak(format!(
        "{} triangles, {} vertices; scaled to fit the unit sphere",
        m.triangle_count(),
        m.vertex_count()
    ));
    if !m.notes.is_empty() {
        egui::CollapsingHeader::new(format!("the loader's notes ({})", m.notes.len()))
            .id_salt("mesh notes")
            .default_open(m.notes.len() <= 4)
            .show(ui, |ui| {
                for n in &m.notes {
                    ui.weak(n);
                }
            });
    }
    let own = texture_spec(m);
    let shown = shown_path(&s.map.spec);
    if own.as_deref() == Some(s.map.spec.as_str()) {
        ui.label(format!("map: the mesh's own normal texture ({shown})"));
        return;
    }
    ui.label(format!("map: {shown}"))
        .on_hover_text("the map the mesh shows, by its first texture coordinates");
    match own {
        Some(spec) => {
            if ui
                .button("Use the mesh's normal texture")
                .on_hover_text(format!(
                    "open the material's normal texture as the map: {}",
                    shown_path(&spec)
                ))
                .clicked()
            {
                out.push(Action::UseMeshTexture);
            }
        }
        None => {
            ui.weak("(the mesh's material has no normal texture)");
        }
    }
}

/// The notes the status line lists (the side panel lists them all).
const NOTES_IN_STATUS: usize = 2;

/// The native dialog for a glTF file; without a desktop portal it returns None at once.
pub fn pick_mesh() -> Option<PathBuf> {
    crate::app::platform::dialog::pick("glTF meshes", &MESH_EXTENSIONS)
}

/// The status line when no glTF file was chosen.
pub const NO_MESH_CHOSEN: &str =
    "no mesh chosen (without a desktop file dialog, drop a .gltf or .glb file on the window)";

/// The status line while a glTF file is read.
pub fn reading_mesh(path: &Path) -> String {
    format!(
        "reading the mesh {}…",
        shown_path(&path.display().to_string())
    )
}

/// What the app does once a mesh is read: the status line, whether the mesh is shown
/// now, and the map to open (its own normal texture).
pub struct MeshShown {
    pub text: String,
    pub error: bool,
    pub shown: bool,
    pub open: Option<MapSpec>,
}

/// The shape's mesh once it is read. Read: it is the shape, in the perspective view
/// (a restored one stays where the settings left it), and its own normal texture is the
/// map to open when `map` (the map shown or being loaded) is the one the app started
/// with. Not read: the shape stays; where it was a restored mesh still not read, the
/// plane.
pub fn mesh_read(s: &mut Settings, read: MeshRead, map: &MapSpec) -> MeshShown {
    let m = match read.result {
        Ok(m) => m,
        Err(e) => {
            let which = read.path.display().to_string();
            let msg = if e.contains(&which) {
                format!("cannot open the mesh: {e}")
            } else {
                format!("cannot open the mesh {which}: {e}")
            };
            let sh = &mut s.shape;
            // A restored mesh not read (this file, or one this file's read replaced).
            let text = if sh.id == MESH_ID && sh.loaded.is_none() {
                sh.id = ndfscope_core::shapes::plane::INFO.id.to_string();
                format!("{msg}; showing the plane")
            } else {
                format!("{msg} (the shape stays)")
            };
            return MeshShown {
                text,
                error: true,
                shown: false,
                open: None,
            };
        }
    };
    s.shape.mesh = Some(read.path.clone());
    s.shape.loaded = Some(LoadedMesh(m.clone()));
    if !read.restored {
        choose(s, &mesh::info::INFO);
    }
    let mut text = format!(
        "{}: {} triangles",
        shown_path(&read.path.display().to_string()),
        m.triangle_count()
    );
    for n in m.notes.iter().take(NOTES_IN_STATUS) {
        text += &format!("; {n}");
    }
    if m.notes.len() > NOTES_IN_STATUS {
        let more = m.notes.len() - NOTES_IN_STATUS;
        text += &format!("; {more} more notes in the side panel");
    }
    // The map not chosen (the one the app started with): the mesh's own texture.
    let open = texture_spec(&m)
        .filter(|_| is_default_map(map))
        .map(MapSpec::new);
    if open.is_some() {
        text += "; its own normal texture is the map";
    }
    MeshShown {
        text,
        error: false,
        shown: true,
        open,
    }
}

/// The map of the mesh's own normal texture (the side panel's button), or why there is
/// none.
pub fn mesh_texture(s: &Settings) -> Result<MapSpec, String> {
    let m = s.loaded_mesh().ok_or("no mesh is open (View > Shape)")?;
    texture_spec(m).map(MapSpec::new).ok_or_else(|| {
        format!(
            "{} has no normal texture of its own: the map stays",
            file_name(&m.path)
        )
    })
}

/// At start-up: the glTF file to read again when the restored settings' shape is a
/// mesh (without one, the plane).
pub fn mesh_to_restore(s: &mut Settings) -> Option<PathBuf> {
    let sh = &mut s.shape;
    if sh.id != MESH_ID || sh.loaded.is_some() {
        return None;
    }
    if sh.mesh.is_none() {
        sh.id = ndfscope_core::shapes::plane::INFO.id.to_string();
    }
    sh.mesh.clone()
}

/// A rule's choice: every pane's (`None`, where `inherit` is offered), no rule, or a rule.
type Choice = Option<Option<String>>;

/// The text of a choice.
fn choice_text(c: &Choice) -> &str {
    match c {
        None => "(every pane's)",
        Some(None) => "none",
        Some(Some(id)) => id,
    }
}

/// A combo of the rules (and none, and every pane's where `inherit`), labelled `label`;
/// true when `c` changed.
fn rule_combo(ui: &mut egui::Ui, salt: &str, label: &str, inherit: bool, c: &mut Choice) -> bool {
    let before = c.clone();
    egui::ComboBox::new(salt, label)
        .selected_text(choice_text(c).to_string())
        .show_ui(ui, |ui| {
            if inherit {
                ui.selectable_value(c, None, "(every pane's)");
            }
            ui.selectable_value(c, Some(None), "none");
            for r in GSAA_RULES {
                ui.selectable_value(c, Some(Some(r.id.to_string())), r.id)
                    .on_hover_text(format!("{}: {}", r.name, r.formula));
            }
        });
    *c != before
}

/// The geometric AA rule of every pane, and the panes with their own.
fn rules(ui: &mut egui::Ui, s: &mut Settings) {
    let ggx = s.shading.lobe == Lobe::Ggx;
    ui.add_enabled_ui(ggx, |ui| {
        let mut all = Some(s.shape.gsaa.clone());
        let r = ui.scope(|ui| rule_combo(ui, "gsaa all", "geometric AA", false, &mut all));
        if r.inner {
            s.shape.gsaa = all.flatten();
        }
        r.response
            .on_hover_text(
                "a geometric specular AA rule on every method pane: the GGX alpha widened \
                 from the screen derivatives of the surface normal, as its engine writes it \
                 (docs/curved.md); a method whose texels declare no GGX lobes is drawn as it \
                 is",
            )
            .on_disabled_hover_text(GGX_ONLY);
        ui.horizontal(|ui| {
            ui.label("dN/dx");
            for d in NormalDerivative::ALL {
                ui.selectable_value(&mut s.shape.dn, d, d.name())
                    .on_hover_text(match d {
                        NormalDerivative::Analytic => "the shape's own derivative (default)",
                        NormalDerivative::PixelDifference => {
                            "N's one-pixel difference at the neighbours' hits, as a GPU's ddx"
                        }
                    });
            }
        })
        .response
        .on_disabled_hover_text(GGX_ONLY);
        egui::CollapsingHeader::new("geometric AA per pane")
            .id_salt("gsaa per pane")
            .show(ui, |ui| {
                let shown: Vec<_> = METHODS.iter().filter(|e| s.is_shown(e.info.id)).collect();
                for e in shown {
                    let id = e.info.id;
                    let mut c: Choice = s
                        .shape
                        .gsaa_panes
                        .iter()
                        .find(|(m, _)| m == id)
                        .map(|(_, r)| r.clone());
                    if rule_combo(ui, &format!("gsaa {id}"), e.info.name, true, &mut c) {
                        s.shape.set_rule_of(id, c);
                    }
                }
            });
    });
    if !ggx {
        ui.weak("(geometric AA: GGX only)");
    }
}
