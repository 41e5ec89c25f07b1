//! What an anisotropic lobe's E-step costs against a vMF lobe's, on the normals of a real
//! map, one thread: `cargo run --release -p ndfscope-core --example aniso_estep_timing --
//! [MAP] [REPS]` (defaults: ../shared/maps/materialx_brick_normal_2k.jpg, DirectX; 4).
//!
//! The vMF kernel is the one of `methods/vmf/estep.rs` (eight f32 lanes, the polynomial
//! exp, sums of weight and weighted normal per lobe). The anisotropic kernel is what a
//! SIMD bake of `aniso_lobes`' lobes would run: per lobe its mean mu and tangent axes e1,
//! e2, with u = n.e1, v = n.e2, c = n.mu the log-density C - (k1 u^2 + k2 v^2) / (1 + c)
//! (a vMF of kappa when k1 = k2 = kappa, since u^2 + v^2 = (1 - c)(1 + c)), and sums of
//! weight, weighted normal and the three second moments u^2, u v, v^2 per lobe. Both
//! kernels visit every normal of the map once per repetition; the figure is the time per
//! normal and lobe, and the ratio of a K-lobe anisotropic E-step to vMF's K = 6 one. The
//! bake's time scales with it where the iteration counts agree (vmf K = 6: 3.85 s on the
//! 2k brick, of which the E-steps are most).

use ndfscope_core::map::{LoadOptions, load_normal_map};
use ndfscope_core::numerics::lanes::{F8, LANES};
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

/// A lobe for both kernels: log weight + log normaliser, mean, axes, concentrations.
#[derive(Clone, Copy)]
struct L {
    c: f32,
    mu: [f32; 3],
    e1: [f32; 3],
    e2: [f32; 3],
    k1: f32,
    k2: f32,
}

fn lobes(k: usize) -> Vec<L> {
    (0..k)
        .map(|j| {
            let a = j as f32 * 1.3;
            let t = 0.1 + 0.05 * j as f32;
            let mu = [t * a.cos(), t * a.sin(), (1.0 - t * t).sqrt()];
            let e1 = [-a.sin(), a.cos(), 0.0];
            let e2 = [
                mu[1] * e1[2] - mu[2] * e1[1],
                mu[2] * e1[0] - mu[0] * e1[2],
                mu[0] * e1[1] - mu[1] * e1[0],
            ];
            L {
                c: -(j as f32) * 0.1,
                mu,
                e1,
                e2,
                k1: 50.0 + 100.0 * j as f32,
                k2: 400.0 + 50.0 * j as f32,
            }
        })
        .collect()
}

/// vMF's E-step over one block of 8 normals: sums (a, rx, ry, rz) per lobe.
#[inline(always)]
fn vmf_block<const K: usize>(p: &[L; K], x: F8, y: F8, z: F8, w: F8, acc: &mut [[F8; 4]; K]) {
    let mut l = [F8::splat(0.0); K];
    let mut m = F8::splat(f32::NEG_INFINITY);
    for j in 0..K {
        let dx = F8::splat(p[j].mu[0]) - x;
        let dy = F8::splat(p[j].mu[1]) - y;
        let dz = F8::splat(p[j].mu[2]) - z;
        let v = F8::splat(p[j].c) - F8::splat(0.5 * p[j].k1) * (dx * dx + dy * dy + dz * dz);
        l[j] = v;
        m = m.map2(v, |a, b| if b > a { b } else { a });
    }
    let mut s = F8::splat(0.0);
    for lj in l.iter_mut() {
        *lj = (*lj - m).exp();
        s = s + *lj;
    }
    let g = w / s;
    for j in 0..K {
        let q = l[j] * g;
        acc[j][0] = acc[j][0] + q;
        acc[j][1] = acc[j][1] + q * x;
        acc[j][2] = acc[j][2] + q * y;
        acc[j][3] = acc[j][3] + q * z;
    }
}

/// The anisotropic E-step over one block: sums (a, rx, ry, rz, uu, uv, vv) per lobe.
#[inline(always)]
fn aniso_block<const K: usize>(p: &[L; K], x: F8, y: F8, z: F8, w: F8, acc: &mut [[F8; 7]; K]) {
    let mut l = [F8::splat(0.0); K];
    let mut uv = [[F8::splat(0.0); 2]; K];
    let mut m = F8::splat(f32::NEG_INFINITY);
    let d = |a: [f32; 3]| F8::splat(a[0]) * x + F8::splat(a[1]) * y + F8::splat(a[2]) * z;
    for j in 0..K {
        let c = d(p[j].mu);
        let u = d(p[j].e1);
        let v = d(p[j].e2);
        let q = (F8::splat(p[j].k1) * u * u + F8::splat(p[j].k2) * v * v)
            / (F8::splat(1.0) + c).map(|t| t.max(1e-6));
        let e = F8::splat(p[j].c) - q;
        l[j] = e;
        uv[j] = [u, v];
        m = m.map2(e, |a, b| if b > a { b } else { a });
    }
    let mut s = F8::splat(0.0);
    for lj in l.iter_mut() {
        *lj = (*lj - m).exp();
        s = s + *lj;
    }
    let g = w / s;
    for j in 0..K {
        let q = l[j] * g;
        let [u, v] = uv[j];
        let a = &mut acc[j];
        a[0] = a[0] + q;
        a[1] = a[1] + q * x;
        a[2] = a[2] + q * y;
        a[3] = a[3] + q * z;
        a[4] = a[4] + q * u * u;
        a[5] = a[5] + q * u * v;
        a[6] = a[6] + q * v * v;
    }
}

struct Soa {
    x: Vec<f32>,
    y: Vec<f32>,
    z: Vec<f32>,
    w: Vec<f32>,
}

fn lane(v: &[f32], i: usize) -> F8 {
    F8(v[i..i + LANES].try_into().unwrap())
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn vmf_run_avx2<const K: usize>(p: &[L; K], s: &Soa) -> f32 {
    vmf_run(p, s)
}

#[inline(always)]
fn vmf_run<const K: usize>(p: &[L; K], s: &Soa) -> f32 {
    let mut acc = [[F8::splat(0.0); 4]; K];
    for i in (0..s.w.len() / LANES * LANES).step_by(LANES) {
        let (x, y, z, w) = (lane(&s.x, i), lane(&s.y, i), lane(&s.z, i), lane(&s.w, i));
        vmf_block(p, x, y, z, w, &mut acc);
    }
    acc.iter().flatten().map(|v| v.0.iter().sum::<f32>()).sum()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn aniso_run_avx2<const K: usize>(p: &[L; K], s: &Soa) -> f32 {
    aniso_run(p, s)
}

#[inline(always)]
fn aniso_run<const K: usize>(p: &[L; K], s: &Soa) -> f32 {
    let mut acc = [[F8::splat(0.0); 7]; K];
    for i in (0..s.w.len() / LANES * LANES).step_by(LANES) {
        let (x, y, z, w) = (lane(&s.x, i), lane(&s.y, i), lane(&s.z, i), lane(&s.w, i));
        aniso_block(p, x, y, z, w, &mut acc);
    }
    acc.iter().flatten().map(|v| v.0.iter().sum::<f32>()).sum()
}

/// Seconds per repetition of `f`, the best of `reps`.
fn best(reps: usize, mut f: impl FnMut() -> f32) -> f64 {
    (0..reps)
        .map(|_| {
            let t = Instant::now();
            black_box(f());
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = args.get(1).map_or(
        "../shared/maps/materialx_brick_normal_2k.jpg",
        String::as_str,
    );
    let reps: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(4);
    let opts = LoadOptions {
        directx: true,
        ..Default::default()
    };
    let map = load_normal_map(Path::new(path), &opts).expect("map loads");
    let n = map.normals.len();
    let s = Soa {
        x: map.normals.iter().map(|v| v.x).collect(),
        y: map.normals.iter().map(|v| v.y).collect(),
        z: map.normals.iter().map(|v| v.z).collect(),
        w: vec![1.0 / n as f32; n],
    };
    let avx2 = cfg!(target_arch = "x86_64") && std::arch::is_x86_feature_detected!("avx2");
    println!("{path}: {n} normals, best of {reps}, one thread, AVX2: {avx2}");
    macro_rules! time {
        ($run:ident, $run_avx2:ident, $k:literal) => {{
            let p: [L; $k] = lobes($k).try_into().unwrap_or_else(|_| unreachable!());
            best(reps, || {
                #[cfg(target_arch = "x86_64")]
                if avx2 {
                    // SAFETY: the CPU has AVX2, checked above.
                    return unsafe { $run_avx2(&p, &s) };
                }
                $run(&p, &s)
            })
        }};
    }
    let v6 = time!(vmf_run, vmf_run_avx2, 6);
    let v8 = time!(vmf_run, vmf_run_avx2, 8);
    let a4 = time!(aniso_run, aniso_run_avx2, 4);
    let a5 = time!(aniso_run, aniso_run_avx2, 5);
    let ns = |t: f64, k: usize| t * 1e9 / (n * k) as f64;
    for (label, t, k) in [
        ("vmf K = 6", v6, 6),
        ("vmf K = 8", v8, 8),
        ("aniso K = 4", a4, 4),
        ("aniso K = 5", a5, 5),
    ] {
        println!(
            "{label}: {:.1} ms an E-step over the map, {:.2} ns a normal and lobe, {:.2}x vmf K = 6",
            t * 1e3,
            ns(t, k),
            t / v6
        );
    }
}
