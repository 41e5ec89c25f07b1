//! Times the `fit` method's bake level by level on a real map (the work of `ndfscope
//! export --rule fit`, without the file writes), and optionally writes every level's
//! alpha' to a file, to compare two builds texel by texel. The overlap table's rows the
//! bake reads are made first, and timed apart.
//!
//! `cargo run --release -p ndfscope-core --example fit_timing -- <map> [crop] [roughness |
//! map] [fit_axis] [out.f32]`: `crop` the top-left square of that size (0: the whole map),
//! `roughness` a constant perceptual roughness or `map` for a roughness map made from the
//! normals (r = 0.1 + 0.8 |n.x|, so that every footprint mixes alphas), `fit_axis` 0 or 1.
//! The output holds level 1's alpha', then level 2's, ... as little-endian f32.

use ndfscope_core::map::{self, LoadOptions, NormalMap, RoughnessMap};
use ndfscope_core::methods::{Baked, Base, MethodSettings, Roughness, fit::FIT_AXIS};
use ndfscope_core::pyramid::{Footprints, level_count, level_size};
use std::io::Write;
use std::sync::Arc;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = args
        .get(1)
        .map_or("assets/maps/materialx_brick_normal_2k.jpg", |s| s.as_str());
    let crop: usize = args.get(2).map_or(0, |s| s.parse().expect("crop"));
    let rough = args.get(3).map_or("0.3", |s| s.as_str());
    let axis: usize = args.get(4).map_or(0, |s| s.parse().expect("fit_axis"));
    let out = args.get(5);
    let opts = LoadOptions {
        directx: true,
        ..Default::default()
    };
    let full = map::open(path, &opts).expect("map loads").normals;
    let m = if crop == 0 || crop >= full.width.min(full.height) {
        full
    } else {
        let mut normals = Vec::with_capacity(crop * crop);
        for y in 0..crop {
            normals.extend_from_slice(&full.normals[y * full.width..][..crop]);
        }
        NormalMap {
            width: crop,
            height: crop,
            normals,
            report: full.report.clone(),
        }
    };
    let (roughness, constant) = if rough == "map" {
        let texels = m.normals.iter().map(|n| 0.1 + 0.8 * n.x.abs()).collect();
        let rm = RoughnessMap {
            width: m.width,
            height: m.height,
            texels,
        };
        (Roughness::Map(Arc::new(rm)), 0.5)
    } else {
        let r: f32 = rough.parse().expect("roughness");
        (Roughness::Constant(r), r)
    };
    let method = ndfscope_core::methods::fit::ENTRY.build_for(
        &MethodSettings::with(&FIT_AXIS, axis),
        Base::Ggx {
            roughness: constant,
        },
    );
    let (w, h) = (m.width, m.height);
    let map = Arc::new(m);
    let fp = Footprints::new(w, h);
    // The overlap table's rows the bake reads (those around its texels' alphas), made
    // here as the bake makes them, so that their time shows apart.
    let t = Instant::now();
    let (lo, hi) = roughness.range();
    let alpha = ndfscope_core::lobes::ggx::alpha_from_roughness;
    ndfscope_core::rules::ggx_fit::warm_up_for(alpha(lo), alpha(hi));
    println!("table rows {:8.2} s", t.elapsed().as_secs_f64());
    let mut file = out.map(|p| std::fs::File::create(p).expect("output"));
    let mut total = 0.0;
    let only: Option<usize> = std::env::var("FIT_LEVEL")
        .ok()
        .map(|s| s.parse().expect("FIT_LEVEL"));
    for k in 1..level_count(w, h) {
        if only.is_some_and(|o| o != k) {
            continue;
        }
        let t = Instant::now();
        let b = Baked::with_roughness(
            method.clone(),
            map.clone(),
            roughness.clone(),
            &fp,
            k..=k,
            &|_| {},
        );
        let s = t.elapsed().as_secs_f64();
        total += s;
        let (lw, lh) = level_size(w, h, k);
        let mut par = [0.0f32; 4];
        let mut bytes = Vec::with_capacity(lw * lh * 4);
        for j in 0..lh {
            for i in 0..lw {
                b.params(k, i, j, &mut par);
                bytes.extend_from_slice(&par[3].to_le_bytes());
            }
        }
        if let Some(f) = file.as_mut() {
            f.write_all(&bytes).expect("write");
        }
        println!("level {k:2} {lw:5}x{lh:<5} {s:8.2} s");
    }
    println!("levels  {total:8.2} s");
}
