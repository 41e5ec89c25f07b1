//! The engines' roughness rules (MATH.md, "The engines' roughness rules"). Each engine
//! stores a linear normal MIP n_A = normalize(R_k n) and a roughness derived from the mean
//! normal's length r = |R_k n| and the texel's own filtered roughness. One function per
//! rule, written from the source it names; `docs/engine-rules.md` quotes the lines.
//!
//! Conventions. `alpha` is the GGX alpha, `p` the perceptual roughness of a roughness map,
//! alpha = p^2 (every engine here shades with alpha = p^2). Most rules use the vMF
//! concentration kappa = r (3 - r^2) / (1 - r^2) (Banerjee et al.), through 1 / kappa.
//! A rule that its source applies to the stored perceptual roughness takes and returns `p`
//! and says so in its name (`filament_perceptual`, `godot_perceptual`); the others take
//! and return alpha. [`Rule::alpha_prime`] gives every rule as alpha -> alpha' with the
//! engine's defaults, floored at [`ALPHA_MIN`] as the shading does.
//!
//! Where a source leaves something open, or does something the model does not, we chose:
//! - r is the project's reduction R_k of the level-0 unit normals. The engines differ:
//!   Filament, HDRP and The Order average normalized level-0 texels over the mip texel's
//!   footprint; EA TextureSets reads the length of its own mip chain of the normal map;
//!   Godot averages decoded texels with z rebuilt from x, y (not
//!   renormalized) over the footprint through a summed-area table; Unreal takes the length
//!   of its own mip chain of the normal map, built with a blur (MipSharpening -3.5, kernel
//!   6, also on the top mip) and a renormalized top mip.
//! - r >= 1 (or r NaN) adds nothing: kappa is infinite. Filament's tool adds 0 there too
//!   (its variance stays 0); The Order's listing sets kappa = 10000, which adds 1e-4 to
//!   the squared roughness of every texel whose footprint is flat (Filament's tool did
//!   the same, 2e-4, until May 2019); we leave that out so that a flat footprint keeps its
//!   roughness exactly (the size of the difference is [`SOURCE_KAPPA_AT_UNIT_LENGTH`]
//!   away, should a comparison need it).
//! - r <= 0 is the limit r -> 0: kappa = 0, 1 / kappa infinite.
//! - Every result is clamped to [0, 1], what a UNORM roughness map stores: Filament,
//!   The Order, EA TextureSets and Godot do not clamp in the formula (their r -> 0 limit is
//!   unbounded, or up to sqrt(1 + 0.2^2) for Filament and sqrt(1 + 0.4^2) for Godot) and
//!   rely on the texture's encoding;
//!   HDRP saturates in the shader; Unreal's rule stays in [0, 1] by itself.
//! - Inputs outside [0, 1] are clamped, NaN roughness reads as 0, NaN r as 1.
//!
//! The file runs past 600 lines because its unit tests (the hand-computed values, the
//! limits and the monotonicity in r) live in it, next to the rules they check.

/// Smallest GGX alpha the shading uses (MATH.md; Filament's minimum, 0.045^2 = 0.002025 on
/// desktop, rounded as MATH.md states it).
pub const ALPHA_MIN: f32 = 0.002;

/// The kappa that The Order's listing (and Filament's roughness-prefilter before May 2019)
/// uses where r >= 1 (our rules use an infinite kappa there; see the module notes).
pub const SOURCE_KAPPA_AT_UNIT_LENGTH: f32 = 10000.0;

/// Filament's roughness-prefilter caps the added squared perceptual roughness at
/// `FILAMENT_THRESHOLD^2` (`normalFiltering(roughness, variance, 0.2f)`).
pub const FILAMENT_THRESHOLD: f32 = 0.2;

/// HDRP's default threshold (Lit.shader `_SpecularAAThreshold` = 0.2; StackLit.shader's
/// `_SpecularAntiAliasingThreshold` = 0.2 where texture normal filtering was wired in).
pub const HDRP_THRESHOLD: f32 = 0.2;

/// HDRP's importer cap on the stored variance (NormalMapFilteringTexturePostprocessor.cs
/// `highestVarianceAllowed`, CommonMaterial.hlsl `NORMALMAP_HIGHEST_VARIANCE`).
pub const HDRP_HIGHEST_VARIANCE: f32 = 0.03125;

/// Godot's cap on the added squared perceptual roughness is `GODOT_THRESHOLD^2`.
pub const GODOT_THRESHOLD: f32 = 0.4;

/// Unreal's `CompositePower` default (UTexture constructor).
pub const UNREAL_COMPOSITE_POWER: f32 = 1.0;

/// Unreal subtracts this from the Toksvig variance before scaling it.
pub const UNREAL_VARIANCE_BIAS: f32 = 0.00004;

/// Clamp to [0, 1], NaN to 0.
fn unit(x: f32) -> f64 {
    if x.is_nan() {
        0.0
    } else {
        f64::from(x.clamp(0.0, 1.0))
    }
}

/// The mean normal's length, clamped to [0, 1], NaN to 1 (adds nothing).
fn length(r: f32) -> f64 {
    if r.is_nan() {
        1.0
    } else {
        f64::from(r.clamp(0.0, 1.0))
    }
}

/// 1 / kappa in f64: 0 at r >= 1, +infinity at r <= 0.
fn inv_kappa(r: f32) -> f64 {
    let r = length(r);
    if r >= 1.0 {
        0.0
    } else if r <= 0.0 {
        f64::INFINITY
    } else {
        // (1 - r)(1 + r) keeps the digits of 1 - r^2 as r -> 1.
        (1.0 - r) * (1.0 + r) / (r * (3.0 - r * r))
    }
}

/// sqrt of a squared roughness, clamped to [0, 1] first (x may be +infinity).
fn sqrt_unit(x: f64) -> f32 {
    x.clamp(0.0, 1.0).sqrt() as f32
}

/// kappa = r (3 - r^2) / (1 - r^2) (Banerjee et al. 2005) from the mean normal's length:
/// +infinity for r >= 1 (and NaN), 0 for r <= 0.
pub fn kappa_from_length(r: f32) -> f32 {
    let r = length(r);
    if r >= 1.0 {
        f32::INFINITY
    } else if r <= 0.0 {
        0.0
    } else {
        (r * (3.0 - r * r) / ((1.0 - r) * (1.0 + r))) as f32
    }
}

/// 1 / kappa = (1 - r^2) / (r (3 - r^2)), the form every rule uses: 0 for r >= 1 (and
/// NaN), +infinity for r <= 0.
pub fn inv_kappa_from_length(r: f32) -> f32 {
    inv_kappa(r) as f32
}

/// GGX alpha of a perceptual roughness: max(p^2, 0.002) (MATH.md), p clamped to [0, 1].
pub fn alpha_from_roughness(p: f32) -> f32 {
    let p = unit(p);
    ((p * p) as f32).max(ALPHA_MIN)
}

/// Filament, as its tool computes it since May 2019: variance = 0.25 / kappa (0 where
/// r >= 1), p'^2 = p^2 + min(2 variance, 0.2^2) on the roughness map's value, which
/// Filament materials read as perceptual roughness. google/filament
/// `tools/roughness-prefilter/src/main.cpp` at 28fc69f: `normalFiltering`, lines 193-195
/// (`std::sqrt(roughness * roughness + std::min(2.0f * variance, threshold * threshold))`),
/// and `solveVMF`, lines 216-229 (kappa at 221, `variance = 0.25f / kappa` at 222,
/// `normalFiltering(roughness, variance, 0.2f)` at 229); the rule of commit 841f76f.
/// Level 0 is copied unchanged (`prefilter<true>`). The added term is HDRP's (2 v =
/// 1 / (2 kappa), capped at 0.2^2), on p^2 instead of alpha^2. From August 2018 to
/// February 2019 the tool computed p'^2 = p^2 + 2 / kappa (docs/engine-rules.md).
pub fn filament_perceptual(p: f32, r: f32) -> f32 {
    let p = unit(p);
    let t = f64::from(FILAMENT_THRESHOLD);
    sqrt_unit(p * p + (2.0 * 0.25 * inv_kappa(r)).min(t * t))
}

/// MATH.md's reading of Filament's rule, on alpha: alpha'^2 = alpha^2 + 2 / kappa (Karis
/// 2018, "Normal map filtering using vMF (part 3)": alpha ~ sqrt(2 / kappa), which the
/// tool's comment cites). Not what the tool computes (it adds min(1 / (2 kappa), 0.2^2)
/// to p^2, see [`filament_perceptual`]; until 2019 it added 2 / kappa to p^2); kept so the
/// readings can be compared.
pub fn karis(alpha: f32, r: f32) -> f32 {
    let a = unit(alpha);
    sqrt_unit(a * a + 2.0 * inv_kappa(r))
}

/// Neubelt & Pettineo 2013 (The Order: 1886 course notes, `ComputeRoughness` listing:
/// `sqrt(roughness * roughness + (1.0f / kappa))` with roughness the GGX alpha) and EA
/// TextureSets: alpha'^2 = alpha^2 + 1 / kappa. electronicarts/texturesets
/// `Source/TextureSetsStandardModules/Private/PBRSurface/TextureOperatorNormalToRoughness.cpp`
/// lines 95-102 (commit edaad82, branch dev): `Pow(Pow(Roughness, 4) + kappa, 0.25f)` with
/// `kappa` holding 1 / kappa and Roughness perceptual, the same rule; mips > 0 only.
pub fn neubelt(alpha: f32, r: f32) -> f32 {
    let a = unit(alpha);
    sqrt_unit(a * a + inv_kappa(r))
}

/// Unity HDRP: variance v = 1 / (4 kappa), stored capped at [`HDRP_HIGHEST_VARIANCE`] by
/// the importer; the shader's `NormalFiltering` gives alpha'^2 = saturate(alpha^2 +
/// min(2 v, threshold^2)). Unity-Technologies/Graphics
/// `com.unity.render-pipelines.high-definition/Editor/AssetProcessors/NormalMapFilteringTexturePostprocessor.cs`
/// lines 106, 138-144, 179 (HDRP 17.1.0) and
/// `com.unity.render-pipelines.core/ShaderLibrary/CommonMaterial.hlsl` lines 175-190
/// (core 12.1.6). `threshold` is the material's (clamped to [0, 1], HDRP's slider range);
/// [`HDRP_THRESHOLD`] is the default.
pub fn hdrp(alpha: f32, r: f32, threshold: f32) -> f32 {
    let a = unit(alpha);
    let t = unit(threshold);
    let v = (0.25 * inv_kappa(r)).min(f64::from(HDRP_HIGHEST_VARIANCE));
    sqrt_unit(a * a + (2.0 * v).min(t * t))
}

/// Godot, on perceptual roughness: variance = 0.25 / kappa, p'^2 = p^2 + min(3 variance,
/// 0.4^2). godotengine/godot `core/io/image.cpp`, `Image::generate_mipmap_roughness`
/// (lines 2093-2101 in the 4.x tree of November 2025). Mips > 0 only.
pub fn godot_perceptual(p: f32, r: f32) -> f32 {
    let p = unit(p);
    let t = f64::from(GODOT_THRESHOLD);
    sqrt_unit(p * p + (0.75 * inv_kappa(r)).min(t * t))
}

/// Unreal's composite roughness (Toksvig on the Blinn-Phong power):
/// V = max(0, (1 - r) / r - 0.00004) * CompositePower, power = 2 / alpha^2 - 2,
/// power' = power / (1 + V power), alpha'^2 = 2 / (power' + 2), computed as Unreal does
/// without the division:
/// alpha'^2 = (alpha^2 + 2 V (1 - alpha^2)) / (1 + 2 V (1 - alpha^2)).
/// `Engine/Source/Developer/TextureCompressor/Private/TextureCompressorModule.cpp`,
/// `ApplyCompositeTexture` / `CompositeNormalLengthToRoughness` (read in public copies; see
/// docs/engine-rules.md). Unreal works on perceptual roughness R (a = R^2, a2 = a^2); the
/// rule depends on alpha only, so it is written on alpha. `composite_power` below 0 reads
/// as 0 (no change), NaN as the default 1.
pub fn unreal(alpha: f32, r: f32, composite_power: f32) -> f32 {
    let a = unit(alpha);
    let power = if composite_power.is_nan() {
        f64::from(UNREAL_COMPOSITE_POWER)
    } else {
        f64::from(composite_power.max(0.0))
    };
    let r = length(r);
    let v = if r <= 0.0 {
        f64::INFINITY
    } else {
        (1.0 - r) / r - f64::from(UNREAL_VARIANCE_BIAS)
    };
    if v <= 0.0 || power == 0.0 {
        return a as f32;
    }
    let v = v * power;
    let a2 = a * a;
    if !v.is_finite() {
        // The limit V -> infinity: alpha'^2 -> 1 for any alpha.
        return 1.0;
    }
    let c = 2.0 * v * (1.0 - a2);
    sqrt_unit((a2 + c) / (1.0 + c))
}

/// The rules, by the ids MATH.md uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Rule {
    Filament,
    Neubelt,
    Hdrp,
    Godot,
    Unreal,
}

/// The roughness a rule's source adds its term to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Space {
    /// The GGX alpha.
    Alpha,
    /// The perceptual roughness p of the map (alpha = p^2).
    Perceptual,
}

/// A constant of a rule, with the engine's default.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Param {
    pub name: &'static str,
    pub value: f32,
    pub what: &'static str,
}

/// One rule: its source and the engine's defaults, declared by its method's file (whose
/// id and name are the rule's).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RuleInfo {
    pub rule: Rule,
    /// Repository, file and lines (docs/engine-rules.md quotes them).
    pub source: &'static str,
    pub space: Space,
    /// The rule, as its source computes it.
    pub formula: &'static str,
    pub defaults: &'static [Param],
}

impl Rule {
    /// alpha' from the texel's filtered alpha and r = |R_k n|, with the engine's defaults,
    /// in [ALPHA_MIN, 1]. Perceptual rules go through p = sqrt(alpha) and back.
    pub fn alpha_prime(self, alpha: f32, r: f32) -> f32 {
        let alpha = unit(alpha) as f32;
        let out = match self {
            Rule::Filament => filament_perceptual(alpha.sqrt(), r).powi(2),
            Rule::Neubelt => neubelt(alpha, r),
            Rule::Hdrp => hdrp(alpha, r, HDRP_THRESHOLD),
            Rule::Godot => godot_perceptual(alpha.sqrt(), r).powi(2),
            Rule::Unreal => unreal(alpha, r, UNREAL_COMPOSITE_POWER),
        };
        out.clamp(ALPHA_MIN, 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The five rules, for the tests of their formulas.
    const ALL: [Rule; 5] = [
        Rule::Filament,
        Rule::Neubelt,
        Rule::Hdrp,
        Rule::Godot,
        Rule::Unreal,
    ];

    /// Relative closeness; the rules run in f64 and return f32, so 1e-6 is a few f32 ulps.
    fn close(a: f32, b: f32, rel: f32) -> bool {
        (a - b).abs() <= rel * a.abs().max(b.abs()).max(1e-12)
    }

    #[test]
    fn kappa_known_values_and_guards() {
        // r = 0.5: 0.5 (3 - 0.25) / (1 - 0.25) = 1.375 / 0.75 = 11/6.
        assert!(close(kappa_from_length(0.5), 11.0 / 6.0, 1e-6));
        // r = 0.8: 0.8 * 2.36 / 0.36 = 1.888 / 0.36 = 5.24444...
        assert!(close(kappa_from_length(0.8), 1.888 / 0.36, 1e-6));
        // r -> 0: kappa = 3r (1 - r^2/3) / (1 - r^2) = 3.000002e-3 at r = 1e-3.
        assert!(close(kappa_from_length(1e-3), 3.000002e-3, 1e-6));
        // r -> 1: kappa (1 - r) = r (3 - r^2) / (1 + r) -> 1; 1.00005 at r = 0.9999.
        let r = 0.9999f32;
        assert!(close(kappa_from_length(r) * (1.0 - r), 1.00005, 1e-3));
        assert_eq!(kappa_from_length(1.0), f32::INFINITY);
        assert_eq!(kappa_from_length(1.5), f32::INFINITY);
        assert_eq!(kappa_from_length(f32::NAN), f32::INFINITY);
        assert_eq!(kappa_from_length(0.0), 0.0);
        assert_eq!(kappa_from_length(-2.0), 0.0);
        assert_eq!(inv_kappa_from_length(1.0), 0.0);
        assert_eq!(inv_kappa_from_length(0.0), f32::INFINITY);
        for i in 1..100 {
            let r = i as f32 / 100.0;
            let p = kappa_from_length(r) * inv_kappa_from_length(r);
            assert!(close(p, 1.0, 1e-6), "r {r}: kappa / kappa = {p}");
        }
    }

    #[test]
    fn alpha_from_roughness_squares_and_floors() {
        assert_eq!(alpha_from_roughness(0.5), 0.25);
        assert_eq!(alpha_from_roughness(1.0), 1.0);
        assert_eq!(alpha_from_roughness(2.0), 1.0);
        // 0.04^2 = 0.0016 is under the floor; 0.045^2 = 0.002025 is above it.
        assert_eq!(alpha_from_roughness(0.04), ALPHA_MIN);
        assert!(close(alpha_from_roughness(0.045), 0.002025, 1e-6));
        assert_eq!(alpha_from_roughness(0.0), ALPHA_MIN);
        assert_eq!(alpha_from_roughness(-1.0), ALPHA_MIN);
        assert_eq!(alpha_from_roughness(f32::NAN), ALPHA_MIN);
    }

    // Known values, by hand from the formulas. At r = 0.9: kappa = 0.9 * 2.19 / 0.19 =
    // 10.373684, 1/kappa = 0.19 / 1.971 = 0.0963978. At r = 0.95: 1/kappa = 0.0975 /
    // 1.992625 = 0.0489304. p = 0.5, alpha = 0.25, alpha^2 = 0.0625 throughout.

    #[test]
    fn filament_known_value() {
        // r = 0.9: variance = 0.25 / kappa = 0.0240994, 2 variance = 0.0481989 > 0.2^2, so
        // the threshold binds: p'^2 = 0.25 + 0.04 = 0.29, p' = 0.5385165.
        assert!(close(filament_perceptual(0.5, 0.9), 0.5385165, 1e-6));
        assert!(close(Rule::Filament.alpha_prime(0.25, 0.9), 0.29, 1e-6));
        // r = 0.95: 2 variance = 0.0489304 / 2 = 0.0244652 < 0.04: p'^2 = 0.2744652,
        // p' = 0.5238943.
        assert!(close(filament_perceptual(0.5, 0.95), 0.5238943, 1e-6));
        // The threshold binds from kappa = 12.5 down, r below 0.917384.
        // (kappa = 12.4876 at r = 0.9173, 12.5172 at r = 0.9175: p' = 0.5384654 there.)
        assert_eq!(
            filament_perceptual(0.5, 0.9173),
            filament_perceptual(0.5, 0.3)
        );
        assert!(close(filament_perceptual(0.5, 0.9175), 0.5384654, 1e-6));
        // Far from the 2018 rule, p'^2 = p^2 + 2 / kappa = 0.4427955 (p' = 0.6654288).
        assert!(filament_perceptual(0.5, 0.9) < 0.6654288 - 0.1);
        // MATH.md's reading on alpha: alpha'^2 = 0.0625 + 0.1927955 = 0.2552955.
        assert!(close(karis(0.25, 0.9), 0.5052678, 1e-6));
    }

    #[test]
    fn neubelt_known_value() {
        // alpha'^2 = 0.0625 + 0.0963978 = 0.1588978, alpha' = 0.3986198.
        assert!(close(neubelt(0.25, 0.9), 0.3986198, 1e-6));
        assert!(close(Rule::Neubelt.alpha_prime(0.25, 0.9), 0.3986198, 1e-6));
    }

    #[test]
    fn hdrp_known_values_threshold_and_cap() {
        // r = 0.95: v = 0.0489304 / 4 = 0.0122326 (under the cap), 2v = 0.0244652 < 0.2^2:
        // alpha'^2 = 0.0869652, alpha' = 0.2948987.
        assert!(close(hdrp(0.25, 0.95, HDRP_THRESHOLD), 0.2948987, 1e-6));
        // r = 0.5: v = 0.5454545 / 4 = 0.1363636, capped to 0.03125; 2v = 0.0625 > 0.04,
        // so the threshold binds: alpha'^2 = 0.1025, alpha' = 0.3201562.
        assert!(close(hdrp(0.25, 0.5, HDRP_THRESHOLD), 0.3201562, 1e-6));
        // With t = 0.25 the importer's cap binds instead (0.25^2 = 2 * 0.03125): 0.125.
        assert!(close(hdrp(0.25, 0.5, 0.25), 0.125f32.sqrt(), 1e-6));
        // The importer's comment puts the cap at r = 0.8695 (v = 0.03125 at r = 0.869543):
        // below it the stored variance is flat, so alpha' no longer grows with 1 - r.
        assert_eq!(hdrp(0.25, 0.86, 0.25), hdrp(0.25, 0.3, 0.25));
        assert!(hdrp(0.25, 0.88, 0.25) < hdrp(0.25, 0.86, 0.25));
        // A zero threshold turns the rule off.
        assert!(close(hdrp(0.25, 0.5, 0.0), 0.25, 1e-6));
        // saturate: alpha = 1 stays 1.
        assert_eq!(hdrp(1.0, 0.1, 1.0), 1.0);
    }

    #[test]
    fn godot_known_values_and_clamp() {
        // r = 0.9: 0.75 / kappa = 0.0722983 < 0.16: p'^2 = 0.3222983, p' = 0.5677132.
        assert!(close(godot_perceptual(0.5, 0.9), 0.5677132, 1e-6));
        assert!(close(Rule::Godot.alpha_prime(0.25, 0.9), 0.3222983, 1e-6));
        // r = 0.5: 0.75 * 0.5454545 = 0.4090909, clamped to 0.16: p'^2 = 0.41.
        assert!(close(Rule::Godot.alpha_prime(0.25, 0.5), 0.41, 1e-6));
    }

    #[test]
    fn unreal_known_value_and_blinn_phong_form() {
        // r = 0.9: V = 0.1 / 0.9 - 0.00004 = 0.1110711; c = 2 V (1 - 0.0625) = 0.2082583;
        // alpha'^2 = (0.0625 + c) / (1 + c) = 0.2240898, alpha' = 0.4733812.
        assert!(close(unreal(0.25, 0.9, 1.0), 0.4733812, 1e-6));
        // MATH.md's statement: power = 2 / alpha^2 - 2, power' = power / (1 + V power),
        // alpha'^2 = 2 / (power' + 2), with Unreal's bias in V and CompositePower on it.
        for &(alpha, r, cp) in &[
            (0.25f64, 0.9f64, 1.0f64),
            (0.05, 0.97, 1.0),
            (0.6, 0.7, 2.0),
        ] {
            let v = ((1.0 - r) / r - 0.00004) * cp;
            let power = 2.0 / (alpha * alpha) - 2.0;
            let power = power / (1.0 + v * power);
            let want = (2.0 / (power + 2.0)).sqrt() as f32;
            let got = unreal(alpha as f32, r as f32, cp as f32);
            assert!(
                close(got, want, 1e-5),
                "alpha {alpha} r {r}: {got} vs {want}"
            );
        }
        // Under the bias (1 - r) / r <= 0.00004 nothing changes; power 0 turns it off.
        assert_eq!(unreal(0.25, 0.99997, 1.0), 0.25);
        assert_eq!(unreal(0.25, 0.5, 0.0), 0.25);
        // Doubling CompositePower is doubling V.
        let v = (0.2f32 / 0.8 - 0.00004) * 2.0;
        let r2 = 1.0 / (1.0 + v + 0.00004);
        assert!(close(unreal(0.3, 0.8, 2.0), unreal(0.3, r2, 1.0), 1e-5));
    }

    #[test]
    fn filament_is_hdrp_on_the_perceptual_roughness() {
        // Both add min(2 * 0.25 / kappa, 0.2^2): Filament to p^2, HDRP to alpha^2 (HDRP's
        // stored cap 0.03125 = 0.0625 / 2 never binds under its default threshold 0.2).
        for i in 0..=100 {
            let r = i as f32 / 100.0;
            for &p in &[0.0f32, 0.1, 0.5, 0.9] {
                let f = filament_perceptual(p, r);
                let h = hdrp(p, r, HDRP_THRESHOLD);
                assert!(close(f, h, 1e-6), "p {p} r {r}: {f} vs {h}");
            }
        }
    }

    #[test]
    fn the_constants_differ_as_read() {
        // Where no cap binds, the added alpha^2 is 2/kappa (Karis), 1/kappa (Neubelt) and
        // 1/(2 kappa) (HDRP): 4 : 2 : 1. r = 0.95 keeps HDRP under its threshold.
        let a2 = 0.0625f32;
        let karis_add = karis(0.25, 0.95).powi(2) - a2;
        let neubelt_add = neubelt(0.25, 0.95).powi(2) - a2;
        let hdrp_add = hdrp(0.25, 0.95, HDRP_THRESHOLD).powi(2) - a2;
        assert!(close(karis_add, 2.0 * neubelt_add, 1e-5));
        assert!(close(neubelt_add, 2.0 * hdrp_add, 1e-5));
        assert!(close(neubelt_add, 0.0489304, 1e-5));
    }

    #[test]
    fn unit_length_leaves_every_rule_unchanged() {
        for rule in ALL {
            for &alpha in &[ALPHA_MIN, 0.01, 0.1, 0.25, 0.5, 0.9, 1.0] {
                let out = rule.alpha_prime(alpha, 1.0);
                assert!(close(out, alpha, 1e-6), "{rule:?} alpha {alpha}: {out}");
                // r > 1 (a mean of non-unit normals) reads as 1.
                assert!(close(rule.alpha_prime(alpha, 1.2), alpha, 1e-6));
            }
        }
        assert_eq!(filament_perceptual(0.3, 1.0), 0.3);
        assert_eq!(godot_perceptual(0.3, 1.0), 0.3);
        assert_eq!(neubelt(0.3, 1.0), 0.3);
        assert_eq!(hdrp(0.3, 1.0, 0.2), 0.3);
        assert_eq!(unreal(0.3, 1.0, 1.0), 0.3);
    }

    #[test]
    fn zero_length_limits_with_each_clamp() {
        for &r in &[0.0f32, 1e-7, -1.0] {
            // Unbounded in the formula, clamped to 1 as a UNORM map stores it.
            assert_eq!(Rule::Neubelt.alpha_prime(0.25, r), 1.0);
            // 0.2^2 on p^2: 0.25 + 0.04.
            assert!(close(Rule::Filament.alpha_prime(0.25, r), 0.29, 1e-6));
            // V -> infinity: alpha'^2 -> 1.
            assert!(close(Rule::Unreal.alpha_prime(0.25, r), 1.0, 1e-5));
            // The threshold: alpha'^2 = 0.0625 + 0.2^2.
            assert!(close(
                Rule::Hdrp.alpha_prime(0.25, r),
                0.1025f32.sqrt(),
                1e-6
            ));
            // 0.4^2 on p^2: 0.25 + 0.16.
            assert!(close(Rule::Godot.alpha_prime(0.25, r), 0.41, 1e-6));
        }
        // Godot's cap can pass 1 (p = 0.95: 0.9025 + 0.16), and Filament's (p = 0.99:
        // 0.9801 + 0.04); the stored value saturates.
        assert_eq!(godot_perceptual(0.95, 0.0), 1.0);
        assert_eq!(filament_perceptual(0.99, 0.0), 1.0);
    }

    #[test]
    fn every_rule_widens_and_is_monotone_in_length() {
        for rule in ALL {
            for &alpha in &[ALPHA_MIN, 0.05, 0.25, 0.6, 1.0] {
                let mut prev = f32::INFINITY;
                for i in 0..=1000 {
                    let r = i as f32 / 1000.0;
                    let out = rule.alpha_prime(alpha, r);
                    assert!((ALPHA_MIN..=1.0).contains(&out), "{rule:?}: {out}");
                    assert!(
                        out >= alpha * (1.0 - 1e-6),
                        "{rule:?} narrowed: {alpha} -> {out}"
                    );
                    assert!(
                        out <= prev * (1.0 + 1e-6),
                        "{rule:?} alpha {alpha} r {r}: {out} > {prev}"
                    );
                    prev = out;
                }
            }
        }
    }

    #[test]
    fn bad_inputs_give_finite_results() {
        let bad = [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, -3.0, 7.0, 0.0];
        for rule in ALL {
            for &a in &bad {
                for &r in &bad {
                    let out = rule.alpha_prime(a, r);
                    assert!(
                        out.is_finite() && (ALPHA_MIN..=1.0).contains(&out),
                        "{rule:?}"
                    );
                }
            }
        }
        for &x in &bad {
            assert!(unreal(0.3, 0.5, x).is_finite());
            assert!(hdrp(0.3, 0.5, x).is_finite());
        }
        // NaN length reads as 1 (adds nothing); NaN roughness as 0 (then the floor).
        assert!(close(Rule::Neubelt.alpha_prime(0.25, f32::NAN), 0.25, 1e-6));
        assert_eq!(Rule::Neubelt.alpha_prime(f32::NAN, 1.0), ALPHA_MIN);
    }

    #[test]
    fn the_list_of_rules() {
        // Declared by the methods' own files, in METHODS' order.
        let rules: Vec<_> = crate::methods::engine_rules().collect();
        let ids: Vec<&str> = rules.iter().map(|(m, _)| m.id).collect();
        assert_eq!(ids, ["filament", "neubelt", "hdrp", "godot", "unreal"]);
        assert_eq!(rules.iter().map(|(_, r)| r.rule).collect::<Vec<_>>(), ALL);
        for (_, r) in &rules {
            assert!(!r.source.is_empty() && !r.defaults.is_empty());
        }
        assert!(!rules.iter().any(|(m, _)| m.id == "toksvig"));
        let info = |rule: Rule| rules.iter().find(|(_, r)| r.rule == rule).unwrap().1;
        let value = |rule: Rule, name: &str| {
            info(rule)
                .defaults
                .iter()
                .find(|p| p.name == name)
                .map(|p| p.value)
        };
        assert_eq!(value(Rule::Hdrp, "threshold"), Some(0.2));
        assert_eq!(value(Rule::Hdrp, "highest_variance"), Some(0.03125));
        assert_eq!(value(Rule::Godot, "threshold"), Some(0.4));
        assert_eq!(value(Rule::Unreal, "composite_power"), Some(1.0));
        assert_eq!(value(Rule::Filament, "threshold"), Some(0.2));
        assert_eq!(value(Rule::Neubelt, "kappa_at_unit_length"), Some(10000.0));
        assert_eq!(info(Rule::Filament).space, Space::Perceptual);
        assert_eq!(info(Rule::Neubelt).space, Space::Alpha);
    }
}
