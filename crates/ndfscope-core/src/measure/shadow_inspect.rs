//! The shadows of one texel (i, j) at level k, for the app's inspector: the horizon
//! angles of its footprint's level-0 texels at the light's azimuth (their histogram is
//! the lit fraction's whole story: the light sees a texel when its elevation is above
//! that angle), the true lit fraction over elevation at that azimuth, each horizon-map
//! method's reconstruction of it from the texel's stored (reduced) values, and the
//! footprint's horizon towards every azimuth (for a polar plot).

use glam::Vec3;

use crate::Result;
use crate::planes::Planes;
use crate::render::Prepared;
use crate::shadows::heights::Heights;
use crate::shadows::horizon::{horizon_angle, light_angles};
use crate::shadows::vis::{HorizonSettings, VisMethod};

/// Elevations of the curves: 0 to 90 degrees in this many steps.
pub const CURVE_STEPS: usize = 90;

/// Everything the inspector shows of a texel's shadows.
#[derive(Clone, Debug)]
pub struct TexelShadows {
    pub level: usize,
    pub texel: [usize; 2],
    /// The light's elevation and azimuth (radians).
    pub light_elevation: f32,
    pub light_azimuth: f32,
    /// The footprint's level-0 horizon angles at the light's own azimuth (radians) and
    /// their weights (summing to 1).
    pub angles: Vec<(f32, f32)>,
    /// The true lit fraction of the footprint under the light.
    pub lit: f32,
    /// Per azimuth phi_i = 2 pi i / K: the footprint's weighted mean, lowest and highest
    /// horizon angle (radians).
    pub polar: Vec<[f32; 3]>,
    /// The elevations of the curves (radians).
    pub elevations: Vec<f32>,
    /// The true lit fraction at each elevation, at the light's azimuth.
    pub truth_curve: Vec<f32>,
    /// Per horizon-map method: its id and V^ at each elevation, at the light's azimuth.
    pub curves: Vec<(&'static str, Vec<f32>)>,
}

/// The shadows of texel (i, j) at level k of `p`, with the map's `heights` and their
/// `horizon` map (of `hs`), under `light`; curves for the horizon-map methods of
/// `methods` (the shadow-map methods depend on the whole light, not on its elevation
/// alone: the caller shows their value at the light).
#[allow(clippy::too_many_arguments)]
pub fn texel_shadows(
    p: &Prepared,
    heights: &Heights,
    horizon: &Planes,
    hs: &HorizonSettings,
    light: Vec3,
    k: usize,
    i: usize,
    j: usize,
    methods: &[&'static VisMethod],
) -> Result<TexelShadows> {
    p.check_level(k)?;
    let (w, h) = p.level_size(k);
    if i >= w || j >= h {
        return Err(crate::Error::invalid(format!(
            "texel {i},{j} is outside level {k}, which is {w}x{h}"
        )));
    }
    let (e_l, phi_l) = light_angles(light);
    let texels: Vec<(usize, usize, f32)> = p.footprints.texels(k, i, j).collect();
    let mw = p.map.width;
    let angles: Vec<(f32, f32)> = texels
        .iter()
        .map(|&(x, y, wt)| (horizon_angle(heights, x, y, phi_l, hs.radius), wt))
        .collect();
    let lit_at = |e: f32| -> f32 {
        angles
            .iter()
            .filter(|(a, _)| e > *a)
            .map(|(_, wt)| wt)
            .sum()
    };
    let kk = hs.azimuths;
    let polar = (0..kk)
        .map(|a| {
            let (mut mean, mut lo, mut hi) = (0.0f32, f32::INFINITY, f32::NEG_INFINITY);
            for &(x, y, wt) in &texels {
                let t = horizon.data[(y * mw + x) * kk + a];
                mean += wt * t;
                lo = lo.min(t);
                hi = hi.max(t);
            }
            [mean, lo, hi]
        })
        .collect();
    let elevations: Vec<f32> = (0..=CURVE_STEPS)
        .map(|s| std::f32::consts::FRAC_PI_2 * s as f32 / CURVE_STEPS as f32)
        .collect();
    let truth_curve = elevations.iter().map(|&e| lit_at(e)).collect();
    let (_, a_l) = crate::shadows::vis::light_index(hs, light);
    let mut curves = Vec::new();
    for m in methods {
        let Some(hm) = m.horizon() else { continue };
        let n = (hm.floats)(hs);
        let mut stored = vec![0.0f32; n];
        let mut one = vec![0.0f32; n];
        let fetch = crate::shadows::vis::horizon_fetch(hm, hs, horizon, &p.map.normals);
        for &(x, y, wt) in &texels {
            fetch(x, y, &mut one);
            stored.iter_mut().zip(&one).for_each(|(s, v)| *s += wt * v);
        }
        let v = elevations
            .iter()
            .map(|&e| (hm.eval)(hs, &stored, e, a_l))
            .collect();
        curves.push((m.id, v));
    }
    Ok(TexelShadows {
        level: k,
        texel: [i, j],
        light_elevation: e_l,
        light_azimuth: phi_l,
        lit: lit_at(e_l),
        angles,
        polar,
        elevations,
        truth_curve,
        curves,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::{NormalMap, Surface};
    use crate::shadows::vis::{VIS_METHODS, horizon_map};

    /// A texel's inspection agrees with the truth and the methods' own evaluation: its
    /// lit fraction is V_k at that texel, the truth curve rises from 0 (or the flat
    /// share) to 1 and never falls, horizon-linear's curve is the step at the polar
    /// plot's mean horizon, and a curve is given for every horizon-map method.
    #[test]
    fn a_texel_inspection_follows_the_truth() {
        let (w, h) = (32usize, 32usize);
        let tau = std::f32::consts::TAU;
        let raw: Vec<f32> = (0..w * h)
            .map(|t| {
                let (x, r) = ((t % w) as f32 / w as f32, (t / w) as f32 / h as f32);
                ((tau * 2.0 * x).sin() * (tau * r).cos()).max(0.0)
            })
            .collect();
        let heights = Heights::from_height_map(w, h, &raw, 5.0, false);
        let p = Prepared::new(Surface {
            normals: NormalMap::from_normals(w, h, heights.normals(), "test", "test"),
            albedo: None,
            roughness: None,
        });
        let hs = HorizonSettings::default();
        let horizon = horizon_map(&heights, &hs);
        let light = Vec3::new(0.9, 0.1, 0.35).normalize();
        let truth = crate::shadows::lit_fraction_pyramid(&heights, light, hs.radius);
        let (k, i, j) = (2usize, 3usize, 5usize);
        let t = texel_shadows(&p, &heights, &horizon, &hs, light, k, i, j, VIS_METHODS).unwrap();
        assert!((t.lit - truth[k].texel(i, j)[0]).abs() < 1e-6, "{}", t.lit);
        assert_eq!(t.angles.len(), 16);
        assert!(t.truth_curve.windows(2).all(|p| p[1] >= p[0] - 1e-6));
        assert!((t.truth_curve[CURVE_STEPS] - 1.0).abs() < 1e-6);
        let horizon_methods = VIS_METHODS.iter().filter(|m| m.horizon().is_some()).count();
        assert_eq!(t.curves.len(), horizon_methods);
        assert_eq!(t.polar.len(), hs.azimuths);
        assert!(t.polar.iter().all(|[m, lo, hi]| lo <= m && m <= hi));
        // horizon-linear, with the light on azimuth 0, is the step at the mean horizon
        // there (the polar plot's mean).
        let on = Vec3::new(1.0, 0.0, 0.5).normalize();
        let t = texel_shadows(&p, &heights, &horizon, &hs, on, k, i, j, VIS_METHODS).unwrap();
        let linear = &t.curves.iter().find(|c| c.0 == "horizon-linear").unwrap().1;
        let mean = t.polar[0][0];
        assert!(mean > 0.02, "{mean}");
        for (e, v) in t.elevations.iter().zip(linear) {
            if (e - mean).abs() > 1e-4 {
                assert_eq!(*v, if *e > mean { 1.0 } else { 0.0 }, "elevation {e}");
            }
        }
        assert!(texel_shadows(&p, &heights, &horizon, &hs, on, k, 99, 0, VIS_METHODS).is_err());
    }
}
