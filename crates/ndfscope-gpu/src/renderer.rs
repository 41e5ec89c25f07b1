//! [`GpuRenderer`]: the facade the app and the tests use. It holds the pyramids on the
//! GPU, one renderer per kind of pass and the panes' images, and routes each pane to
//! its renderers.

use crate::desc::{Display, PaneDesc, PaneSource};
use crate::panes::PaneTargets;
use crate::pyramids::GpuPyramids;
use crate::renderers::display::DisplayRenderer;
use crate::renderers::ground_truth::GroundTruthRenderer;
use crate::renderers::method::MethodRenderer;
use crate::textures::read_texture;
use ndfscope_core::methods::Baked;
use ndfscope_core::planes::Planes;
use ndfscope_core::render::Prepared;

/// The renderer: the surface's and the methods' textures, the pipelines, and the panes.
pub struct GpuRenderer {
    output_format: wgpu::TextureFormat,
    pyramids: GpuPyramids,
    methods: MethodRenderer,
    ground_truth: GroundTruthRenderer,
    display: DisplayRenderer,
    panes: Vec<Option<PaneTargets>>,
}

impl GpuRenderer {
    /// Pipelines for panes displayed in `output_format` (the egui target's format).
    pub fn new(device: &wgpu::Device, output_format: wgpu::TextureFormat) -> Self {
        GpuRenderer {
            output_format,
            pyramids: GpuPyramids::default(),
            methods: MethodRenderer::new(device),
            ground_truth: GroundTruthRenderer::new(device),
            display: DisplayRenderer::new(device, output_format),
            panes: Vec::new(),
        }
    }

    /// The format the panes are displayed in.
    pub fn output_format(&self) -> wgpu::TextureFormat {
        self.output_format
    }

    /// Upload the surface: level-0 normals and the albedo pyramid. Drops the methods'
    /// pyramids (they belong to the old surface) and the ground truth levels.
    pub fn set_surface(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, prepared: &Prepared) {
        self.pyramids.set_surface(device, queue, prepared);
        self.ground_truth.forget_levels();
    }

    /// Upload one method's pyramid, replacing the one of the same id.
    pub fn set_bake(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        prepared: &Prepared,
        baked: &Baked,
    ) {
        self.pyramids.set_bake(device, queue, prepared, baked);
    }

    /// Whether a method has a shader here and a pyramid uploaded.
    pub fn has_method(&self, id: &str) -> bool {
        self.pyramids.method(id).is_some() && self.methods.has_pipeline(id)
    }

    /// Record pane `pane`: its radiance, then its display colours. Without a surface, or
    /// for a method without a pyramid, the pane is black.
    pub fn render(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        pane: usize,
        desc: &PaneDesc,
    ) {
        let desc = &Self::sized(desc);
        if !self.render_radiance(device, queue, encoder, pane, desc, None) {
            self.panes[pane]
                .as_ref()
                .expect("made by render_radiance")
                .clear(encoder);
            return;
        }
        let (w, h) = (desc.width, desc.height);
        let p = self.panes[pane].as_ref().expect("made by render_radiance");
        let reference = match desc.display {
            Display::ErrorAgainst { reference, .. } => self
                .panes
                .get(reference)
                .and_then(|r| r.as_ref())
                .filter(|r| r.width == w && r.height == h && reference != pane)
                .map(|r| &r.radiance_view),
            Display::Radiance => None,
        }
        .unwrap_or(&p.radiance_view);
        self.display
            .render(device, queue, encoder, desc, p, reference);
    }

    /// `desc` with its size at least 1x1.
    fn sized(desc: &PaneDesc) -> PaneDesc {
        PaneDesc {
            width: desc.width.max(1),
            height: desc.height.max(1),
            ..*desc
        }
    }

    /// Record pane `pane`'s radiance pass alone (what the cost curve times), writing
    /// timestamps 0 and 1 of `stamps` at its beginning and end when given; false when
    /// nothing was drawn (no surface, or a method without a pyramid).
    pub fn render_radiance(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        pane: usize,
        desc: &PaneDesc,
        stamps: Option<&wgpu::QuerySet>,
    ) -> bool {
        let desc = &Self::sized(desc);
        self.ensure_pane(device, pane, desc.width, desc.height);
        let p = self.panes[pane].as_ref().expect("made above");
        let Some(s) = self.pyramids.surface() else {
            return false;
        };
        match desc.source {
            PaneSource::Method(id) => self.pyramids.method(id).is_some_and(|py| {
                self.methods
                    .render(device, queue, encoder, id, desc, s, py, p, stamps)
            }),
            PaneSource::GroundTruth => {
                self.ground_truth
                    .render(device, queue, encoder, desc, s, p, stamps);
                true
            }
        }
    }

    fn ensure_pane(&mut self, device: &wgpu::Device, pane: usize, w: u32, h: u32) {
        if self.panes.len() <= pane {
            self.panes.resize_with(pane + 1, || None);
        }
        if let Some(p) = &self.panes[pane]
            && p.width == w
            && p.height == h
        {
            return;
        }
        self.panes[pane] = Some(PaneTargets::new(
            device,
            (w, h),
            self.output_format,
            &self.display,
        ));
    }

    /// Blit pane `pane`'s display texture into `pass` (the caller sets the viewport).
    /// The pass must have one colour target of `output_format`, no depth, one sample.
    pub fn paint(&self, pass: &mut wgpu::RenderPass<'static>, pane: usize) {
        if let Some(Some(p)) = self.panes.get(pane) {
            self.display.paint(pass, p);
        }
    }

    /// Size of pane `pane`'s images, if it was rendered.
    pub fn pane_size(&self, pane: usize) -> Option<(u32, u32)> {
        self.panes
            .get(pane)
            .and_then(|p| p.as_ref())
            .map(|p| (p.width, p.height))
    }

    /// The pane's linear radiance (3 channels), read back (blocking).
    pub fn read_radiance(&self, device: &wgpu::Device, queue: &wgpu::Queue, pane: usize) -> Planes {
        let Some(Some(p)) = self.panes.get(pane) else {
            return Planes::new(0, 0, 3);
        };
        let raw = read_texture(device, queue, &p.radiance, p.width, p.height, 16);
        let mut out = Planes::new(p.width as usize, p.height as usize, 3);
        for (o, t) in out
            .data
            .chunks_exact_mut(3)
            .zip(bytemuck::cast_slice::<u8, f32>(&raw).chunks_exact(4))
        {
            o.copy_from_slice(&t[..3]);
        }
        out
    }

    /// The pane's display colours as RGBA8 rows (blocking), for 8-bit output formats
    /// (empty otherwise): what `paint` shows, for tests and screenshots.
    pub fn read_display(&self, device: &wgpu::Device, queue: &wgpu::Queue, pane: usize) -> Vec<u8> {
        let Some(Some(p)) = self.panes.get(pane) else {
            return Vec::new();
        };
        if self.output_format.block_copy_size(None) != Some(4) {
            return Vec::new();
        }
        let mut raw = read_texture(device, queue, &p.display, p.width, p.height, 4);
        if matches!(
            self.output_format,
            wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb
        ) {
            raw.chunks_exact_mut(4).for_each(|t| t.swap(0, 2));
        }
        raw
    }
}
