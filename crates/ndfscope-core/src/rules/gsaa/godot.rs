//! **Godot's screen-space roughness limiter** (`gsaa-godot`).
//!
//! alpha' = min(1, alpha + min(2 * 0.25 S_n, 0.18)), then alpha' >= 0.002. Godot works on
//! its perceptual roughness p (alpha = p^2) and squares it before adding, so the kernel
//! lands on alpha, not alpha^2. S_n = |n_r - n|^2 + |n_d - n|^2 differentiates the
//! shading normal after the normal map (n at the pixel's centre, n_r, n_d at its right and
//! lower neighbours, as dFdx / dFdy), so it filters the map too.
//!
//! Source: godotengine/godot `servers/rendering/renderer_rd/shaders/forward_clustered/
//! scene_forward_clustered.glsl` (`roughness2 = roughness * roughness`, `variance =
//! roughness_limiter_amount * (dot(dndu, dndu) + dot(dndv, dndv))` of `normal`,
//! `kernelRoughness2 = min(2.0 * variance, roughness_limiter_limit)`, `roughness =
//! sqrt(min(1.0, roughness2 + kernelRoughness2))`) and `rendering_server.cpp`'s project
//! settings (`rendering/anti_aliasing/screen_space_roughness_limiter/`: enabled, amount
//! 0.25, limit 0.18).
//!
//! Engine default: on (amount 0.25, limit 0.18), in the Forward+ and Mobile renderers.
//! Pairs with the godot texture method, whose roughness MIP it widens again.
//!
//! Gets wrong: it adds a variance to alpha where the others add it to alpha^2, so a smooth
//! surface under a slow turn gains far less (alpha = 0.01, S_n = 0.01: alpha' = 0.015,
//! against gsaa-filament's 0.056) and a rough one under a fast turn more; S_n sees the
//! normal map's own texel-to-texel turns, filtered already by Godot's texture rule, so the
//! map is filtered twice, and on the plane it still widens wherever the map is bumpy; the
//! cap 0.18 is on alpha (alpha'^2 up to (alpha + 0.18)^2); isotropic.

use super::{GsaaInput, GsaaRule, floored, spread, unit_alpha};
use crate::rules::engine_rules::Param;
use crate::rules::engine_rules::Rule;

/// `screen_space_roughness_limiter/amount`'s default.
pub const AMOUNT: f32 = 0.25;

/// `screen_space_roughness_limiter/limit`'s default (the cap on what is added to alpha).
pub const LIMIT: f32 = 0.18;

fn apply(input: &GsaaInput) -> f32 {
    let a = unit_alpha(input.alpha);
    let variance = f64::from(AMOUNT) * spread(input.s_n);
    floored((a + (2.0 * variance).min(f64::from(LIMIT))).min(1.0))
}

pub static RULE: GsaaRule = GsaaRule {
    id: "gsaa-godot",
    name: "Godot screen-space roughness limiter",
    source: "godotengine/godot servers/rendering/renderer_rd/shaders/forward_clustered/\
             scene_forward_clustered.glsl (roughness limiter); rendering_server.cpp \
             (screen_space_roughness_limiter: enabled, amount 0.25, limit 0.18)",
    formula: "alpha' = min(1, alpha + min(2 amount S_n, limit)), S_n = |n_r - n|^2 + \
              |n_d - n|^2 of the mapped shading normal",
    defaults: &[
        Param {
            name: "amount",
            value: AMOUNT,
            what: "variance = amount S_n; alpha gains 2 variance",
        },
        Param {
            name: "limit",
            value: LIMIT,
            what: "cap on what is added to alpha (perceptual roughness squared)",
        },
    ],
    pairs_with: Some(Rule::Godot),
    apply,
    wgsl: include_str!("godot.wgsl"),
};
