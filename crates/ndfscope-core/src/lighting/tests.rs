//! Tests of the environment itself: directions, solid angles, resampling, the sky, the
//! loaders, the prefilter ladder and the warp.

use super::*;
use crate::lobes::brdf::blinn_phong;
use glam::Vec3;
use std::f64::consts::PI;

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("ndfscope-env-tests-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

#[test]
fn solid_angles_sum_to_4pi() {
    // Telescoping sums of cos theta at the row edges: exact up to f64 rounding (1e-12).
    for (w, h) in [(64, 32), (7, 3), (256, 128), (1, 1), (5, 8)] {
        let s: f64 = (0..h).map(|j| texel_solid_angle(w, h, j) * w as f64).sum();
        assert!((s - 4.0 * PI).abs() < 1e-12, "{w}x{h}: {s}");
    }
}

#[test]
fn directions_of_known_texels() {
    // 4x2: texel (1, 0) has u = 3/8, phi = pi - 3 pi / 4 = pi / 4, theta = pi / 4.
    let d = texel_direction(4, 2, 1, 0);
    let want = Vec3::new(0.5, 0.5, std::f32::consts::FRAC_1_SQRT_2);
    assert!((d - want).length() < 1e-6, "{d}");
    // 8x4: texel (6, 3) has u = 13/16, phi = pi - 13 pi / 8 = -5 pi / 8, theta = 7 pi / 8.
    let d = texel_direction(8, 4, 6, 3);
    let (st, ct) = (7.0 * PI / 8.0).sin_cos();
    let (sp, cp) = (-5.0 * PI / 8.0).sin_cos();
    let want = Vec3::new((st * cp) as f32, (st * sp) as f32, ct as f32);
    assert!((d - want).length() < 1e-6, "{d}");
    // The axes: +x at the centre column, +y a quarter in, -y three quarters, +z the top.
    for (dir, u, v) in [
        (Vec3::X, 0.5, 0.5),
        (Vec3::Y, 0.25, 0.5),
        (-Vec3::Y, 0.75, 0.5),
        (Vec3::Z, 0.5, 0.0),
    ] {
        let (a, b) = direction_uv(dir);
        assert!((b - v).abs() < 1e-6 && (dir == Vec3::Z || (a - u).abs() < 1e-6));
    }
    // Every texel centre maps back to itself (64x32).
    for j in 0..32 {
        for i in 0..64 {
            let (u, v) = direction_uv(texel_direction(64, 32, i, j));
            assert_eq!(((u * 64.0) as usize, (v * 32.0) as usize), (i, j));
        }
    }
    // A bright texel at a known direction: the lookup there returns it, the clipped
    // list holds exactly it, at its direction and with power E dOmega.
    let mut t = vec![Vec3::ZERO; 64 * 32];
    t[5 * 64 + 40] = Vec3::new(3.0, 2.0, 1.0);
    let env = Environment::new(64, 32, t, "test").unwrap();
    let d = env.direction(40, 5);
    // (f32 directions round trip through the angles: 1e-6 relative.)
    assert!((env.lookup(d) - Vec3::new(3.0, 2.0, 1.0)).length() < 1e-5);
    let lit = Lighting::new(&env, &|_| {});
    assert_eq!(lit.texels().len(), 1);
    assert_eq!(lit.texels()[0].dir, d);
    let dw = env.solid_angle(5) as f32;
    assert!((lit.texels()[0].power - Vec3::new(3.0, 2.0, 1.0) * dw).length() < 1e-7);
}

#[test]
fn clipping_keeps_the_rows_above_the_horizon() {
    // Odd H: the equator row (z = 0 at its centre) is dropped; even H: the top half.
    let env = Environment::new(8, 5, vec![Vec3::ONE; 40], "ones").unwrap();
    let lit = Lighting::new(&env, &|_| {});
    assert_eq!(lit.texels().len(), 16);
    assert!(lit.texels().iter().all(|t| t.dir.z > 0.1));
    let env = Environment::new(8, 4, vec![Vec3::ONE; 32], "ones").unwrap();
    let lit = Lighting::new(&env, &|_| {});
    assert_eq!(lit.texels().len(), 16);
    // The upper hemisphere's solid angle is 2 pi: the power of a constant 1 (f32 sums).
    let p: f32 = lit.texels().iter().map(|t| t.power.x).sum();
    assert!((p as f64 - 2.0 * PI).abs() < 1e-5, "{p}");
}

#[test]
fn resizing_keeps_power_and_rotation_moves_azimuth() {
    let sky = Environment::sky(256, 128, true);
    let p0 = sky.power();
    // Shrinking by whole and by fractional factors keeps sum E dOmega (f32 texels: 1e-5).
    for (w, h) in [(64, 32), (37, 19), (256, 64), (100, 128)] {
        let r = sky.resized(w, h).unwrap();
        let p = r.power();
        for c in 0..3 {
            assert!(
                (p[c] / p0[c] - 1.0).abs() < 1e-5,
                "{w}x{h}: {p:?} vs {p0:?}"
            );
        }
    }
    // Growing interpolates: a constant stays exactly constant.
    let one = Environment::new(8, 4, vec![Vec3::splat(2.0); 32], "c").unwrap();
    let g = one.resized(20, 9).unwrap();
    assert!(g.texels.iter().all(|t| *t == Vec3::splat(2.0)));
    assert!(sky.resized(0, 4).is_err());
    // Rotation by 90 degrees carries a texel at +x (centre column) to +y (a quarter in).
    let mut t = vec![Vec3::ZERO; 64 * 32];
    t[15 * 64 + 32] = Vec3::ONE; // u = 32.5 / 64, just past +x
    let env = Environment::new(64, 32, t, "dot").unwrap();
    let r = env.rotated(90.0);
    assert_eq!(
        r.at(16, 15),
        Vec3::ONE,
        "16 columns = 90 degrees to the left"
    );
    assert_eq!(r.texels.iter().filter(|t| **t != Vec3::ZERO).count(), 1);
    // Half a texel: shared between two neighbours, power kept.
    let r = env.rotated(360.0 / 128.0);
    assert!((r.at(31, 15).x - 0.5).abs() < 1e-6 && (r.at(32, 15).x - 0.5).abs() < 1e-6);
}

#[test]
fn the_builtin_sky() {
    // The sun adds exactly (1, 1, 1) of power (f32 texels, f64 sums: 1e-5), brightest at
    // the sun's direction.
    for (w, h) in [(256, 128), (64, 32), (8, 4)] {
        let a = Environment::sky(w, h, true).power();
        let b = Environment::sky(w, h, false).power();
        for c in 0..3 {
            assert!((a[c] - b[c] - 1.0).abs() < 1e-5, "{w}x{h}: {}", a[c] - b[c]);
        }
    }
    let sky = Environment::from_spec(BUILTIN_SKY).unwrap();
    let (u, v) = direction_uv(sun_direction());
    let (i, j) = ((u * 256.0) as usize, (v * 128.0) as usize);
    // Fully covered: the sky plus 1 / (2 pi (1 - cos 2 degrees)) = 261.3.
    assert!((sky.at(i, j).x - 261.3).abs() < 3.0, "{}", sky.at(i, j));
    assert!(Environment::from_spec("builtin:nope").is_err());
}

fn write_rgb_exr(
    path: &std::path::Path,
    w: usize,
    h: usize,
    f: impl Fn(usize, usize) -> Vec3 + Sync,
) {
    exr::prelude::write_rgb_file(path, w, h, |x, y| {
        let v = f(x, y);
        (v.x, v.y, v.z)
    })
    .unwrap();
}

#[test]
fn an_exr_written_with_the_exr_crate_loads_back_equal() {
    let p = tmp("tiny.exr");
    let f = |x: usize, y: usize| Vec3::new(x as f32 * 0.5, y as f32 + 0.25, 7.0);
    write_rgb_exr(&p, 8, 4, f);
    let env = Environment::from_spec(p.to_str().unwrap()).unwrap();
    assert_eq!((env.width, env.height, env.repaired), (8, 4, 0));
    for y in 0..4 {
        for x in 0..8 {
            assert_eq!(env.at(x, y), f(x, y));
        }
    }
    // NaN, infinity and negative values become 0 and are counted.
    write_rgb_exr(&p, 8, 4, |x, y| match (x, y) {
        (0, 0) => Vec3::new(f32::NAN, 1.0, -2.0),
        (1, 0) => Vec3::new(f32::INFINITY, 1.0, 1.0),
        _ => Vec3::ONE,
    });
    let env = Environment::load(&p).unwrap();
    assert_eq!(env.repaired, 3);
    assert_eq!(env.at(0, 0), Vec3::new(0.0, 1.0, 0.0));
    assert!(env.source.contains("3 NaN"), "{}", env.source);
}

#[test]
fn an_hdr_file_loads_back_close() {
    // RGBE keeps 8 bits of mantissa: within 1% of the written values.
    let p = tmp("tiny.hdr");
    let data: Vec<::image::Rgb<f32>> = (0..32)
        .map(|i| ::image::Rgb([1.0 + i as f32, 0.5, 100.0]))
        .collect();
    let file = std::fs::File::create(&p).unwrap();
    ::image::codecs::hdr::HdrEncoder::new(file)
        .encode(&data, 8, 4)
        .unwrap();
    let env = Environment::load(&p).unwrap();
    assert_eq!((env.width, env.height), (8, 4));
    for (a, b) in env.texels.iter().zip(&data) {
        let b = Vec3::from_array(b.0);
        assert!(((*a - b) / b).abs().max_element() < 0.01, "{a} vs {b}");
    }
}

#[test]
fn bad_files_give_errors_naming_the_file() {
    let name_in = |e: crate::Error, p: &std::path::Path| {
        let m = e.to_string();
        assert!(m.contains(p.file_name().unwrap().to_str().unwrap()), "{m}");
        m
    };
    // A cut-short OpenEXR.
    let p = tmp("cut.exr");
    write_rgb_exr(&p, 64, 32, |_, _| Vec3::ONE);
    let bytes = std::fs::read(&p).unwrap();
    std::fs::write(&p, &bytes[..bytes.len() / 2]).unwrap();
    name_in(Environment::load(&p).unwrap_err(), &p);
    // A damaged Radiance file.
    let p = tmp("bad.hdr");
    std::fs::write(&p, b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 4 +X zz\n").unwrap();
    let m = name_in(Environment::load(&p).unwrap_err(), &p);
    assert!(m.contains("Radiance"), "{m}");
    // Not HDR at all, empty, missing, and the wrong shape.
    let p = tmp("text.exr");
    std::fs::write(&p, b"hello").unwrap();
    let m = name_in(Environment::load(&p).unwrap_err(), &p);
    assert!(m.contains("neither OpenEXR nor Radiance"), "{m}");
    let p = tmp("empty.hdr");
    std::fs::write(&p, b"").unwrap();
    name_in(Environment::load(&p).unwrap_err(), &p);
    let p = tmp("missing.exr");
    name_in(Environment::from_spec(p.to_str().unwrap()).unwrap_err(), &p);
    let p = tmp("square.exr");
    write_rgb_exr(&p, 16, 16, |_, _| Vec3::ONE);
    let m = name_in(Environment::load(&p).unwrap_err(), &p);
    assert!(m.contains("twice as wide"), "{m}");
}

#[test]
fn the_ladder_of_a_constant_is_constant() {
    // A constant over the whole sphere, prefiltered with a normalised weight: exactly the
    // constant at every level (f32: 1e-6), whatever the reach.
    let env = Environment::new(64, 32, vec![Vec3::splat(3.0); 64 * 32], "c").unwrap();
    for kappa in [1.0f32, 16.0, 256.0, 4096.0] {
        let out = convolve(&env, kappa);
        for t in &out.texels {
            assert!((t.x - 3.0).abs() < 3e-6, "kappa {kappa}: {t}");
        }
    }
    // The ladder of E': levels 0, 1, ..., 2^14; kappa 0 is the mean of E' over the
    // sphere (half the constant).
    let lit = Lighting::new(&env, &|_| {});
    assert_eq!(lit.ladder().top_kappa(), 16384.0);
    let m = lit.prefiltered(Vec3::Z, 0.0);
    assert!((m.x - 1.5).abs() < 1e-5, "{m}");
    // Straight up a sharp lobe sees the constant; straight down, nothing.
    assert!((lit.prefiltered(Vec3::Z, 1e5).x - 3.0).abs() < 1e-3);
    assert!(lit.prefiltered(-Vec3::Z, 1e5).x.abs() < 1e-3);
}

/// The warped lookup of one lobe against the quadrature of the same lobe on the sun-less
/// sky at 128x64 (the quadrature is the truth's rule: exact for this environment).
#[test]
fn the_warp_against_quadrature_of_the_same_lobe() {
    let env = Environment::from_spec(BUILTIN_SKY_NOSUN)
        .unwrap()
        .resized(128, 64)
        .unwrap();
    let lit = Lighting::new(&env, &|_| {});
    let axis = Vec3::new(0.2, -0.1, 1.0).normalize();
    let mut worst = 0.0f32;
    for view_deg in [0.0f32, 30.0, 60.0] {
        let t = view_deg.to_radians();
        let v = Vec3::new(t.sin(), 0.0, t.cos());
        for a in [8.0f32, 32.0, 128.0, 512.0] {
            let q = lit.over_h(v, |h| blinn_phong(axis.dot(h), a));
            let w = lit.phong(
                v,
                &[crate::methods::PhongLobe {
                    axis,
                    exponent: a,
                    w: 1.0,
                }],
            );
            let e = ((w - q) / q).abs().max_element();
            println!("view {view_deg} alpha {a}: quadrature {q}, warp {w}, rel {e:.4}");
            worst = worst.max(e);
            // Measured: 9% at alpha 8 (a broad lobe: the Jacobian varies over it and
            // Blinn-Phong's hemisphere is not a vMF), 2-4% at 32, at most 1.1% from 128 up.
            // Bounds with a margin of about a third over what was measured.
            let bound = if a <= 8.0 {
                0.12
            } else if a <= 32.0 {
                0.06
            } else {
                0.015
            };
            assert!(e < bound, "view {view_deg} alpha {a}: {e}");
        }
        for alpha in [0.1f32, 0.3, 0.6] {
            let q = lit.over_h(v, |h| crate::lobes::ggx::lobe(axis.dot(h), alpha));
            let w = lit.ggx(
                v,
                &[crate::methods::GgxLobe {
                    axis,
                    alpha,
                    w: 1.0,
                }],
            );
            let e = ((w - q) / q).abs().max_element();
            println!("view {view_deg} GGX alpha {alpha}: quadrature {q}, warp {w}, rel {e:.4}");
            // GGX as a vMF of the same peak loses the tail: measured 1.4% to 7.6%, and
            // 11.5% at alpha 0.6 seen at 60 degrees (tail and anisotropy together); 15%.
            assert!(e < 0.15, "view {view_deg} GGX alpha {alpha}: {e}");
        }
    }
    println!("worst Blinn-Phong warp error {worst}");
}

#[test]
fn ggx_mean_cosine() {
    // Against a midpoint rule of 2 pi int_0^1 D(t) t^2 dt (1e-4), and 2/3 at alpha = 1.
    for alpha in [0.05f32, 0.2, 0.5, 0.9, 0.999, 1.0] {
        let n = 200_000;
        let mut s = 0.0f64;
        for i in 0..n {
            let t = (i as f64 + 0.5) / n as f64;
            s += crate::lobes::ggx::lobe(t as f32, alpha) as f64 * t;
        }
        s *= 2.0 * PI / n as f64;
        let c = ggx_mean_cos(alpha) as f64;
        assert!((c - s).abs() < 1e-4, "alpha {alpha}: {c} vs {s}");
    }
    assert!((ggx_mean_cos(1.0) - 2.0 / 3.0).abs() < 1e-6);
}

#[test]
fn the_shipped_environment_loads() {
    // assets/env/rooitou_park.exr: 256x128, clean, a sun brighter than the sky by far.
    let p = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/env/rooitou_park.exr"
    );
    let env = Environment::from_spec(p).unwrap();
    assert_eq!((env.width, env.height, env.repaired), (256, 128, 0));
    let max = env
        .texels
        .iter()
        .map(|t| t.max_element())
        .fold(0.0, f32::max);
    let pw = env.power();
    assert!(
        max > 100.0 * (pw[1] / (4.0 * PI)) as f32,
        "max {max}, power {pw:?}"
    );
}
