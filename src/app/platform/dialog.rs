//! The file dialogs: the desktop's native ones (rfd, through the desktop portal). The web
//! build has none: a browser hands a page no paths, so there a map comes through the
//! browser's own picker or a drop, as bytes (src/app/web.rs).

use std::path::PathBuf;

/// A file to open, of the kind `filter` with these extensions; None when none was chosen
/// (at once without a desktop portal, and always in the web build).
pub fn pick(filter: &str, extensions: &[&str]) -> Option<PathBuf> {
    #[cfg(not(target_arch = "wasm32"))]
    return rfd::FileDialog::new()
        .add_filter(filter, extensions)
        .pick_file();
    #[cfg(target_arch = "wasm32")]
    {
        let _ = (filter, extensions);
        None
    }
}

/// A file to write, offered as `name`; None when none was chosen.
pub fn save(name: &str) -> Option<PathBuf> {
    #[cfg(not(target_arch = "wasm32"))]
    return rfd::FileDialog::new().set_file_name(name).save_file();
    #[cfg(target_arch = "wasm32")]
    {
        let _ = name;
        None
    }
}
