//! Rendering the surface: the camera and views, a surface made ready (prepared), the exact ground truth, the CPU renderer, anisotropic probes and EWA, the environment's truth, the shadowed perspective surface and camera paths. Uses: every folder above it (error .. shadows).

pub mod aniso;
pub mod camera;
pub mod cpu;
pub mod curved;
pub mod env_truth;
pub mod ewa;
pub mod ground_truth;
pub mod paths;
pub mod prepared;
pub mod shadowed;

pub use camera::{GAUSSIAN_RADIUS, GAUSSIAN_SIGMA, Hit, Lookup, Perspective, PixelFilter};
pub use cpu::*;
pub use env_truth::{ground_truth_env_texel_aligned, method_env_texel_aligned};
