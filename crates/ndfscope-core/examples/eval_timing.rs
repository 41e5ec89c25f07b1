//! Times the two evaluation-heavy paths on real maps, without the command line's file
//! writes: the inspector (every method's NDF and lobe over a hemisphere grid of one
//! texel, as `ndfscope lobe`) and the texel-aligned render of every method (as
//! `ndfscope compare`).
//!
//! `cargo run --release -p ndfscope-core --example eval_timing -- <maps folder>`

use ndfscope_core::lobes::Shading;
use ndfscope_core::map::{self, LoadOptions};
use ndfscope_core::measure::inspect::{HemiGrid, inspect};
use ndfscope_core::methods::{METHODS, MethodSettings};
use ndfscope_core::render::{self, Prepared};
use std::time::Instant;

fn load(dir: &str, file: &str) -> Prepared {
    let opts = LoadOptions {
        directx: true,
        ..Default::default()
    };
    Prepared::new(map::open(&format!("{dir}/{file}"), &opts).expect("map loads"))
}

fn main() {
    let dir = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "../shared/maps".to_string());
    let settings = MethodSettings::default();
    let s = Shading::default();

    // Inspector: brick 2K, level 4, texel 10,10, grid 128.
    let p = load(&dir, "materialx_brick_normal_2k.jpg");
    let baked: Vec<_> = METHODS
        .iter()
        .map(|e| p.bake_to(e.build(&settings), 4, &|_| {}))
        .collect();
    let bakes: Vec<_> = baked.iter().collect();
    for b in &bakes {
        let t = Instant::now();
        let i = inspect(
            &p,
            std::slice::from_ref(b),
            &s,
            4,
            10,
            10,
            HemiGrid::new(128),
        )
        .unwrap();
        std::hint::black_box(i);
        println!(
            "inspect {:<8} {:8.1} ms",
            b.method.info().id,
            t.elapsed().as_secs_f64() * 1e3
        );
    }
    let t = Instant::now();
    std::hint::black_box(inspect(&p, &bakes, &s, 4, 10, 10, HemiGrid::new(128)).unwrap());
    println!(
        "inspect all      {:8.1} ms",
        t.elapsed().as_secs_f64() * 1e3
    );

    // Render: ScratchedGold, level 3, texel-aligned, every method (bakes outside the timing).
    let p = load(&dir, "bevy_ScratchedGold_normal.png");
    let mut total = 0.0;
    for e in METHODS {
        let baked = p.bake_to(e.build(&settings), 3, &|_| {});
        let t = Instant::now();
        std::hint::black_box(render::method_texel_aligned(&p, &baked, &s, 3));
        let ms = t.elapsed().as_secs_f64() * 1e3;
        total += ms;
        println!("render  {:<8} {:8.1} ms", e.id(), ms);
    }
    println!("render  all      {total:8.1} ms");
}
