//! The file dialogs: the desktop's native ones (rfd, through the desktop portal). The web
//! build has none: a browser hands a page no paths, so there a map comes through the
//! browser's own picker or a drop, as bytes (src/app/platform/web.rs).

use std::path::PathBuf;

/// The images the app reads as maps (normals, colour, roughness, heights).
pub const IMAGES: &[&str] = &["png", "jpg", "jpeg", "tga", "exr"];
/// The environments the environment window reads.
pub const ENVIRONMENTS: &[&str] = &["exr", "hdr"];

/// What a file is asked for: its dialog's filter, and the words a status line uses.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Pick {
    Map,
    Colour,
    Roughness,
    Height,
    Environment,
}

impl Pick {
    /// The dialog's filter: its name and extensions.
    pub fn filter(self) -> (&'static str, &'static [&'static str]) {
        match self {
            Pick::Map => ("maps", IMAGES),
            Pick::Environment => ("environments", ENVIRONMENTS),
            _ => ("images", IMAGES),
        }
    }

    /// What the file is, for a status line.
    pub fn what(self) -> &'static str {
        match self {
            Pick::Map => "map",
            Pick::Colour => "colour map",
            Pick::Roughness => "roughness map",
            Pick::Height => "height map",
            Pick::Environment => "environment",
        }
    }
}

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

/// A file for `kind` (its filter), as [`pick`].
pub fn pick_for(kind: Pick) -> Option<PathBuf> {
    let (filter, extensions) = kind.filter();
    pick(filter, extensions)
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
