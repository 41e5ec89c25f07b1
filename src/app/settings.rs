//! Everything the user sets, persisted between runs through eframe's storage.

use crate::app::jobs::data::Source;
use ndfscope_core::map::MapSpec;
use ndfscope_core::methods::{METHODS, MethodEntry, MethodSettings};
use ndfscope_core::parallax::methods::{NONE, ParallaxMethod, parallax_by_id};
use ndfscope_core::render::curved::{NormalDerivative, POLE_DEG, ShapeView};
use ndfscope_core::render::paths::{CameraPath, PathKind};
use ndfscope_core::rules::gsaa::{GsaaRule, gsaa_by_id};
use ndfscope_core::shapes::mesh::{self, Mesh};
use ndfscope_core::shapes::{Shape, shape_by_id};
use ndfscope_core::{lobes::Lobe, lobes::Shading, render::Perspective};
use std::path::PathBuf;
use std::sync::Arc;

/// The methods whose panes show when the app first starts (with the ground truth), as
/// each declares (`MethodInfo::default_pane`); every method can be switched on or off.
pub fn default_panes() -> impl Iterator<Item = &'static MethodEntry> {
    METHODS.iter().filter(|e| e.info.default_pane)
}

/// Height-map strength when the height map box is first ticked, and the slider's range.
pub const HEIGHT_STRENGTH_DEFAULT: f32 = 4.0;
pub const HEIGHT_STRENGTH_RANGE: (f32, f32) = (0.1, 64.0);

#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum ViewMode {
    TexelAligned,
    Perspective,
}

/// What the perspective view's heatmaps show: the total error (against the pixel
/// reference) or the NDF error (against the footprint-matched reference of the kernel).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum HeatKind {
    #[default]
    Total,
    Ndf,
}

/// The map the app opens on first start: a real brick normal map shipped in the
/// package's `assets/maps/` (256x256, so the first view stays responsive on a software
/// GPU), found relative to the package's directory.
#[cfg(not(target_arch = "wasm32"))]
pub const DEFAULT_MAP_FILE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/assets/maps/adsk_bricks_10_normal_256.exr"
);
/// The web build holds the same file in memory (src/app/platform/web.rs), under the
/// path a user sees on the desktop: a page has no file system.
#[cfg(target_arch = "wasm32")]
pub const DEFAULT_MAP_FILE: &str = "assets/maps/adsk_bricks_10_normal_256.exr";

/// The first map: [`DEFAULT_MAP_FILE`], or the default builtin when that file is missing
/// (then with a note saying so).
pub fn default_map() -> (MapSpec, Option<String>) {
    map_or_builtin(DEFAULT_MAP_FILE)
}

/// The file `path` if it is there, else the default builtin with a note saying so.
pub fn map_or_builtin(path: &str) -> (MapSpec, Option<String>) {
    let p = std::path::Path::new(path);
    if p.is_file() || ndfscope_core::map::memory::holds(p) {
        (MapSpec::new(path), None)
    } else {
        let spec = MapSpec::default();
        let note = format!("{path} is missing: showing {} instead", spec.spec);
        (spec, Some(note))
    }
}

/// `spec` is the map the app starts with ([`default_map`]: the shipped map, or the
/// builtin standing in for it) with nothing added, not a map the user chose.
pub fn is_default_map(spec: &MapSpec) -> bool {
    spec.spec == default_map().0.spec && spec.color.is_none() && spec.roughness.is_none()
}

/// A map's path as the app shows it: relative to the current directory when the file is
/// under it (the shipped map reads `assets/maps/…` wherever the project was checked
/// out), else whole. Anything that is not such a path (a builtin's name) is kept.
pub fn shown_path(spec: &str) -> String {
    let path = std::path::Path::new(spec);
    std::env::current_dir()
        .ok()
        .and_then(|d| path.strip_prefix(d).ok().map(|r| r.display().to_string()))
        .filter(|r| !r.is_empty())
        .unwrap_or_else(|| spec.to_string())
}

/// The shape of the panes and of the perspective view's render: width over height.
/// The render is made at this shape (its figures do not depend on the window), and each
/// pane's cell on screen has it too, so the picture fills its cell.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Aspect {
    #[default]
    FourThree,
    SixteenNine,
    Square,
}

impl Aspect {
    pub const ALL: [Aspect; 3] = [Aspect::FourThree, Aspect::SixteenNine, Aspect::Square];

    /// Width and height, as whole numbers.
    pub fn ratio(self) -> (usize, usize) {
        match self {
            Aspect::FourThree => (4, 3),
            Aspect::SixteenNine => (16, 9),
            Aspect::Square => (1, 1),
        }
    }

    /// Width over height.
    pub fn value(self) -> f32 {
        let (w, h) = self.ratio();
        w as f32 / h as f32
    }

    pub fn label(self) -> &'static str {
        match self {
            Aspect::FourThree => "4:3",
            Aspect::SixteenNine => "16:9",
            Aspect::Square => "1:1",
        }
    }
}
/// The most samples per pixel the perspective view's reference may take.
pub const REFERENCE_CAP_MAX: usize = 16384;

/// The reference pane's samples per pixel in each frame while playing (the choices).
pub const PLAY_SPP: [u32; 4] = [1, 4, 16, 64];

/// The perspective view's camera path (MATH.md, "Motion: shimmer, measured") and its
/// playback: frame t shows every pane at `path().camera(&camera, t)`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct Motion {
    pub path: PathKind,
    /// Frames of one loop (F).
    pub frames: usize,
    /// The path's speed S (1: the path's own step).
    pub speed: f32,
    /// Samples per pixel of the reference pane in each frame while playing (fresh
    /// samples every frame, so the pane is noisy); paused, it converges as ever.
    pub play_spp: u32,
    /// Playing (not kept between runs: the app starts paused).
    #[serde(skip)]
    pub playing: bool,
    /// The frame shown, 0..frames (not kept between runs: frame 0 is the camera itself).
    #[serde(skip)]
    pub frame: usize,
}

impl Default for Motion {
    fn default() -> Self {
        Motion {
            path: PathKind::Pan,
            frames: PathKind::Pan.default_frames(),
            speed: 1.0,
            play_spp: 16,
            playing: false,
            frame: 0,
        }
    }
}

impl Motion {
    /// The camera path; an invalid one (a restored setting) is the kind's default.
    pub fn path(&self) -> CameraPath {
        CameraPath::new(self.path, self.frames, self.speed).unwrap_or(CameraPath {
            kind: self.path,
            frames: self.path.default_frames(),
            speed: 1.0,
        })
    }

    /// Another kind of path, at its own frame count, from frame 0.
    pub fn set_kind(&mut self, kind: PathKind) {
        if kind != self.path {
            self.path = kind;
            self.frames = kind.default_frames();
            self.frame = 0;
        }
    }

    /// Frames and speed that make a valid path (else the defaults); the frame inside it.
    pub fn sanitize(&mut self) {
        let p = self.path();
        self.frames = p.frames;
        self.speed = p.speed;
        if !PLAY_SPP.contains(&self.play_spp) {
            self.play_spp = 16;
        }
        self.frame %= self.frames;
    }

    /// Step `d` frames (negative: back), around the loop.
    pub fn step(&mut self, d: isize) {
        let f = self.path().frames as isize;
        self.frame = (self.frame as isize + d).rem_euclid(f) as usize;
    }
}

/// The orbit camera of a shape: about the shape's centre (the origin), its own, so that
/// the plane's camera stays as it was.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct Orbit {
    /// Degrees above the shape's equator (1 to 89).
    pub elevation_deg: f32,
    /// Degrees round the shape's axis.
    pub azimuth_deg: f32,
    /// From the eye to the centre, world units (the shapes are about 1 across).
    pub distance: f32,
}

impl Default for Orbit {
    fn default() -> Self {
        // The command line's camera (docs/curved.md's picture).
        Orbit {
            elevation_deg: 20.0,
            azimuth_deg: 0.0,
            distance: 4.0,
        }
    }
}

/// The farthest an orbit camera may be from the shape.
pub const ORBIT_MAX_DISTANCE: f32 = 40.0;

/// A glTF mesh read and [normalised](Mesh::normalise) (its farthest vertex at distance
/// 1 from the origin): what the mesh shape shows. Not persisted (the settings keep its
/// file, [`ShapeSettings::mesh`]); two are equal when they are the same mesh read once.
#[derive(Clone)]
pub struct LoadedMesh(pub Arc<Mesh>);

impl PartialEq for LoadedMesh {
    fn eq(&self, o: &LoadedMesh) -> bool {
        Arc::ptr_eq(&self.0, &o.0)
    }
}

impl std::fmt::Debug for LoadedMesh {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "LoadedMesh({})", self.0.path.display())
    }
}

/// The id of the mesh shape (not one of `SHAPES`: it needs a file).
pub const MESH_ID: &str = mesh::info::INFO.id;

/// What the perspective view puts the map on (docs/curved.md): the plane (today's view,
/// the first one) or a shape, with its orbit camera and the geometric specular AA rules
/// of its method panes.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct ShapeSettings {
    /// The shape's id in `ndfscope_core::shapes::SHAPES` ("plane": today's view), or
    /// [`MESH_ID`] for the mesh of `mesh`.
    pub id: String,
    /// n_u: the map's tiles per revolution (1 to 16).
    pub tiles_u: u32,
    /// The torus's tube radius r (its major radius, and every other radius, is 1).
    pub tube: f32,
    pub orbit: Orbit,
    /// The geometric AA rule of every method pane (a gsaa id; None: no rule).
    pub gsaa: Option<String>,
    /// Panes with a rule of their own: (method id, gsaa id or None for no rule), over
    /// `gsaa`.
    pub gsaa_panes: Vec<(String, Option<String>)>,
    /// How the rules' dN/dx is taken.
    pub dn: NormalDerivative,
    /// The glTF file of the mesh last opened (View > Shape > Mesh (glTF)…), read again
    /// at start-up when the mesh is the shape.
    pub mesh: Option<PathBuf>,
    /// That mesh, once read (None while it is read, or when it could not be).
    #[serde(skip)]
    pub loaded: Option<LoadedMesh>,
}

impl Default for ShapeSettings {
    fn default() -> Self {
        ShapeSettings {
            id: ndfscope_core::shapes::plane::INFO.id.to_string(),
            tiles_u: 4,
            tube: 0.4,
            orbit: Orbit::default(),
            gsaa: None,
            gsaa_panes: Vec::new(),
            dn: NormalDerivative::Analytic,
            mesh: None,
            loaded: None,
        }
    }
}

impl ShapeSettings {
    /// Keep restored values inside what the controls allow.
    pub fn sanitize(&mut self) {
        let mesh = self.id == MESH_ID && (self.mesh.is_some() || self.loaded.is_some());
        if shape_by_id(&self.id).is_none() && !mesh {
            self.id = ShapeSettings::default().id;
        }
        self.tiles_u = self.tiles_u.clamp(1, 16);
        self.tube = if self.tube.is_finite() {
            self.tube.clamp(0.05, 0.9)
        } else {
            0.4
        };
        let known = |r: &Option<String>| r.as_deref().is_none_or(|id| gsaa_by_id(id).is_some());
        if !known(&self.gsaa) {
            self.gsaa = None;
        }
        self.gsaa_panes
            .retain(|(m, r)| METHODS.iter().any(|e| e.info.id == m) && known(r));
        let o = &mut self.orbit;
        if !(o.elevation_deg.is_finite() && o.azimuth_deg.is_finite() && o.distance.is_finite()) {
            *o = Orbit::default();
        }
        o.elevation_deg = o.elevation_deg.clamp(1.0, 89.0);
        o.azimuth_deg = wrap_degrees(o.azimuth_deg);
        o.distance = o.distance.clamp(0.1, ORBIT_MAX_DISTANCE);
    }

    /// The rule id of the pane of method `id`: its own, else every pane's.
    pub fn rule_id_of(&self, id: &str) -> Option<&str> {
        match self.gsaa_panes.iter().find(|(m, _)| m == id) {
            Some((_, r)) => r.as_deref(),
            None => self.gsaa.as_deref(),
        }
    }

    /// Give the pane of method `id` its own rule (`Some(None)`: no rule), or let it take
    /// every pane's (`None`).
    pub fn set_rule_of(&mut self, id: &str, rule: Option<Option<String>>) {
        self.gsaa_panes.retain(|(m, _)| m != id);
        if let Some(r) = rule {
            self.gsaa_panes.push((id.to_string(), r));
        }
    }
}

/// Degrees in (-180, 180].
pub fn wrap_degrees(d: f32) -> f32 {
    let w = (d + 180.0).rem_euclid(360.0) - 180.0;
    if w == -180.0 { 180.0 } else { w }
}

#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct Settings {
    /// The map and how to read it (the core's spec, as the command line takes it).
    pub map: MapSpec,
    pub recent: Vec<String>,
    pub shading: Shading,
    pub methods: MethodSettings,
    /// Ids of the methods shown, in any order (shown in METHODS order).
    pub shown: Vec<String>,
    pub show_ground_truth: bool,
    pub view: ViewMode,
    pub level: usize,
    /// Screen pixels per texel of the shown level (texel-aligned view).
    pub zoom: f32,
    /// Level-0 texel coordinates at the pane centre (texel-aligned view); None = the
    /// map's centre.
    pub center: Option<[f32; 2]>,
    pub camera: Perspective,
    /// Width of the perspective view's render (its height follows from the aspect;
    /// the panes are drawn scaled to fit). Every figure of the view is computed at this
    /// size.
    pub perspective_resolution: usize,
    /// The shape of the panes and of the perspective render.
    pub aspect: Aspect,
    /// Samples per pixel of the GPU's supersampled pane (texel-aligned view).
    pub spp: u32,
    /// The perspective view's reference stops refining at this relative standard error
    /// (0.002 to 0.1, the slider's range).
    pub reference_target: f64,
    /// ... or at this many samples per pixel (64 to [`REFERENCE_CAP_MAX`]).
    pub reference_cap: usize,
    /// What the perspective view's heatmaps show.
    pub heat_kind: HeatKind,
    pub exposure: f32,
    pub heatmap: bool,
    /// Heatmap full colour at this fraction of the ground truth's peak.
    pub heat_scale: f32,
    /// The texel-aligned view's labels give FLIP (NVIDIA's perceptual difference, on the
    /// tone-mapped panes) beside the relative RMSE (docs/flip.md).
    pub flip: bool,
    /// Draw the panes with the GPU renderer where there is one.
    pub gpu_panes: bool,
    /// The parallax method the texel-aligned view's method panes are read under, by id
    /// in `parallax::methods::PARALLAX_METHODS` (`none`: today's panes; settings files
    /// without it load as `none`).
    pub parallax: String,
    /// The perspective view's camera path and its playback.
    pub motion: Motion,
    /// The surface of the perspective view: the plane or a shape.
    pub shape: ShapeSettings,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            map: default_map().0,
            recent: Vec::new(),
            shading: Shading::default(),
            methods: MethodSettings::default(),
            shown: default_panes().map(|e| e.id().to_string()).collect(),
            show_ground_truth: true,
            view: ViewMode::Perspective,
            level: 2,
            zoom: 1.0,
            center: None,
            // A grazing view: where linear MIP goes visibly wrong.
            camera: Perspective {
                elevation_deg: 15.0,
                ..Perspective::default()
            },
            perspective_resolution: 256,
            aspect: Aspect::default(),
            spp: 16,
            reference_target: 0.01,
            reference_cap: REFERENCE_CAP_MAX,
            heat_kind: HeatKind::Total,
            exposure: -3.0,
            heatmap: false,
            heat_scale: 0.25,
            flip: false,
            gpu_panes: true,
            parallax: NONE.id.to_string(),
            motion: Motion::default(),
            shape: ShapeSettings::default(),
        }
    }
}

impl Settings {
    /// Keep restored values inside the ranges the controls allow.
    pub fn sanitize(&mut self) {
        if self.shading.validate().is_err() {
            self.shading = Shading::default();
        }
        if self.methods.validate().is_err() {
            self.methods = MethodSettings::default();
        }
        self.shown
            .retain(|id| METHODS.iter().any(|m| m.info.id == id));
        self.spp = self.spp.clamp(1, 1024);
        self.zoom = if self.zoom.is_finite() {
            self.zoom.clamp(0.05, 64.0)
        } else {
            1.0
        };
        if self.camera.validate().is_err() {
            self.camera = Perspective::default();
        }
        self.perspective_resolution = self.perspective_resolution.clamp(64, 1024);
        self.reference_target = if self.reference_target.is_finite() {
            self.reference_target.clamp(0.002, 0.1)
        } else {
            0.01
        };
        self.reference_cap = self.reference_cap.clamp(64, REFERENCE_CAP_MAX);
        if self
            .center
            .is_some_and(|c| !(c[0].is_finite() && c[1].is_finite()))
        {
            self.center = None;
        }
        if parallax_by_id(&self.parallax).is_none() {
            self.parallax = NONE.id.to_string();
        }
        self.motion.sanitize();
        self.shape.sanitize();
        let min = self.orbit_min_distance();
        self.shape.orbit.distance = self.shape.orbit.distance.max(min);
        if !self.exposure.is_finite() {
            self.exposure = 0.0;
        }
        if !(self.heat_scale.is_finite() && self.heat_scale > 0.0) {
            self.heat_scale = 0.25;
        }
        let h = &mut self.map.options.height_strength;
        if let Some(v) = *h {
            *h = Some(if v.is_finite() {
                v.clamp(HEIGHT_STRENGTH_RANGE.0, HEIGHT_STRENGTH_RANGE.1)
            } else {
                HEIGHT_STRENGTH_DEFAULT
            });
        }
    }

    /// The parallax method chosen for the panes (`none` for an unknown id).
    pub fn parallax_method(&self) -> &'static ParallaxMethod {
        parallax_by_id(&self.parallax).unwrap_or(&NONE)
    }

    /// The perspective camera the view is rendered and measured with: the camera of the
    /// path's current frame at the fixed render size (never the panes' size on screen).
    pub fn render_camera(&self) -> Perspective {
        match self.shape() {
            // On a shape: its orbit camera about the centre (no camera path: paths are the
            // plane's).
            Some(_) => {
                let o = self.shape.orbit;
                Perspective {
                    elevation_deg: o.elevation_deg,
                    azimuth_deg: o.azimuth_deg,
                    distance: o.distance,
                    target: glam::Vec2::ZERO,
                    ..self.sized(self.camera, self.perspective_resolution)
                }
            }
            None => self.sized(self.frame_camera(), self.perspective_resolution),
        }
    }

    /// The shape the perspective view shows, None on the plane (today's view) and in the
    /// texel-aligned view.
    pub fn shape(&self) -> Option<Shape> {
        if self.view != ViewMode::Perspective {
            return None;
        }
        if self.shape.id == MESH_ID {
            // The mesh once it is read (the plane meanwhile).
            return Some(Shape::mesh(self.shape.loaded.as_ref()?.0.clone()));
        }
        let info = shape_by_id(&self.shape.id)?;
        let shape = Shape {
            tile: self.camera.tile,
            tiles_u: self.shape.tiles_u,
            tube: self.shape.tube,
            ..Shape::new(info)
        };
        (!shape.is_plane()).then_some(shape)
    }

    /// The mesh read for the mesh shape, whatever shape is shown.
    pub fn loaded_mesh(&self) -> Option<&Arc<Mesh>> {
        self.shape.loaded.as_ref().map(|l| &l.0)
    }

    /// The perspective view is on a shape (not the plane).
    pub fn on_shape(&self) -> bool {
        self.shape().is_some()
    }

    /// The view of the shape through the render camera, None on the plane.
    pub fn shape_view(&self) -> Option<ShapeView> {
        Some(ShapeView {
            shape: self.shape()?,
            cam: self.render_camera(),
            pole_deg: POLE_DEG,
            dn: self.shape.dn,
        })
    }

    /// The closest the orbit camera comes: 1.2 times the farthest point of the chosen
    /// shape from its centre (the eye stays outside it; a mesh's is at 1, normalised).
    pub fn orbit_min_distance(&self) -> f32 {
        if self.shape.id == MESH_ID {
            return 1.2;
        }
        let Some(info) = shape_by_id(&self.shape.id) else {
            return 0.1;
        };
        let shape = Shape {
            tiles_u: self.shape.tiles_u,
            tube: self.shape.tube,
            ..Shape::new(info)
        };
        if shape.is_plane() {
            return 0.1;
        }
        let n = 32;
        let mut far = 0.0f32;
        for i in 0..=n {
            for j in 0..=n {
                let p = (info.position)(&shape, i as f32 / n as f32, j as f32 / n as f32);
                far = far.max(p.length());
            }
        }
        1.2 * far
    }

    /// The geometric AA rule of the pane of METHODS[i] on a shape: its own or every
    /// pane's; None on the plane and under Blinn-Phong (the rules widen GGX lobes).
    pub fn gsaa_of(&self, i: usize) -> Option<&'static GsaaRule> {
        if !self.on_shape() || self.shading.lobe != Lobe::Ggx {
            return None;
        }
        gsaa_by_id(self.shape.rule_id_of(METHODS.get(i)?.info.id)?)
    }

    /// The camera of the path's current frame (frame 0: the settings' camera itself),
    /// at the settings' camera's size: what every pane shows, CPU and GPU alike.
    pub fn frame_camera(&self) -> Perspective {
        self.motion.path().camera(&self.camera, self.motion.frame)
    }

    /// `cam` at `width` pixels across, its height from the panes' aspect.
    pub fn sized(&self, cam: Perspective, width: usize) -> Perspective {
        let (aw, ah) = self.aspect.ratio();
        let w = width.clamp(8, 8192);
        Perspective {
            width: w,
            height: (w * ah).div_ceil(aw).max(8),
            ..cam
        }
    }

    /// The panes shown, in METHODS order, the ground truth last.
    pub fn pane_sources(&self) -> Vec<Source> {
        let mut v: Vec<Source> = METHODS
            .iter()
            .enumerate()
            .filter(|(_, m)| self.is_shown(m.info.id))
            .map(|(i, _)| Source::Method(i))
            .collect();
        if self.show_ground_truth {
            v.push(Source::GroundTruth);
        }
        v
    }

    pub fn is_shown(&self, id: &str) -> bool {
        self.shown.iter().any(|s| s == id)
    }

    pub fn set_shown(&mut self, id: &str, on: bool) {
        self.shown.retain(|s| s != id);
        if on {
            self.shown.push(id.to_string());
        }
    }

    pub fn push_recent(&mut self, spec: &str) {
        self.recent.retain(|s| s != spec);
        self.recent.insert(0, spec.to_string());
        self.recent.truncate(8);
    }
}
