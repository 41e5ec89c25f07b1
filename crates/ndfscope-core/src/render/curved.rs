//! The perspective view of a map on a shape (MATH.md, "Curved surfaces and geometric
//! specular antialiasing"): the camera of [`Perspective`] looks at the shape's centre,
//! each pixel's centre ray meets the shape at x_c with its frame (T, B, N), and the rays
//! through the centres one pixel right and one pixel down meet the tangent plane at x_c
//! (pbrt-v4's `SurfaceInteraction::ComputeDifferentials`): dp/dx, dp/dy, and through
//! (A^T A)^-1 A^T, A = [dp/du dp/dv], the (u, v) derivatives, hence the plane's one-pixel
//! differences in level-0 texels, (W n_u du/dx, -H n_v dv/dx). The level, the anisotropic
//! probes and EWA follow the plane's rules from there ([`kernel_taps`]), and the light and
//! the viewer, taken into the frame at x_c, go to the method, which evaluates as on the
//! plane. The frame's turn over the pixel is what the method does not see: the geometric
//! part, whose normal derivative dN/dx = dN/du du/dx + dN/dv dv/dx is kept for the
//! geometric specular AA rules ([`crate::rules::gsaa`]).
//!
//! On the plane every value here is today's: the tangent plane is the plane, the frame is
//! the world's, and tests hold the kernel and the render to [`crate::render::cpu`].
//! Shadows and environment light stay on the plane ([`ShapeView::check_lighting`]).

use glam::{Vec2, Vec3};
use rayon::prelude::*;

use crate::methods::Baked;
use crate::planes::Planes;
use crate::render::cpu::{kernel_taps, radiance_at_taps};
use crate::render::{Perspective, Prepared, Tap};
use crate::shapes::mesh::{Mesh, MeshSurface};
use crate::shapes::{Intersection, Shape, SurfacePoint};
use crate::{Error, Result, lobes::Shading};

/// How the rules' normal derivative dN/dx is taken.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum NormalDerivative {
    /// dN/du du/dx + dN/dv dv/dx from the shape's analytic dN (the default: exact to
    /// first order, as the engines' ddx approximates it).
    #[default]
    Analytic,
    /// N at the right (lower) neighbour's centre hit minus N here, as a GPU's ddx takes
    /// it (fine derivatives); the backward difference where that neighbour's ray misses,
    /// and the analytic one where both do.
    PixelDifference,
}

impl NormalDerivative {
    pub const ALL: [NormalDerivative; 2] = [
        NormalDerivative::Analytic,
        NormalDerivative::PixelDifference,
    ];

    pub fn name(self) -> &'static str {
        match self {
            NormalDerivative::Analytic => "analytic",
            NormalDerivative::PixelDifference => "pixel-difference",
        }
    }
}

crate::parse::named_enum_parse!(NormalDerivative, "normal derivative");

/// The default delta_pole, degrees: a pixel with a hit this close to a pole of the
/// sphere is an edge pixel.
pub const POLE_DEG: f32 = 2.0;

/// A camera looking at a shape.
#[derive(Clone, Debug, PartialEq)]
pub struct ShapeView {
    pub shape: Shape,
    /// The camera: its target is the shape's centre (the origin) on a shape that is not
    /// the plane; its `tile` is the plane's.
    pub cam: Perspective,
    /// delta_pole, degrees.
    pub pole_deg: f32,
    pub dn: NormalDerivative,
}

/// Why a pixel is left out of the figures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Edge {
    /// A sample's ray misses the shape or meets a back face.
    Miss,
    /// A differential ray misses the tangent plane (the plane's horizon).
    Differential,
    /// A sample's hit is farther from the centre's first-order prediction than
    /// |dp/dx| + |dp/dy|: another sheet behind a silhouette, or a footprint the tangent
    /// plane no longer describes.
    Sheet,
    /// A hit within delta_pole of a pole.
    Pole,
}

impl Edge {
    pub const ALL: [Edge; 4] = [Edge::Miss, Edge::Differential, Edge::Sheet, Edge::Pole];

    pub fn name(self) -> &'static str {
        match self {
            Edge::Miss => "miss",
            Edge::Differential => "differential",
            Edge::Sheet => "sheet",
            Edge::Pole => "pole",
        }
    }
}

/// The centre of one pixel on the shape.
#[derive(Clone, Copy, Debug)]
pub struct CurvedPixel {
    /// The centre ray's hit x_c and its frame.
    pub centre: SurfacePoint,
    /// Level-0 texel coordinates of x_c (continuous, not wrapped).
    pub texel: Vec2,
    /// Unit direction from x_c to the eye (world).
    pub to_eye: Vec3,
    /// dp/dx and dp/dy on the tangent plane (zero where a differential fails).
    pub dpdx: Vec3,
    pub dpdy: Vec3,
    /// The one-pixel differences in level-0 texels (infinite where a differential
    /// fails: one probe at the pyramid's top).
    pub dx: Vec2,
    pub dy: Vec2,
    /// dN/dx and dN/dy (world), as the view's [`NormalDerivative`] takes them.
    pub dndx: Vec3,
    pub dndy: Vec3,
    /// Both differential rays met the tangent plane.
    pub bounded: bool,
    /// x_c lies within delta_pole of a pole.
    pub pole: bool,
}

/// The camera's eye and frame, as [`Perspective::frame`].
pub type Frame = (Vec3, Vec3, Vec3, Vec3);

impl ShapeView {
    /// The plane of `cam` (its tile): today's view.
    pub fn plane(cam: Perspective) -> ShapeView {
        ShapeView {
            shape: Shape::plane(cam.tile),
            cam,
            pole_deg: POLE_DEG,
            dn: NormalDerivative::Analytic,
        }
    }

    pub fn validate(&self) -> Result<()> {
        self.cam.validate()?;
        self.shape.validate()?;
        if !(self.pole_deg >= 0.0 && self.pole_deg < 90.0) {
            return Err(Error::invalid(format!(
                "bad pole margin {} degrees (0..90)",
                self.pole_deg
            )));
        }
        Ok(())
    }

    /// Shadows and environment light are on the plane only (MATH.md).
    pub fn check_lighting(&self, p: &Prepared) -> Result<()> {
        if self.shape.is_plane() {
            return Ok(());
        }
        if p.shadowing.is_some() {
            return Err(Error::invalid(format!(
                "shadows are on the plane only, not on the {}",
                self.shape.info.name
            )));
        }
        if p.environment.is_some() {
            return Err(Error::invalid(format!(
                "environment light is on the plane only, not on the {}",
                self.shape.info.name
            )));
        }
        Ok(())
    }

    pub fn frame(&self) -> Frame {
        self.cam.frame()
    }

    /// The ray through image point (px, py): its origin (the eye) and unit direction.
    #[inline]
    pub fn ray(&self, f: &Frame, px: f32, py: f32) -> (Vec3, Vec3) {
        (f.0, self.cam.ray_dir(f.1, f.2, f.3, px, py))
    }

    /// The ray's first front-face hit: the point (o + d t, as the plane's hit computes
    /// it) and the surface there (on a mesh, the surface of the triangle it met).
    #[inline]
    pub fn trace(&self, o: Vec3, d: Vec3) -> Option<(Vec3, SurfacePoint)> {
        if let Some(m) = &self.shape.mesh {
            return self.trace_mesh(m, o, d).map(|(x, s)| (x, s.point));
        }
        match self.shape.intersect(o, d) {
            Intersection::Hit(t) => {
                let x = o + d * t;
                Some((x, self.shape.surface_at(x)))
            }
            Intersection::Miss | Intersection::Culled => None,
        }
    }

    /// A mesh's first front-face hit and its surface (MATH.md: "mesh (glTF 2.0)").
    #[inline]
    fn trace_mesh(&self, m: &Mesh, o: Vec3, d: Vec3) -> Option<(Vec3, MeshSurface)> {
        let h = m.intersect(o, d).hit()?;
        let s = m.surface(&h);
        Some((o + d * h.t, s))
    }

    /// Whether (u, v) lies within delta_pole of a pole.
    #[inline]
    pub fn near_pole(&self, sp: &SurfacePoint) -> bool {
        (self.shape.info.near_pole)(&self.shape, sp.u, sp.v, self.pole_deg.to_radians())
    }

    /// Pixel centre (px, py)'s hit and its differentials on a map of `mw` x `mh`; None
    /// where the centre ray misses.
    pub fn pixel(
        &self,
        f: &Frame,
        (mw, mh): (usize, usize),
        px: f32,
        py: f32,
    ) -> Option<CurvedPixel> {
        let (o, d) = self.ray(f, px, py);
        if let Some(m) = &self.shape.mesh {
            return self.mesh_pixel(m, f, (mw, mh), (px, py), (o, d));
        }
        let (xc, c) = self.trace(o, d)?;
        let texel = self.shape.texel(c.u, c.v, mw, mh);
        let to_eye = (o - xc).normalize();
        let per_uv = self.shape.texels_per_uv(mw, mh);
        // (du, dv) of a tangent-plane offset: (A^T A)^-1 A^T w.
        let (a, b) = (c.dpdu, c.dpdv);
        let (aa, ab, bb) = (a.dot(a), a.dot(b), b.dot(b));
        let det = aa * bb - ab * ab;
        let solve = |w: Vec3| {
            let (ra, rb) = (a.dot(w), b.dot(w));
            Vec2::new(bb * ra - ab * rb, aa * rb - ab * ra) / det
        };
        let differential = |qx: f32, qy: f32| -> Option<(Vec3, Vec2)> {
            let (o2, d2) = self.ray(f, qx, qy);
            let nd = c.n.dot(d2);
            if !(nd < 0.0) || !(det > 0.0) {
                return None;
            }
            let t = c.n.dot(xc - o2) / nd;
            if !(t > 0.0 && t.is_finite()) {
                return None;
            }
            let dp = o2 + d2 * t - xc;
            Some((dp, solve(dp)))
        };
        let rx = differential(px + 1.0, py);
        let ry = differential(px, py + 1.0);
        let bounded = rx.is_some() && ry.is_some();
        let inf = Vec2::splat(f32::INFINITY);
        let (dpdx, duvx) = rx.unwrap_or((Vec3::ZERO, Vec2::ZERO));
        let (dpdy, duvy) = ry.unwrap_or((Vec3::ZERO, Vec2::ZERO));
        let (dx, dy) = if self.shape.is_plane() {
            // Today's differences: the neighbours' hits on the plane (equal to the
            // tangent plane's to rounding; kept so that the plane is bit for bit today's).
            let hit = |qx: f32, qy: f32| {
                self.cam
                    .hit_with(f.0, f.1, f.2, f.3, qx, qy, mw, mh)
                    .map(|h| h.texel - texel)
                    .unwrap_or(inf)
            };
            (hit(px + 1.0, py), hit(px, py + 1.0))
        } else {
            (
                rx.map_or(inf, |(_, uv)| uv * per_uv),
                ry.map_or(inf, |(_, uv)| uv * per_uv),
            )
        };
        let analytic = |uv: Vec2| c.dndu * uv.x + c.dndv * uv.y;
        let (dndx, dndy) =
            self.normal_derivative(f, &c, (px, py), (analytic(duvx), analytic(duvy)));
        Some(CurvedPixel {
            centre: c,
            texel,
            to_eye,
            dpdx,
            dpdy,
            dx,
            dy,
            dndx,
            dndy,
            bounded,
            pole: self.near_pole(&c),
        })
    }

    /// dN/dx and dN/dy as the view's [`NormalDerivative`] takes them, `analytic` the
    /// first-order ones.
    fn normal_derivative(
        &self,
        f: &Frame,
        c: &SurfacePoint,
        (px, py): (f32, f32),
        analytic: (Vec3, Vec3),
    ) -> (Vec3, Vec3) {
        if self.dn != NormalDerivative::PixelDifference {
            return analytic;
        }
        let n_at = |qx: f32, qy: f32| {
            let (o2, d2) = self.ray(f, qx, qy);
            self.trace(o2, d2).map(|(_, s)| s.n)
        };
        let diff = |fwd: Option<Vec3>, back: Option<Vec3>, fallback: Vec3| match (fwd, back) {
            (Some(n), _) => n - c.n,
            (None, Some(n)) => c.n - n,
            (None, None) => fallback,
        };
        (
            diff(n_at(px + 1.0, py), n_at(px - 1.0, py), analytic.0),
            diff(n_at(px, py + 1.0), n_at(px, py - 1.0), analytic.1),
        )
    }

    /// [`ShapeView::pixel`] on a mesh (MATH.md): the differential rays meet the plane of
    /// the triangle the centre ray hit (its own normal), and the barycentrics of those
    /// points give db/dx, hence dtc/dx (the texels (W dtc.x/dx, H dtc.y/dx)) and dN/dx.
    fn mesh_pixel(
        &self,
        m: &Mesh,
        f: &Frame,
        (mw, mh): (usize, usize),
        (px, py): (f32, f32),
        (o, d): (Vec3, Vec3),
    ) -> Option<CurvedPixel> {
        let (xc, ms) = self.trace_mesh(m, o, d)?;
        let c = ms.point;
        let per_uv = self.shape.texels_per_uv(mw, mh);
        let differential = |qx: f32, qy: f32| -> Option<(Vec3, Vec2, Vec3)> {
            let (o2, d2) = self.ray(f, qx, qy);
            let q = ms.plane_hit(o2, d2)?;
            let (_, dtc, dn) = ms.differentials(q);
            Some((q - c.p, dtc * per_uv, dn))
        };
        let rx = differential(px + 1.0, py);
        let ry = differential(px, py + 1.0);
        let inf = Vec2::splat(f32::INFINITY);
        let (dpdx, dx, ndx) = rx.unwrap_or((Vec3::ZERO, inf, Vec3::ZERO));
        let (dpdy, dy, ndy) = ry.unwrap_or((Vec3::ZERO, inf, Vec3::ZERO));
        let (dndx, dndy) = self.normal_derivative(f, &c, (px, py), (ndx, ndy));
        Some(CurvedPixel {
            centre: c,
            texel: self.shape.texel(c.u, c.v, mw, mh),
            to_eye: (o - xc).normalize(),
            dpdx,
            dpdy,
            dx,
            dy,
            dndx,
            dndy,
            bounded: rx.is_some() && ry.is_some(),
            pole: false,
        })
    }

    /// The kernel the methods read at pixel centre (px, py) (the camera's lookup and
    /// anisotropy) with the pixel's centre; None where the centre ray misses.
    pub fn kernel(
        &self,
        f: &Frame,
        (mw, mh, levels): (usize, usize, usize),
        px: f32,
        py: f32,
    ) -> Option<(CurvedPixel, Vec<Tap>)> {
        let c = self.pixel(f, (mw, mh), px, py)?;
        let mut taps = Vec::new();
        kernel_taps(
            self.cam.lookup,
            (mw, mh, levels),
            c.texel,
            c.dx,
            c.dy,
            self.cam.aniso,
            &mut taps,
        );
        Some((c, taps))
    }
}

/// One method on the shape: its radiance through each pixel's kernel, with the light and
/// the viewer in the frame at the pixel's centre; black where the centre ray misses.
pub fn method_on_shape(p: &Prepared, baked: &Baked, s: &Shading, view: &ShapeView) -> Planes {
    per_pixel(
        view,
        (p.map.width, p.map.height, baked.level_count()),
        |c, taps| {
            let eval = baked.method.evaluator(s.alpha);
            let mut par = vec![0.0f32; baked.channels()];
            let mut acc = vec![0.0f32; baked.channels()];
            let (l, v) = (c.centre.to_local(s.l()), c.centre.to_local(c.to_eye));
            let out = radiance_at_taps(
                p,
                baked,
                eval.as_ref(),
                s,
                taps,
                (l, v),
                (&mut par, &mut acc),
            );
            match &p.shadowing {
                Some(sh) => out * sh.at_taps(taps),
                None => out,
            }
        },
    )
}

/// An RGB image of the view whose pixel is `f` of its centre and kernel (on a map of
/// `mw` x `mh` with `levels` levels); black where the centre ray misses.
pub fn per_pixel(
    view: &ShapeView,
    size: (usize, usize, usize),
    f: impl Fn(&CurvedPixel, &[Tap]) -> Vec3 + Sync,
) -> Planes {
    let cam = &view.cam;
    let frame = view.frame();
    let mut out = Planes::new(cam.width, cam.height, 3);
    out.data
        .par_chunks_mut(cam.width * 3)
        .enumerate()
        .for_each(|(py, row)| {
            for px in 0..cam.width {
                let (x, y) = (px as f32 + 0.5, py as f32 + 0.5);
                if let Some((c, taps)) = view.kernel(&frame, size, x, y) {
                    row[px * 3..px * 3 + 3].copy_from_slice(&f(&c, &taps).to_array());
                }
            }
        });
    out
}

#[cfg(test)]
#[path = "curved_tests.rs"]
mod tests;
