//! The colour carriers against their bases on maps whose colour follows the relief
//! (docs/colour.md, issue 29):
//! `cargo run --release --locked -p ndfscope-core --example colour_carriers -- [MAPS_DIR] [--no-env]`
//! (MAPS_DIR defaults to ../shared/maps; `--pairs=sh,lean` measures only those bases and
//! their carriers; `--no-env` leaves out the sky; `--uncoloured` measures the surfaces
//! without their colour, the methods' own shading error).
//!
//! Maps: the shared maps that come with a colour map (khronos_NormalTangentTest with its
//! base colour, GL; materialx_brick with its grey base colour, DX as its source says) and
//! `builtin:tiles` (512x512, its own colour). Lighting, each in the texel-aligned view of
//! `ndfscope compare`:
//! - "diffuse": k_d 1, k_s 0, a light 30 degrees high at azimuth 135 degrees,
//!   l = (cos 30 cos 135, cos 30 sin 135, sin 30);
//! - "specular": the same light, k_d 1 and the default k_s 1, Blinn-Phong alpha 64;
//! - "sky" and "sky+spec": the built-in sky (its sun 60 degrees high) at 64x32, compare's
//!   default `--env-size`, k_s 0 and then k_s 1.
//!
//! Per map, lighting and level 1 to 6: the relative RMSE that `compare` reports
//! (`metrics::compare`) of the independent floor (R_k albedo times the exact uncoloured
//! shading, `correlation::independent_floor`) and of vmf, sh, lean and their colour
//! carriers against the coupled ground truth. Each method is baked once per map (Base
//! Blinn-Phong, the default settings) and rendered by `render::method_texel_aligned` or,
//! under the sky, `render::method_env_texel_aligned`. Under the sky the truth and the
//! floor are the same sums as `ground_truth_env_texel_aligned` and `independent_floor`
//! of the surface lit by the sky, made once at level 0 and reduced (the quadrature per
//! level would cost six times as much). A carrier's figure is starred where it is not
//! below its base's while the floor is at least 0.005.

use glam::Vec3;
use ndfscope_core::lighting::{Environment, Lighting};
use ndfscope_core::lobes::Shading;
use ndfscope_core::map::{LoadOptions, MapSpec};
use ndfscope_core::measure::correlation::independent_floor;
use ndfscope_core::measure::metrics::compare;
use ndfscope_core::methods::{Base, MethodSettings, by_id};
use ndfscope_core::planes::Planes;
use ndfscope_core::pyramid;
use ndfscope_core::render::{self, Prepared};
use std::sync::Arc;
use std::time::Instant;

/// (name, normal map, DirectX, colour map); a builtin names itself and its colour.
const MAPS: [(&str, &str, bool, Option<&str>); 3] = [
    (
        "khronos NormalTangentTest",
        "khronos_NormalTangentTest_normal.png",
        false,
        Some("khronos_NormalTangentTest_basecolor.png"),
    ),
    (
        "materialx brick (grey)",
        "materialx_brick_normal_2k.jpg",
        true,
        Some("materialx_brick_base_gray_2k.jpg"),
    ),
    ("builtin:tiles", "builtin:tiles", false, None),
];
/// (base, carrier) of every colour carrier in METHODS, in its order (what each carrier
/// declares as its base).
fn carrier_pairs() -> Vec<(&'static str, &'static str)> {
    ndfscope_core::methods::METHODS
        .iter()
        .filter_map(|e| e.info.color.as_ref().map(|c| (c.base.id, e.info.id)))
        .collect()
}
const LEVELS: std::ops::RangeInclusive<usize> = 1..=6;
/// Below this floor colour is taken not to follow the relief (the brief's threshold).
const FLOOR_MIN: f64 = 0.005;

struct Light {
    name: &'static str,
    shading: Shading,
    env: bool,
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let no_env = args.iter().any(|a| a == "--no-env");
    // --pairs=sh,lean: only those bases and their carriers.
    let pairs: Vec<(&str, &str)> = match args.iter().find_map(|a| a.strip_prefix("--pairs=")) {
        Some(list) => carrier_pairs()
            .into_iter()
            .filter(|(b, _)| list.split(',').any(|x| x == *b))
            .collect(),
        None => carrier_pairs(),
    };
    let dir = args
        .iter()
        .find(|a| !a.starts_with("--"))
        .map(String::as_str)
        .unwrap_or("../shared/maps");
    let (e, a) = (30f32.to_radians(), 135f32.to_radians());
    let light = Vec3::new(e.cos() * a.cos(), e.cos() * a.sin(), e.sin());
    let diffuse = Shading {
        kd: 1.0,
        ks: 0.0,
        light,
        ..Shading::default()
    };
    let specular = Shading {
        kd: 1.0,
        light,
        ..Shading::default()
    };
    let mut lights = vec![
        Light {
            name: "diffuse",
            shading: diffuse,
            env: false,
        },
        Light {
            name: "specular",
            shading: specular,
            env: false,
        },
    ];
    if !no_env {
        lights.push(Light {
            name: "sky",
            shading: diffuse,
            env: true,
        });
        lights.push(Light {
            name: "sky+spec",
            shading: specular,
            env: true,
        });
    }
    let sky = Environment::from_spec("builtin:sky")
        .and_then(|e| e.resized(64, 32))
        .expect("the built-in sky");
    let lighting = Arc::new(Lighting::new(&sky, &|_| {}));
    let settings = MethodSettings::default();

    // rows[map][light][level - 1] = (floor, [base, carrier] per pair).
    let mut rows = Vec::new();
    for (name, file, directx, color) in MAPS {
        let t = Instant::now();
        let spec = MapSpec {
            options: LoadOptions {
                directx,
                ..Default::default()
            },
            color: color.map(|c| std::path::Path::new(dir).join(c)),
            ..MapSpec::new(if file.starts_with("builtin:") {
                file.to_string()
            } else {
                std::path::Path::new(dir).join(file).display().to_string()
            })
        };
        let surface = match spec.open() {
            Ok(s) => s,
            Err(e) => {
                eprintln!("skipped {name}: {e}");
                continue;
            }
        };
        let mut p = Prepared::new(surface);
        if args.iter().any(|a| a == "--uncoloured") {
            // The bases' own shading error: the surface without its colour.
            p = p.uncoloured();
        }
        let (w, h) = (p.map.width, p.map.height);
        let top = *LEVELS.end().min(&(p.level_count() - 1));
        let levels = *LEVELS.start()..=top;
        // Truth and floor per light and level.
        let mut per_light: Vec<Vec<(f64, Vec<f64>)>> = Vec::new();
        let mut truths: Vec<Vec<Planes>> = Vec::new();
        for l in &lights {
            let (gt, floor) = if l.env {
                env_truth_and_floor(&p, &l.shading, &lighting, &levels)
            } else {
                let gt = pyramid::pyramid(render::ground_truth_texel_aligned(&p, &l.shading, 0));
                let floor = levels
                    .clone()
                    .map(|k| independent_floor(&p, &l.shading, k))
                    .collect::<Vec<_>>();
                (levels.clone().map(|k| gt[k].clone()).collect(), floor)
            };
            per_light.push(
                gt.iter()
                    .zip(&floor)
                    .map(|(g, f)| (compare(g, f).rel_rmse, Vec::new()))
                    .collect(),
            );
            truths.push(gt);
        }
        let lit = p.lit_by(lighting.clone());
        for &(base, carrier) in &pairs {
            for id in [base, carrier] {
                let m = by_id(id).expect("a method of the table");
                let tb = Instant::now();
                let baked = p.bake_levels(
                    m.build_for(&settings, Base::of(&diffuse)),
                    levels.clone(),
                    &|_| {},
                );
                let bake = tb.elapsed().as_secs_f64();
                let tr = Instant::now();
                for (li, l) in lights.iter().enumerate() {
                    for (i, k) in levels.clone().enumerate() {
                        let img = if l.env {
                            render::method_env_texel_aligned(&lit, &baked, &l.shading, &lighting, k)
                        } else {
                            render::method_texel_aligned(&p, &baked, &l.shading, k)
                        };
                        per_light[li][i]
                            .1
                            .push(compare(&truths[li][i], &img).rel_rmse);
                    }
                }
                eprintln!(
                    "{name} {id}: bake {bake:.1} s, render {:.1} s",
                    tr.elapsed().as_secs_f64()
                );
            }
        }
        eprintln!("{name} ({w}x{h}): {:.1} s", t.elapsed().as_secs_f64());
        rows.push((name, w, h, levels, per_light));
    }

    let ids: Vec<&str> = pairs.iter().flat_map(|(b, c)| [*b, *c]).collect();
    println!("| map | light | level | floor | {} |", ids.join(" | "));
    println!("|---|---|---|---|{}", "---|".repeat(ids.len()));
    let mut misses = Vec::new();
    for (name, w, h, levels, per_light) in &rows {
        for (li, l) in lights.iter().enumerate() {
            for (i, k) in levels.clone().enumerate() {
                let (floor, e) = &per_light[li][i];
                let mut cells = Vec::new();
                for (pi, (_, carrier)) in pairs.iter().enumerate() {
                    let (b, c) = (e[2 * pi], e[2 * pi + 1]);
                    cells.push(format!("{b:.4}"));
                    let star = !(c < b) && *floor >= FLOOR_MIN;
                    if star {
                        misses.push(format!("{name} {} level {k} {carrier}", l.name));
                    }
                    cells.push(format!("{c:.4}{}", if star { "*" } else { "" }));
                }
                println!(
                    "| {name} ({w}x{h}) | {} | {k} | {floor:.4} | {} |",
                    l.name,
                    cells.join(" | ")
                );
            }
        }
    }
    println!(
        "(relative RMSE against the coupled truth; * a carrier not below its base where the floor is at least {FLOOR_MIN})"
    );
    if misses.is_empty() {
        println!("every carrier is below its base wherever the floor is at least {FLOOR_MIN}");
    } else {
        println!("not below the base: {}", misses.join("; "));
    }
}

/// The coupled truth and the independent floor under the environment at `levels`: the
/// level-0 quadratures (`ground_truth_env_texel_aligned` at level 0) of the coloured
/// shading, the uncoloured diffuse term and the specular term, each reduced by R_k; the
/// floor is R_k albedo times the second plus the third (`independent_floor`'s terms).
fn env_truth_and_floor(
    p: &Prepared,
    s: &Shading,
    env: &Lighting,
    levels: &std::ops::RangeInclusive<usize>,
) -> (Vec<Planes>, Vec<Planes>) {
    let at0 = |p: &Prepared, s: &Shading| {
        pyramid::pyramid(render::ground_truth_env_texel_aligned(
            p,
            s,
            env,
            0,
            &|_| {},
        ))
    };
    let gt = at0(p, s);
    let plain = p.uncoloured();
    let d = at0(&plain, &Shading { ks: 0.0, ..*s });
    let sp = (s.ks != 0.0).then(|| at0(&plain, &Shading { kd: 0.0, ..*s }));
    let floor = levels
        .clone()
        .map(|k| {
            let mut f = d[k].clone();
            for (i, o) in f.data.iter_mut().enumerate() {
                let (x, y, c) = ((i / 3) % f.width, i / 3 / f.width, i % 3);
                *o *= p.albedo_at(k, x, y)[c];
                if let Some(sp) = &sp {
                    *o += sp[k].data[i];
                }
            }
            f
        })
        .collect();
    (levels.clone().map(|k| gt[k].clone()).collect(), floor)
}
