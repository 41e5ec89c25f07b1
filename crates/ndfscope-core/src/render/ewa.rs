//! EWA lookups (Heckbert 1989, "Fundamentals of texture mapping and image warping";
//! the form of pbrt's `MIPMap::EWA`): an elliptical Gaussian over the MIP pyramid, the
//! pixel's Gaussian filter ([`crate::render::PixelFilter::Gaussian`]) mapped to the
//! texture by the local derivatives.
//!
//! With `dx`, `dy` the level-0 texel-coordinate derivatives of one pixel step, the
//! pixel's disc of radius 1 maps to the ellipse q^T A^-1 q <= 1, A = dx dx^T + dy dy^T;
//! a point at ellipse radius r (r^2 = q^T A^-1 q) has weight exp(-2 r^2), which is the
//! pixel filter's exp(-r_px^2 / (2 sigma^2)), sigma = 1/2 pixel, truncated at r = 1.
//!
//! - Eccentricity: when the major semi-axis exceeds `max_aniso` times the minor, the
//!   minor is lengthened to major / `max_aniso` (the cost stays bounded, as the GPU's
//!   anisotropy clamp bounds its probes).
//! - Level: lod = log2(minor semi-axis in level-0 texels), clamped to the pyramid; the
//!   ellipse is filtered at levels floor(lod) and the next, weights 1 - f and f, as
//!   trilinear filtering blends levels.
//! - At each level the ellipse is expressed in that level's texels, and its semi-axes
//!   are made at least one texel long (the texel's own reconstruction: a footprint
//!   smaller than a texel reads the texels around it, never none) and at most the
//!   level's side (where the level of detail is clamped to the top of the pyramid a
//!   footprint can be far larger than the level; wrapped over it, it averages the whole
//!   level either way, and the taps stay at most about 3 per texel of the level).
//! - Taps: every texel whose centre lies strictly inside the ellipse, weight
//!   exp(-2 r^2), normalised to sum to the level's weight; wrapping at the borders.
//!
//! The WGSL pane shader (`ewa_walk` in the GPU crate's pane.wgsl) follows the same
//! steps, operation for operation.

use crate::pyramid;
use crate::pyramid::Tap;
use glam::Vec2;

/// The Gaussian's falloff: weight exp(-ALPHA r^2) at ellipse radius r.
pub const ALPHA: f32 = 2.0;

/// A symmetric 2x2 matrix [[a, b], [b, c]].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sym2 {
    pub a: f32,
    pub b: f32,
    pub c: f32,
}

impl Sym2 {
    /// dx dx^T + dy dy^T.
    pub fn of_derivatives(dx: Vec2, dy: Vec2) -> Sym2 {
        Sym2 {
            a: dx.x * dx.x + dy.x * dy.x,
            b: dx.x * dx.y + dy.x * dy.y,
            c: dx.y * dx.y + dy.y * dy.y,
        }
    }

    /// Eigenvalues (larger first) and the unit eigenvector of the larger.
    pub fn eigen(&self) -> (f32, f32, Vec2) {
        let m = 0.5 * (self.a + self.c);
        let d = (0.25 * (self.a - self.c) * (self.a - self.c) + self.b * self.b).sqrt();
        let (l1, l2) = (m + d, (m - d).max(0.0));
        let e = if self.b.abs() > 1e-12 * (self.a.abs() + self.c.abs()) && self.b != 0.0 {
            Vec2::new(l1 - self.c, self.b).normalize_or(Vec2::X)
        } else if self.a >= self.c {
            Vec2::X
        } else {
            Vec2::Y
        };
        (l1, l2, e)
    }

    /// l1 e e^T + l2 e' e'^T, e' = e turned a quarter.
    pub fn from_eigen(l1: f32, l2: f32, e: Vec2) -> Sym2 {
        let f = Vec2::new(-e.y, e.x);
        Sym2 {
            a: l1 * e.x * e.x + l2 * f.x * f.x,
            b: l1 * e.x * e.y + l2 * f.x * f.y,
            c: l1 * e.y * e.y + l2 * f.y * f.y,
        }
    }

    /// This with its eigenvalues clamped to [min, max].
    pub fn clamped(&self, min: f32, max: f32) -> Sym2 {
        let (l1, l2, e) = self.eigen();
        Sym2::from_eigen(l1.clamp(min, max), l2.clamp(min, max), e)
    }

    pub fn det(&self) -> f32 {
        self.a * self.c - self.b * self.b
    }
}

/// The ellipse's covariance A after the eccentricity clamp, and its level of detail
/// (log2 of the minor semi-axis); None when a derivative is not finite (a neighbour's
/// ray misses the plane: the footprint is unbounded).
pub fn footprint(dx: Vec2, dy: Vec2, max_aniso: u32) -> Option<(Sym2, f32)> {
    if !dx.is_finite() || !dy.is_finite() {
        return None;
    }
    let (l1, l2, e) = Sym2::of_derivatives(dx, dy).eigen();
    let major = l1.sqrt().max(1e-6);
    let minor = l2.sqrt().max(major / max_aniso.max(1) as f32);
    Some((
        Sym2::from_eigen(major * major, minor * minor, e),
        minor.log2(),
    ))
}

/// The EWA taps at level-0 texel coordinates `t` for derivatives `dx`, `dy`, appended
/// to `out`, over a `map_w` x `map_h` map of `levels` levels. An unbounded footprint
/// reads the top of the pyramid.
#[allow(clippy::too_many_arguments)]
pub fn taps(
    map_w: usize,
    map_h: usize,
    levels: usize,
    t: Vec2,
    dx: Vec2,
    dy: Vec2,
    max_aniso: u32,
    out: &mut Vec<Tap>,
) {
    let top = levels.max(1) - 1;
    let Some((cov, lod)) = footprint(dx, dy, max_aniso) else {
        let (tw, th) = pyramid::level_size(map_w, map_h, top);
        level_taps(
            map_w,
            map_h,
            (tw, th),
            top,
            t,
            &Sym2 {
                a: 0.0,
                b: 0.0,
                c: 0.0,
            },
            1.0,
            out,
        );
        return;
    };
    let lod = lod.clamp(0.0, top as f32);
    let k0 = lod.floor() as usize;
    let k1 = (k0 + 1).min(top);
    let f = lod - k0 as f32;
    for (k, wk) in [(k0, 1.0 - f), (k1, f)] {
        if wk <= 0.0 {
            continue;
        }
        let size = pyramid::level_size(map_w, map_h, k);
        level_taps(map_w, map_h, size, k, t, &cov, wk, out);
    }
}

/// The taps of one level, weights summing to `wk`.
#[allow(clippy::too_many_arguments)]
fn level_taps(
    map_w: usize,
    map_h: usize,
    (w, h): (usize, usize),
    k: usize,
    t: Vec2,
    cov: &Sym2,
    wk: f32,
    out: &mut Vec<Tap>,
) {
    // The ellipse in level-k texels, centres at integers.
    let (sx, sy) = (w as f32 / map_w as f32, h as f32 / map_h as f32);
    let side = w.max(h) as f32;
    let ck = Sym2 {
        a: cov.a * sx * sx,
        b: cov.b * sx * sy,
        c: cov.c * sy * sy,
    }
    .clamped(1.0, side * side);
    let det = ck.det();
    // The inverse, the quadratic form of the ellipse.
    let (ma, mb, mc) = (ck.c / det, -ck.b / det, ck.a / det);
    let centre = Vec2::new(t.x * sx - 0.5, t.y * sy - 0.5);
    let ry = ck.c.sqrt();
    let start = out.len();
    let mut sum = 0.0f32;
    let (j0, j1) = (
        (centre.y - ry).ceil() as i64,
        (centre.y + ry).floor() as i64,
    );
    for j in j0..=j1 {
        let qy = j as f32 - centre.y;
        // ma qx^2 + 2 mb qx qy + mc qy^2 < 1.
        let disc = mb * mb * qy * qy - ma * (mc * qy * qy - 1.0);
        if disc <= 0.0 {
            continue;
        }
        let s = disc.sqrt();
        let (x0, x1) = ((-mb * qy - s) / ma, (-mb * qy + s) / ma);
        let (i0, i1) = (
            (centre.x + x0).ceil() as i64,
            (centre.x + x1).floor() as i64,
        );
        for i in i0..=i1 {
            let qx = i as f32 - centre.x;
            let r2 = ma * qx * qx + 2.0 * mb * qx * qy + mc * qy * qy;
            if r2 >= 1.0 {
                continue;
            }
            let wt = (-ALPHA * r2).exp();
            sum += wt;
            let xi = i.rem_euclid(w as i64) as usize;
            let yi = j.rem_euclid(h as i64) as usize;
            out.push((k, xi, yi, wt));
        }
    }
    if sum > 0.0 {
        for tap in &mut out[start..] {
            tap.3 *= wk / sum;
        }
    } else {
        // Not reached (a disc of radius 1 holds a texel centre); the nearest texel.
        let xi = (centre.x.round() as i64).rem_euclid(w as i64) as usize;
        let yi = (centre.y.round() as i64).rem_euclid(h as i64) as usize;
        out.push((k, xi, yi, wk));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sum(t: &[Tap]) -> f32 {
        t.iter().map(|t| t.3).sum()
    }

    /// The taps at `t` of a 256x256 map (9 levels), eccentricity clamped to 16.
    fn taps_256(t: Vec2, dx: Vec2, dy: Vec2) -> Vec<Tap> {
        let mut out = Vec::new();
        taps(256, 256, 9, t, dx, dy, 16, &mut out);
        out
    }

    /// Weights sum to 1 and every tap lies in its level, for isotropic, anisotropic,
    /// clamped, tiny and unbounded footprints.
    #[test]
    fn weights_sum_to_one() {
        let cases = [
            (Vec2::new(1.0, 0.0), Vec2::new(0.0, 1.0)),
            (Vec2::new(3.0, 1.0), Vec2::new(-0.5, 2.0)),
            (Vec2::new(40.0, 0.0), Vec2::new(0.0, 0.5)),
            (Vec2::new(0.01, 0.0), Vec2::new(0.0, 0.01)),
            (Vec2::new(f32::INFINITY, 0.0), Vec2::new(0.0, 1.0)),
            (Vec2::new(1e4, 3e3), Vec2::new(2e3, 5e3)),
            // Near the horizon: finite, far larger than the map.
            (Vec2::new(3e7, 1e3), Vec2::new(-2e6, 4e7)),
        ];
        for (dx, dy) in cases {
            for aniso in [1, 4, 16] {
                let mut out = Vec::new();
                taps(64, 32, 7, Vec2::new(10.3, -5.7), dx, dy, aniso, &mut out);
                // At most about 3 taps per texel of the levels read (pi (2 side)^2 / side^2
                // for an ellipse clamped to the level's side, two levels).
                assert!(
                    !out.is_empty() && out.len() <= 2 * 13 * 64 * 32,
                    "{}",
                    out.len()
                );
                assert!(
                    (sum(&out) - 1.0).abs() < 1e-5,
                    "{dx} {dy} {aniso}: {}",
                    sum(&out)
                );
                for &(k, x, y, w) in &out {
                    let (lw, lh) = pyramid::level_size(64, 32, k);
                    assert!(x < lw && y < lh && w > 0.0 && k < 7);
                }
            }
        }
    }

    /// An isotropic footprint of 4 texels per pixel step: lod 2 exactly, one level, a
    /// disc of one level-2 texel about the centre (32.25, 16.25) in level-2 texels, which
    /// holds three texel centres, weighted exp(-2 d^2) and normalised.
    #[test]
    fn isotropic_footprint_reads_its_level() {
        let out = taps_256(
            Vec2::new(131.0, 67.0),
            Vec2::new(4.0, 0.0),
            Vec2::new(0.0, 4.0),
        );
        assert!(out.iter().all(|t| t.0 == 2));
        let mut got: Vec<(usize, usize, f32)> = out.iter().map(|t| (t.1, t.2, t.3)).collect();
        got.sort_by(|a, b| (a.0, a.1).cmp(&(b.0, b.1)));
        let (w0, w1) = ((-ALPHA * 0.125f32).exp(), (-ALPHA * 0.625f32).exp());
        let n = w0 + 2.0 * w1;
        let expect = [(32, 16, w0 / n), (32, 17, w1 / n), (33, 16, w1 / n)];
        assert_eq!(got.len(), 3, "{got:?}");
        for (g, e) in got.iter().zip(expect) {
            assert!(
                g.0 == e.0 && g.1 == e.1 && (g.2 - e.2).abs() < 1e-6,
                "{got:?}"
            );
        }
    }

    /// An 8:1 footprint along x with aniso 16: lod = log2 of the minor semi-axis (1
    /// texel, level 0), and the taps spread 8 texels either way along x, symmetric.
    #[test]
    fn anisotropic_footprint_follows_its_major_axis() {
        let out = taps_256(
            Vec2::new(100.5, 100.5),
            Vec2::new(8.0, 0.0),
            Vec2::new(0.0, 1.0),
        );
        assert!(out.iter().all(|t| t.0 == 0));
        let xs: Vec<usize> = out.iter().map(|t| t.1).collect();
        assert_eq!(*xs.iter().min().unwrap(), 93);
        assert_eq!(*xs.iter().max().unwrap(), 107);
        let ys: Vec<usize> = out.iter().map(|t| t.2).collect();
        assert!(ys.iter().all(|&y| y == 100), "{ys:?}");
        // Clamped to 4: the minor becomes 2 texels, lod 1.
        let (_, lod) = footprint(Vec2::new(8.0, 0.0), Vec2::new(0.0, 1.0), 4).unwrap();
        assert!((lod - 1.0).abs() < 1e-6);
    }

    /// The weights follow exp(-2 r^2): the ratio of two taps on the major axis.
    #[test]
    fn weights_are_the_gaussian() {
        let out = taps_256(
            Vec2::new(100.5, 100.5),
            Vec2::new(8.0, 0.0),
            Vec2::new(0.0, 1.0),
        );
        let w = |x: usize| out.iter().find(|t| t.1 == x).unwrap().3;
        // r = |x - 100| / 8 along the major axis.
        let expect = (-ALPHA * (4.0f32 / 8.0).powi(2)).exp();
        assert!((w(104) / w(100) - expect).abs() < 1e-5);
    }

    #[test]
    fn eigen_decomposition_round_trips() {
        let s = Sym2::of_derivatives(Vec2::new(3.0, 1.0), Vec2::new(-0.5, 2.0));
        let (l1, l2, e) = s.eigen();
        let r = Sym2::from_eigen(l1, l2, e);
        assert!((r.a - s.a).abs() < 1e-4 && (r.b - s.b).abs() < 1e-4 && (r.c - s.c).abs() < 1e-4);
        assert!(l1 >= l2 && (l1 * l2 - s.det()).abs() < 1e-3);
    }
}
