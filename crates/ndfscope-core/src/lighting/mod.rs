//! Environments as light: images, sources, prefiltered reads. Uses: error, planes, pyramid, numerics, lobes, map.
//!
//! Light from an environment (MATH.md, "Light from an environment"): the seed's usage
//! equation I = int tau_A(v, l) E(l) dl with E an HDR environment instead of one
//! direction, its ground truth by quadrature, and each method's way of reading it.
//!
//! **Conventions.** The environment is an equirectangular RGB radiance image, W x H, in
//! the tangent frame of the plane (z the geometric normal, x along the map's columns, y
//! up the map's rows), laid out as Blender's world texture with z up:
//! - row 0 is the zenith (+z), row H-1 the nadir: texel row j spans theta (from +z) in
//!   [pi j / H, pi (j+1) / H];
//! - column i is the azimuth phi = pi - 2 pi (i + 0.5) / W, phi measured from +x towards
//!   +y: the centre column looks along +x, a quarter of the way in along +y, and the
//!   image is not mirrored seen from the surface looking out (azimuth decreases to the
//!   right, as when turning right);
//! - texel (i, j) stands for the direction of its centre, (i + 0.5, j + 0.5), with solid
//!   angle dOmega_j = (2 pi / W)(cos theta_top - cos theta_bottom), which sums to exactly
//!   4 pi.
//!
//! **The clipping.** Every use reads E' = E [l.z > 0]: the rows whose centre is above
//! the horizon (with an even H the horizon is a row edge; with an odd H the equator row
//! is dropped). The truth's quadrature, the SH projection and the prefilter ladder all
//! see the same E'; below the horizon the plane sees nothing.
//!
//! **Sources** ([`Environment::from_spec`]): an OpenEXR file, a Radiance `.hdr` file,
//! "builtin:sky" (a gradient sky and a sun whose power is that of the directional light,
//! at the default light's direction: [`Environment::sky`]) or "builtin:sky-nosun". NaN,
//! infinite and negative radiance become 0 (counted). [`Environment::rotated`] turns it
//! about z; [`Environment::resized`] resamples it to the size the user picks (the
//! quadrature's resolution).
//!
//! **The ground truth** ([`ground_truth_env_texel_aligned`]), one distant viewer v:
//! GT_k(v) = sum_j E'_j dOmega_j GT_k(v, omega_j), the directional truth for every
//! clipped texel (h = normalize(omega_j + v)), reduced by R_k. Its cost is its own
//! lesson: map texels x environment texels shadings (a 256x256 map under a 64x32
//! environment is 65,536 x 1,024 = 67 million, under 128x64 four times that), and it
//! grows with the environment's resolution, which a sharp lobe needs: the reason engines
//! prefilter. Measured on 2 cores (the shipped 256x256 brick map, the built-in sky): 1.6 s
//! under 64x32 and 5.8 s under 128x64 with Blinn-Phong, 0.7 s and 3.5 s with GGX; making
//! the [`Lighting`] (mostly the ladder) 0.25 s and 0.8 s.
//!
//! **The warp.** The specular term is k_s int E'(l) f_A(h(l)) dl, and dl = 4 (h . v) dh.
//! A lobe about mu over half vectors becomes, over light directions, a lobe about the
//! reflection direction r = 2 (v . mu) mu - v, stretched by the Jacobian: by 2 in the
//! plane of v and mu, 2 (mu . v) across it. The warp replaces it by the round vMF lobe of
//! the same area, kappa_l = kappa / (4 mu . v), about r, with the mass the lobe carries
//! into l-space, 4 E_f[h . v] = 4 c (mu . v) (c = E_f[mu . h]: (a + 1)/(a + 2) for
//! Blinn-Phong, [`ggx_mean_cos`] for GGX). Its errors: the lobe's anisotropy at grazing
//! views (the round lobe is too wide across and too narrow along the plane of
//! incidence), the variation of the Jacobian over a broad lobe, and the part of a broad
//! lobe past h . v = 0 that no light reaches. A Blinn-Phong lobe of exponent a stands as
//! the vMF of kappa = a (the same curvature at the peak; the peaks differ by (a + 1) / a),
//! a GGX lobe of alpha as the vMF of kappa = 2 / alpha^2 (the same peak; GGX's long tail
//! is lost). The tests measure each error against the quadrature of the same lobe: on the
//! smooth sun-less sky at 128x64, views 0 to 60 degrees, 9% at Blinn-Phong 8, 2 to 4% at
//! 32, at most 1% from 128 up; GGX 1.4 to 12% for alpha 0.1 to 0.6 (the worst at alpha 0.6
//! and 60 degrees, where the tail and the anisotropy both count).
//!
//! **The prefilter ladder** ([`Ladder`]): E'_kappa(r) = int vMF_kappa(r . l) E'(l) dl for
//! kappa = 0 (the mean over the sphere), 1, 2, 4, ..., 2^14; each level is made at a
//! resolution of a quarter of its lobe's width 1 / sqrt(kappa) (never finer than the
//! environment) from E' resampled to it, by the normalised sum over the texels in reach
//! (at least the nearest ones: a lobe narrower than a texel reads E' at the texels'
//! resolution, softly). Sharper lobes than 2^14 read E' itself. The lookup is bilinear within a level, linear in
//! log2 kappa between levels, linear in kappa between 0 and 1, and linear in 1 / kappa
//! from the top level to E' itself (kappa = infinity). Composing two vMF lobes adds their
//! variances: kappa' = k1 k2 / (k1 + k2) (vmf's own alpha' rule is this).
//!
//! **What each method's path gets right and wrong.**
//! - Diffuse, every method but sh: the quadrature of the method's own D_A over the
//!   clipped texels, exact for its model (an engine reads an irradiance map made the
//!   same way, once per environment, instead of a sum per pixel).
//! - linear, toksvig, vmf under Blinn-Phong, and the engines' rules and fit under
//!   Blinn-Phong (single lobes at the mean normal): each lobe warped and read from the
//!   ladder, one lookup per lobe. The engines' split-sum is this with one lobe, without
//!   n . l in the prefilter and with its DFG factor replaced by the lobe's mass. Right: the
//!   blur and the brightness of reflections follow the lobe's width, as the method's
//!   alpha' says. Wrong: the warp's round lobe (reflections too round at grazing views)
//!   and the Blinn-Phong-as-vMF stand-in.
//! - The same methods built for GGX (linear, toksvig, vmf, the five engine rules, fit):
//!   their GGX lobes warped as vMF lobes of kappa = 2 / alpha^2. Wrong besides the warp:
//!   GGX's tail, which carries a visible part of a rough lobe's light, is cut to a
//!   Gaussian's.
//! - gaussian and lean: no one-lookup form here (their lobes are anisotropic Gaussians
//!   in h or in slopes, not round lobes), so the quadrature of their own f_A over the
//!   clipped texels: exactly the method's value under E, at the truth's cost.
//! - sh (Han et al. 2007 with Ramamoorthi & Hanrahan 2001's frequency-space
//!   irradiance): diffuse = sum_lm lambda_l e_lm p_lm with the clamped cosine's lambdas,
//!   e_lm the SH of E' (exact for the bands it keeps; E' is not band-limited). Specular =
//!   sum_lm lambda_l(alpha) p_lm g_lm(v) with g_lm(v) = int E'(l) Y_lm(normalize(l + v))
//!   dl, the environment projected in half-vector terms per view ([`Lighting::half_sh`]):
//!   Parseval's inner product of the texel's lobe and the environment, R&H's
//!   frequency-space rendering (their B = sum rho_l L_lm, here in the half-vector
//!   parametrisation in which the method's lobe is zonal, so no reflection warp). Exact
//!   for the truncated lobe at band L, then clamped at 0 (the directional evaluation
//!   clamps each direction instead, so the ringing's negative lobes count here until the
//!   sum is negative). Its cost is one projection per view: one for the texel-aligned
//!   view, one per pixel in the perspective view (the last 16 are kept).

mod evaluate;
mod image;
mod load;
mod prefilter;

#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_methods;

pub use evaluate::{EnvTexel, Lighting, ggx_kappa, ggx_mean_cos, phong_mean_cos};
pub use image::{
    Environment, MAX_ENV_SIDE, direction_uv, row_above_horizon, row_edge_cos, texel_direction,
    texel_solid_angle, uv_direction,
};
pub use load::{
    BUILTIN_SKY, BUILTIN_SKY_NOSUN, SKY_GROUND, SKY_HORIZON, SKY_SIZE, SKY_ZENITH, SUN_RADIUS_DEG,
    sun_direction,
};
pub use prefilter::{KAPPA_TOP_LOG2, Ladder, Level, convolve, level_size};
