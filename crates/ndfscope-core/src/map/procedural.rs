//! Builtin procedural surfaces: deterministic normal maps (and a colour map for
//! `tiles`) made by the project's own code, at any size.
//!
//! Every feature is defined relative to the image, not in texels, so a surface looks
//! the same at every size (features are about 16-64 texels at 512x512); cell-based
//! surfaces use near-square cells (a whole number of cells per axis, so every surface
//! tiles). Slopes are computed in texel units from analytic height profiles, and
//! normals follow MATH.md: n = normalize(-dh/dx, -dh/dy, 1), y up the image (OpenGL).
//! Randomness comes from a fixed-seed SplitMix64 generator, so the same name and size
//! give the same bytes every time.

use glam::{Vec2, Vec3};
use rayon::prelude::*;

use super::{ColorMap, Convention, MapReport, NormalMap, Surface};
use crate::error::{Error, Result};
use crate::numerics::rng::Rng;

/// A builtin surface's name and what it shows.
#[derive(Clone, Copy, Debug)]
pub struct BuiltinInfo {
    pub name: &'static str,
    pub description: &'static str,
    /// The surface comes with a colour map.
    pub has_color: bool,
}

/// Every builtin surface.
pub static BUILTINS: &[BuiltinInfo] = &[
    BuiltinInfo {
        name: "tiles",
        description: "square tiles with rounded grout grooves and a matching colour map \
                      (dark grout where the normals tilt, so colour and normals correlate)",
        has_color: true,
    },
    BuiltinInfo {
        name: "vgrooves",
        description: "V-grooves as in Han et al.: exactly two facet normals, tilted +-30 \
                      degrees in x, 16 grooves across; every footprint holds two normals",
        has_color: false,
    },
    BuiltinInfo {
        name: "flat",
        description: "a flat map, every normal (0, 0, 1): on a curved shape the plain case, \
                      where curvature alone spreads a pixel's normals",
        has_color: false,
    },
    BuiltinInfo {
        name: "bumps",
        description: "round bumps and dimples of random size and steepness (25-50 degrees), \
                      one per cell on an 8x8 grid",
        has_color: false,
    },
    BuiltinInfo {
        name: "scratches",
        description: "brushed metal: a fine brushed grain along x and 300 thin, nearly \
                      horizontal scratches (strongly anisotropic)",
        has_color: false,
    },
    BuiltinInfo {
        name: "flakes",
        description: "metallic flakes: random per-flake normals on a Voronoi pattern of \
                      about 5 texels per flake at 512 (worst-case aliasing)",
        has_color: false,
    },
    BuiltinInfo {
        name: "bevels",
        description: "bevelled plates: rounded rectangles on a 6x6 layout, each with its own \
                      bevel width, corner radius and profile (flat chamfer, round or cove), \
                      so a footprint holds arcs of normals around the corners",
        has_color: false,
    },
    BuiltinInfo {
        name: "rings",
        description: "turned rings: concentric sine grooves (15-35 degrees) around a random \
                      centre in each cell of a 4x4 layout, so a footprint holds two arcs of \
                      normals that turn with the radius",
        has_color: false,
    },
    BuiltinInfo {
        name: "stripes",
        description: "stripes at a random angle and period in each cell of a 4x4 layout, \
                      sine or triangle profiles (10-40 degrees): bands of normals along a \
                      great circle",
        has_color: false,
    },
    BuiltinInfo {
        name: "brushed",
        description: "brushed grain: 48 fine sine ridges nearly across one brushing \
                      direction (+-6 degrees), periods 0.4-6% of the image, slopes of about \
                      15 degrees: a continuous anisotropic band of normals",
        has_color: false,
    },
];

/// The surface the app shows first: colour and normals correlated, visible MIP effects.
pub const DEFAULT_BUILTIN: &str = "tiles";

/// Makes the builtin surface `name` at `width` x `height` texels (any size from 1x1).
/// An unknown name is an [`Error::Invalid`] listing the known ones.
pub fn builtin(name: &str, width: usize, height: usize) -> Result<Surface> {
    if width == 0 || height == 0 {
        return Err(Error::invalid(format!(
            "builtin:{name}: size {width}x{height} has no texels"
        )));
    }
    let (w, h) = (width as u64, height as u64);
    if w > super::MAX_SIDE || h > super::MAX_SIDE || w * h > super::MAX_TEXELS {
        return Err(Error::invalid(format!(
            "builtin:{name}: size {width}x{height} is larger than the limit ({} per side, {} texels)",
            super::MAX_SIDE,
            super::MAX_TEXELS
        )));
    }
    let g = Grid::new(width, height);
    let (slopes, color) = match name {
        "vgrooves" => (vgrooves(&g), None),
        "bumps" => (bumps(&g), None),
        "flat" => (vec![Vec2::ZERO; width * height], None),
        "scratches" => (scratches(&g), None),
        "flakes" => return Ok(finish(name, &g, flakes(&g), None)),
        "bevels" => (bevels(&g), None),
        "rings" => (rings(&g), None),
        "stripes" => (stripes(&g), None),
        "brushed" => (brushed(&g), None),
        "tiles" => {
            let (s, c) = tiles(&g);
            (s, Some(c))
        }
        _ => {
            let known: Vec<&str> = BUILTINS.iter().map(|b| b.name).collect();
            return Err(Error::invalid(format!(
                "unknown builtin surface '{name}'; known: {}",
                known.join(", ")
            )));
        }
    };
    let normals = slopes.into_par_iter().map(slope_normal).collect();
    Ok(finish(name, &g, normals, color))
}

/// The normal for a height gradient (dh/dx, dh/drow) in texel units, rows growing down:
/// dh/dy = -dh/drow with y up, so n = normalize(-dh/dx, dh/drow, 1).
fn slope_normal(g: Vec2) -> Vec3 {
    Vec3::new(-g.x, g.y, 1.0).normalize()
}

fn finish(name: &str, g: &Grid, normals: Vec<Vec3>, color: Option<Vec<Vec3>>) -> Surface {
    let mut report = MapReport {
        source: format!("builtin:{name}"),
        format: "builtin".to_string(),
        bit_depth: 32,
        channels: 3,
        convention: Some(Convention::OpenGl),
        ..Default::default()
    };
    let normals = super::load::repair_all(normals, &mut report);
    report.convention_guess = super::guess_convention_of(g.w, g.h, &normals);
    Surface {
        normals: NormalMap {
            width: g.w,
            height: g.h,
            normals,
            report,
        },
        albedo: color.map(|texels| ColorMap {
            width: g.w,
            height: g.h,
            texels,
        }),
        roughness: None,
    }
}

// ---------------------------------------------------------------------------------
// Randomness

// The one generator of the project (crate::numerics::rng); a stream per seed, or per
// cell of a pattern (`Rng::cell`), seeded through its hash (`Rng::hashed`).

// ---------------------------------------------------------------------------------
// Layout

/// Image size and cell layout helpers.
struct Grid {
    w: usize,
    h: usize,
    /// The longer side, the unit that keeps features image-relative.
    s: f32,
}

/// A near-square cell layout with `nx` x `ny` cells.
struct Cells {
    nx: usize,
    ny: usize,
    /// Cell size in texels along x and along rows.
    lx: f32,
    ly: f32,
}

/// Where a texel centre falls in a cell layout.
struct CellPos {
    i: usize,
    j: usize,
    /// Offset from the cell's top-left corner, in texels (x right, rows down).
    p: Vec2,
}

impl Grid {
    fn new(w: usize, h: usize) -> Self {
        Grid {
            w,
            h,
            s: w.max(h) as f32,
        }
    }
    /// About `across` cells along the longer side, a whole number along each side.
    fn cells(&self, across: f32) -> Cells {
        let nx = ((across * self.w as f32 / self.s).round() as usize).max(1);
        let ny = ((across * self.h as f32 / self.s).round() as usize).max(1);
        Cells {
            nx,
            ny,
            lx: self.w as f32 / nx as f32,
            ly: self.h as f32 / ny as f32,
        }
    }
    /// Evaluates `f(x, row)` at every texel, in parallel, row-major.
    fn each<T: Send>(&self, f: impl Fn(usize, usize) -> T + Sync) -> Vec<T> {
        (0..self.w * self.h)
            .into_par_iter()
            .map(|i| f(i % self.w, i / self.w))
            .collect()
    }
}

impl Cells {
    fn at(&self, x: usize, y: usize) -> CellPos {
        let cx = (x as f32 + 0.5) / self.lx;
        let cy = (y as f32 + 0.5) / self.ly;
        let i = (cx.floor() as usize).min(self.nx - 1);
        let j = (cy.floor() as usize).min(self.ny - 1);
        CellPos {
            i,
            j,
            p: Vec2::new(
                (x as f32 + 0.5) - i as f32 * self.lx,
                (y as f32 + 0.5) - j as f32 * self.ly,
            ),
        }
    }
    /// The smaller cell side, in texels.
    fn l(&self) -> f32 {
        self.lx.min(self.ly)
    }
}

// ---------------------------------------------------------------------------------
// The surfaces. Each returns the height gradient (dh/dx, dh/drow) per texel.

/// V-grooves: 16 grooves across x, each two flat facets at +-30 degrees. Every texel
/// has exactly one of two normals, symmetric in x.
fn vgrooves(g: &Grid) -> Vec<Vec2> {
    let cells = g.cells(16.0);
    let t = 30f32.to_radians().tan();
    g.each(|x, _| {
        let a = (x as f32 + 0.5) / cells.lx;
        let frac = a - a.floor();
        // Down the first facet, up the second: a valley in the middle of each groove.
        Vec2::new(if frac < 0.5 { -t } else { t }, 0.0)
    })
}

/// Bumps and dimples: one per cell of an 8x8 layout, a raised-cosine profile of random
/// radius (0.25-0.45 cell) and steepest slope (25-50 degrees), at a random position
/// inside the cell; alternating bump and dimple, with random exceptions.
fn bumps(g: &Grid) -> Vec<Vec2> {
    const SEED: u64 = 0xB0B5;
    let cells = g.cells(8.0);
    g.each(|x, y| {
        let c = cells.at(x, y);
        let mut rng = Rng::cell(SEED, c.i, c.j);
        let l = cells.l();
        let r = rng.range(0.25, 0.45) * l;
        let centre = Vec2::new(
            rng.range(r, cells.lx - r).max(0.0),
            rng.range(r, cells.ly - r).max(0.0),
        );
        let steep = rng.range(25.0, 50.0).to_radians().tan();
        let mut sign = if (c.i + c.j).is_multiple_of(2) {
            1.0
        } else {
            -1.0
        };
        if rng.next_f32() < 0.2 {
            sign = -sign;
        }
        // h = A (1 + cos(pi d / r)) / 2, steepest slope A pi / (2 r).
        let amp = sign * steep * 2.0 * r / std::f32::consts::PI;
        let dv = c.p - centre;
        let d = dv.length();
        if d >= r || d < 1e-6 {
            return Vec2::ZERO;
        }
        let dh_dd = -amp * std::f32::consts::PI / (2.0 * r) * (std::f32::consts::PI * d / r).sin();
        dv / d * dh_dd
    })
}

/// Brushed metal: a grain of fine ridges along x (a slope in rows only, from smooth 1D
/// noise) plus 300 thin, nearly horizontal scratches with parabolic cross-sections.
fn scratches(g: &Grid) -> Vec<Vec2> {
    const SEED: u64 = 0x5C2A_7C4E;
    const COUNT: usize = 300;
    struct Scratch {
        centre: Vec2,
        along: Vec2,
        across: Vec2,
        half_len: f32,
        half_width: f32,
        depth: f32,
    }
    let (w, h) = (g.w as f32, g.h as f32);
    let mut rng = Rng::hashed(SEED);
    let list: Vec<Scratch> = (0..COUNT)
        .map(|_| {
            let centre = Vec2::new(rng.next_f32() * w, rng.next_f32() * h);
            let angle = rng.range(-4.0, 4.0).to_radians();
            let half_len = (rng.range(0.05, 0.4) * g.s).min(0.49 * w);
            let half_width = rng.range(0.0015, 0.004) * g.s;
            // Parabola h = -depth (1 - (t / hw)^2): steepest slope 2 depth / hw.
            let steep = rng.range(10.0, 45.0).to_radians().tan();
            Scratch {
                centre,
                along: Vec2::new(angle.cos(), angle.sin()),
                across: Vec2::new(-angle.sin(), angle.cos()),
                half_len,
                half_width,
                depth: steep * half_width / 2.0,
            }
        })
        .collect();
    // Buckets of rows, each listing the scratches that can reach it.
    const BAND: usize = 16;
    let bands = g.h.div_ceil(BAND);
    let mut buckets: Vec<Vec<usize>> = vec![Vec::new(); bands];
    for (k, s) in list.iter().enumerate() {
        let reach = s.half_len * s.along.y.abs() + s.half_width + 1.0;
        let lo = (s.centre.y - reach).floor() as i64;
        let hi = (s.centre.y + reach).ceil() as i64;
        let mut seen = vec![false; bands];
        for row in lo..=hi {
            let b = row.rem_euclid(g.h as i64) as usize / BAND;
            if !seen[b] {
                seen[b] = true;
                buckets[b].push(k);
            }
            if seen.iter().all(|&s| s) {
                break;
            }
        }
    }
    // The brushed grain: value noise in rows, about 0.3% of the image per feature.
    let grain_period = (0.003 * g.s).max(1e-3);
    let grain: Vec<f32> = (0..g.h)
        .map(|y| {
            // Derivative of a smooth periodic noise: sum of three random sine waves.
            let t = (y as f32 + 0.5) / h;
            let mut r = Rng::hashed(SEED ^ 0x6A);
            let mut v = 0.0;
            for _ in 0..3 {
                let freq = ((h / grain_period) * r.range(0.5, 1.0)).round().max(1.0);
                let phase = r.next_f32() * std::f32::consts::TAU;
                v += (std::f32::consts::TAU * freq * t + phase).sin();
            }
            0.04 * v
        })
        .collect();
    let wrap = |d: f32, size: f32| d - size * (d / size).round();
    g.each(|x, y| {
        let p = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
        let mut grad = Vec2::new(0.0, grain[y]);
        for &k in &buckets[y / BAND] {
            let s = &list[k];
            let d = Vec2::new(wrap(p.x - s.centre.x, w), wrap(p.y - s.centre.y, h));
            let along = d.dot(s.along);
            let across = d.dot(s.across);
            if along.abs() >= s.half_len || across.abs() >= s.half_width {
                continue;
            }
            // Tapered ends: the depth fades over the last 20% of the length.
            let end = (s.half_len - along.abs()) / (0.2 * s.half_len);
            let taper = end.min(1.0);
            let dh_dt = 2.0 * s.depth * taper * across / (s.half_width * s.half_width);
            grad += s.across * dh_dt;
        }
        grad
    })
}

/// Metallic flakes: a jittered-grid Voronoi pattern of about 96 flakes across, each a
/// flat facet whose normal is drawn from a cosine-power lobe (exponent 6, tilt at most
/// 60 degrees). Neighbouring texels differ wildly: the worst case for MIP filtering.
fn flakes(g: &Grid) -> Vec<Vec3> {
    const SEED: u64 = 0xF1A4E;
    let cells = g.cells(96.0);
    let seed_of = |i: usize, j: usize| {
        let mut r = Rng::cell(SEED, i, j);
        let pos = Vec2::new(r.range(0.1, 0.9) * cells.lx, r.range(0.1, 0.9) * cells.ly);
        let cos_t = r.next_f32().max(1e-6).powf(1.0 / 7.0).max(0.5);
        let sin_t = (1.0 - cos_t * cos_t).sqrt();
        let phi = r.next_f32() * std::f32::consts::TAU;
        (pos, Vec3::new(sin_t * phi.cos(), sin_t * phi.sin(), cos_t))
    };
    g.each(|x, y| {
        let c = cells.at(x, y);
        let mut best = (f32::INFINITY, Vec3::Z);
        for dj in -1i64..=1 {
            for di in -1i64..=1 {
                let ci = c.i as i64 + di;
                let cj = c.j as i64 + dj;
                let (pos, n) = seed_of(
                    ci.rem_euclid(cells.nx as i64) as usize,
                    cj.rem_euclid(cells.ny as i64) as usize,
                );
                let offset = Vec2::new(di as f32 * cells.lx, dj as f32 * cells.ly);
                let d = (pos + offset - c.p).length_squared();
                if d < best.0 {
                    best = (d, n);
                }
            }
        }
        best.1
    })
}

/// Bevelled plates: a 6x6 layout of rounded rectangles, each inset from its cell by a
/// flat gap of 3-6% of the cell, with a corner radius of 5-30% of the cell, a bevel 4-14%
/// of the cell wide, a slight tilt of its top (up to 3 degrees), and a profile drawn per
/// plate: a flat chamfer (25-55 degrees), a round edge (a quarter circle, steepest 70
/// degrees at the rim) or a cove (steepest in the middle of the bevel, 30-60 degrees).
/// Around a corner the bevel's normals turn with the corner: arcs, not clusters.
fn bevels(g: &Grid) -> Vec<Vec2> {
    const SEED: u64 = 0xBE7E1;
    let cells = g.cells(6.0);
    g.each(|x, y| {
        let c = cells.at(x, y);
        let mut rng = Rng::cell(SEED, c.i, c.j);
        let l = cells.l();
        let gap = rng.range(0.03, 0.06) * l;
        let radius = rng.range(0.05, 0.3) * l;
        let width = rng.range(0.04, 0.14) * l;
        let profile = (rng.next_f32() * 3.0) as u32;
        let steep = rng.range(25.0, 55.0).to_radians().tan();
        let cove = rng.range(30.0, 60.0).to_radians().tan();
        let tilt = rng.range(0.0, 3.0).to_radians().tan();
        let tilt_dir = rng.next_f32() * std::f32::consts::TAU;
        // The rounded rectangle's signed distance and its gradient (outwards).
        let centre = Vec2::new(0.5 * cells.lx, 0.5 * cells.ly);
        let half = centre - Vec2::splat(gap + radius);
        let d = c.p - centre;
        let sign = Vec2::new(d.x.signum(), d.y.signum());
        let q = d.abs() - half;
        let (sdf, out) = if q.x > 0.0 && q.y > 0.0 {
            (q.length() - radius, sign * q / q.length().max(1e-6))
        } else if q.x > q.y {
            (q.x - radius, Vec2::new(sign.x, 0.0))
        } else {
            (q.y - radius, Vec2::new(0.0, sign.y))
        };
        if sdf >= 0.0 {
            return Vec2::ZERO;
        }
        let e = -sdf;
        if e >= width {
            return Vec2::new(tilt_dir.cos(), tilt_dir.sin()) * tilt;
        }
        // The height rises inwards, so dh = -slope along the outward direction.
        let t = e / width;
        let slope = match profile {
            0 => steep,
            // A quarter circle, h = sqrt(1 - (1 - t)^2): slope (1 - t) / sqrt(1 - (1 - t)^2),
            // capped at 70 degrees.
            1 => {
                let u = 1.0 - t;
                (u / (1.0 - u * u).max(1e-6).sqrt()).min(70f32.to_radians().tan())
            }
            _ => cove * (std::f32::consts::PI * t).sin(),
        };
        -out * slope
    })
}

/// Turned rings: in each cell of a 4x4 layout, concentric grooves h = A sin(2 pi d /
/// lambda) around a random centre (0.4-0.6 of the cell) out to 0.38 of the cell, lambda 2-6% of the cell,
/// steepest slope 15-35 degrees; flat beyond. A footprint holds two arcs of normals (the
/// grooves' two walls) whose azimuth turns with the radius.
fn rings(g: &Grid) -> Vec<Vec2> {
    const SEED: u64 = 0x21A65;
    let cells = g.cells(4.0);
    g.each(|x, y| {
        let c = cells.at(x, y);
        let mut rng = Rng::cell(SEED, c.i, c.j);
        let l = cells.l();
        let centre = Vec2::new(
            rng.range(0.4, 0.6) * cells.lx,
            rng.range(0.4, 0.6) * cells.ly,
        );
        let lambda = rng.range(0.02, 0.06) * l;
        let steep = rng.range(15.0, 35.0).to_radians().tan();
        let reach = 0.38 * l;
        let dv = c.p - centre;
        let d = dv.length();
        if d >= reach || d < 1e-6 {
            return Vec2::ZERO;
        }
        let w = std::f32::consts::TAU / lambda;
        // h = (steep / w) sin(w d): slope steep cos(w d) along the radius.
        dv / d * (steep * (w * d).cos())
    })
}

/// Stripes: in each cell of a 4x4 layout, parallel ridges at a random angle with a period
/// of 1-4% of the image, a sine profile (steepest 10-40 degrees; a band of normals with
/// most of them at its ends) or, in a third of the cells, a triangle profile (two facets).
fn stripes(g: &Grid) -> Vec<Vec2> {
    const SEED: u64 = 0x5791E;
    let cells = g.cells(4.0);
    g.each(|x, y| {
        let c = cells.at(x, y);
        let mut rng = Rng::cell(SEED, c.i, c.j);
        let angle = rng.next_f32() * std::f32::consts::PI;
        let period = rng.range(0.01, 0.04) * g.s;
        let steep = rng.range(10.0, 40.0).to_radians().tan();
        let triangle = rng.next_f32() < 1.0 / 3.0;
        let across = Vec2::new(angle.cos(), angle.sin());
        let t = (x as f32 + 0.5) * across.x + (y as f32 + 0.5) * across.y;
        let phase = t / period;
        let slope = if triangle {
            if phase - phase.floor() < 0.5 {
                steep
            } else {
                -steep
            }
        } else {
            steep * (std::f32::consts::TAU * phase).cos()
        };
        across * slope
    })
}

/// Brushed grain: 48 sine ridges whose wave vectors lie within +-6 degrees of the normal
/// to one brushing direction (20 degrees from x), periods from 0.4% to 6% of the image
/// (rounded to whole cycles across the image, so it tiles), height amplitudes growing
/// as the square root of the period, scaled to an RMS slope of tan 15 degrees.
fn brushed(g: &Grid) -> Vec<Vec2> {
    const SEED: u64 = 0xB2051;
    const WAVES: usize = 48;
    let (w, h) = (g.w as f32, g.h as f32);
    let brush = 20f32.to_radians();
    let mut rng = Rng::hashed(SEED);
    // (wave vector in radians per texel, amplitude of the slope, phase).
    let mut waves: Vec<(Vec2, f32, f32)> = (0..WAVES)
        .map(|_| {
            let dir = brush + std::f32::consts::FRAC_PI_2 + rng.range(-6.0, 6.0).to_radians();
            let period = (0.004f32.ln() + rng.next_f32() * (0.06f32 / 0.004).ln()).exp() * g.s;
            let k = Vec2::new(dir.cos(), dir.sin()) / period.max(2.0);
            // Whole cycles across the image in x and in rows.
            let k = Vec2::new((k.x * w).round() / w, (k.y * h).round() / h);
            let amp = period.sqrt();
            (
                k * std::f32::consts::TAU,
                amp,
                rng.next_f32() * std::f32::consts::TAU,
            )
        })
        .collect();
    // The slope of one wave is amp |k| cos(...): scale to an RMS slope of tan 15 degrees.
    let power: f32 = waves
        .iter()
        .map(|(k, a, _)| 0.5 * (a * k.length()).powi(2))
        .sum();
    let scale = 15f32.to_radians().tan() / power.max(1e-12).sqrt();
    for wv in &mut waves {
        wv.1 *= scale;
    }
    g.each(|x, y| {
        let p = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
        let mut grad = Vec2::ZERO;
        for (k, a, phase) in &waves {
            grad += *k * (*a * (k.dot(p) + phase).cos());
        }
        grad
    })
}

/// Tiles: an 8x8 layout of square tiles, each slightly tilted (up to 3 degrees), with
/// a rounded grout groove along every edge (half-width 9% of a tile, steepest slope
/// 40 degrees). The colour map has light tiles of slightly varying tone and dark grout
/// over the inner 70% of each groove, where the normals tilt most.
fn tiles(g: &Grid) -> (Vec<Vec2>, Vec<Vec3>) {
    const SEED: u64 = 0x711E5;
    let cells = g.cells(8.0);
    let gw = 0.09 * cells.l();
    let steep = 40f32.to_radians().tan();
    // h = -D (1 + cos(pi d / gw)) / 2 for d < gw; steepest slope D pi / (2 gw).
    let depth = steep * 2.0 * gw / std::f32::consts::PI;
    let tile_light = Vec3::new(0.78, 0.74, 0.68);
    let grout = Vec3::new(0.045, 0.042, 0.04);
    let out: Vec<(Vec2, Vec3)> = g.each(|x, y| {
        let c = cells.at(x, y);
        let mut rng = Rng::cell(SEED, c.i, c.j);
        let tilt_angle = rng.range(0.0, 3.0).to_radians().tan();
        let tilt_dir = rng.next_f32() * std::f32::consts::TAU;
        let tone = rng.range(0.85, 1.1);
        let tint = Vec3::new(rng.range(0.97, 1.03), 1.0, rng.range(0.97, 1.03));
        let mut grad = Vec2::new(tilt_dir.cos(), tilt_dir.sin()) * tilt_angle;
        // Distance to the nearest tile edge and the direction in which it grows.
        let dx = c.p.x.min(cells.lx - c.p.x);
        let dy = c.p.y.min(cells.ly - c.p.y);
        let (d, dir) = if dx <= dy {
            (
                dx,
                Vec2::new(if c.p.x < 0.5 * cells.lx { 1.0 } else { -1.0 }, 0.0),
            )
        } else {
            (
                dy,
                Vec2::new(0.0, if c.p.y < 0.5 * cells.ly { 1.0 } else { -1.0 }),
            )
        };
        let mut colour = tile_light * tone * tint;
        if d < gw {
            let dh_dd =
                depth * std::f32::consts::PI / (2.0 * gw) * (std::f32::consts::PI * d / gw).sin();
            grad += dir * dh_dd;
            // Dark grout over the inner 70% of the groove, blending out to 85%.
            let t = ((d / gw - 0.7) / 0.15).clamp(0.0, 1.0);
            let t = t * t * (3.0 - 2.0 * t);
            colour = grout.lerp(colour, t);
        }
        (grad, colour)
    });
    out.into_iter().unzip()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_cover_the_image() {
        let g = Grid::new(745, 13);
        let c = g.cells(8.0);
        assert_eq!((c.nx, c.ny), (8, 1));
        let last = c.at(744, 12);
        assert_eq!((last.i, last.j), (7, 0));
        assert!(last.p.x <= c.lx && last.p.y <= c.ly);
    }
}
