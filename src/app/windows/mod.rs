//! The windows: help and method explanations, colour, cost curve, environment, engine
//! export, parallax, shadows and shimmer.

pub mod colour;
pub mod cost_curve;
pub mod engine_export;
pub mod environment;
pub mod help;
pub mod parallax;
pub mod shadows;
pub mod shimmer;
