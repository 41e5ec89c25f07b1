//! The vMF-mixture method against MATH.md: known numbers, V-grooves, identical normals,
//! normalisation, the green flip, the level-0 lobe, A(kappa), exact fits and EM itself.

use glam::Vec3;
use ndfscope_core::lobes::brdf::{blinn_phong, lambert};
use ndfscope_core::map::NormalMap;
use ndfscope_core::methods::vmf::{self, Lobe, VMF_LOBES};
use ndfscope_core::methods::{self, Baked, KAPPA_CAP, Method, MethodSettings, blurred_delta};
use ndfscope_core::numerics::rng::Rng;
use ndfscope_core::planes::Planes;
use ndfscope_core::pyramid::Footprints;
use std::f64::consts::PI;
use std::sync::Arc;

/// A vMF sample of concentration `kappa` around `mu` (Wood 1994 on S^2: the cosine to the
/// mean is exactly 1 + ln(u + (1 - u) exp(-2 kappa)) / kappa).
fn sample_vmf(rng: &mut Rng, mu: Vec3, kappa: f64) -> Vec3 {
    let u = rng.next_f64_open0();
    let w = 1.0 + (u + (1.0 - u) * (-2.0 * kappa).exp()).ln() / kappa;
    let phi = 2.0 * PI * rng.next_f64_open0();
    let s = (1.0 - w * w).max(0.0).sqrt();
    let local = Vec3::new((s * phi.cos()) as f32, (s * phi.sin()) as f32, w as f32);
    let (t, b) = mu.any_orthonormal_pair();
    (t * local.x + b * local.y + mu * local.z).normalize()
}

fn bake(map: &NormalMap, k: usize) -> Vec<Planes> {
    let fp = Footprints::new(map.width, map.height);
    vmf::bake(map, &fp, k, usize::MAX, &|_| {}).0
}

fn all_lobes(p: &[f32]) -> Vec<Lobe> {
    vmf::lobes(p).collect()
}

/// A smooth bumpy field plus per-texel noise, seeded.
fn bumpy(w: usize, h: usize, seed: u64) -> NormalMap {
    NormalMap::from_normals(w, h, bumpy_raw(w, h, seed), "bumpy", "test")
}

/// The unnormalised normals of [`bumpy`].
fn bumpy_raw(w: usize, h: usize, seed: u64) -> Vec<Vec3> {
    let mut rng = Rng::from_state(seed);
    let mut v = Vec::with_capacity(w * h);
    for y in 0..h {
        for x in 0..w {
            let (u, t) = (x as f32 * 0.7, y as f32 * 0.45);
            let dx = u.cos() * 0.5
                + (u * 2.3 + t).sin() * 0.3
                + 0.3 * (rng.next_f64_open0() as f32 - 0.5);
            let dy = t.sin() * 0.5
                + (t * 1.7 - u).cos() * 0.3
                + 0.3 * (rng.next_f64_open0() as f32 - 0.5);
            v.push(Vec3::new(-dx, -dy, 1.0));
        }
    }
    v
}

#[test]
fn kappa_10_samples_give_the_known_numbers() {
    // MATH.md: normals drawn from a vMF of kappa 10 have r = 0.900, Banerjee gives 10.37.
    let mut rng = Rng::from_state(7);
    let samples: Vec<(Vec3, f32)> = (0..40_000)
        .map(|_| (sample_vmf(&mut rng, Vec3::Z, 10.0), 1.0))
        .collect();
    let mean: Vec3 = samples.iter().map(|s| s.0).sum::<Vec3>() / samples.len() as f32;
    let r = mean.length();
    assert!((r - 0.900).abs() < 0.005, "r {r}");
    let fit = vmf::fit(&samples, 1);
    assert_eq!(fit.len(), 1);
    assert!((fit[0].weight - 1.0).abs() < 1e-6);
    assert!(fit[0].mean.dot(Vec3::Z) > 0.9999, "{:?}", fit[0]);
    assert!((fit[0].kappa - 10.37).abs() < 0.3, "kappa {}", fit[0].kappa);
    // The fit is Banerjee's estimate of the samples' own r.
    let want = vmf::banerjee_kappa(r as f64);
    assert!(
        (fit[0].kappa - want).abs() < 1e-3 * want,
        "{} vs {want}",
        fit[0].kappa
    );

    // The same through the bake: a 128x128 map of such normals, K = 1, top texel.
    let normals: Vec<Vec3> = (0..128 * 128)
        .map(|_| sample_vmf(&mut rng, Vec3::Z, 10.0))
        .collect();
    let map = NormalMap::from_normals(128, 128, normals, "vmf10", "test");
    let levels = bake(&map, 1);
    let top = all_lobes(levels.last().unwrap().texel(0, 0));
    assert_eq!(top.len(), 1);
    assert!((top[0].kappa - 10.37).abs() < 0.3, "kappa {}", top[0].kappa);
}

fn v_groove(w: usize, h: usize) -> (NormalMap, Vec3, Vec3) {
    let s = 30f32.to_radians();
    let a = Vec3::new(s.sin(), 0.0, s.cos());
    let b = Vec3::new(-s.sin(), 0.0, s.cos());
    let v = (0..w * h)
        .map(|i| if (i % w).is_multiple_of(2) { a } else { b })
        .collect();
    (NormalMap::from_normals(w, h, v, "groove", "test"), a, b)
}

#[test]
fn v_groove_gives_two_lobes_or_one_at_the_mean() {
    let (map, a, b) = v_groove(8, 8);
    for k in [2, 4] {
        for level in bake(&map, k) {
            for y in 0..level.height {
                for x in 0..level.width {
                    let l = all_lobes(level.texel(x, y));
                    assert_eq!(l.len(), 2, "K {k}: {l:?}");
                    for lobe in &l {
                        assert!((lobe.weight - 0.5).abs() < 1e-6, "{l:?}");
                        assert_eq!(lobe.kappa, KAPPA_CAP);
                    }
                    let d = |n: Vec3| l.iter().map(|o| o.mean.dot(n)).fold(-1.0, f32::max);
                    assert!(d(a) > 1.0 - 1e-6 && d(b) > 1.0 - 1e-6, "{l:?}");
                }
            }
        }
    }
    // K = 1: one lobe at the mean, kappa = Banerjee(cos 30) = 7.794.
    let want = vmf::banerjee_kappa(30f64.to_radians().cos());
    assert!((want - 7.7942).abs() < 1e-3);
    for level in bake(&map, 1) {
        let l = all_lobes(level.texel(0, 0));
        assert_eq!(l.len(), 1);
        assert!(l[0].mean.dot(Vec3::Z) > 1.0 - 1e-6, "{l:?}");
        assert!((l[0].weight - 1.0).abs() < 1e-6);
        assert!((l[0].kappa - want).abs() < 0.01, "{} vs {want}", l[0].kappa);
    }
    // Evaluated: two peaks (at the facets, not between them) with K = 2, one with K = 1.
    let m = methods::by_id("vmf").unwrap();
    for (k, two) in [(2, true), (1, false)] {
        let method = (m.make)(&MethodSettings::with(&VMF_LOBES, k));
        let e = method.evaluator(50.0);
        let top = bake(&map, k).pop().unwrap();
        let p = top.texel(0, 0);
        let (fa, fm) = (e.ndf(p, a, 0.01), e.ndf(p, Vec3::Z, 0.01));
        assert_eq!(fa > fm, two, "K {k}: at facet {fa}, between {fm}");
        let (sa, sm) = (e.specular(p, a), e.specular(p, Vec3::Z));
        assert_eq!(sa > sm, two, "K {k}: at facet {sa}, between {sm}");
    }
    // The one-off fit agrees.
    let fit = vmf::fit(&[(a, 1.0), (b, 1.0)], 2);
    assert_eq!(fit.len(), 2);
    assert!(fit.iter().all(|l| (l.weight - 0.5).abs() < 1e-6));
}

#[test]
fn identical_normals_reduce_to_level_0() {
    let n = Vec3::new(0.3, -0.2, 0.93).normalize();
    for (w, h) in [(16, 16), (12, 10), (7, 1)] {
        let map = NormalMap::constant(w, h, n);
        for k in [1, 4, 8] {
            let method = vmf::Vmf::new(k);
            let mut want = vec![0.0; method.channels()];
            method.encode(map.at(0, 0), &mut want);
            for level in bake(&map, k) {
                for t in level.data.chunks_exact(level.channels) {
                    assert!((t[0] - 1.0).abs() < 1e-6, "{t:?}");
                    assert_eq!(&t[1..], &want[1..], "{w}x{h} K {k}");
                }
            }
        }
    }
}

/// The integral over the sphere of `f`, midpoint rule in (cos theta, phi).
fn sphere_integral(f: impl Fn(Vec3) -> f64) -> f64 {
    let (nt, np) = (1500, 600);
    let mut s = 0.0;
    for i in 0..nt {
        let t = -1.0 + 2.0 * (i as f64 + 0.5) / nt as f64;
        let st = (1.0 - t * t).sqrt();
        for j in 0..np {
            let p = 2.0 * PI * (j as f64 + 0.5) / np as f64;
            s += f(Vec3::new(
                (st * p.cos()) as f32,
                (st * p.sin()) as f32,
                t as f32,
            ));
        }
    }
    s * 4.0 * PI / (nt * np) as f64
}

#[test]
fn specular_integrates_to_one() {
    // Quadrature tolerance 2e-3 (1500 x 600 midpoint grid, lobes no sharper than alpha 64).
    let map = bumpy(32, 32, 3);
    let levels = bake(&map, 4);
    let method = vmf::Vmf::new(4);
    for alpha in [8.0, 64.0] {
        let e = method.evaluator(alpha);
        for (k, x, y) in [(1, 3, 5), (3, 1, 2), (5, 0, 0)] {
            let p = levels[k - 1].texel(x, y);
            assert!(all_lobes(p).len() > 1, "level {k}: a mixture, not one lobe");
            let s = sphere_integral(|h| {
                let v = e.specular(p, h);
                assert!(v >= 0.0);
                v as f64
            });
            assert!((s - 1.0).abs() < 2e-3, "alpha {alpha} level {k}: {s}");
        }
    }
}

fn mirror_y(v: Vec3) -> Vec3 {
    Vec3::new(v.x, -v.y, v.z)
}

#[test]
fn green_flip_mirrors_the_lobes() {
    // The flip is applied to the texels as decoded, before normalisation, as a loader does.
    let raw = bumpy_raw(24, 20, 11);
    let map = NormalMap::from_normals(24, 20, raw.clone(), "bumpy", "test");
    let flipped = NormalMap::from_normals(
        24,
        20,
        raw.iter().map(|&n| mirror_y(n)).collect(),
        "flipped",
        "test",
    );
    let method = vmf::Vmf::new(3);
    let e = method.evaluator(30.0);
    let h = Vec3::new(0.2, 0.35, 0.9).normalize();
    let (a, b) = (bake(&map, 3), bake(&flipped, 3));
    for (la, lb) in a.iter().zip(&b) {
        for (pa, pb) in la
            .data
            .chunks_exact(la.channels)
            .zip(lb.data.chunks_exact(lb.channels))
        {
            let (oa, ob) = (all_lobes(pa), all_lobes(pb));
            assert_eq!(oa.len(), ob.len());
            for (x, y) in oa.iter().zip(&ob) {
                assert!((x.weight - y.weight).abs() < 1e-6, "{x:?} {y:?}");
                assert!((x.kappa - y.kappa).abs() <= 1e-5 * x.kappa, "{x:?} {y:?}");
                assert!((mirror_y(x.mean) - y.mean).length() < 1e-6, "{x:?} {y:?}");
            }
            let (sa, sb) = (e.specular(pa, h), e.specular(pb, mirror_y(h)));
            assert!((sa - sb).abs() <= 1e-5 * sa.max(1e-6), "{sa} vs {sb}");
            let (da, db) = (e.diffuse(pa, h), e.diffuse(pb, mirror_y(h)));
            assert!((da - db).abs() <= 1e-6, "{da} vs {db}");
        }
    }
}

#[test]
fn level_0_is_the_blinn_phong_lobe() {
    let method = vmf::Vmf::new(4);
    let n = Vec3::new(0.1, 0.2, 0.97).normalize();
    let mut p = vec![0.0; method.channels()];
    method.encode(n, &mut p);
    assert_eq!(
        all_lobes(&p),
        vec![Lobe {
            weight: 1.0,
            mean: n,
            kappa: KAPPA_CAP
        }]
    );
    for alpha in [10.0f32, 100.0, 512.0] {
        let e = method.evaluator(alpha);
        let a2 = KAPPA_CAP * alpha / (KAPPA_CAP + alpha);
        assert_eq!(vmf::convolved_alpha(KAPPA_CAP, alpha), a2);
        for h in [n, Vec3::new(0.3, 0.1, 0.95).normalize(), Vec3::Z] {
            let t = n.dot(h);
            let got = e.specular(&p, h);
            let exact = blinn_phong(t, a2);
            assert!((got - exact).abs() <= 1e-6 * exact, "{got} vs {exact}");
            // alpha' = alpha - d with d about alpha^2 / 10^6: the plain lobe to within the
            // first-order change d (|ln t| + 1 / (alpha + 1)).
            let plain = blinn_phong(t, alpha);
            let d = alpha - a2;
            assert!((d - alpha * alpha / (KAPPA_CAP + alpha)).abs() < 1e-6 * alpha);
            let bound = 1.1 * d * (-t.ln() + 1.0 / (alpha + 1.0)) + 1e-6;
            assert!((got / plain - 1.0).abs() <= bound, "{got} vs {plain}");
        }
        let l = Vec3::new(-0.4, 0.3, 0.8).normalize();
        let d = e.diffuse(&p, l);
        assert!((d - lambert(n.dot(l))).abs() <= 2e-6 * d, "{d}");
        // The NDF is the delta, widened by blur as a delta is.
        for blur in [1e-3f32, 1e-2] {
            let m = Vec3::new(0.12, 0.21, 0.97).normalize();
            let (got, want) = (e.ndf(&p, m, blur), blurred_delta(n, m, blur));
            assert!(
                (got - want).abs() <= 1e-3 * want,
                "blur {blur}: {got} vs {want}"
            );
        }
    }
}

#[test]
fn mean_length_limits() {
    let a = |k: f32| vmf::mean_length(k) as f64;
    assert_eq!(a(0.0), 0.0);
    assert!((a(1e-6) - 1e-6 / 3.0).abs() < 1e-12);
    assert!((a(1e-4) / (1e-4 / 3.0) - 1.0).abs() < 1e-6);
    // Across the switch from the series to coth at 1e-3, to f32 precision.
    let k = 1e-3f64;
    let exact = 1.0 / k.tanh() - 1.0 / k;
    for kk in [0.999e-3f32, 1e-3, 1.001e-3] {
        assert!((a(kk) / exact - 1.0).abs() < 2e-3, "{kk}: {}", a(kk));
    }
    assert!((a(1.0) - 0.313_035_285_5).abs() < 1e-6);
    assert!((a(10.0) - 0.900_000_004).abs() < 1e-6);
    assert!((a(100.0) - 0.99).abs() < 1e-6);
    assert!((a(KAPPA_CAP) - (1.0 - 1e-6)).abs() < 1e-7);
    let mut prev = 0.0;
    for i in 0..200 {
        let k = 10f32.powf(-6.0 + 12.0 * i as f32 / 199.0);
        let v = a(k);
        assert!(v >= prev && v < 1.0, "{k}: {v}");
        prev = v;
    }
}

#[test]
fn banerjee_and_log_normaliser() {
    assert!((vmf::banerjee_kappa(0.9) - 10.3737).abs() < 1e-3);
    assert_eq!(vmf::banerjee_kappa(0.0), 0.0);
    assert_eq!(vmf::banerjee_kappa(1.0), KAPPA_CAP);
    assert_eq!(vmf::banerjee_kappa(1.0 - 1e-9), KAPPA_CAP);
    assert_eq!(vmf::banerjee_kappa(1.5), KAPPA_CAP);
    // log(kappa / (4 pi sinh kappa)) + kappa, directly, where that is stable.
    for k in [0.01f64, 0.5, 3.0, 40.0] {
        let want = (k / (4.0 * PI * k.sinh())).ln() + k;
        assert!((vmf::log_norm(k) - want).abs() < 1e-9, "{k}");
    }
    assert!((vmf::log_norm(0.0) + (4.0 * PI).ln()).abs() < 1e-12);
    assert!((vmf::log_norm(1e-8) + (4.0 * PI).ln()).abs() < 1e-7);
    assert!((vmf::log_norm(1e6) - (1e6f64.ln() - (2.0 * PI).ln())).abs() < 1e-12);
}

#[test]
fn few_distinct_normals_fit_exactly() {
    let ns = [
        Vec3::new(0.4, 0.0, 0.9).normalize(),
        Vec3::new(-0.2, 0.3, 0.9).normalize(),
        Vec3::Z,
    ];
    // Columns cycle through the three: counts 5, 4, 3 over a 12-wide row.
    let (w, h) = (12, 12);
    let v: Vec<Vec3> = (0..w * h)
        .map(|i| {
            let x = i % w;
            ns[if x < 5 {
                0
            } else if x < 9 {
                1
            } else {
                2
            }]
        })
        .collect();
    let map = NormalMap::from_normals(w, h, v, "three", "test");
    let top = bake(&map, 4).pop().unwrap();
    let l = all_lobes(top.texel(0, 0));
    assert_eq!(l.len(), 3, "{l:?}");
    let want = [5.0 / 12.0, 4.0 / 12.0, 3.0 / 12.0];
    // The map's own (normalised) normals, bit for bit.
    let ns = [map.at(0, 0), map.at(5, 0), map.at(9, 0)];
    for (lobe, (n, wt)) in l.iter().zip(ns.iter().zip(want)) {
        assert_eq!(lobe.mean, *n);
        assert_eq!(lobe.kappa, KAPPA_CAP);
        assert!((lobe.weight - wt).abs() < 1e-6, "{l:?}");
    }
    // With K = 2 there are more normals than lobes: EM, two lobes, weights summing to 1.
    let top = bake(&map, 2).pop().unwrap();
    let l = all_lobes(top.texel(0, 0));
    assert_eq!(l.len(), 2, "{l:?}");
    assert!((l.iter().map(|o| o.weight).sum::<f32>() - 1.0).abs() < 1e-5);
    assert!(l.iter().all(|o| o.kappa < KAPPA_CAP || o.weight < 0.5));
}

#[test]
fn em_recovers_two_clusters() {
    // 70% of the normals around +40 deg, 30% around -40 deg, kappa 50 each: Banerjee on
    // kappa-50 samples gives 50.5.
    let mut rng = Rng::from_state(99);
    let s = 40f32.to_radians();
    let (a, b) = (
        Vec3::new(s.sin(), 0.0, s.cos()),
        Vec3::new(-s.sin(), 0.0, s.cos()),
    );
    let samples: Vec<(Vec3, f32)> = (0..20_000)
        .map(|i| {
            let mu = if i % 10 < 7 { a } else { b };
            (sample_vmf(&mut rng, mu, 50.0), 1.0)
        })
        .collect();
    let fit = vmf::fit(&samples, 2);
    assert_eq!(fit.len(), 2, "{fit:?}");
    assert!((fit[0].weight - 0.7).abs() < 0.02, "{fit:?}");
    assert!((fit[1].weight - 0.3).abs() < 0.02, "{fit:?}");
    assert!(fit[0].mean.dot(a) > 1f32.to_radians().cos(), "{fit:?}");
    assert!(fit[1].mean.dot(b) > 1f32.to_radians().cos(), "{fit:?}");
    for l in &fit {
        assert!((l.kappa - 50.5).abs() < 4.0, "{fit:?}");
    }
}

#[test]
fn every_texel_is_a_sorted_normalised_mixture_and_the_bake_is_deterministic() {
    let map = bumpy(40, 28, 5);
    let k = 4;
    let levels = bake(&map, k);
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| bake(&map, k));
    assert_eq!(levels, one, "the same on one thread");
    assert_eq!(levels.len(), 5);
    for level in &levels {
        assert_eq!(level.channels, 5 * k);
        for t in level.data.chunks_exact(level.channels) {
            let mut sum = 0.0;
            let mut prev = f32::INFINITY;
            for c in t.chunks_exact(5) {
                if c[0] == 0.0 {
                    assert!(c.iter().all(|&v| v == 0.0), "unused lobe not zero: {t:?}");
                    prev = 0.0;
                    continue;
                }
                assert!(c[0] > 0.0 && c[0] <= prev, "not sorted: {t:?}");
                prev = c[0];
                sum += c[0];
                let m = Vec3::new(c[1], c[2], c[3]);
                assert!((m.length() - 1.0).abs() < 1e-5, "{t:?}");
                assert!(c[4] >= 0.0 && c[4] <= KAPPA_CAP, "{t:?}");
            }
            assert!((sum - 1.0).abs() < 1e-5, "{t:?}");
        }
    }
}

#[test]
fn the_method_entry_bakes_through_the_trait() {
    let entry = methods::by_id("vmf").unwrap();
    let method = (entry.make)(&MethodSettings::default());
    // The default K = 6 lobes, 5 numbers each.
    assert_eq!(method.channels(), 30);
    assert!(!method.linear());
    let map = Arc::new(bumpy(16, 8, 1));
    let fp = Footprints::new(16, 8);
    let last = std::sync::Mutex::new(0.0f32);
    let baked = Baked::new(method.clone(), map.clone(), &fp, usize::MAX, &|f| {
        *last.lock().unwrap() = f
    });
    assert_eq!(*last.lock().unwrap(), 1.0);
    assert_eq!(baked.level_count(), 5);
    assert_eq!(baked.levels, bake(&map, 6));
    let e = method.evaluator(20.0);
    let p = baked.levels[1].texel(1, 0);
    let stats = e.stats(p);
    let n = all_lobes(p).len();
    assert_eq!(stats.len(), n + 1);
    assert_eq!(stats[0].values.len(), 5);
    assert!(entry.info.doc().contains("Banerjee"));
}

#[test]
fn one_lobe_is_the_mean_and_banerjee_at_every_size() {
    // K = 1 has a closed form: the weighted mean direction and Banerjee's kappa of its
    // length. 256 x 256 puts the top texel's 65536 normals through the chunked parallel
    // E-step, the lower levels through the gathered one.
    let map = bumpy(256, 256, 21);
    let fp = Footprints::new(256, 256);
    let levels = bake(&map, 1);
    for (k, x, y) in [(2, 7, 3), (5, 1, 6), (8, 0, 0)] {
        let mut m = glam::DVec3::ZERO;
        for (x0, y0, w) in fp.texels(k, x, y) {
            m += map.at(x0, y0).as_dvec3() * w as f64;
        }
        let l = all_lobes(levels[k - 1].texel(x, y));
        assert_eq!(l.len(), 1);
        let want = vmf::banerjee_kappa(m.length());
        assert!(
            (l[0].kappa - want).abs() <= 1e-4 * want,
            "level {k}: {l:?} vs {want}"
        );
        let angle = l[0]
            .mean
            .as_dvec3()
            .normalize()
            .cross(m.normalize())
            .length();
        assert!(angle < 1e-5, "level {k}: {angle} rad");
    }
}

/// vmf at its default K against the exact ground truth on two real maps of
/// ../shared/maps (skipped without it): the Autodesk bricks (256², whose footprints hold a
/// face and a groove's walls: K = 4 gave 0.137 at level 4) and the Poly Haven wood
/// (1024x512, not square), Blinn-Phong alpha 128, the texel-aligned view of `compare`,
/// levels 2, 4 and 6. Measured 0.010, 0.020, 0.014 and 0.010, 0.010, 0.008; the target is
/// 0.10 for the worst map and 0.02 for the median; each is held here to 0.03, room for
/// the last digits of f32 sums on another CPU (a change of K or of the EM's start or
/// budget that costs accuracy moves these by far more, as the K = 4 figure shows).
#[test]
fn vmf_at_its_default_k_is_within_the_accuracy_target_on_real_maps() {
    use ndfscope_core::lobes::Shading;
    use ndfscope_core::map::{LoadOptions, Surface, load_normal_map};
    use ndfscope_core::render::{self, Prepared};
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/maps");
    let maps = [
        "adsk_bricks_10_normal_256.exr",
        "polyhaven_wood_cabinet_worn_long_nor_gl_1k.png",
    ];
    if !maps.iter().all(|m| dir.join(m).exists()) {
        ndfscope_core::skip::skip("../shared/maps is absent: vmf's accuracy on real maps");
        return;
    }
    let settings = MethodSettings::default();
    assert_eq!(settings.get(&VMF_LOBES), 6);
    let s = Shading {
        alpha: 128.0,
        ..Shading::default()
    };
    for m in maps {
        let map = load_normal_map(&dir.join(m), &LoadOptions::default()).unwrap();
        let p = Prepared::new(Surface {
            normals: map,
            albedo: None,
            roughness: None,
        });
        let method = vmf::ENTRY.build(&settings);
        let baked = Baked::new(method, Arc::clone(&p.map), &p.footprints, 6, &|_| {});
        for level in [2, 4, 6] {
            let gt = render::ground_truth_texel_aligned(&p, &s, level);
            let img = render::method_texel_aligned(&p, &baked, &s, level);
            let e = ndfscope_core::measure::metrics::compare(&gt, &img).rel_rmse;
            assert!(e <= 0.03, "{m} level {level}: relative RMSE {e}");
        }
    }
}
