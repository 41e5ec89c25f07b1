//! The Gaussian method's tests: Z against a brute-force sphere quadrature, the level-0
//! lobe, normalisation, V-grooves, the green flip and degenerate parameters.

use super::*;
use std::f64::consts::PI;

/// Brute-force integral of exp(ln_g) over the sphere on a Fibonacci grid of n points.
fn brute_z(lobe: &Lobe, n: usize) -> f64 {
    let golden = PI * (3.0 - 5.0f64.sqrt());
    let mut sum = 0.0;
    for i in 0..n {
        let z = 1.0 - (2.0 * i as f64 + 1.0) / n as f64;
        let r = (1.0 - z * z).max(0.0).sqrt();
        let (s, c) = (golden * i as f64).sin_cos();
        let d = [r * c - lobe.m[0], r * s - lobe.m[1], z - lobe.m[2]];
        let mut q = 0.0;
        for k in 0..3 {
            let a = lobe.axes[k];
            let t = a[0] * d[0] + a[1] * d[1] + a[2] * d[2];
            q += t * t / lobe.var[k];
        }
        sum += (-0.5 * q).exp();
    }
    sum * 4.0 * PI / n as f64
}

/// Parameters of a footprint of (normal, weight) pairs (weights normalised).
fn footprint(normals: &[(Vec3, f32)]) -> Vec<f32> {
    let total: f32 = normals.iter().map(|x| x.1).sum();
    let mut p = vec![0.0f32; 9];
    let mut e = [0.0f32; 9];
    for &(n, w) in normals {
        Gaussian.encode(n.normalize(), &mut e);
        for (a, b) in p.iter_mut().zip(e) {
            *a += b * w / total;
        }
    }
    p
}

fn vgroove(deg: f32) -> Vec<f32> {
    let t = deg.to_radians();
    footprint(&[
        (Vec3::new(t.sin(), 0.0, t.cos()), 1.0),
        (Vec3::new(-t.sin(), 0.0, t.cos()), 1.0),
    ])
}

#[test]
fn z_against_brute_force() {
    let mut cases: Vec<(String, Lobe)> = Vec::new();
    for a in [1.0f64, 8.0, 64.0, 512.0, 1024.0] {
        cases.push((
            format!("level 0, alpha {a}"),
            Lobe::new(&footprint(&[(Vec3::Z, 1.0)]), 1.0 / a),
        ));
    }
    for a in [1.0f64, 8.0, 64.0, 512.0, 1024.0] {
        cases.push((
            format!("V-groove 30, alpha {a}"),
            Lobe::new(&vgroove(30.0), 1.0 / a),
        ));
    }
    let tilt = glam::Quat::from_rotation_y(0.4) * glam::Quat::from_rotation_z(0.7);
    let rot = |p: &[f32]| -> Vec<f32> {
        let m = tilt * Vec3::new(p[0], p[1], p[2]);
        let r = glam::Mat3::from_quat(tilt);
        let c =
            glam::Mat3::from_cols_array(&[p[3], p[6], p[7], p[6], p[4], p[8], p[7], p[8], p[5]]);
        let c = r * c * r.transpose();
        vec![
            m.x, m.y, m.z, c.x_axis.x, c.y_axis.y, c.z_axis.z, c.y_axis.x, c.z_axis.x, c.z_axis.y,
        ]
    };
    for a in [8.0f64, 64.0, 512.0] {
        cases.push((
            format!("V-groove 30 tilted, alpha {a}"),
            Lobe::new(&rot(&vgroove(30.0)), 1.0 / a),
        ));
    }
    for a in [8.0f64, 512.0] {
        cases.push((
            format!("V-groove 60, alpha {a}"),
            Lobe::new(&vgroove(60.0), 1.0 / a),
        ));
        cases.push((
            format!("V-groove 5, alpha {a}"),
            Lobe::new(&vgroove(5.0), 1.0 / a),
        ));
    }
    // Scratches: normals spread along x, uniform in angle within +-20 deg.
    let scratch: Vec<(Vec3, f32)> = (0..41)
        .map(|i| {
            let t = ((i as f32 - 20.0) * 1.0f32).to_radians();
            (Vec3::new(t.sin(), 0.0, t.cos()), 1.0)
        })
        .collect();
    for a in [1.0f64, 64.0, 1024.0] {
        cases.push((
            format!("scratch 20, alpha {a}"),
            Lobe::new(&rot(&footprint(&scratch)), 1.0 / a),
        ));
    }
    // Round: a cone of normals at 15 deg (a ring on the sphere at high alpha).
    let cone: Vec<(Vec3, f32)> = (0..16)
        .map(|i| {
            let p = i as f32 / 16.0 * std::f32::consts::TAU;
            let t = 15.0f32.to_radians();
            (
                Vec3::new(t.sin() * p.cos(), t.sin() * p.sin(), t.cos()),
                1.0,
            )
        })
        .collect();
    for a in [8.0f64, 1024.0] {
        cases.push((
            format!("cone 15, alpha {a}"),
            Lobe::new(&footprint(&cone), 1.0 / a),
        ));
    }
    let mut cone2 = cone.clone();
    cone2.push((Vec3::new(0.3, 0.0, 1.0), 8.0));
    cases.push((
        "cone 15 + tilted, alpha 512".to_string(),
        Lobe::new(&footprint(&cone2), 1.0 / 512.0),
    ));
    // Nearly uniform: six axis normals (M1 = 0), then slightly uneven.
    let axes6 = [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z];
    let mut fp: Vec<(Vec3, f32)> = axes6.iter().map(|&n| (n, 1.0)).collect();
    for a in [8.0f64, 512.0] {
        cases.push((
            format!("six axes, alpha {a}"),
            Lobe::new(&footprint(&fp), 1.0 / a),
        ));
    }
    fp[0].1 = 1.05;
    fp[2].1 = 0.5;
    for a in [1.0f64, 8.0, 512.0] {
        cases.push((
            format!("six axes uneven, alpha {a}"),
            Lobe::new(&footprint(&fp), 1.0 / a),
        ));
    }
    // Under GGX: the added variance is half the stored alpha^2 (channel 9), as the
    // evaluator reads it; roughness 0.2 to 1 (variance 8e-4 to 0.5).
    let ggx = GaussianEval {
        alpha: 0.0,
        ggx: true,
    };
    for r in [0.2f32, 0.5, 1.0] {
        let a = crate::lobes::ggx::alpha_from_roughness(r);
        for (name, p9) in [
            ("level 0", footprint(&[(Vec3::new(0.3, -0.2, 0.9), 1.0)])),
            ("V-groove 30", vgroove(30.0)),
            ("scratch 20", rot(&footprint(&scratch))),
            ("cone 15", footprint(&cone)),
            ("six axes uneven", footprint(&fp)),
        ] {
            let mut p = p9.clone();
            p.push(a * a);
            cases.push((
                format!("GGX {name}, roughness {r}"),
                Lobe::new(&p, ggx.extra(&p)),
            ));
        }
    }
    // Direct Sigma: variance ratio 1000.
    for (v, mz) in [
        ([0.1, 1e-4, 1e-4], 0.95),
        ([0.1, 1e-4, 1e-3], 0.7),
        ([1.0, 0.001, 0.01], 0.3),
        ([0.3, 0.2, 0.01], 0.0),
        ([0.02, 0.01, 0.005], 0.999),
    ] {
        let mut l = Lobe::new(&footprint(&[(Vec3::Z, 1.0)]), 1.0);
        l.var = v;
        l.m = [0.0, 0.0, mz];
        l.mu = [0.0, 0.0, mz];
        l.axes = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        l.ln_z = ln_z(l.var, l.mu);
        cases.push((format!("var {v:?} mz {mz}"), l));
    }
    println!(
        "{:<32} {:>14} {:>14} {:>10} {:>6}",
        "case", "Z", "brute", "rel err", "nodes"
    );
    let mut worst = 0.0f64;
    let mut most = 0;
    for (name, lobe) in &cases {
        let z = lobe.ln_z.exp();
        let b = brute_z(lobe, 4_000_000);
        let err = (z - b) / b;
        let nodes = crate::numerics::laplace::laplace(lobe.var, lobe.mu).1;
        println!("{name:<32} {z:>14.8e} {b:>14.8e} {err:>10.2e} {nodes:>6}");
        worst = worst.max(err.abs());
        most = most.max(nodes);
        assert!(err.abs() < 1e-4, "{name}: Z {z} vs brute force {b}");
    }
    println!("worst relative error {worst:.2e}, most contour nodes {most}");
}

#[test]
fn brute_force_reference_is_exact_where_z_is_known() {
    // The reference itself, against the closed form (level 0, alpha 1024 is the
    // sharpest lobe of the comparison).
    for a in [1.0f64, 64.0, 1024.0] {
        let lobe = Lobe::new(&footprint(&[(Vec3::new(0.3, -0.2, 0.9), 1.0)]), 1.0 / a);
        let b = brute_z(&lobe, 4_000_000);
        let z = lobe.ln_z.exp();
        assert!(((b - z) / z).abs() < 1e-7, "alpha {a}: {b} vs {z}");
    }
}

fn vmf_lobe(t: f64, a: f64) -> f64 {
    a * (a * (t - 1.0)).exp() / (2.0 * PI * -(-2.0 * a).exp_m1())
}

/// Directions spread over the sphere (a Fibonacci set).
fn dirs(n: usize) -> Vec<Vec3> {
    crate::lobes::quadrature::fibonacci_sphere(n)
}

#[test]
fn level_0_is_the_vmf_lobe() {
    let mut p = [0.0f32; 9];
    // Normals whose f32 components are unit to 5e-8.
    for n in [
        Vec3::Z,
        Vec3::new(0.6, 0.0, 0.8),
        Vec3::new(0.0, -0.28, 0.96),
    ] {
        Gaussian.encode(n, &mut p);
        for a in [1.0f32, 8.0, 64.0, 512.0, 1024.0] {
            let ev = Gaussian.evaluator(a);
            let mut hs = dirs(2000);
            // and directions close to n, where a sharp lobe lives
            for i in 0..200 {
                let t = i as f32 * 0.002;
                hs.push((n + Vec3::new(t, 0.5 * t, -t)).normalize());
            }
            for h in hs {
                let got = ev.specular(&p, h) as f64;
                let h64 = h.as_dvec3().normalize();
                let want = vmf_lobe(n.as_dvec3().dot(h64), a as f64);
                if want > 1e-30 {
                    assert!(
                        ((got - want) / want).abs() < 1e-4,
                        "alpha {a} n {n} h {h}: {got} vs {want}"
                    );
                }
            }
        }
    }
}

#[test]
fn level_0_is_close_to_blinn_phong() {
    // Peak difference |vmf(1) - bp(1)| / bp(1) (= 1/(alpha+1) for large alpha) and the
    // relative L2 difference over the sphere, sqrt(int (vmf - bp)^2 / int bp^2).
    for (a, peak_want, l2_want) in [(8.0f64, 0.111, 0.107), (512.0, 0.00195, 0.00182)] {
        let bp = |t: f64| {
            if t > 0.0 {
                (a + 1.0) / (2.0 * PI) * t.powf(a)
            } else {
                0.0
            }
        };
        let peak = (vmf_lobe(1.0, a) - bp(1.0)).abs() / bp(1.0);
        let n = 2_000_000;
        let (mut num, mut den) = (0.0, 0.0);
        for i in 0..n {
            let t = -1.0 + 2.0 * (i as f64 + 0.5) / n as f64;
            num += (vmf_lobe(t, a) - bp(t)).powi(2);
            den += bp(t).powi(2);
        }
        let l2 = (num / den).sqrt();
        println!("alpha {a}: peak {peak:.5}, relative L2 {l2:.5}");
        assert!(
            (peak - peak_want).abs() < 0.05 * peak_want,
            "alpha {a}: peak {peak}"
        );
        assert!((l2 - l2_want).abs() < 0.1 * l2_want, "alpha {a}: L2 {l2}");
    }
}

fn scratch() -> Vec<f32> {
    let n: Vec<(Vec3, f32)> = (0..41)
        .map(|i| {
            let t = (i as f32 - 20.0).to_radians();
            (Vec3::new(t.sin(), 0.2 * t.sin(), t.cos()), 1.0)
        })
        .collect();
    footprint(&n)
}

fn uneven() -> Vec<f32> {
    footprint(&[
        (Vec3::X, 1.05),
        (-Vec3::X, 1.0),
        (Vec3::Y, 0.5),
        (-Vec3::Y, 1.0),
        (Vec3::Z, 1.0),
        (-Vec3::Z, 1.0),
    ])
}

#[test]
fn specular_and_ndf_integrate_to_one() {
    // Fibonacci quadrature, 500k points (its own error is below 1e-6 for these lobes).
    let n = 500_000;
    let hs = dirs(n);
    let level0 = footprint(&[(Vec3::new(0.6, 0.0, 0.8), 1.0)]);
    let cases: Vec<(&str, Vec<f32>, f32)> = vec![
        ("level 0", level0.clone(), 8.0),
        ("level 0", level0, 512.0),
        ("V-groove", vgroove(30.0), 512.0),
        ("V-groove", vgroove(30.0), 8.0),
        ("scratch", scratch(), 64.0),
        ("six axes uneven", uneven(), 8.0),
    ];
    for (name, p, a) in cases {
        let ev = Gaussian.evaluator(a);
        let total: f64 =
            hs.iter().map(|&h| ev.specular(&p, h) as f64).sum::<f64>() * 4.0 * PI / n as f64;
        assert!(
            (total - 1.0).abs() < 1e-4,
            "{name} alpha {a}: specular integrates to {total}"
        );
        let total: f64 =
            hs.iter().map(|&h| ev.ndf(&p, h, 0.01) as f64).sum::<f64>() * 4.0 * PI / n as f64;
        assert!(
            (total - 1.0).abs() < 1e-4,
            "{name}: ndf integrates to {total}"
        );
    }
}

#[test]
fn identical_normals_reduce_to_level_0() {
    let n = Vec3::new(0.3, -0.5, 0.8).normalize();
    let fp = footprint(&[(n, 1.0), (n, 2.0), (n, 0.5), (n, 1.5)]);
    let mut p0 = [0.0f32; 9];
    Gaussian.encode(n, &mut p0);
    for a in [8.0f32, 512.0] {
        let ev = Gaussian.evaluator(a);
        for h in dirs(500) {
            let want = ev.specular(&p0, h);
            let got = ev.specular(&fp, h);
            assert!((got - want).abs() <= 1e-4 * want + 1e-30, "{got} vs {want}");
            let want = ev.ndf(&p0, h, 0.05);
            let got = ev.ndf(&fp, h, 0.05);
            assert!((got - want).abs() <= 1e-4 * want + 1e-30, "{got} vs {want}");
            assert!((ev.diffuse(&fp, h) - ev.diffuse(&p0, h)).abs() < 1e-6);
        }
    }
}

#[test]
fn v_groove_shows_two_peaks() {
    let p = vgroove(30.0);
    let t = 30.0f32.to_radians();
    let (a, b) = (
        Vec3::new(t.sin(), 0.0, t.cos()),
        Vec3::new(-t.sin(), 0.0, t.cos()),
    );
    let ev = Gaussian.evaluator(512.0);
    let (fa, fb, fm) = (
        ev.specular(&p, a),
        ev.specular(&p, b),
        ev.specular(&p, Vec3::Z),
    );
    assert!(
        fa > 10.0 * fm && fb > 10.0 * fm,
        "facets {fa} {fb}, mean {fm}"
    );
    assert!((fa - fb).abs() <= 1e-4 * fa);
    let (na, nm) = (ev.ndf(&p, a, 1e-3), ev.ndf(&p, Vec3::Z, 1e-3));
    assert!(na > 10.0 * nm, "ndf facet {na}, mean {nm}");
}

#[test]
fn green_flip_mirrors_results() {
    // Mirroring normals in y negates M1.y, xy and yz; with h mirrored too nothing changes.
    let flip = |p: &[f32]| -> Vec<f32> {
        let mut q = p.to_vec();
        q[1] = -q[1];
        q[6] = -q[6];
        q[8] = -q[8];
        q
    };
    let my = |v: Vec3| Vec3::new(v.x, -v.y, v.z);
    for p in [vgroove(30.0), scratch(), uneven()] {
        let q = flip(&p);
        for a in [8.0f32, 512.0] {
            let ev = Gaussian.evaluator(a);
            for h in dirs(300) {
                let (x, y) = (ev.specular(&p, h), ev.specular(&q, my(h)));
                assert!((x - y).abs() <= 1e-5 * x.max(y) + 1e-30, "{x} vs {y}");
                let (x, y) = (ev.ndf(&p, h, 0.02), ev.ndf(&q, my(h), 0.02));
                assert!((x - y).abs() <= 1e-5 * x.max(y) + 1e-30, "{x} vs {y}");
                assert!((ev.diffuse(&p, h) - ev.diffuse(&q, my(h))).abs() < 1e-6);
            }
            let (s, t) = (ev.stats(&p), ev.stats(&q));
            for i in [1, 2, 3] {
                for (x, y) in s[i].values.iter().zip(&t[i].values) {
                    assert!(
                        (x - y).abs() <= 1e-5 * x.abs().max(1e-6),
                        "{}: {x} vs {y}",
                        s[i].name
                    );
                }
            }
        }
    }
}

#[test]
fn diffuse_is_exact_for_the_unclamped_cosine() {
    let normals = [
        Vec3::new(0.3, 0.1, 0.9),
        Vec3::new(-0.4, 0.2, 0.8),
        Vec3::new(0.1, -0.5, 0.7),
    ];
    let l = Vec3::new(0.1, 0.2, 1.0).normalize();
    let fp: Vec<(Vec3, f32)> = normals.iter().map(|&n| (n, 1.0)).collect();
    let p = footprint(&fp);
    let want: f32 = normals
        .iter()
        .map(|n| crate::lobes::brdf::lambert(n.normalize().dot(l)))
        .sum::<f32>()
        / 3.0;
    let got = Gaussian.evaluator(64.0).diffuse(&p, l);
    assert!((got - want).abs() < 1e-6, "{got} vs {want}");
}

#[test]
fn degenerate_parameters_give_finite_results() {
    let nan = f32::NAN;
    let params: Vec<Vec<f32>> = vec![
        vec![0.0; 9],                                       // M1 = 0, Sigma = extra I
        vec![0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0],  // M1 = 0, singular covariance
        vec![0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0],  // level 0 (Sigma = extra I)
        vec![0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],  // |M1| > 1, negative variance
        vec![0.1, 0.0, 0.1, 5.0, -3.0, 0.0, 9.0, 0.0, 0.0], // not a moment matrix
        vec![nan, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
        vec![f32::INFINITY; 9],
        vgroove(30.0),
        vgroove(89.0),
    ];
    let hs = [
        Vec3::Z,
        -Vec3::Z,
        Vec3::X,
        Vec3::ZERO,
        Vec3::splat(nan),
        Vec3::new(1e-20, 0.0, -1.0),
    ];
    for a in [0.0f32, -1.0, nan, 1e-6, 1.0, 1024.0, 1e9, f32::INFINITY] {
        let ev = Gaussian.evaluator(a);
        for p in &params {
            for &h in &hs {
                let s = ev.specular(p, h);
                assert!(s.is_finite() && s >= 0.0, "alpha {a} p {p:?} h {h}: {s}");
                let d = ev.diffuse(p, h);
                assert!(d.is_finite() && d >= 0.0, "alpha {a} p {p:?} h {h}: {d}");
                for blur in [0.0f32, -1.0, nan, 1e-3, 10.0, f32::INFINITY] {
                    let v = ev.ndf(p, h, blur);
                    assert!(v.is_finite() && v >= 0.0, "p {p:?} h {h} blur {blur}: {v}");
                }
            }
            for st in ev.stats(p) {
                assert!(
                    st.values.iter().all(|v| v.is_finite()),
                    "{}: {:?}",
                    st.name,
                    st.values
                );
            }
        }
    }
}
