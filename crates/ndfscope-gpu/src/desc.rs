//! What a pane draws: the description the app and the tests hand to
//! [`GpuRenderer::render`](crate::GpuRenderer::render). Panes only describe; the
//! renderers own the resources.

use ndfscope_core::parallax::offset::ParallaxSettings;
use ndfscope_core::render::curved::ShapeView;
use ndfscope_core::{lobes::Shading, render::Perspective};

/// What a pane shows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PaneSource {
    /// A method, by `MethodInfo::id` (its pyramid must have been given to `set_bake`).
    Method(&'static str),
    /// The ground truth (exact in the texel-aligned view, supersampled in perspective).
    GroundTruth,
}

/// How the pane looks at the surface.
#[derive(Clone, Debug, PartialEq)]
pub enum View {
    /// One level-`level` texel per `zoom` screen pixels; `center` is in level-0 texel
    /// coordinates at the pane centre.
    TexelAligned {
        level: usize,
        center: glam::Vec2,
        zoom: f32,
    },
    /// [`View::TexelAligned`] with level-k texel T read where parallax method
    /// `parallax.method` reads it (`measure::parallax_methods::method_at` at
    /// `ParallaxPoints`' uv'), from the heights of
    /// [`GpuRenderer::set_heights`](crate::GpuRenderer::set_heights). A method pane lit
    /// by [`Light::Direction`] only; `none` is today's `TexelAligned` pane itself;
    /// smith-slope reads the slope moments of
    /// [`GpuRenderer::set_slope_moments`](crate::GpuRenderer::set_slope_moments),
    /// horizon-mask the weights of
    /// [`GpuRenderer::set_horizon_mask`](crate::GpuRenderer::set_horizon_mask); what the
    /// GPU does not draw (a ground-truth pane, shadows), [`PaneDesc::check`] names.
    TexelAlignedParallax {
        level: usize,
        center: glam::Vec2,
        zoom: f32,
        parallax: Parallax,
    },
    /// The tiled plane through a pinhole camera (its size is replaced by the pane's).
    Perspective(Perspective),
    /// The map on a shape through the view's camera (its size replaced by the pane's), as
    /// `render::curved::method_on_shape` draws it: each pixel's centre ray cast at the
    /// shape, the kernel from the differential rays on the tangent plane there, the
    /// light and the viewer in the frame at the hit. With `gsaa`, a geometric specular
    /// AA rule's id ("gsaa-filament", ...), the method's GGX lobes are widened by it from
    /// the view's dN/dx and dN/dy, as `measure::curved::widened_image` draws them.
    /// Method panes lit by [`Light::Direction`] only (shadows and environments are the
    /// plane's, as on the CPU), no ground truth (the curved references are the CPU's,
    /// `measure::curved`); what else is refused, [`PaneDesc::check`] says. On the plane
    /// without a rule it is `Perspective(view.cam)`, today's pane (the plane's tile is
    /// the camera's, as `ShapeView::plane` makes it).
    Shape {
        view: ShapeView,
        gsaa: Option<&'static str>,
    },
}

impl View {
    /// The perspective camera of a perspective or shape view.
    pub fn camera(&self) -> Option<Perspective> {
        match self {
            View::TexelAligned { .. } | View::TexelAlignedParallax { .. } => None,
            View::Perspective(c) => Some(*c),
            View::Shape { view, .. } => Some(view.cam),
        }
    }

    /// The view as the renderer draws it: a shape view of the plane is the perspective
    /// view of its camera; a texel-aligned view with a parallax method that reads the
    /// base point unmasked (`none`) is today's texel-aligned view.
    pub(crate) fn resolved(&self) -> View {
        match self {
            View::TexelAlignedParallax {
                level,
                center,
                zoom,
                parallax,
            } if parallax.reads_the_base_point() => View::TexelAligned {
                level: *level,
                center: *center,
                zoom: *zoom,
            },
            View::Shape { view, gsaa: None } if view.shape.is_plane() => {
                View::Perspective(view.cam)
            }
            other => other.clone(),
        }
    }
}

/// A parallax method's read of a texel-aligned pane (MATH.md, "Parallax and masking
/// towards the viewer", "The methods"): the method by its id in
/// `parallax::methods::PARALLAX_METHODS`, and pom's step counts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Parallax {
    pub method: &'static str,
    pub settings: ParallaxSettings,
}

impl Parallax {
    /// Parallax method `method` with the default settings.
    pub fn new(method: &'static str) -> Parallax {
        Parallax {
            method,
            settings: ParallaxSettings::default(),
        }
    }

    /// Whether the method reads the base point unmasked (`none`): the pane is today's.
    pub(crate) fn reads_the_base_point(&self) -> bool {
        crate::parallax::kind_of_id(self.method) == Ok(crate::parallax::KIND_NONE)
    }
}

/// How the pane is lit: as [`Prepared`](ndfscope_core::render::Prepared) says on the
/// CPU (its `shadowing` and `environment`), with the data uploaded to the renderer
/// beforehand. A pane whose data is not there is not drawn (black, `render_radiance`
/// false).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Light {
    /// The shading's light, unshadowed.
    #[default]
    Direction,
    /// The shading's light with shadows (`render::shadowed`): the ground truth shades
    /// each level-0 texel with its true visibility V_x
    /// ([`GpuRenderer::set_shadows`](crate::GpuRenderer::set_shadows)); a method's pane
    /// multiplies its shading by visibility method `vis`'s V^, at level k in the
    /// texel-aligned view, at the method's own taps in the perspective view: evaluated
    /// there by a horizon-map method's own WGSL for the pane's light from its stored
    /// values ([`GpuRenderer::set_vis_store`](crate::GpuRenderer::set_vis_store)), else
    /// read from its V^ pyramid for one light
    /// ([`GpuRenderer::set_visibility`](crate::GpuRenderer::set_visibility)).
    Shadowed { vis: &'static str },
    /// The environment of
    /// [`GpuRenderer::set_environment`](crate::GpuRenderer::set_environment) instead of
    /// the shading's light (`Prepared::lit_by`): the ground truth sums each texel's
    /// shading over the environment's texels, a method reads it its own way
    /// (`Texel::env_radiance`, as its `EnvRead` declares).
    Environment,
}

/// What colours the pane shows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Display {
    /// Tone-mapped radiance (`color::tonemap`).
    Radiance,
    /// `color::diverging` of the channel mean of (this - pane `reference`) / `scale`.
    ErrorAgainst { reference: usize, scale: f32 },
}

/// Everything one pane draws.
#[derive(Clone, Debug, PartialEq)]
pub struct PaneDesc {
    pub source: PaneSource,
    pub view: View,
    pub shading: Shading,
    /// Samples per pixel of the supersampled ground truth.
    pub spp: u32,
    pub seed: u32,
    pub exposure: f32,
    pub display: Display,
    pub width: u32,
    pub height: u32,
    /// How the pane is lit.
    pub light: Light,
}

impl PaneDesc {
    /// Whether the renderer draws this pane as the CPU does: an error naming the
    /// problem for a combination neither draws (a shape view other than today's plane
    /// with shadows, under an environment, or showing the ground truth; a shape's bad
    /// settings or one not in `SHAPES`), or that the GPU does not draw (a geometric AA
    /// rule not in `GSAA_RULES`, under Blinn-Phong, on a method whose WGSL gives no
    /// GGX lobes, or gsaa-godot, below). The renderer draws nothing for such a pane
    /// (`render_radiance` false, the pane black), and never panics on one.
    ///
    /// gsaa-godot differentiates the method's own shading normal between neighbouring
    /// pixels (S_n): a fragment shader's dFdx, which the panes' compute passes do not
    /// have (and a 2x2 quad's difference is not the CPU's one-pixel difference either);
    /// the neighbours' whole kernels would have to be evaluated again. It is the CPU's
    /// only (`measure::curved`).
    ///
    /// A [`View::TexelAlignedParallax`] pane is drawn for a method under the shading's
    /// light from above the plane, with a parallax method whose point pane_parallax.wgsl
    /// computes and which masks nothing, or a masking method (smith-slope, horizon-mask)
    /// at the base point (src/parallax.rs derives the branch from the list's `point` and
    /// `mask`); an unknown id, the ground truth (GT* is the CPU's), shadows and
    /// environments are refused, named. (A smith-slope pane also needs
    /// `GpuRenderer::set_slope_moments`, a horizon-mask pane
    /// `GpuRenderer::set_horizon_mask` for its own view, else it is not drawn.)
    pub fn check(&self) -> Result<(), String> {
        if let View::TexelAlignedParallax { parallax, .. } = self.view.resolved() {
            return crate::parallax::check(&parallax, self);
        }
        let View::Shape { view: v, gsaa } = self.view.resolved() else {
            return Ok(());
        };
        // (Only a rule brings the plane here.)
        let name = if v.shape.is_plane() {
            "plane with a geometric AA rule"
        } else {
            v.shape.info.name
        };
        if let Some(id) = gsaa {
            check_gsaa(id, self)?;
        }
        v.validate().map_err(|e| e.to_string())?;
        if v.shape.info.wgsl.is_empty() {
            return Err(format!("the {name} has no WGSL: the GPU does not draw it"));
        }
        if crate::uniforms::shape_index(&v.shape).is_none() {
            return Err(format!(
                "the shape {} is not in ndfscope_core::shapes::SHAPES",
                v.shape.info.id
            ));
        }
        match (self.source, self.light) {
            (PaneSource::GroundTruth, _) => Err(format!(
                "the ground truth on the {name} is the CPU's (measure::curved); the GPU draws it on the plane only"
            )),
            (_, Light::Shadowed { .. }) => {
                Err(format!("shadows are on the plane only, not on the {name}"))
            }
            (_, Light::Environment) => Err(format!(
                "environment light is on the plane only, not on the {name}"
            )),
            (PaneSource::Method(_), Light::Direction) => Ok(()),
        }
    }
}

/// A geometric AA rule `id` on pane `d` (a method pane on a shape).
fn check_gsaa(id: &str, d: &PaneDesc) -> Result<(), String> {
    use ndfscope_core::rules::gsaa::{GSAA_RULES, gsaa_by_id};
    if gsaa_by_id(id).is_none() {
        let ids: Vec<_> = GSAA_RULES.iter().map(|r| r.id).collect();
        return Err(format!(
            "unknown geometric AA rule '{id}' ({})",
            ids.join(", ")
        ));
    }
    if id == "gsaa-godot" {
        return Err(
            "gsaa-godot differentiates the method's shading normal between neighbouring pixels, which the GPU's compute panes do not have (no dpdx): it is the CPU's only (measure::curved)"
                .into(),
        );
    }
    if d.shading.lobe != ndfscope_core::lobes::Lobe::Ggx {
        return Err(format!(
            "{id} widens GGX lobes: the shading's lobe is not GGX"
        ));
    }
    if let PaneSource::Method(m) = d.source {
        let info = ndfscope_core::methods::METHODS
            .iter()
            .find(|e| e.id() == m)
            .map(|e| e.info);
        if info.is_some_and(|i| !crate::shaders::has_lobes(i)) {
            return Err(format!(
                "{id} widens a method's GGX lobes: {m}'s WGSL gives none (method_lobe)"
            ));
        }
    }
    Ok(())
}
