//! What leaves ndfscope: bake files and images, tone mapping and heatmaps, the engines' mip chains and their DDS and KTX2 files. Uses: every folder above it (error .. measure).

pub mod color;
pub mod engine_chain;
pub mod engine_export;
pub mod files;
pub mod texture;

pub use files::*;
