//! The surfaces a map is put on (MATH.md, "Curved surfaces and geometric specular
//! antialiasing"): the plane, a sphere, a cylinder and a torus, each in its own file and
//! one line in [`SHAPES`]. A shape is centred at the origin (the camera's target), its
//! axis z, phi = 2 pi u; each gives its exact ray intersection, its (u, v) mapping and
//! its tangent frame with the frame's derivatives. Uses: error.

pub mod cylinder;
pub mod mesh;
pub mod plane;
pub mod sphere;
pub mod torus;

use glam::Vec3;

/// Every shape, in the order the CLI and the app list them.
pub const SHAPES: &[&ShapeInfo] = &[&plane::INFO, &sphere::INFO, &cylinder::INFO, &torus::INFO];

/// The shape of `id`.
pub fn shape_by_id(id: &str) -> Option<&'static ShapeInfo> {
    SHAPES.iter().copied().find(|s| s.id == id)
}

/// What a shape declares: its name and its geometry, as functions of its settings.
pub struct ShapeInfo {
    pub id: &'static str,
    pub name: &'static str,
    /// One line: what it is and how its uv wraps.
    pub about: &'static str,
    /// The first root t > 0 of the ray o + t d (d unit), its back faces culled.
    pub intersect: fn(&Shape, Vec3, Vec3) -> Intersection,
    /// p(u, v).
    pub position: fn(&Shape, f32, f32) -> Vec3,
    /// The surface at (u, v): the point, its frame and the frame's derivatives.
    pub surface: fn(&Shape, f32, f32) -> SurfacePoint,
    /// (u, v) of a point on the surface (the inverse of `position`).
    pub uv: fn(&Shape, Vec3) -> (f32, f32),
    /// n_v's default for square texels (W = H): sphere n_u / 2, cylinder
    /// n_u h_c / (2 pi R), torus max(1, round(n_u r / R)) (its aspect, W / H, applied by
    /// the shape: the torus's before rounding).
    pub default_tiles_v: fn(&Shape, f32) -> f32,
    /// Whether the point at (u, v) lies within `delta` radians of a pole (the sphere's,
    /// where the frame twists; false elsewhere).
    pub near_pole: fn(&Shape, f32, f32, f32) -> bool,
    /// Its WGSL, in the file beside its Rust file (`ID_intersect`, `ID_uv`,
    /// `ID_surface`, as [`SHAPES_COMMON_WGSL`] describes them): the GPU renderer's pane
    /// on the shape.
    pub wgsl: &'static str,
}

/// The WGSL every shape's own calls and the GPU renderer composes before them: the
/// settings and surface point structs, the stable quadratic, the turn.
pub const SHAPES_COMMON_WGSL: &str = include_str!("common.wgsl");

/// A shape with its settings. Lengths are world units; the plane reads `tile` alone, a
/// mesh its `mesh` alone.
#[derive(Clone)]
pub struct Shape {
    pub info: &'static ShapeInfo,
    /// The plane's tile L (world units per repetition of the map).
    pub tile: f32,
    /// Sphere and cylinder radius; the torus's major radius R.
    pub radius: f32,
    /// The cylinder's height h_c.
    pub height: f32,
    /// The torus's tube radius r (< R).
    pub tube: f32,
    /// n_u: tiles per revolution (an integer, so that the seam at u = 0 matches).
    pub tiles_u: u32,
    /// n_v; None: the shape's default for square texels.
    pub tiles_v: Option<f32>,
    /// The mesh of [`mesh::info::INFO`] (None on the analytic shapes).
    pub mesh: Option<std::sync::Arc<mesh::Mesh>>,
}

impl std::fmt::Debug for ShapeInfo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.id)
    }
}

/// The same shape (the same [`ShapeInfo`]) with the same settings.
impl PartialEq for Shape {
    fn eq(&self, o: &Shape) -> bool {
        std::ptr::eq(self.info, o.info)
            && self.tile == o.tile
            && self.radius == o.radius
            && self.height == o.height
            && self.tube == o.tube
            && self.tiles_u == o.tiles_u
            && self.tiles_v == o.tiles_v
            && match (&self.mesh, &o.mesh) {
                (None, None) => true,
                (Some(a), Some(b)) => std::sync::Arc::ptr_eq(a, b),
                _ => false,
            }
    }
}

impl std::fmt::Debug for Shape {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Shape")
            .field("id", &self.info.id)
            .field("tile", &self.tile)
            .field("radius", &self.radius)
            .field("height", &self.height)
            .field("tube", &self.tube)
            .field("tiles_u", &self.tiles_u)
            .field("tiles_v", &self.tiles_v)
            .field(
                "mesh",
                &self.mesh.as_ref().map(|m| m.path.display().to_string()),
            )
            .finish()
    }
}

/// A ray's meeting with a shape.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Intersection {
    /// The first root t > 0, a front face.
    Hit(f32),
    /// The first root is a back face (the open cylinder's inside): the ray misses.
    Culled,
    /// No root (or, on the torus, the march gave up: counted as a miss).
    Miss,
}

impl Intersection {
    pub fn t(self) -> Option<f32> {
        match self {
            Intersection::Hit(t) => Some(t),
            _ => None,
        }
    }
}

/// The surface at one (u, v).
#[derive(Clone, Copy, Debug)]
pub struct SurfacePoint {
    pub p: Vec3,
    pub u: f32,
    pub v: f32,
    /// T = normalize(dp/du) (the plane's (1, 0, 0)), N outward, B = N x T.
    pub t: Vec3,
    pub b: Vec3,
    pub n: Vec3,
    pub dpdu: Vec3,
    pub dpdv: Vec3,
    /// dN/du and dN/dv, analytic.
    pub dndu: Vec3,
    pub dndv: Vec3,
}

impl SurfacePoint {
    /// World vector `w` in this frame: (w.T, w.B, w.N).
    #[inline]
    pub fn to_local(&self, w: Vec3) -> Vec3 {
        Vec3::new(w.dot(self.t), w.dot(self.b), w.dot(self.n))
    }

    /// Tangent-space vector `n_t` in world: n_t.x T + n_t.y B + n_t.z N.
    #[inline]
    pub fn to_world(&self, n_t: Vec3) -> Vec3 {
        self.t * n_t.x + self.b * n_t.y + self.n * n_t.z
    }
}

impl Shape {
    /// The plane of tile `tile`: today's view.
    pub fn plane(tile: f32) -> Shape {
        Shape {
            info: &plane::INFO,
            tile,
            radius: 1.0,
            height: 2.0,
            tube: 0.4,
            tiles_u: 1,
            tiles_v: None,
            mesh: None,
        }
    }

    /// A mesh (glTF), as [`mesh::info`] describes it: the camera's target is the
    /// origin, so the mesh is usually [normalised](mesh::Mesh::normalise) first.
    pub fn mesh(m: std::sync::Arc<mesh::Mesh>) -> Shape {
        Shape {
            info: &mesh::info::INFO,
            tiles_u: 1,
            mesh: Some(m),
            ..Shape::plane(1.0)
        }
    }

    pub fn is_mesh(&self) -> bool {
        self.mesh.is_some()
    }

    /// `info` with the default settings (radius 1, cylinder height 2, torus 1 and 0.4,
    /// 4 tiles per revolution; the plane's tile 1).
    pub fn new(info: &'static ShapeInfo) -> Shape {
        Shape {
            info,
            tiles_u: if std::ptr::eq(info, &plane::INFO) {
                1
            } else {
                4
            },
            ..Shape::plane(1.0)
        }
    }

    pub fn is_plane(&self) -> bool {
        std::ptr::eq(self.info, &plane::INFO)
    }

    pub fn validate(&self) -> crate::Result<()> {
        let pos = |x: f32| x > 0.0 && x.is_finite();
        let ok = pos(self.tile)
            && pos(self.radius)
            && pos(self.height)
            && pos(self.tube)
            && (!std::ptr::eq(self.info, &torus::INFO) || self.tube < self.radius)
            && (1..=1024).contains(&self.tiles_u)
            && self.tiles_v.is_none_or(|v| pos(v) && v <= 1024.0)
            && (self.mesh.is_some() == std::ptr::eq(self.info, &mesh::info::INFO));
        if ok {
            Ok(())
        } else if std::ptr::eq(self.info, &mesh::info::INFO) != self.mesh.is_some() {
            Err(crate::Error::invalid(
                "a mesh shape needs its mesh, and only the mesh shape has one".to_string(),
            ))
        } else {
            Err(crate::Error::invalid(format!(
                "bad {} settings: radius {} and height {} and tube {} must be > 0 (tube < radius on the torus), tiles per revolution {} in 1..=1024, tiles along v {:?} in (0, 1024]",
                self.info.id, self.radius, self.height, self.tube, self.tiles_u, self.tiles_v
            )))
        }
    }

    /// n_u: tiles per revolution; 1 on the plane, whose tile is `tile` (its mapping is
    /// today's whatever `tiles_u` says), and on a mesh (its texcoords are the map's).
    pub fn n_u(&self) -> f32 {
        if self.is_plane() || self.is_mesh() {
            1.0
        } else {
            self.tiles_u as f32
        }
    }

    /// n_v for a map of `w` x `h` texels.
    pub fn tiles_v(&self, w: usize, h: usize) -> f32 {
        self.tiles_v
            .unwrap_or_else(|| (self.info.default_tiles_v)(self, w as f32 / h as f32))
    }

    pub fn intersect(&self, o: Vec3, d: Vec3) -> Intersection {
        (self.info.intersect)(self, o, d)
    }

    pub fn surface_at(&self, p: Vec3) -> SurfacePoint {
        let (u, v) = (self.info.uv)(self, p);
        (self.info.surface)(self, u, v)
    }

    /// Level-0 texel coordinates of (u, v) on a map of `w` x `h` (continuous, not
    /// wrapped): x = W n_u u, y = -H n_v v; on a mesh, whose (u, v) is glTF's texcoord
    /// (y the row), x = W u, y = H v.
    pub fn texel(&self, u: f32, v: f32, w: usize, h: usize) -> glam::Vec2 {
        glam::Vec2::new(u, v) * self.texels_per_uv(w, h)
    }

    /// (dx, dy) in level-0 texels per unit of u and of v: (W n_u, -H n_v); a mesh's
    /// (W, H).
    pub fn texels_per_uv(&self, w: usize, h: usize) -> glam::Vec2 {
        if self.is_mesh() {
            return glam::Vec2::new(w as f32, h as f32);
        }
        glam::Vec2::new(w as f32 * self.n_u(), -(h as f32) * self.tiles_v(w, h))
    }
}

/// The angle atan2(y, x) as a fraction of a turn, in [0, 1) (0 where x = y = 0): the
/// curved shapes' u, and the torus's v.
pub(crate) fn turn_of(y: f32, x: f32) -> f32 {
    let u = y.atan2(x) / std::f32::consts::TAU;
    let u = if u < 0.0 { u + 1.0 } else { u };
    // -1e-9 + 1 rounds to 1.
    if u >= 1.0 { 0.0 } else { u }
}

/// The roots of a t^2 + 2 b t + c = 0 (a > 0), lower first, given its discriminant
/// disc = b^2 - a c >= 0 in whatever form the caller keeps accurate: q = -(b + sign(b)
/// sqrt(disc)) (sign(0) = 1), roots q / a and c / q, neither a difference of near-equal
/// numbers (MATH.md's stable form). None where q = 0 (a double root at t = 0).
pub(crate) fn stable_roots(a: f32, b: f32, c: f32, disc: f32) -> Option<(f32, f32)> {
    let sq = disc.sqrt();
    let q = -(b + if b >= 0.0 { sq } else { -sq });
    if q == 0.0 {
        return None;
    }
    let (t1, t2) = (q / a, c / q);
    Some((t1.min(t2), t1.max(t2)))
}

#[cfg(test)]
mod tests;
