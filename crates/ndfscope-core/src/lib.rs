//! ndfscope core: normal maps, the one reduction operator, every prefiltering method,
//! the exact ground truth, the CPU reference renderer, metrics, inspection and exports.
//! It knows no screen: the app and the command line are built on top of it.
//! `shared/MATH.md` of the project is the model every function here follows.
//!
//! The modules are folders by subject, listed in the order the data goes through them.
//! A module imports only from modules listed above it, and no two import each other
//! (tests/layout.rs holds the code to this). ARCHITECTURE.md draws the tree.

// In the data's order (a comment above each keeps formatting from sorting them).

// The one error type.
pub mod error;
// Tests that cannot run say so.
pub mod skip;
// The command line's values.
pub mod parse;
// The float images every stage passes.
pub mod planes;
// The reduction operator R_k, the footprints and their taps.
pub mod pyramid;
// Numerical building blocks.
pub mod numerics;
// One normal's shading: BRDFs, GGX, SH, quadrature, the shading settings.
pub mod lobes;
// Normal, height, colour and roughness maps.
pub mod map;
// Environments as light.
pub mod lighting;
// How single-lobe engines widen roughness.
pub mod rules;
// The NDF methods and METHODS.
pub mod methods;
// Heights, horizons, shadow maps and VIS_METHODS.
pub mod shadows;
// Parallax and masking towards the viewer: the point a ray from the eye sees.
pub mod parallax;
// The surfaces a map is put on: plane, sphere, cylinder, torus.
pub mod shapes;
// Views, the exact ground truth and the CPU renderer.
pub mod render;
// Metrics, references, the split, the cost curve, inspection.
pub mod measure;
// Images, bake files and the engines' mip chains.
pub mod export;

pub use error::{Error, Result};
