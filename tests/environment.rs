//! A surface lit by an environment (`Prepared::lit_by`): the references of both views
//! and the methods read the environment from the surface, and agree with the
//! environment's own texel-aligned functions and, for one bright texel, with the
//! directional light towards it.

use ndfscope_core::lighting::{Environment, Lighting, texel_direction};
use ndfscope_core::map::procedural;
use ndfscope_core::measure::metrics;
use ndfscope_core::methods::{METHODS, MethodSettings};
use ndfscope_core::planes::Planes;
use ndfscope_core::render::{self, Prepared};
use ndfscope_core::render::{ground_truth_env_texel_aligned, method_env_texel_aligned};
use ndfscope_core::{lobes::Shading, render::Perspective};
use std::sync::Arc;

fn shading() -> Shading {
    Shading {
        kd: 0.5,
        alpha: 16.0,
        ..Shading::default()
    }
}

fn peak(p: &Planes) -> f32 {
    p.data.iter().fold(0.0f32, |m, v| m.max(v.abs()))
}

/// The texel-aligned truth and every method on the lit surface are the environment's
/// own texel-aligned functions: the truth up to the viewer's reconstruction from l and h
/// (f32), the methods exactly.
#[test]
fn the_lit_surface_is_the_environment_texel_aligned() {
    let p = Prepared::new(procedural::builtin("tiles", 32, 32).unwrap());
    let sky = Environment::from_spec("builtin:sky")
        .unwrap()
        .resized(16, 8)
        .unwrap();
    let lit = Arc::new(Lighting::new(&sky, &|_| {}));
    let lp = p.lit_by(lit.clone());
    let s = shading();
    for k in [0, 2] {
        let want = ground_truth_env_texel_aligned(&p, &s, &lit, k, &|_| {});
        let got = render::ground_truth_texel_aligned(&lp, &s, k);
        let e = metrics::max_abs_error(&want, &got) / peak(&want);
        // v = 2 (h . l) h - l in f32 against the exact v: 1e-6 of a direction, times a
        // lobe's slope alpha = 16.
        assert!(e < 1e-4, "level {k}: {e}");
        for m in METHODS {
            let b = p.bake_levels(m.build(&MethodSettings::default()), k..=k, &|_| {});
            assert_eq!(
                render::method_texel_aligned(&lp, &b, &s, k).data,
                method_env_texel_aligned(&p, &b, &s, &lit, k).data,
                "{} level {k}",
                m.id()
            );
        }
    }
}

/// Under one bright texel, the supersampled reference of the perspective view (the same
/// jitter) is the directional one towards it times its power.
#[test]
fn the_perspective_reference_under_one_texel_is_the_directional_one() {
    let (w, h, i, j) = (32, 16, 5, 4);
    let mut texels = vec![glam::Vec3::ZERO; w * h];
    texels[j * w + i] = glam::Vec3::splat(50.0);
    let one = Environment::new(w, h, texels, "one texel").unwrap();
    let lit = Arc::new(Lighting::new(&one, &|_| {}));
    let power = lit.texels()[0].power;
    let p = Prepared::new(procedural::builtin("bumps", 64, 64).unwrap());
    let s = Shading {
        light: texel_direction(w, h, i, j),
        ..shading()
    };
    let cam = Perspective {
        width: 48,
        height: 32,
        ..Default::default()
    };
    let want = render::supersampled_perspective(&p, &s, &cam, 8, 3);
    let got = render::supersampled_perspective(&p.lit_by(lit), &s, &cam, 8, 3);
    let scaled = Planes {
        data: want
            .data
            .iter()
            .enumerate()
            .map(|(n, v)| v * power[n % 3])
            .collect(),
        ..want.clone()
    };
    let e = metrics::max_abs_error(&scaled, &got) / peak(&scaled);
    // The viewer rebuilt from l and h in f32 (see above).
    assert!(e < 1e-4, "{e}");
    assert!(peak(&scaled) > 0.0);
}

/// Each method reads an environment as its file declares ([`EnvRead`], which the
/// Environment window and report.json list): `Lobes` hands the environment its lobes;
/// `Quadrature` gives, to the bit, the quadrature of its own lobe over the environment;
/// `ShProduct` is neither (its SH product differs from the quadrature of its lobe).
#[test]
fn each_method_reads_the_environment_as_it_declares() {
    use ndfscope_core::methods::EnvRead;
    let p = Prepared::new(procedural::builtin("bumps", 16, 16).unwrap());
    let sky = Environment::from_spec("builtin:sky")
        .unwrap()
        .resized(16, 8)
        .unwrap();
    let lit = Lighting::new(&sky, &|_| {});
    let v = glam::Vec3::new(0.3, -0.2, 0.9).normalize();
    let s = shading();
    for m in METHODS {
        let b = p.bake_levels(m.build(&MethodSettings::default()), 2..=2, &|_| {});
        let ev = b.method.evaluator(s.alpha);
        let mut params = vec![0.0f32; b.channels()];
        b.params(2, 1, 2, &mut params);
        let t = ev.prepare(&params);
        let lobes = t.phong_lobes().is_some() || t.ggx_lobes().is_some();
        let own = lit.over_h(v, |h| t.specular(h));
        let read = t.env_specular(&lit, v);
        match m.info.env {
            EnvRead::Lobes => assert!(lobes, "{} declares Lobes", m.id()),
            EnvRead::Quadrature => {
                assert!(!lobes, "{} declares Quadrature but has lobes", m.id());
                assert_eq!(read, own, "{}", m.id());
            }
            EnvRead::ShProduct => {
                assert!(!lobes, "{} declares ShProduct but has lobes", m.id());
                assert_ne!(read, own, "{}", m.id());
            }
        }
    }
}
