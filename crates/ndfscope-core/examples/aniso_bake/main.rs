//! A bake of `aniso_lobes`' anisotropic lobes, timed and measured: every level of the
//! pyramid fitted in f32 lanes, texels in parallel, each started from its children's
//! lobes (no vmf fit first), 6 floats a lobe stored.
//!
//! `cargo run --release -p ndfscope-core --example aniso_bake -- time [K] [RUNS] [MAP]`
//! bakes every level of MAP (default ../shared/maps/materialx_brick_normal_2k.jpg,
//! DirectX) RUNS times (default 3) and prints the median wall clock, the cost of each
//! level, and vmf K = 6's bake timed the same way in the same process.
//! `... -- accuracy [K] [MAPS_DIR] [all|shared|builtins]` prints `aniso_lobes`' tables
//! (median / worst relative RMSE per level 1..8 of the texel-aligned view against the
//! truth), for the lobes as fitted (7 floats a lobe, f32), as stored (6 floats: the mean
//! in two octahedral numbers, the major axis as an angle in a frame made from the
//! decoded mean) and as stored with those three numbers in 16 bits, and vmf K = 6.
//!
//! The lobe: weight a, mean mu, tangent axes e1, e2 = mu x e1, variances v1, v2. Its
//! density is a Gaussian in the Lambert azimuthal (equal-area) chart at mu, whose
//! coordinates are t = (n.e1, n.e2) sqrt(2 / (1 + n.mu)); so its log is
//! ln a + ln(sqrt(k1 k2) / (2 pi (1 - exp(-(k1 + k2))))) - (k1 u^2 + k2 v^2) / (1 + c),
//! with u = n.e1, v = n.e2, c = n.mu, k_i = 1 / v_i: vMF's exactly when k1 = k2 (a vMF is
//! the isotropic Gaussian of that chart, cut at its edge). E-step: that log-density per
//! lobe, eight normals in f32 lanes (sums flushed to f64 every 512 normals, as vmf's).
//! M-step: the weight and mean as vmf's (the mean the normalised sum of the normals), the
//! covariance of t about the new mean (second moments in the old chart, less the new
//! mean's own coordinates), its eigenvectors the axes, its eigenvalues the variances
//! scaled so that v1 + v2 = 2 / kappa, kappa vmf's Banerjee estimate (so an isotropic lobe
//! is vmf's lobe), each variance in [1e-6, 1e3]. Start: as vmf's, the children's lobes
//! weighted by the reduction step, the heaviest then farthest-point seeds, each child to
//! its nearest seed, each group moment-matched (its mean the normalised sum of a A mu,
//! its covariance each child's variance taken round, (v1 + v2) / 2, plus the spread of
//! their means in the group's chart, scaled to Banerjee's kappa of the group). Footprints of at most K distinct
//! normals are fitted exactly (one delta lobe each). EM as vmf's: at most 8 iterations,
//! stopped when the log-likelihood per unit weight moves by less than 1e-4.
//!
//! Knobs for experiments, environment variables: AB_ITERS (the iteration budget, 8),
//! AB_NOSCALE (variances not scaled to Banerjee's kappa), AB_ANISO_START (the children's
//! own axes carried into the start), AB_TOP (time: the top level), AB_VMFK (accuracy: the
//! K of the vmf row). Measured: docs/accuracy.md, "The bake: f32 lanes, ...".
//!
//! Evaluation: as `aniso_lobes` (Ashikhmin-Shirley form of each lobe convolved with
//! Blinn-Phong, in f64).

use glam::{DVec3, Vec3};
use ndfscope_core::lobes::Shading;
use ndfscope_core::lobes::brdf::blinn_phong;
use ndfscope_core::map::{self, LoadOptions, NormalMap, load_normal_map};
use ndfscope_core::methods::Method;
use ndfscope_core::methods::vmf::{self, banerjee_kappa, mean_length};
use ndfscope_core::numerics::lanes::{F8, LANES};
use ndfscope_core::pyramid::{AxisTaps, Footprints, level_size};
use rayon::prelude::*;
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
const VMIN: f32 = 1e-6;
const VMAX: f32 = 1e3;
/// Knobs for experiments (environment variables), read once.
struct Knobs {
    iters: usize,
    no_scale: bool,
    iso_start: bool,
}

fn knobs() -> &'static Knobs {
    static K: std::sync::OnceLock<Knobs> = std::sync::OnceLock::new();
    K.get_or_init(|| {
        let v = |n: &str| std::env::var(n).ok();
        Knobs {
            iters: v("AB_ITERS").and_then(|s| s.parse().ok()).unwrap_or(8),
            no_scale: v("AB_NOSCALE").is_some(),
            iso_start: v("AB_ANISO_START").is_none(),
        }
    })
}
const TOL: f64 = 1e-4;
const MIN_WEIGHT: f64 = 1e-6;
/// Floats a lobe in the bake's working form: a, mu (3), e1 (3), v1, v2.
const FULL: usize = 9;
/// Floats a lobe stored: a, the mean's two octahedral numbers, the axis' angle, v1, v2.
const STORED: usize = 6;
const PAR_FOOTPRINT: usize = 1 << 16;
const CHUNK_NORMALS: usize = 1 << 14;
const BLOCK: usize = 512;

/// One lobe; weight 0 = unused.
mod estep;
mod fit;

use estep::*;
use fit::*;

// ---------------------------------------------------------------------------------------
// Measurement.

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn load_brick(path: &str) -> NormalMap {
    let opts = LoadOptions {
        directx: true,
        ..Default::default()
    };
    load_normal_map(Path::new(path), &opts).expect("map loads")
}

fn time(k: usize, runs: usize, path: &str) {
    let map = load_brick(path);
    let t = Instant::now();
    let fp = Footprints::new(map.width, map.height);
    let tf = t.elapsed().as_secs_f64();
    let top = std::env::var("AB_TOP")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(fp.levels() - 1);
    println!(
        "{path}: {}x{}, levels 1..={top}, {} threads, footprints {tf:.2} s (not counted)",
        map.width,
        map.height,
        rayon::current_num_threads()
    );
    let mut times = Vec::new();
    let mut last = Vec::new();
    for r in 0..runs {
        let t = Instant::now();
        last = bake(&map, &fp, k, top, false);
        let s = t.elapsed().as_secs_f64();
        println!("aniso K = {k} bake, run {}: {s:.2} s", r + 1);
        times.push(s);
    }
    let mut vtimes = Vec::new();
    for r in 0..runs {
        let t = Instant::now();
        let _ = vmf::bake(&map, &fp, 6, top, &|_| {});
        let s = t.elapsed().as_secs_f64();
        println!("vmf K = 6 bake, run {}: {s:.2} s", r + 1);
        vtimes.push(s);
    }
    let (ma, mv) = (median(times), median(vtimes));
    println!(
        "median of {runs}: aniso K = {k} {ma:.2} s, vmf K = 6 {mv:.2} s ({:.2}x)",
        ma / mv
    );
    println!(
        "last aniso run, per level: seconds, exact texels, EM texels, mean iterations, normal-lobe visits (G)"
    );
    for (lev, l) in last.iter().enumerate() {
        let s = l.stats;
        println!(
            "level {}: {:.3} s, exact {}, em {}, iterations {:.2}, visits {:.3} G",
            lev + 1,
            s.seconds,
            s.exact,
            s.em,
            s.iterations as f64 / s.em.max(1) as f64,
            s.visits as f64 * k as f64 / 1e9
        );
    }
}

fn accuracy(k: usize, dir: &str, which: &str) {
    let shading = Shading {
        alpha: 128.0,
        ..Shading::default()
    };
    let alpha = shading.alpha as f64;
    let h = shading.h();
    let hd = h.as_dvec3();
    let mut sets: Vec<(&str, Vec<(String, NormalMap)>)> = Vec::new();
    if which != "builtins" {
        let mut shared = Vec::new();
        for (name, directx) in MAPS {
            let opts = LoadOptions {
                directx,
                ..Default::default()
            };
            match load_normal_map(&Path::new(dir).join(name), &opts) {
                Ok(m) => shared.push((name.to_string(), m)),
                Err(e) => eprintln!("skipped: {e}"),
            }
        }
        sets.push(("the shared maps", shared));
    }
    if which != "shared" {
        let mut b = Vec::new();
        for name in BUILTIN_SET {
            let spec = format!("builtin:{name}@1024x1024");
            let s = map::open(&spec, &LoadOptions::default()).expect("builtin");
            b.push((spec, s.normals));
        }
        sets.push(("the relief builtins", b));
    }
    let labels = [
        format!("aniso K = {k}, as fitted ({} floats)", 7 * k),
        format!("aniso K = {k}, stored ({} floats)", 6 * k),
        format!(
            "aniso K = {k}, stored, 16-bit mean and angle ({} floats)",
            6 * k
        ),
        "vmf K = 6 (30 floats)".to_string(),
    ];
    for (title, maps) in sets {
        println!("\n## {title}");
        let mut errors = vec![vec![Vec::new(); TOP + 1]; labels.len()];
        for (name, map) in &maps {
            let fp = Footprints::new(map.width, map.height);
            let top = TOP.min(fp.levels() - 1);
            let t = Instant::now();
            let levels = bake(map, &fp, k, top, true);
            let tb = t.elapsed().as_secs_f64();
            let vk: usize = std::env::var("AB_VMFK")
                .ok()
                .and_then(|s| s.parse().ok())
                .unwrap_or(6);
            let (v6, _) = vmf::bake(map, &fp, vk, top, &|_| {});
            let ev = vmf::Vmf::new(vk).evaluator(shading.alpha);
            let mut line = String::new();
            for (lev, l) in levels.iter().enumerate().map(|(i, l)| (i + 1, l)) {
                let rows: Vec<[f64; 5]> = (0..l.exact.len())
                    .into_par_iter()
                    .map(|idx| {
                        let (i, j) = (idx % l.w, idx / l.w);
                        let mut truth = 0.0;
                        for (x, y, wt) in fp.texels(lev, i, j) {
                            let n = map.at(x, y);
                            truth += wt as f64 * blinn_phong(n.dot(h), shading.alpha) as f64;
                        }
                        let f = &l.full[idx * k * FULL..(idx + 1) * k * FULL];
                        let s = &l.stored[idx * k * STORED..(idx + 1) * k * STORED];
                        let a: f64 = f
                            .chunks_exact(FULL)
                            .map(|c| L::read(c).specular(hd, alpha))
                            .sum();
                        let ev_s = |q16| -> f64 {
                            s.chunks_exact(STORED)
                                .filter(|c| c[0] > 0.0)
                                .map(|c| decode(c, q16).specular(hd, alpha))
                                .sum()
                        };
                        let v = ev.prepare(v6[lev - 1].texel(i, j)).specular(h) as f64;
                        [truth, a, ev_s(false), ev_s(true), v]
                    })
                    .collect();
                let mut cells = Vec::new();
                for (m, e) in errors.iter_mut().enumerate() {
                    let (mut se, mut st) = (0.0, 0.0);
                    for r in &rows {
                        se += (r[0] - r[m + 1]).powi(2);
                        st += r[0] * r[0];
                    }
                    let rel = (se / st).sqrt();
                    e[lev].push(rel);
                    cells.push(rel);
                }
                line += &format!(" {:.4}/{:.4}/{:.4}", cells[0], cells[1], cells[3]);
            }
            println!("{name}: fitted/stored/vmf6 levels 1..: {line} (aniso bake {tb:.2} s)");
        }
        for (row, label) in labels.iter().enumerate() {
            let cells: String = (1..=TOP)
                .map(|lev| {
                    let e = errors[row][lev].clone();
                    if e.is_empty() {
                        return " |".to_string();
                    }
                    let worst = e.iter().copied().fold(0.0, f64::max);
                    format!(" {:.3} / {worst:.3} |", median(e))
                })
                .collect();
            println!("| {label} |{cells}");
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mode = args.get(1).map_or("accuracy", String::as_str);
    let k: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(5);
    match mode {
        "time" => {
            let runs = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(3);
            let path = args.get(4).map_or(
                "../shared/maps/materialx_brick_normal_2k.jpg",
                String::as_str,
            );
            time(k, runs, path);
        }
        _ => {
            let dir = args.get(3).map_or("../shared/maps", String::as_str);
            let which = args.get(4).map_or("all", String::as_str);
            accuracy(k, dir, which);
        }
    }
}
