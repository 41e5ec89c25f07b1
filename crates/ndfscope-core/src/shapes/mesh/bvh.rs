//! A bounding volume hierarchy over the triangles (the `obvhs` crate's BVH2: PLOC
//! construction with reinsertion, SAH-optimised, and its traversal) and the watertight
//! ray/triangle test (Woop, Benthin & Wald, "Watertight Ray/Triangle Intersection",
//! JCGT 2(1), 2013), which is ours.
//!
//! The triangles' boxes given to the builder are widened by a few ulps of their largest
//! coordinate, so that obvhs's slab test, done in f32, never misses a point on a box's
//! face (the inner nodes' boxes are unions of these): the BVH then finds every hit the
//! triangle test gives, which is what makes the mesh watertight as a whole (tested
//! against a brute-force loop over every triangle, on shared edges and vertices too).
//! Ties in t go to the lower triangle index whatever the traversal's order (a padded
//! box is entered strictly before the hit it holds, so a tying triangle is always
//! tested).
//!
//! Triangle test: the ray's direction is permuted so that its largest component is z
//! (swapping x and y where that component is negative, to keep the winding) and
//! sheared to (0, 0, 1); the corners, relative to o, are sheared alike and the three 2D
//! edge functions U, V, W computed; where one is exactly 0 the three are recomputed in
//! f64. A hit needs them all of one sign (either: both faces are hit) and a non-zero
//! sum det; t = (U Az + V Bz + W Cz) / det and the barycentrics (U, V, W) / det.
//! Rays along a shared edge or through a shared vertex then meet at least one of the
//! triangles around it, never none.

use std::time::Duration;

use glam::Vec3;
use obvhs::aabb::Aabb;
use obvhs::bvh2::Bvh2;
use obvhs::bvh2::builder::build_bvh2;
use obvhs::ray::RayHit;
use obvhs::{Boundable, BvhBuildParams};

use super::MeshHit;

/// A prepared ray: its origin and direction, and the permutation and shear of the
/// watertight test.
pub(super) struct Ray {
    o: Vec3,
    d: Vec3,
    k: [usize; 3],
    s: [f32; 3],
}

impl Ray {
    /// None for a non-finite origin or a zero or non-finite direction.
    pub(super) fn new(o: Vec3, d: Vec3) -> Option<Ray> {
        if !o.is_finite() || !d.is_finite() || d == Vec3::ZERO {
            return None;
        }
        let a = d.abs();
        let kz = if a.x >= a.y && a.x >= a.z {
            0
        } else if a.y >= a.z {
            1
        } else {
            2
        };
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        if d[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        let s = [d[kx] / d[kz], d[ky] / d[kz], 1.0 / d[kz]];
        Some(Ray {
            o,
            d,
            k: [kx, ky, kz],
            s,
        })
    }

    /// The watertight test on triangle `c` (both faces): (t, barycentrics) for t > 0.
    pub(super) fn triangle(&self, c: [Vec3; 3]) -> Option<(f32, Vec3)> {
        let [kx, ky, kz] = self.k;
        let [sx, sy, sz] = self.s;
        let rel = c.map(|p| p - self.o);
        let sh = rel.map(|p| (p[kx] - sx * p[kz], p[ky] - sy * p[kz]));
        let [(ax, ay), (bx, by), (cx, cy)] = sh;
        let mut u = cx * by - cy * bx;
        let mut v = ax * cy - ay * cx;
        let mut w = bx * ay - by * ax;
        if u == 0.0 || v == 0.0 || w == 0.0 {
            let f =
                |p: f32, q: f32, r: f32, s: f32| (p as f64 * q as f64 - r as f64 * s as f64) as f32;
            u = f(cx, by, cy, bx);
            v = f(ax, cy, ay, cx);
            w = f(bx, ay, by, ax);
        }
        if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
            return None;
        }
        let det = u + v + w;
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let (az, bz, cz) = (sz * rel[0][kz], sz * rel[1][kz], sz * rel[2][kz]);
        let t = (u * az + v * bz + w * cz) / det;
        if t.is_nan() || t <= 0.0 || !t.is_finite() {
            return None;
        }
        Some((t, Vec3::new(u, v, w) / det))
    }
}

/// The box widened by a few ulps of its largest coordinate (so that a slab test in f32
/// never misses a point on its face).
fn widened(lo: Vec3, hi: Vec3) -> (Vec3, Vec3) {
    let m = lo.abs().max(hi.abs()).max_element();
    let pad = m * 8.0 * f32::EPSILON + f32::MIN_POSITIVE;
    (lo - Vec3::splat(pad), hi + Vec3::splat(pad))
}

/// A triangle's widened box, as obvhs reads it.
struct TriBox(Aabb);

impl Boundable for TriBox {
    fn aabb(&self) -> Aabb {
        self.0
    }
}

/// The hierarchy (None for no triangle) and the box of every triangle.
pub(super) struct Bvh {
    tree: Option<Bvh2>,
    lo: Vec3,
    hi: Vec3,
}

impl Bvh {
    /// Builds over the triangles' boxes (min, max).
    pub(super) fn build(boxes: &[(Vec3, Vec3)]) -> Bvh {
        let prims: Vec<TriBox> = boxes
            .iter()
            .map(|&(lo, hi)| {
                let (lo, hi) = widened(lo, hi);
                TriBox(Aabb::new(lo.into(), hi.into()))
            })
            .collect();
        let (lo, hi) = prims
            .iter()
            .map(|p| (Vec3::from(p.0.min), Vec3::from(p.0.max)))
            .reduce(|(a, b), (c, d)| (a.min(c), b.max(d)))
            .unwrap_or((Vec3::ZERO, Vec3::ZERO));
        let tree = (!prims.is_empty()).then(|| {
            let mut t = build_bvh2(
                &prims,
                BvhBuildParams::medium_build(),
                &mut Duration::default(),
            );
            // The traversal's stack holds max_depth nodes, and obvhs's fixed-size stack
            // overwrites its top when full (silently missing nodes): a tree deeper than
            // the default (a soup of coincident triangles) gets a stack as deep as it is.
            t.max_depth = (t.depth(0) + 1).max(obvhs::bvh2::DEFAULT_MAX_STACK_DEPTH);
            t
        });
        Bvh { tree, lo, hi }
    }

    /// The box of every triangle (min, max), widened by the few ulps of the build.
    pub(super) fn bounds(&self) -> (Vec3, Vec3) {
        (self.lo, self.hi)
    }

    /// The nearest hit over the triangles that `test` intersects (ties in t to the lower
    /// index).
    pub(super) fn nearest(
        &self,
        ray: &Ray,
        test: impl Fn(u32) -> Option<(f32, Vec3)>,
    ) -> Option<MeshHit> {
        let tree = self.tree.as_ref()?;
        let mut best: Option<MeshHit> = None;
        let mut hit = RayHit::none();
        let r = obvhs::ray::Ray::new_inf(ray.o.into(), ray.d.into());
        tree.ray_traverse(r, &mut hit, |_, id| {
            let i = tree.primitive_indices[id];
            match test(i) {
                Some((t, b)) => {
                    if best.is_none_or(|h| t < h.t || (t == h.t && i < h.tri)) {
                        best = Some(MeshHit { t, tri: i, b });
                    }
                    t
                }
                None => f32::INFINITY,
            }
        });
        best
    }

    /// The depth of the deepest leaf (the root at 0) and the traversal stack's size.
    #[cfg(test)]
    pub(super) fn depth(&self) -> (usize, usize) {
        self.tree
            .as_ref()
            .map_or((0, 0), |t| (t.depth(0), t.max_depth))
    }
}
