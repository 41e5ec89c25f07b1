//! What drawing the panes reads of the app for one frame (AppView), the textures of the
//! latest panes and of the perspective reference, and where a picture goes on screen.

use crate::app::jobs::compute::{Loaded, Rendered, ViewKey};
use crate::app::jobs::converge::Shown;
use crate::app::jobs::data::Source;
use crate::app::panels::inspector::Selection;
use crate::app::settings::{HeatKind, Settings, ViewMode};
use egui::{Rect, TextureHandle, TextureOptions, vec2};

/// Textures of the latest rendered panes.
#[derive(Default)]
pub struct Textures {
    radiance: Vec<(Source, Option<TextureHandle>, Option<TextureHandle>)>,
}

impl Textures {
    pub fn update(&mut self, ctx: &egui::Context, r: &Rendered) {
        let opts = TextureOptions {
            magnification: egui::TextureFilter::Nearest,
            minification: egui::TextureFilter::Linear,
            wrap_mode: match r.view {
                ViewKey::TexelAligned { .. } => egui::TextureWrapMode::Repeat,
                ViewKey::Perspective(_) | ViewKey::Shape(_) => egui::TextureWrapMode::ClampToEdge,
            },
            mipmap_mode: None,
        };
        self.radiance = r
            .panes
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let load = |img: &Option<egui::ColorImage>, what: &str| {
                    img.as_ref()
                        .map(|c| ctx.load_texture(format!("pane-{i}-{what}"), c.clone(), opts))
                };
                (p.source, load(&p.radiance, "rad"), load(&p.heat, "heat"))
            })
            .collect();
    }

    pub(super) fn get(&self, src: Source, heat: bool) -> Option<&TextureHandle> {
        self.radiance
            .iter()
            .find(|t| t.0 == src)
            .and_then(|t| if heat { t.2.as_ref() } else { t.1.as_ref() })
    }
}

/// Textures of the perspective view's latest reference state: the reference's picture
/// and each method's heatmaps of the total and the NDF error.
#[derive(Default)]
pub struct ReferenceTextures {
    pub radiance: Option<TextureHandle>,
    heat: Vec<(Source, TextureHandle, TextureHandle)>,
}

impl ReferenceTextures {
    pub fn update(&mut self, ctx: &egui::Context, s: &Shown) {
        let opts = TextureOptions {
            magnification: egui::TextureFilter::Nearest,
            minification: egui::TextureFilter::Linear,
            wrap_mode: egui::TextureWrapMode::ClampToEdge,
            mipmap_mode: None,
        };
        self.radiance = Some(ctx.load_texture("reference", s.radiance.clone(), opts));
        self.heat = s
            .heat
            .iter()
            .enumerate()
            .map(|(i, (src, total, ndf))| {
                (
                    *src,
                    ctx.load_texture(format!("heat-total-{i}"), total.clone(), opts),
                    ctx.load_texture(format!("heat-ndf-{i}"), ndf.clone(), opts),
                )
            })
            .collect();
    }

    pub fn heat(&self, src: Source, kind: HeatKind) -> Option<&TextureHandle> {
        let t = self.heat.iter().find(|t| t.0 == src)?;
        Some(match kind {
            HeatKind::Total => &t.1,
            HeatKind::Ndf => &t.2,
        })
    }
}

/// What drawing the panes reads of the app, for one frame.
pub struct AppView<'a> {
    pub settings: &'a Settings,
    pub loaded: Option<&'a Loaded>,
    pub rendered: Option<&'a Rendered>,
    /// The perspective view's reference and figures, when they are of the current view.
    pub shown: Option<&'a Shown>,
    /// Some reference state is there (perhaps of an earlier view, shown while the new
    /// one starts).
    pub any_shown: bool,
    pub reference_error: Option<&'a str>,
    pub selection: Option<Selection>,
    pub(super) gpu: bool,
    /// The parallax method the GPU's texel-aligned method panes are drawn under (None:
    /// as today's, `none`).
    pub(super) parallax: Option<&'static ndfscope_core::parallax::methods::ParallaxMethod>,
    pub(super) textures: &'a Textures,
    pub reference: &'a ReferenceTextures,
}

impl AppView<'_> {
    /// The pane has its picture (not a note saying that it comes).
    pub fn has_picture(&self, src: Source) -> bool {
        let Some(l) = self.loaded else { return false };
        match src {
            Source::GroundTruth if self.perspective() && !self.playing() => {
                self.shown.is_some() && self.reference.radiance.is_some()
            }
            Source::GroundTruth => self.gpu || self.textures.get(src, false).is_some(),
            Source::Method(i) => {
                l.baked(i).is_some()
                    && (self.gpu
                        || self.rendered.is_some_and(|r| {
                            r.panes
                                .iter()
                                .any(|p| p.source == src && p.radiance.is_some())
                        }))
            }
        }
    }

    /// Panes are drawn by the GPU renderer (else from the CPU renders).
    pub fn gpu_drawn(&self) -> bool {
        self.gpu
    }

    /// Level-0 texel coordinates at the centre of the panes.
    pub fn center(&self) -> [f32; 2] {
        center(self.settings, self.loaded)
    }

    pub fn perspective(&self) -> bool {
        self.settings.view == ViewMode::Perspective
    }

    /// The perspective view's camera path plays: every pane shows the frame's own
    /// render (the reference pane a few samples a frame), the figures wait for a pause.
    pub fn playing(&self) -> bool {
        self.perspective() && self.settings.motion.playing && !self.on_shape()
    }

    /// The perspective view is on a shape (not the plane).
    pub fn on_shape(&self) -> bool {
        self.settings.on_shape()
    }

    /// On a shape: the geometric AA rule the pane's picture has (the render's: none
    /// where the pane's texels declare no GGX lobes).
    pub fn rule_of(&self, src: Source) -> Option<&'static ndfscope_core::rules::gsaa::GsaaRule> {
        let r = self
            .rendered
            .filter(|r| matches!(r.view, ViewKey::Shape(_)))?;
        let id = r.panes.iter().find(|p| p.source == src)?.gsaa?;
        ndfscope_core::rules::gsaa::gsaa_by_id(id)
    }
}

/// Level-0 texel coordinates at the centre of the panes: the settings' centre, or the
/// map's.
pub fn center(settings: &Settings, loaded: Option<&Loaded>) -> [f32; 2] {
    settings.center.unwrap_or_else(|| match loaded {
        Some(l) => [
            l.prepared.map.width as f32 / 2.0,
            l.prepared.map.height as f32 / 2.0,
        ],
        None => [0.0, 0.0],
    })
}

/// The rectangle in which a perspective image of camera `cam` is drawn in `rect`.
pub fn fit(rect: Rect, cam: &ndfscope_core::render::Perspective) -> Rect {
    let aspect = cam.width as f32 / cam.height as f32;
    let size = if rect.width() / rect.height() > aspect {
        vec2(rect.height() * aspect, rect.height())
    } else {
        vec2(rect.width(), rect.width() / aspect)
    };
    Rect::from_center_size(rect.center(), size)
}
