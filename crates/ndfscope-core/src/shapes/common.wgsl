// Shared code of the shapes' WGSL (ShapeInfo::wgsl, shapes/mod.rs): the settings and the
// surface point as the shapes' functions take and give them, the stable quadratic and
// the turn. No bindings and nothing of the pass: a shape's file sees its settings as an
// argument, as its Rust functions see `&Shape`. Every function follows its Rust
// counterpart (named in its comment) operation for operation.
//
// A shape's file, named as its Rust file, defines (its id as the prefix):
// - `fn ID_intersect(s: ShapeSettings, o: vec3f, d: vec3f) -> f32`: ShapeInfo::intersect,
//   the first root t > 0 of a front face, or SHAPE_MISS (a miss, or culled);
// - `fn ID_uv(s: ShapeSettings, p: vec3f) -> vec2f`: ShapeInfo::uv;
// - `fn ID_surface(s: ShapeSettings, u: f32, v: f32) -> ShapeSurface`: ShapeInfo::surface.

/// Shape's settings (world units).
struct ShapeSettings {
    /// The plane's tile L.
    tile: f32,
    /// Sphere and cylinder radius; the torus's major radius R.
    radius: f32,
    /// The cylinder's height h_c.
    height: f32,
    /// The torus's tube radius r.
    tube: f32,
}

/// SurfacePoint: the point, (u, v), the frame (T, B, N), dp/du, dp/dv, dN/du, dN/dv.
struct ShapeSurface {
    p: vec3f,
    u: f32,
    v: f32,
    t: vec3f,
    b: vec3f,
    n: vec3f,
    dpdu: vec3f,
    dpdv: vec3f,
    dndu: vec3f,
    dndv: vec3f,
}

/// What `ID_intersect` returns for a miss or a culled back face.
const SHAPE_MISS: f32 = -1.0;

/// std::f32::consts::PI and TAU.
const SHAPE_PI: f32 = 3.14159265358979;
const SHAPE_TAU: f32 = 6.28318530717959;

/// SurfacePoint::to_local: world `w` in the frame, (w.T, w.B, w.N).
fn shape_to_local(c: ShapeSurface, w: vec3f) -> vec3f {
    return vec3f(dot(w, c.t), dot(w, c.b), dot(w, c.n));
}

/// SurfacePoint::to_world: n_t.x T + n_t.y B + n_t.z N.
fn shape_to_world(c: ShapeSurface, n: vec3f) -> vec3f {
    return c.t * n.x + c.b * n.y + c.n * n.z;
}

/// f32::hypot.
fn shape_hypot(x: f32, y: f32) -> f32 {
    return sqrt(x * x + y * y);
}

/// shapes::turn_of: atan2(y, x) as a fraction of a turn, in [0, 1) (0 where x = y = 0).
fn shape_turn_of(y: f32, x: f32) -> f32 {
    if x == 0.0 && y == 0.0 {
        return 0.0;
    }
    var u = atan2(y, x) / SHAPE_TAU;
    if u < 0.0 {
        u += 1.0;
    }
    if u >= 1.0 {
        return 0.0;
    }
    return u;
}

/// shapes::stable_roots: the roots of a t^2 + 2 b t + c = 0 (a > 0), lower first, from
/// disc = b^2 - a c >= 0; `ok` false where q = 0.
struct ShapeRoots {
    ok: bool,
    lo: f32,
    hi: f32,
}

fn shape_stable_roots(a: f32, b: f32, c: f32, disc: f32) -> ShapeRoots {
    var out: ShapeRoots;
    let sq = sqrt(disc);
    var q = -(b + sq);
    if b < 0.0 {
        q = -(b - sq);
    }
    if q == 0.0 {
        out.ok = false;
        return out;
    }
    let t1 = q / a;
    let t2 = c / q;
    out.ok = true;
    out.lo = min(t1, t2);
    out.hi = max(t1, t2);
    return out;
}
