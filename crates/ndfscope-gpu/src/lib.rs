//! The wgpu renderer of the panes: the same images as the CPU reference renderer
//! ([`ndfscope_core::render`]), fast enough to follow the mouse. Usable headless (tests, exports)
//! and from egui paint callbacks (the app asks eframe for a device with
//! [`required_features`] and [`required_limits`]).
//!
//! # Layout
//! Split the way rerun's re_renderer is: resources are owned by renderers, panes only
//! describe what to draw.
//! - `context`: the device (headless creation, required features and limits, errors);
//! - `desc`: what a pane draws ([`PaneDesc`], [`PaneSource`], [`View`], [`Display`],
//!   [`Light`]);
//! - `pyramids`: the pyramids on the GPU (the surface's normals and albedo, each
//!   method's parameter array);
//! - `renderers`: one renderer per kind of pass (method panes; the ground truth with its
//!   reduction passes; the display and the blit);
//! - `lights`: what a pane is lit with besides the shading's light: the shadows (V_x and
//!   visibility methods' V^ pyramids) and an environment (its texels, SH coefficients
//!   and prefilter ladder in storage buffers);
//! - `vis_store`: a horizon-map visibility method's stored values at every level, for
//!   every light, which the shadowed method panes evaluate with the method's own WGSL;
//! - `panes`: a pane's offscreen images and uniform buffers;
//! - `uniforms`: the uniform blocks as named structs mirrored field for field in WGSL
//!   (tested against the WGSL);
//! - `shaders`: the WGSL of every pass, composed from `shaders/` and the methods' files;
//! - `pipelines`, `textures`: helpers for pipelines, bind groups, textures, uploads and
//!   read-backs;
//! - `renderer`: the [`GpuRenderer`] facade;
//! - `vis`: the visibility methods' WGSL evaluated over a batch ([`evaluate_vis`]), the
//!   check of that WGSL against the CPU's `eval`.
//!
//! # Passes
//! The shaders are composed at pipeline creation: `common.wgsl` (the pane uniform block,
//! camera rays, level of detail, trilinear taps, lobes, tone mapping) + the method's file
//! (named as its Rust file: `const MAX_LAYERS`, `fn method_specular(p, h)`, `fn
//! method_diffuse(p, l)`) + `pane.wgsl` (bindings and the entry point, both views); the
//! ground truth is `common.wgsl` + `supersampled.wgsl`; the reduction step is
//! `reduce.wgsl`; the display and the blit are `common.wgsl` + `display.wgsl` /
//! `blit.wgsl`. The method passes and the ground truth come in three lights, each its own
//! pipeline ([`Light`]; the shading's made at once, the others when first drawn): the
//! method pass ends with `pane_light.wgsl`, `pane_shadowed.wgsl` (the shading times the
//! pane's V^, at level k or at the kernel's taps, as `render::shadowed`; a tap's V^ from
//! `pane_vis_eval.wgsl` + the core's `VIS_COMMON_WGSL` + a horizon-map method's own WGSL
//! over its stored values for the pane's light, one pipeline per method and visibility
//! method, or from `pane_vis_texture.wgsl`, a V^ pyramid made on the CPU for one light:
//! the shadow-map methods, whose V^ needs a shadow map of each light, and any store
//! refused as too large) or `env.wgsl` +
//! `pane_env.wgsl` + the method's reads of the environment (composed from its
//! `EnvRead`: its lobes' prefiltered lookups through `fn method_lobe`, its SH series
//! summed over the texels, or the quadrature of its own lobe), and the ground truth with
//! `gt_light.wgsl`, `gt_shadowed.wgsl` (V_x) or `gt_env.wgsl` (the sum over the
//! environment's texels). Under an environment every sum over its texels is cut into
//! passes of a chunk each, added up in a storage buffer: lavapipe silently ends an
//! invocation's loops after 65535 iterations in all. A new method needs its WGSL file
//! beside its Rust file (`MethodInfo::wgsl`) and its line in `METHODS`. Perspective
//! panes compute the level of detail from the analytic hits of the neighbouring pixels
//! (as `render::lod_at`, no hardware derivatives) and interpolate with 8 explicit
//! `textureLoad`s (as `render::trilinear_taps`; hardware filtering weights have too few
//! bits on real GPUs).
//! Methods whose parameters filter linearly are evaluated once on the interpolated
//! parameters, the others (vmf) per tap and blended. The camera frame is computed on the
//! CPU by `Perspective::frame` and passed in, and the camera's size is the pane's.
//! Where the perspective pixel's centre is comes from the view's file: `pane_plane.wgsl`
//! (the tiled plane, today's pane) or, for [`View::Shape`] (a shape other than the plane,
//! its own pipeline per method, made when first drawn), the core's shapes' WGSL
//! (`SHAPES_COMMON_WGSL` and each `ShapeInfo::wgsl`, dispatched on the shape's index in
//! `SHAPES`) + `pane_shape.wgsl`: the centre ray cast at the shape (the torus marched,
//! at most 10^4 steps, under lavapipe's loop limit), the differential rays met on the
//! tangent plane, (du, dv) per pixel, the texel differences, then the plane's kernels and
//! the method with the light and the viewer in the frame at the hit
//! (`render::curved::method_on_shape`). With a geometric specular AA rule the method's
//! GGX lobes (`method_lobe`) are widened by the rule's own WGSL (`GSAA_COMMON_WGSL`, each
//! `GsaaRule::wgsl`, `pane_gsaa.wgsl`) from the analytic dN/dx, dN/dy or N's one-pixel
//! differences at the neighbours' hits (`measure::curved::widened_image`); gsaa-godot,
//! which differentiates the mapped shading normal (a fragment shader's dFdx, absent from
//! compute passes), is the CPU's only. What a shape view cannot draw (shadows, an
//! environment, the ground truth) [`PaneDesc::check`] names.
//!
//! # Agreement with the CPU
//! The GPU evaluates in f32 what the CPU evaluates in f32 (in f64 for the SH basis, the
//! Funk-Hecke factors, the vMF mean length and the Gaussian's normalisation Z: the WGSL
//! follows the same schemes in f32, with series where f32 would cancel); `pow`, `exp`,
//! `sqrt` and the GPU's contraction of `a * b + c` differ in the last bits, and a lobe of
//! exponent alpha multiplies a relative error of n.h by alpha. tests/gpu.rs holds every
//! method to a maximum absolute error of `1e-3 * peak + 1e-4` and a relative RMSE under
//! `1e-3` against the CPU (texel-aligned levels 0 and 2, and a perspective view); the
//! texel-aligned ground truth to `1e-4 * peak + 1e-5`; the supersampled ground truth (a
//! different random pattern) statistically, against a 1024-spp CPU estimate. Measured on
//! lavapipe: at most 1.6e-4 absolute for peaks near 10, relative RMSE at most 7e-6. With
//! shadows and under an environment the same tolerances hold (tests/gpu.rs; EWA's
//! kernel, cut at r^2 = 1, lets a tap fall on either side of the cut: 0.5% of the values
//! may be beyond them there): measured on lavapipe at most 1.1% (shadows) and 0.6%
//! (environment) of the bound, relative RMSE at most 5e-6 (EWA aside). With shadows a
//! horizon-map method's V^ evaluated on the GPU from the CPU's own stored values
//! differs from the CPU's by the rounding of its WGSL (within 3.6e-5), under its light
//! and under a light moved with nothing uploaded again: at most 1.1% of the bound too.
//! On the shapes (tests/gpu/shapes.rs: linear, gaussian, sh, vmf, lean, fit and filament
//! under Blinn-Phong and GGX, isotropic, 16 probes and EWA) the same tolerances hold,
//! silhouette pixels (a CPU hit, or bounded footprint, unlike a neighbour's) allowed 1%
//! beyond them: measured on lavapipe, none beyond; with the probes at most 1.2e-4 of the
//! peak, relative RMSE at most 7.3e-5 (plane 2.9e-5 and 8.1e-6, sphere 7.3e-5 and
//! 5.0e-5, cylinder 1.2e-4 and 7.3e-5, torus 1.1e-4 and 4.9e-5); with EWA at most 9.0e-4
//! of the peak, relative RMSE at most 4.3e-4, and up to one pixel a pane beyond the
//! bound (its cut at r^2 = 1, as on the plane). The geometric AA rules but godot on the
//! sphere (both derivatives) and the plane: at most 4.0e-5 of the peak, relative RMSE
//! at most 3.4e-5.
//! A texel-aligned pane with a parallax method (`View::TexelAlignedParallax`,
//! pane_parallax.wgsl: offset, offset-limited, pom; the heights of
//! `GpuRenderer::set_heights`) against `measure::parallax_methods::method_at` at
//! `ParallaxPoints`' uv' (tests/gpu_parallax.rs: linear, gaussian, lean, vmf, filament,
//! elevations 15 and 45 degrees, levels 2 and 3, the same tolerances, pom allowed 0.1% of
//! its values beyond them for a march step its f32 comparison may end apart): measured
//! on lavapipe at most 3.9e-6 of the peak, relative RMSE at most 1.4e-6, none beyond;
//! `none` is today's pane itself, and straight down every point method draws it bit for
//! bit. smith-slope (its factors rho_v and the diffuse one from the slope moments of
//! `GpuRenderer::set_slope_moments`, in f32) against `ParallaxReads::image` (the same
//! methods, elevations 15 and 45 degrees and a grazing view and light that meet the
//! diffuse guard and G's tail, levels 0, 2, 3, the same tolerances, none beyond): at
//! most 4.7e-5 of the peak (grazing; 2.4e-6 at 15 and 45 degrees), relative RMSE at most
//! 2.4e-5; at level 0 it is the method's own pane bit for bit. horizon-mask (the W_x of
//! `GpuRenderer::set_horizon_mask` for one view, T's level-0 texels with R_k's composite
//! weights) against `ParallaxReads::image` (the same methods, 15, 45 and 4 degrees,
//! levels 0, 2, 3, and a 100 x 76 map): at most 4.7e-6 of the peak, relative RMSE at
//! most 2.5e-6, none beyond.
//!
//! # Display
//! A texel-aligned pane wraps around the map like the perspective view tiles it. An
//! error display reads the reference pane's current radiance: render the reference
//! pane first in the frame (or it shows the last frame's). Error displays against a
//! pane of another size, or a pane not rendered yet, show no error (white).

mod context;
mod desc;
mod lights;
mod measure;
mod panes;
mod parallax;
mod pipelines;
mod pyramids;
mod renderer;
mod renderers;
mod shaders;
mod textures;
mod timing;
mod uniforms;
mod vis;
mod vis_store;

pub use context::{GpuContext, GpuError, required_features, required_limits};
pub use desc::{Display, Light, PaneDesc, PaneSource, Parallax, View};
pub use measure::{GpuMeasure, GpuPane, NotDrawn, departure, one_clock};
pub use renderer::GpuRenderer;
pub use shaders::{COMMON_WGSL, method_shader_source};
pub use timing::{Clock, PassTime, clock_of, timing_features};
pub use vis::{evaluate_vis, vis_shader_source};
pub use vis_store::VIS_STORE_LIMIT;
