//! The panels: the shell (menu bar and toolbar), the controls, the lobe inspector, the
//! error-versus-level plot, the dock of windows, the perspective view's transport bar
//! (motion) and its shape (the View menu's Shape choice and the shape's settings).

pub mod controls;
pub mod dock;
pub mod inspector;
pub mod motion;
pub mod plots;
pub mod shape;
pub mod shell;
