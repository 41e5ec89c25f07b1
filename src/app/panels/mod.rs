//! The side panels: the controls, the lobe inspector and the error-versus-level plot.

pub mod controls;
pub mod inspector;
pub mod plots;
