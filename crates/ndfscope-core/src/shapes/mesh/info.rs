//! A glTF mesh as a shape ([`Shape::mesh`](crate::shapes::Shape::mesh)): not one of
//! [`SHAPES`](crate::shapes::SHAPES), since it needs a file; the CLI's `render --mesh`
//! and the app's View > Shape > Mesh... make it. Its intersection is the mesh's own
//! ([`Mesh::intersect`]); a texcoord names many points of a mesh (every tile, every
//! mirrored island), so there is no inverse map from a point to (u, v) and
//! [`ShapeView::trace`](crate::render::curved::ShapeView::trace) takes the surface of the
//! triangle the ray met ([`Mesh::surface`]). `position`, `surface` and `uv` are not
//! defined on a mesh: they give the origin, a flat frame and (0, 0), and nothing calls
//! them for a mesh (a test holds trace's path). The texel mapping is x = W tc.x,
//! y = H tc.y ([`Shape::texel`](crate::shapes::Shape::texel)). The GPU has no BVH
//! traversal: its `wgsl` is empty, which the GPU renderer refuses in words.

use glam::Vec3;

use crate::shapes::{Intersection, Shape, ShapeInfo, SurfacePoint};

pub static INFO: ShapeInfo = ShapeInfo {
    id: "mesh",
    name: "Mesh",
    about: "a glTF 2.0 mesh (its triangles in a BVH), the map by its first texture coordinates",
    intersect,
    position,
    surface,
    uv,
    default_tiles_v,
    near_pole,
    wgsl: "",
};

fn intersect(s: &Shape, o: Vec3, d: Vec3) -> Intersection {
    match &s.mesh {
        Some(m) => m.intersect(o, d).to_intersection(),
        None => Intersection::Miss,
    }
}

fn position(_: &Shape, _u: f32, _v: f32) -> Vec3 {
    Vec3::ZERO
}

fn surface(s: &Shape, u: f32, v: f32) -> SurfacePoint {
    SurfacePoint {
        p: position(s, u, v),
        u,
        v,
        t: Vec3::X,
        b: Vec3::Y,
        n: Vec3::Z,
        dpdu: Vec3::ZERO,
        dpdv: Vec3::ZERO,
        dndu: Vec3::ZERO,
        dndv: Vec3::ZERO,
    }
}

fn uv(_: &Shape, _p: Vec3) -> (f32, f32) {
    (0.0, 0.0)
}

/// A mesh's texcoords are the map's (one tile per unit of tc): 1.
fn default_tiles_v(_: &Shape, _aspect: f32) -> f32 {
    1.0
}

fn near_pole(_: &Shape, _u: f32, _v: f32, _delta: f32) -> bool {
    false
}
