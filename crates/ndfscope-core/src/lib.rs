//! ndfscope core: normal maps, the one reduction operator, every prefiltering method,
//! the exact ground truth, the CPU reference renderer, metrics, inspection and exports.
//! It knows no screen: the app and the command line are built on top of it.
//! `shared/MATH.md` of the project is the model every function here follows.
//!
//! The modules are folders by subject, listed in the order the data goes through them.
//! A module imports only from modules listed above it, and no two import each other
//! (tests/layout.rs holds the code to this). ARCHITECTURE.md draws the tree.

// The types every stage passes.
pub mod error;
pub mod parse;
pub mod planes;
pub mod pyramid;
pub mod skip;

// Filter: from a map to the methods' pyramids.
pub mod lighting;
pub mod lobes;
pub mod map;
pub mod methods;
pub mod numerics;
pub mod rules;
pub mod shadows;

// Render and measure: the views, the truth, the figures.
pub mod measure;
pub mod render;

// Out: images, bake files and the engines' mip chains.
pub mod export;

pub use error::{Error, Result};
