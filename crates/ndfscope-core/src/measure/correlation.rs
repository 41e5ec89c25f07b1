//! Colour that follows the normals (MATH.md, "Colour that follows the normals"): what
//! filtering the albedo on its own costs, and the part of the error no such method can
//! remove.
//!
//! The coupled ground truth keeps each texel's albedo with its normal:
//! GT_k = R_k[k_d albedo_x d(n_x, l) + k_s s(n_x, h)]. Filtering the albedo on its own
//! gives at best the **independent floor**, R_k albedo times the exact uncoloured
//! shading: F_k = R_k albedo k_d R_k d(n_x, l) + k_s R_k s(n_x, h), which every method
//! that uses R_k albedo reaches only if its shading is exact. Their difference,
//! GT_k - F_k = k_d (R_k[albedo_x d_x] - R_k albedo R_k d_x), is k_d times the footprint
//! covariance of albedo and diffuse shading (per channel): the **colour-shading
//! covariance**, zero at level 0, and the error of independence.

use crate::lobes::Shading;
use crate::planes::Planes;
use crate::render::{Prepared, ground_truth_texel_aligned};

/// The independent floor F_k at level k (see the module's documentation); equal to the
/// coupled ground truth when the surface has no colour.
pub fn independent_floor(p: &Prepared, s: &Shading, k: usize) -> Planes {
    let plain = p.uncoloured();
    let diffuse = ground_truth_texel_aligned(&plain, &Shading { ks: 0.0, ..*s }, k);
    let specular = ground_truth_texel_aligned(&plain, &Shading { kd: 0.0, ..*s }, k);
    let mut out = diffuse;
    for (i, (o, sp)) in out.data.iter_mut().zip(&specular.data).enumerate() {
        let (x, y, c) = ((i / 3) % out.width, i / 3 / out.width, i % 3);
        *o = p.albedo_at(k, x, y)[c] * *o + sp;
    }
    out
}

/// The colour-shading covariance GT_k - F_k, per texel and channel (`truth` is the
/// coupled ground truth GT_k of the same level and shading).
pub fn covariance(truth: &Planes, floor: &Planes) -> Planes {
    assert_eq!(
        (truth.width, truth.height, truth.channels),
        (floor.width, floor.height, floor.channels)
    );
    Planes {
        data: truth
            .data
            .iter()
            .zip(&floor.data)
            .map(|(t, f)| t - f)
            .collect(),
        ..truth.clone()
    }
}

/// The covariance as one signed number per texel, the mean of its three channels.
pub fn covariance_grey(cov: &Planes) -> Vec<f32> {
    cov.data
        .chunks_exact(3)
        .map(|c| (c[0] + c[1] + c[2]) / 3.0)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::{ColorMap, Surface, procedural};
    use glam::Vec3;

    /// A V-groove whose left wall is dark: the covariance is the whole error of
    /// independence, and the floor is exact where colour and normal are uncorrelated.
    fn groove(dark: f32) -> Prepared {
        let mut s: Surface = procedural::builtin("vgrooves", 64, 64).unwrap();
        let (w, h) = (s.normals.width, s.normals.height);
        let texels = (0..w * h)
            .map(|i| {
                if s.normals.normals[i].x < 0.0 {
                    Vec3::splat(dark)
                } else {
                    Vec3::ONE
                }
            })
            .collect();
        s.albedo = Some(ColorMap {
            width: w,
            height: h,
            texels,
        });
        Prepared::new(s)
    }

    #[test]
    fn floor_is_the_truth_at_level0_and_without_correlation() {
        let s = Shading {
            kd: 1.0,
            ..Shading::default()
        };
        for dark in [1.0, 0.2] {
            let p = groove(dark);
            let gt0 = ground_truth_texel_aligned(&p, &s, 0);
            let f0 = independent_floor(&p, &s, 0);
            let e = crate::measure::metrics::max_abs_error(&gt0, &f0);
            // One texel per footprint: the product of the means is the mean of the
            // products, up to f32 rounding of one multiplication.
            assert!(e < 1e-6, "level 0, dark {dark}: {e}");
            let k = p.level_count() - 1;
            let e = crate::measure::metrics::max_abs_error(
                &ground_truth_texel_aligned(&p, &s, k),
                &independent_floor(&p, &s, k),
            );
            if dark == 1.0 {
                // A uniform albedo has no covariance with anything.
                assert!(e < 1e-6, "uniform albedo: {e}");
            } else {
                // The light of Shading::default() is not symmetric about the groove, so
                // the walls are lit unequally and the dark one's share is mis-weighted.
                assert!(e > 1e-3, "a dark wall must leave a covariance: {e}");
            }
        }
    }
}
