//! The light's side of parallax and masking (MATH.md, "Parallax and masking towards the
//! viewer", "Masking of a prefiltered NDF", its last item): with shadows the truth's
//! visibility at the point x* a ray sees is the lit share of what is seen. Per level-k
//! texel T:
//!
//! - exact: R_k[sum_x' A(x, x') V_x'(l)], the rays through T's footprint that land in a
//!   lit texel (V_x'(l) the Shadows truth of the texel holding x*: the truth's choice);
//! - independent: R_k[V_x(l)], today's lit fraction of T's own texels (what the
//!   visibility methods estimate, not knowing where the rays land);
//! - g2: Smith's height-correlated lit share (1 + Lambda(v)) / (1 + Lambda(v) +
//!   Lambda(l)) from T's slope moments (Heitz 2014; each Lambda with its own nu).
//!
//! And the truth's choice checked: on a probe of the rays (every n-th texel's, about
//! [`PROBE_RAYS`]), the share whose landing texel's V_x'(l) disagrees with a march from
//! the landing point (x*, z*) towards l (lit when the first crossing of that light ray,
//! from the light's side, is the point itself: not above it by more than
//! [`LIT_TOLERANCE`] texels).

use glam::{DVec2, DVec3, Vec3};
use rayon::prelude::*;

use crate::lobes::Shading;
use crate::measure::parallax::{PROBE_RAYS, TexelAligned, rel_rmse};
use crate::measure::parallax_masks::SlopeMoments;
use crate::parallax::masking::{ViewMasking, g2_lit_share, slope_gaussian};
use crate::parallax::truth::truth_level;
use crate::parallax::{HeightField, MarchSettings, Ray, march, ray_origins};
use crate::planes::Planes;
use crate::pyramid;

/// A light ray's first crossing at most this far above the landing point (texels) is the
/// landing point itself (the march brackets crossings to 2^-16 of a half-texel step).
pub const LIT_TOLERANCE: f64 = 1e-3;

/// The three lit shares at one level and their figures.
#[derive(Clone, Debug)]
pub struct LitShares {
    pub exact: Planes,
    pub independent: Planes,
    pub g2: Planes,
    pub figures: LitFigures,
}

/// What report.json's parallax.shadows block says.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct LitFigures {
    pub mean_exact: f64,
    pub mean_independent: f64,
    pub mean_g2: f64,
    /// rel_rmse(independent vs exact), rel_rmse(g2 vs exact).
    pub independent_vs_exact: f64,
    pub g2_vs_exact: f64,
    /// The probe's rays and the share whose landing texel's V disagrees with the march
    /// towards the light from the landing point.
    pub probe_rays: usize,
    pub march_disagreement: f64,
}

fn mean(p: &Planes) -> f64 {
    p.data.iter().map(|&v| v as f64).sum::<f64>() / p.data.len().max(1) as f64
}

fn unit(v: Vec3) -> DVec3 {
    DVec3::new(v.x as f64, v.y as f64, v.z as f64).normalize()
}

/// The lit shares of level `k` of `t` (its landing A), `truth` the level-0 V_x(l)
/// (row-major), over `field` (the heights the rays land on), towards the shading's view
/// and light, Smith's from `moments` (level k).
///
/// Panics unless v.z > 0 and l.z > 0.
pub fn lit_shares(
    t: &TexelAligned,
    truth: &[f32],
    field: &HeightField,
    moments: &SlopeMoments,
    s: &Shading,
    k: usize,
) -> LitShares {
    let (w, h) = (field.width, field.height);
    let (v, l) = (s.v(), s.l());
    assert!(l.z > 0.0, "a light below the plane: {l}");
    let shade: Vec<Vec3> = truth.iter().map(|&x| Vec3::splat(x)).collect();
    let one = |p: Planes| {
        let mut o = Planes::new(p.width, p.height, 1);
        for (d, c) in o.data.iter_mut().zip(p.data.chunks(p.channels)) {
            *d = c[0];
        }
        o
    };
    let exact = one(truth_level(&t.landing, &shade, k));
    let independent = pyramid::level_of((w, h), k, 1, |x, y, out| out[0] = truth[y * w + x]);
    let mut g2 = Planes::new(independent.width, independent.height, 1);
    g2.data
        .par_iter_mut()
        .zip(moments.moments.data.par_chunks(5))
        .for_each(|(o, m)| {
            let bbar = DVec2::new(m[0] as f64, m[1] as f64);
            let sn = slope_gaussian(bbar, [m[2] as f64, m[3] as f64, m[4] as f64], 0.0);
            let lv = ViewMasking::new(unit(v), bbar, sn).lambda;
            let ll = ViewMasking::new(unit(l), bbar, sn).lambda;
            *o = g2_lit_share(lv, ll) as f32;
        });
    // The probe: every n-th texel's rays.
    let per_texel = t.landing.rays_per_side * t.landing.rays_per_side;
    let texels = w * h;
    let probe = (PROBE_RAYS / per_texel.max(1)).clamp(1, texels);
    let settings = MarchSettings::default();
    let (view_ray, light_ray) = (Ray::new(DVec2::ZERO, v), Ray::new(DVec2::ZERO, l));
    let disagree: Vec<(usize, usize)> = (0..probe)
        .into_par_iter()
        .map(|j| {
            let x = j * texels / probe;
            let (mut n, mut bad) = (0, 0);
            for y in ray_origins(x % w, x / w, t.landing.rays_per_side) {
                let hit = march(field, &Ray { y, ..view_ray }, &settings);
                let (tc, tr) = field.texel_of(hit.x);
                let lit_texel = truth[tr * w + tc] > 0.5;
                let yl = hit.x - hit.z * light_ray.u;
                let lh = march(field, &Ray { y: yl, ..light_ray }, &settings);
                let lit_march = lh.z <= hit.above + LIT_TOLERANCE;
                n += 1;
                bad += usize::from(lit_texel != lit_march);
            }
            (n, bad)
        })
        .collect();
    let (n, bad) = disagree
        .iter()
        .fold((0, 0), |(a, b), (c, d)| (a + c, b + d));
    let figures = LitFigures {
        mean_exact: mean(&exact),
        mean_independent: mean(&independent),
        mean_g2: mean(&g2),
        independent_vs_exact: rel_rmse(&independent, &exact),
        g2_vs_exact: rel_rmse(&g2, &exact),
        probe_rays: n,
        march_disagreement: bad as f64 / n.max(1) as f64,
    };
    LitShares {
        exact,
        independent,
        g2,
        figures,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::{NormalMap, Surface};
    use crate::measure::parallax::{Relief, texel_aligned};
    use crate::render::Prepared;
    use crate::shadows::horizon::{DEFAULT_RADIUS, visibility};

    /// Looking straight down every ray lands in its own texel: the lit share of what is
    /// seen is today's lit fraction (within f32 rounding of the two reductions, 1e-6);
    /// Smith's G2 is a fraction; under a grazing light the bumps are partly shadowed.
    #[test]
    fn straight_down_the_lit_share_is_todays_lit_fraction() {
        let heights = crate::shadows::test_field();
        let normals = NormalMap::from_normals(
            heights.width,
            heights.height,
            heights.normals(),
            "heights",
            "test",
        );
        let p = Prepared::new(Surface {
            normals,
            albedo: None,
            roughness: None,
        });
        let light = Vec3::new(-0.8365, 0.4830, 0.2588);
        let s = Shading {
            view: Vec3::Z,
            light,
            ..Shading::default()
        };
        let relief = Relief::new(heights.clone(), 1.0);
        let truth = visibility(&heights, light, DEFAULT_RADIUS).data;
        let k = 2;
        let t = texel_aligned(&p, &s, &relief.field, k, 2);
        let lit = lit_shares(&t, &truth, &relief.field, &SlopeMoments::new(&p, k), &s, k);
        for (a, b) in lit.exact.data.iter().zip(&lit.independent.data) {
            assert!((a - b).abs() <= 1e-6, "{a} {b}");
        }
        assert!(lit.g2.data.iter().all(|g| (0.0..=1.0).contains(g)));
        let f = lit.figures;
        assert!(f.mean_exact > 0.3 && f.mean_exact < 0.99, "{f:?}");
        assert!(f.independent_vs_exact < 1e-5, "{f:?}");
    }
}
