//! Times the Gaussian method's lobe construction (the eigen-solve and Z, what a render
//! pays once per pixel) over the real parameters of a map's pyramid: every texel of
//! levels 1 to 8 and blends of neighbouring levels' texels (what trilinear taps give),
//! at a few alphas. Prints ns per lobe and the mean number of contour nodes, then, at
//! alpha 64, the eigen-solve (and cyclic Jacobi's) and Z alone over the same lobes.
//!
//! `cargo run --release -p ndfscope-core --example gaussian_lobe_timing -- <map>`

use ndfscope_core::map::{self, LoadOptions};
use ndfscope_core::methods::MethodSettings;
use ndfscope_core::methods::gaussian::{self, Lobe};
use ndfscope_core::numerics::laplace::{isotropic, laplace, ln_z};
use ndfscope_core::numerics::sym3;
use ndfscope_core::render::Prepared;
use std::time::Instant;

fn main() {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "assets/maps/materialx_brick_normal_2k.jpg".to_string());
    let opts = LoadOptions {
        directx: true,
        ..Default::default()
    };
    let p = Prepared::new(map::open(&path, &opts).expect("map loads"));
    let entry = &ndfscope_core::methods::gaussian::ENTRY;
    let baked = p.bake_to(entry.build(&MethodSettings::default()), 9, &|_| {});
    let mut params: Vec<Vec<f32>> = Vec::new();
    let mut par = vec![0.0f32; 9];
    let mut par2 = vec![0.0f32; 9];
    for k in 1..=8usize {
        let (w, h) = p.level_size(k);
        for y in 0..h {
            for x in 0..w {
                baked.params(k, x, y, &mut par);
                params.push(par.clone());
                // A blend with the next level's texel (trilinear taps between levels).
                baked.params(k + 1, x / 2, y / 2, &mut par2);
                params.push(
                    par.iter()
                        .zip(&par2)
                        .map(|(a, b)| 0.6 * a + 0.4 * b)
                        .collect(),
                );
            }
        }
    }
    println!("{} parameter sets", params.len());
    // The least time of `reps` runs of `f` over every parameter set, in ns per set.
    let n = params.len() as f64;
    let best_of = |reps: usize, f: &dyn Fn() -> f64| {
        (0..reps)
            .map(|_| {
                let t = Instant::now();
                std::hint::black_box(f());
                t.elapsed().as_secs_f64() * 1e9 / n
            })
            .fold(f64::INFINITY, f64::min)
    };
    for alpha in [8.0f64, 64.0, 512.0] {
        let mut nodes = 0usize;
        let mut general = 0usize;
        for q in &params {
            let l = Lobe::new(q, 1.0 / alpha);
            if !isotropic(l.var) {
                nodes += laplace(l.var, l.mu).1;
                general += 1;
            }
        }
        let best = best_of(5, &|| {
            params.iter().map(|q| Lobe::new(q, 1.0 / alpha).ln_z).sum()
        });
        println!(
            "alpha {alpha:>5}: {best:7.1} ns per lobe (best of 5), {:.1}% on the contour, {:.1} nodes there",
            100.0 * general as f64 / params.len() as f64,
            nodes as f64 / general.max(1) as f64
        );
    }
    let lobes: Vec<Lobe> = params.iter().map(|q| Lobe::new(q, 1.0 / 64.0)).collect();
    let covs: Vec<[f64; 6]> = params
        .iter()
        .map(|q| {
            let mut m = [0.0f64; 9];
            for (d, s) in m.iter_mut().zip(q) {
                *d = f64::from(*s);
            }
            gaussian::covariance(&m)
        })
        .collect();
    let eig = best_of(3, &|| covs.iter().map(|c| sym3::eigen(*c).0[0]).sum());
    let jac = best_of(3, &|| {
        covs.iter().map(|c| sym3::eigen_jacobi(*c).0[0]).sum()
    });
    let z = best_of(3, &|| lobes.iter().map(|l| ln_z(l.var, l.mu)).sum());
    println!(
        "alpha    64: eigen-solve {eig:.1} ns (cyclic Jacobi {jac:.1} ns), Z alone {z:.1} ns (best of 3)"
    );
}
