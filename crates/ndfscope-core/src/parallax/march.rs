//! The visible point of a ray over the tiled, wrapping, bilinear height field, as
//! MATH.md's "Parallax and masking towards the viewer" defines it: z* = max{z in
//! [H_lo, H_hi] : z <= H(y + z u)}, x* = y + z* u, the first crossing from the eye.
//!
//! - [`march`]: g(z) = z - H(y + z u) at z_j = H_hi - j Delta tan e_v (Delta texels of
//!   horizontal travel apart, 1/2 by default as the horizon march; the last step clamped
//!   at H_lo, where g <= 0) until g(z_j) <= 0, then b bisection steps (16 by default) on
//!   [z_j, z_(j-1)]. g is Lipschitz in the travel with K = tan e_v + sqrt(Dx^2 + Dy^2)
//!   ([`HeightField::sliver_bound`]): g > 0 at two consecutive samples gives
//!   g > -K Delta / 2 between them, so a crossing it misses is a sliver entered and left
//!   within one step, at most K Delta / 2 deep, and otherwise x* is exact to Delta 2^-b
//!   of travel. Cost: (H_hi - H_lo) cot e_v / Delta steps a ray.
//! - [`exact`]: the reference for the tests: the cells (squares between four texel
//!   centres) the ground track crosses, from the eye down; in each the bilinear H is
//!   quadratic along the ray, and the first crossing is the largest root of g in the
//!   first cell that has one.
//! - [`texel_change_fraction`]: the fraction of rays whose landing texel changes from
//!   Delta = 1/2 to 1/8, the figure that says whether the default step is fine enough.

use glam::{DVec2, Vec3};
use rayon::prelude::*;

use super::{HeightField, Ray};

/// The march's default step Delta, in texels of horizontal travel (as the horizon march).
pub const DEFAULT_DELTA: f64 = 0.5;
/// The finer step the march's texel changes are measured against.
pub const FINE_DELTA: f64 = 0.125;
/// The march's default number b of bisection steps.
pub const DEFAULT_BISECTIONS: u32 = 16;

/// How a ray is marched.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MarchSettings {
    /// Delta: texels of horizontal travel between two samples (> 0).
    pub delta: f64,
    /// b: bisection steps once the ray is under the surface.
    pub bisections: u32,
}

impl Default for MarchSettings {
    fn default() -> Self {
        MarchSettings {
            delta: DEFAULT_DELTA,
            bisections: DEFAULT_BISECTIONS,
        }
    }
}

impl MarchSettings {
    /// The default settings with step `delta`.
    pub fn with_delta(delta: f64) -> Self {
        MarchSettings {
            delta,
            ..Default::default()
        }
    }

    /// Delta 2^-b: how far, in texels of travel, a marched x* may lie from the exact one
    /// when the march misses no sliver.
    pub fn travel_error(&self) -> f64 {
        self.delta * 0.5f64.powi(self.bisections as i32)
    }
}

/// Where a ray lands.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// z*: the visible point's height. The march's is a point of the set (g(z) <= 0),
    /// the lower end of its last bracket.
    pub z: f64,
    /// The lowest height at which the march saw the ray above the surface (g > 0), the
    /// upper end of its last bracket: the exact z* lies in [z, above] unless a sliver was
    /// missed above it. Equal to z for [`exact`] and for rays that do not step.
    pub above: f64,
    /// x* = y + z* u, on the image (column, row).
    pub x: DVec2,
    /// The march's samples of g before it bisects (its cost); for [`exact`], the cells
    /// walked.
    pub steps: usize,
}

impl Hit {
    /// The level-0 texel (column, row) holding x*: the one the ray shades.
    pub fn texel(&self, field: &HeightField) -> (usize, usize) {
        field.texel_of(self.x)
    }

    fn at(ray: &Ray, z: f64, steps: usize) -> Hit {
        Hit {
            z,
            above: z,
            x: ray.at(z),
            steps,
        }
    }
}

/// The rays that need no search: looking straight down (u = 0: z* = H(y), x* = y) and
/// over a flat field (H_lo = H_hi = z*).
fn without_search(field: &HeightField, ray: &Ray) -> Option<Hit> {
    let (lo, hi) = (field.lo as f64, field.hi as f64);
    if ray.is_vertical() {
        let z = field.sample(ray.y).clamp(lo, hi);
        return Some(Hit {
            z,
            above: z,
            x: ray.y,
            steps: 1,
        });
    }
    (hi <= lo).then(|| Hit::at(ray, hi, 1))
}

/// The visible point of `ray` by MATH.md's march: samples of g(z) = z - H(y + z u)
/// `settings.delta` texels of travel apart from H_hi down (the last clamped at H_lo,
/// taken as under the surface), then `settings.bisections` bisection steps on the first
/// bracket [z_j, z_(j-1)] with g(z_j) <= 0 < g(z_(j-1)). The hit's z is the bracket's
/// lower end (under the surface), its `above` the upper.
///
/// Panics unless `settings.delta` is positive and finite.
pub fn march(field: &HeightField, ray: &Ray, settings: &MarchSettings) -> Hit {
    assert!(
        settings.delta > 0.0 && settings.delta.is_finite(),
        "march step {}",
        settings.delta
    );
    if let Some(hit) = without_search(field, ray) {
        return hit;
    }
    let (lo, hi) = (field.lo as f64, field.hi as f64);
    if ray.clearance(field, hi) <= 0.0 {
        return Hit::at(ray, hi, 1);
    }
    // Height lost per sample: Delta texels of travel fall Delta tan e_v.
    let step = settings.delta * ray.tan_e;
    let (mut prev, mut steps) = (hi, 1usize);
    let mut z;
    loop {
        z = (hi - steps as f64 * step).max(lo);
        steps += 1;
        // H >= H_lo everywhere: g(H_lo) <= 0 without rounding's say.
        if z <= lo || ray.clearance(field, z) <= 0.0 {
            break;
        }
        prev = z;
    }
    let (mut under, mut over) = (z, prev);
    for _ in 0..settings.bisections {
        let m = 0.5 * (under + over);
        if ray.clearance(field, m) <= 0.0 {
            under = m;
        } else {
            over = m;
        }
    }
    Hit {
        z: under,
        above: over,
        x: ray.at(under),
        steps,
    }
}

/// The heights at which the ray's ground track crosses a cell edge (a line through
/// texel centres, image coordinate m + 1/2) strictly between `bottom` and `top`, with
/// both ends, from the top down: between two of them the track stays in one cell.
fn breakpoints(ray: &Ray, top: f64, bottom: f64) -> Vec<f64> {
    let mut zs = vec![top, bottom];
    for k in 0..2 {
        let (y, u) = (ray.y[k], ray.u[k]);
        if u == 0.0 {
            continue;
        }
        let (p0, p1) = (y + bottom * u, y + top * u);
        let (first, last) = ((p0.min(p1) - 0.5).ceil(), (p0.max(p1) - 0.5).floor());
        for m in first as i64..=last as i64 {
            let z = (m as f64 + 0.5 - y) / u;
            if z > bottom && z < top {
                zs.push(z);
            }
        }
    }
    zs.sort_by(|a, b| b.total_cmp(a));
    zs.dedup();
    zs
}

/// g on one stretch of the track inside one cell, a quadratic in t = z - zm (zm the
/// stretch's middle): g = a t^2 + b t + c, for t in [-half, half].
struct Piece {
    zm: f64,
    half: f64,
    a: f64,
    b: f64,
    c: f64,
}

impl Piece {
    /// The stretch of `ray` from height `top` down to `bottom`, which one cell holds.
    fn new(field: &HeightField, ray: &Ray, top: f64, bottom: f64) -> Piece {
        let zm = 0.5 * (top + bottom);
        // The cell's corner (0, 0) at texel (c0, r0)'s centre; (a0, b0) the middle's
        // place in it, (a1, b1) = u its change per unit of height.
        let p = ray.at(zm) - DVec2::splat(0.5);
        let (c0, r0) = (p.x.floor(), p.y.floor());
        let (a0, b0) = (p.x - c0, p.y - r0);
        let (a1, b1) = (ray.u.x, ray.u.y);
        let [h00, h10, h01, h11] = field.cell(c0 as i64, r0 as i64);
        let (ex, ey, exy) = (h10 - h00, h01 - h00, h00 - h10 - h01 + h11);
        // H = h00 + ex a + ey b + exy a b with a = a0 + a1 t, b = b0 + b1 t.
        let h_c = h00 + ex * a0 + ey * b0 + exy * a0 * b0;
        let h_b = ex * a1 + ey * b1 + exy * (a0 * b1 + a1 * b0);
        let h_a = exy * a1 * b1;
        Piece {
            zm,
            half: 0.5 * (top - bottom),
            a: -h_a,
            b: 1.0 - h_b,
            c: zm - h_c,
        }
    }

    #[inline]
    fn g(&self, t: f64) -> f64 {
        (self.a * t + self.b) * t + self.c
    }

    /// The largest height of the stretch where g <= 0 (given g > 0 above it), if any.
    fn first_crossing(&self) -> Option<f64> {
        let h = self.half;
        if self.g(h) <= 0.0 {
            return Some(self.zm + h);
        }
        // The stable pair of roots q / a and c / q; a = 0 (a line) gives q / a infinite
        // and c / q the root; a = b = 0 gives none (NaN).
        let disc = self.b * self.b - 4.0 * self.a * self.c;
        let mut best: Option<f64> = None;
        if disc >= 0.0 {
            let q = -0.5 * (self.b + self.b.signum() * disc.sqrt());
            let slack = 1e-9 * (h + 1.0);
            for t in [q / self.a, self.c / q] {
                if t >= -h - slack && t <= h + slack {
                    let t = t.clamp(-h, h);
                    best = Some(best.map_or(t, |b: f64| b.max(t)));
                }
            }
        }
        if best.is_none() && self.g(-h) <= 0.0 {
            // A root at the bottom edge that rounding put just outside.
            best = Some(-h);
        }
        best.map(|t| self.zm + t)
    }

    /// The smallest g on the stretch: at an end or at the parabola's vertex.
    fn min(&self) -> f64 {
        let h = self.half;
        let mut m = self.g(-h).min(self.g(h));
        if self.a > 0.0 {
            let t = -self.b / (2.0 * self.a);
            if t > -h && t < h {
                m = m.min(self.g(t));
            }
        }
        m
    }
}

/// The exact visible point of `ray`: the cells its ground track crosses from H_hi down
/// to H_lo, and in the first one where g = z - H (quadratic there) reaches 0, its
/// largest root. Rounding aside, x* is exact; the hit's `steps` count the cells walked.
pub fn exact(field: &HeightField, ray: &Ray) -> Hit {
    if let Some(hit) = without_search(field, ray) {
        return hit;
    }
    let (lo, hi) = (field.lo as f64, field.hi as f64);
    let zs = breakpoints(ray, hi, lo);
    for (k, w) in zs.windows(2).enumerate() {
        if let Some(z) = Piece::new(field, ray, w[0], w[1]).first_crossing() {
            return Hit::at(ray, z, k + 1);
        }
    }
    // g(H_lo) <= 0: only rounding comes here.
    Hit::at(ray, lo, zs.len() - 1)
}

/// The smallest clearance g(z) = z - H(y + z u) of `ray` for z in [`bottom`, `top`],
/// exactly (cell by cell): minus how deep under the surface the ray goes there. Over
/// [a march's `above`, H_hi], where every sample had g > 0, it is at least
/// -[`HeightField::sliver_bound`].
pub fn min_clearance(field: &HeightField, ray: &Ray, top: f64, bottom: f64) -> f64 {
    let (top, bottom) = (top.max(bottom), top.min(bottom));
    if ray.is_vertical() || top == bottom {
        // g is increasing in z along a vertical ray.
        return ray.clearance(field, bottom);
    }
    breakpoints(ray, top, bottom)
        .windows(2)
        .map(|w| Piece::new(field, ray, w[0], w[1]).min())
        .fold(f64::INFINITY, f64::min)
}

/// The base-plane points of the S x S rays of texel (column `c`, row `r`): the
/// midpoints of its square's S x S cells, row by row.
pub fn ray_origins(c: usize, r: usize, s: usize) -> impl Iterator<Item = DVec2> {
    (0..s * s).map(move |k| {
        DVec2::new(
            c as f64 + ((k % s) as f64 + 0.5) / s as f64,
            r as f64 + ((k / s) as f64 + 0.5) / s as f64,
        )
    })
}

/// The fraction of the rays towards `v` (`rays_per_side`^2 per level-0 texel, at
/// [`ray_origins`]) whose landing texel differs between a march with `coarse` and one
/// with `fine`; MATH.md's figure is [`MarchSettings::default`] against
/// [`MarchSettings::with_delta`]`(`[`FINE_DELTA`]`)`, Delta = 1/2 against 1/8.
pub fn texel_change_fraction(
    field: &HeightField,
    v: Vec3,
    rays_per_side: usize,
    coarse: &MarchSettings,
    fine: &MarchSettings,
) -> f64 {
    let base = Ray::new(DVec2::ZERO, v);
    let changed: usize = (0..field.height)
        .into_par_iter()
        .map(|r| {
            let mut n = 0;
            for c in 0..field.width {
                for y in ray_origins(c, r, rays_per_side) {
                    let ray = Ray { y, ..base };
                    let a = march(field, &ray, coarse).texel(field);
                    n += usize::from(a != march(field, &ray, fine).texel(field));
                }
            }
            n
        })
        .sum();
    let rays = field.width * field.height * rays_per_side * rays_per_side;
    changed as f64 / rays.max(1) as f64
}
