//! The shadow map of the surface under a directional light, and the shadow-map
//! methods' lookups (MATH.md, "Shadow-map methods").
//!
//! - A surface point p = (x, H(x)) (image coordinates: column, row, height in texel
//!   units) has the light-space coordinate s(p) = p.xy - p.z l.xy / l.z, its projection
//!   along l onto z = 0; on the image, (column - H l.x / l.z, row + H l.y / l.z) (rows
//!   grow down, y up). Its nearness to the light is t_n = (H - H_min) / (H_max - H_min).
//! - **The rasteriser.** The height field is a mesh: a vertex at every texel centre
//!   with its height, two triangles a texel ((c, r), (c+1, r), (c, r+1)) and
//!   ((c+1, r), (c+1, r+1), (c, r+1)), wrapping. Each triangle is projected to light
//!   space and rasterised at the shadow texels' centres (integer image coordinates, on
//!   the map's own grid, wrapping), edges included; a shadow texel keeps the largest
//!   t_n interpolated there (the surface nearest the light). The projection of the
//!   periodic mesh covers the whole torus, so every shadow texel is written.
//! - **Depths** as shadow maps store them: z = 1 - S (the occluder), z_r = 1 - t_n (the
//!   receiver).
//! - **The bias** is slope-scaled: a planar receiver of normal n changes its depth t
//!   along the ray by |n.xy| / (n . l) per texel of light space, about what a tap a
//!   texel away reads; so b = (l.z / (H_max - H_min)) (B0 + min(|n.xy| / (n . l),
//!   SLOPE_CAP)) in z units, with n the heights' own normal, B0 a constant 0.1 texel of
//!   height (the mesh's curvature between taps), and the slope capped at SLOPE_CAP = 2
//!   where the receiver turns edge-on. A receiver facing away (n . l <= 0) gets B0
//!   alone: it is in its own shadow, and a larger bias would light it. These were
//!   chosen on the tests' bumpy field, where they leave 1% to 4% of the texels off V_x
//!   (a larger cap or factor lights receivers just behind a crest, a smaller one
//!   shadows lit slopes). The receiver is moved towards the light by it: the
//!   level-0 test [z_r <= z + b] is [z_r - b <= z], and a level-k footprint is tested
//!   at z_bar = R_k (z_r - b), the mean of its texels' tested depths.
//! - **Lookups** read the map bilinearly at a light-space position, wrapping, in a GPU
//!   sampler's convention: level-k coordinate (s + 1/2) w_k / w - 1/2 for a level-0
//!   image coordinate s. shadow-pcf tests the four taps and weights the answers, as a
//!   comparison sampler does; the filtered methods weight the stored values.

use glam::Vec3;
use rayon::prelude::*;

use super::heights::Heights;
use super::vis::{Lookup, ShadowMapMethod, ShadowMapSettings};
use crate::Result;
use crate::error::Error;
use crate::planes::Planes;
use crate::pyramid;

/// B0 of the bias, in texels of height.
pub const BIAS_CONSTANT: f32 = 0.1;
/// The largest receiver slope |n.xy| / (n . l) the bias scales with.
pub const SLOPE_CAP: f32 = 2.0;

/// The shadow map of a surface under one light.
#[derive(Clone, Debug)]
pub struct ShadowMap {
    pub width: usize,
    pub height: usize,
    /// The occluder depth z = 1 - S of every shadow texel, row-major.
    pub z: Vec<f32>,
    /// The light (unit, l.z > 0).
    pub light: Vec3,
    /// H_min, and H_max - H_min (1 for a flat surface).
    pub h_min: f32,
    pub h_range: f32,
    /// (-l.x / l.z, l.y / l.z): the image shift of a surface point per unit of height.
    pub shift: (f32, f32),
}

impl ShadowMap {
    /// The shadow map of `heights` under `light` (rasterised as the module says).
    pub fn new(heights: &Heights, light: Vec3) -> Result<ShadowMap> {
        let l = light.normalize_or_zero();
        if !(l.z > 0.0) {
            return Err(Error::invalid(
                "a shadow map needs a light above the surface (l.z > 0)".to_string(),
            ));
        }
        let (w, h) = (heights.width, heights.height);
        let (lo, hi) = heights
            .h
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        let range = hi - lo;
        let h_range = if range > 1e-6 { range } else { 1.0 };
        let mut sm = ShadowMap {
            width: w,
            height: h,
            z: Vec::new(),
            light: l,
            h_min: lo,
            h_range,
            shift: (-l.x / l.z, l.y / l.z),
        };
        let s = sm.rasterise(heights);
        sm.z = s.into_iter().map(|t| 1.0 - t.max(0.0)).collect();
        Ok(sm)
    }

    /// t_n of every shadow texel: the mesh rasterised in bands of rows, one buffer a
    /// band, merged by the largest.
    fn rasterise(&self, heights: &Heights) -> Vec<f32> {
        let (w, h) = (self.width, self.height);
        let bands = rayon::current_num_threads().clamp(1, h);
        let rows = h.div_ceil(bands);
        let vertex = |c: usize, r: usize| {
            let hh = heights.at(c as isize, r as isize);
            let (x, y) = self.position(c as f32, r as f32, hh);
            [x, y, self.t_n(hh)]
        };
        (0..bands)
            .into_par_iter()
            .map(|b| {
                let mut buf = vec![f32::NEG_INFINITY; w * h];
                for r in b * rows..((b + 1) * rows).min(h) {
                    for c in 0..w {
                        let (a, bb) = (vertex(c, r), vertex(c + 1, r));
                        let (cc, d) = (vertex(c, r + 1), vertex(c + 1, r + 1));
                        triangle(&mut buf, w, h, a, bb, cc);
                        triangle(&mut buf, w, h, bb, d, cc);
                    }
                }
                buf
            })
            .reduce(
                || vec![f32::NEG_INFINITY; w * h],
                |mut a, b| {
                    a.iter_mut().zip(b).for_each(|(x, y)| *x = x.max(y));
                    a
                },
            )
    }

    /// t_n of a height.
    #[inline]
    pub fn t_n(&self, height: f32) -> f32 {
        (height - self.h_min) / self.h_range
    }

    /// The receiver depth z_r = 1 - t_n of a surface point of height `height`.
    #[inline]
    pub fn receiver_depth(&self, height: f32) -> f32 {
        1.0 - self.t_n(height)
    }

    /// The depth a receiver is tested at: z_r - b, moved towards the light by its bias
    /// (the level-0 test [z_r <= z + b] with b on the receiver's side).
    #[inline]
    pub fn tested_depth(&self, height: f32, bias: f32) -> f32 {
        self.receiver_depth(height) - bias
    }

    /// The light-space coordinate, on the image, of the point at image position
    /// (column `c`, row `r`) of height `height`.
    #[inline]
    pub fn position(&self, c: f32, r: f32, height: f32) -> (f32, f32) {
        (c + height * self.shift.0, r + height * self.shift.1)
    }

    /// The slope-scaled bias of a receiver of normal `n`, in z units.
    pub fn bias(&self, n: Vec3) -> f32 {
        let nl = n.dot(self.light);
        let slope = if nl > 0.0 {
            (n.truncate().length() / nl).min(SLOPE_CAP)
        } else {
            0.0
        };
        self.light.z / self.h_range * (BIAS_CONSTANT + slope)
    }

    /// The level-0 test of texel (c, r) of height `height`, normal `n`: the four
    /// bilinear taps of the map around its light-space coordinate tested against its
    /// receiver depth plus bias, weighted.
    pub fn test(&self, c: usize, r: usize, height: f32, n: Vec3) -> f32 {
        let (sc, sr) = self.position(c as f32, r as f32, height);
        let zr = self.tested_depth(height, self.bias(n));
        bilinear_taps(self.width, self.height, sc, sr)
            .iter()
            .map(|&(i, wt)| if zr <= self.z[i] { wt } else { 0.0 })
            .sum()
    }

    /// The level-0 test of every texel (one channel): V_x as the shadow map sees it.
    pub fn test_plane(&self, heights: &Heights, normals: &[Vec3]) -> Planes {
        let w = self.width;
        Planes::from_fn(w, self.height, 1, |c, r, o| {
            o[0] = self.test(c, r, heights.h[r * w + c], normals[r * w + c]);
        })
    }
}

/// The four bilinear taps (index into a `w` x `h` row-major grid, weight) around the
/// image position (`x`, `y`) (texel centres at integers), wrapping.
#[inline]
pub fn bilinear_taps(w: usize, h: usize, x: f32, y: f32) -> [(usize, f32); 4] {
    let (x0, y0) = (x.floor(), y.floor());
    let (a, b) = (x - x0, y - y0);
    let (wi, hi) = (w as i64, h as i64);
    let (c0, r0) = ((x0 as i64).rem_euclid(wi), (y0 as i64).rem_euclid(hi));
    let (c1, r1) = ((c0 + 1) % wi, (r0 + 1) % hi);
    let at = |c: i64, r: i64| (r * wi + c) as usize;
    [
        (at(c0, r0), (1.0 - a) * (1.0 - b)),
        (at(c1, r0), a * (1.0 - b)),
        (at(c0, r1), (1.0 - a) * b),
        (at(c1, r1), a * b),
    ]
}

/// The level-k position of level-0 image coordinate `s` on an axis of `n0` texels at
/// level 0 and `nk` at level k (a GPU sampler's normalised coordinates).
#[inline]
fn to_level(s: f32, n0: usize, nk: usize) -> f32 {
    (s + 0.5) * nk as f32 / n0 as f32 - 0.5
}

/// Rasterises one projected triangle (x, y, t_n) into `buf` (w x h, wrapping) at the
/// integer positions inside it or on its edges, keeping the largest t_n.
fn triangle(buf: &mut [f32], w: usize, h: usize, p0: [f32; 3], p1: [f32; 3], p2: [f32; 3]) {
    let edge = |a: [f32; 3], b: [f32; 3], x: f32, y: f32| {
        (b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0])
    };
    let area = edge(p0, p1, p2[0], p2[1]);
    if area.abs() < 1e-9 {
        // Edge-on: its points lie on its neighbours' edges, which are drawn.
        return;
    }
    const EPS: f32 = 1e-5;
    let min_x = p0[0].min(p1[0]).min(p2[0]);
    let max_x = p0[0].max(p1[0]).max(p2[0]);
    let min_y = p0[1].min(p1[1]).min(p2[1]);
    let max_y = p0[1].max(p1[1]).max(p2[1]);
    let (wi, hi) = (w as i64, h as i64);
    for iy in (min_y - EPS).ceil() as i64..=(max_y + EPS).floor() as i64 {
        for ix in (min_x - EPS).ceil() as i64..=(max_x + EPS).floor() as i64 {
            let (x, y) = (ix as f32, iy as f32);
            let b0 = edge(p1, p2, x, y) / area;
            let b1 = edge(p2, p0, x, y) / area;
            let b2 = 1.0 - b0 - b1;
            if b0 >= -EPS && b1 >= -EPS && b2 >= -EPS {
                let t = b0 * p0[2] + b1 * p1[2] + b2 * p2[2];
                let i = (iy.rem_euclid(hi) * wi + ix.rem_euclid(wi)) as usize;
                if t > buf[i] {
                    buf[i] = t;
                }
            }
        }
    }
}

/// A shadow-map method's answer at level k.
pub struct LevelVisibility {
    /// V^_k, one channel.
    pub visibility: Planes,
    /// For a filtered method: the same filtered map tested at every level-0 texel's
    /// own light-space coordinate and depth, then reduced: the answer of a bumpy
    /// receiver that no lookup at the mean depth sees. None for shadow-pcf, which tests
    /// every texel already.
    pub own_depth: Option<Planes>,
}

/// V^_k of shadow-map method `m` at level `k` of the surface `heights` (with its
/// `normals`, row-major) under the shadow map `sm` of the same surface.
pub fn evaluate_level(
    m: &ShadowMapMethod,
    ss: &ShadowMapSettings,
    sm: &ShadowMap,
    heights: &Heights,
    normals: &[Vec3],
    k: usize,
) -> LevelVisibility {
    let (w, h) = (sm.width, sm.height);
    if m.lookup == Lookup::Footprint {
        let visibility = pyramid::level_of((w, h), k, 1, |c, r, o| {
            o[0] = sm.test(c, r, heights.h[r * w + c], normals[r * w + c]);
        });
        return LevelVisibility {
            visibility,
            own_depth: None,
        };
    }
    let n = m.floats;
    assert!(n <= 8, "a shadow-map method stores at most 8 floats");
    let stored = pyramid::level_of((w, h), k, n, |c, r, o| (m.encode)(ss, sm.z[r * w + c], o));
    let (wk, hk) = (stored.width, stored.height);
    // Reads the stored level bilinearly at a level-0 image position into `out`.
    let read = |sc: f32, sr: f32, out: &mut [f32]| {
        out.iter_mut().for_each(|v| *v = 0.0);
        for (i, wt) in bilinear_taps(wk, hk, to_level(sc, w, wk), to_level(sr, h, hk)) {
            let t = &stored.data[i * n..(i + 1) * n];
            out.iter_mut().zip(t).for_each(|(o, v)| *o += wt * v);
        }
    };
    let bias = |n: Vec3| if m.biased { sm.bias(n) } else { 0.0 };
    // The receiver: position, height and bias, reduced.
    let receiver = pyramid::level_of((w, h), k, 4, |c, r, o| {
        let i = r * w + c;
        o.copy_from_slice(&[c as f32, r as f32, heights.h[i], bias(normals[i])]);
    });
    let mut visibility = Planes::new(wk, hk, 1);
    visibility
        .data
        .par_iter_mut()
        .zip(receiver.data.par_chunks(4))
        .for_each_init(
            || vec![0.0f32; n],
            |t, (v, rec)| {
                let (sc, sr) = sm.position(rec[0], rec[1], rec[2]);
                read(sc, sr, t);
                *v = (m.eval)(ss, t, sm.tested_depth(rec[2], rec[3]));
            },
        );
    let own_depth = pyramid::level_of((w, h), k, 1, |c, r, o| {
        let i = r * w + c;
        let (sc, sr) = sm.position(c as f32, r as f32, heights.h[i]);
        let mut t = [0.0f32; 8];
        read(sc, sr, &mut t[..n]);
        o[0] = (m.eval)(ss, &t[..n], sm.tested_depth(heights.h[i], bias(normals[i])));
    });
    LevelVisibility {
        visibility,
        own_depth: Some(own_depth),
    }
}

#[cfg(test)]
mod tests;
