//! Each method's accuracy on the shared real maps against the exact ground truth, level by
//! level, and its bake time:
//! `cargo run --release -p ndfscope-core --example accuracy -- [METHODS] [ALPHA] [K] [MAPS_DIR]`
//! (defaults: linear,toksvig,gaussian,lean,sh,vmf,vmf-aniso; 128; vmf's default K; ../shared/maps).
//!
//! For each shared normal map the whole pyramid of each method is baked once (timed; for
//! vmf with the EM's work: normals visited and iterations per EM texel) and levels 1 to 8
//! are rendered in the texel-aligned view of `ndfscope compare` (default light and view,
//! specular only, Blinn-Phong of exponent ALPHA) and measured against the ground truth:
//! the relative RMSE that `compare` reports. Then a Markdown table: per method and level,
//! the median and the worst over the maps. The same again, apart, on the relief builtins
//! (bevels, rings, stripes, brushed at 1024^2), made by the project's own code and not
//! among the maps that vmf's settings were first chosen on.

use ndfscope_core::lobes::Shading;
use ndfscope_core::map::{self, LoadOptions, NormalMap, Surface, load_normal_map};
use ndfscope_core::measure::metrics::compare;
use ndfscope_core::methods::{Baked, MethodEntry, MethodSettings, parse_list, vmf};
use ndfscope_core::render::{self, Prepared};
use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

/// The shared normal maps and whether each is DirectX (green down).
const MAPS: [(&str, bool); 5] = [
    ("adsk_bricks_10_normal_256.exr", false),
    ("bevy_ScratchedGold_normal.png", true),
    ("khronos_NormalTangentTest_normal.png", false),
    ("materialx_brick_normal_2k.jpg", true),
    ("polyhaven_wood_cabinet_worn_long_nor_gl_1k.png", false),
];
/// The relief builtins, made at BUILTIN_SIDE^2 (level 8 is 4x4 texels): surfaces whose
/// footprints hold arcs and bands of normals, reported apart from the shared maps.
const BUILTIN_SET: [&str; 4] = ["bevels", "rings", "stripes", "brushed"];
const BUILTIN_SIDE: usize = 1024;
const TOP: usize = 8;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let list = args
        .get(1)
        .map(String::as_str)
        .unwrap_or("linear,toksvig,gaussian,lean,sh,vmf,vmf-aniso");
    let alpha: f32 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(128.0);
    let mut settings = MethodSettings::default();
    if let Some(k) = args.get(3).and_then(|s| s.parse().ok()) {
        settings.set(&vmf::VMF_LOBES, k);
    }
    let dir = args.get(4).map(String::as_str).unwrap_or("../shared/maps");
    let methods = match parse_list(list) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    let shading = Shading {
        alpha,
        ..Shading::default()
    };
    println!("alpha {alpha}, settings {settings:?}");
    let shared: Vec<(String, Result<NormalMap, String>)> = MAPS
        .iter()
        .map(|&(name, directx)| {
            let opts = LoadOptions {
                directx,
                ..Default::default()
            };
            let map = load_normal_map(&Path::new(dir).join(name), &opts).map_err(|e| e.to_string());
            (name.to_string(), map)
        })
        .collect();
    let builtins: Vec<(String, Result<NormalMap, String>)> = BUILTIN_SET
        .iter()
        .map(|name| {
            let spec = format!("builtin:{name}@{BUILTIN_SIDE}x{BUILTIN_SIDE}");
            let map = map::open(&spec, &LoadOptions::default())
                .map(|s| s.normals)
                .map_err(|e| e.to_string());
            (spec, map)
        })
        .collect();
    for (title, set) in [
        (format!("the shared maps ({dir})"), shared),
        ("the relief builtins".to_string(), builtins),
    ] {
        println!("\n## {title}");
        let errors = measure_set(set, &methods, &settings, &shading);
        table(&errors, &methods);
    }
}

/// Every method on every map of a set: errors[method][level], one relative RMSE per map.
fn measure_set(
    set: Vec<(String, Result<NormalMap, String>)>,
    methods: &[&MethodEntry],
    settings: &MethodSettings,
    shading: &Shading,
) -> Vec<Vec<Vec<f64>>> {
    let mut errors = vec![vec![Vec::<f64>::new(); TOP + 1]; methods.len()];
    for (name, map) in set {
        let map = match map {
            Ok(m) => m,
            Err(e) => {
                eprintln!("skipped: {e}");
                continue;
            }
        };
        let prepared = Prepared::new(Surface {
            normals: map,
            albedo: None,
            roughness: None,
        });
        let (w, h) = (prepared.map.width, prepared.map.height);
        let truth: Vec<_> = (1..=TOP.min(prepared.footprints.levels() - 1))
            .map(|k| render::ground_truth_texel_aligned(&prepared, shading, k))
            .collect();
        for (mi, entry) in methods.iter().enumerate() {
            let method = entry.build(settings);
            let t = Instant::now();
            let (baked, work) = if entry.id() == vmf::INFO.id {
                let k = settings.get(&vmf::VMF_LOBES);
                let (levels, st) =
                    vmf::bake(&prepared.map, &prepared.footprints, k, usize::MAX, &|_| {});
                let work = format!(
                    ", {} M normals visited, {:.1} iterations per EM texel",
                    st.visits / 1_000_000,
                    st.iterations as f64 / st.em.max(1) as f64
                );
                let baked = Baked {
                    method,
                    map: Arc::clone(&prepared.map),
                    levels,
                    first: 1,
                    roughness: Default::default(),
                    albedo: None,
                };
                (baked, work)
            } else {
                let b = Baked::new(
                    method,
                    Arc::clone(&prepared.map),
                    &prepared.footprints,
                    usize::MAX,
                    &|_| {},
                );
                (b, String::new())
            };
            let secs = t.elapsed().as_secs_f64();
            let mut line = String::new();
            for (i, gt) in truth.iter().enumerate() {
                let img = render::method_texel_aligned(&prepared, &baked, shading, i + 1);
                let e = compare(gt, &img).rel_rmse;
                errors[mi][i + 1].push(e);
                line += &format!(" {e:.4}");
            }
            println!(
                "{name} ({w}x{h}) {}: bake {secs:.2} s{work}; levels 1..: {line}",
                entry.id()
            );
        }
    }
    errors
}

/// The Markdown table: per method and level, the median and the worst over the maps.
fn table(errors: &[Vec<Vec<f64>>], methods: &[&MethodEntry]) {
    println!();
    let head: String = (1..=TOP).map(|k| format!(" level {k} |")).collect();
    println!("| method |{head}");
    println!("|---|{}", "---|".repeat(TOP));
    for (mi, entry) in methods.iter().enumerate() {
        let mut e = errors[mi].clone();
        let cells: String = e[1..]
            .iter_mut()
            .map(|e| match summary(e) {
                Some((median, worst)) => format!(" {median:.3} / {worst:.3} |"),
                None => " |".to_string(),
            })
            .collect();
        println!("| {} |{cells}", entry.id());
    }
    println!("(median / worst relative RMSE over the maps that have the level)");
}

/// Median and maximum.
fn summary(e: &mut [f64]) -> Option<(f64, f64)> {
    if e.is_empty() {
        return None;
    }
    e.sort_by(f64::total_cmp);
    let n = e.len();
    let median = if n % 2 == 1 {
        e[n / 2]
    } else {
        0.5 * (e[n / 2 - 1] + e[n / 2])
    };
    Some((median, e[n - 1]))
}
