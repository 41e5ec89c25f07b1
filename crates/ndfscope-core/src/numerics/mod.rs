//! Numerical building blocks: linear algebra, integrals, lanes, random numbers. Uses: nothing of the crate.
//!
//! Numerical building blocks the methods share, each in a file named for what it is:
//! the eigen-system of a symmetric 3x3 matrix, the integral of a 3D Gaussian over the
//! unit sphere by Laplace inversion, eight-lane f32 vectors with fast exp, ln and
//! sin_cos, and the one random-number generator of the project.

pub mod fast_math;
pub mod lanes;
pub mod laplace;
pub mod rng;
pub mod sym3;
