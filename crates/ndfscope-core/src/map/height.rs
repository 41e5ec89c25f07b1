//! Height maps to normal maps, as MATH.md defines it.

use glam::Vec3;
use rayon::prelude::*;

use super::{Convention, MapReport, NormalMap};

/// Normals from a height field (row-major, row 0 at the top).
///
/// MATH.md: the heights are scaled to [0, 1] by (h - min) / (max - min) (a depth map
/// uses 1 - that), times the strength `strength` in texel units; then
/// n = normalize(-dh/dx, -dh/dy, 1) with central differences that wrap at the borders
/// (textures tile). x grows with the column; y grows UP the image, so dh/dy is the
/// derivative towards row 0: (h[row - 1] - h[row + 1]) / 2. The result is an OpenGL
/// (+Y) map. A constant field gives flat normals; non-finite heights take the mean of
/// the finite ones ([`scaled_heights`]), counted in the report's `repaired_heights`.
///
/// Panics if `h.len() != width * height` (a caller's mistake, not a file's).
pub fn height_to_normals(
    width: usize,
    height: usize,
    h: &[f32],
    strength: f32,
    depth: bool,
    source: &str,
) -> NormalMap {
    assert_eq!(h.len(), width * height, "height field size");
    let hs = scaled_heights(h, strength, depth);
    let normals: Vec<Vec3> = (0..width * height)
        .into_par_iter()
        .map(|i| {
            let (x, y) = (i % width, i / width);
            let xl = (x + width - 1) % width;
            let xr = (x + 1) % width;
            let yu = (y + height - 1) % height; // towards row 0: up
            let yd = (y + 1) % height;
            let dx = 0.5 * (hs[y * width + xr] - hs[y * width + xl]);
            let dy = 0.5 * (hs[yu * width + x] - hs[yd * width + x]);
            Vec3::new(-dx, -dy, 1.0).normalize()
        })
        .collect();
    let mut report = MapReport {
        source: source.to_string(),
        format: "height".to_string(),
        bit_depth: 32,
        channels: 1,
        convention: Some(Convention::OpenGl),
        height_strength: Some(strength),
        depth,
        repaired_heights: non_finite_heights(h),
        ..Default::default()
    };
    let normals = super::load::repair_all(normals, &mut report);
    report.convention_guess = super::guess_convention_of(width, height, &normals);
    NormalMap {
        width,
        height,
        normals,
        report,
    }
}

/// The heights of a height map in texel units, as MATH.md scales them: t =
/// (h - min) / (max - min) over the finite values (0 where the range is 0), 1 - t for a
/// depth map, times `strength`.
///
/// A non-finite height (NaN or infinite: a hole in a float map) is repaired, and counted
/// by [`non_finite_heights`] (the report's `repaired_heights`): it takes the mean of the
/// finite heights, so that a hole sits on the surface's mean plane (the base plane of
/// MATH.md's "Parallax and masking", which the repair leaves where it was) rather than
/// at its lowest point, a pit that would cast and receive shadows and bend the normals
/// around it. A map with no finite height is flat (every t = 0).
pub fn scaled_heights(h: &[f32], strength: f32, depth: bool) -> Vec<f32> {
    let (min, max) = h
        .par_iter()
        .filter(|v| v.is_finite())
        .fold(
            || (f32::INFINITY, f32::NEG_INFINITY),
            |(a, b), &v| (a.min(v), b.max(v)),
        )
        .reduce(
            || (f32::INFINITY, f32::NEG_INFINITY),
            |x, y| (x.0.min(y.0), x.1.max(y.1)),
        );
    let range = max - min;
    let inv_range = if range > 0.0 && range.is_finite() {
        1.0 / range
    } else {
        0.0
    };
    // The mean of the finite heights, as t (in [0, 1]: the mean lies in the range),
    // summed in chunks of a fixed size so that it does not depend on the threads.
    let fill = if non_finite_heights(h) > 0 {
        let parts: Vec<(f64, usize)> = h
            .par_chunks(4096)
            .map(|c| {
                c.iter()
                    .filter(|v| v.is_finite())
                    .fold((0.0, 0), |(s, n), &v| (s + v as f64, n + 1))
            })
            .collect();
        let (sum, count) = parts
            .iter()
            .fold((0.0f64, 0usize), |a, b| (a.0 + b.0, a.1 + b.1));
        if count > 0 {
            (((sum / count as f64) as f32 - min) * inv_range).clamp(0.0, 1.0)
        } else {
            0.0
        }
    } else {
        0.0
    };
    // Scaled heights: s * t with t = (h - min) / (max - min), or s * (1 - t) for depth.
    h.par_iter()
        .map(|&v| {
            let t = if v.is_finite() {
                (v - min) * inv_range
            } else {
                fill
            };
            strength * if depth { 1.0 - t } else { t }
        })
        .collect()
}

/// How many heights of a height map are not finite (NaN or infinite): the ones
/// [`scaled_heights`] repairs, reported as the map's `repaired_heights`.
pub fn non_finite_heights(h: &[f32]) -> usize {
    h.par_iter().filter(|v| !v.is_finite()).count()
}
