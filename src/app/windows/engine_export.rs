//! "Export for engine": the window that writes the loaded map's engine pair of mip chains
//! (normals and the rule's roughness, `ndfscope_core::export::engine_export`), with the choices
//! of `ndfscope export`. The export runs on its own background worker with a progress
//! bar; the app's map, bakes and settings are left as they are, and the outcome goes to
//! the status bar (an error opens its modal).

use crate::app::action::Action;
use crate::app::jobs::{Token, Worker, guarded};
use ndfscope_core::export::engine_chain::{ChainRule, RoughnessInput};
use ndfscope_core::export::engine_export::{
    Container, EngineExport, NormalChannels, write_engine_export,
};
use ndfscope_core::map::{NormalMap, RoughnessChannel, load_roughness_map};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicU32, Ordering};

/// One export to run.
struct Job {
    map: Arc<NormalMap>,
    roughness: Option<(PathBuf, Option<RoughnessChannel>, bool)>,
    constant: f32,
    export: EngineExport,
    base: PathBuf,
    inputs: Vec<PathBuf>,
}

type Outcome = Result<Vec<PathBuf>, String>;

pub struct ExportDialog {
    pub open: bool,
    pub rule: ChainRule,
    pub container: Container,
    pub bits16: bool,
    pub bc: bool,
    pub orm: bool,
    /// The channels of uncompressed normals (rgba, or rg: x and y only).
    pub normal_channels: NormalChannels,
    pub roughness: f32,
    pub roughness_map: Option<PathBuf>,
    /// None: the loader's default (G of RGB(A), grey of a grey image).
    pub channel: Option<RoughnessChannel>,
    pub gloss: bool,
    /// Base of the output names (`<base>_normal.<ext>`, ...).
    pub out: Option<PathBuf>,
    worker: Option<Worker<Job, Outcome>>,
    /// Fraction done of the running export, as f32 bits.
    progress: Arc<AtomicU32>,
}

impl Default for ExportDialog {
    fn default() -> Self {
        ExportDialog {
            open: false,
            rule: ChainRule::None,
            container: Container::Ktx2,
            bits16: false,
            bc: false,
            orm: false,
            normal_channels: NormalChannels::Rgba,
            roughness: 0.5,
            roughness_map: None,
            channel: None,
            gloss: false,
            out: None,
            worker: None,
            progress: Arc::new(AtomicU32::new(0)),
        }
    }
}

fn run(job: Job, progress: &AtomicU32, _token: &Token) -> Option<Outcome> {
    let set = |f: f32| progress.store(f.to_bits(), Ordering::Relaxed);
    let r = guarded("export", || -> Outcome {
        let texels;
        let roughness = match &job.roughness {
            None => RoughnessInput::Constant(job.constant),
            Some((path, channel, gloss)) => {
                texels = load_roughness_map(path, *channel, *gloss).map_err(|e| e.to_string())?;
                RoughnessInput::Map {
                    width: texels.width,
                    height: texels.height,
                    texels: &texels.texels,
                }
            }
        };
        write_engine_export(
            &job.map,
            roughness,
            &job.export,
            &job.base,
            &job.inputs,
            &set,
        )
        .map_err(|e| e.to_string())
    });
    Some(r.and_then(|r| r).map_err(|e| format!("export failed: {e}")))
}

impl ExportDialog {
    /// The choices as an export (flip_y from the map's convention).
    pub fn export(&self, flip_y: bool) -> EngineExport {
        EngineExport {
            rule: self.rule,
            container: self.container,
            bits: if self.bits16 { 16 } else { 8 },
            bc: self.bc,
            orm: self.orm,
            flip_y,
            normal_channels: self.normal_channels,
        }
    }

    pub fn busy(&self) -> bool {
        self.worker.as_ref().is_some_and(|w| w.busy())
    }

    /// Start the export of `map` to `self.out` on the background worker.
    pub fn start(
        &mut self,
        ctx: &egui::Context,
        map: Arc<NormalMap>,
        inputs: Vec<PathBuf>,
        flip_y: bool,
    ) -> Result<(), String> {
        let export = self.export(flip_y);
        export.check().map_err(|e| e.to_string())?;
        let base = self.out.clone().ok_or("choose where to write first")?;
        let mut inputs = inputs;
        inputs.extend(self.roughness_map.clone());
        let job = Job {
            map,
            roughness: self
                .roughness_map
                .clone()
                .map(|p| (p, self.channel, self.gloss)),
            constant: self.roughness,
            export,
            base,
            inputs,
        };
        self.progress.store(0f32.to_bits(), Ordering::Relaxed);
        let worker = self.worker.get_or_insert_with(|| {
            let progress = self.progress.clone();
            let c = ctx.clone();
            Worker::new(
                "export",
                move |job, token| run(job, &progress, token),
                move || c.request_repaint(),
            )
        });
        worker.submit(job);
        Ok(())
    }

    /// The outcome of the export, once it is there, as a status line.
    pub fn poll(&mut self) -> Option<Action> {
        let r = self.worker.as_mut()?.poll()?;
        Some(match r {
            Ok(files) => Action::Status {
                text: format!(
                    "exported {} file(s): {}",
                    files.len(),
                    files
                        .first()
                        .map(|f| f.display().to_string())
                        .unwrap_or_default()
                ),
                error: false,
            },
            Err(e) => Action::Status {
                text: e,
                error: true,
            },
        })
    }

    /// The window's contents (in the dock, while open; the app polls the outcome every
    /// frame); `map` is the loaded map (None while none is).
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        map: Option<Arc<NormalMap>>,
        inputs: Vec<PathBuf>,
        flip_y: bool,
    ) -> Option<Action> {
        let ctx = &ui.ctx().clone();
        let mut action = None;
        egui::Grid::new("export-grid")
            .num_columns(2)
            .show(ui, |ui| {
                ui.label("Rule");
                egui::ComboBox::from_id_salt("export-rule")
                    .selected_text(self.rule.id())
                    .show_ui(ui, |ui| {
                        for id in ChainRule::ids() {
                            let r = ChainRule::from_id(id).expect("listed");
                            ui.selectable_value(&mut self.rule, r, id);
                        }
                    });
                ui.end_row();
                ui.label("Format");
                ui.horizontal(|ui| {
                    for c in Container::ALL {
                        ui.radio_value(&mut self.container, c, c.id());
                    }
                });
                ui.end_row();
                ui.label("Normals");
                ui.horizontal(|ui| {
                    for c in NormalChannels::ALL {
                        ui.radio_value(&mut self.normal_channels, c, c.id())
                            .on_hover_text(match c {
                                NormalChannels::Rgba => "x, y, z and A = 1 (PNG: RGB)",
                                NormalChannels::Rg => {
                                    "x and y only, z rebuilt by the shader (DDS and KTX2)"
                                }
                            });
                    }
                });
                ui.end_row();
                ui.label("Channels");
                ui.horizontal(|ui| {
                    ui.checkbox(&mut self.bits16, "16-bit")
                        .on_hover_text("KTX2: half floats; DDS and PNG: 16-bit UNORM");
                    ui.checkbox(&mut self.bc, "BC4/BC5")
                        .on_hover_text("DDS and KTX2, 8-bit");
                    ui.checkbox(&mut self.orm, "ORM")
                        .on_hover_text("roughness in the green channel of glTF's ORM");
                });
                ui.end_row();
                ui.label("Roughness");
                ui.horizontal(|ui| {
                    if self.roughness_map.is_none() {
                        ui.add(egui::Slider::new(&mut self.roughness, 0.0..=1.0));
                    }
                    if ui.button("Map...").clicked()
                        && let Some(p) = crate::app::platform::dialog::pick(
                            "images",
                            crate::app::platform::dialog::IMAGES,
                        )
                    {
                        self.roughness_map = Some(p);
                    }
                    if self.roughness_map.is_some() && ui.button("Constant").clicked() {
                        self.roughness_map = None;
                    }
                });
                ui.end_row();
                if let Some(p) = &self.roughness_map {
                    ui.label("");
                    ui.vertical(|ui| {
                        ui.label(p.display().to_string());
                        ui.horizontal(|ui| {
                            egui::ComboBox::from_id_salt("export-channel")
                                .selected_text(self.channel.map_or("default", |c| c.name()))
                                .show_ui(ui, |ui| {
                                    ui.selectable_value(&mut self.channel, None, "default")
                                        .on_hover_text("G of RGB(A), grey of a grey image");
                                    for c in RoughnessChannel::ALL {
                                        ui.selectable_value(&mut self.channel, Some(c), c.name());
                                    }
                                });
                            ui.checkbox(&mut self.gloss, "gloss (1 - r)");
                        });
                    });
                    ui.end_row();
                }
                ui.label("Output");
                ui.horizontal(|ui| {
                    let shown = self
                        .out
                        .as_ref()
                        .map(|p| p.display().to_string())
                        .unwrap_or_else(|| "(not chosen)".into());
                    ui.label(shown);
                    if ui.button("Choose...").clicked()
                        && let Some(p) = crate::app::platform::dialog::save(&format!(
                            "export.{}",
                            self.container.id()
                        ))
                    {
                        self.out = Some(p);
                    }
                });
                ui.end_row();
            });
        if let Some(base) = &self.out {
            let n = map
                .as_ref()
                .map(|m| ndfscope_core::pyramid::level_count(m.width, m.height))
                .unwrap_or(1);
            let files = self.export(flip_y).outputs(base, n);
            ui.weak(format!(
                "writes {}{}",
                files[0].display(),
                if files.len() > 1 {
                    format!(" and {} more", files.len() - 1)
                } else {
                    String::new()
                }
            ));
        }
        if let Err(e) = self.export(flip_y).check() {
            ui.colored_label(ui.visuals().warn_fg_color, e.to_string());
        }
        ui.horizontal(|ui| {
            let busy = self.busy();
            let can = map.is_some() && !busy;
            if ui.add_enabled(can, egui::Button::new("Export")).clicked()
                && let Some(m) = map.clone()
                && let Err(e) = self.start(ctx, m, inputs.clone(), flip_y)
            {
                action = Some(Action::Status {
                    text: e,
                    error: true,
                });
            }
            if busy {
                let f = f32::from_bits(self.progress.load(Ordering::Relaxed));
                ui.add(egui::ProgressBar::new(f).show_percentage());
            }
        });
        action
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use web_time::{Duration, Instant};

    /// Wait for the worker's outcome (a minute at most).
    fn outcome(d: &mut ExportDialog) -> (String, bool) {
        let t = Instant::now();
        loop {
            if let Some(Action::Status { text, error }) = d.poll() {
                return (text, error);
            }
            assert!(t.elapsed() < Duration::from_secs(60), "no outcome");
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    /// The export runs on the worker and reports its files, in the normals' chosen
    /// channels; a conflict of choices is refused before it starts; an output that is an
    /// input comes back as an error.
    #[test]
    fn exports_in_the_background_and_reports() {
        let ctx = egui::Context::default();
        let map = ndfscope_core::map::open("builtin:bumps@16x8", &Default::default()).unwrap();
        let map = Arc::new(map.normals);
        let dir = std::env::temp_dir().join(format!("ndfscope-dialog-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut d = ExportDialog {
            out: Some(dir.join("t")),
            rule: ChainRule::from_id("godot").unwrap(),
            ..Default::default()
        };
        d.start(&ctx, map.clone(), vec![], false).unwrap();
        let (text, error) = outcome(&mut d);
        assert!(!error && text.contains("exported 2 file(s)"), "{text}");
        let bytes = std::fs::read(dir.join("t_roughness.ktx2")).unwrap();
        let r = ktx2::Reader::new(&bytes[..]).unwrap();
        assert_eq!(r.header().level_count, 5);
        let normal_format = || {
            let bytes = std::fs::read(dir.join("t_normal.ktx2")).unwrap();
            ktx2::Reader::new(&bytes[..]).unwrap().header().format
        };
        assert_eq!(normal_format(), Some(ktx2::Format::R8G8B8A8_UNORM));
        // The normals' channels: rg (16-bit: half floats) in KTX2, refused for PNG.
        d.normal_channels = NormalChannels::Rg;
        d.bits16 = true;
        d.start(&ctx, map.clone(), vec![], false).unwrap();
        let (text, error) = outcome(&mut d);
        assert!(!error, "{text}");
        assert_eq!(normal_format(), Some(ktx2::Format::R16G16_SFLOAT));
        d.container = Container::Png;
        let e = d.start(&ctx, map.clone(), vec![], false).unwrap_err();
        assert!(e.contains("--normal-channels rg"), "{e}");
        d.normal_channels = NormalChannels::Rgba;
        d.bits16 = false;
        d.bc = true;
        d.container = Container::Png;
        assert!(
            d.start(&ctx, map.clone(), vec![], false)
                .unwrap_err()
                .contains("--bc")
        );
        d.bc = false;
        d.container = Container::Ktx2;
        let input = dir.join("t_normal.ktx2");
        let before = std::fs::read(&input).unwrap();
        d.start(&ctx, map, vec![input.clone()], false).unwrap();
        let (text, error) = outcome(&mut d);
        assert!(error && text.contains("refusing"), "{text}");
        assert_eq!(std::fs::read(&input).unwrap(), before);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
