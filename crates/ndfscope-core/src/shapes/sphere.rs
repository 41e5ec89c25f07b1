//! The sphere of radius R about the origin (MATH.md, "Curved surfaces and geometric
//! specular antialiasing": "Shapes", "Intersection", "Poles").
//!
//! Mapping: phi = 2 pi u, theta = pi (v - 1/2) (v = 0 the south pole, 1 the north),
//! p = R (cos theta cos phi, cos theta sin phi, sin theta), N = p / R; the inverse takes
//! u = atan2(y, x) / (2 pi) in [0, 1) and theta = atan2(z, sqrt(x^2 + y^2)).
//! Frame: T = (-sin phi, cos phi, 0) from its formula, so that it stays a unit vector at
//! the poles, where dp/du = 2 pi R cos theta T vanishes (there uv gives u = 0, and the
//! frame twists once round each pole: `near_pole` finds those points);
//! B = N x T = (-sin theta cos phi, -sin theta sin phi, cos theta) = dp/dv / (pi R),
//! northwards. dN/du = dp/du / R, dN/dv = dp/dv / R.
//!
//! Intersection: b = d.o, q0 = |o|^2 - R^2 and the stable roots q, q0 / q,
//! q = -(b + sign(b) sqrt(b^2 - q0)). The discriminant is computed as R^2 - |o x d|^2,
//! equal to b^2 - q0 for a unit d (Lagrange's identity) but without b^2 - |o|^2's
//! cancellation of two numbers of the size |o|^2 (about 4 times less rounding with the
//! eye at 5 R). The lower root is the front face (N.d = -sqrt(disc) / R there), the upper
//! one the back face: a first root that is the upper one (the eye inside) or a tangent
//! ray (N.d = 0) is culled.
//!
//! Choices: cos theta is clamped at 0, so that at v = 0 and 1 the f32 cos(+-pi/2)
//! (-4e-8) does not put the pole on the far side of the axis; the texels are square at
//! the equator (n_v = n_u / 2 times W / H).

use std::f32::consts::{PI, TAU};

use glam::Vec3;

use super::{Intersection, Shape, ShapeInfo, SurfacePoint, stable_roots, turn_of};

pub static INFO: ShapeInfo = ShapeInfo {
    id: "sphere",
    name: "Sphere",
    about: "a sphere of radius R, u round the z axis (n_u tiles), v from the south pole to the north",
    intersect,
    position,
    surface,
    uv,
    default_tiles_v,
    near_pole,
    wgsl: include_str!("sphere.wgsl"),
};

fn intersect(s: &Shape, o: Vec3, d: Vec3) -> Intersection {
    let r2 = s.radius * s.radius;
    let b = d.dot(o);
    let q0 = o.length_squared() - r2;
    let disc = r2 - o.cross(d).length_squared();
    if disc < 0.0 {
        return Intersection::Miss;
    }
    match stable_roots(1.0, b, q0, disc) {
        Some((lo, _)) if lo > 0.0 => {
            if disc > 0.0 {
                Intersection::Hit(lo)
            } else {
                Intersection::Culled
            }
        }
        Some((_, hi)) if hi > 0.0 => Intersection::Culled,
        _ => Intersection::Miss,
    }
}

/// (sin phi, cos phi, sin theta, cos theta).
#[inline]
fn angles(u: f32, v: f32) -> (f32, f32, f32, f32) {
    let (sp, cp) = (TAU * u).sin_cos();
    let (st, ct) = (PI * (v - 0.5)).sin_cos();
    (sp, cp, st, ct.max(0.0))
}

fn position(s: &Shape, u: f32, v: f32) -> Vec3 {
    let (sp, cp, st, ct) = angles(u, v);
    s.radius * Vec3::new(ct * cp, ct * sp, st)
}

fn surface(s: &Shape, u: f32, v: f32) -> SurfacePoint {
    let (sp, cp, st, ct) = angles(u, v);
    let r = s.radius;
    let n = Vec3::new(ct * cp, ct * sp, st);
    let t = Vec3::new(-sp, cp, 0.0);
    let b = Vec3::new(-st * cp, -st * sp, ct);
    let dpdu = (TAU * r * ct) * t;
    let dpdv = (PI * r) * b;
    SurfacePoint {
        p: r * n,
        u,
        v,
        t,
        b,
        n,
        dpdu,
        dpdv,
        dndu: dpdu / r,
        dndv: dpdv / r,
    }
}

fn uv(_: &Shape, p: Vec3) -> (f32, f32) {
    let theta = p.z.atan2(p.x.hypot(p.y));
    (turn_of(p.y, p.x), (theta / PI + 0.5).clamp(0.0, 1.0))
}

fn default_tiles_v(s: &Shape, aspect: f32) -> f32 {
    s.tiles_u as f32 / 2.0 * aspect
}

fn near_pole(_: &Shape, _u: f32, v: f32, delta: f32) -> bool {
    (PI * (v - 0.5)).sin().abs() > delta.cos()
}
