//! The windows: help and method explanations, colour, cost curve, environment, engine export and shadows.

pub mod colour;
pub mod cost_curve;
pub mod engine_export;
pub mod environment;
pub mod help;
pub mod shadows;
