//! Colour that follows the normals (MATH.md): the methods that carry the albedo with the
//! normals, held to what each declares (`MethodInfo::color`), against the coupled ground
//! truth and against filtering the albedo on its own.

use ndfscope_core::lobes::Shading;
use ndfscope_core::map::{ColorMap, Surface, procedural};
use ndfscope_core::measure::correlation::independent_floor;
use ndfscope_core::measure::metrics;
use ndfscope_core::methods::{Base, METHODS, MethodEntry, MethodSettings, by_id};
use ndfscope_core::planes::Planes;
use ndfscope_core::pyramid;
use ndfscope_core::render::{self, Prepared};
use std::f32::consts::PI;

fn carriers() -> Vec<&'static MethodEntry> {
    METHODS.iter().filter(|m| m.info.color.is_some()).collect()
}

/// The builtin tiles: grout dark where the normals tilt (colour and normals correlate).
fn tiles(n: usize) -> Prepared {
    Prepared::new(procedural::builtin("tiles", n, n).unwrap())
}

/// The diffuse term alone, where the colour acts, under a light from the side.
fn diffuse() -> Shading {
    Shading {
        kd: 1.0,
        ks: 0.0,
        ..Shading::default()
    }
}

fn image(p: &Prepared, m: &MethodEntry, s: &Shading, k: usize) -> Planes {
    let b = p.bake_levels(
        m.build_for(&MethodSettings::default(), Base::of(s)),
        k..=k,
        &|_| {},
    );
    render::method_texel_aligned(p, &b, s, k)
}

fn peak(p: &Planes) -> f32 {
    p.data.iter().fold(0.0f32, |m, v| m.max(v.abs()))
}

#[test]
fn carriers_declare_their_base_and_storage() {
    assert!(
        carriers().len() >= 3,
        "vmf-colour, sh-colour and lean-colour"
    );
    let s = MethodSettings::default();
    for m in carriers() {
        let c = m.info.color.unwrap();
        let base = by_id(c.base.id).unwrap_or_else(|| panic!("{}: no base {}", m.id(), c.base.id));
        assert!(
            base.info.color.is_none(),
            "{}: its base carries colour",
            m.id()
        );
        for b in [Base::BlinnPhong, Base::Ggx { roughness: 0.3 }] {
            let (mc, mb) = (m.build_for(&s, b), base.build_for(&s, b));
            assert_eq!(mc.channels() - mb.channels(), c.floats, "{} {b:?}", m.id());
            assert_eq!(mc.color_channels(), c.floats, "{} {b:?}", m.id());
            assert_eq!(mc.channel_names().len(), mc.channels(), "{}", m.id());
        }
        assert_eq!(base.build(&s).color_channels(), 0);
    }
}

/// What a carrier declares of level 0 holds both ways: exact where it says so, not
/// exact where it says it is not.
#[test]
fn carriers_at_level0_are_as_declared() {
    let p = tiles(64);
    let s = diffuse();
    let gt = render::ground_truth_texel_aligned(&p, &s, 0);
    for m in carriers() {
        let e = metrics::max_abs_error(&gt, &image(&p, m, &s, 0)) / peak(&gt);
        if m.info.color.unwrap().exact_at_level0 {
            // f32 rounding of a few products, and vmf's A(10^6) = 1 - 10^-6.
            assert!(e < 1e-5, "{}: {e} of the peak at level 0", m.id());
        } else {
            // sh-colour's band-2 cosine is 6% high where the light is straight on.
            assert!(e > 1e-3, "{}: declared inexact, {e} of the peak", m.id());
        }
    }
}

/// sh-colour's diffuse term is sh's own plus the band-2 covariance of colour and the
/// cosine, exactly: at every level its image is max(0, sh's image + R_k[albedo band2(n.l)]
/// - R_k albedo R_k[band2(n.l)]), band2 the band-2 clamped cosine (so at level 0, where
/// the covariance is 0, it is sh).
#[test]
fn sh_colour_is_sh_plus_the_band2_covariance_at_every_level() {
    let m = by_id("sh-colour").unwrap();
    let sh = by_id("sh").unwrap();
    let p = tiles(64);
    let s = diffuse();
    let l = s.l();
    // sum_l lambda_l (2l + 1) / (4 pi) P_l(t), lambda = 1, 2/3, 1/4.
    let band2 = |t: f32| (1.0 + 2.0 * t + 1.25 * (1.5 * t * t - 0.5)) / (4.0 * PI);
    for k in 0..p.level_count() {
        let coupled = pyramid::level_of((64, 64), k, 3, |x, y, out| {
            let v = p.albedo_at(0, x, y) * band2(p.map.at(x, y).dot(l));
            out.copy_from_slice(&v.to_array());
        });
        let plain = pyramid::level_of((64, 64), k, 1, |x, y, out| {
            out[0] = band2(p.map.at(x, y).dot(l));
        });
        let mut want = image(&p, sh, &s, k);
        for (i, v) in want.data.iter_mut().enumerate() {
            let (x, y) = ((i / 3) % want.width, i / 3 / want.width);
            let ec = p.albedo_at(k, x, y)[i % 3];
            *v = (*v + coupled.data[i] - ec * plain.data[i / 3]).max(0.0);
        }
        let e = metrics::max_abs_error(&want, &image(&p, m, &s, k)) / peak(&want);
        // f32: the SH basis and 27 products summed, E[c] = g_00 / p_00 against R_k albedo,
        // then the reduction's sums.
        assert!(e < 2e-5, "{} level {k}: {e} of the peak", m.id());
    }
}

/// The brief of issue 29: under a light 30 degrees high (azimuth 135 degrees), the
/// diffuse term alone, every carrier is closer to the coupled truth than its base at
/// levels 1 to 4 of the builtin tiles (128x128: down to 8x8 texels, 16x16 footprints),
/// where the floor (independent filtering's least error) is above 0.005. The margin:
/// at least 20% below (docs/colour.md measures 25% to 10 times on the 512x512 tiles),
/// so a change that only ties its base fails.
#[test]
fn carriers_beat_their_base_under_a_light_30_degrees_high() {
    let p = tiles(128);
    let (e, a) = (30f32.to_radians(), 135f32.to_radians());
    let s = Shading {
        light: glam::Vec3::new(e.cos() * a.cos(), e.cos() * a.sin(), e.sin()),
        ..diffuse()
    };
    for k in 1..=4 {
        let gt = render::ground_truth_texel_aligned(&p, &s, k);
        let floor = metrics::compare(&gt, &independent_floor(&p, &s, k)).rel_rmse;
        assert!(floor > 0.005, "level {k}: floor {floor}");
        for m in carriers() {
            let base = by_id(m.info.color.unwrap().base.id).unwrap();
            let ec = metrics::compare(&gt, &image(&p, m, &s, k)).rel_rmse;
            let eb = metrics::compare(&gt, &image(&p, base, &s, k)).rel_rmse;
            eprintln!(
                "30 degrees level {k} {}: {ec:.5} (base {eb:.5}, floor {floor:.5})",
                m.id()
            );
            assert!(
                ec < 0.8 * eb,
                "{} level {k}: {ec} against its base's {eb}",
                m.id()
            );
        }
    }
}

/// A carrier's diffuse term is linear in the albedo: a uniform albedo a gives a times
/// its image at albedo 1 (no colour is invented).
#[test]
fn a_uniform_colour_scales_a_carrier() {
    let s = diffuse();
    let plain = procedural::builtin("bumps", 64, 64).unwrap();
    let mut grey: Surface = procedural::builtin("bumps", 64, 64).unwrap();
    grey.albedo = Some(ColorMap {
        width: 64,
        height: 64,
        texels: vec![glam::Vec3::new(0.5, 0.25, 0.125); 64 * 64],
    });
    let (plain, grey) = (Prepared::new(plain), Prepared::new(grey));
    for m in carriers() {
        for k in [0, 2, 5] {
            let (a, b) = (image(&plain, m, &s, k), image(&grey, m, &s, k));
            let scaled = Planes {
                data: a
                    .data
                    .iter()
                    .enumerate()
                    .map(|(i, v)| v * [0.5, 0.25, 0.125][i % 3])
                    .collect(),
                ..a.clone()
            };
            let e = metrics::max_abs_error(&scaled, &b) / peak(&scaled).max(1e-6);
            // vmf's responsibilities are recomputed, in f64; the rest is f32 rounding.
            assert!(e < 1e-5, "{} level {k}: {e}", m.id());
        }
    }
}

/// On a map whose colour follows the relief, a carrier that declares it is closer to
/// the coupled ground truth than its base (the same specular term, the albedo filtered
/// on its own) at every level above 0 where the floor (the colour's share of the error:
/// independent filtering's least) is at least 0.005, under the diffuse term alone and
/// with a specular term. Where the floor is smaller (the tiles with k_s 0.5 from level
/// 4 up: 0.003, against a specular error of 0.35 to 0.54) it is not worse than its base
/// by more than the floor: its colour cannot make up for its base's specular error, and
/// lean-colour's diffuse term, not lean's, moves the total by 3e-4 there. One that does
/// not declare it is at least never worse than its base by more than 1%.
#[test]
fn carriers_beat_independent_filtering_where_colour_follows_the_relief() {
    let p = tiles(128);
    let full = Shading {
        kd: 1.0,
        ks: 0.5,
        alpha: 32.0,
        ..Shading::default()
    };
    for (s, k) in [diffuse(), full]
        .into_iter()
        .flat_map(|s| (1..p.level_count()).map(move |k| (s, k)))
    {
        let gt = render::ground_truth_texel_aligned(&p, &s, k);
        let floor = metrics::compare(&gt, &independent_floor(&p, &s, k)).rel_rmse;
        for m in carriers() {
            let base = by_id(m.info.color.unwrap().base.id).unwrap();
            let ec = metrics::compare(&gt, &image(&p, m, &s, k)).rel_rmse;
            let eb = metrics::compare(&gt, &image(&p, base, &s, k)).rel_rmse;
            eprintln!(
                "ks {} level {k} {}: {ec:.5} (base {eb:.5}, floor {floor:.5})",
                s.ks,
                m.id()
            );
            if m.info.color.unwrap().below_base {
                assert!(
                    ec < if floor >= 0.005 { eb } else { eb + floor },
                    "{} level {k}: {ec} against its base's {eb}",
                    m.id()
                );
            } else {
                assert!(
                    ec < eb * 1.01,
                    "{} level {k}: {ec} against its base's {eb}",
                    m.id()
                );
            }
        }
    }
}

/// Under an environment of one bright texel, a carrier's coloured diffuse term is its
/// directional one towards that texel times the texel's power (E dOmega): the
/// environment path carries the colour as the directional one does (sh-colour's SH
/// product included).
#[test]
fn carriers_under_one_bright_texel_are_their_directional_selves() {
    use ndfscope_core::lighting::{Environment, Lighting, texel_direction};
    use ndfscope_core::render::method_env_texel_aligned;
    let (w, h, i, j) = (32, 16, 5, 4);
    let mut texels = vec![glam::Vec3::ZERO; w * h];
    texels[j * w + i] = glam::Vec3::splat(100.0);
    let env = Environment::new(w, h, texels, "one texel").unwrap();
    let lit = Lighting::new(&env, &|_| {});
    let power = lit
        .texels()
        .iter()
        .map(|t| t.power)
        .fold(glam::Vec3::ZERO, |a, b| a + b);
    let dir = texel_direction(w, h, i, j);
    let p = tiles(32);
    let s = Shading {
        light: dir,
        ..diffuse()
    };
    for m in carriers() {
        for k in [0, 2] {
            let b = p.bake_levels(m.build(&MethodSettings::default()), k..=k, &|_| {});
            let under = method_env_texel_aligned(&p, &b, &s, &lit, k);
            let one = render::method_texel_aligned(&p, &b, &s, k);
            let want = Planes {
                data: one
                    .data
                    .iter()
                    .enumerate()
                    .map(|(n, v)| v * power[n % 3])
                    .collect(),
                ..one.clone()
            };
            let e = metrics::max_abs_error(&want, &under) / peak(&want);
            // f32: the power and the sums over the texels in another order.
            assert!(e < 1e-5, "{} level {k}: {e} of the peak", m.id());
        }
    }
}
