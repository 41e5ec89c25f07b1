//! The torus about the z axis, major radius R (the tube's centre circle) and tube radius
//! r < R (MATH.md, "Curved surfaces and geometric specular antialiasing": "Shapes",
//! "Intersection").
//!
//! Mapping: phi = 2 pi u, theta = 2 pi v (v = 0 the outer equator, 1/4 the top),
//! p = ((R + r cos theta) cos phi, (R + r cos theta) sin phi, r sin theta),
//! N = (cos theta cos phi, cos theta sin phi, sin theta); the inverse takes
//! u = atan2(y, x) / (2 pi) and v = atan2(z, sqrt(x^2 + y^2) - R) / (2 pi), both in
//! [0, 1). Frame: T = (-sin phi, cos phi, 0) = dp/du / (2 pi (R + r cos theta)),
//! B = N x T = (-sin theta cos phi, -sin theta sin phi, cos theta) = dp/dv / (2 pi r).
//! dN/du = cos theta / (R + r cos theta) dp/du, dN/dv = dp/dv / r.
//!
//! Intersection: the ray is clipped to the slab |z| <= r and the cylinder
//! x^2 + y^2 <= (R + r)^2 (each widened by 1e-5 r, so that rounding cannot cut a hit at
//! the interval's ends), and marched there by t += g(o + t d),
//! g(p) = sqrt((sqrt(x^2 + y^2) - R)^2 + z^2) - r, the exact distance: no step crosses
//! the surface, g <= 1e-6 r is a hit at the first root, leaving the interval or 10^4
//! steps a miss. Then up to two Newton steps on the quartic
//! f4 = (|p|^2 + R^2 - r^2)^2 - 4 R^2 (x^2 + y^2), each kept only if it moves t by
//! less than 1e-5 r (a step that jumps farther is heading for another root, or for none
//! on a ray that grazes). A hit whose N.d >= 0 is culled (with the eye outside, only a
//! tangent ray). The march and Newton run in f32, f4 evaluated in a factored form (see
//! `intersect`): against the tests' brute-force march (f64) t agrees to 2.3e-6 r where
//! |N.d| >= 0.1 (9.6e-6 r with the march alone, 9.5e-6 r with f4 expanded, whose f32
//! cancellation near the surface the Newton steps then follow), and grazing hits to
//! 1.5e-6 r across the surface; f64 was not needed.
//!
//! Choice: n_v = max(1, round(n_u r / R times W / H)), an integer so that the tube's seam
//! at v = 0 matches, square texels on the tube's centre circle.

use std::f32::consts::TAU;

use glam::Vec3;

use super::{Intersection, Shape, ShapeInfo, SurfacePoint, stable_roots, turn_of};

pub static INFO: ShapeInfo = ShapeInfo {
    id: "torus",
    name: "Torus",
    about: "a torus of radii R > r, u round the z axis (n_u tiles), v round the tube from its outer equator",
    intersect,
    position,
    surface,
    uv,
    default_tiles_v,
    near_pole,
    wgsl: include_str!("torus.wgsl"),
};

/// The most steps of the march.
pub const MAX_STEPS: usize = 10_000;

/// The exact distance from p to the torus, negative inside.
#[inline]
fn distance(s: &Shape, p: Vec3) -> f32 {
    let rho = p.x.hypot(p.y);
    (rho - s.radius).hypot(p.z) - s.tube
}

/// The part [t0, t1] of t >= 0 where the ray lies in the torus's bounding box.
fn clip(s: &Shape, o: Vec3, d: Vec3) -> Option<(f32, f32)> {
    let pad = 1e-5 * s.tube;
    let (mut t0, mut t1) = (0.0f32, f32::INFINITY);
    // The slab |z| <= r.
    let zr = s.tube + pad;
    if d.z == 0.0 {
        if o.z.abs() > zr {
            return None;
        }
    } else {
        let (a, b) = ((-zr - o.z) / d.z, (zr - o.z) / d.z);
        t0 = t0.max(a.min(b));
        t1 = t1.min(a.max(b));
    }
    // The cylinder x^2 + y^2 <= (R + r)^2, its discriminant as the cylinder's.
    let rb = s.radius + s.tube + pad;
    let a = d.x * d.x + d.y * d.y;
    let c = o.x * o.x + o.y * o.y - rb * rb;
    if a == 0.0 {
        if c > 0.0 {
            return None;
        }
    } else {
        let b = o.x * d.x + o.y * d.y;
        let cr = o.x * d.y - o.y * d.x;
        let disc = a * rb * rb - cr * cr;
        if disc < 0.0 {
            return None;
        }
        let (lo, hi) = stable_roots(a, b, c, disc)?;
        t0 = t0.max(lo);
        t1 = t1.min(hi);
    }
    (t0 <= t1).then_some((t0, t1))
}

/// The march over [t0, t1]: t += g until g <= 1e-6 r (Some(t)), past t1 or after
/// [`MAX_STEPS`] steps (None).
fn march(s: &Shape, o: Vec3, d: Vec3, t0: f32, t1: f32) -> Option<f32> {
    let eps = 1e-6 * s.tube;
    let mut t = t0;
    for _ in 0..MAX_STEPS {
        let g = distance(s, o + t * d);
        if g <= eps {
            return Some(t);
        }
        t += g;
        if t > t1 {
            return None;
        }
    }
    None
}

fn intersect(s: &Shape, o: Vec3, d: Vec3) -> Intersection {
    let Some(mut t) = clip(s, o, d).and_then(|(t0, t1)| march(s, o, d, t0, t1)) else {
        return Intersection::Miss;
    };
    let (rr, r2) = (s.radius * s.radius, s.tube * s.tube);
    for _ in 0..2 {
        let p = o + t * d;
        let k = p.length_squared() + rr - r2;
        // f4 = k^2 - 4 R^2 (x^2 + y^2) factored, (k - 2 R rho) (k + 2 R rho), its first
        // factor (rho - R)^2 + z^2 - r^2 = g (g + 2 r): no cancellation of two numbers
        // of the size k^2 near the surface, where f4 is small.
        let rho = p.x.hypot(p.y);
        let g = (rho - s.radius).hypot(p.z) - s.tube;
        let f = g * (g + 2.0 * s.tube) * (k + 2.0 * s.radius * rho);
        let df = 4.0 * k * p.dot(d) - 8.0 * rr * (p.x * d.x + p.y * d.y);
        let step = -f / df;
        // NaN (df = 0) fails the test too.
        if step.abs() < 1e-5 * s.tube {
            t += step;
        } else {
            break;
        }
    }
    let p = o + t * d;
    let rho = p.x.hypot(p.y);
    let k = (rho - s.radius) / rho;
    let n = Vec3::new(k * p.x, k * p.y, p.z);
    if n.dot(d) >= 0.0 {
        Intersection::Culled
    } else {
        Intersection::Hit(t)
    }
}

/// (sin phi, cos phi, sin theta, cos theta).
#[inline]
fn angles(u: f32, v: f32) -> (f32, f32, f32, f32) {
    let (sp, cp) = (TAU * u).sin_cos();
    let (st, ct) = (TAU * v).sin_cos();
    (sp, cp, st, ct)
}

fn position(s: &Shape, u: f32, v: f32) -> Vec3 {
    let (sp, cp, st, ct) = angles(u, v);
    let w = s.radius + s.tube * ct;
    Vec3::new(w * cp, w * sp, s.tube * st)
}

fn surface(s: &Shape, u: f32, v: f32) -> SurfacePoint {
    let (sp, cp, st, ct) = angles(u, v);
    let w = s.radius + s.tube * ct;
    let t = Vec3::new(-sp, cp, 0.0);
    let b = Vec3::new(-st * cp, -st * sp, ct);
    SurfacePoint {
        p: Vec3::new(w * cp, w * sp, s.tube * st),
        u,
        v,
        t,
        b,
        n: Vec3::new(ct * cp, ct * sp, st),
        dpdu: (TAU * w) * t,
        dpdv: (TAU * s.tube) * b,
        dndu: (TAU * ct) * t,
        dndv: TAU * b,
    }
}

fn uv(s: &Shape, p: Vec3) -> (f32, f32) {
    (turn_of(p.y, p.x), turn_of(p.z, p.x.hypot(p.y) - s.radius))
}

fn default_tiles_v(s: &Shape, aspect: f32) -> f32 {
    (s.tiles_u as f32 * s.tube / s.radius * aspect)
        .round()
        .max(1.0)
}

fn near_pole(_: &Shape, _u: f32, _v: f32, _delta: f32) -> bool {
    false
}
