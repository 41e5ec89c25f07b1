//! The shared tests of the visibility methods: each method's declared [`VisExpect`]
//! checked both ways on the shadows' test field (a property declared holds; one not
//! declared fails somewhere), reading the declarations instead of matching ids.

use super::*;
use crate::render::shadowed::visibility_pyramid;

/// The light at azimuth index `i` and elevation `e`.
fn light_at(s: &HorizonSettings, i: usize, e: f32) -> Vec3 {
    let phi = azimuth(s, i);
    Vec3::new(phi.cos() * e.cos(), phi.sin() * e.cos(), e.sin())
}

fn mean_abs(a: &[f32], b: &[f32]) -> f32 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum::<f32>() / a.len() as f32
}

struct Field {
    h: Heights,
    normals: Vec<Vec3>,
    hs: HorizonSettings,
    ss: ShadowMapSettings,
    horizon: Planes,
}

impl Field {
    fn new() -> Field {
        let h = crate::shadows::test_field();
        let hs = HorizonSettings::default();
        Field {
            normals: h.normals(),
            horizon: horizon_map(&h, &hs),
            h,
            hs,
            ss: ShadowMapSettings::default(),
        }
    }

    /// V^_k of `m` at every level, and the truth V_k, under `light`.
    fn levels(&self, m: &VisMethod, light: Vec3) -> (Vec<Planes>, Vec<Planes>) {
        let got = visibility_pyramid(
            m,
            &self.hs,
            &self.ss,
            &self.h,
            &self.normals,
            Some(&self.horizon),
            light,
        )
        .unwrap();
        let truth = crate::shadows::lit_fraction_pyramid(&self.h, light, self.hs.radius);
        (got, truth)
    }

    /// Lights at K azimuths and E thresholds, shadowing 10% to 90% of the field.
    fn tabulated(&self) -> Vec<Vec3> {
        [(0usize, 1usize), (3, 0), (9, 2), (5, 1)]
            .iter()
            .map(|&(i, j)| {
                let u = (j as f32 + 0.5) / self.hs.thresholds as f32;
                light_at(&self.hs, i, u.asin())
            })
            .collect()
    }
}

/// The worst mean |V^ - V| at level `k` over the tabulated lights.
fn worst_at(f: &Field, m: &VisMethod, k: usize) -> f32 {
    f.tabulated()
        .iter()
        .map(|&l| {
            let (got, truth) = f.levels(m, l);
            mean_abs(&got[k].data, &truth[k].data)
        })
        .fold(0.0f32, f32::max)
}

/// A property `what` of `m` declared (`declared`) holds (`holds`); one not declared
/// fails (`fails`); `value` is the figure that says.
fn both_ways(m: &VisMethod, declared: bool, holds: bool, fails: bool, what: &str, value: f32) {
    println!("{}: {what} {value:.4}", m.id);
    if declared {
        assert!(holds, "{} declared {what}: {value}", m.id);
    } else {
        assert!(fails, "{} not declared {what}: {value}", m.id);
    }
}

/// `exact_at_level0`: at level 0, lights at the K azimuths and E thresholds.
#[test]
fn exact_at_level_zero_as_declared() {
    let f = Field::new();
    for m in VIS_METHODS {
        let worst = worst_at(&f, m, 0);
        let what = "exact at level 0 (worst mean |V^ - V|)";
        both_ways(
            m,
            m.expect.exact_at_level0,
            worst <= 0.01,
            worst > 0.01,
            what,
            worst,
        );
    }
}

/// `upper_bound`: never below the truth at levels 0 to 4, lights at K azimuths and
/// elevations between the thresholds.
#[test]
fn an_upper_bound_as_declared() {
    let f = Field::new();
    for m in VIS_METHODS {
        let mut lowest = f32::INFINITY;
        for (i, e) in [(1usize, 0.25f32), (5, 0.4), (12, 0.15)] {
            let (got, truth) = f.levels(m, light_at(&f.hs, i, e));
            for k in 0..=4 {
                for (g, t) in got[k].data.iter().zip(&truth[k].data) {
                    lowest = lowest.min(g - t);
                }
            }
        }
        let what = "an upper bound (lowest V^ - V)";
        both_ways(
            m,
            m.expect.upper_bound,
            lowest >= -1e-3,
            lowest < -0.01,
            what,
            lowest,
        );
    }
}

/// `near_at_level3`: within 0.05 of the truth on average at level 3 under every
/// tabulated light.
#[test]
fn near_the_truth_at_level_three_as_declared() {
    let f = Field::new();
    for m in VIS_METHODS {
        let worst = worst_at(&f, m, 3);
        let what = "near at level 3 (worst mean |V^ - V|)";
        both_ways(
            m,
            m.expect.near_at_level3,
            worst <= 0.05,
            worst > 0.05,
            what,
            worst,
        );
    }
}
