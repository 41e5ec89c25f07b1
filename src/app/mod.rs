//! The desktop app: panes of every method next to the ground truth, the controls, the
//! lobe inspector and the error-versus-level plot.
//!
//! (Over 800 lines on purpose: this file is one idea, NdfApp's frame loop and the carrying
//! out of actions that need every part at once. Each part lives in its own folder; what
//! stays here borrows several of them together, and moving it to a part would make that
//! part import the app back, the circle tests/layout.rs forbids.)
//!
//! As in egui's demo app, each part is a struct that owns its state and draws itself
//! with a `ui` method: the shell (panels/shell.rs: the menu bar, the toolbar of window
//! toggles and the keyboard shortcuts both show), the control panel (controls.rs), the
//! panes (panes/), the inspector (inspector.rs), the plot (plots.rs), the status bar and
//! its error modal (status.rs), the perspective view's transport bar (panels/motion.rs:
//! play the camera path, every pane in step), and the windows (windows/: help and method
//! explanations, cost curve, shadows, colour, environment, engine export, shimmer), which
//! open in the dock beside the panes (panels/dock.rs). The background work and its results
//! live in `Work` (work.rs) and jobs/. `NdfApp` composes them: it holds the settings,
//! runs the frame loop, handles the shortcuts, and carries out the actions that a part
//! asks for but cannot do alone (open a map or a mesh, re-bake, save, select a texel).

mod action;
mod jobs;
mod lessons;
mod panels;
mod panes;
mod platform;
mod settings;
mod status;
mod widgets;
mod windows;
mod work;

#[cfg(test)]
mod tests;

pub use action::Action;
use jobs::compute::ViewKey;
use ndfscope_core::map::MapSpec;
use ndfscope_core::methods::{Base, METHODS};
use panels::dock::{Dock, Tool};
use panels::inspector::{Inspector, Selection};
use panels::shell::{self as sc, Shell, Toggles};
use settings::{Settings, ViewMode};
use status::StatusBar;
use std::path::{Path, PathBuf};
use web_time::Instant;
use work::{BakeOutcome, Wanted, Work};

pub struct NdfApp {
    pub settings: Settings,
    pub work: Work,
    pub controls: panels::controls::ControlPanel,
    pub panes: panes::PanesView,
    pub inspector: Inspector,
    pub plot: panels::plots::PlotPanel,
    pub cost: windows::cost_curve::CostCurveWindow,
    pub shadows: jobs::shadows::ShadowsState,
    /// The Parallax window (Windows > Parallax) and its job.
    pub parallax: jobs::parallax::ParallaxState,
    pub colour: windows::colour::ColourState,
    pub env: windows::environment::EnvState,
    pub help: windows::help::HelpWindow,
    pub method_info: windows::help::MethodInfoWindow,
    pub status: StatusBar,
    pub export_dialog: windows::engine_export::ExportDialog,
    pub shimmer: windows::shimmer::ShimmerWindow,
    /// The lesson step shown, if any (Lessons menu).
    pub lessons: lessons::Lessons,
    /// The frames shown while the camera path plays (for the rate the bar shows).
    pub playback: panels::motion::Playback,
    /// Which windows are open in the dock beside the panes, and in what order.
    pub dock: Dock,
    /// The glTF mesh being read for the shape (View > Shape > Mesh (glTF)…).
    pub mesh: jobs::mesh::MeshLoading,
    /// The wgpu renderer of the panes, when eframe's device can run it.
    pub gpu: Option<panes::gpu::GpuPanes>,
    /// The relief the texel-aligned panes are drawn under for the parallax choice, and
    /// how they are drawn under it this frame.
    pub pane_relief: jobs::parallax_panes::PanesRelief,
    pub parallax_panes: panes::gpu::ParallaxPanes,
    /// Said with the first map's summary (the shipped map is missing).
    start_note: Option<String>,
    /// The time a window's job may take (estimated before it starts) before the app asks
    /// in a dialog, seconds: `measure::budget::BUDGET_SECONDS`, the command line's.
    pub budget_seconds: f64,
    /// When the app started, and how long after it every pane of the first view was
    /// drawn (seconds).
    started: Instant,
    pub first_view: Option<f32>,
}

impl NdfApp {
    /// The app with these settings; starts loading their map at once.
    pub fn new(ctx: &egui::Context, mut settings: Settings) -> Self {
        settings.sanitize();
        let mut app = NdfApp {
            settings,
            work: Work::new(ctx),
            controls: Default::default(),
            panes: Default::default(),
            inspector: Default::default(),
            plot: Default::default(),
            cost: Default::default(),
            shadows: Default::default(),
            parallax: Default::default(),
            colour: Default::default(),
            env: Default::default(),
            help: Default::default(),
            method_info: Default::default(),
            status: Default::default(),
            export_dialog: Default::default(),
            shimmer: Default::default(),
            lessons: Default::default(),
            playback: Default::default(),
            dock: Default::default(),
            mesh: jobs::mesh::MeshLoading::new(ctx),
            gpu: None,
            pane_relief: Default::default(),
            parallax_panes: Default::default(),
            start_note: None,
            budget_seconds: ndfscope_core::measure::budget::BUDGET_SECONDS,
            started: Instant::now(),
            first_view: None,
        };
        let spec = app.settings.map.clone();
        if let (default, Some(note)) = settings::default_map()
            && spec == default
        {
            // The shipped map is missing: say that the builtin stands in for it.
            app.start_note = Some(note);
        }
        app.open_spec(spec);
        // The mesh shown when the app last closed: read again (the plane meanwhile).
        if let Some(p) = panels::shape::mesh_to_restore(&mut app.settings) {
            app.status.set(panels::shape::reading_mesh(&p), false);
            app.mesh.read(&p, true);
        }
        app
    }

    /// Restore from eframe's storage (settings and the last map).
    pub fn from_creation(cc: &eframe::CreationContext<'_>) -> Self {
        let settings = cc
            .storage
            .and_then(|s| eframe::get_value::<Settings>(s, eframe::APP_KEY))
            .unwrap_or_default();
        #[cfg(target_arch = "wasm32")]
        let (settings, note) = platform::web::restored(settings);
        let mut app = NdfApp::new(&cc.egui_ctx, settings);
        app.gpu = panes::gpu::GpuPanes::new(cc.wgpu_render_state.as_ref());
        // The web build says in the status line when the browser gives no GPU panes
        // (WebGL2 has no compute shaders), with the note on the restored map if any.
        #[cfg(target_arch = "wasm32")]
        {
            let no_gpu = app.gpu.is_none().then(|| {
                "no GPU panes in this browser (WebGL2 has no compute shaders): the panes are drawn \
                 from CPU renders"
                    .to_string()
            });
            let notes: Vec<String> = no_gpu.into_iter().chain(note).collect();
            if !notes.is_empty() {
                app.start_note = Some(notes.join("; "));
            }
        }
        app
    }

    /// Panes are drawn by the GPU renderer (else from the CPU renders).
    pub fn gpu_drawn(&self) -> bool {
        self.gpu.as_ref().is_some_and(|g| g.ready) && self.settings.gpu_panes
    }

    /// How the texel-aligned panes are drawn under the side panel's parallax choice this
    /// frame: the relief asked for (in the background) and uploaded with what the method
    /// reads, or why the panes are drawn as under `none` (shadows on, no GPU panes, the
    /// relief still being made, ...).
    fn sync_parallax_panes(&mut self, ctx: &egui::Context) -> panes::gpu::ParallaxPanes {
        use panes::gpu::ParallaxPanes;
        self.pane_relief.poll();
        let m = self.settings.parallax_method();
        if m.id == ndfscope_core::parallax::methods::NONE.id
            || self.settings.view != ViewMode::TexelAligned
        {
            return ParallaxPanes::Off;
        }
        let as_none = |why: &str| ParallaxPanes::AsNone(format!("{}: {why}", m.id));
        if self.shadows_on_panes() {
            return as_none(
                "not with shadows on (the GPU draws parallax under the light alone); the \
                 panes are none's",
            );
        }
        if self.gpu.is_none() || !self.settings.gpu_panes {
            return as_none("the GPU panes draw it; the CPU panes are none's");
        }
        if !self.gpu_drawn() {
            return as_none("waiting for the GPU renderer; the panes are none's meanwhile");
        }
        let Some(l) = self.work.loaded.as_ref() else {
            return ParallaxPanes::Off;
        };
        self.pane_relief.request(ctx, l, self.parallax.relief);
        let key = jobs::parallax_panes::ReliefKey {
            map: l.map_id,
            factor: self.parallax.relief,
        };
        let relief = match self.pane_relief.of(&key) {
            None => return as_none("reading the heights; the panes are none's meanwhile"),
            Some(Err(e)) => return as_none(&format!("no heights ({e}); the panes are none's")),
            Some(Ok(r)) => r.clone(),
        };
        let shading = self.settings.shading;
        let g = self.gpu.as_mut().expect("checked above");
        match g.sync_parallax(l, key, &relief, m, &shading) {
            Ok(()) => ParallaxPanes::Drawn(m),
            Err(e) => as_none(&format!("{e}; the panes are none's")),
        }
    }

    /// The panes show shadows.
    pub fn shadows_on_panes(&self) -> bool {
        self.shadows.on
    }

    /// What the shadows' figures are for now: the map, the shading and the level.
    fn shadow_figure_key(&self) -> Option<jobs::shadows::FigureKey> {
        let l = self.work.loaded.as_ref()?;
        Some(jobs::shadows::FigureKey {
            map: l.map_id,
            shading: self.settings.shading,
            level: self.settings.level.min(self.work.level_count() - 1),
        })
    }

    /// Start loading a map (file or builtin); the current map stays until it is ready,
    /// and stays for good if the new one is refused.
    pub fn open_spec(&mut self, spec: MapSpec) {
        self.work.open(
            spec,
            self.settings.loaded_mesh().cloned(),
            &self.settings.methods,
            Base::of(&self.settings.shading),
        );
    }

    /// A file chosen in the open dialog, dropped on the window or picked from the
    /// recent list: the same path for all three (a glTF file is the shape's mesh).
    pub fn open_path(&mut self, path: &Path) {
        if jobs::mesh::is_mesh_file(path) {
            return self.open_mesh_path(path);
        }
        let spec = self.spec_of_path(path);
        self.open_spec(spec);
    }

    /// The spec of a file opened with the current options.
    fn spec_of_path(&self, path: &Path) -> MapSpec {
        let mut spec = self.settings.map.clone();
        spec.spec = path.display().to_string();
        if self.settings.map.is_builtin() {
            // Options of a builtin do not carry over to a file.
            spec.options.height_strength = None;
        }
        spec.color = None;
        spec
    }

    /// Open a file of heights as a height map (at the current strength, else the
    /// default one).
    pub fn open_height_path(&mut self, path: &Path) {
        let mut spec = self.spec_of_path(path);
        spec.options.height_strength = Some(
            spec.options
                .height_strength
                .unwrap_or(settings::HEIGHT_STRENGTH_DEFAULT),
        );
        self.open_spec(spec);
    }

    /// The native dialog for an image that goes with the map (its colour, roughness or
    /// heights); None, with a status line saying so, when none was chosen.
    fn pick_image(&mut self, kind: platform::dialog::Pick) -> Option<PathBuf> {
        // The web build: the browser's picker; the file comes back in a later frame
        // (handle_drops).
        #[cfg(target_arch = "wasm32")]
        {
            platform::web::pick(kind);
            return None;
        }
        #[allow(unreachable_code)]
        let picked = platform::dialog::pick_for(kind);
        if picked.is_none() {
            self.status.set(
                format!(
                    "no {} chosen (the file dialog needs a desktop portal)",
                    kind.what()
                ),
                false,
            );
        }
        picked
    }

    /// Re-read the current map with changed options (convention, height strength...).
    pub fn reload(&mut self) {
        let spec = self.settings.map.clone();
        self.open_spec(spec);
    }

    pub fn set_level(&mut self, k: usize) {
        self.settings.level = k.min(self.work.level_count() - 1);
    }

    /// True while any background job runs.
    pub fn busy(&self) -> bool {
        self.work.busy()
            || self.cost.busy()
            || self.shadows.busy()
            || self.parallax.busy()
            || self.pane_relief.busy()
            || self.colour.busy()
            || self.env.busy()
            || self.shimmer.busy()
            || self.mesh.busy()
            || self.panes.pending.click.is_some()
    }

    /// The methods the inspector shows (METHODS indices): those with a pane, or every
    /// method when asked.
    pub fn inspected_methods(&self) -> Vec<usize> {
        ndfscope_core::methods::METHODS
            .iter()
            .enumerate()
            .filter(|(_, m)| self.inspector.every_method || self.settings.is_shown(m.info.id))
            .map(|(i, _)| i)
            .collect()
    }

    /// The texel of the selection at its level.
    pub fn selected_texel(&self, sel: Selection) -> [usize; 2] {
        sel.texel(self.work.loaded.as_ref().map(|l| &*l.prepared))
    }

    /// Select the texel at a level-0 position (a click on a pane).
    pub fn select(&mut self, pos: [f32; 2], level: usize) {
        self.inspector.selection = Some(Selection {
            pos,
            level: level.min(self.work.level_count() - 1),
        });
        self.inspector.open = true;
    }

    /// Save the shown pane images side by side as PNG (`None`: ask where).
    pub fn save_png(&mut self, path: Option<PathBuf>) {
        let inputs = self.settings.map.input_files();
        let shown = self.work.for_export(&self.settings, &self.view_key());
        let r = panes::saving::save_png(shown.as_ref(), self.settings.heatmap, &inputs, path);
        self.saved(r);
    }

    /// Save every shown pane's linear radiance as one EXR layer each.
    pub fn save_exr(&mut self, path: Option<PathBuf>) {
        let inputs = self.settings.map.input_files();
        let shown = self.work.for_export(&self.settings, &self.view_key());
        let r = panes::saving::save_exr(shown.as_ref(), &inputs, path);
        self.saved(r);
    }

    fn saved(&mut self, r: Result<PathBuf, String>) {
        match r {
            Ok(out) => self.status.set(format!("saved {}", out.display()), false),
            Err(e) => self.status.set(e, true),
        }
    }

    /// The native open dialog; without a desktop portal it returns None at once.
    pub fn open_dialog(&mut self) {
        // The web build: the browser's own picker; the file opens once it is read.
        #[cfg(target_arch = "wasm32")]
        return platform::web::pick(platform::web::Pick::Map);
        #[cfg(not(target_arch = "wasm32"))]
        match platform::dialog::pick_for(platform::dialog::Pick::Map) {
            Some(p) => self.open_path(&p),
            None => self.status.set(
                "no file chosen (without a desktop file dialog, drop a file on the window or \
                 use the recent list)",
                false,
            ),
        }
    }

    /// View > Shape > Mesh (glTF)…: the native dialog for a glTF file.
    pub fn open_mesh_dialog(&mut self) {
        #[cfg(target_arch = "wasm32")]
        return self.status.set(platform::web::NO_MESHES, false);
        #[allow(unreachable_code)]
        match panels::shape::pick_mesh() {
            Some(p) => self.open_mesh_path(&p),
            None => self.status.set(panels::shape::NO_MESH_CHOSEN, false),
        }
    }

    /// Start reading a glTF file (the dialog's choice, a dropped file) as the shape's
    /// mesh: what is shown stays until it is read, and for good if it cannot be.
    pub fn open_mesh_path(&mut self, path: &Path) {
        self.status.set(panels::shape::reading_mesh(path), false);
        self.mesh.read(path, false);
    }

    /// A mesh is read (it is the shape now, maybe with its own texture as the map), or
    /// could not be.
    fn on_mesh(&mut self, read: jobs::mesh::MeshRead) {
        let map = self.work.loading().unwrap_or(&self.settings.map).clone();
        let out = panels::shape::mesh_read(&mut self.settings, read, &map);
        if out.shown {
            self.inspector.selection = None;
        }
        self.status.set(out.text, out.error);
        if let Some(spec) = out.open {
            self.open_spec(spec);
        }
    }

    /// The shown mesh's own normal texture as the map (the side panel's button).
    pub fn use_mesh_texture(&mut self) {
        match panels::shape::mesh_texture(&self.settings) {
            Ok(spec) => self.open_spec(spec),
            Err(text) => self.status.set(text, false),
        }
    }

    pub fn apply(&mut self, action: Action) {
        match action {
            Action::Open(spec) => self.open_spec(spec),
            Action::OpenPath(p) => self.open_path(&p),
            Action::OpenDialog => self.open_dialog(),
            Action::OpenMeshDialog => self.open_mesh_dialog(),
            Action::UseMeshTexture => self.use_mesh_texture(),
            Action::PickColourMap => {
                if let Some(p) = self.pick_image(platform::dialog::Pick::Colour) {
                    self.settings.map.color = Some(p);
                    self.reload();
                }
            }
            Action::PickRoughnessMap => {
                if let Some(p) = self.pick_image(platform::dialog::Pick::Roughness) {
                    self.settings.map.roughness = Some(p);
                    self.reload();
                }
            }
            Action::PickHeightMap => {
                if let Some(p) = self.pick_image(platform::dialog::Pick::Height) {
                    self.open_height_path(&p);
                }
            }
            Action::StepLevel(d) => {
                self.set_level(self.settings.level.saturating_add_signed(d));
            }
            Action::Reload => self.reload(),
            Action::Rebake => self
                .work
                .rebake(&self.settings.methods, Base::of(&self.settings.shading)),
            Action::SavePng => self.save_png(None),
            Action::SaveExr => self.save_exr(None),
            Action::ExportEngine => self.export_dialog.open = true,
            Action::Status { text, error } => self.status.set(text, error),
            Action::Select { pos, level } => self.select(pos, level),
            Action::MethodInfo(i) => self.method_info.method = Some(i),
            Action::Lesson(i) => self.lesson(i),
            Action::Navigate { drag, scroll, ppp } => panes::navigate(
                &mut self.settings,
                self.work.loaded.as_ref(),
                drag,
                scroll,
                ppp,
            ),
        }
    }

    /// A load or a bake finished: show what it brought, or why it failed.
    fn on_bake(&mut self, outcome: BakeOutcome) {
        match outcome {
            BakeOutcome::Loaded { had_map } => {
                let Some(l) = &self.work.loaded else { return };
                self.settings.map = l.spec.clone();
                if !l.spec.is_builtin() {
                    self.settings.push_recent(&l.spec.spec);
                }
                if had_map {
                    // Another map: start at its centre.
                    self.settings.center = None;
                }
                self.inspector.selection = None;
                let mut summary = map_summary(l);
                if let Some(note) = self.start_note.take() {
                    summary = format!("{note}; {summary}");
                }
                self.status.set(summary, false);
                let max = self.work.level_count() - 1;
                self.settings.level = self.settings.level.min(max);
            }
            BakeOutcome::Baked(Ok(())) => {}
            BakeOutcome::Baked(Err(e)) => {
                self.status
                    .set(format!("a method is unavailable: {e}"), false);
            }
            BakeOutcome::Refused { spec, error } => {
                let which = spec.map(|s| s.spec).unwrap_or_default();
                let msg = if error.contains(&which) {
                    format!("cannot open the map: {error}")
                } else {
                    format!("cannot open {which}: {error}")
                };
                let shown = self.work.loaded.is_some();
                self.status.set(
                    if shown {
                        format!("{msg} (the previous map stays)")
                    } else {
                        msg
                    },
                    true,
                );
                if !shown {
                    // Nothing to show at all: fall back to the default builtin.
                    self.settings.map = MapSpec::default();
                    self.open_spec(MapSpec::default());
                }
            }
        }
    }

    /// The view the settings ask for.
    fn view_key(&self) -> ViewKey {
        let s = &self.settings;
        match s.view {
            ViewMode::TexelAligned => ViewKey::TexelAligned { level: s.level },
            ViewMode::Perspective => match s.shape_view() {
                Some(v) => ViewKey::Shape(v),
                None => ViewKey::Perspective(s.render_camera()),
            },
        }
    }

    /// Submit whatever the current settings need and is not computed yet.
    fn submit_jobs(&mut self, ctx: &egui::Context) {
        // Shadows that came this frame are on the panes this frame.
        self.shadows.poll();
        let view = self.view_key();
        let s = &self.settings;
        let want = Wanted {
            view,
            panes: s.pane_sources(),
            gpu_drawn: self.gpu_drawn(),
            plot: self.plot.open,
            inspect: self.inspector.selection.map(|sel| {
                (
                    sel.level,
                    self.selected_texel(sel),
                    self.inspected_methods(),
                )
            }),
            all: self.cost.open,
            pictures: self.panes.complete,
            shadows: self
                .shadow_figure_key()
                .filter(|_| self.shadows_on_panes())
                .and_then(|k| self.shadows.pane_shadows(&k)),
            play: panes::play_reference(s),
        };
        self.work.submit(&self.settings, want);
        let perspective =
            (self.shadows.on && self.settings.view == ViewMode::Perspective).then(|| {
                let panes = self.settings.pane_sources();
                self.shadows
                    .methods_of(panes.iter().filter_map(|p| p.method()))
            });
        let key = self
            .shadow_figure_key()
            .map(|figures| jobs::shadows::ShadowKey {
                perspective,
                texel: self
                    .inspector
                    .selection
                    .map(|sel| (sel.level, self.selected_texel(sel))),
                figures,
            });
        self.shadows.request(ctx, key, self.work.loaded.as_ref());
        self.colour.poll();
        if let Some(l) = self.work.loaded.as_ref() {
            let s = &self.settings;
            let key = self.colour.key(l, &s.shading, s.level, &s.methods);
            self.colour.request(ctx, key, l);
            self.env.poll();
            self.env
                .request(ctx, l, &s.shading, s.level, &s.methods, self.budget_seconds);
            self.parallax.poll();
            let panes: Vec<usize> = s.pane_sources().iter().filter_map(|p| p.method()).collect();
            self.parallax
                .request(ctx, l, &s.shading, s.level, &panes, self.budget_seconds);
        }
    }

    /// The keyboard shortcuts (the menus show the same constants).
    fn shortcuts(&mut self, ui: &mut egui::Ui) {
        if ui.ctx().text_edit_focused() {
            return;
        }
        // Ctrl+Shift+E before Ctrl+E: a shortcut matches with extra Shift.
        // Space is taken here, before any widget: a focused button would take it as a
        // click too.
        let (open, save, export, exr, quit, play) = ui.input_mut(|i| {
            (
                i.consume_shortcut(&sc::SC_OPEN),
                i.consume_shortcut(&sc::SC_SAVE),
                i.consume_shortcut(&sc::SC_EXPORT),
                i.consume_shortcut(&sc::SC_EXR),
                i.consume_shortcut(&sc::SC_QUIT),
                i.consume_key(egui::Modifiers::NONE, sc::SC_PLAY.logical_key),
            )
        });
        // The keys without modifiers.
        let pressed = |k: &egui::KeyboardShortcut| {
            ui.input(|i| i.key_pressed(k.logical_key) && i.modifiers.is_none())
        };
        if open {
            self.open_dialog();
        }
        if save {
            self.save_png(None);
        }
        if export {
            self.apply(Action::ExportEngine);
        }
        if exr {
            self.save_exr(None);
        }
        if quit {
            ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
        }
        if pressed(&sc::SC_NEXT) || pressed(&sc::SC_NEXT_ALT) {
            self.apply(Action::StepLevel(1));
        }
        if pressed(&sc::SC_PREV) || pressed(&sc::SC_PREV_ALT) {
            self.apply(Action::StepLevel(-1));
        }
        if pressed(&sc::SC_VIEW) {
            self.settings.view = match self.settings.view {
                ViewMode::TexelAligned => ViewMode::Perspective,
                ViewMode::Perspective => ViewMode::TexelAligned,
            };
        }
        if pressed(&sc::SC_HEAT) {
            self.settings.heatmap = !self.settings.heatmap;
        }
        if play {
            self.toggle_play();
        }
        for (k, d) in [(sc::SC_FRAME_PREV, -1), (sc::SC_FRAME_NEXT, 1)] {
            if pressed(&k) && self.settings.view == ViewMode::Perspective {
                self.settings.motion.playing = false;
                self.settings.motion.step(d);
            }
        }
        for (k, open) in [
            (sc::SC_INSPECTOR, &mut self.inspector.open),
            (sc::SC_PLOT, &mut self.plot.open),
            (sc::SC_COST, &mut self.cost.open),
            (sc::SC_SHADOWS, &mut self.shadows.open),
            (sc::SC_PARALLAX, &mut self.parallax.open),
            (sc::SC_COLOUR, &mut self.colour.open),
            (sc::SC_ENV, &mut self.env.open),
            (sc::SC_SHIMMER, &mut self.shimmer.open),
            (sc::SC_HELP, &mut self.help.open),
        ] {
            if pressed(&k) {
                *open = !*open;
            }
        }
    }

    /// The windows the shell toggles.
    fn toggles(&mut self) -> Toggles<'_> {
        Toggles {
            inspector: &mut self.inspector.open,
            plot: &mut self.plot.open,
            cost: &mut self.cost.open,
            shadows: &mut self.shadows.open,
            parallax: &mut self.parallax.open,
            colour: &mut self.colour.open,
            env: &mut self.env.open,
            shimmer: &mut self.shimmer.open,
            help: &mut self.help.open,
        }
    }

    /// Play or pause the perspective view's camera path (in the texel-aligned view the
    /// status line says why not).
    pub fn toggle_play(&mut self) {
        if self.settings.on_shape() {
            self.status.set(
                "camera paths are the plane's: a shape turns under its orbit camera (View > \
                 Shape > Plane for the paths)",
                false,
            );
        } else if self.settings.view == ViewMode::Perspective {
            let m = &mut self.settings.motion;
            m.playing = !m.playing;
        } else {
            self.status.set(
                "play moves the perspective view's camera along its path: switch to the \
                 perspective view first (V)",
                false,
            );
        }
    }

    /// While the camera path plays, on to the next frame once every pane shows this one:
    /// the GPU panes draw it in this frame (so they move at the display's rate where the
    /// GPU keeps up), the CPU's once their render of it has come (so every pane shows the
    /// same frame). Once per displayed frame: not in a pass that egui discards. A pause
    /// ends the run; its rate goes to stderr.
    fn advance_frame(&mut self, ctx: &egui::Context) {
        if self.settings.view != ViewMode::Perspective || self.settings.on_shape() {
            self.settings.motion.playing = false;
        }
        let playing = self.settings.motion.playing;
        let was = self.playback.last;
        self.playback.track(playing);
        if let Some((n, secs)) = self.playback.last
            && self.playback.last != was
            && n > 0
        {
            let panes = if self.gpu_drawn() {
                format!(
                    "GPU panes on {}",
                    self.gpu.as_ref().map_or("?", |g| g.adapter.as_str())
                )
            } else {
                "CPU panes".into()
            };
            eprintln!(
                "ndfscope: played {n} frames in {secs:.1} s: {:.1} frames a second ({panes}, \
                 {} panes, window {:.0}x{:.0})",
                n as f64 / secs.max(1e-9),
                self.settings.pane_sources().len(),
                ctx.content_rect().width(),
                ctx.content_rect().height(),
            );
        }
        if !playing {
            return;
        }
        let shown = self.gpu_drawn()
            || self
                .work
                .rendered
                .as_ref()
                .is_some_and(|r| r.view == self.view_key());
        // A pass egui discards (to lay out again) is not displayed: its frame stays.
        if shown && !ctx.will_discard() {
            self.playback.shown();
            self.settings.motion.step(1);
            ctx.request_repaint();
        }
    }

    /// Whether a window of the dock is open.
    fn tool_open(&self, t: Tool) -> bool {
        match t {
            Tool::Cost => self.cost.open,
            Tool::Shadows => self.shadows.open,
            Tool::Parallax => self.parallax.open,
            Tool::Colour => self.colour.open,
            Tool::Environment => self.env.open,
            Tool::Shortcuts => self.help.open,
            Tool::Method => self.method_info.method.is_some(),
            Tool::Export => self.export_dialog.open,
            Tool::Shimmer => self.shimmer.open,
        }
    }

    fn close_tool(&mut self, t: Tool) {
        match t {
            Tool::Cost => self.cost.open = false,
            Tool::Shadows => self.shadows.open = false,
            Tool::Parallax => self.parallax.open = false,
            Tool::Colour => self.colour.open = false,
            Tool::Environment => self.env.open = false,
            Tool::Shortcuts => self.help.open = false,
            Tool::Method => self.method_info.method = None,
            Tool::Export => self.export_dialog.open = false,
            Tool::Shimmer => self.shimmer.open = false,
        }
    }

    /// The title of a window of the dock.
    fn tool_title(&self, t: Tool) -> &'static str {
        match (t, self.method_info.method.and_then(|i| METHODS.get(i))) {
            (Tool::Method, Some(m)) => m.info.name,
            _ => t.title(),
        }
    }

    /// The dock beside the panes, with every open window (the one opened last on top).
    fn dock_ui(&mut self, ui: &mut egui::Ui, actions: &mut Vec<Action>) {
        let open: Vec<(Tool, bool)> = Tool::ALL.iter().map(|&t| (t, self.tool_open(t))).collect();
        let tools = self.dock.sync(&open);
        if tools.is_empty() {
            return;
        }
        let width = Dock::default_width(ui.ctx());
        egui::Panel::right("dock")
            .resizable(true)
            .default_size(width)
            .size_range(320.0..=820.0)
            .show(ui, |ui| {
                // The windows in the panel's width: a wider one is clipped rather than
                // growing the panel (which would take its width from the panes).
                let rect = ui.available_rect_before_wrap();
                let mut inner = ui.new_child(egui::UiBuilder::new().max_rect(rect));
                inner.shrink_clip_rect(rect);
                ui.advance_cursor_after_rect(rect);
                egui::ScrollArea::vertical()
                    .auto_shrink(false)
                    .show(&mut inner, |ui| {
                        for (n, &t) in tools.iter().enumerate() {
                            if n > 0 {
                                ui.separator();
                            }
                            ui.push_id(t, |ui| {
                                if panels::dock::header(ui, self.tool_title(t)) {
                                    self.close_tool(t);
                                } else {
                                    self.tool_ui(t, ui, actions);
                                }
                            });
                        }
                    });
            });
    }

    /// One window's contents in the dock.
    fn tool_ui(&mut self, t: Tool, ui: &mut egui::Ui, actions: &mut Vec<Action>) {
        let timings = self.status.show_timings;
        match t {
            Tool::Cost => {
                // (The plane's camera on a shape too: the cost curve is the plane's, and
                // the window says so.)
                self.cost.on_shape = self.settings.shape().map(|s| s.info.name);
                let s = &self.settings;
                let camera = s.sized(s.frame_camera(), s.perspective_resolution);
                let gpu = self
                    .gpu
                    .as_ref()
                    .filter(|_| self.gpu_drawn())
                    .map(|g| g.device());
                self.cost.ui(
                    ui,
                    self.work.loaded.as_ref(),
                    self.settings.shading,
                    camera,
                    gpu,
                    self.budget_seconds,
                );
            }
            Tool::Shadows => {
                self.shadows.on_shape = self.settings.shape().map(|s| s.info.name);
                let fk = self.shadow_figure_key();
                let shown: Vec<usize> = self
                    .settings
                    .pane_sources()
                    .iter()
                    .filter_map(|p| p.method())
                    .collect();
                self.shadows.ui(
                    ui,
                    &mut self.settings.shading,
                    fk.as_ref(),
                    &shown,
                    self.settings.view == ViewMode::TexelAligned,
                    timings,
                );
            }
            Tool::Parallax => {
                let s = &mut self.settings;
                let (level_view, on_shape) = (
                    s.view == ViewMode::TexelAligned,
                    s.shape().map(|s| s.info.name),
                );
                self.parallax.ui(
                    ui,
                    &mut s.shading,
                    level_view,
                    self.shadows.on,
                    on_shape,
                    timings,
                );
            }
            Tool::Colour => {
                let levels = self.work.level_count();
                if let Some(spec) = self
                    .colour
                    .ui(ui, self.work.loaded.as_ref(), levels, timings)
                {
                    actions.push(Action::Open(spec));
                }
            }
            Tool::Environment => self.env.ui(ui, timings),
            Tool::Shimmer => {
                let s = &self.settings;
                let inputs = windows::shimmer::ShimmerInputs {
                    loaded: self.work.loaded.as_ref(),
                    shading: s.shading,
                    camera: s.sized(s.camera, self.shimmer.width),
                    path: s.motion.path(),
                    methods: s.pane_sources().iter().filter_map(|p| p.method()).collect(),
                    timings,
                    budget: self.budget_seconds,
                };
                self.shimmer.ui(ui, inputs);
            }
            Tool::Shortcuts => self.help.ui(ui),
            Tool::Method => self.method_info.ui(ui),
            Tool::Export => {
                let map = self.work.loaded.as_ref().map(|l| l.prepared.map.clone());
                let (inputs, dx) = (
                    self.settings.map.input_files(),
                    self.settings.map.options.directx,
                );
                if let Some(a) = self.export_dialog.ui(ui, map, inputs, dx) {
                    actions.push(a);
                }
            }
        }
    }

    fn handle_drops(&mut self, ui: &egui::Ui) {
        // A browser hands the page a dropped file's bytes (read asynchronously), never its
        // path: the web build holds them in memory and opens them once read, as it does
        // the file its picker chose.
        #[cfg(target_arch = "wasm32")]
        {
            let files: Vec<_> = ui.input(|i| i.raw.dropped_files.clone());
            if let Some(f) = files.into_iter().next() {
                platform::web::receive(f);
            }
            use platform::web::{Pick, take_opened};
            if let Some(p) = take_opened(Pick::Map).last() {
                self.open_path(p);
            }
            if let Some(p) = take_opened(Pick::Colour).pop() {
                self.settings.map.color = Some(p);
                self.reload();
            }
            if let Some(p) = take_opened(Pick::Roughness).pop() {
                self.settings.map.roughness = Some(p);
                self.reload();
            }
            if let Some(p) = take_opened(Pick::Height).last() {
                self.open_height_path(p);
            }
        }
        #[cfg(not(target_arch = "wasm32"))]
        self.handle_native_drops(ui);
    }

    #[cfg(not(target_arch = "wasm32"))]
    fn handle_native_drops(&mut self, ui: &egui::Ui) {
        let dropped: Vec<PathBuf> = ui.input(|i| {
            i.raw
                .dropped_files
                .iter()
                .map(|f| f.path().to_path_buf())
                .filter(|p| !p.as_os_str().is_empty())
                .collect()
        });
        if let Some(f) = dropped.first() {
            self.open_path(f);
        }
    }

    /// One frame of the whole app.
    pub fn show(&mut self, ui: &mut egui::Ui) {
        let start = Instant::now();
        self.status.times.begin(start);
        let ctx = ui.ctx().clone();
        for outcome in self.work.poll() {
            self.on_bake(outcome);
        }
        if let Some(read) = self.mesh.poll() {
            self.on_mesh(read);
        }
        if let (Some(g), Some(l)) = (&mut self.gpu, &self.work.loaded) {
            g.sync(l);
        }
        if self.gpu.is_some() {
            // The GPU panes' shadows: those the CPU's panes are drawn with.
            let shadows = self
                .shadow_figure_key()
                .filter(|_| self.shadows_on_panes())
                .and_then(|k| self.shadows.pane_shadows(&k));
            let level =
                (self.settings.view == ViewMode::TexelAligned).then_some(self.settings.level);
            if let Some(g) = &mut self.gpu {
                g.sync_shadows(shadows.as_deref(), level);
            }
        }
        self.parallax_panes = self.sync_parallax_panes(&ctx);
        self.shortcuts(ui);
        self.handle_drops(ui);

        let mut actions = Vec::new();
        egui::Panel::top("menu").show(ui, |ui| {
            let gpu = self.gpu.as_ref().map(|g| g.adapter.clone());
            // (The toggles field by field: the settings are borrowed beside them.)
            Shell {
                settings: &mut self.settings,
                gpu: gpu.as_deref(),
                toggles: Toggles {
                    inspector: &mut self.inspector.open,
                    plot: &mut self.plot.open,
                    cost: &mut self.cost.open,
                    shadows: &mut self.shadows.open,
                    parallax: &mut self.parallax.open,
                    colour: &mut self.colour.open,
                    env: &mut self.env.open,
                    shimmer: &mut self.shimmer.open,
                    help: &mut self.help.open,
                },
                out: &mut actions,
            }
            .menu_bar(ui);
        });
        egui::Panel::top("toolbar").show(ui, |ui| {
            panels::shell::toolbar(ui, self.toggles());
        });
        lessons::strip(self, ui);
        egui::Panel::bottom("status").show(ui, |ui| self.status.ui(ui, &self.work));
        egui::Panel::left("controls")
            .resizable(true)
            .default_size(270.0)
            .size_range(220.0..=400.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    self.controls.ui(
                        ui,
                        &mut self.settings,
                        self.work.loaded.as_ref(),
                        self.gpu.as_ref().map(|g| g.adapter.as_str()),
                        &self.parallax_panes,
                        &mut actions,
                    )
                });
            });
        // Polled whether or not their windows are open.
        self.cost.poll();
        self.shimmer.poll();
        if let Some(a) = self.export_dialog.poll() {
            actions.push(a);
        }
        self.dock_ui(ui, &mut actions);
        if self.inspector.open {
            egui::Panel::right("inspector")
                .resizable(true)
                .default_size(440.0)
                .size_range(340.0..=560.0)
                .show(ui, |ui| {
                    egui::ScrollArea::vertical()
                        .auto_shrink(false)
                        .show(ui, |ui| {
                            self.inspector.ui(
                                ui,
                                self.work.loaded.as_ref(),
                                self.work.inspection.as_ref(),
                                self.work.inspection_generation,
                            )
                        });
                });
        }
        if self.plot.open {
            egui::Panel::bottom("plot")
                .resizable(true)
                .default_size(240.0)
                .min_size(200.0)
                .show(ui, |ui| {
                    self.plot.ui(
                        ui,
                        self.work.curves.as_ref(),
                        self.work.plot_pending(),
                        self.settings.level,
                    )
                });
        }
        let gpu_drawn = self.gpu_drawn();
        let bar = panels::motion::BarInfo {
            rate: self.playback.rate(),
            gpu: gpu_drawn,
            timings: self.status.show_timings,
        };
        egui::CentralPanel::default_margins().show(ui, |ui| {
            if let Some(shape) = self.settings.shape() {
                panes::shape::orbit_line(ui, shape.info.name);
                ui.add_space(2.0);
            } else if self.settings.view == ViewMode::Perspective {
                panels::motion::bar(ui, &mut self.settings.motion, &bar);
                ui.add_space(2.0);
            }
            self.panes.ui(
                ui,
                &self.settings,
                &self.work,
                self.inspector.selection,
                gpu_drawn,
                self.parallax_panes.drawn(),
                &mut actions,
            )
        });
        if self.first_view.is_none() && self.panes.complete {
            let t = self.started.elapsed().as_secs_f32();
            self.first_view = Some(t);
            eprintln!(
                "ndfscope: the first view's {} panes drawn {t:.1} s after the start",
                self.settings.pane_sources().len()
            );
        }
        // The GPU renderer's pipelines are built once the first pictures are there (or
        // after a few seconds, whatever the panes do).
        if let Some(g) = &mut self.gpu
            && (self.first_view.is_some() || self.started.elapsed().as_secs() >= 5)
        {
            let c = ctx.clone();
            g.start(move || c.request_repaint());
        }
        for a in actions {
            self.apply(a);
        }
        self.status.modal(&ctx);
        self.advance_frame(&ctx);
        self.submit_jobs(&ctx);
        if self.help.continuous {
            ctx.request_repaint();
        } else if self.busy() {
            ctx.request_repaint_after(std::time::Duration::from_millis(50));
        }
        self.status.times.end(start);
    }
}

/// The status line of a newly loaded map: its size, what was repaired, and a hint when
/// the data looks like the other green convention.
fn map_summary(l: &jobs::compute::Loaded) -> String {
    let m = &l.prepared.map;
    let rep = &m.report;
    let mut text = format!(
        "{}: {}x{} texels",
        settings::shown_path(&rep.source),
        m.width,
        m.height
    );
    let repaired = rep.repaired_invalid + rep.repaired_back_facing;
    if repaired > 0 {
        text += &format!(
            ", {} texels repaired ({} invalid, {} back-facing)",
            repaired, rep.repaired_invalid, rep.repaired_back_facing
        );
    }
    if let Some(g) = rep.convention_guess
        && Some(g) != rep.convention
    {
        text += &format!(", looks like {g:?} convention: check the toggle");
    }
    text
}

impl eframe::App for NdfApp {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        self.status.times.cpu_ms = frame.info().cpu_usage.map(|s| s * 1000.0);
        // The web build runs its jobs in the frame, within a time per frame.
        #[cfg(target_arch = "wasm32")]
        jobs::frame_begins();
        self.show(ui);
        // The web build writes the windows it opens and closes to the page's console
        // (docs/web.md; tests/web.rs reads it).
        #[cfg(target_arch = "wasm32")]
        {
            let t = self.toggles();
            platform::web::report_windows(&[
                ("inspector", *t.inspector),
                ("plot", *t.plot),
                ("cost curve", *t.cost),
                ("shadows", *t.shadows),
                ("parallax", *t.parallax),
                ("colour", *t.colour),
                ("environment", *t.env),
                ("shimmer", *t.shimmer),
                ("help", *t.help),
            ]);
            let titles: Vec<&str> = lessons::STEPS.iter().map(|s| s.title).collect();
            platform::web::report_lesson(self.lessons.step, &titles);
        }
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, eframe::APP_KEY, &self.settings);
    }
}

/// Launch the window. Err(one line) when there is no display or no window can be made.
/// Open the app's window; `map` (a file or `builtin:NAME[@WxH]`) is opened instead of
/// the last session's map, with the last session's load options.
/// The web build: the app in the page's canvas (src/app/platform/web.rs).
#[cfg(target_arch = "wasm32")]
pub fn run_web() {
    platform::web::start(
        |cc| Box::new(NdfApp::from_creation(cc)),
        &[
            (
                settings::DEFAULT_MAP_FILE,
                include_bytes!("../../assets/maps/adsk_bricks_10_normal_256.exr"),
            ),
            (
                windows::environment::PARK,
                include_bytes!("../../assets/env/rooitou_park.exr"),
            ),
        ],
    );
}

#[cfg(not(target_arch = "wasm32"))]
pub fn run(map: Option<String>) -> Result<(), String> {
    let has_display = ["DISPLAY", "WAYLAND_DISPLAY"]
        .iter()
        .any(|v| std::env::var_os(v).is_some_and(|s| !s.is_empty()));
    if !has_display {
        return Err(
            "no display (neither DISPLAY nor WAYLAND_DISPLAY is set): the app needs a window; \
             use the command line instead (ndfscope --help)"
                .into(),
        );
    }
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("ndfscope")
            .with_inner_size([1280.0, 800.0])
            .with_drag_and_drop(true),
        wgpu_options: panes::gpu::wgpu_options(),
        ..Default::default()
    };
    eframe::run_native(
        "ndfscope",
        options,
        Box::new(move |cc| {
            let mut app = NdfApp::from_creation(cc);
            if let Some(m) = &map {
                app.open_path(Path::new(m));
            }
            Ok(Box::new(app))
        }),
    )
    .map_err(|e| {
        format!("cannot open a window ({e}); use the command line instead (ndfscope --help)")
            .replace('\n', " ")
    })
}
