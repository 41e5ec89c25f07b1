//! A bounding volume hierarchy over the triangles (binned SAH) and the watertight
//! ray/triangle test (Woop, Benthin & Wald, "Watertight Ray/Triangle Intersection",
//! JCGT 2(1), 2013).
//!
//! Build: each node's triangles are split at the best of 16 bins along each axis of
//! their centroids' box by the surface area heuristic (a traversal step costs 1, a
//! triangle test 1); a node becomes a leaf where no split costs less than testing its
//! triangles (at most 8) or where the centroids coincide. Past depth 40 the split is at
//! the median triangle, so the depth stays under 40 + log2(4 million) < 64, the stack's
//! size. The nodes' boxes are widened by a few ulps so that the slab test, done in f32,
//! is conservative (with the far distance also multiplied by 1 + 2 gamma(3), Ize's
//! "Robust BVH Ray Traversal", JCGT 2(2), 2013): the BVH finds every hit the triangle
//! test gives, which is what makes the mesh watertight as a whole (tested against a
//! brute-force loop over every triangle).
//!
//! Triangle test: the ray's direction is permuted so that its largest component is z
//! (swapping x and y where that component is negative, to keep the winding) and
//! sheared to (0, 0, 1); the corners, relative to o, are sheared alike and the three 2D
//! edge functions U, V, W computed; where one is exactly 0 the three are recomputed in
//! f64. A hit needs them all of one sign (either: both faces are hit) and a non-zero
//! sum det; t = (U Az + V Bz + W Cz) / det and the barycentrics (U, V, W) / det.
//! Rays along a shared edge or through a shared vertex then meet at least one of the
//! triangles around it, never none.

use glam::Vec3;

use super::MeshHit;

/// A prepared ray: the permutation and shear of the watertight test and the slab
/// test's inverse direction.
pub(super) struct Ray {
    o: Vec3,
    k: [usize; 3],
    s: [f32; 3],
    inv_d: Vec3,
}

/// gamma(3) = 3 eps / (1 - 3 eps) (f32).
const GAMMA3: f32 = 3.0 * f32::EPSILON * 0.5 / (1.0 - 3.0 * f32::EPSILON * 0.5);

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
        // 1 / 0 is inf, and (box - o) * inf is NaN where box = o: a finite stand-in.
        let inv = |x: f32| (1.0 / x).clamp(-1e30, 1e30);
        Some(Ray {
            o,
            k: [kx, ky, kz],
            s,
            inv_d: Vec3::new(inv(d.x), inv(d.y), inv(d.z)),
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

    /// The slab test on a box: the entry distance if the ray meets it before `t_max`.
    fn enters(&self, lo: Vec3, hi: Vec3, t_max: f32) -> Option<f32> {
        let t0 = (lo - self.o) * self.inv_d;
        let t1 = (hi - self.o) * self.inv_d;
        let near = t0.min(t1).max_element().max(0.0);
        let far = t0.max(t1).min_element() * (1.0 + 2.0 * GAMMA3);
        (near <= far && near <= t_max).then_some(near)
    }
}

/// One node: its box, and either two children (`count` 0: `first` is the left child,
/// the right follows it) or `count` triangles from `first` in the order list.
#[derive(Clone, Copy, Debug)]
struct Node {
    lo: Vec3,
    hi: Vec3,
    first: u32,
    count: u32,
}

/// The hierarchy: nodes (the root first) and the triangles' order.
pub(super) struct Bvh {
    nodes: Vec<Node>,
    order: Vec<u32>,
}

const BINS: usize = 16;
const MAX_LEAF: usize = 8;
const SAH_DEPTH: usize = 40;
const STACK: usize = 64;

/// Surface area of a box (half of it: only ratios matter).
fn area(lo: Vec3, hi: Vec3) -> f32 {
    let e = (hi - lo).max(Vec3::ZERO);
    e.x * e.y + e.y * e.z + e.z * e.x
}

/// The box widened by a few ulps of its largest coordinate (so that a slab test in f32
/// never misses a point on its face).
fn widened(lo: Vec3, hi: Vec3) -> (Vec3, Vec3) {
    let m = lo.abs().max(hi.abs()).max_element();
    let pad = m * 8.0 * f32::EPSILON + f32::MIN_POSITIVE;
    (lo - Vec3::splat(pad), hi + Vec3::splat(pad))
}

impl Bvh {
    /// Builds over the triangles' boxes (min, max).
    pub(super) fn build(boxes: &[(Vec3, Vec3)]) -> Bvh {
        let mut order: Vec<u32> = (0..boxes.len() as u32).collect();
        let cent: Vec<Vec3> = boxes.iter().map(|(a, b)| (*a + *b) * 0.5).collect();
        let mut nodes = vec![Node {
            lo: Vec3::ZERO,
            hi: Vec3::ZERO,
            first: 0,
            count: boxes.len() as u32,
        }];
        // (node, start, end, depth).
        let mut todo = vec![(0usize, 0usize, boxes.len(), 0usize)];
        while let Some((ni, start, end, depth)) = todo.pop() {
            let items = &mut order[start..end];
            let (mut lo, mut hi) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
            let (mut clo, mut chi) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
            for &i in items.iter() {
                let (a, b) = boxes[i as usize];
                lo = lo.min(a);
                hi = hi.max(b);
                clo = clo.min(cent[i as usize]);
                chi = chi.max(cent[i as usize]);
            }
            if items.is_empty() {
                (lo, hi) = (Vec3::ZERO, Vec3::ZERO);
            }
            let (wlo, whi) = widened(lo, hi);
            nodes[ni] = Node {
                lo: wlo,
                hi: whi,
                first: start as u32,
                count: items.len() as u32,
            };
            let n = items.len();
            if n <= 1 {
                continue;
            }
            let split = if depth >= SAH_DEPTH {
                None
            } else {
                sah_split(items, boxes, &cent, clo, chi, area(lo, hi))
            };
            let mid = match split {
                Some(s) => {
                    let m = partition(items, |i| s.left(cent[i as usize]));
                    if m == 0 || m == n { n / 2 } else { m }
                }
                None if n <= MAX_LEAF => continue,
                None => {
                    // The median along the widest axis of the centroids.
                    let axis = (chi - clo).max_position();
                    items.select_nth_unstable_by(n / 2, |a, b| {
                        cent[*a as usize][axis].total_cmp(&cent[*b as usize][axis])
                    });
                    n / 2
                }
            };
            let left = nodes.len();
            nodes.push(nodes[ni]);
            nodes.push(nodes[ni]);
            nodes[ni].first = left as u32;
            nodes[ni].count = 0;
            todo.push((left, start, start + mid, depth + 1));
            todo.push((left + 1, start + mid, end, depth + 1));
        }
        Bvh { nodes, order }
    }

    /// The root's box (min, max), unwidened only up to the few ulps of the build.
    pub(super) fn bounds(&self) -> (Vec3, Vec3) {
        (self.nodes[0].lo, self.nodes[0].hi)
    }

    /// The nearest hit over the triangles that `test` intersects (ties in t to the lower
    /// index).
    pub(super) fn nearest(
        &self,
        ray: &Ray,
        test: impl Fn(u32) -> Option<(f32, Vec3)>,
    ) -> Option<MeshHit> {
        let mut best: Option<MeshHit> = None;
        let mut t_max = f32::INFINITY;
        let root = &self.nodes[0];
        if self.order.is_empty() || ray.enters(root.lo, root.hi, t_max).is_none() {
            return None;
        }
        let mut stack = [0u32; STACK];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let node = &self.nodes[stack[top] as usize];
            // Re-checked: t_max may have fallen since it was pushed.
            if ray.enters(node.lo, node.hi, t_max).is_none() {
                continue;
            }
            if node.count > 0 {
                let s = node.first as usize;
                for &i in &self.order[s..s + node.count as usize] {
                    if let Some((t, b)) = test(i)
                        && (t < t_max || (t == t_max && best.is_some_and(|h| i < h.tri)))
                    {
                        t_max = t;
                        best = Some(MeshHit { t, tri: i, b });
                    }
                }
                continue;
            }
            let (l, r) = (node.first, node.first + 1);
            let (nl, nr) = (&self.nodes[l as usize], &self.nodes[r as usize]);
            let el = ray.enters(nl.lo, nl.hi, t_max);
            let er = ray.enters(nr.lo, nr.hi, t_max);
            // The nearer child on top of the stack.
            let mut push = |i: u32| {
                stack[top] = i;
                top += 1;
            };
            match (el, er) {
                (Some(a), Some(b)) if a <= b => {
                    push(r);
                    push(l);
                }
                (Some(_), Some(_)) => {
                    push(l);
                    push(r);
                }
                (Some(_), None) => push(l),
                (None, Some(_)) => push(r),
                (None, None) => {}
            }
        }
        best
    }

    /// The depth of the deepest leaf (the root at 0).
    #[cfg(test)]
    pub(super) fn depth(&self) -> usize {
        let mut deepest = 0;
        let mut todo = vec![(0usize, 0usize)];
        while let Some((i, d)) = todo.pop() {
            deepest = deepest.max(d);
            let n = &self.nodes[i];
            if n.count == 0 {
                todo.push((n.first as usize, d + 1));
                todo.push((n.first as usize + 1, d + 1));
            }
        }
        deepest
    }
}

/// A split plane between two bins along an axis of the centroids' box.
#[derive(Clone, Copy)]
struct Split {
    axis: usize,
    origin: f32,
    scale: f32,
    bin: usize,
}

impl Split {
    fn bin_of(origin: f32, scale: f32, c: f32) -> usize {
        (((c - origin) * scale) as usize).min(BINS - 1)
    }
    /// Whether a centroid goes to the left child (a bin below the plane's).
    fn left(&self, c: Vec3) -> bool {
        Split::bin_of(self.origin, self.scale, c[self.axis]) < self.bin
    }
}

/// The best binned SAH split if it costs less than a leaf of these triangles (or if they
/// are more than a leaf may hold).
fn sah_split(
    items: &[u32],
    boxes: &[(Vec3, Vec3)],
    cent: &[Vec3],
    clo: Vec3,
    chi: Vec3,
    parent_area: f32,
) -> Option<Split> {
    let n = items.len();
    let mut best: Option<(f32, Split)> = None;
    for axis in 0..3 {
        let (a0, a1) = (clo[axis], chi[axis]);
        if a1.is_nan() || a0.is_nan() || a1 <= a0 {
            continue;
        }
        let scale = BINS as f32 / (a1 - a0);
        let bin_of = |c: f32| Split::bin_of(a0, scale, c);
        let mut count = [0usize; BINS];
        let mut blo = [Vec3::INFINITY; BINS];
        let mut bhi = [Vec3::NEG_INFINITY; BINS];
        for &i in items {
            let b = bin_of(cent[i as usize][axis]);
            count[b] += 1;
            blo[b] = blo[b].min(boxes[i as usize].0);
            bhi[b] = bhi[b].max(boxes[i as usize].1);
        }
        // Areas and counts of the bins left of each plane, then right.
        let mut left = [(0.0f32, 0usize); BINS];
        let (mut lo, mut hi, mut c) = (Vec3::INFINITY, Vec3::NEG_INFINITY, 0);
        for b in 0..BINS - 1 {
            lo = lo.min(blo[b]);
            hi = hi.max(bhi[b]);
            c += count[b];
            left[b] = (if c > 0 { area(lo, hi) } else { 0.0 }, c);
        }
        let (mut lo, mut hi, mut c) = (Vec3::INFINITY, Vec3::NEG_INFINITY, 0);
        for b in (1..BINS).rev() {
            lo = lo.min(blo[b]);
            hi = hi.max(bhi[b]);
            c += count[b];
            let (la, lc) = left[b - 1];
            if lc == 0 || c == 0 {
                continue;
            }
            let cost = 1.0 + (la * lc as f32 + area(lo, hi) * c as f32) / parent_area.max(1e-30);
            if best.is_none_or(|(bc, _)| cost < bc) {
                let split = Split {
                    axis,
                    origin: a0,
                    scale,
                    bin: b,
                };
                best = Some((cost, split));
            }
        }
    }
    let (cost, split) = best?;
    (cost < n as f32 || n > MAX_LEAF).then_some(split)
}

/// Moves the items for which `left` holds to the front; returns how many they are.
fn partition(items: &mut [u32], left: impl Fn(u32) -> bool) -> usize {
    let mut m = 0;
    for j in 0..items.len() {
        if left(items[j]) {
            items.swap(m, j);
            m += 1;
        }
    }
    m
}
