//! One renderer per kind of pane pass, each owning its pipelines and bind group layouts:
//! - [`method`]: a method's radiance (texel-aligned or perspective) from its pyramid;
//! - [`parallax`]: a method's texel-aligned radiance read where a parallax method reads
//!   it, from the level heights;
//! - [`ground_truth`]: the exact texel-aligned ground truth (a shading pass, then one
//!   reduction pass per level, kept between frames) and the supersampled perspective one;
//! - [`display`]: radiance to display colours (tone mapping or an error against another
//!   pane), and the blit of those colours into the caller's render pass.
//!
//! The radiance passes write the pane's `rgba32float` radiance image, which the display
//! pass reads; [`crate::panes::PaneTargets`] holds those images.

pub(crate) mod display;
pub(crate) mod ground_truth;
pub(crate) mod method;
pub(crate) mod parallax;
