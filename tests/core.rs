//! The reduction operator and the exact ground truth (MATH.md, "Frame, decoding,
//! footprints" and "Ground truth").

use glam::Vec3;
use ndfscope_core::lobes::Shading;
use ndfscope_core::map::{NormalMap, Surface};
use ndfscope_core::planes::Planes;
use ndfscope_core::pyramid::{self, Footprints, level_count, level_size};
use ndfscope_core::render::{self, Prepared, Rng};

/// A deterministic bumpy field of unit normals.
fn bumpy(w: usize, h: usize, seed: u64) -> NormalMap {
    let mut rng = Rng::new(seed);
    let raw: Vec<Vec3> = (0..w * h)
        .map(|_| {
            let a = rng.next_f32() * std::f32::consts::TAU;
            let t = rng.next_f32() * 0.6;
            Vec3::new(t * a.cos(), t * a.sin(), 1.0)
        })
        .collect();
    NormalMap::from_normals(w, h, raw, "test", "test")
}

fn random_planes(w: usize, h: usize, c: usize, seed: u64) -> Planes {
    let mut rng = Rng::new(seed);
    Planes::from_fn(w, h, c, |_, _, t| {
        t.iter_mut().for_each(|v| *v = rng.next_f32())
    })
}

const SIZES: &[(usize, usize)] = &[
    (1, 1),
    (2, 1),
    (7, 1),
    (3, 5),
    (64, 64),
    (745, 745),
    (1024, 512),
    (37, 200),
];

#[test]
fn level_sizes_follow_the_gpu_rule() {
    assert_eq!(level_count(1, 1), 1);
    assert_eq!(level_count(1024, 512), 11);
    assert_eq!(level_count(745, 745), 10);
    assert_eq!(level_size(745, 745, 1), (372, 372));
    assert_eq!(level_size(745, 745, 9), (1, 1));
    assert_eq!(level_size(1024, 512, 10), (1, 1));
    assert_eq!(level_size(1024, 512, 9), (2, 1));
    for &(w, h) in SIZES {
        let n = level_count(w, h);
        assert_eq!(level_size(w, h, n - 1), (1, 1), "{w}x{h}");
        if n > 1 {
            assert_ne!(level_size(w, h, n - 2), (1, 1), "{w}x{h}");
        }
    }
}

/// Every step preserves the mean exactly (area-weighted box, all parents of equal
/// area), on odd and non-square sizes down to 1x1. Tolerance: f32 summation, 1e-5
/// relative to values in [0, 1].
#[test]
fn reduction_preserves_the_weighted_mean() {
    for &(w, h) in SIZES {
        let levels = pyramid::pyramid(random_planes(w, h, 2, 7));
        let mean = |p: &Planes, c: usize| -> f64 {
            p.data
                .iter()
                .skip(c)
                .step_by(2)
                .map(|&v| v as f64)
                .sum::<f64>()
                / p.len_texels() as f64
        };
        for c in 0..2 {
            let m0 = mean(&levels[0], c);
            for (k, l) in levels.iter().enumerate() {
                assert_eq!((l.width, l.height), level_size(w, h, k));
                assert!(
                    (mean(l, c) - m0).abs() < 1e-5,
                    "{w}x{h} level {k}: {} vs {m0}",
                    mean(l, c)
                );
            }
        }
    }
}

/// Each step's weights sum to 1 per parent, and a parent covers [i s, (i+1) s).
#[test]
fn step_weights_are_overlaps() {
    let t = pyramid::AxisTaps::step(745, 372);
    let s = 745.0 / 372.0;
    for i in 0..372 {
        let taps: Vec<_> = t.taps(i).collect();
        let sum: f32 = taps.iter().map(|x| x.1).sum();
        assert!((sum - 1.0).abs() < 1e-6);
        let first = taps[0].0 as f64;
        assert_eq!(first, (i as f64 * s).floor());
    }
    // Exact halving is the plain 2x2 box.
    let t = pyramid::AxisTaps::step(8, 4);
    assert_eq!(t.taps(1).collect::<Vec<_>>(), vec![(2, 0.5), (3, 0.5)]);
}

/// The composite footprints of R_k give the same values as k reduction steps.
/// Tolerance 1e-5 (f32 rounding over up to 10 steps).
#[test]
fn composite_footprints_equal_repeated_steps() {
    for &(w, h) in SIZES {
        let base = random_planes(w, h, 1, 3);
        let levels = pyramid::pyramid(base.clone());
        let fp = Footprints::new(w, h);
        for (k, l) in levels.iter().enumerate() {
            for j in 0..l.height {
                for i in 0..l.width {
                    let direct: f64 = fp
                        .texels(k, i, j)
                        .map(|(x, y, wt)| wt as f64 * base.texel(x, y)[0] as f64)
                        .sum();
                    let wsum: f64 = fp.texels(k, i, j).map(|t| t.2 as f64).sum();
                    assert!((wsum - 1.0).abs() < 1e-5);
                    let v = l.texel(i, j)[0] as f64;
                    assert!(
                        (direct - v).abs() < 1e-5,
                        "{w}x{h} k{k} ({i},{j}): {direct} vs {v}"
                    );
                }
            }
        }
    }
}

/// The fused first step (encode on the fly) equals encoding then reducing.
#[test]
fn implicit_level_zero_equals_stored() {
    let (w, h) = (37, 200);
    let base = random_planes(w, h, 3, 11);
    let stored = pyramid::pyramid(base.clone());
    let implicit = pyramid::build_implicit(
        (w, h),
        3,
        usize::MAX,
        |x, y, o| o.copy_from_slice(base.texel(x, y)),
        &|_| {},
    );
    assert_eq!(implicit.len(), stored.len() - 1);
    for (a, b) in implicit.iter().zip(&stored[1..]) {
        for (x, y) in a.data.iter().zip(&b.data) {
            assert!((x - y).abs() < 1e-6);
        }
    }
    let partial = pyramid::build_implicit(
        (w, h),
        3,
        2,
        |x, y, o| o.copy_from_slice(base.texel(x, y)),
        &|_| {},
    );
    assert_eq!(partial.len(), 2);
}

/// The ground truth of the texel-aligned view equals brute-force supersampling of the
/// same footprints: a 64x64 map at level 3 (8x8 texels per pixel), each pixel sampled
/// with 64x64 jittered strata, each stratum inside one texel, so the box-filtered
/// average is exact up to rounding (1e-4 relative). For an odd size (45x27) the footprints of R_k are not plain boxes; there
/// the pyramid value is checked against the direct weighted sum over the footprint.
#[test]
fn texel_aligned_ground_truth_equals_brute_force() {
    let s = Shading {
        alpha: 40.0,
        light: Vec3::new(0.3, -0.2, 0.9),
        view: Vec3::new(-0.2, 0.1, 1.0),
        kd: 0.3,
        ks: 1.0,
        ..Default::default()
    };
    let map = bumpy(64, 64, 5);
    let p = Prepared::new(Surface {
        normals: map.clone(),
        albedo: None,
        roughness: None,
    });
    let gt = render::ground_truth_texel_aligned(&p, &s, 3);
    let (l, hv) = (s.l(), s.h());
    let mut rng = Rng::new(9);
    for j in 0..8 {
        for i in 0..8 {
            let mut acc = glam::DVec3::ZERO;
            let n = 64;
            for a in 0..n {
                for b in 0..n {
                    // Jitter within the stratum (1/8 of a texel).
                    // f64, so that a point near a stratum's edge cannot round into the next texel.
                    let u = (a as f64 + rng.next_f32() as f64) / n as f64;
                    let v = (b as f64 + rng.next_f32() as f64) / n as f64;
                    let (x, y) = (
                        ((i as f64 + u) * 8.0) as usize,
                        ((j as f64 + v) * 8.0) as usize,
                    );
                    acc += render::shade_normal(map.at(x, y), Vec3::ONE, l, hv, &s).as_dvec3();
                }
            }
            let want = (acc / (n * n) as f64).as_vec3();
            let got = Vec3::from_slice(gt.texel(i, j));
            assert!(
                (got - want).length() <= 1e-4 * want.length().max(1e-3),
                "({i},{j}) {got} vs {want}"
            );
        }
    }
    let map = bumpy(45, 27, 6);
    let p = Prepared::new(Surface {
        normals: map.clone(),
        albedo: None,
        roughness: None,
    });
    for k in 0..p.level_count() {
        let gt = render::ground_truth_texel_aligned(&p, &s, k);
        for j in 0..gt.height {
            for i in 0..gt.width {
                let want: Vec3 = p
                    .footprints
                    .texels(k, i, j)
                    .map(|(x, y, w)| render::shade_normal(map.at(x, y), Vec3::ONE, l, hv, &s) * w)
                    .sum();
                let got = Vec3::from_slice(gt.texel(i, j));
                assert!(
                    (got - want).length() <= 1e-4 * want.length().max(1e-3),
                    "k{k} ({i},{j})"
                );
            }
        }
    }
}

/// Supersampling in the perspective view converges: 256 spp and 1024 spp agree far
/// better than 1 spp and 1024 spp. Monte Carlo error falls as 1/sqrt(spp), so 256 spp
/// should be about 16x closer than 1 spp; 4x is asserted, leaving room for the noise of
/// the 1024-spp reference itself.
#[test]
fn supersampling_converges() {
    let p = Prepared::new(Surface {
        normals: bumpy(128, 128, 8),
        albedo: None,
        roughness: None,
    });
    let cam = ndfscope_core::render::Perspective {
        width: 48,
        height: 32,
        ..Default::default()
    };
    let s = Shading::default();
    let reference = render::supersampled_perspective(&p, &s, &cam, 1024, 1);
    let err = |spp| {
        ndfscope_core::measure::metrics::compare(
            &reference,
            &render::supersampled_perspective(&p, &s, &cam, spp, 2),
        )
        .rel_rmse
    };
    let (e1, e256) = (err(1), err(256));
    assert!(e256 < 0.25 * e1, "1 spp {e1}, 256 spp {e256}");
}

/// The repair rule: NaN, infinite, zero -> (0,0,1); back-facing keeps its azimuth.
#[test]
fn repair_counts_and_rules() {
    let raw = vec![
        Vec3::new(f32::NAN, 0.0, 1.0),
        Vec3::ZERO,
        Vec3::new(f32::INFINITY, 0.0, 0.0),
        Vec3::new(0.6, 0.8, -0.5),
        Vec3::new(0.0, 0.0, 2.0),
    ];
    let m = NormalMap::from_normals(5, 1, raw, "t", "t");
    assert_eq!(m.report.repaired_invalid, 3);
    assert_eq!(m.report.repaired_back_facing, 1);
    assert_eq!(m.at(0, 0), Vec3::Z);
    // n.z set to 1e-3, then renormalised: the azimuth (y/x) is kept.
    let b = m.at(3, 0);
    let unit = Vec3::new(0.6, 0.8, -0.5).normalize();
    let want = Vec3::new(unit.x, unit.y, 1e-3).normalize();
    assert!((b - want).length() < 1e-6, "{b}");
    assert_eq!(m.at(4, 0), Vec3::Z);
}

/// Records written before the GGX lobe and roughness maps existed still read: a missing
/// lobe is Blinn-Phong with roughness 0.5, a missing roughness map is none.
#[test]
fn older_shading_and_map_records_read_with_defaults() {
    let old = r#"{"alpha": 32.0, "light": [0.0, 0.0, 1.0], "view": [0.0, 0.0, 1.0], "kd": 0.0, "ks": 1.0}"#;
    let s: Shading = serde_json::from_str(old).unwrap();
    assert_eq!(s.lobe, ndfscope_core::lobes::Lobe::BlinnPhong);
    assert_eq!(s.roughness, 0.5);
    let v = serde_json::to_value(Shading {
        lobe: ndfscope_core::lobes::Lobe::Ggx,
        roughness: 0.3,
        ..s
    })
    .unwrap();
    assert_eq!(v["lobe"], "ggx");
    assert_eq!(v["roughness"].as_f64().unwrap() as f32, 0.3);
    for bad in [-0.1f32, 1.5, f32::NAN] {
        let e = Shading {
            roughness: bad,
            ..s
        }
        .validate()
        .unwrap_err()
        .to_string();
        assert!(e.contains("roughness"), "{e}");
    }
    let spec: ndfscope_core::map::MapSpec =
        serde_json::from_str(r#"{"spec": "builtin:tiles@8x8", "color": null}"#).unwrap();
    assert_eq!(
        (spec.roughness.clone(), spec.roughness_channel, spec.gloss),
        (None, None, false)
    );
    let mut spec = spec;
    spec.roughness_channel = Some(ndfscope_core::map::RoughnessChannel::Grey);
    let v = serde_json::to_value(&spec).unwrap();
    assert_eq!(v["roughness_channel"], "grey");
}
