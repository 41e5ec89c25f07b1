//! A measured candidate for vmf's successor: K anisotropic lobes (elliptical Gaussians in
//! each lobe's tangent plane, 7 floats a lobe: weight, mean, two variances, the major
//! axis' angle) fitted by EM on the footprint's level-0 normals, started from vmf's fit
//! of the same K, against vmf at its default K = 6:
//! `cargo run --release -p ndfscope-core --example aniso_lobes -- [K] [ITERS] [MAPS_DIR]
//! [SETS]` (defaults: 4 lobes, 8 iterations, ../shared/maps, all; SETS is all, shared or
//! builtins). Measured (docs/accuracy.md, "Anisotropic lobes"): K = 5, 30 floats a texel
//! with each mean in two octahedral numbers, beats vmf's K = 6 on the relief builtins
//! (worst 0.033 where vmf's is 0.111) and matches it on the shared maps; K = 4 loses on
//! the bricks (0.110 at level 4) and the bevels (0.144 at level 8). This is f64 scalar
//! code started from a vmf fit (the 2k brick's whole measurement at K = 5 took 107 s on
//! 2 cores): a measurement, not a bake.
//!
//! The view is `compare`'s texel-aligned one (default light and view, specular only,
//! Blinn-Phong of exponent 128), computed here per texel: the truth is R_k of each
//! level-0 normal's Blinn-Phong lobe at the one half vector; vmf's figure is its own
//! evaluator's on its own bake (it equals the `accuracy` example's). An anisotropic lobe
//! of variances v1, v2 (along its axes e1, e2) convolved with the Blinn-Phong lobe has
//! exponents a_i' = 1 / (v_i + 1 / alpha), and is evaluated as an Ashikhmin-Shirley lobe,
//! a sqrt((a1' + 1)(a2' + 1)) / (2 pi) (mu.h)^(a1' cos^2 phi + a2' sin^2 phi), phi the
//! half vector's azimuth about mu from e1: for v1 = v2 = 1/kappa it is vmf's lobe.
//!
//! EM (in f64): the E-step takes each normal's log map at the lobe's mean, t = theta (the
//! tangent direction), and the Gaussian log-density -ln(2 pi sqrt(v1 v2)) - t1^2/(2 v1) -
//! t2^2/(2 v2); the M-step moves the mean by the exponential map of the responsibilities'
//! mean t, and takes the axes and variances from the eigen-decomposition of their
//! covariance (a variance at least 1e-6, vmf's kappa cap).

use glam::{DVec3, Vec3};
use ndfscope_core::lobes::Shading;
use ndfscope_core::lobes::brdf::blinn_phong;
use ndfscope_core::map::{self, LoadOptions, NormalMap, load_normal_map};
use ndfscope_core::methods::{Method, vmf};
use ndfscope_core::pyramid::Footprints;
use rayon::prelude::*;
use std::f64::consts::PI;
use std::path::Path;
use std::time::Instant;

const MAPS: [(&str, bool); 5] = [
    ("adsk_bricks_10_normal_256.exr", false),
    ("bevy_ScratchedGold_normal.png", true),
    ("khronos_NormalTangentTest_normal.png", false),
    ("materialx_brick_normal_2k.jpg", true),
    ("polyhaven_wood_cabinet_worn_long_nor_gl_1k.png", false),
];
const BUILTIN_SET: [&str; 4] = ["bevels", "rings", "stripes", "brushed"];
const TOP: usize = 8;
const VMIN: f64 = 1e-6;

#[derive(Clone, Copy, Debug)]
struct ALobe {
    a: f64,
    mu: DVec3,
    e1: DVec3,
    v1: f64,
    v2: f64,
}

impl ALobe {
    fn e2(&self) -> DVec3 {
        self.mu.cross(self.e1)
    }
    /// The log map of `n` at the mean, in (e1, e2).
    fn log(&self, n: DVec3) -> (f64, f64) {
        let c = self.mu.dot(n).clamp(-1.0, 1.0);
        let p = n - c * self.mu;
        let s = p.length();
        if s < 1e-12 {
            return (0.0, 0.0);
        }
        let th = s.atan2(c);
        (th * p.dot(self.e1) / s, th * p.dot(self.e2()) / s)
    }
    fn log_density(&self, n: DVec3) -> f64 {
        let (t1, t2) = self.log(n);
        self.a.ln()
            - (2.0 * PI * (self.v1 * self.v2).sqrt()).ln()
            - t1 * t1 / (2.0 * self.v1)
            - t2 * t2 / (2.0 * self.v2)
    }
    /// Convolved with Blinn-Phong `alpha`, at `h`.
    fn specular(&self, h: DVec3, alpha: f64) -> f64 {
        let c = self.mu.dot(h);
        if c <= 0.0 {
            return 0.0;
        }
        let a1 = 1.0 / (self.v1 + 1.0 / alpha);
        let a2 = 1.0 / (self.v2 + 1.0 / alpha);
        let (t1, t2) = self.log(h);
        let t = t1 * t1 + t2 * t2;
        let (c2, s2) = if t > 0.0 {
            (t1 * t1 / t, t2 * t2 / t)
        } else {
            (1.0, 0.0)
        };
        self.a * ((a1 + 1.0) * (a2 + 1.0)).sqrt() / (2.0 * PI) * c.powf(a1 * c2 + a2 * s2)
    }
}

fn basis(mu: DVec3) -> DVec3 {
    mu.any_orthonormal_vector()
}

/// EM of the lobes on weighted normals.
fn em(mut lobes: Vec<ALobe>, ns: &[(DVec3, f64)], iters: usize) -> Vec<ALobe> {
    let k = lobes.len();
    let mut lp = vec![0.0; k];
    for _ in 0..iters {
        // (sw, st1, st2, s11, s12, s22) per lobe, in its current basis.
        let mut acc = vec![[0.0f64; 6]; k];
        for &(n, w) in ns {
            let mut m = f64::NEG_INFINITY;
            for (j, l) in lobes.iter().enumerate() {
                lp[j] = l.log_density(n);
                m = m.max(lp[j]);
            }
            let z: f64 = lp.iter().map(|v| (v - m).exp()).sum();
            for (j, l) in lobes.iter().enumerate() {
                let r = w * (lp[j] - m).exp() / z;
                if r == 0.0 {
                    continue;
                }
                let (t1, t2) = l.log(n);
                let a = &mut acc[j];
                a[0] += r;
                a[1] += r * t1;
                a[2] += r * t2;
                a[3] += r * t1 * t1;
                a[4] += r * t1 * t2;
                a[5] += r * t2 * t2;
            }
        }
        let total: f64 = acc.iter().map(|a| a[0]).sum();
        let mut next = Vec::with_capacity(k);
        for (l, a) in lobes.iter().zip(&acc) {
            if a[0] <= 1e-6 * total {
                continue;
            }
            let (m1, m2) = (a[1] / a[0], a[2] / a[0]);
            let c11 = (a[3] / a[0] - m1 * m1).max(0.0);
            let c12 = a[4] / a[0] - m1 * m2;
            let c22 = (a[5] / a[0] - m2 * m2).max(0.0);
            // The mean moved by the exponential map of (m1, m2).
            let len = (m1 * m1 + m2 * m2).sqrt();
            let mu = if len > 1e-12 {
                let d = (m1 * l.e1 + m2 * l.e2()) / len;
                (len.cos() * l.mu + len.sin() * d).normalize()
            } else {
                l.mu
            };
            // The covariance's eigenvectors.
            let tr = c11 + c22;
            let det = c11 * c22 - c12 * c12;
            let disc = (0.25 * tr * tr - det).max(0.0).sqrt();
            let (l1, l2) = (0.5 * tr + disc, (0.5 * tr - disc).max(0.0));
            let (ex, ey) = if c12.abs() > 1e-18 {
                (l1 - c22, c12)
            } else if c11 >= c22 {
                (1.0, 0.0)
            } else {
                (0.0, 1.0)
            };
            let e = ex * l.e1 + ey * l.e2();
            let e = e - e.dot(mu) * mu;
            let e1 = if e.length() > 1e-12 {
                e.normalize()
            } else {
                basis(mu)
            };
            next.push(ALobe {
                a: a[0] / total,
                mu,
                e1,
                v1: l1.max(VMIN),
                v2: l2.max(VMIN),
            });
        }
        lobes = next;
    }
    lobes
}

fn rel_rmse(truth: &[f64], pred: &[f64]) -> f64 {
    let (mut se, mut st) = (0.0, 0.0);
    for (t, p) in truth.iter().zip(pred) {
        se += (t - p) * (t - p);
        st += t * t;
    }
    (se / st).sqrt()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let k: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(4);
    let iters: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(8);
    let dir = args.get(3).map(String::as_str).unwrap_or("../shared/maps");
    let which = args.get(4).map(String::as_str).unwrap_or("all");
    let shading = Shading {
        alpha: 128.0,
        ..Shading::default()
    };
    let alpha = shading.alpha as f64;
    let h = shading.h();
    let hd = h.as_dvec3();
    println!(
        "anisotropic K = {k} ({} floats, {} with the mean stored in two octahedral numbers), \
         {iters} iterations, against vmf K = 6",
        7 * k,
        6 * k
    );
    let mut sets: Vec<(String, Vec<(String, NormalMap)>)> = Vec::new();
    let mut shared = Vec::new();
    for (name, directx) in MAPS {
        if which == "builtins" {
            break;
        }
        let opts = LoadOptions {
            directx,
            ..Default::default()
        };
        match load_normal_map(&Path::new(dir).join(name), &opts) {
            Ok(m) => shared.push((name.to_string(), m)),
            Err(e) => eprintln!("skipped: {e}"),
        }
    }
    sets.push(("the shared maps".into(), shared));
    let mut builtins = Vec::new();
    for name in BUILTIN_SET {
        if which == "shared" {
            break;
        }
        let spec = format!("builtin:{name}@1024x1024");
        let s = map::open(&spec, &LoadOptions::default()).expect("builtin");
        builtins.push((spec, s.normals));
    }
    sets.push(("the relief builtins".into(), builtins));
    for (title, maps) in sets {
        println!("\n## {title}");
        // errors[0 = vmf 6, 1 = aniso][level]
        let mut errors = vec![vec![Vec::new(); TOP + 1]; 2];
        for (name, map) in &maps {
            let fp = Footprints::new(map.width, map.height);
            let top = TOP.min(fp.levels() - 1);
            let t = Instant::now();
            let (v6, _) = vmf::bake(map, &fp, 6, top, &|_| {});
            let (vk, _) = vmf::bake(map, &fp, k, top, &|_| {});
            let vmf6 = vmf::Vmf::new(6);
            let ev = vmf6.evaluator(shading.alpha);
            let mut line = String::new();
            for lev in 1..=top {
                let planes = &vk[lev - 1];
                let (w, hh) = (planes.width, planes.height);
                let rows: Vec<(f64, f64, f64)> = (0..w * hh)
                    .into_par_iter()
                    .map(|idx| {
                        let (i, j) = (idx % w, idx / w);
                        let mut ns = Vec::new();
                        let mut truth = 0.0;
                        for (x, y, wt) in fp.texels(lev, i, j) {
                            let n = map.at(x, y);
                            truth += wt as f64 * blinn_phong(n.dot(h), shading.alpha) as f64;
                            ns.push((n.as_dvec3(), wt as f64));
                        }
                        let start: Vec<ALobe> = vmf::lobes(planes.texel(i, j))
                            .map(|l| {
                                let mu = l.mean.as_dvec3().normalize();
                                let v = (1.0 / l.kappa.max(1e-6) as f64).max(VMIN);
                                ALobe {
                                    a: l.weight as f64,
                                    mu,
                                    e1: basis(mu),
                                    v1: v,
                                    v2: v,
                                }
                            })
                            .collect();
                        let fitted = em(start, &ns, iters);
                        let aniso: f64 = fitted.iter().map(|l| l.specular(hd, alpha)).sum();
                        let v = ev.prepare(v6[lev - 1].texel(i, j)).specular(h) as f64;
                        (truth, v, aniso)
                    })
                    .collect();
                let truth: Vec<f64> = rows.iter().map(|r| r.0).collect();
                let v: Vec<f64> = rows.iter().map(|r| r.1).collect();
                let a: Vec<f64> = rows.iter().map(|r| r.2).collect();
                let (ev6, ea) = (rel_rmse(&truth, &v), rel_rmse(&truth, &a));
                errors[0][lev].push(ev6);
                errors[1][lev].push(ea);
                line += &format!(" {ev6:.4}/{ea:.4}");
            }
            println!(
                "{name}: vmf6/aniso{k} levels 1..: {line} ({:.1} s)",
                t.elapsed().as_secs_f64()
            );
        }
        for (row, label) in [(0, "vmf K = 6".to_string()), (1, format!("aniso K = {k}"))] {
            let cells: String = (1..=TOP)
                .map(|lev| {
                    let mut e = errors[row][lev].clone();
                    if e.is_empty() {
                        return " |".to_string();
                    }
                    e.sort_by(f64::total_cmp);
                    let n = e.len();
                    let med = if n % 2 == 1 {
                        e[n / 2]
                    } else {
                        0.5 * (e[n / 2 - 1] + e[n / 2])
                    };
                    format!(" {med:.3} / {:.3} |", e[n - 1])
                })
                .collect();
            println!("| {label} |{cells}");
        }
    }
    let _ = Vec3::ZERO;
}
