//! The plane z = 0 (MATH.md, "Curved surfaces and geometric specular antialiasing",
//! "Shapes"): today's view. p(u, v) = (L u, L v, 0), L the tile, so u = x / L and
//! v = y / L are not wrapped (the texel coordinates wrap); n_u = n_v = 1 whatever the
//! map's aspect, so that the texels are today's (W texels across a tile of L along x, H
//! along y). The frame is constant: T = (1, 0, 0), B = (0, 1, 0), N = (0, 0, 1), and N
//! does not turn.
//!
//! It is seen from above only, as `Perspective::hit_with` sees it: a ray from above
//! hits where d.z < -1e-6 (a shallower one misses, today's horizon), a ray from below
//! that would meet it meets its back face and is culled.

use glam::Vec3;

use super::{Intersection, Shape, ShapeInfo, SurfacePoint};

pub static INFO: ShapeInfo = ShapeInfo {
    id: "plane",
    name: "Plane",
    about: "the plane z = 0 seen from above, the map repeating every tile along x and y",
    intersect,
    position,
    surface,
    uv,
    default_tiles_v,
    near_pole,
    wgsl: include_str!("plane.wgsl"),
};

fn intersect(_: &Shape, o: Vec3, d: Vec3) -> Intersection {
    if o.z > 0.0 && d.z < -1e-6 {
        Intersection::Hit(-o.z / d.z)
    } else if o.z < 0.0 && d.z > 0.0 {
        // The root t = -o.z / d.z > 0 is there, but N.d = d.z > 0: a back face.
        Intersection::Culled
    } else {
        Intersection::Miss
    }
}

fn position(s: &Shape, u: f32, v: f32) -> Vec3 {
    Vec3::new(s.tile * u, s.tile * v, 0.0)
}

fn surface(s: &Shape, u: f32, v: f32) -> SurfacePoint {
    SurfacePoint {
        p: position(s, u, v),
        u,
        v,
        t: Vec3::X,
        b: Vec3::Y,
        n: Vec3::Z,
        dpdu: Vec3::new(s.tile, 0.0, 0.0),
        dpdv: Vec3::new(0.0, s.tile, 0.0),
        dndu: Vec3::ZERO,
        dndv: Vec3::ZERO,
    }
}

fn uv(s: &Shape, p: Vec3) -> (f32, f32) {
    (p.x / s.tile, p.y / s.tile)
}

/// 1 at every aspect: the plane's texels are today's, not made square.
fn default_tiles_v(_: &Shape, _aspect: f32) -> f32 {
    1.0
}

fn near_pole(_: &Shape, _u: f32, _v: f32, _delta: f32) -> bool {
    false
}
