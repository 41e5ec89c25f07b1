//! [`GpuRenderer`]: the facade the app and the tests use. It holds the pyramids on the
//! GPU, the shadows and the environment, one renderer per kind of pass and the panes'
//! images, and routes each pane to its renderers.

use crate::desc::{Display, Light, PaneDesc, PaneSource, View};
use crate::lights::{GpuEnvironment, GpuShadows, Lit};
use crate::panes::PaneTargets;
use crate::parallax::{GpuHeights, GpuHorizonMask, GpuSlopeMoments};
use crate::pyramids::GpuPyramids;
use crate::renderers::display::DisplayRenderer;
use crate::renderers::ground_truth::GroundTruthRenderer;
use crate::renderers::method::MethodRenderer;
use crate::renderers::parallax::ParallaxRenderer;
use crate::shaders::LightKind;
use crate::textures::read_texture;
use crate::vis_store::GpuVisStore;
use ndfscope_core::lighting::Lighting;
use ndfscope_core::methods::Baked;
use ndfscope_core::parallax::HeightField;
use ndfscope_core::planes::Planes;
use ndfscope_core::render::Prepared;
use ndfscope_core::render::shadowed::Shadowing;
use ndfscope_core::shadows::heights::Heights;
use ndfscope_core::shadows::vis::{HorizonSettings, ShadowMapSettings, VisMethod};

/// The renderer: the surface's and the methods' textures, the pipelines, and the panes.
pub struct GpuRenderer {
    output_format: wgpu::TextureFormat,
    pyramids: GpuPyramids,
    methods: MethodRenderer,
    ground_truth: GroundTruthRenderer,
    display: DisplayRenderer,
    panes: Vec<Option<PaneTargets>>,
    shadows: GpuShadows,
    environment: Option<GpuEnvironment>,
    parallax: ParallaxRenderer,
    /// The level heights the parallax panes read (`set_heights`).
    heights: Option<GpuHeights>,
    /// The slope moments smith-slope's panes read (`set_slope_moments`).
    slope_moments: Option<GpuSlopeMoments>,
    /// horizon-mask's weights for one view (`set_horizon_mask`).
    horizon_mask: Option<GpuHorizonMask>,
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
            shadows: GpuShadows::default(),
            environment: None,
            parallax: ParallaxRenderer::new(device),
            heights: None,
            slope_moments: None,
            horizon_mask: None,
        }
    }

    /// The format the panes are displayed in.
    pub fn output_format(&self) -> wgpu::TextureFormat {
        self.output_format
    }

    /// Upload the surface: level-0 normals and the albedo pyramid. Drops the methods'
    /// pyramids, the shadows, the visibility methods' stored values and the parallax
    /// heights (they belong to the old surface) and the ground truth levels; keeps the
    /// environment.
    pub fn set_surface(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, prepared: &Prepared) {
        self.pyramids.set_surface(device, queue, prepared);
        self.shadows = GpuShadows::default();
        self.heights = None;
        self.slope_moments = None;
        self.horizon_mask = None;
        self.ground_truth.forget_levels();
    }

    /// Upload the heights the parallax panes read (`View::TexelAlignedParallax`): H_k =
    /// R_k H of `field` (level 0's, its mean removed: `measure::parallax::Relief`'s
    /// field) at every level of the surface's pyramid (`LevelHeights::new`), replacing
    /// the last ones. Panics without a surface or at another size.
    pub fn set_heights(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, field: &HeightField) {
        let s = self
            .pyramids
            .surface()
            .expect("a surface before its heights");
        assert_eq!(
            (field.width as u32, field.height as u32),
            (s.map_w, s.map_h),
            "heights of the surface's size"
        );
        self.heights = Some(GpuHeights::new(device, queue, field, s.levels));
    }

    /// Forget the parallax heights (also forgotten with the surface): the parallax panes
    /// are not drawn.
    pub fn clear_heights(&mut self) {
        self.heights = None;
    }

    /// Whether the parallax heights are uploaded.
    pub fn has_heights(&self) -> bool {
        self.heights.is_some()
    }

    /// Upload the slope moments smith-slope's panes read (`View::TexelAlignedParallax`
    /// with `Parallax::new("smith-slope")`): `measure::parallax_masks::SlopeMoments::new`
    /// of `prepared` (the surface uploaded) at every level of its pyramid, replacing the
    /// last ones; forgotten with the surface. Without them a smith-slope pane is not
    /// drawn. Panics without a surface or at another size.
    pub fn set_slope_moments(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        prepared: &Prepared,
    ) {
        let s = self
            .pyramids
            .surface()
            .expect("a surface before its slope moments");
        assert_eq!(
            (prepared.map.width as u32, prepared.map.height as u32),
            (s.map_w, s.map_h),
            "slope moments of the surface's size"
        );
        self.slope_moments = Some(GpuSlopeMoments::new(device, queue, prepared, s.levels));
    }

    /// Whether smith-slope's slope moments are uploaded.
    pub fn has_slope_moments(&self) -> bool {
        self.slope_moments.is_some()
    }

    /// Upload horizon-mask's weights for the view of `shading` (`View::TexelAlignedParallax`
    /// with `Parallax::new("horizon-mask")`): `measure::parallax_masks::HorizonMask::new`'s
    /// W_x of `prepared` (the surface uploaded) with the horizon test on `relief`'s
    /// heights, as `ParallaxReads::new` makes them, replacing the last ones; forgotten
    /// with the surface. A horizon-mask pane is drawn only for the view they were made
    /// for (its shading's `v()` equal), else not. Panics without a surface, at another
    /// size or for a view from below the plane.
    pub fn set_horizon_mask(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        prepared: &Prepared,
        relief: &ndfscope_core::measure::parallax::Relief,
        shading: &ndfscope_core::lobes::Shading,
    ) {
        let s = self
            .pyramids
            .surface()
            .expect("a surface before its horizon-mask weights");
        assert_eq!(
            (prepared.map.width as u32, prepared.map.height as u32),
            (s.map_w, s.map_h),
            "horizon-mask weights of the surface's size"
        );
        self.horizon_mask = Some(GpuHorizonMask::new(
            device, queue, prepared, relief, shading,
        ));
    }

    /// The view horizon-mask's weights are uploaded for, if they are.
    pub fn horizon_mask_view(&self) -> Option<glam::Vec3> {
        self.horizon_mask.as_ref().map(|m| m.towards)
    }

    /// Upload the shadows' truth: V_x of every level-0 texel under the light (row-major,
    /// of the surface's size; `Shadowing::truth`), which a ground-truth pane lit as
    /// [`Light::Shadowed`] shades with. Panics without a surface or at another size.
    pub fn set_shadows(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, truth: &[f32]) {
        let s = self
            .pyramids
            .surface()
            .expect("a surface before its shadows");
        self.shadows
            .set_truth(device, queue, (s.map_w, s.map_h), truth);
    }

    /// Upload visibility method `vis`'s V^ (one channel a level): `levels[i]` is level
    /// `first + i` of the surface's pyramid (the whole pyramid, level 0 first, for the
    /// perspective view; level k alone serves the texel-aligned view at k), replacing
    /// the one of the same id. A method's pane lit as `Light::Shadowed { vis }`
    /// multiplies by it. Panics without a surface, or for a level of another size.
    pub fn set_visibility(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        vis: &'static str,
        first: usize,
        levels: &[Planes],
    ) {
        let s = self
            .pyramids
            .surface()
            .expect("a surface before its shadows");
        let size = (s.map_w, s.map_h);
        self.shadows
            .set_vis(device, queue, vis, size, s.levels as u32, first, levels);
    }

    /// Upload horizon-map visibility method `vis`'s stored values at every level of the
    /// surface's map (`vis::stored_levels`, from the surface's `heights`, its `normals`
    /// and the horizon map of `hs`, made here when None), replacing the ones of the same
    /// id: a method's pane lit as `Light::Shadowed { vis }` then evaluates V^ at its taps
    /// with the method's own WGSL for the pane's own light, so that a light change needs
    /// no V^ made again on the CPU (and it is preferred to a V^ pyramid of `vis` from
    /// [`set_visibility`](Self::set_visibility)). The ground truth's V_x is still the
    /// light's ([`set_shadows`](Self::set_shadows)). An error, with nothing uploaded, for
    /// a shadow-map method (its V^ needs a shadow map made for each light: upload that
    /// pyramid with `set_visibility`), or for stored values larger than
    /// [`VIS_STORE_LIMIT`](crate::VIS_STORE_LIMIT) or than the device binds, checked
    /// before anything is made (then upload the light's V^ with `set_visibility`).
    /// Panics without a surface, or for heights of another size.
    #[allow(clippy::too_many_arguments)]
    pub fn set_vis_store(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        vis: &'static VisMethod,
        hs: &HorizonSettings,
        heights: &Heights,
        normals: &[glam::Vec3],
        horizon: Option<&Planes>,
    ) -> Result<(), String> {
        let s = self
            .pyramids
            .surface()
            .expect("a surface before its shadows");
        assert_eq!(
            (heights.width as u32, heights.height as u32),
            (s.map_w, s.map_h),
            "heights of the surface's size"
        );
        let ss = ShadowMapSettings::default();
        let st = GpuVisStore::new(device, queue, vis, hs, &ss, heights, normals, horizon)?;
        self.shadows.stores.insert(vis.id, st);
        Ok(())
    }

    /// Whether horizon-map method `vis`'s stored values are uploaded (its panes
    /// evaluate V^ for any light).
    pub fn has_vis_store(&self, vis: &str) -> bool {
        self.shadows.stores.contains_key(vis)
    }

    /// Forget the horizon-map methods' stored values (also forgotten with the surface).
    pub fn clear_vis_stores(&mut self) {
        self.shadows.stores.clear();
    }

    /// Upload a shadowed surface's shadows (`Prepared::shadowing`): its truth, and its
    /// panes' visibility method's pyramid where it has one; the method's id, which a
    /// pane names in `Light::Shadowed` to be drawn as the CPU draws that surface.
    pub fn set_shadowing(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        sh: &Shadowing,
    ) -> Option<&'static str> {
        self.set_shadows(device, queue, &sh.truth);
        let (id, levels) = sh.panes.as_ref()?;
        self.set_visibility(device, queue, id, 0, levels);
        Some(id)
    }

    /// Forget the shadows of the light: the truth and the V^ pyramids (the ground truth
    /// and the methods' panes lit as `Light::Shadowed` are not drawn, but those of a
    /// visibility method whose stored values are uploaded, which are of every light:
    /// [`clear_vis_stores`](Self::clear_vis_stores) forgets them).
    pub fn clear_shadows(&mut self) {
        let stores = std::mem::take(&mut self.shadows.stores);
        self.shadows = GpuShadows {
            stores,
            ..GpuShadows::default()
        };
    }

    /// Whether the shadows' truth is uploaded, and visibility method `vis`'s V^ (a
    /// pyramid or its stored values) when given.
    pub fn has_shadows(&self, vis: Option<&str>) -> bool {
        self.shadows.truth.is_some()
            && vis.is_none_or(|v| {
                self.shadows.vis.contains_key(v) || self.shadows.stores.contains_key(v)
            })
    }

    /// Upload an environment (`Prepared::environment`), replacing the last one: panes
    /// lit as [`Light::Environment`] read it. An error when its prefilter ladder is
    /// larger than a storage buffer may bind on this device.
    pub fn set_environment(&mut self, device: &wgpu::Device, env: &Lighting) -> Result<(), String> {
        self.environment = Some(GpuEnvironment::new(device, env)?);
        Ok(())
    }

    /// Forget the environment.
    pub fn clear_environment(&mut self) {
        self.environment = None;
    }

    /// Whether an environment is uploaded.
    pub fn has_environment(&self) -> bool {
        self.environment.is_some()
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
            ..desc.clone()
        }
    }

    /// Record pane `pane`'s radiance pass alone (what the cost curve times), writing
    /// timestamps 0 and 1 of `stamps` at its beginning and end when given; false when
    /// nothing was drawn (no surface, a method without a pyramid, a light whose data is
    /// not uploaded, a parallax pane without heights, or a pane [`PaneDesc::check`]
    /// refuses).
    pub fn render_radiance(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        pane: usize,
        desc: &PaneDesc,
        stamps: Option<&wgpu::QuerySet>,
    ) -> bool {
        let desc = &PaneDesc {
            view: desc.view.resolved(),
            ..Self::sized(desc)
        };
        self.ensure_pane(device, pane, desc.width, desc.height);
        if desc.check().is_err() {
            return false;
        }
        let p = self.panes[pane].as_ref().expect("made above");
        let Some(s) = self.pyramids.surface() else {
            return false;
        };
        if let (View::TexelAlignedParallax { parallax, .. }, PaneSource::Method(id)) =
            (&desc.view, desc.source)
        {
            // (PaneDesc::check keeps these to a method under the shading's light.)
            let (Some(py), Some(heights)) = (self.pyramids.method(id), self.heights.as_ref())
            else {
                return false;
            };
            let moments = self.slope_moments.as_ref();
            if crate::parallax::reads_moments(parallax) && moments.is_none() {
                return false;
            }
            let horizon = self.horizon_mask.as_ref();
            if crate::parallax::reads_horizon_weights(parallax)
                && horizon.is_none_or(|m| m.towards != desc.shading.v())
            {
                return false;
            }
            return self.parallax.render(
                device, queue, encoder, id, desc, s, py, heights, moments, horizon, p, stamps,
            );
        }
        let is_gt = desc.source == PaneSource::GroundTruth;
        // The light's pipelines, its bindings and its data's generation.
        let mut env = None;
        let mut store = None;
        let (kind, resources, generation) = match desc.light {
            Light::Direction => (LightKind::Direction, Vec::new(), 0),
            // A method's pane: the horizon-map method's stored values, evaluated for the
            // pane's own light, else the V^ pyramid uploaded for one light.
            Light::Shadowed { vis } if !is_gt && self.shadows.stores.contains_key(vis) => {
                let st = &self.shadows.stores[vis];
                store = Some(st);
                (
                    LightKind::Shadowed,
                    st.resources().to_vec(),
                    self.shadows.generation,
                )
            }
            Light::Shadowed { vis } => {
                let view = if is_gt {
                    self.shadows.truth.as_ref()
                } else {
                    self.shadows.vis.get(vis)
                };
                let Some(view) = view else {
                    return false;
                };
                let binding = if is_gt { 6 } else { 5 };
                (
                    LightKind::Shadowed,
                    vec![(binding, wgpu::BindingResource::TextureView(view))],
                    self.shadows.generation,
                )
            }
            Light::Environment => {
                let Some(e) = &self.environment else {
                    return false;
                };
                env = Some(e);
                (LightKind::Environment, e.resources().to_vec(), e.generation)
            }
        };
        let lit = Lit {
            kind,
            generation,
            resources,
            env,
            store,
        };
        match desc.source {
            PaneSource::Method(id) => self.pyramids.method(id).is_some_and(|py| {
                self.methods
                    .render(device, queue, encoder, id, desc, s, py, p, stamps, &lit)
            }),
            PaneSource::GroundTruth => {
                self.ground_truth
                    .render(device, queue, encoder, desc, s, p, stamps, &lit);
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
