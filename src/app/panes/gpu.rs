//! Panes drawn by the wgpu renderer (`ndfscope_gpu`) through egui paint callbacks: the
//! renderer lives in eframe's `callback_resources`; each pane adds one callback whose
//! `prepare` records the pane's passes and whose `paint` blits its image. Pane indices
//! are stable: the position in METHODS, and METHODS.len() for the ground truth. With
//! shadows on, the panes' shadows (the CPU panes' own: V_x, and each pane's visibility
//! method's V^ at the level shown, or its whole pyramid in the perspective view) are
//! uploaded once per set, and each pane is drawn lit with them ([`PaneLights`]).

use crate::app::jobs::compute::Loaded;
use crate::app::jobs::data::{DataId, PaneShadows, Source};
use crate::app::jobs::parallax_panes::ReliefKey;
use egui_wgpu::wgpu;
use ndfscope_core::lobes::Shading;
use ndfscope_core::measure::parallax::Relief;
use ndfscope_core::methods::METHODS;
use ndfscope_core::parallax::methods::{Mask, ParallaxMethod};
use ndfscope_gpu::{self as gpu, Display, GpuRenderer, Light, PaneDesc, PaneSource};
use std::sync::Arc;

/// What the app keeps to drive the GPU panes.
pub struct GpuPanes {
    state: egui_wgpu::RenderState,
    /// Identities of the uploaded surface and bakes (the app's typed ids).
    surface: Option<DataId>,
    bakes: Vec<Option<DataId>>,
    /// The shadows uploaded: their identity and the level they are of (None: the
    /// perspective view's pyramids).
    shadows: Option<(DataId, Option<usize>)>,
    /// The relief whose heights are uploaded for the parallax panes, and the one
    /// horizon-mask's weights were made over (for the view the renderer keeps).
    heights: Option<ReliefKey>,
    horizon: Option<ReliefKey>,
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
    setup.device_descriptor = Arc::new(|adapter: &wgpu::Adapter| {
        if !has_compute(adapter) {
            // A browser's WebGL2: no compute, so no GPU panes (the CPU panes serve); the
            // device asks only for what WebGL2 gives, for egui's own drawing.
            return wgpu::DeviceDescriptor {
                label: Some("ndfscope"),
                required_limits: wgpu::Limits::downlevel_webgl2_defaults()
                    .using_resolution(adapter.limits()),
                ..Default::default()
            };
        }
        wgpu::DeviceDescriptor {
            label: Some("ndfscope"),
            required_features: (gpu::required_features() | gpu::timing_features())
                & adapter.features(),
            required_limits: wgpu::Limits {
                max_texture_dimension_2d: adapter.limits().max_texture_dimension_2d.min(16384),
                ..gpu::required_limits(adapter)
            },
            ..Default::default()
        }
    });
    egui_wgpu::WgpuConfiguration {
        wgpu_setup: egui_wgpu::WgpuSetup::CreateNew(setup),
        ..Default::default()
    }
}

/// The adapter runs compute shaders (every desktop one; not a browser's WebGL2).
fn has_compute(adapter: &wgpu::Adapter) -> bool {
    adapter
        .get_downlevel_capabilities()
        .flags
        .contains(wgpu::DownlevelFlags::COMPUTE_SHADERS)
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
        if !has_compute(&state.adapter)
            || !state.device.features().contains(gpu::required_features())
        {
            return None;
        }
        Some(GpuPanes {
            adapter: state.adapter.get_info().name,
            state: state.clone(),
            surface: None,
            bakes: Vec::new(),
            shadows: None,
            heights: None,
            horizon: None,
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
        // The web build has no threads: the pipelines are built in this frame.
        #[cfg(target_arch = "wasm32")]
        {
            let r = crate::app::jobs::guarded("gpu", || GpuRenderer::new(&device, format));
            let _ = tx.send(r);
            wake();
            self.building = Some(rx);
            return;
        }
        #[allow(unreachable_code)]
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
            // (The old surface's shadows go with it.)
            r.set_surface(device, queue, prepared);
            self.bakes.clear();
            self.shadows = None;
            // (And its parallax uploads.)
            self.heights = None;
            self.horizon = None;
            w.callback_resources.insert(PaneLights::default());
        }
        let Some(r) = w.callback_resources.get_mut::<GpuRenderer>() else {
            return;
        };
        for (i, b) in bakes.iter().enumerate() {
            if let Some(Ok(b)) = b
                && self.bakes.get(i) != Some(&ids[i])
            {
                r.set_bake(device, queue, prepared, b);
            }
        }
        self.surface = sid;
        self.bakes = ids;
        new_generation(&mut w.callback_resources);
    }

    /// Upload the panes' shadows when they changed (`shadows`, None: no shadows), for
    /// the texel-aligned view at `level` or the perspective view (None), once the
    /// renderer is ready and has the surface; each pane is then lit as the CPU draws it:
    /// its shading times its own visibility method's V^, the reference shaded with V_x.
    /// Shadows of another level than the view's are not drawn (as on the CPU).
    pub fn sync_shadows(&mut self, shadows: Option<&PaneShadows>, level: Option<usize>) {
        if !self.ready || self.surface.is_none() {
            return;
        }
        let key = shadows.map(|s| (s.id, level));
        if key == self.shadows {
            return;
        }
        self.shadows = key;
        let (device, queue) = (&self.state.device, &self.state.queue);
        let mut w = self.state.renderer.write();
        let Some(r) = w.callback_resources.get_mut::<GpuRenderer>() else {
            return;
        };
        r.clear_shadows();
        let mut lights = PaneLights::default();
        if let Some(ps) = shadows {
            r.set_shadows(device, queue, &ps.visibility);
            let drawn = match level {
                Some(k) if k == ps.level => {
                    for (i, &vis) in ps.vis_ids.iter().enumerate() {
                        if !r.has_shadows(Some(vis)) {
                            r.set_visibility(
                                device,
                                queue,
                                vis,
                                k,
                                std::slice::from_ref(&*ps.vis[i]),
                            );
                        }
                    }
                    true
                }
                Some(_) => false,
                None => {
                    for (vis, _, sp) in &ps.surfaces {
                        if let Some((_, pyramid)) =
                            sp.shadowing.as_ref().and_then(|s| s.panes.as_ref())
                        {
                            r.set_visibility(device, queue, vis, 0, pyramid);
                        }
                    }
                    !ps.surfaces.is_empty()
                }
            };
            if drawn {
                let every = ps.surfaces.first().map_or(ps.vis_ids[0], |s| s.0);
                for (i, &vis) in ps.vis_ids.iter().enumerate() {
                    // A pane whose own surface is not made yet: the every-pane one's.
                    let vis = if r.has_shadows(Some(vis)) { vis } else { every };
                    lights.0.insert(i, Light::Shadowed { vis });
                }
                lights
                    .0
                    .insert(METHODS.len(), Light::Shadowed { vis: every });
            }
        }
        w.callback_resources.insert(lights);
        new_generation(&mut w.callback_resources);
    }
}

/// How the texel-aligned panes are drawn under the side panel's parallax choice.
#[derive(Clone, Debug, Default)]
pub enum ParallaxPanes {
    /// `none` is chosen: today's panes.
    #[default]
    Off,
    /// The method panes are drawn under this parallax method (the ground truth stays GT).
    Drawn(&'static ParallaxMethod),
    /// The panes are drawn as under `none`: why, in one line.
    AsNone(String),
}

impl PartialEq for ParallaxPanes {
    fn eq(&self, o: &ParallaxPanes) -> bool {
        match (self, o) {
            (ParallaxPanes::Off, ParallaxPanes::Off) => true,
            (ParallaxPanes::Drawn(a), ParallaxPanes::Drawn(b)) => a.id == b.id,
            (ParallaxPanes::AsNone(a), ParallaxPanes::AsNone(b)) => a == b,
            _ => false,
        }
    }
}

impl ParallaxPanes {
    /// The parallax method the method panes are drawn under (None: as today's).
    pub fn drawn(&self) -> Option<&'static ParallaxMethod> {
        match self {
            ParallaxPanes::Drawn(m) => Some(m),
            _ => None,
        }
    }
}

impl GpuPanes {
    /// Upload what the texel-aligned panes read under parallax method `m` (the heights of
    /// `relief`, made for `key`; smith-slope's slope moments, horizon-mask's weights for
    /// `shading`'s view, as the method's mask asks) when they changed, once the renderer
    /// has `l`'s surface; an error says why the panes cannot be drawn under it.
    pub fn sync_parallax(
        &mut self,
        l: &Loaded,
        key: ReliefKey,
        relief: &Relief,
        m: &ParallaxMethod,
        shading: &Shading,
    ) -> Result<(), String> {
        if !self.ready || self.surface != Some(l.map_id) {
            return Err("the GPU renderer is not ready yet".into());
        }
        let p = &l.prepared;
        if (relief.field.width, relief.field.height) != (p.map.width, p.map.height) {
            return Err(format!(
                "the heights are {}x{}, the map {}x{}: no parallax",
                relief.field.width, relief.field.height, p.map.width, p.map.height
            ));
        }
        let v = shading.v();
        if v.z.is_nan() || v.z <= 0.0 {
            return Err(format!(
                "{} needs a view from above the surface (v.z > 0)",
                m.id
            ));
        }
        let (device, queue) = (&self.state.device, &self.state.queue);
        let mut w = self.state.renderer.write();
        let Some(r) = w.callback_resources.get_mut::<GpuRenderer>() else {
            return Err("the GPU renderer is not ready yet".into());
        };
        let mut changed = false;
        if self.heights != Some(key) || !r.has_heights() {
            r.set_heights(device, queue, &relief.field);
            self.heights = Some(key);
            changed = true;
        }
        match m.mask {
            Mask::SmithSlope if !r.has_slope_moments() => {
                r.set_slope_moments(device, queue, p);
                changed = true;
            }
            Mask::Horizon if r.horizon_mask_view() != Some(v) || self.horizon != Some(key) => {
                r.set_horizon_mask(device, queue, p, relief, shading);
                self.horizon = Some(key);
                changed = true;
            }
            _ => {}
        }
        if changed {
            new_generation(&mut w.callback_resources);
        }
        Ok(())
    }
}

#[cfg(test)]
impl GpuPanes {
    /// What pane `pane` was last drawn with, and its radiance read back (blocking).
    pub fn last_drawn(&self, pane: usize) -> Option<(PaneDesc, ndfscope_core::planes::Planes)> {
        let w = self.state.renderer.read();
        let desc = w
            .callback_resources
            .get::<Rendered>()?
            .panes
            .get(&pane)?
            .0
            .clone();
        let r = w.callback_resources.get::<GpuRenderer>()?;
        Some((
            desc,
            r.read_radiance(&self.state.device, &self.state.queue, pane),
        ))
    }
}

/// Every pane is rendered again (the data changed).
fn new_generation(resources: &mut egui_wgpu::CallbackResources) {
    match resources.get_mut::<Rendered>() {
        Some(r) => r.generation += 1,
        None => {
            resources.insert(Rendered {
                generation: 1,
                ..Default::default()
            });
        }
    }
}

/// How each pane is lit, by pane index (absent: the shading's light), beside the
/// renderer in eframe's resources.
#[derive(Default)]
struct PaneLights(std::collections::HashMap<usize, Light>);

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
        let mut desc = self.desc.clone();
        if let Some(l) = resources
            .get::<PaneLights>()
            .and_then(|l| l.0.get(&self.index))
        {
            desc.light = *l;
            // Parallax is drawn under the shading's light only: a shadowed pane is
            // today's (the app asks for parallax only without shadows).
            if let gpu::View::TexelAlignedParallax {
                level,
                center,
                zoom,
                ..
            } = desc.view
            {
                desc.view = gpu::View::TexelAligned {
                    level,
                    center,
                    zoom,
                };
            }
        }
        let desc = &desc;
        let generation = resources.get::<Rendered>().map_or(0, |r| r.generation);
        let last = resources
            .get::<Rendered>()
            .and_then(|r| r.panes.get(&self.index).cloned());
        // An error display reads the reference pane: render it whenever that one is.
        let depends = matches!(self.desc.display, Display::ErrorAgainst { .. });
        if last
            .as_ref()
            .is_some_and(|(d, g)| d == desc && *g == generation)
            && !depends
        {
            return Vec::new();
        }
        if let Some(r) = resources.get_mut::<GpuRenderer>() {
            r.render(device, queue, encoder, self.index, desc);
        }
        if let Some(r) = resources.get_mut::<Rendered>() {
            r.panes.insert(self.index, (desc.clone(), generation));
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
