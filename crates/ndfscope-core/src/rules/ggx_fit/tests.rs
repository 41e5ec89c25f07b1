//! Tests of the overlap table, the fit on the mean normal and the free axis.

use super::*;

/// The grid integrates one lobe to 1 (k_b = 1 everywhere is not a lobe, so integrate
/// k_a alone on grid 1) for every alpha: the quadrature's own accuracy.
#[test]
fn the_grid_integrates_a_lobe_to_one() {
    for a in [0.002f64, 0.02, 0.1, 0.5, 1.0] {
        let (segs, nodes, phis) = TABLE_GRID;
        let i = polar_grid_integral(a, segs, nodes, phis, |h| lobe(h.z, a));
        assert!((i - 1.0).abs() < 1e-6, "alpha {a}: {i}");
    }
}

/// Known values: O(1, 1, 0) = int (t / pi)^2 over the hemisphere = 2 / (3 pi);
/// O is symmetric in a, b; a finer grid changes it by under 1e-4 relative.
#[test]
fn direct_overlap_known_values_and_convergence() {
    let o = overlap_direct(1.0, 1.0, 0.0);
    assert!((o - 2.0 / (3.0 * PI)).abs() < 1e-7, "{o}");
    for &(a, b, th) in &[
        (0.002, 0.3, 0.2),
        (0.01, 0.01, 0.05),
        (0.05, 0.5, 1.0),
        (0.002, 0.002, 0.3),
    ] {
        let o1 = overlap_direct(a, b, th);
        let o2 = overlap_direct(b, a, th);
        let fine = overlap_direct_with(a, b, th, 48, 8, 96);
        assert!(
            (o1 - o2).abs() <= 1e-6 * o1.abs(),
            "{a} {b} {th}: {o1} vs {o2}"
        );
        assert!(
            (o1 - fine).abs() <= 1e-4 * fine.abs(),
            "{a} {b} {th}: {o1} vs fine {fine}"
        );
    }
    // Two sharp lobes far apart: each sees the other's tail, O ~ k_a(cos th) + k_b(cos th).
    let (a, th) = (0.002f64, 0.5f64);
    let o = overlap_direct(a, a, th);
    let tails = 2.0 * lobe(th.cos(), a);
    assert!((o / tails - 1.0).abs() < 0.02, "{o} vs {tails}");
}

/// The table against the direct quadrature off its nodes: within 2% where O is above
/// 1e-3 of its value at theta = 0 (below that the fit's sums do not feel it).
#[test]
fn the_table_matches_the_quadrature() {
    let mut rng = crate::numerics::rng::Rng::new(7);
    let mut worst = 0.0f64;
    for _ in 0..60 {
        let a = (ALPHA_MIN as f64).powf(rng.next_f32() as f64);
        let b = (ALPHA_MIN as f64).powf(rng.next_f32() as f64);
        let th = (a + b) * 10f64.powf(2.0 * (rng.next_f32() as f64) - 1.5);
        let th = th.min(2.5);
        let peak = overlap_direct(a, b, 0.0);
        let want = overlap_direct(a, b, th);
        if want < 1e-3 * peak {
            continue;
        }
        let got = overlap_at(a as f32, b as f32, th);
        let rel = (got / want - 1.0).abs();
        worst = worst.max(rel);
        assert!(rel < 0.02, "a {a} b {b} theta {th}: table {got} vs {want}");
    }
    assert!(worst > 0.0);
}

fn one(n: Vec3, alpha: f32) -> Vec<Sample> {
    vec![Sample { n, alpha, w: 1.0 }]
}

/// A footprint of one texel is fitted by its own lobe.
#[test]
fn one_texel_fits_itself() {
    for (n, a) in [
        (Vec3::Z, 0.1f32),
        (Vec3::new(0.3, -0.2, 0.93).normalize(), 0.02),
        (Vec3::Z, 0.6),
    ] {
        let f = fit(&one(n, a), &[]);
        assert!(f.n.dot(n) > 1.0 - 1e-5, "{n} {a}: {f:?}");
        assert!((f.alpha / a - 1.0).abs() < 0.03, "{n} {a}: {f:?}");
    }
}

fn facets(t: f32, alpha: f32) -> Vec<Sample> {
    vec![
        Sample {
            n: Vec3::new(t.sin(), 0.0, t.cos()),
            alpha,
            w: 0.5,
        },
        Sample {
            n: Vec3::new(-t.sin(), 0.0, t.cos()),
            alpha,
            w: 0.5,
        },
    ]
}

/// Two mirrored facets: the axis is the mean normal; the fitted lobe is wider than
/// either facet, and wider the further apart they are; its L2 error is at most that
/// of each candidate it was given and of a fine scan of alpha (the search's own
/// accuracy: within 1e-6 relative of the scan's best), and |f|^2 + E = |f - g|^2 >= 0
/// (the table's terms are consistent).
#[test]
fn two_facets() {
    let cands = [0.05f32, 0.1, 0.2, 0.3, 0.5];
    let fp = facets(0.05, 0.05);
    let f = fit(&fp, &cands);
    assert!(f.n.dot(Vec3::Z) > 1.0 - 1e-6, "{f:?}");
    assert!(f.alpha > 0.05, "{f:?}");
    let fp2 = facets(0.25, 0.05);
    let f2 = fit(&fp2, &cands);
    assert!(f2.alpha > f.alpha, "{f:?} {f2:?}");
    for (fp, f) in [(&fp, f), (&fp2, f2)] {
        let e = objective(fp, f.n, f.alpha);
        for c in cands {
            assert!(e <= objective(fp, Vec3::Z, c) + 1e-9, "candidate {c}");
        }
        let scan = (0..2000)
            .map(|i| objective(fp, Vec3::Z, ALPHA_MIN.powf(1.0 - i as f32 / 1999.0)))
            .fold(f64::INFINITY, f64::min);
        assert!(e <= scan + 1e-6 * scan.abs(), "{e} vs scan {scan}");
        let norm = self_norm(fp);
        assert!(norm + e >= -1e-3 * norm, "{norm} {e}");
    }
}
/// The free axis: never worse than the fit on the mean normal (it starts there and
/// keeps only improving steps); on a skewed footprint (three texels together, one
/// 0.4 rad away) it is strictly better and its axis leans towards the three; two
/// mirrored facets keep it on the mean normal (within 1e-3 rad) and it is as good.
#[test]
fn the_free_axis() {
    let tilt = |t: f32| Vec3::new(t.sin(), 0.0, t.cos());
    let skewed: Vec<Sample> = [0.0f32, 0.02, -0.02, 0.4]
        .iter()
        .map(|&t| Sample {
            n: tilt(t),
            alpha: 0.05,
            w: 0.25,
        })
        .collect();
    let at_mean = fit(&skewed, &[]);
    let free = refine_axis(&skewed, at_mean);
    let (e0, e1) = (
        objective(&skewed, at_mean.n, at_mean.alpha),
        objective(&skewed, free.n, free.alpha),
    );
    let norm = self_norm(&skewed);
    // The search's own objective is the one above, to rounding (amplified near
    // theta = 0 by the table's sqrt(w) coordinate: 1e-6 of |f|^2).
    let ready = Free::new(&skewed);
    for (n, a) in [(at_mean.n, at_mean.alpha), (free.n, 0.3), (tilt(1.0), 0.01)] {
        let d = ready.objective(n, a) - objective(&skewed, n, a);
        assert!(d.abs() <= 1e-6 * norm, "{n} {a}: {d}");
    }
    assert!(e1 < e0 - 1e-3 * norm, "{e0} {e1} (|f|^2 {norm})");
    assert!(free.n.x < at_mean.n.x, "{free:?} vs {at_mean:?}");
    // A footprint of 1024 texels (the skewed one, jittered) goes through the search on
    // a subset: still never worse than the start on the whole, and better.
    let mut rng = crate::numerics::rng::Rng::new(3);
    let big: Vec<Sample> = (0..1024)
        .map(|i| {
            let t = [0.0f32, 0.02, -0.02, 0.4][i % 4] + 0.01 * (rng.next_f32() - 0.5);
            Sample {
                n: tilt(t),
                alpha: 0.05,
                w: 1.0 / 1024.0,
            }
        })
        .collect();
    assert!(search_subset(&big).len() < 128);
    let start = fit(&big, &[]);
    let f = refine_axis(&big, start);
    let (e0, e1) = (
        objective(&big, start.n, start.alpha),
        objective(&big, f.n, f.alpha),
    );
    assert!(e1 < e0 - 1e-3 * norm, "{e0} {e1}");
    for t in [0.05f32, 0.25] {
        let fp = facets(t, 0.05);
        let f0 = fit(&fp, &[]);
        let f1 = refine_axis(&fp, f0);
        assert!(angle(f1.n, Vec3::Z) < 1e-3, "{t}: {f1:?}");
        assert!(objective(&fp, f1.n, f1.alpha) <= objective(&fp, f0.n, f0.alpha));
    }
}

/// ln O as the table read it before the shared angle grid: bilinear in the alphas'
/// nodes, each node pair's row linear in sqrt(w) on its own nodes.
fn ln_o_on_rows(a: f32, b: f32, theta: f64) -> f64 {
    let t = table();
    let ((ia, fa), (ib, fb)) = (alpha_index(t, f64::from(a)), alpha_index(t, f64::from(b)));
    let tan_half = (0.5 * theta).tan();
    let mut acc = 0.0;
    for (da, wa) in [(0, 1.0 - fa), (1, fa)] {
        for (db, wb) in [(0, 1.0 - fb), (1, fb)] {
            acc += wa * wb * t.row_ln(ia + da, ib + db, tan_half);
        }
    }
    acc
}

fn fast_axis(footprint: &[Sample]) -> Vec3 {
    footprint
        .iter()
        .map(|s| s.n * s.w)
        .sum::<Vec3>()
        .normalize_or(Vec3::Z)
}

/// O as the table read it before the shared angle grid.
fn o_on_rows(a: f32, b: f32, p: Vec3, q: Vec3) -> f64 {
    let th = angle(p, q);
    if th >= PI - THETA_GAP {
        return 0.0;
    }
    ln_to_o(ln_o_on_rows(a, b, th))
}

/// E less |f|^2 as it was computed before the shared angle grid.
fn objective_on_rows(footprint: &[Sample], n: Vec3, alpha: f32) -> f64 {
    let cross: f64 = footprint
        .iter()
        .map(|s| f64::from(s.w) * o_on_rows(s.alpha, alpha, s.n, n))
        .sum();
    o_on_rows(alpha, alpha, n, n) - 2.0 * cross
}

/// |f|^2 as it was computed before the shared angle grid.
fn self_norm_on_rows(footprint: &[Sample]) -> f64 {
    let mut total = 0.0;
    for (i, x) in footprint.iter().enumerate() {
        let mut row = 0.0;
        for y in &footprint[i + 1..] {
            row += f64::from(y.w) * o_on_rows(x.alpha, y.alpha, x.n, y.n);
        }
        total +=
            f64::from(x.w) * (2.0 * row + f64::from(x.w) * o_on_rows(x.alpha, x.alpha, x.n, x.n));
    }
    total
}

/// The search as it was: the best candidate, then 20 golden sections of ln alpha on one
/// grid step either side, each E a direct sum over the footprint with the table read as
/// it was.
fn fit_as_it_was(footprint: &[Sample], extra: &[f32]) -> Fit {
    let mean: Vec3 = footprint.iter().map(|s| s.n * s.w).sum();
    let n_a = mean.normalize_or(Vec3::Z);
    let r = mean.length().min(1.0);
    let a2: f32 = footprint.iter().map(|s| s.w * s.alpha * s.alpha).sum();
    let ik = inv_kappa_from_length(r).min(1e6);
    let clamp_a = |a: f32| a.clamp(ALPHA_MIN, 1.0);
    let mut cands = vec![
        a2.sqrt(),
        (a2 + ik).sqrt(),
        (a2 + 2.0 * ik).sqrt(),
        (a2 + 0.5 * ik).sqrt(),
    ];
    cands.extend_from_slice(extra);
    cands.extend((0..12).map(|i| ALPHA_MIN.powf(1.0 - i as f32 / 11.0)));
    let (mut best_a, mut best_e) = (ALPHA_MIN, f64::INFINITY);
    for a in cands.into_iter().map(clamp_a) {
        let v = objective_on_rows(footprint, n_a, a);
        if v < best_e {
            (best_a, best_e) = (a, v);
        }
    }
    let e = |t: f64| objective_on_rows(footprint, n_a, clamp_a(t.exp() as f32));
    let step = (1.0 / f64::from(ALPHA_MIN)).ln() / 11.0;
    let (t, ft) = golden(&e, f64::from(best_a).ln(), step, 20);
    let alpha = if ft <= best_e {
        clamp_a(t.exp() as f32)
    } else {
        best_a
    };
    Fit { n: n_a, alpha }
}

/// The fit against the search as it was (candidates, golden sections, direct sums, the
/// table read on each node pair's own angle grid) on real footprints: the shipped 2048²
/// brick, levels 1 to 8 (4 to 65536 texels, binned above 256), at a constant roughness
/// of 0.3 and under a roughness map that mixes alphas in every footprint. alpha' within
/// 0.5% of the old search's, and (up to level 6, where |f|^2 is affordable) the fit's L2
/// error |f - g|^2 = |f|^2 + E, both measured as the old search measured them, no more
/// than 0.1% above the old search's (plus 1e-6 |f|^2, for footprints fitted almost
/// exactly).
#[test]
fn the_fit_matches_the_search_as_it_was_on_real_footprints() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/maps/materialx_brick_normal_2k.jpg"
    );
    let opts = crate::map::LoadOptions {
        directx: true,
        ..Default::default()
    };
    let map = crate::map::open(path, &opts)
        .expect("the brick map loads")
        .normals;
    let fp = crate::pyramid::Footprints::new(map.width, map.height);
    let mut rng = crate::numerics::rng::Rng::new(5);
    let (mut worst_a, mut worst_e, mut binned) = (0.0f64, 0.0f64, 0);
    for k in 1..=8 {
        let (w, h) = crate::pyramid::level_size(map.width, map.height, k);
        for n in 0..if k >= 6 { 4 } else { 6 } {
            let (i, j) = (rng.next_u64() as usize % w, rng.next_u64() as usize % h);
            let samples: Vec<Sample> = fp
                .texels(k, i, j)
                .map(|(x, y, wt)| {
                    let nrm = map.normals[y * map.width + x];
                    let r = if n % 2 == 0 {
                        0.3
                    } else {
                        0.1 + 0.8 * nrm.x.abs()
                    };
                    Sample {
                        n: nrm,
                        alpha: crate::lobes::ggx::alpha_from_roughness(r),
                        w: wt,
                    }
                })
                .collect();
            let fast = fit(&samples, &[]);
            let old = fit_as_it_was(&samples, &[]);
            assert!(fast.n.dot(old.n) > 1.0 - 1e-6);
            if samples.len() >= 4096 && n % 2 == 0 {
                binned += 1;
                let terms = Nodes::new(&samples, fast_axis(&samples)).len();
                assert!(
                    terms < samples.len() / 4,
                    "{} texels, {terms} bins",
                    samples.len()
                );
            }
            let da = (f64::from(fast.alpha) / f64::from(old.alpha) - 1.0).abs();
            worst_a = worst_a.max(da);
            let at = format!(
                "level {k} texel {i},{j} ({} texels, {}): alpha' {} vs {}",
                samples.len(),
                if n % 2 == 0 { "0.3" } else { "map" },
                fast.alpha,
                old.alpha
            );
            assert!(da <= 5e-3, "{at}");
            // |f|^2 is quadratic in the footprint: up to level 6.
            if samples.len() <= 4096 {
                let norm = self_norm_on_rows(&samples);
                let (e_fast, e_old) = (
                    norm + objective_on_rows(&samples, fast.n, fast.alpha),
                    norm + objective_on_rows(&samples, old.n, old.alpha),
                );
                let de = (e_fast - e_old) / (e_old + 1e-6 * norm);
                worst_e = worst_e.max(de);
                assert!(
                    de <= 1e-3,
                    "{at}: |f-g|^2 {e_fast:.6e} vs {e_old:.6e} (|f|^2 {norm:.4e})"
                );
            }
        }
    }
    println!(
        "fit vs the search as it was: worst alpha' {worst_a:.2e}, worst L2 error excess {worst_e:.2e}"
    );
    assert!(binned >= 6, "{binned}");
}

/// The polynomial exp of the terms against the library's, over the table's range of ln O.
#[test]
fn the_terms_exp_matches_exp() {
    let mut worst = 0.0f64;
    for i in 0..=200_000 {
        let x = -78.9 + 100.0 * f64::from(i) / 200_000.0;
        worst = worst.max((footprint::o_of_ln(x) / x.exp() - 1.0).abs());
    }
    assert!(worst < 3e-13, "{worst}");
    assert_eq!(footprint::o_of_ln(f64::from(LN_FLOOR) + 0.5), 0.0);
}

/// The terms' sum gives the same bits on the AVX2 path as on the scalar one (the same
/// operations in the same order), for every length's remainder, terms below the table's
/// floor included; each is the plain sum to rounding.
#[test]
fn the_terms_sum_is_the_same_on_every_path() {
    let mut rng = crate::numerics::rng::Rng::new(11);
    for n in [0usize, 1, 3, 4, 5, 8, 31, 256, 1001] {
        let mut c = || -> Vec<f64> {
            (0..n)
                .map(|_| -90.0 + 100.0 * f64::from(rng.next_f32()))
                .collect()
        };
        let (c0, c1) = (c(), c());
        let w: Vec<f64> = (0..n).map(|i| 1.0 + (i % 7) as f64).collect();
        for fb in [0.0, 0.37, 1.0] {
            let path = footprint::cross_sum(&c0, &c1, &w, fb);
            let scalar = footprint::cross_body(&c0, &c1, &w, fb);
            assert_eq!(path.to_bits(), scalar.to_bits(), "n {n} fb {fb}");
            let plain: f64 = (0..n)
                .map(|i| w[i] * footprint::o_of_ln(c0[i] * (1.0 - fb) + c1[i] * fb))
                .sum();
            assert!(
                (path - plain).abs() <= 1e-12 * plain.abs(),
                "n {n}: {path} vs {plain}"
            );
        }
    }
}
