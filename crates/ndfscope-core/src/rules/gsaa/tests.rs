//! The rules' known values (MATH.md), the plane, the caps, HDRP's texture variance, the
//! family's form and its fitted coefficient, and the list.

use super::*;
use crate::rules::engine_rules::{self, Rule};
use std::cell::Cell;

/// The input of MATH.md's known values, with alpha, S split as 0.06 + 0.04, S_n = S.
fn known(alpha: f32) -> GsaaInput {
    GsaaInput {
        alpha,
        texture: None,
        dndx2: 0.06,
        dndy2: 0.04,
        s_n: 0.1,
    }
}

/// A plain input: no texture rule, S split evenly, S_n = S.
fn plain(alpha: f32, s: f32) -> GsaaInput {
    GsaaInput {
        alpha,
        texture: None,
        dndx2: s / 2.0,
        dndy2: s / 2.0,
        s_n: s,
    }
}

fn rule(id: &str) -> &'static GsaaRule {
    gsaa_by_id(id).unwrap_or_else(|| panic!("no rule {id}"))
}

fn close(a: f32, b: f32, tol: f32) -> bool {
    (a - b).abs() <= tol
}

const ALPHAS: [f32; 12] = [
    0.0, 0.002, 0.01, 0.05, 0.1, 0.3, 0.5, 0.7, 0.707, 0.708, 0.9, 1.0,
];
const SPREADS: [f32; 9] = [0.0, 1e-6, 1e-4, 0.01, 0.06, 0.1, 1.0, 10.0, 1e6];

#[test]
fn known_values_in_order() {
    // alpha = 0.3, |dN/dx|^2 = 0.06, |dN/dy|^2 = 0.04, v_t = 0, S_n = S (MATH.md).
    let want = [0.34641, 0.33166, 0.32598, 0.35, 0.3, 0.37417, 0.32545];
    assert_eq!(GSAA_RULES.len(), want.len());
    for (r, &w) in GSAA_RULES.iter().zip(&want) {
        let got = (r.apply)(&known(0.3));
        assert!(close(got, w, 1e-5), "{}: {got} vs {w}", r.id);
    }
    // Unreal's floor binds at alpha = 0.01: rho' = 0.06^0.333 = 0.39185.
    let got = (rule("gsaa-unreal").apply)(&known(0.01));
    assert!(close(got.sqrt(), 0.39185, 1e-5), "{got}");
    assert!(close(got, 0.39185f32.powi(2), 1e-5), "{got}");
    // It reads the larger axis alone: swapping them, or raising the smaller, changes nothing.
    let mut swapped = known(0.01);
    swapped.dndx2 = 0.04;
    swapped.dndy2 = 0.06;
    assert_eq!((rule("gsaa-unreal").apply)(&swapped), got);
    swapped.dndx2 = 0.059;
    assert_eq!((rule("gsaa-unreal").apply)(&swapped), got);
}

#[test]
fn the_plane_leaves_alpha_but_hdrp_projected_above_one_half() {
    for r in GSAA_RULES {
        for &alpha in &ALPHAS {
            let got = (r.apply)(&plain(alpha, 0.0));
            let want = if r.id == "gsaa-hdrp-projected" && alpha * alpha > 0.5 {
                0.5f32.sqrt()
            } else {
                alpha.max(crate::lobes::ggx::ALPHA_MIN)
            };
            assert!(close(got, want, 1e-6), "{} alpha {alpha}: {got}", r.id);
        }
    }
    // hdrp-projected maps every alpha^2 > 1/2 to 1/2, whatever S adds.
    let p = rule("gsaa-hdrp-projected");
    for &s in &SPREADS {
        assert!(close((p.apply)(&plain(0.9, s)), 0.5f32.sqrt(), 1e-6));
    }
}

#[test]
fn every_rule_widens_and_grows_with_the_spread() {
    for r in GSAA_RULES {
        for &alpha in &ALPHAS {
            let mut prev = 0.0f32;
            for &s in &SPREADS {
                let got = (r.apply)(&plain(alpha, s));
                assert!(got >= prev * (1.0 - 1e-6), "{} alpha {alpha} S {s}", r.id);
                if !(r.id == "gsaa-hdrp-projected" && alpha * alpha > 0.5) {
                    assert!(got >= alpha * (1.0 - 1e-6), "{} narrowed {alpha}", r.id);
                }
                prev = got;
            }
        }
    }
}

#[test]
fn the_caps_bind_at_large_spread() {
    let big = 1e3;
    for &alpha in &[0.0f32, 0.1, 0.3, 0.5, 0.9] {
        let a2 = alpha * alpha;
        let sq = |id: &str| (rule(id).apply)(&plain(alpha, big)).powi(2);
        // Filament and HDRP: alpha'^2 = min(1, alpha^2 + 0.2^2).
        assert!(close(sq("gsaa-filament"), (a2 + 0.04).min(1.0), 1e-6));
        assert!(close(sq("gsaa-hdrp"), (a2 + 0.04).min(1.0), 1e-6));
        // Tokuyoshi's KAPPA 0.18 on alpha^2.
        assert!(close(sq("gsaa-tokuyoshi19"), (a2 + 0.18).min(1.0), 1e-6));
        assert!(close(sq("gsaa-tokuyoshi21"), (a2 + 0.18).min(1.0), 1e-6));
        // Godot's limit 0.18 on alpha itself.
        let g = (rule("gsaa-godot").apply)(&plain(alpha, big));
        assert!(close(g, (alpha + 0.18).min(1.0), 1e-6), "{g}");
        // hdrp-projected: f = sat(zeta + 0.04).
        if a2 <= 0.5 {
            let f = (a2 / (1.0 - a2) + 0.04).min(1.0);
            assert!(close(sq("gsaa-hdrp-projected"), f / (f + 1.0), 1e-6));
        }
        // Unreal's curvature saturates: rho' = 1.
        assert_eq!((rule("gsaa-unreal").apply)(&plain(alpha, big)), 1.0);
    }
    // Filament's cap binds from 0.3 S = 0.04: S = 0.1333 (both sides of it).
    let f = rule("gsaa-filament");
    assert!((f.apply)(&plain(0.3, 0.13)).powi(2) < 0.09 + 0.04 - 1e-4);
    assert!(close((f.apply)(&plain(0.3, 0.14)).powi(2), 0.13, 1e-6));
}

/// An input on a texture rule: alpha is what that rule made of alpha_mip.
fn on_texture(rule: Rule, alpha_mip: f32, r: f32, s: f32) -> GsaaInput {
    GsaaInput {
        alpha: rule.alpha_prime(alpha_mip, r),
        texture: Some(TextureRule { rule, alpha_mip, r }),
        dndx2: s,
        dndy2: 0.0,
        s_n: s,
    }
}

#[test]
fn hdrp_sums_the_texture_variance_under_one_clamp() {
    let h = rule("gsaa-hdrp");
    // S = 0: the hdrp texture rule alone.
    for &alpha_mip in &[0.002f32, 0.05, 0.25, 0.5, 0.9, 1.0] {
        for i in 0..=40 {
            let r = i as f32 / 40.0;
            let got = (h.apply)(&on_texture(Rule::Hdrp, alpha_mip, r, 0.0));
            let want = Rule::Hdrp.alpha_prime(alpha_mip, r);
            assert!(
                close(got, want, 1e-6 * want),
                "alpha_mip {alpha_mip} r {r}: {got} vs {want}"
            );
        }
    }
    // r = 0.95: v_t = 0.25 / kappa = 0.0122326 (under the importer's cap); S = 0.05:
    // v_g = 0.005; 2 (v_t + v_g) = 0.0344652 < 0.04: alpha'^2 = 0.0625 + 0.0344652.
    let got = (h.apply)(&on_texture(Rule::Hdrp, 0.25, 0.95, 0.05));
    assert!(close(got, 0.0969652f32.sqrt(), 1e-6), "{got}");
    // One clamp on the sum, not the texture rule's then the geometric one's: at r = 0.9,
    // 2 v_t = 0.0481989 already passes 0.04, so the sum adds 0.04 in all, where the two
    // in turn would add 0.04 and then 2 v_g = 0.01.
    let both = on_texture(Rule::Hdrp, 0.25, 0.9, 0.05);
    let got = (h.apply)(&both);
    assert!(close(got, 0.1025f32.sqrt(), 1e-6), "{got}");
    let in_turn = (h.apply)(&GsaaInput {
        texture: None,
        ..both
    });
    assert!(close(in_turn, 0.1125f32.sqrt(), 1e-6), "{in_turn}");
    // r = 0.5: v_t is the importer's cap 0.03125, 2 v_t = 0.0625 > 0.04: the threshold
    // binds whatever S adds.
    for &s in &[0.0f32, 0.05, 10.0] {
        let got = (h.apply)(&on_texture(Rule::Hdrp, 0.25, 0.5, s));
        assert!(close(got, 0.1025f32.sqrt(), 1e-6), "S {s}: {got}");
    }
    // r >= 1: v_t = 0, as on the plain case.
    let got = (h.apply)(&on_texture(Rule::Hdrp, 0.3, 1.0, 0.1));
    assert!(close(got, 0.33166, 1e-5), "{got}");
    // hdrp-projected reads the same v_t and alpha_mip: at S = 0, alpha_mip = 0.25, r = 0.95,
    // zeta = 0.0625 / 0.9375, f = zeta + 0.0244652.
    let zeta = 0.0625f32 / 0.9375;
    let f = zeta + 2.0 * 0.0122326;
    let got = (rule("gsaa-hdrp-projected").apply)(&on_texture(Rule::Hdrp, 0.25, 0.95, 0.0));
    assert!(close(got, (f / (f + 1.0)).sqrt(), 1e-6), "{got}");
}

#[test]
fn another_texture_rule_adds_no_texture_variance() {
    for id in ["gsaa-hdrp", "gsaa-hdrp-projected"] {
        let h = rule(id);
        for t in [Rule::Filament, Rule::Neubelt, Rule::Godot, Rule::Unreal] {
            for &r in &[0.3f32, 0.9, 1.0] {
                for &s in &[0.0f32, 0.05, 1.0] {
                    let input = on_texture(t, 0.25, r, s);
                    let got = (h.apply)(&input);
                    let want = (h.apply)(&GsaaInput {
                        texture: None,
                        ..input
                    });
                    assert_eq!(got, want, "{id} on {t:?} r {r} S {s}");
                }
            }
        }
    }
    // And the rules that do not read the texture ignore it.
    for r in GSAA_RULES {
        if r.id.starts_with("gsaa-hdrp") {
            continue;
        }
        let input = on_texture(Rule::Hdrp, 0.25, 0.5, 0.05);
        let without = GsaaInput {
            texture: None,
            ..input
        };
        assert_eq!((r.apply)(&input), (r.apply)(&without), "{}", r.id);
    }
}

#[test]
fn godot_reads_the_shading_normal_alone() {
    let g = rule("gsaa-godot");
    // S_n = 0.1 with no geometric turn (a bumpy map on the plane): alpha + 0.05.
    let input = GsaaInput {
        alpha: 0.3,
        texture: None,
        dndx2: 0.0,
        dndy2: 0.0,
        s_n: 0.1,
    };
    assert!(close((g.apply)(&input), 0.35, 1e-6));
    // A geometric turn that the shading normal does not see adds nothing.
    let input = GsaaInput {
        s_n: 0.0,
        dndx2: 0.5,
        dndy2: 0.5,
        ..input
    };
    assert!(close((g.apply)(&input), 0.3, 1e-6));
}

#[test]
fn the_family_form() {
    // Under the caps it is the engines' form: filament is c = 0.3, tokuyoshi19 0.5.
    assert!(close(widened(0.3, 0.3, 0.1), 0.34641, 1e-5));
    assert!(close(widened(0.3, 0.5, 0.1), 0.37417, 1e-5));
    let s = 0.1;
    let t21 = (rule("gsaa-tokuyoshi21").apply)(&plain(0.3, s));
    assert!(close(widened(0.3, tokuyoshi21::SIGMA2, s), t21, 1e-6));
    // No clamp: it passes 1.
    assert!(close(widened(0.9, 1.0, 1.0), 1.81f32.sqrt(), 1e-6));
    // c = 0 or S = 0 leaves alpha; the floor holds; a negative sum gives the floor.
    assert_eq!(widened(0.3, 0.0, 5.0), 0.3);
    assert_eq!(widened(0.3, 2.0, 0.0), 0.3);
    assert_eq!(widened(0.0, 0.0, 0.0), crate::lobes::ggx::ALPHA_MIN);
    assert_eq!(widened(0.01, -1.0, 1.0), crate::lobes::ggx::ALPHA_MIN);
}

#[test]
fn fit_coefficient_finds_a_known_minimiser() {
    let calls = Cell::new(0usize);
    let target = 0.37f32;
    let (c, e) = fit_coefficient(|c| {
        calls.set(calls.get() + 1);
        (f64::from(c).log2() - f64::from(target).log2()).powi(2)
    });
    assert!(((c - target) / target).abs() < 1e-3, "c* = {c}");
    assert!(e < 1e-6, "err {e}");
    // 58 grid values, then about 19 golden-section ones.
    assert!(
        (58..100).contains(&calls.get()),
        "{} evaluations",
        calls.get()
    );
    // A minimiser between grid points, on a quadratic in c.
    let (c, _) = fit_coefficient(|c| (f64::from(c) - 1.3).powi(2));
    assert!(((c - 1.3) / 1.3).abs() < 1e-3, "c* = {c}");
    // Off the grid's low end and in the [0, 2^-12] bracket.
    let small = 1e-4f64;
    let (c, _) = fit_coefficient(|c| (f64::from(c) - small).powi(2));
    assert!(((f64::from(c) - small) / small).abs() < 1e-2, "c* = {c}");
    // The best is c = 0 (a rule of this form should add nothing).
    let (c, e) = fit_coefficient(f64::from);
    assert!(c < 1e-6 && e < 1e-6, "c* = {c}");
    // The grid's end bounds it.
    let (c, _) = fit_coefficient(|c| -f64::from(c));
    assert!(close(c, 4.0, 1e-3), "c* = {c}");
    // NaN reads as +infinity: the minimiser is found among the finite values.
    let (c, _) = fit_coefficient(|c| {
        if c < 0.1 {
            f64::NAN
        } else {
            (f64::from(c) - 0.45).powi(2)
        }
    });
    assert!(((c - 0.45) / 0.45).abs() < 1e-3, "c* = {c}");
}

#[test]
fn ids_are_unique_and_the_list_resolves() {
    let mut ids: Vec<&str> = GSAA_RULES.iter().map(|r| r.id).collect();
    assert_eq!(
        ids,
        [
            "gsaa-filament",
            "gsaa-hdrp",
            "gsaa-hdrp-projected",
            "gsaa-godot",
            "gsaa-unreal",
            "gsaa-tokuyoshi19",
            "gsaa-tokuyoshi21",
        ]
    );
    ids.sort();
    ids.dedup();
    assert_eq!(ids.len(), GSAA_RULES.len());
    for r in GSAA_RULES {
        assert!(r.id.starts_with("gsaa-"), "{}", r.id);
        assert!(std::ptr::eq(gsaa_by_id(r.id).unwrap(), *r));
        assert!(!r.name.is_empty() && !r.source.is_empty() && !r.formula.is_empty());
        assert!(!r.defaults.is_empty(), "{}", r.id);
        // Each engine's rule pairs with its engine's method, the Tokuyoshi rules with fit.
        let pair = crate::methods::gsaa_pairing(r);
        let engine = r.id["gsaa-".len()..].trim_end_matches("-projected");
        if engine.starts_with("tokuyoshi") {
            assert!(r.pairs_with.is_none(), "{}", r.id);
            assert!(
                std::ptr::eq(pair.info, &crate::methods::fit::INFO),
                "{}",
                r.id
            );
        } else {
            assert_eq!(pair.info.id, engine, "{}", r.id);
            assert_eq!(pair.info.rule.map(|i| i.rule), r.pairs_with, "{}", r.id);
        }
    }
    assert!(gsaa_by_id("filament").is_none());
    assert!(gsaa_by_id("gsaa-none").is_none());
    // The defaults are the constants the rules use.
    let value = |id: &str, name: &str| {
        rule(id)
            .defaults
            .iter()
            .find(|p| p.name == name)
            .map(|p| p.value)
    };
    assert_eq!(value("gsaa-filament", "variance"), Some(0.15));
    assert_eq!(value("gsaa-filament", "threshold"), Some(0.2));
    assert_eq!(value("gsaa-hdrp", "screen_space_variance"), Some(0.1));
    assert_eq!(value("gsaa-hdrp", "threshold"), Some(0.2));
    assert_eq!(
        value("gsaa-hdrp", "highest_variance"),
        Some(engine_rules::HDRP_HIGHEST_VARIANCE)
    );
    assert_eq!(value("gsaa-godot", "amount"), Some(0.25));
    assert_eq!(value("gsaa-godot", "limit"), Some(0.18));
    assert_eq!(value("gsaa-unreal", "exponent"), Some(0.333));
    assert_eq!(value("gsaa-tokuyoshi19", "sigma2"), Some(0.25));
    assert_eq!(value("gsaa-tokuyoshi21", "kappa"), Some(0.18));
}

#[test]
fn every_output_is_in_range_over_a_grid() {
    let textures = [
        None,
        Some(TextureRule {
            rule: Rule::Hdrp,
            alpha_mip: 0.2,
            r: 0.7,
        }),
        Some(TextureRule {
            rule: Rule::Hdrp,
            alpha_mip: 1.0,
            r: 0.0,
        }),
        Some(TextureRule {
            rule: Rule::Hdrp,
            alpha_mip: 0.0,
            r: 1.0,
        }),
        Some(TextureRule {
            rule: Rule::Filament,
            alpha_mip: 0.5,
            r: 0.5,
        }),
    ];
    for r in GSAA_RULES {
        for &alpha in &ALPHAS {
            for &dx in &SPREADS {
                for &dy in &SPREADS {
                    for &s_n in &[0.0f32, 0.1, 1e6] {
                        for &texture in &textures {
                            let input = GsaaInput {
                                alpha,
                                texture,
                                dndx2: dx,
                                dndy2: dy,
                                s_n,
                            };
                            let out = (r.apply)(&input);
                            assert!(
                                (crate::lobes::ggx::ALPHA_MIN..=1.0).contains(&out),
                                "{} {input:?}: {out}",
                                r.id
                            );
                        }
                    }
                }
            }
        }
    }
}

#[test]
fn bad_inputs_give_results_in_range() {
    let bad = [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, -3.0, 7.0];
    for r in GSAA_RULES {
        for &x in &bad {
            let inputs = [
                plain(x, 0.1),
                plain(0.3, x),
                GsaaInput {
                    s_n: x,
                    ..plain(0.3, 0.1)
                },
                GsaaInput {
                    texture: Some(TextureRule {
                        rule: Rule::Hdrp,
                        alpha_mip: x,
                        r: x,
                    }),
                    ..plain(0.3, 0.1)
                },
            ];
            for input in inputs {
                let out = (r.apply)(&input);
                assert!(
                    (crate::lobes::ggx::ALPHA_MIN..=1.0).contains(&out),
                    "{} {input:?}: {out}",
                    r.id
                );
            }
        }
    }
}
