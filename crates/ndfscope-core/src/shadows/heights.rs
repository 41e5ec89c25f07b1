//! Heights in texel units, as MATH.md's section on shadows defines them: from a height
//! (or depth) map, or integrated from a normal map by least squares in Fourier.

use glam::Vec3;
use rayon::prelude::*;

use super::fft::{Complex, fft_2d};
use crate::Result;
use crate::map::{LoadOptions, NormalMap, load_height_values};
use std::path::{Path, PathBuf};

/// Where the heights came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum HeightSource {
    /// A height map (or depth map), scaled by its strength.
    HeightMap,
    /// Integrated from the normal map's slopes.
    Integrated,
}

impl HeightSource {
    /// The words the CLI, its reports and the app use.
    pub fn label(self) -> &'static str {
        match self {
            HeightSource::HeightMap => "height map",
            HeightSource::Integrated => "integrated from the normals",
        }
    }
}

/// A height field H in texel units, row-major, row 0 at the top (y grows up the image).
#[derive(Clone, Debug)]
pub struct Heights {
    pub width: usize,
    pub height: usize,
    pub h: Vec<f32>,
    pub source: HeightSource,
    /// The strength of a height map (texel units for its full range); None when
    /// integrated.
    pub strength: Option<f32>,
    /// The relative residual |grad H - (p, q)| / |(p, q)| (root mean squares over the
    /// map, central differences that wrap): 0 when the normals are the gradient of a
    /// height, larger the more of them is curl, which no height can give back.
    pub residual: f64,
    /// The height map beside a normal map that these heights were read from (its
    /// strength fitted to the normals' slopes), if they were.
    pub companion: Option<PathBuf>,
}

/// The largest map whose heights [`Heights::integrate`] is asked for where they are only
/// reported (`info`): 4096 x 4096. The solve holds three complex f64 arrays of the map's
/// size (768 MiB there) and takes seconds.
pub const MAX_REPORTED_INTEGRATION: usize = 1 << 24;

/// The smallest n.z used for slopes: a repaired back-facing normal (n.z = 1e-3) would
/// give a slope of 1000; with 0.1 the slopes stay within +-10 (84 degrees).
pub const MIN_NZ: f32 = 0.1;

/// The slopes (p, q) = (-n.x / n.z, -n.y / n.z) of a normal, n.z at least [`MIN_NZ`].
#[inline]
pub fn slopes(n: Vec3) -> (f32, f32) {
    let z = n.z.max(MIN_NZ);
    (-n.x / z, -n.y / z)
}

impl Heights {
    /// The heights of a height map of `width` x `height` values `raw` as MATH.md scales
    /// them (the same as [`height_to_normals`](crate::map::height_to_normals)): t =
    /// (h - min) / (max - min), 1 - t for a depth map, times `strength`. Its normals are
    /// its exact gradient, so the residual is 0.
    ///
    /// Panics if `raw.len() != width * height` (a caller's mistake, not a file's).
    pub fn from_height_map(
        width: usize,
        height: usize,
        raw: &[f32],
        strength: f32,
        depth: bool,
    ) -> Heights {
        assert_eq!(raw.len(), width * height, "height field size");
        let h = crate::map::scaled_heights(raw, strength, depth);
        Heights {
            width,
            height,
            h,
            source: HeightSource::HeightMap,
            strength: Some(strength),
            residual: 0.0,
            companion: None,
        }
    }

    /// The least-squares heights whose central differences (wrapping: the tile is
    /// periodic) are the map's slopes, solved in Fourier:
    /// H^(w) = -i (sin w_x p^(w) + sin w_y q^(w)) / (sin^2 w_x + sin^2 w_y), and 0 where
    /// the denominator is 0 (the mean, and the Nyquist modes a central difference does
    /// not see). w_y, the frequency along y (up), is minus the row frequency. The
    /// heights are shifted so that the lowest is 0.
    pub fn integrate(map: &NormalMap) -> Heights {
        let (w, h) = (map.width, map.height);
        let mut p: Vec<Complex> = Vec::with_capacity(w * h);
        let mut q: Vec<Complex> = Vec::with_capacity(w * h);
        for n in &map.normals {
            let (a, b) = slopes(*n);
            p.push(Complex::new(a as f64, 0.0));
            q.push(Complex::new(b as f64, 0.0));
        }
        fft_2d(&mut p, w, h, false);
        fft_2d(&mut q, w, h, false);
        let two_pi = std::f64::consts::TAU;
        let mut hh: Vec<Complex> = (0..w * h)
            .into_par_iter()
            .map(|i| {
                let (kx, kr) = (i % w, i / w);
                let sx = (two_pi * kx as f64 / w as f64).sin();
                // w_y = -w_row.
                let sy = -(two_pi * kr as f64 / h as f64).sin();
                let d = sx * sx + sy * sy;
                if d < 1e-12 {
                    return Complex::new(0.0, 0.0);
                }
                // -i (sx p + sy q) / d
                let s = p[i].scale(sx).add(q[i].scale(sy));
                Complex::new(s.im / d, -s.re / d)
            })
            .collect();
        fft_2d(&mut hh, w, h, true);
        let mut heights: Vec<f32> = hh.iter().map(|c| c.re as f32).collect();
        let min = heights.iter().copied().fold(f32::INFINITY, f32::min);
        if min.is_finite() {
            heights.iter_mut().for_each(|v| *v -= min);
        }
        let residual = residual(w, h, &heights, &map.normals);
        Heights {
            width: w,
            height: h,
            h: heights,
            source: HeightSource::Integrated,
            strength: None,
            residual,
            companion: None,
        }
    }

    /// The heights of a map as it was opened: a height map's own (`spec` read again
    /// with `opts`, whose strength and depth flag it was converted with); else, for a
    /// normal map file with a height map beside it ([`companion_height_map`], of the
    /// same size), that height map with its strength fitted to the normals' slopes
    /// ([`fitted_strength`]; a negative fit reads it as a depth map), and its residual
    /// against the normals; else integrated from the normals (a builtin, or a normal
    /// map alone).
    pub fn of_map(spec: &str, opts: &LoadOptions, normals: &NormalMap) -> Result<Heights> {
        if crate::map::builtin_part(spec).is_some() {
            return Ok(Heights::integrate(normals));
        }
        if let Some(strength) = opts.height_strength {
            let (w, h, raw) = load_height_values(Path::new(spec))?;
            return Ok(Heights::from_height_map(w, h, &raw, strength, opts.depth));
        }
        if let Some(file) = companion_height_map(Path::new(spec))
            && let Ok((w, h, raw)) = load_height_values(&file)
            && (w, h) == (normals.width, normals.height)
        {
            let s = fitted_strength(w, h, &raw, &normals.normals);
            if s.is_finite() && s.abs() > 1e-3 {
                let mut hs = Heights::from_height_map(w, h, &raw, s.abs(), s < 0.0);
                hs.residual = residual(w, h, &hs.h, &normals.normals);
                hs.companion = Some(file);
                return Ok(hs);
            }
        }
        Ok(Heights::integrate(normals))
    }

    /// Where these heights came from, in a sentence for the user.
    pub fn describe(&self) -> String {
        self.describe_with(|p| p.display().to_string())
    }

    /// [`describe`](Self::describe), with a companion file's path written by `show`.
    pub fn describe_with(&self, show: impl Fn(&Path) -> String) -> String {
        match (&self.companion, self.strength) {
            (Some(f), Some(st)) => format!(
                "the height map beside it, {}, strength {st:.2} texels fitted to the normals' \
                 slopes: residual {:.3} (the part of the slopes, relative, the heights do not give)",
                show(f),
                self.residual
            ),
            (None, Some(st)) => format!("the height map's, strength {st} texels"),
            _ => format!(
                "integrated from the normals: residual {:.3} (the part of the slopes, relative, \
                 that no height gives back; 0 for the normals of a height map)",
                self.residual
            ),
        }
    }

    /// The central differences (dH/dx, dH/dy) at texel (column, row), wrapping, y up.
    #[inline]
    pub fn gradient(&self, c: usize, r: usize) -> (f32, f32) {
        gradient(self.width, self.height, &self.h, c, r)
    }

    /// The normals of these heights, normalize(-dH/dx, -dH/dy, 1), row-major.
    pub fn normals(&self) -> Vec<Vec3> {
        (0..self.width * self.height)
            .into_par_iter()
            .map(|i| {
                let (gx, gy) = self.gradient(i % self.width, i / self.width);
                Vec3::new(-gx, -gy, 1.0).normalize()
            })
            .collect()
    }

    /// H at texel (column, row), wrapping.
    #[inline]
    pub fn at(&self, x: isize, y: isize) -> f32 {
        let (w, h) = (self.width as isize, self.height as isize);
        self.h[(y.rem_euclid(h) * w + x.rem_euclid(w)) as usize]
    }

    /// H bilinear at (column, row) `(fx, fy)` in texel-index coordinates (texel (c, r)
    /// has its value at (c, r)), wrapping.
    #[inline]
    pub fn bilinear(&self, fx: f32, fy: f32) -> f32 {
        let (x0, y0) = (fx.floor(), fy.floor());
        let (a, b) = (fx - x0, fy - y0);
        let (x0, y0) = (x0 as isize, y0 as isize);
        let top = self.at(x0, y0) * (1.0 - a) + self.at(x0 + 1, y0) * a;
        let bottom = self.at(x0, y0 + 1) * (1.0 - a) + self.at(x0 + 1, y0 + 1) * a;
        top * (1.0 - b) + bottom * b
    }
}

/// The height map beside a normal map file: its file name with the last "normal"
/// (any case) replaced by "height", in the same folder, with the same extension or
/// another the loaders read (exr, png, tga, jpg, jpeg); the first that exists.
/// `bricks_normal_256.exr` finds `bricks_height_256.exr`.
pub fn companion_height_map(path: &Path) -> Option<PathBuf> {
    let name = path.file_name()?.to_str()?;
    let at = name.to_ascii_lowercase().rfind("normal")?;
    let stem_end = name.rfind('.').unwrap_or(name.len());
    if at + 6 > stem_end {
        return None;
    }
    let stem = format!("{}height{}", &name[..at], &name[at + 6..stem_end]);
    let own = &name[stem_end..];
    let dir = path.parent().unwrap_or(Path::new(""));
    std::iter::once(own.to_string())
        .chain([".exr", ".png", ".tga", ".jpg", ".jpeg"].map(String::from))
        .map(|ext| dir.join(format!("{stem}{ext}")))
        .find(|p| p.is_file() && p != path)
}

/// The strength s for which s grad(t) (t = the height map `raw` scaled to [0, 1], its
/// central differences, wrapping, y up) is closest to the normals' slopes (p, q) in
/// least squares: s = sum(grad t . (p, q)) / sum |grad t|^2; 0 for a flat map. A
/// negative s means the map is a depth map.
pub fn fitted_strength(width: usize, height: usize, raw: &[f32], normals: &[Vec3]) -> f32 {
    let t = crate::map::scaled_heights(raw, 1.0, false);
    let (num, den) = (0..width * height)
        .into_par_iter()
        .map(|i| {
            let (gx, gy) = gradient(width, height, &t, i % width, i / width);
            let (p, q) = slopes(normals[i]);
            ((gx * p + gy * q) as f64, (gx * gx + gy * gy) as f64)
        })
        .reduce(|| (0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1));
    if den > 0.0 { (num / den) as f32 } else { 0.0 }
}

/// The central differences of `h` at (c, r), wrapping, y up (towards row 0).
#[inline]
fn gradient(width: usize, height: usize, h: &[f32], c: usize, r: usize) -> (f32, f32) {
    let (left, right) = ((c + width - 1) % width, (c + 1) % width);
    let (up, down) = ((r + height - 1) % height, (r + 1) % height);
    (
        0.5 * (h[r * width + right] - h[r * width + left]),
        0.5 * (h[up * width + c] - h[down * width + c]),
    )
}

/// |grad H - (p, q)| / |(p, q)| over the map (root sums of squares), central differences
/// that wrap, y up; 0 for a flat map.
pub fn residual(width: usize, height: usize, h: &[f32], normals: &[Vec3]) -> f64 {
    let (num, den) = (0..height)
        .into_par_iter()
        .map(|r| {
            let (mut num, mut den) = (0.0f64, 0.0f64);
            for c in 0..width {
                let (gx, gy) = gradient(width, height, h, c, r);
                let (gx, gy) = (gx as f64, gy as f64);
                let (p, q) = slopes(normals[r * width + c]);
                let (p, q) = (p as f64, q as f64);
                num += (gx - p).powi(2) + (gy - q).powi(2);
                den += p * p + q * q;
            }
            (num, den)
        })
        .reduce(|| (0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1));
    if den > 0.0 { (num / den).sqrt() } else { 0.0 }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::height_to_normals;

    /// A normal map finds the height map beside it by name (its own extension first),
    /// and nothing else; the strength fitted to the normals of a height map of strength
    /// 5 is 5 (to 1e-4: the normals are its exact gradient), and -5 for its depth map.
    #[test]
    fn a_companion_height_map_is_found_and_its_strength_fitted() {
        let d = std::env::temp_dir().join(format!("ndfscope-companion-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        for f in [
            "bricks_Normal_2k.png",
            "bricks_height_2k.png",
            "bricks_height_2k.exr",
            "stone_normal.exr",
        ] {
            std::fs::write(d.join(f), b"x").unwrap();
        }
        assert_eq!(
            companion_height_map(&d.join("bricks_Normal_2k.png")),
            Some(d.join("bricks_height_2k.png"))
        );
        assert_eq!(companion_height_map(&d.join("stone_normal.exr")), None);
        assert_eq!(companion_height_map(&d.join("plain.png")), None);
        std::fs::remove_dir_all(&d).unwrap();
        let (w, h) = (32usize, 24usize);
        let raw = field(w, h);
        let hs = Heights::from_height_map(w, h, &raw, 5.0, false);
        let s = fitted_strength(w, h, &raw, &hs.normals());
        assert!((s - 5.0).abs() < 1e-4, "{s}");
        let depth = Heights::from_height_map(w, h, &raw, 5.0, true);
        let s = fitted_strength(w, h, &raw, &depth.normals());
        assert!((s + 5.0).abs() < 1e-4, "{s}");
    }

    /// A smooth periodic height field in texel units.
    fn field(w: usize, h: usize) -> Vec<f32> {
        let tau = std::f32::consts::TAU;
        (0..w * h)
            .map(|i| {
                let (x, r) = ((i % w) as f32, (i / w) as f32);
                3.0 * (tau * x / w as f32).sin() * (tau * 2.0 * r / h as f32).cos()
                    + 1.5 * (tau * (3.0 * x / w as f32 + r / h as f32)).sin()
            })
            .collect()
    }

    /// Heights -> normals -> heights gives the heights back up to a constant (the
    /// field has no Nyquist part), with residual 0; on a non-square, non-power-of-two
    /// map as well (the plain DFT path).
    #[test]
    fn integrating_a_height_maps_normals_gives_its_heights_back() {
        for (w, h) in [(64, 32), (24, 20)] {
            let raw = field(w, h);
            // Strength 6 over the field's range: slopes up to about 1.
            let hm = Heights::from_height_map(w, h, &raw, 6.0, false);
            let normals = height_to_normals(w, h, &raw, 6.0, false, "test");
            let got = Heights::integrate(&normals);
            let shift = hm.h[0] - got.h[0];
            let worst =
                hm.h.iter()
                    .zip(&got.h)
                    .map(|(a, b)| (a - b - shift).abs())
                    .fold(0.0f32, f32::max);
            // f32 normals: slopes to about 1e-7 relative; the solve in f64.
            assert!(worst < 1e-3, "{w}x{h}: worst {worst}");
            assert!(got.residual < 1e-4, "{w}x{h}: residual {}", got.residual);
            assert_eq!(got.source, HeightSource::Integrated);
        }
    }

    /// A field of pure curl (p = sin(row), q = 0 has dp/dy != dq/dx) is not a
    /// gradient: its residual is near 1 and the heights are flat.
    #[test]
    fn a_curl_field_has_a_residual_near_one() {
        let (w, h) = (32, 32);
        let tau = std::f32::consts::TAU;
        let normals: Vec<Vec3> = (0..w * h)
            .map(|i| {
                let r = (i / w) as f32;
                let p = 0.5 * (tau * r / h as f32).sin();
                Vec3::new(-p, 0.0, 1.0).normalize()
            })
            .collect();
        let map = NormalMap {
            width: w,
            height: h,
            normals,
            report: Default::default(),
        };
        let got = Heights::integrate(&map);
        assert!(got.residual > 0.99, "{}", got.residual);
        let range = got.h.iter().copied().fold(0.0f32, f32::max);
        assert!(range < 1e-4, "{range}");
    }
}
