//! Tests of the ground truth under an environment and of every method's environment path.

use super::*;
use crate::measure::metrics::compare;
use crate::methods::{Base, METHODS, MethodSettings};
use crate::planes::Planes;
use crate::render::ground_truth::ground_truth_texel_aligned;
use crate::render::prepared::Prepared;
use crate::render::{ground_truth_env_texel_aligned, method_env_texel_aligned};
use crate::{lobes::Lobe, lobes::Shading};
use glam::Vec3;

fn surface(spec: &str) -> Prepared {
    Prepared::new(crate::map::open(spec, &Default::default()).unwrap())
}

/// Random normals tilted up to 0.6 (31 degrees) in random azimuths (the shared tests'
/// bumpy map).
fn bumpy(w: usize, h: usize, seed: u64) -> Prepared {
    let mut rng = crate::numerics::rng::Rng::new(seed);
    let raw: Vec<Vec3> = (0..w * h)
        .map(|_| {
            let a = rng.next_f32() * std::f32::consts::TAU;
            let t = rng.next_f32() * 0.6;
            Vec3::new(t * a.cos(), t * a.sin(), 1.0)
        })
        .collect();
    Prepared::new(crate::map::Surface {
        normals: crate::map::NormalMap::from_normals(w, h, raw, "bumpy", "test"),
        albedo: None,
        roughness: None,
    })
}

fn lighting(spec: &str, w: usize, h: usize) -> Lighting {
    let env = Environment::from_spec(spec).unwrap().resized(w, h).unwrap();
    Lighting::new(&env, &|_| {})
}

fn shading(lobe: Lobe, kd: f32) -> Shading {
    Shading {
        kd,
        ks: 1.0,
        lobe,
        roughness: 0.3,
        ..Shading::default()
    }
}

fn max_of(p: &Planes) -> f32 {
    p.data.iter().fold(0.0f32, |m, v| m.max(v.abs()))
}

#[test]
fn one_bright_texel_is_the_directional_truth() {
    // The quadrature over one texel is E dOmega times the directional truth for its
    // direction: the same shade_texel and the same R_k, so equal up to f32 rounding (the
    // light's renormalisation and the product: 1e-5 of the peak).
    let p = surface("builtin:tiles@32x32"); // with its colour map
    let (i, j) = (5, 2);
    let mut t = vec![Vec3::ZERO; 16 * 8];
    t[j * 16 + i] = Vec3::new(2.0, 1.0, 0.5);
    let env = Environment::new(16, 8, t, "one texel").unwrap();
    let lit = Lighting::new(&env, &|_| {});
    let power = Vec3::new(2.0, 1.0, 0.5) * env.solid_angle(j) as f32;
    for lobe in Lobe::ALL {
        let mut s = shading(lobe, 0.7);
        let truth = |k| ground_truth_env_texel_aligned(&p, &s, &lit, k, &|_| {});
        let a: Vec<Planes> = (0..3).map(truth).collect();
        s.light = env.direction(i, j);
        for (k, a) in a.iter().enumerate() {
            let b = ground_truth_texel_aligned(&p, &s, k);
            let tol = 1e-5 * max_of(a).max(1e-6);
            for (n, (x, y)) in a.data.iter().zip(&b.data).enumerate() {
                let want = y * power[n % 3];
                assert!((x - want).abs() <= tol, "{lobe} level {k}: {x} vs {want}");
            }
        }
    }
}

#[test]
fn the_truth_converges_on_a_smooth_sky() {
    // The sun-less sky, Blinn-Phong 64 (a lobe about 13 degrees wide in l) on bumps:
    // halving the environment's texels (64x32 -> 128x64) changes the truth by less than
    // 2% relative RMSE (measured 0.5% at level 0), and less than 32x16 -> 128x64 does.
    let p = surface("builtin:bumps@64x64");
    let s = shading(Lobe::BlinnPhong, 0.5);
    let fine = lighting(BUILTIN_SKY_NOSUN, 128, 64);
    for k in [0, 3] {
        let t = |l: &Lighting| ground_truth_env_texel_aligned(&p, &s, l, k, &|_| {});
        let f = t(&fine);
        let m = compare(&f, &t(&lighting(BUILTIN_SKY_NOSUN, 64, 32))).rel_rmse;
        let c = compare(&f, &t(&lighting(BUILTIN_SKY_NOSUN, 32, 16))).rel_rmse;
        println!("level {k}: 32x16 {c:.5}, 64x32 {m:.5} against 128x64");
        assert!(m < 0.02, "level {k}: {m}");
        assert!(m < c, "level {k}: {m} vs {c}");
    }
}

/// Sum_l lambda_l (2l + 1) / (4 pi) P_l(t): the clamped cosine max(0, t) / pi cut at band L.
fn band_limited_cosine(order: usize, t: f64) -> f64 {
    let lam = crate::lobes::brdf::diffuse_lambdas(order);
    (0..=order)
        .map(|l| {
            lam[l] * (2 * l + 1) as f64 / (4.0 * std::f64::consts::PI)
                * crate::lobes::sh::legendre(l, t)
        })
        .sum()
}

#[test]
fn sh_diffuse_is_the_truth_up_to_the_cosine_truncation() {
    // sum_lm lambda_l e_lm p_lm = R_k[sum_j E'_j dOmega_j k_L(n_x . omega_j)] exactly (the
    // addition theorem), so against the quadrature of the band-limited kernel it agrees to
    // f32 rounding (1e-4 of the peak); against the truth its error is at most
    // max_t |k(t) - k_L(t)| sum_j E'_j dOmega_j.
    let p = surface("builtin:bumps@32x32");
    let s = shading(Lobe::BlinnPhong, 1.0);
    let s = Shading { ks: 0.0, ..s };
    let lit = lighting(BUILTIN_SKY, 64, 32);
    let entry = crate::methods::by_id("sh").unwrap();
    let order = MethodSettings::default().get(&crate::methods::sh::SH_ORDER);
    let m = entry.build(&MethodSettings::default());
    let baked = p.bake_to(m, 2, &|_| {});
    let kmax = (0..=20_000)
        .map(|i| {
            let t = -1.0 + i as f64 / 10_000.0;
            (t.max(0.0) / std::f64::consts::PI - band_limited_cosine(order, t)).abs()
        })
        .fold(0.0, f64::max);
    let total: Vec3 = lit.texels().iter().map(|t| t.power).sum();
    for k in 0..=2 {
        let sh = method_env_texel_aligned(&p, &baked, &s, &lit, k);
        let truth = ground_truth_env_texel_aligned(&p, &s, &lit, k, &|_| {});
        let kl = crate::pyramid::level_of((32, 32), k, 3, |x, y, out| {
            let n = p.map.at(x, y);
            let v: Vec3 = lit
                .texels()
                .iter()
                .map(|t| t.power * band_limited_cosine(order, n.dot(t.dir) as f64) as f32)
                .sum();
            out.copy_from_slice(&v.to_array());
        });
        let tol = 1e-4 * max_of(&kl);
        for (n, ((a, b), c)) in sh.data.iter().zip(&kl.data).zip(&truth.data).enumerate() {
            assert!((a - b).abs() <= tol, "level {k}: {a} vs {b}");
            let bound = kmax as f32 * total[n % 3] + tol;
            assert!(
                (a - c).abs() <= bound,
                "level {k}: {a} vs truth {c} (bound {bound})"
            );
        }
        println!(
            "level {k}: sh diffuse rel RMSE against the truth {:.4} (kernel error bound {kmax:.4})",
            compare(&truth, &sh).rel_rmse
        );
    }
}

/// Relative RMSE of every method against the truth, levels `levels`, under `s` and `lit`.
fn errors(
    p: &Prepared,
    s: &Shading,
    lit: &Lighting,
    levels: std::ops::RangeInclusive<usize>,
) -> Vec<(&'static str, bool, Vec<f64>)> {
    let truths: Vec<Planes> = levels
        .clone()
        .map(|k| ground_truth_env_texel_aligned(p, s, lit, k, &|_| {}))
        .collect();
    METHODS
        .iter()
        .map(|e| {
            let m = e.build_for(&MethodSettings::default(), Base::of(s));
            let baked = p.bake_to(m, *levels.end(), &|_| {});
            let errs = levels
                .clone()
                .zip(&truths)
                .map(|(k, t)| {
                    let img = method_env_texel_aligned(p, &baked, s, lit, k);
                    for v in &img.data {
                        assert!(v.is_finite() && *v >= 0.0, "{} level {k}: {v}", e.id());
                    }
                    compare(t, &img).rel_rmse
                })
                .collect();
            (e.id(), e.info.expect.filters_the_ndf, errs)
        })
        .collect()
}

#[test]
fn every_method_under_the_environment() {
    // Under the sky with its sun, every method gives finite, non-negative radiance at
    // levels 0..=4 of a bumpy map, and at levels 3 and 4 (8x8 and 16x16 texels per
    // footprint of random normals, as the shared directional test's map) each method
    // that filters the NDF is closer to the truth than averaged normals, under
    // Blinn-Phong 16 (where SH at order 7 holds) and under GGX of roughness 0.3.
    let p = bumpy(64, 64, 5);
    let lit = lighting(BUILTIN_SKY, 32, 16);
    for lobe in Lobe::ALL {
        let s = Shading {
            alpha: 16.0,
            ..shading(lobe, 0.3)
        };
        let errs = errors(&p, &s, &lit, 0..=4);
        let linear = errs.iter().find(|e| e.0 == "linear").unwrap().2.clone();
        for (id, filters, e) in &errs {
            println!("{lobe} {id:8} {e:.3?}");
            if *filters {
                for k in [3, 4] {
                    assert!(
                        e[k] < linear[k],
                        "{lobe} {id} level {k}: {} vs linear {}",
                        e[k],
                        linear[k]
                    );
                }
            }
        }
    }
}

/// The numbers of the module's documentation: the truth's time for a 256x256 map under
/// 64x32 and 128x64 environments, and each method's relative RMSE at levels 0..=4 on
/// the shipped brick map. `cargo test --release -p ndfscope-core --lib env::tests_methods::measure -- --ignored --nocapture`.
#[test]
#[ignore]
fn measure() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets");
    let p = surface(&format!("{root}/maps/adsk_bricks_10_normal_256.exr"));
    let asset = format!("{root}/env/rooitou_park.exr");
    let mut specs = vec![BUILTIN_SKY.to_string()];
    if std::path::Path::new(&asset).exists() {
        specs.push(asset);
    }
    for spec in &specs {
        for (w, h) in [(64, 32), (128, 64)] {
            let t0 = web_time::Instant::now();
            let lit = lighting(spec, w, h);
            let made = t0.elapsed();
            for lobe in Lobe::ALL {
                let s = shading(lobe, 0.3);
                let t1 = web_time::Instant::now();
                let _ = ground_truth_env_texel_aligned(&p, &s, &lit, 0, &|_| {});
                println!(
                    "{spec} {w}x{h} ({} clipped texels): Lighting {:.2} s, {lobe} truth 256x256 level 0 {:.2} s",
                    lit.texels().len(),
                    made.as_secs_f64(),
                    t1.elapsed().as_secs_f64()
                );
            }
        }
        let lit = lighting(spec, 64, 32);
        for lobe in Lobe::ALL {
            let s = shading(lobe, 0.3);
            for (id, _, e) in errors(&p, &s, &lit, 0..=4) {
                println!("{spec} 64x32 {lobe} {id:8} rel RMSE levels 0..4 {e:.4?}");
            }
        }
    }
}
