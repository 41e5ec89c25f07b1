//! The panels: the shell (menu bar and toolbar), the controls, the lobe inspector, the
//! error-versus-level plot, the dock of windows and the perspective view's transport bar
//! (motion).

pub mod controls;
pub mod dock;
pub mod inspector;
pub mod motion;
pub mod plots;
pub mod shell;
