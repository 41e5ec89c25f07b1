//! A triangle mesh read from glTF 2.0 (MATH.md, "Curved surfaces and geometric specular
//! antialiasing": "mesh (glTF 2.0)"): the triangles of every primitive under their node
//! transforms, a BVH over them (the `obvhs` crate's BVH2), the nearest hit by a
//! watertight ray/triangle test and the surface there with what the ray differentials
//! need. Uses: error, shapes.
//!
//! Loading ([`Mesh::load`], [`Mesh::from_bytes`]; `load.rs`):
//! - .gltf (its buffers in .bin files beside it or in `data:` URIs) and .glb, found by
//!   content. The default scene (else the first; without scenes every root node) is
//!   walked from its root nodes; each node's mesh is placed by its world matrix M:
//!   positions by M, normals by M's inverse transpose (then normalised), tangents' xyz by
//!   M with w kept where det M > 0 and negated where det M < 0 (a mirroring node), so
//!   that B = w cross(N, T) stays M B: the texture's "up" goes where the geometry takes
//!   it. Where det M < 0 glTF's front faces are clockwise: each triangle's corners 1 and
//!   2 are swapped so that the counter-clockwise normal is the front. A node of det 0
//!   (a zero scale, often used to hide a part) is skipped, with a note.
//! - Attributes: POSITION, NORMAL, TEXCOORD_0, TANGENT (any component type with the
//!   right count: floats, or normalised and plain integers as KHR_mesh_quantization
//!   allows; sparse accessors too). Only mode TRIANGLES: points, lines, strips and fans
//!   are skipped with a note in [`Mesh::notes`] (a file left with no triangle is
//!   refused). Skins and morph targets are not applied (the rest pose; a note).
//! - No NORMAL: flat normals (each triangle's own, its corners no longer shared), and
//!   TANGENT is then ignored (glTF 2.0, 3.7.2.1). No TANGENT (or ignored): MikkTSpace
//!   tangents (the `bevy_mikktspace` crate, byte for byte the reference C code that
//!   Blender and the bakers use), computed per primitive before the node transform.
//!   MikkTSpace's texcoords have their origin at the bottom-left with t up; glTF's have
//!   it at the image's top-left with tc.y the row, down. It is given (tc.x, 1 - tc.y),
//!   as Blender's glTF exporter does (it flips v on export, not the tangents): then
//!   T goes along dp/d(tc.x) and B = w cross(N, T) along -dp/d(tc.y), up the image, which
//!   is where a glTF normal map's green channel (+Y "up") points (tests: the analytic
//!   tangent of a UV sphere, mirrored texcoords, and the Khronos NormalTangentMirrorTest
//!   whose authored tangents Blender's exporter wrote).
//! - No TEXCOORD_0: refused ("needs TEXCOORD_0 for a normal map").
//! - The material's own normal texture: the normalTexture of the first primitive loaded,
//!   its image's URI resolved relative to the file, or its embedded bytes
//!   ([`MaterialNormal`]).
//! - Refused with an [`Error`](crate::Error) naming the file and what is wrong, never a
//!   panic: unreadable, not glTF, truncated or out-of-range buffers and accessors,
//!   indices out of range, non-finite positions, normals, tangents or texcoords, a
//!   required extension not supported (Draco, meshopt...), no triangle, more than
//!   [`MAX_TRIANGLES`] triangles, a file or buffer over [`MAX_FILE_BYTES`].
//!
//! Intersection ([`Mesh::intersect`]): the nearest t > 0 over both faces of every
//! triangle (Woop, Benthin & Wald 2013's watertight test, its edge functions redone in
//! f64 where one is 0, in obvhs's BVH over boxes widened by a few ulps); a hit whose
//! triangle's own counter-clockwise normal N_tri has N_tri.d >= 0 is culled (the ray
//! sees the inside),
//! as the analytic shapes' [`Intersection::Culled`](super::Intersection).
//!
//! Surface ([`Mesh::surface`], [`MeshSurface`]) at barycentrics b: N = normalize(sum b_i
//! N_i) (the triangle's normal where that sum vanishes), T = normalize(T' - (T'.N) N),
//! T' = sum b_i T_i, B = w cross(N, T), tc = sum b_i tc_i, with the triangle's own normal
//! (the plane the differentials use), the barycentrics of any point on that plane, and
//! dN = (I - N N^T) sum db_i N_i / |sum b_i N_i|.
//!
//! How it differs from the analytic shapes' texel mapping: a mesh has no n_u, n_v nor
//! wrap of its own: its [`SurfacePoint`] carries u = tc.x, v = tc.y, and the level-0
//! texel is x = W tc.x, y = H tc.y, with no sign flip (the shapes' y = -H n_v v): glTF's
//! tc.y is already the row. So there dpdv = dp/d(tc.y) points down the image and B
//! is along -dpdv (on the shapes B is along +dpdv); the method's dx, dy are (W dtc.x/dx,
//! H dtc.y/dx) and their y twins.

mod buffers;
mod bvh;
pub mod info;
mod load;
mod tangents;
mod texture;

use std::path::{Path, PathBuf};

use glam::{Vec2, Vec3, Vec4};

use super::SurfacePoint;
use crate::{Error, Result};

pub use buffers::MAX_FILE_BYTES;
pub use load::MAX_TRIANGLES;

/// A glTF scene's triangles in world space, with a BVH over them.
pub struct Mesh {
    /// The file it was read from (named by errors and notes).
    pub path: PathBuf,
    /// Per vertex, in world space: positions, unit normals, tangents (xyz unit, w = +-1)
    /// and texcoords (TEXCOORD_0, glTF's: origin at the image's top-left).
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    tangents: Vec<Vec4>,
    texcoords: Vec<Vec2>,
    /// Counter-clockwise (front) corner indices of each triangle.
    tris: Vec<[u32; 3]>,
    bvh: bvh::Bvh,
    /// The material normal texture of the first primitive loaded, if it has one.
    pub normal_texture: Option<MaterialNormal>,
    /// What was skipped or computed, in words ("mesh 0 primitive 1: mode LINES, skipped",
    /// "mesh 0 primitive 0: no TANGENT, MikkTSpace tangents").
    pub notes: Vec<String>,
    /// (centre, scale) of [`Mesh::normalise`], once it ran.
    placed: Option<(Vec3, f32)>,
}

/// A material's normal texture (glTF `normalTexture`).
#[derive(Clone, Debug, PartialEq)]
pub struct MaterialNormal {
    pub source: TextureSource,
    /// normalTexture.scale (x and y of the decoded normal are multiplied by it).
    pub scale: f32,
    /// normalTexture.texCoord: which TEXCOORD_n it reads (only TEXCOORD_0 is loaded; a
    /// note says when it is another).
    pub tex_coord: u32,
}

/// Where a texture's image is.
#[derive(Clone, Debug, PartialEq)]
pub enum TextureSource {
    /// A file, its URI resolved relative to the glTF file (percent-decoded).
    File(PathBuf),
    /// Inside the glTF (a `data:` URI or a buffer view): the encoded image's bytes.
    Embedded {
        mime_type: Option<String>,
        bytes: Vec<u8>,
    },
}

/// The nearest meeting of a ray with a triangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshHit {
    /// The ray's parameter: the point is o + t d.
    pub t: f32,
    /// The triangle's index.
    pub tri: u32,
    /// Barycentrics of its corners 0, 1, 2 (non-negative, summing to 1).
    pub b: Vec3,
}

/// A ray's meeting with a mesh, as [`Intersection`](super::Intersection) tells them apart.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MeshIntersection {
    /// The nearest hit is a front face.
    Hit(MeshHit),
    /// The nearest hit is a back face (N_tri.d >= 0): the ray misses.
    Culled(MeshHit),
    /// No triangle meets the ray at t > 0.
    Miss,
}

impl MeshIntersection {
    /// The hit of a front face.
    pub fn hit(self) -> Option<MeshHit> {
        match self {
            MeshIntersection::Hit(h) => Some(h),
            _ => None,
        }
    }

    /// As the analytic shapes report it.
    pub fn to_intersection(self) -> super::Intersection {
        match self {
            MeshIntersection::Hit(h) => super::Intersection::Hit(h.t),
            MeshIntersection::Culled(_) => super::Intersection::Culled,
            MeshIntersection::Miss => super::Intersection::Miss,
        }
    }
}

/// The surface of a mesh at one hit.
#[derive(Clone, Copy, Debug)]
pub struct MeshSurface {
    /// p; u = tc.x, v = tc.y; the frame t, b, n (T, B = w N x T, N interpolated);
    /// dpdu, dpdv = dp/d(tc.x), dp/d(tc.y) and dndu, dndv from the triangle's
    /// (position, texcoord) Jacobian (zero where the triangle's texcoords are degenerate:
    /// see `uv_jacobian`).
    pub point: SurfacePoint,
    pub tc: Vec2,
    /// The bitangent's sign: B = w cross(N, T).
    pub w: f32,
    /// The triangle's own unit counter-clockwise normal: culling and the differentials'
    /// tangent plane.
    pub n_tri: Vec3,
    pub tri: u32,
    /// The barycentrics of `point.p`.
    pub bary: Vec3,
    /// Whether the texcoords span the triangle (their 2 x 2 Jacobian is invertible); if
    /// not, dpdu, dpdv, dndu, dndv are zero.
    pub uv_jacobian: bool,
    corners: [Vec3; 3],
    vertex_normals: [Vec3; 3],
    vertex_tc: [Vec2; 3],
    /// |sum b_i N_i| (0 where the triangle's normal stood in for N).
    normal_len: f32,
}

impl MeshSurface {
    /// The barycentrics of a point on the triangle's plane (of its projection onto it,
    /// for a point off it); outside the triangle some are negative. The differential
    /// rays' points on the tangent plane give db/dx = bary_of(x_c + dp/dx) - bary.
    pub fn bary_of(&self, p: Vec3) -> Vec3 {
        barycentrics(self.corners, p)
    }

    /// Where the ray o + t d meets the triangle's plane (the differentials' tangent
    /// plane, through p with normal N_tri): t = N_tri.(p - o) / N_tri.d, None unless
    /// N_tri.d < 0 and t > 0 (then the pixel is an edge pixel, MATH.md).
    pub fn plane_hit(&self, o: Vec3, d: Vec3) -> Option<Vec3> {
        let nd = self.n_tri.dot(d);
        if nd.is_nan() || nd >= 0.0 {
            return None;
        }
        let t = self.n_tri.dot(self.point.p - o) / nd;
        (t > 0.0 && t.is_finite()).then(|| o + t * d)
    }

    /// For a differential ray's point `q` on the plane (`plane_hit`): db = bary_of(q) -
    /// bary, and with it dtc = sum db_i tc_i and dN (first order): the mesh's du/dx,
    /// dv/dx and dN/dx where q is the point one pixel right (likewise down).
    pub fn differentials(&self, q: Vec3) -> (Vec3, Vec2, Vec3) {
        let db = self.bary_of(q) - self.bary;
        (db, self.dtc(db), self.dn(db))
    }

    /// The change of texcoords for a change db of barycentrics: sum db_i tc_i.
    pub fn dtc(&self, db: Vec3) -> Vec2 {
        self.vertex_tc[0] * db.x + self.vertex_tc[1] * db.y + self.vertex_tc[2] * db.z
    }

    /// The change of position for db: sum db_i p_i.
    pub fn dp(&self, db: Vec3) -> Vec3 {
        self.corners[0] * db.x + self.corners[1] * db.y + self.corners[2] * db.z
    }

    /// The change of N = normalize(sum b_i N_i) for db (first order): (I - N N^T) sum
    /// db_i N_i / |sum b_i N_i| (MATH.md); zero where N is the triangle's flat normal.
    pub fn dn(&self, db: Vec3) -> Vec3 {
        if self.normal_len <= 0.0 {
            return Vec3::ZERO;
        }
        let s = self.vertex_normals[0] * db.x
            + self.vertex_normals[1] * db.y
            + self.vertex_normals[2] * db.z;
        let n = self.point.n;
        (s - n * n.dot(s)) / self.normal_len
    }
}

/// The BVH over the triangles' boxes.
fn build_bvh(positions: &[Vec3], tris: &[[u32; 3]]) -> bvh::Bvh {
    let boxes: Vec<(Vec3, Vec3)> = tris
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| positions[i as usize]);
            (a.min(b).min(c), a.max(b).max(c))
        })
        .collect();
    bvh::Bvh::build(&boxes)
}

/// glTF's axes to the shapes': (x, y, z) -> (x, -z, y) (+Y up becomes +Z up, the
/// front +Z becomes -y, towards the camera at azimuth 0).
pub fn y_up_to_z_up(v: Vec3) -> Vec3 {
    Vec3::new(v.x, -v.z, v.y)
}

/// The barycentrics of p projected onto the plane of triangle `c`.
fn barycentrics(c: [Vec3; 3], p: Vec3) -> Vec3 {
    let (e1, e2) = (c[1] - c[0], c[2] - c[0]);
    let n = e1.cross(e2);
    let nn = n.length_squared();
    if nn <= 0.0 || !nn.is_finite() {
        return Vec3::new(1.0, 0.0, 0.0);
    }
    let q = p - c[0];
    let b1 = q.cross(e2).dot(n) / nn;
    let b2 = e1.cross(q).dot(n) / nn;
    Vec3::new(1.0 - b1 - b2, b1, b2)
}

impl Mesh {
    /// Reads a .gltf or .glb file (see the module's notes).
    pub fn load(path: &Path) -> Result<Mesh> {
        let bytes = buffers::read_limited(path, path, "the file")?;
        Mesh::from_bytes(path, &bytes)
    }

    /// [`Mesh::load`] on the file's content in memory: `path` names it in errors and
    /// notes, and the buffers and images its URIs name are looked for beside it.
    pub fn from_bytes(path: &Path, bytes: &[u8]) -> Result<Mesh> {
        let data = load::read_gltf(path, bytes)?;
        Ok(Mesh::from_parts(path, data))
    }

    fn from_parts(path: &Path, d: load::Loaded) -> Mesh {
        let bvh = build_bvh(&d.positions, &d.tris);
        Mesh {
            path: path.to_path_buf(),
            positions: d.positions,
            normals: d.normals,
            tangents: d.tangents,
            texcoords: d.texcoords,
            tris: d.tris,
            bvh,
            normal_texture: d.normal_texture,
            notes: d.notes,
            placed: None,
        }
    }

    /// The mesh placed in the shapes' frame: its box's centre at the origin (the
    /// camera's target), its farthest vertex at distance 1 from there (the sphere's
    /// default radius), so that one `--distance` frames a mesh as it frames the sphere,
    /// and turned from glTF's axes (+Y up, the asset's front towards +Z) to the shapes'
    /// (+Z up; the camera at azimuth 0 looks along +y, so the front goes to -y):
    /// (x, y, z) -> (x, -z, y), a rotation, as Blender's importer turns it. Normals and
    /// tangents turn with it (w is kept: a rotation mirrors nothing); texcoords are
    /// unchanged, and so is every texel a ray meets. Returns the centre (in glTF's axes)
    /// and the scale applied: p = Y_UP_TO_Z_UP (p_gltf - centre) scale.
    pub fn normalise(&mut self) -> (Vec3, f32) {
        let (lo, hi) = self
            .positions
            .iter()
            .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(a, b), p| {
                (a.min(*p), b.max(*p))
            });
        let centre = (lo + hi) * 0.5;
        let r = self
            .positions
            .iter()
            .map(|p| (*p - centre).length())
            .fold(0.0f32, f32::max);
        let scale = if r > 0.0 && r.is_finite() {
            1.0 / r
        } else {
            1.0
        };
        for p in &mut self.positions {
            *p = y_up_to_z_up((*p - centre) * scale);
        }
        for n in &mut self.normals {
            *n = y_up_to_z_up(*n);
        }
        for t in &mut self.tangents {
            *t = y_up_to_z_up(t.truncate()).extend(t.w);
        }
        self.bvh = build_bvh(&self.positions, &self.tris);
        self.placed = Some((centre, scale));
        (centre, scale)
    }

    /// What [`Mesh::normalise`] applied, if it ran: (centre, scale).
    pub fn placement(&self) -> Option<(Vec3, f32)> {
        self.placed
    }

    /// The number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.tris.len()
    }

    /// The number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// The world positions of triangle `tri`'s corners (counter-clockwise = front).
    pub fn triangle(&self, tri: u32) -> [Vec3; 3] {
        self.tris[tri as usize].map(|i| self.positions[i as usize])
    }

    /// The texcoords of triangle `tri`'s corners.
    pub fn triangle_texcoords(&self, tri: u32) -> [Vec2; 3] {
        self.tris[tri as usize].map(|i| self.texcoords[i as usize])
    }

    /// The tangents (xyz, w) of triangle `tri`'s corners.
    pub fn triangle_tangents(&self, tri: u32) -> [Vec4; 3] {
        self.tris[tri as usize].map(|i| self.tangents[i as usize])
    }

    /// The unit normals of triangle `tri`'s corners.
    pub fn triangle_normals(&self, tri: u32) -> [Vec3; 3] {
        self.tris[tri as usize].map(|i| self.normals[i as usize])
    }

    /// The smallest box holding every triangle (min, max).
    pub fn bounds(&self) -> (Vec3, Vec3) {
        self.bvh.bounds()
    }

    /// The nearest hit t > 0 of the ray o + t d (d need not be unit; t is in its units)
    /// over both faces, then culled where it is a back face (N_tri.d >= 0).
    pub fn intersect(&self, o: Vec3, d: Vec3) -> MeshIntersection {
        match self.nearest(o, d) {
            None => MeshIntersection::Miss,
            Some(h) => {
                let [a, b, c] = self.triangle(h.tri);
                if (b - a).cross(c - a).dot(d) >= 0.0 {
                    MeshIntersection::Culled(h)
                } else {
                    MeshIntersection::Hit(h)
                }
            }
        }
    }

    /// The nearest hit t > 0 over both faces of every triangle, through the BVH (ties in
    /// t go to the lower triangle index); None for a non-finite or zero ray.
    pub fn nearest(&self, o: Vec3, d: Vec3) -> Option<MeshHit> {
        let ray = bvh::Ray::new(o, d)?;
        self.bvh.nearest(&ray, |i| ray.triangle(self.triangle(i)))
    }

    /// [`Mesh::nearest`] by testing every triangle: the reference the BVH is held to.
    pub fn nearest_brute_force(&self, o: Vec3, d: Vec3) -> Option<MeshHit> {
        let ray = bvh::Ray::new(o, d)?;
        let mut best: Option<MeshHit> = None;
        for i in 0..self.tris.len() as u32 {
            if let Some((t, b)) = ray.triangle(self.triangle(i))
                && best.is_none_or(|h| t < h.t)
            {
                best = Some(MeshHit { t, tri: i, b });
            }
        }
        best
    }

    /// The surface at a hit (its triangle and barycentrics).
    pub fn surface(&self, hit: &MeshHit) -> MeshSurface {
        self.surface_at(hit.tri, hit.b)
    }

    /// The surface of triangle `tri` at barycentrics `b`.
    pub fn surface_at(&self, tri: u32, b: Vec3) -> MeshSurface {
        let c = self.triangle(tri);
        let ns = self.triangle_normals(tri);
        let ts = self.triangle_tangents(tri);
        let uv = self.triangle_texcoords(tri);
        let p = c[0] * b.x + c[1] * b.y + c[2] * b.z;
        let tc = uv[0] * b.x + uv[1] * b.y + uv[2] * b.z;
        let (e1, e2) = (c[1] - c[0], c[2] - c[0]);
        let n_tri = e1.cross(e2).normalize_or_zero();
        let sum_n = ns[0] * b.x + ns[1] * b.y + ns[2] * b.z;
        let normal_len = sum_n.length();
        let (n, normal_len) = if normal_len > 1e-12 && normal_len.is_finite() {
            (sum_n / normal_len, normal_len)
        } else {
            (n_tri, 0.0)
        };

        // The (position, texcoord) Jacobian: p = c0 + b1 e1 + b2 e2, tc = tc0 + b1 t1 +
        // b2 t2, so (b1, b2) = [t1 t2]^-1 (tc - tc0).
        let (t1, t2) = (uv[1] - uv[0], uv[2] - uv[0]);
        let det = t1.x * t2.y - t2.x * t1.y;
        let scale = t1.length() * t2.length();
        let uv_jacobian = det.is_finite() && det.abs() > 1e-7 * scale && scale > 0.0;
        // d(b0, b1, b2)/du and /dv.
        let (dbdu, dbdv) = if uv_jacobian {
            let (b1u, b2u) = (t2.y / det, -t1.y / det);
            let (b1v, b2v) = (-t2.x / det, t1.x / det);
            (
                Vec3::new(-(b1u + b2u), b1u, b2u),
                Vec3::new(-(b1v + b2v), b1v, b2v),
            )
        } else {
            (Vec3::ZERO, Vec3::ZERO)
        };

        let mut s = MeshSurface {
            point: SurfacePoint {
                p,
                u: tc.x,
                v: tc.y,
                t: Vec3::ZERO,
                b: Vec3::ZERO,
                n,
                dpdu: Vec3::ZERO,
                dpdv: Vec3::ZERO,
                dndu: Vec3::ZERO,
                dndv: Vec3::ZERO,
            },
            tc,
            w: 1.0,
            n_tri,
            tri,
            bary: b,
            uv_jacobian,
            corners: c,
            vertex_normals: ns,
            vertex_tc: uv,
            normal_len,
        };
        s.point.dpdu = s.dp(dbdu);
        s.point.dpdv = s.dp(dbdv);
        s.point.dndu = s.dn(dbdu);
        s.point.dndv = s.dn(dbdv);

        let tp = ts[0].truncate() * b.x + ts[1].truncate() * b.y + ts[2].truncate() * b.z;
        let wsum = ts[0].w * b.x + ts[1].w * b.y + ts[2].w * b.z;
        s.w = if wsum < 0.0 { -1.0 } else { 1.0 };
        let mut t = (tp - n * n.dot(tp)).normalize_or_zero();
        if t == Vec3::ZERO {
            // No usable tangent: dp/du made orthogonal to N, else any perpendicular.
            t = (s.point.dpdu - n * n.dot(s.point.dpdu)).normalize_or_zero();
            if t == Vec3::ZERO {
                t = n.any_orthonormal_vector();
            }
        }
        s.point.t = t;
        s.point.b = n.cross(t) * s.w;
        s
    }
}

/// A refusal naming the file.
fn bad(path: &Path, reason: impl Into<String>) -> Error {
    Error::bad_file(path, reason)
}

#[cfg(test)]
mod tests;
#[cfg(test)]
pub(crate) mod tests_gltf;
#[cfg(test)]
mod tests_load;
