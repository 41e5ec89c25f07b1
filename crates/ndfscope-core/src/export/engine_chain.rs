//! The pair of mip chains an engine loads for a normal map and its roughness (MATH.md,
//! "The engines' roughness rules"): at every level k down to 1x1 the linear normal MIP
//! n_A = normalize(R_k n) and the rule's roughness r'_A from r = |R_k n| and the
//! roughness map's own R_k. Only R_k of (n, p) is computed, one pyramid of four channels;
//! the rules are the pure functions of [`crate::rules::engine_rules`].
//!
//! Choices, where the engines leave them open or differ:
//! - The roughness map holds perceptual roughness p (alpha = p^2); its level k is R_k p,
//!   the box mip an importer makes of it. A constant roughness is the same at every level.
//! - The stored roughness is perceptual, p' = sqrt(alpha'), each rule computed in the
//!   space its source uses (`filament_perceptual`, `godot_perceptual` on p; the others on
//!   alpha = p^2), without the shading's floor [`crate::rules::engine_rules::ALPHA_MIN`]: a map
//!   stores what its rule computes, the shader floors it.
//! - `none` stores R_k p unchanged: the plain mip chain, the baseline every rule widens.
//! - `fit` is no formula of (p, r): it stores sqrt(alpha') of the `fit` method on the mean
//!   normal (`--fit-axis 0`), per texel the GGX alpha' at n_A closest in L2 to the
//!   footprint's exact lobe, each texel of level 0 with its own roughness: the floor of
//!   every roughness map over the linear normal MIP, ready for the engine. alpha' is at
//!   least the shading's floor 0.002 (p' >= 0.045); level 0 stores p as the rules do. It
//!   takes a bake of every level (progress is reported).
//! - Where R_k n is zero (opposite normals cancelling) n_A is +z, r = 0.

use crate::export::texture::{Format, MipChain};
use crate::map::{NormalMap, RoughnessMap};
use crate::methods::{self, Baked, Base, MethodSettings, Roughness};
use crate::planes::Planes;
use crate::pyramid;
use crate::rules::engine_rules::{self, Rule};

/// The rule of a chain: an engine's, `None` (the roughness only filtered by R_k), or
/// `Fit` (the `fit` method's alpha' on the mean normal; see the module notes).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ChainRule {
    None,
    Engine(Rule),
    Fit,
}

impl ChainRule {
    /// `none`, the ids of the methods that declare an engine's rule
    /// ([`methods::engine_rules`]), and the `fit` method's.
    pub fn ids() -> Vec<&'static str> {
        std::iter::once("none")
            .chain(methods::engine_rules().map(|(m, _)| m.id))
            .chain(std::iter::once(methods::fit::INFO.id))
            .collect()
    }

    pub fn from_id(id: &str) -> Option<ChainRule> {
        match id {
            "none" => Some(ChainRule::None),
            _ if id == methods::fit::INFO.id => Some(ChainRule::Fit),
            _ => methods::engine_rules()
                .find(|(m, _)| m.id == id)
                .map(|(_, r)| ChainRule::Engine(r.rule)),
        }
    }

    pub fn id(self) -> &'static str {
        match self {
            ChainRule::None => "none",
            ChainRule::Engine(r) => methods::engine_rules()
                .find(|(_, i)| i.rule == r)
                .map(|(m, _)| m.id)
                .expect("every rule is declared by its method"),
            ChainRule::Fit => methods::fit::INFO.id,
        }
    }

    /// The method whose chain this is (None for `none`): its explanation is the rule's.
    pub fn method(self) -> Option<&'static methods::MethodInfo> {
        match self {
            ChainRule::None => None,
            ChainRule::Engine(r) => methods::engine_rules()
                .find(|(_, i)| i.rule == r)
                .map(|(m, _)| m),
            ChainRule::Fit => Some(&methods::fit::INFO),
        }
    }

    /// The stored perceptual roughness p' of a texel whose filtered roughness is `p` and
    /// whose mean normal has length `r`, in [0, 1] (see the module notes). `Fit` is no
    /// such formula: this is p, its level 0; [`engine_levels`] fits the levels above.
    pub fn roughness(self, p: f32, r: f32) -> f32 {
        let p = if p.is_nan() { 0.0 } else { p.clamp(0.0, 1.0) };
        match self {
            ChainRule::None | ChainRule::Fit => p,
            ChainRule::Engine(rule) => match rule {
                Rule::Filament => engine_rules::filament_perceptual(p, r),
                Rule::Godot => engine_rules::godot_perceptual(p, r),
                Rule::Neubelt => engine_rules::neubelt(p * p, r).sqrt(),
                Rule::Hdrp => engine_rules::hdrp(p * p, r, engine_rules::HDRP_THRESHOLD).sqrt(),
                Rule::Unreal => {
                    engine_rules::unreal(p * p, r, engine_rules::UNREAL_COMPOSITE_POWER).sqrt()
                }
            },
        }
    }
}

/// The roughness input: one perceptual roughness everywhere, or a map of the normal
/// map's size (row-major, top row first).
#[derive(Clone, Copy, Debug)]
pub enum RoughnessInput<'a> {
    Constant(f32),
    Map {
        width: usize,
        height: usize,
        texels: &'a [f32],
    },
}

/// One level of the pair: unit normals n_A, the mean normals' lengths r, and p'.
#[derive(Clone, Debug, PartialEq)]
pub struct EngineLevel {
    pub width: usize,
    pub height: usize,
    pub normals: Vec<[f32; 3]>,
    pub lengths: Vec<f32>,
    pub roughness: Vec<f32>,
}

/// Every level of the pair, level 0 first, down to 1x1. `progress(f)` gets the fraction
/// done (only `fit` takes long).
pub fn engine_levels(
    map: &NormalMap,
    roughness: RoughnessInput<'_>,
    rule: ChainRule,
    progress: &(dyn Fn(f32) + Sync),
) -> crate::Result<Vec<EngineLevel>> {
    let (w, h) = (map.width, map.height);
    let rough_at: Box<dyn Fn(usize) -> f32 + Sync> = match roughness {
        RoughnessInput::Constant(p) => {
            if !p.is_finite() || !(0.0..=1.0).contains(&p) {
                return Err(crate::Error::invalid(format!(
                    "roughness {p} is not in [0, 1]"
                )));
            }
            Box::new(move |_| p)
        }
        RoughnessInput::Map {
            width,
            height,
            texels,
        } => {
            if (width, height) != (w, h) || texels.len() != w * h {
                return Err(crate::Error::invalid(format!(
                    "the roughness map is {width}x{height}, the normal map {w}x{h}: they must \
                     be the same size"
                )));
            }
            Box::new(move |i| texels[i])
        }
    };
    let level0 = Planes::from_fn(w, h, 4, |x, y, out| {
        let n = map.at(x, y);
        out[..3].copy_from_slice(&n.to_array());
        out[3] = rough_at(y * w + x);
    });
    let mut levels: Vec<EngineLevel> = pyramid::pyramid(level0)
        .into_iter()
        .map(|p| {
            let n = p.len_texels();
            let mut level = EngineLevel {
                width: p.width,
                height: p.height,
                normals: Vec::with_capacity(n),
                lengths: Vec::with_capacity(n),
                roughness: Vec::with_capacity(n),
            };
            for t in p.data.chunks_exact(4) {
                let m = glam::Vec3::new(t[0], t[1], t[2]);
                let r = m.length();
                let n_a = if r > 0.0 && r.is_finite() {
                    m / r
                } else {
                    glam::Vec3::Z
                };
                let r = if r.is_finite() { r.min(1.0) } else { 0.0 };
                level.normals.push(n_a.to_array());
                level.lengths.push(r);
                level.roughness.push(rule.roughness(t[3], r));
            }
            level
        })
        .collect();
    if rule == ChainRule::Fit && levels.len() > 1 {
        let fitted = fit_levels(map, roughness, levels.len() - 1, progress);
        for (k, level) in levels.iter_mut().enumerate().skip(1) {
            let mut par = [0.0f32; 4];
            for j in 0..level.height {
                for i in 0..level.width {
                    fitted.params(k, i, j, &mut par);
                    level.roughness[j * level.width + i] = par[3].clamp(0.0, 1.0).sqrt();
                }
            }
        }
    }
    progress(1.0);
    Ok(levels)
}

/// The `fit` method on the mean normal, under GGX with this roughness, baked at levels
/// 1..=top.
fn fit_levels(
    map: &NormalMap,
    roughness: RoughnessInput<'_>,
    top: usize,
    progress: &(dyn Fn(f32) + Sync),
) -> Baked {
    let (constant, rough) = match roughness {
        RoughnessInput::Constant(p) => (p, Roughness::Constant(p)),
        RoughnessInput::Map {
            width,
            height,
            texels,
        } => (
            crate::lobes::DEFAULT_ROUGHNESS,
            Roughness::Map(std::sync::Arc::new(RoughnessMap {
                width,
                height,
                texels: texels.to_vec(),
            })),
        ),
    };
    let method = methods::fit::ENTRY.build_for(
        &MethodSettings::with(&methods::fit::FIT_AXIS, 0),
        Base::Ggx {
            roughness: constant,
        },
    );
    Baked::with_roughness(
        method,
        std::sync::Arc::new(map.clone()),
        rough,
        &crate::pyramid::Footprints::new(map.width, map.height),
        1..=top,
        progress,
    )
}

/// The normal chain in `format`, whose channels say what is stored: 4 (x, y, z as
/// (v + 1) / 2 and alpha 1), 3 (x, y, z), 2 (x and y only; the shader rebuilds z, as for
/// BC5). Half floats hold the same (v + 1) / 2, so every format decodes as v = 2 t - 1.
/// `flip_y` writes -y (the DirectX convention).
pub fn normal_chain(levels: &[EngineLevel], format: Format, flip_y: bool) -> MipChain {
    let channels = format.channels();
    assert!(channels >= 2, "normals in {format:?}");
    let sign = if flip_y { -1.0 } else { 1.0 };
    let data: Vec<_> = levels
        .iter()
        .map(|l| {
            let mut v = Vec::with_capacity(l.normals.len() * channels);
            for n in &l.normals {
                let enc = [n[0], sign * n[1], n[2]].map(|c| (c + 1.0) * 0.5);
                v.extend_from_slice(&enc[..channels.min(3)]);
                if channels == 4 {
                    v.push(1.0);
                }
            }
            (l.width, l.height, v)
        })
        .collect();
    MipChain::from_values(format, &data)
}

/// The roughness chain in `format`: one channel holds p'; three are glTF's
/// occlusion-roughness-metallic (R = occlusion 1, G = p', B = metallic 0), four the same
/// and alpha 1.
pub fn roughness_chain(levels: &[EngineLevel], format: Format) -> MipChain {
    let channels = format.channels();
    assert!(channels != 2, "roughness in {format:?}");
    let data: Vec<_> = levels
        .iter()
        .map(|l| {
            let mut v = Vec::with_capacity(l.roughness.len() * channels);
            for &p in &l.roughness {
                match channels {
                    1 => v.push(p),
                    3 => v.extend_from_slice(&[1.0, p, 0.0]),
                    _ => v.extend_from_slice(&[1.0, p, 0.0, 1.0]),
                }
            }
            (l.width, l.height, v)
        })
        .collect();
    MipChain::from_values(format, &data)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    fn map(w: usize, h: usize, f: impl Fn(usize, usize) -> Vec3) -> NormalMap {
        let mut normals = Vec::new();
        for y in 0..h {
            for x in 0..w {
                normals.push(f(x, y));
            }
        }
        NormalMap::from_normals(w, h, normals, "test", "test")
    }

    /// Two normals tilted by +-t about y average to (0, 0, cos t): level 1 of a 2x2 map of
    /// alternating columns has r = cos t exactly (to f32 rounding), and p' is the rule of
    /// (p, cos t); level 0 keeps every rule's p (r = 1).
    #[test]
    fn a_two_normal_footprint() {
        let t = 0.5f32;
        let m = map(2, 2, |x, _| {
            let s = if x == 0 { 1.0 } else { -1.0 };
            Vec3::new(s * t.sin(), 0.0, t.cos())
        });
        for id in ChainRule::ids() {
            let rule = ChainRule::from_id(id).unwrap();
            let levels = engine_levels(&m, RoughnessInput::Constant(0.3), rule, &|_| {}).unwrap();
            assert_eq!(levels.len(), 2);
            for &p in &levels[0].roughness {
                assert!((p - 0.3).abs() < 1e-6, "{id}: {p}");
            }
            let l1 = &levels[1];
            assert!((l1.lengths[0] - t.cos()).abs() < 1e-6);
            let n = l1.normals[0];
            assert!(n[0].abs() < 1e-6 && (n[2] - 1.0).abs() < 1e-6, "{n:?}");
            // fit: no formula; its alpha' widens the two facets' lobe.
            let want = if rule == ChainRule::Fit {
                l1.roughness[0]
            } else {
                rule.roughness(0.3, t.cos())
            };
            assert_eq!(l1.roughness[0], want);
            if rule != ChainRule::None {
                assert!(want > 0.3 + 1e-3, "{id} widens: {want}");
            }
        }
    }

    #[test]
    fn a_roughness_map_is_filtered_and_checked() {
        let m = map(4, 2, |_, _| Vec3::Z);
        let texels: Vec<f32> = (0..8).map(|i| i as f32 / 10.0).collect();
        let input = RoughnessInput::Map {
            width: 4,
            height: 2,
            texels: &texels,
        };
        let levels = engine_levels(&m, input, ChainRule::None, &|_| {}).unwrap();
        // Level 1 (2x1): the 2x2 boxes of (0, .1, .4, .5) and (.2, .3, .6, .7).
        assert!((levels[1].roughness[0] - 0.25).abs() < 1e-6);
        assert!((levels[1].roughness[1] - 0.45).abs() < 1e-6);
        assert!((levels[2].roughness[0] - 0.35).abs() < 1e-6);
        let bad = RoughnessInput::Map {
            width: 2,
            height: 2,
            texels: &texels[..4],
        };
        let e = engine_levels(&m, bad, ChainRule::None, &|_| {}).unwrap_err();
        assert!(e.to_string().contains("same size"), "{e}");
        assert!(
            engine_levels(&m, RoughnessInput::Constant(1.5), ChainRule::None, &|_| {}).is_err()
        );
        assert!(
            engine_levels(
                &m,
                RoughnessInput::Constant(f32::NAN),
                ChainRule::None,
                &|_| {}
            )
            .is_err()
        );
    }

    #[test]
    fn chains_pack_the_channels() {
        let m = map(4, 4, |x, y| Vec3::new(x as f32 - 1.5, y as f32 - 1.5, 3.0));
        let levels =
            engine_levels(&m, RoughnessInput::Constant(0.5), ChainRule::None, &|_| {}).unwrap();
        let orm = roughness_chain(&levels, Format::Rgb8);
        assert_eq!(&orm.levels[0].data[..3], &[255, 128, 0]);
        let orma = roughness_chain(&levels, Format::Rgba8);
        assert_eq!(&orma.levels[0].data[..4], &[255, 128, 0, 255]);
        // Half floats: 1.0 is 0x3C00, 0.5 0x3800, 0 0.
        let orm16 = roughness_chain(&levels, Format::Rgba16f);
        assert_eq!(
            &orm16.levels[0].data[..8],
            &[0x00, 0x3C, 0x00, 0x38, 0, 0, 0x00, 0x3C]
        );
        let n = normal_chain(&levels, Format::Rgba16, false);
        n.validate().unwrap();
        // Alpha 1 in every texel of every level.
        for l in &n.levels {
            for t in l.data.chunks_exact(8) {
                assert_eq!(&t[6..], &[0xFF, 0xFF]);
            }
        }
        let h = normal_chain(&levels, Format::Rgba16f, false);
        h.validate().unwrap();
        // The half and the 16-bit unorm chains hold the same (v + 1) / 2, to half an f16
        // step (2^-12 below 1) plus half a 16-bit step.
        for (a, b) in n.levels[0]
            .data
            .chunks_exact(2)
            .zip(h.levels[0].data.chunks_exact(2))
        {
            let u = u16::from_le_bytes([a[0], a[1]]) as f32 / 65535.0;
            let f = exr::prelude::f16::from_bits(u16::from_le_bytes([b[0], b[1]])).to_f32();
            assert!((u - f).abs() <= 2f32.powi(-12) + 0.5 / 65535.0, "{u} {f}");
        }
        let up = normal_chain(&levels, Format::Rg8, false);
        let down = normal_chain(&levels, Format::Rg8, true);
        // -y: the green bytes of the two conventions add to 255 (+-1 from rounding).
        for (a, b) in up.levels[0]
            .data
            .chunks(2)
            .zip(down.levels[0].data.chunks(2))
        {
            assert_eq!(a[0], b[0]);
            assert!((a[1] as i32 + b[1] as i32 - 255).abs() <= 1);
        }
        // BC5 holds the x and y of the RG chain: level 0 is one 4x4 block, each channel
        // within its span / 14 + 0.5 (texture/bc.rs's bound).
        let bc5 = normal_chain(&levels, Format::Bc5, false);
        let dec = crate::export::texture::bc::decode(&bc5.levels[0].data, 4, 4, 2);
        let rg = &up.levels[0].data;
        assert_eq!(dec.len(), rg.len());
        for c in 0..2 {
            let ch: Vec<f32> = rg.iter().skip(c).step_by(2).map(|&v| v as f32).collect();
            let span = ch.iter().cloned().fold(f32::MIN, f32::max)
                - ch.iter().cloned().fold(f32::MAX, f32::min);
            for (t, &v) in ch.iter().enumerate() {
                assert!((dec[2 * t + c] as f32 - v).abs() <= span / 14.0 + 0.5);
            }
        }
        assert_eq!(roughness_chain(&levels, Format::Bc4).format, Format::Bc4);
    }
}
