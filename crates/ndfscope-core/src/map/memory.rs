//! Files held in memory under a path, read before the file system: the web build's
//! shipped map and the files a user picks or drops in a browser, which hands a page
//! bytes, never paths. Nothing is put here on the desktop, where every read goes to the
//! file system as before.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

static FILES: Mutex<Vec<(PathBuf, Arc<[u8]>)>> = Mutex::new(Vec::new());

/// Holds `bytes` as the file `path` (replacing an earlier one of that path).
pub fn put(path: impl Into<PathBuf>, bytes: impl Into<Arc<[u8]>>) {
    let (path, bytes) = (path.into(), bytes.into());
    let mut files = FILES.lock().unwrap_or_else(|e| e.into_inner());
    files.retain(|(p, _)| *p != path);
    files.push((path, bytes));
}

/// The bytes held as `path`, if any.
pub fn get(path: &Path) -> Option<Arc<[u8]>> {
    let files = FILES.lock().unwrap_or_else(|e| e.into_inner());
    files
        .iter()
        .find(|(p, _)| p == path)
        .map(|(_, b)| b.clone())
}

/// A file of this path is held here.
pub fn holds(path: &Path) -> bool {
    get(path).is_some()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_held_file_is_read_before_the_file_system() {
        let p = Path::new("/nonexistent/ndfscope-memory-test.png");
        assert!(!holds(p));
        assert!(crate::map::raster::read_bytes(p).is_err());
        put(p, vec![1u8, 2, 3]);
        put(p, vec![4u8, 5]);
        assert_eq!(&*get(p).unwrap(), &[4, 5]);
        assert_eq!(crate::map::raster::read_bytes(p).unwrap(), vec![4, 5]);
    }
}
