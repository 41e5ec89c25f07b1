//! The environment image: an equirectangular RGB radiance map, its directions and solid
//! angles, lookups, rotation about z and resampling (see the module docs of
//! [`crate::lighting`] for the conventions).

use crate::error::{Error, Result};
use crate::planes::Planes;
use glam::Vec3;
use std::f64::consts::PI;

/// Largest side of an environment made by [`Environment::resized`] (a file's size is
/// checked against the maps' limits when it is loaded).
pub const MAX_ENV_SIDE: usize = 8192;

/// An equirectangular RGB radiance image, W x H texels of linear f32 radiance, row 0 at
/// the zenith (+z), in the tangent frame of the plane.
#[derive(Clone, Debug, PartialEq)]
pub struct Environment {
    pub width: usize,
    pub height: usize,
    /// Row-major, `texels[j * width + i]`; finite and non-negative.
    pub texels: Vec<Vec3>,
    /// Where it came from: a path, "builtin:sky", with what was done to it.
    pub source: String,
    /// Texel channels that were NaN, infinite or negative in the source and were set to 0.
    pub repaired: usize,
}

/// The direction of continuous image coordinates (u, v) in [0, 1]^2 (u along a row, v
/// down the image): phi = pi - 2 pi u, theta = pi v from the zenith.
#[inline]
pub fn uv_direction(u: f64, v: f64) -> Vec3 {
    let phi = PI - 2.0 * PI * u;
    let theta = PI * v;
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = phi.sin_cos();
    Vec3::new((st * cp) as f32, (st * sp) as f32, ct as f32)
}

/// The image coordinates (u in [0, 1), v in [0, 1]) of a unit direction.
#[inline]
pub fn direction_uv(d: Vec3) -> (f64, f64) {
    let (x, y, z) = (d.x as f64, d.y as f64, d.z as f64);
    let phi = y.atan2(x);
    let u = ((PI - phi) / (2.0 * PI)).rem_euclid(1.0);
    let v = z.clamp(-1.0, 1.0).acos() / PI;
    (u, v)
}

/// The direction of the centre of texel (i, j) of a W x H environment.
#[inline]
pub fn texel_direction(w: usize, h: usize, i: usize, j: usize) -> Vec3 {
    uv_direction((i as f64 + 0.5) / w as f64, (j as f64 + 0.5) / h as f64)
}

/// cos theta at the top edge of row j of an environment H rows high (row H: the bottom
/// edge of the last row, -1).
#[inline]
pub fn row_edge_cos(h: usize, j: usize) -> f64 {
    if j == 0 {
        1.0
    } else if j >= h {
        -1.0
    } else if 2 * j == h {
        0.0
    } else {
        (PI * j as f64 / h as f64).cos()
    }
}

/// Solid angle of one texel of row j of a W x H environment:
/// (2 pi / W)(cos theta_top - cos theta_bottom). Summed over all texels: 4 pi.
#[inline]
pub fn texel_solid_angle(w: usize, h: usize, j: usize) -> f64 {
    2.0 * PI / w as f64 * (row_edge_cos(h, j) - row_edge_cos(h, j + 1))
}

/// Whether row j lies above the horizon (its centre has theta < pi / 2): the rows the
/// clipped environment E' keeps. With an odd H the equator row is dropped.
#[inline]
pub fn row_above_horizon(h: usize, j: usize) -> bool {
    2 * j + 1 < h
}

impl Environment {
    /// An environment of `texels` (row-major). Non-finite or negative channels are set
    /// to 0 and counted in [`Environment::repaired`]. Errors on an empty size or a
    /// texel count that does not match.
    pub fn new(
        width: usize,
        height: usize,
        mut texels: Vec<Vec3>,
        source: impl Into<String>,
    ) -> Result<Self> {
        let source = source.into();
        if width == 0 || height == 0 {
            return Err(Error::invalid(format!(
                "{source}: the environment is {width}x{height} texels: it has no texels"
            )));
        }
        if texels.len() != width * height {
            return Err(Error::invalid(format!(
                "{source}: {} texels for a {width}x{height} environment",
                texels.len()
            )));
        }
        let mut repaired = 0;
        for t in &mut texels {
            for c in [&mut t.x, &mut t.y, &mut t.z] {
                if !(c.is_finite() && *c >= 0.0) {
                    *c = 0.0;
                    repaired += 1;
                }
            }
        }
        Ok(Environment {
            width,
            height,
            texels,
            source,
            repaired,
        })
    }

    /// Radiance of texel (i, j).
    #[inline]
    pub fn at(&self, i: usize, j: usize) -> Vec3 {
        self.texels[j * self.width + i]
    }

    /// Direction of the centre of texel (i, j).
    #[inline]
    pub fn direction(&self, i: usize, j: usize) -> Vec3 {
        texel_direction(self.width, self.height, i, j)
    }

    /// Solid angle of each texel of row j.
    #[inline]
    pub fn solid_angle(&self, j: usize) -> f64 {
        texel_solid_angle(self.width, self.height, j)
    }

    /// Total power sum E dOmega over the whole sphere (f64 sums, per channel).
    pub fn power(&self) -> [f64; 3] {
        let mut s = [0.0f64; 3];
        for j in 0..self.height {
            let dw = self.solid_angle(j);
            for i in 0..self.width {
                let e = self.at(i, j);
                s[0] += e.x as f64 * dw;
                s[1] += e.y as f64 * dw;
                s[2] += e.z as f64 * dw;
            }
        }
        s
    }

    /// The clipped environment E' = E [l.z > 0]: the rows below the horizon set to 0
    /// (see [`row_above_horizon`]).
    pub fn clipped(&self) -> Environment {
        let mut out = self.clone();
        for j in 0..self.height {
            if !row_above_horizon(self.height, j) {
                out.texels[j * self.width..(j + 1) * self.width].fill(Vec3::ZERO);
            }
        }
        out.source = format!("{} (clipped at the horizon)", self.source);
        out
    }

    /// Bilinear lookup at a unit direction between texel centres: wrapping along a row,
    /// clamped to the first and last rows at the poles.
    pub fn lookup(&self, d: Vec3) -> Vec3 {
        let (u, v) = direction_uv(d);
        let (w, h) = (self.width, self.height);
        let x = u * w as f64 - 0.5;
        let y = (v * h as f64 - 0.5).clamp(0.0, (h - 1) as f64);
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = ((x - x0) as f32, (y - y0) as f32);
        let i0 = (x0 as i64).rem_euclid(w as i64) as usize;
        let i1 = (i0 + 1) % w;
        let j0 = y0 as usize;
        let j1 = (j0 + 1).min(h - 1);
        let a = self.at(i0, j0).lerp(self.at(i1, j0), fx);
        let b = self.at(i0, j1).lerp(self.at(i1, j1), fx);
        a.lerp(b, fy)
    }

    /// The environment rotated about z by `deg` degrees (counter-clockwise seen from
    /// above: what was at azimuth phi is then at phi + deg). Each row is resampled by
    /// linear interpolation between its texels (periodic); a multiple of 360 / W degrees
    /// moves the texels exactly.
    pub fn rotated(&self, deg: f64) -> Environment {
        let w = self.width;
        // phi = pi - 2 pi u: a rotation by +deg reads the old image at u + deg / 360.
        let shift = (deg / 360.0 * w as f64).rem_euclid(w as f64);
        let s0 = shift.floor();
        let f = (shift - s0) as f32;
        let s0 = s0 as usize;
        let mut texels = Vec::with_capacity(self.texels.len());
        for j in 0..self.height {
            for i in 0..w {
                let a = self.at((i + s0) % w, j);
                let b = self.at((i + s0 + 1) % w, j);
                texels.push(if f == 0.0 { a } else { a.lerp(b, f) });
            }
        }
        Environment {
            width: w,
            height: self.height,
            texels,
            source: format!("{} rotated {deg} degrees", self.source),
            repaired: self.repaired,
        }
    }

    /// The environment resampled to `w` x `h`, each axis on its own: an axis that
    /// shrinks (or keeps its size) takes the area-weighted box of the texels it covers
    /// (along a row weighted by the overlap in u, down a column by the overlap in cos
    /// theta, so that the total power sum E dOmega is kept exactly up to rounding); an
    /// axis that grows interpolates linearly between texel centres (periodic along a
    /// row, clamped at the poles), which keeps the radiance smooth but not the power
    /// exactly. Errors on an empty size or a side above [`MAX_ENV_SIDE`].
    pub fn resized(&self, w: usize, h: usize) -> Result<Environment> {
        if w == 0 || h == 0 || w > MAX_ENV_SIDE || h > MAX_ENV_SIDE {
            return Err(Error::invalid(format!(
                "environment size {w}x{h}: each side must be 1..={MAX_ENV_SIDE}"
            )));
        }
        if (w, h) == (self.width, self.height) {
            return Ok(self.clone());
        }
        let cols = resample_columns(self, w);
        let texels = resample_rows(&cols, w, self.height, h);
        Ok(Environment {
            width: w,
            height: h,
            texels,
            source: format!("{} resized to {w}x{h}", self.source),
            repaired: self.repaired,
        })
    }

    /// As RGB planes (row 0 the zenith), for writing.
    pub fn to_planes(&self) -> Planes {
        Planes {
            width: self.width,
            height: self.height,
            channels: 3,
            data: self.texels.iter().flat_map(|t| t.to_array()).collect(),
        }
    }

    /// An environment from RGB planes (see [`Environment::new`] for the repairs).
    pub fn from_planes(p: &Planes, source: impl Into<String>) -> Result<Self> {
        let source = source.into();
        if p.channels < 3 {
            return Err(Error::invalid(format!(
                "{source}: {} channels, an environment needs RGB",
                p.channels
            )));
        }
        let texels = p
            .data
            .chunks_exact(p.channels)
            .map(|c| Vec3::new(c[0], c[1], c[2]))
            .collect();
        Environment::new(p.width, p.height, texels, source)
    }
}

/// Each row resampled from `env.width` to `w` texels (box when shrinking, linear when
/// growing); the rows keep their count.
fn resample_columns(env: &Environment, w: usize) -> Vec<Vec3> {
    let sw = env.width;
    let mut out = Vec::with_capacity(w * env.height);
    for j in 0..env.height {
        let row = &env.texels[j * sw..(j + 1) * sw];
        if w <= sw {
            let s = sw as f64 / w as f64;
            for i in 0..w {
                let (a, b) = (i as f64 * s, (i + 1) as f64 * s);
                let mut acc = Vec3::ZERO;
                let mut c = a.floor() as usize;
                while (c as f64) < b && c < sw {
                    let ov = (b.min(c as f64 + 1.0) - a.max(c as f64)).max(0.0);
                    acc += row[c] * (ov / s) as f32;
                    c += 1;
                }
                out.push(acc);
            }
        } else {
            for i in 0..w {
                let x = (i as f64 + 0.5) * sw as f64 / w as f64 - 0.5;
                let x0 = x.floor();
                let f = (x - x0) as f32;
                let i0 = (x0 as i64).rem_euclid(sw as i64) as usize;
                out.push(row[i0].lerp(row[(i0 + 1) % sw], f));
            }
        }
    }
    out
}

/// Rows of `w`-wide data resampled from `sh` to `h` rows: box weighted by the overlap
/// in cos theta when shrinking, linear in theta between row centres when growing.
fn resample_rows(src: &[Vec3], w: usize, sh: usize, h: usize) -> Vec<Vec3> {
    let mut out = vec![Vec3::ZERO; w * h];
    for j in 0..h {
        let dst = &mut out[j * w..(j + 1) * w];
        if h <= sh {
            let (top, bottom) = (row_edge_cos(h, j), row_edge_cos(h, j + 1));
            let total = top - bottom;
            // Source rows whose theta range overlaps this one's.
            let s = sh as f64 / h as f64;
            let first = (j as f64 * s).floor() as usize;
            let last = (((j + 1) as f64 * s).ceil() as usize).min(sh);
            for r in first..last {
                let (ct, cb) = (row_edge_cos(sh, r), row_edge_cos(sh, r + 1));
                let ov = (top.min(ct) - bottom.max(cb)).max(0.0);
                if ov <= 0.0 {
                    continue;
                }
                let wgt = (ov / total) as f32;
                for (d, s) in dst.iter_mut().zip(&src[r * w..(r + 1) * w]) {
                    *d += *s * wgt;
                }
            }
        } else {
            let y = ((j as f64 + 0.5) * sh as f64 / h as f64 - 0.5).clamp(0.0, (sh - 1) as f64);
            let y0 = y.floor() as usize;
            let y1 = (y0 + 1).min(sh - 1);
            let f = (y - y0 as f64) as f32;
            for (i, d) in dst.iter_mut().enumerate() {
                *d = src[y0 * w + i].lerp(src[y1 * w + i], f);
            }
        }
    }
    out
}
