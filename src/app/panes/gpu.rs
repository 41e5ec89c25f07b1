//! Panes drawn by the wgpu renderer (`ndfscope_gpu`) through egui paint callbacks: the
//! renderer lives in eframe's `callback_resources`; each pane adds one callback whose
//! `prepare` records the pane's passes and whose `paint` blits its image. Pane indices
//! are stable: the position in METHODS, and METHODS.len() for the ground truth.

use crate::app::jobs::compute::Loaded;
use crate::app::jobs::data::{DataId, Source};
use egui_wgpu::wgpu;
use ndfscope_core::methods::METHODS;
use ndfscope_gpu::{self as gpu, Display, GpuRenderer, PaneDesc, PaneSource};
use std::sync::Arc;

/// What the app keeps to drive the GPU panes.
pub struct GpuPanes {
    state: egui_wgpu::RenderState,
    /// Identities of the uploaded surface and bakes (the app's typed ids).
    surface: Option<DataId>,
    bakes: Vec<Option<DataId>>,
    pub adapter: String,
    /// The renderer while its pipelines are built.
    building: Option<std::sync::mpsc::Receiver<Result<GpuRenderer, String>>>,
    /// The build was started.
    started: bool,
    /// The renderer is in eframe's resources.
    pub ready: bool,
}

/// The device the panes are drawn on, for measurements of their own (the cost curve).
#[derive(Clone)]
pub struct GpuDevice {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
}

impl GpuPanes {
    pub fn device(&self) -> GpuDevice {
        GpuDevice {
            device: self.state.device.clone(),
            queue: self.state.queue.clone(),
            info: self.state.adapter.get_info(),
        }
    }
}

/// Ask eframe for a device that the renderer can use (where the adapter offers it).
pub fn wgpu_options() -> egui_wgpu::WgpuConfiguration {
    let mut setup = egui_wgpu::WgpuSetupCreateNew::without_display_handle();
    setup.device_descriptor = Arc::new(|adapter: &wgpu::Adapter| wgpu::DeviceDescriptor {
        label: Some("ndfscope"),
        required_features: (gpu::required_features() | gpu::timing_features()) & adapter.features(),
        required_limits: wgpu::Limits {
            max_texture_dimension_2d: adapter.limits().max_texture_dimension_2d.min(16384),
            ..gpu::required_limits(adapter)
        },
        ..Default::default()
    });
    egui_wgpu::WgpuConfiguration {
        wgpu_setup: egui_wgpu::WgpuSetup::CreateNew(setup),
        ..Default::default()
    }
}

pub fn pane_index(src: Source) -> usize {
    match src {
        Source::Method(i) => i,
        Source::GroundTruth => METHODS.len(),
    }
}

impl GpuPanes {
    /// The renderer on eframe's device, when the device has what it needs. Its
    /// pipelines are built on a thread of their own once [`GpuPanes::start`] is called
    /// (a software GPU compiles them for seconds, on the cores the first pictures need):
    /// until they are ready the panes are drawn from the CPU renders.
    pub fn new(state: Option<&egui_wgpu::RenderState>) -> Option<GpuPanes> {
        let state = state?;
        if !state.device.features().contains(gpu::required_features()) {
            return None;
        }
        Some(GpuPanes {
            adapter: state.adapter.get_info().name,
            state: state.clone(),
            surface: None,
            bakes: Vec::new(),
            building: None,
            started: false,
            ready: false,
        })
    }

    /// Start building the pipelines (once); `wake` is called when they are ready.
    pub fn start(&mut self, wake: impl Fn() + Send + 'static) {
        if self.started {
            return;
        }
        self.started = true;
        let (tx, rx) = std::sync::mpsc::channel();
        let (device, format) = (self.state.device.clone(), self.state.target_format);
        let spawned = std::thread::Builder::new()
            .name("gpu-pipelines".into())
            .spawn(move || {
                let r = crate::app::jobs::guarded("gpu", || GpuRenderer::new(&device, format));
                let _ = tx.send(r);
                wake();
            });
        if spawned.is_ok() {
            self.building = Some(rx);
        }
    }

    /// The renderer is built and in eframe's resources; false once it failed to build.
    fn poll_ready(&mut self) -> bool {
        if let Some(rx) = &self.building {
            match rx.try_recv() {
                Ok(Ok(r)) => {
                    self.state.renderer.write().callback_resources.insert(r);
                    self.ready = true;
                    self.building = None;
                }
                Ok(Err(_)) | Err(std::sync::mpsc::TryRecvError::Disconnected) => {
                    self.building = None;
                }
                Err(std::sync::mpsc::TryRecvError::Empty) => {}
            }
        }
        self.ready
    }

    /// Upload a new surface and new bakes (once each), once the renderer is ready.
    pub fn sync(&mut self, loaded: &Loaded) {
        if !self.poll_ready() {
            return;
        }
        let (prepared, bakes) = (&loaded.prepared, &loaded.bakes);
        let sid = Some(loaded.map_id);
        let ids = loaded.bake_ids.clone();
        if sid == self.surface && ids == self.bakes {
            return;
        }
        let (device, queue) = (&self.state.device, &self.state.queue);
        let mut w = self.state.renderer.write();
        let Some(r) = w.callback_resources.get_mut::<GpuRenderer>() else {
            return;
        };
        if sid != self.surface {
            r.set_surface(device, queue, prepared);
            self.bakes.clear();
        }
        for (i, b) in bakes.iter().enumerate() {
            if let Some(Ok(b)) = b
                && self.bakes.get(i) != Some(&ids[i])
            {
                r.set_bake(device, queue, prepared, b);
            }
        }
        self.surface = sid;
        self.bakes = ids;
        match w.callback_resources.get_mut::<Rendered>() {
            Some(r) => r.generation += 1,
            None => {
                w.callback_resources.insert(Rendered {
                    generation: 1,
                    ..Default::default()
                });
            }
        }
    }
}

/// What each pane was last rendered with, and the upload generation it saw: a pane
/// whose description and data did not change is not rendered again (its image stays).
#[derive(Default)]
struct Rendered {
    generation: u64,
    panes: std::collections::HashMap<usize, (PaneDesc, u64)>,
}

/// One pane's callback.
pub struct PaneCallback {
    pub index: usize,
    pub desc: PaneDesc,
}

impl egui_wgpu::CallbackTrait for PaneCallback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        _screen: &egui_wgpu::ScreenDescriptor,
        encoder: &mut wgpu::CommandEncoder,
        resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        if resources.get::<Rendered>().is_none() {
            resources.insert(Rendered::default());
        }
        let generation = resources.get::<Rendered>().map_or(0, |r| r.generation);
        let last = resources
            .get::<Rendered>()
            .and_then(|r| r.panes.get(&self.index).copied());
        // An error display reads the reference pane: render it whenever that one is.
        let depends = matches!(self.desc.display, Display::ErrorAgainst { .. });
        if last == Some((self.desc, generation)) && !depends {
            return Vec::new();
        }
        if let Some(r) = resources.get_mut::<GpuRenderer>() {
            r.render(device, queue, encoder, self.index, &self.desc);
        }
        if let Some(r) = resources.get_mut::<Rendered>() {
            r.panes.insert(self.index, (self.desc, generation));
        }
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        pass: &mut wgpu::RenderPass<'static>,
        resources: &egui_wgpu::CallbackResources,
    ) {
        if let Some(r) = resources.get::<GpuRenderer>() {
            r.paint(pass, self.index);
        }
    }
}

pub fn source_of(src: Source) -> PaneSource {
    match src {
        Source::Method(i) => PaneSource::Method(METHODS[i].info.id),
        Source::GroundTruth => PaneSource::GroundTruth,
    }
}

pub fn display(heat: bool, heat_scale: f32, reference_peak: f32) -> Display {
    if heat {
        Display::ErrorAgainst {
            reference: METHODS.len(),
            scale: heat_scale * reference_peak,
        }
    } else {
        Display::Radiance
    }
}
