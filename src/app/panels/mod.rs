//! The panels: the shell (menu bar and toolbar), the controls, the lobe inspector, the
//! error-versus-level plot and the dock of windows.

pub mod controls;
pub mod dock;
pub mod inspector;
pub mod plots;
pub mod shell;
