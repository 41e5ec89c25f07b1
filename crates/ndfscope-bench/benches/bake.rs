//! Speed of the bakes, of `compare`, of the inspector and of loading, on real maps from
//! ../shared/maps (a built-in map of the same size stands in, with a message, when that
//! folder is absent; loading is then not measured).
//!
//! cargo bench -p ndfscope-bench --bench bake

use criterion::{Criterion, criterion_group, criterion_main};
use ndfscope_core::lobes::Shading;
use ndfscope_core::map::{self, LoadOptions, Surface};
use ndfscope_core::methods::{self, METHODS, MethodSettings};
use ndfscope_core::render::{self, Prepared};
use std::path::PathBuf;
use std::time::Duration;

fn shared_map(file: &str, dx: bool, fallback: &str) -> Surface {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/maps")
        .join(file);
    if path.exists() {
        let opts = LoadOptions {
            directx: dx,
            ..Default::default()
        };
        map::open(path.to_str().unwrap(), &opts).expect("shared map loads")
    } else {
        eprintln!(
            "{} is absent: benchmarking {fallback} instead",
            path.display()
        );
        map::open(fallback, &LoadOptions::default()).unwrap()
    }
}

fn bakes(c: &mut Criterion) {
    let surface = shared_map(
        "khronos_NormalTangentTest_normal.png",
        false,
        "builtin:flakes@2048x2048",
    );
    let p = Prepared::new(surface);
    // Every setting at its default (SH order 7, vMF K = 4).
    let settings = MethodSettings::default();
    let mut g = c.benchmark_group("bake_2048");
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(8));
    // The four fast bakes together (README's target), then every other method alone.
    let fast = [
        methods::linear::ENTRY,
        methods::toksvig::ENTRY,
        methods::gaussian::ENTRY,
        methods::lean::ENTRY,
    ];
    let fast_ids: Vec<&str> = fast.iter().map(|e| e.id()).collect();
    g.bench_function(fast_ids.join("+"), |b| {
        b.iter(|| {
            for e in &fast {
                std::hint::black_box(p.bake((e.make)(&settings), &|_| {}));
            }
        })
    });
    for e in METHODS.iter().filter(|e| !fast_ids.contains(&e.id())) {
        g.bench_function(e.id(), |b| {
            b.iter(|| std::hint::black_box(p.bake((e.make)(&settings), &|_| {})))
        });
    }
    g.finish();
}

fn compare(c: &mut Criterion) {
    let surface = shared_map(
        "bevy_ScratchedGold_normal.png",
        true,
        "builtin:scratches@1024x1024",
    );
    let settings = MethodSettings::default();
    let s = Shading::default();
    let mut g = c.benchmark_group("compare_1024");
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(8));
    // What `ndfscope compare --level 3` computes, without the file writes: the exact
    // ground truth, every method baked to level 3 and rendered texel-aligned.
    g.bench_function("level3_all_methods", |b| {
        b.iter(|| {
            let p = Prepared::new(surface.clone());
            let gt = render::ground_truth_texel_aligned(&p, &s, 3);
            for e in METHODS {
                let baked = p.bake_to((e.make)(&settings), 3, &|_| {});
                let img = render::method_texel_aligned(&p, &baked, &s, 3);
                std::hint::black_box(ndfscope_core::measure::metrics::compare(&gt, &img));
            }
        })
    });
    g.finish();
}

fn inspect(c: &mut Criterion) {
    // What `ndfscope lobe --level 4 --texel 10,10 --grid 128` computes: every method's
    // NDF and lobe over the 128 x 128 hemisphere grid of one texel (the bakes are made
    // once, outside the timing).
    let surface = shared_map(
        "materialx_brick_normal_2k.jpg",
        true,
        "builtin:bumps@2048x2048",
    );
    let p = Prepared::new(surface);
    let settings = MethodSettings::default();
    let baked: Vec<_> = METHODS
        .iter()
        .map(|e| p.bake_to((e.make)(&settings), 4, &|_| {}))
        .collect();
    let bakes: Vec<_> = baked.iter().collect();
    let s = Shading::default();
    let mut g = c.benchmark_group("inspect");
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    g.bench_function("level4_grid128_all_methods", |b| {
        b.iter(|| {
            let grid = ndfscope_core::measure::inspect::HemiGrid::new(128);
            std::hint::black_box(
                ndfscope_core::measure::inspect::inspect(&p, &bakes, &s, 4, 10, 10, grid).unwrap(),
            )
        })
    });
    g.finish();
}

fn load(c: &mut Criterion) {
    // What every command does first with the 2048² brick JPEG: decode it, decode and
    // repair each normal, guess the convention (`map::open`, `--dx`).
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/maps")
        .join("materialx_brick_normal_2k.jpg");
    if !path.exists() {
        eprintln!("{} is absent: no load benchmark", path.display());
        return;
    }
    let opts = LoadOptions {
        directx: true,
        ..Default::default()
    };
    let mut g = c.benchmark_group("load_2048");
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    g.bench_function("materialx_brick_jpeg", |b| {
        b.iter(|| std::hint::black_box(map::open(path.to_str().unwrap(), &opts).unwrap()))
    });
    g.finish();
}

criterion_group!(benches, bakes, compare, inspect, load);
criterion_main!(benches);
