//! What differs between the desktop and the web build: the file dialogs (native on the
//! desktop, none in a browser) and the web build's entry, its files held in memory and
//! its picker.

pub mod dialog;
#[cfg(target_arch = "wasm32")]
pub mod web;
