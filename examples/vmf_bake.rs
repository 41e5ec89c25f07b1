//! Times the vMF bake on a synthetic bumpy map or a map file:
//! `cargo run --release --example vmf_bake -- [size] [lobes] [noise|bumps|FILE [dx]]`
//! (a file is baked at its own size; `dx` flips its green channel).

use ndfscope_core::map::NormalMap;
use ndfscope_core::methods::vmf;
use ndfscope_core::numerics::rng::{GOLDEN, Rng};
use ndfscope_core::pyramid::Footprints;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let size: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(2048);
    let k: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(4);
    let kind = args.get(3).map(String::as_str).unwrap_or("bumps");
    if kind != "noise" && kind != "bumps" {
        let opts = ndfscope_core::map::LoadOptions {
            directx: args.get(4).is_some_and(|a| a == "dx"),
            ..Default::default()
        };
        let map = match ndfscope_core::map::load_normal_map(std::path::Path::new(kind), &opts) {
            Ok(m) => m,
            Err(e) => {
                eprintln!("{e}");
                std::process::exit(1);
            }
        };
        return time_bake(&map, k, kind);
    }
    let mut rng = Rng::from_state(GOLDEN);
    let mut rnd = move || rng.next_f32();
    let mut normals = Vec::with_capacity(size * size);
    for y in 0..size {
        for x in 0..size {
            let n = match kind {
                "noise" => glam::Vec3::new(rnd() - 0.5, rnd() - 0.5, 0.6),
                _ => {
                    let (u, v) = (x as f32 * 0.05, y as f32 * 0.037);
                    let dx = (u).cos() * 0.6 + (u * 3.1 + v).cos() * 0.3;
                    let dy = (v).cos() * 0.6 + (v * 2.3 - u).sin() * 0.3;
                    glam::Vec3::new(-dx + 0.2 * (rnd() - 0.5), -dy + 0.2 * (rnd() - 0.5), 1.0)
                }
            };
            normals.push(n);
        }
    }
    let map = NormalMap::from_normals(size, size, normals, "synthetic", kind);
    time_bake(&map, k, kind)
}

fn time_bake(map: &NormalMap, k: usize, kind: &str) {
    let (w, h) = (map.width, map.height);
    let t0 = Instant::now();
    let fp = Footprints::new(w, h);
    let t1 = Instant::now();
    let (levels, st) = vmf::bake(map, &fp, k, usize::MAX, &|_| {});
    let t2 = Instant::now();
    println!(
        "{w}x{h} {kind} K={k} threads={}: footprints {:.3} s, bake {:.3} s, {} levels",
        rayon::current_num_threads(),
        (t1 - t0).as_secs_f64(),
        (t2 - t1).as_secs_f64(),
        levels.len()
    );
    println!(
        "texels exact {} em {}; EM iterations {} ({:.2} per EM texel); normal visits {:.1} M",
        st.exact,
        st.em,
        st.iterations,
        st.iterations as f64 / st.em.max(1) as f64,
        st.visits as f64 / 1e6
    );
    println!("iterations histogram {:?}", st.histogram);
    let top = levels.last().unwrap().texel(0, 0);
    println!("top texel: {:?}", vmf::lobes(top).collect::<Vec<_>>());
}
