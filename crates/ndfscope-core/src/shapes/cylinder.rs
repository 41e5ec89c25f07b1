//! The open cylinder of radius R and height h_c about the z axis, |z| <= h_c / 2
//! (MATH.md, "Curved surfaces and geometric specular antialiasing": "Shapes",
//! "Intersection").
//!
//! Mapping: phi = 2 pi u, p = (R cos phi, R sin phi, h_c (v - 1/2)),
//! N = (cos phi, sin phi, 0) (outward); the inverse takes u = atan2(y, x) / (2 pi) in
//! [0, 1) and v = z / h_c + 1/2. Frame: T = (-sin phi, cos phi, 0) = dp/du / (2 pi R),
//! B = N x T = (0, 0, 1) = dp/dv / h_c. dN/du = dp/du / R, dN/dv = 0.
//!
//! Intersection: with (x, y) alone, a = d.x^2 + d.y^2, b = o.x d.x + o.y d.y,
//! q0 = o.x^2 + o.y^2 - R^2, a miss if a = 0 (a ray along the axis) or b^2 < a q0, the
//! stable roots q / a and q0 / q, q = -(b + sign(b) sqrt(b^2 - a q0)), each counted
//! where |z| <= h_c / 2. The discriminant is computed as a R^2 - (o.x d.y - o.y d.x)^2,
//! the same number (Lagrange's identity in 2D) without the cancellation of b^2 against
//! a q0. The lower root is the outside (N.d = -sqrt(disc) / R), the upper the inside:
//! where the first counted root is the upper one (a ray in through an open end) or the
//! ray is tangent, the hit is culled.
//!
//! Choice: the texels are square (n_v = n_u h_c / (2 pi R) times W / H).

use std::f32::consts::TAU;

use glam::Vec3;

use super::{Intersection, Shape, ShapeInfo, SurfacePoint, stable_roots, turn_of};

pub static INFO: ShapeInfo = ShapeInfo {
    id: "cylinder",
    name: "Cylinder",
    about: "an open cylinder of radius R and height h_c, u round the z axis (n_u tiles), v up it; its inside is culled",
    intersect,
    position,
    surface,
    uv,
    default_tiles_v,
    near_pole,
    wgsl: include_str!("cylinder.wgsl"),
};

fn intersect(s: &Shape, o: Vec3, d: Vec3) -> Intersection {
    let r = s.radius;
    let a = d.x * d.x + d.y * d.y;
    if a == 0.0 {
        return Intersection::Miss;
    }
    let b = o.x * d.x + o.y * d.y;
    let q0 = o.x * o.x + o.y * o.y - r * r;
    let c = o.x * d.y - o.y * d.x;
    let disc = a * r * r - c * c;
    if disc < 0.0 {
        return Intersection::Miss;
    }
    let Some((lo, hi)) = stable_roots(a, b, q0, disc) else {
        return Intersection::Miss;
    };
    let on = |t: f32| t > 0.0 && (o.z + t * d.z).abs() <= 0.5 * s.height;
    if on(lo) {
        if disc > 0.0 {
            Intersection::Hit(lo)
        } else {
            Intersection::Culled
        }
    } else if on(hi) {
        Intersection::Culled
    } else {
        Intersection::Miss
    }
}

fn position(s: &Shape, u: f32, v: f32) -> Vec3 {
    let (sp, cp) = (TAU * u).sin_cos();
    Vec3::new(s.radius * cp, s.radius * sp, s.height * (v - 0.5))
}

fn surface(s: &Shape, u: f32, v: f32) -> SurfacePoint {
    let (sp, cp) = (TAU * u).sin_cos();
    let t = Vec3::new(-sp, cp, 0.0);
    let dpdu = (TAU * s.radius) * t;
    SurfacePoint {
        p: position(s, u, v),
        u,
        v,
        t,
        b: Vec3::Z,
        n: Vec3::new(cp, sp, 0.0),
        dpdu,
        dpdv: Vec3::new(0.0, 0.0, s.height),
        dndu: TAU * t,
        dndv: Vec3::ZERO,
    }
}

fn uv(s: &Shape, p: Vec3) -> (f32, f32) {
    (turn_of(p.y, p.x), p.z / s.height + 0.5)
}

fn default_tiles_v(s: &Shape, aspect: f32) -> f32 {
    s.tiles_u as f32 * s.height / (TAU * s.radius) * aspect
}

fn near_pole(_: &Shape, _u: f32, _v: f32, _delta: f32) -> bool {
    false
}
