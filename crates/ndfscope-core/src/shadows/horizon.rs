//! Horizon angles and the true visibility of a directional light, as MATH.md's section
//! on shadows defines them.

use glam::Vec3;
use rayon::prelude::*;

use super::heights::Heights;
use crate::planes::Planes;

/// The default radius R of the horizon search, in texels.
pub const DEFAULT_RADIUS: usize = 32;

/// A directional light's elevation e_l = asin(l.z) and azimuth phi_l = atan2(l.y, l.x)
/// (x right, y up), for a unit light with l.z > 0.
pub fn light_angles(l: Vec3) -> (f32, f32) {
    let l = l.normalize();
    (l.z.clamp(-1.0, 1.0).asin(), l.y.atan2(l.x))
}

/// The horizon of texel (column `c`, row `r`) towards azimuth `phi`: with
/// d = (cos phi, sin phi) and steps t_j = j / 2 texel, j = 1..2R,
/// Theta = max(0, max_j atan((H(x + t_j d) - H(x)) / t_j)), H bilinear and wrapping, the
/// point x + t d at (c + t cos phi, r - t sin phi) on the image (rows grow down, y up).
pub fn horizon_angle(h: &Heights, c: usize, r: usize, phi: f32, radius: usize) -> f32 {
    let (dx, dy) = (phi.cos(), phi.sin());
    let h0 = h.h[r * h.width + c];
    // atan is increasing: the largest slope gives the largest angle.
    let mut slope = 0.0f32;
    for j in 1..=2 * radius {
        let t = j as f32 * 0.5;
        let s = (h.bilinear(c as f32 + t * dx, r as f32 - t * dy) - h0) / t;
        slope = slope.max(s);
    }
    slope.atan()
}

/// The horizon angles of every texel towards `phi`, row-major.
pub fn horizon_angles(h: &Heights, phi: f32, radius: usize) -> Vec<f32> {
    (0..h.width * h.height)
        .into_par_iter()
        .map(|i| horizon_angle(h, i % h.width, i / h.width, phi, radius))
        .collect()
}

/// The truth V_x(l): 1 where the light's elevation is above the texel's horizon at the
/// light's own azimuth, else 0; one channel, level 0.
pub fn visibility(h: &Heights, light: Vec3, radius: usize) -> Planes {
    let (e, phi) = light_angles(light);
    let theta = horizon_angles(h, phi, radius);
    let mut p = Planes::new(h.width, h.height, 1);
    for (v, t) in p.data.iter_mut().zip(&theta) {
        *v = if e > *t { 1.0 } else { 0.0 };
    }
    p
}

/// The lit fraction V_k = R_k[V_x(l)] of every level, level 0 (V_x itself) first.
pub fn lit_fraction_pyramid(h: &Heights, light: Vec3, radius: usize) -> Vec<Planes> {
    crate::pyramid::pyramid(visibility(h, light, radius))
}

#[cfg(test)]
mod tests {
    use super::super::heights::HeightSource;
    use super::*;

    fn heights(w: usize, hgt: usize, f: impl Fn(usize, usize) -> f32) -> Heights {
        Heights {
            width: w,
            height: hgt,
            h: (0..w * hgt).map(|i| f(i % w, i / w)).collect(),
            source: HeightSource::HeightMap,
            strength: Some(1.0),
            residual: 0.0,
            companion: None,
        }
    }

    /// A flat field has no horizon: every texel is lit by any light above it.
    #[test]
    fn a_flat_field_is_lit_everywhere() {
        let h = heights(16, 16, |_, _| 2.0);
        let v = visibility(&h, Vec3::new(1.0, 0.3, 0.05), 8);
        assert!(v.data.iter().all(|&x| x == 1.0));
    }

    /// One tall column of height 10 at (20, 8) on a flat 32x16 field: a texel on the
    /// same row, `d` texels left of it, looking right (phi = 0) sees it at atan(10 / d)
    /// (the step t = d lands on the column exactly); the texel right of it, looking
    /// right, sees nothing; looking up the image (phi = pi/2) from below it, the same
    /// angle.
    #[test]
    fn a_column_casts_its_own_angle() {
        let h = heights(32, 16, |c, r| if (c, r) == (20, 8) { 10.0 } else { 0.0 });
        for d in [1usize, 3, 7] {
            let got = horizon_angle(&h, 20 - d, 8, 0.0, 16);
            let want = (10.0 / d as f32).atan();
            assert!((got - want).abs() < 1e-6, "d {d}: {got} vs {want}");
        }
        assert_eq!(horizon_angle(&h, 21, 8, 0.0, 16), 0.0);
        let up = horizon_angle(&h, 20, 11, std::f32::consts::FRAC_PI_2, 16);
        assert!((up - (10.0f32 / 3.0).atan()).abs() < 1e-5, "{up}");
    }

    /// Light below a texel's horizon shadows it; above, it is lit; V_k averages V_x.
    #[test]
    fn the_light_at_either_side_of_a_horizon() {
        let h = heights(32, 16, |c, r| if (c, r) == (20, 8) { 10.0 } else { 0.0 });
        // From (17, 8) the column stands at atan(10 / 3) = 73.3 degrees.
        let low = Vec3::new(1.0, 0.0, 0.5); // 26.6 degrees, towards +x
        let high = Vec3::new(0.2, 0.0, 1.0); // 78.7 degrees
        assert_eq!(visibility(&h, low, 16).texel(17, 8)[0], 0.0);
        assert_eq!(visibility(&h, high, 16).texel(17, 8)[0], 1.0);
        // Towards -x the column is behind the texel.
        assert_eq!(
            visibility(&h, Vec3::new(-1.0, 0.0, 0.5), 16).texel(17, 8)[0],
            1.0
        );
        let levels = lit_fraction_pyramid(&h, low, 16);
        let mean0 = levels[0].data.iter().sum::<f32>() / levels[0].data.len() as f32;
        let top = levels.last().unwrap().data[0];
        assert!((mean0 - top).abs() < 1e-5, "{mean0} vs {top}");
    }
}
