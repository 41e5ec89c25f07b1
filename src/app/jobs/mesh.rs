//! A glTF mesh for the perspective view's shape (View > Shape > Mesh (glTF)…): read and
//! normalised off the UI thread, and the mesh's own normal texture opened as the map.
//! The texture inside a glTF file has no path of its own: the map's spec names it
//! `MESH#normalTexture` (the core's label for it), which [`open_map`] reads through the
//! mesh, so that it reloads, goes to the recent list and is restored like any file.
//! Plain data in, plain data out; no UI.

use crate::app::jobs::{Token, Worker, guarded};
use ndfscope_core::map::{
    MapSpec, Surface, attach_color, attach_roughness, load_color_map, load_roughness_map,
};
use ndfscope_core::shapes::mesh::{Mesh, TextureSource};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The extensions of the files the dialog offers.
pub const MESH_EXTENSIONS: [&str; 2] = ["gltf", "glb"];

/// What follows the mesh's path in the spec of its own normal texture.
const TEXTURE_SUFFIX: &str = "#normalTexture";

pub struct MeshRequest {
    pub path: PathBuf,
}

/// A mesh read, or why it could not be.
pub struct MeshRead {
    pub path: PathBuf,
    /// The settings restored it (the mesh was the shape when the app last closed).
    pub restored: bool,
    pub result: Result<Arc<Mesh>, String>,
}

/// The mesh being read in the background (the latest file asked for).
pub struct MeshLoading {
    worker: Worker<MeshRequest, Result<Arc<Mesh>, String>>,
    /// Its file, and whether the settings restored it.
    reading: Option<(PathBuf, bool)>,
}

impl MeshLoading {
    /// The worker; it wakes the UI when a mesh is read.
    pub fn new(ctx: &egui::Context) -> Self {
        let c = ctx.clone();
        MeshLoading {
            worker: Worker::new("mesh", load, move || c.request_repaint()),
            reading: None,
        }
    }

    /// Start reading `path` (in place of a file still being read).
    pub fn read(&mut self, path: &Path, restored: bool) {
        self.worker.submit(MeshRequest {
            path: path.to_path_buf(),
        });
        self.reading = Some((path.to_path_buf(), restored));
    }

    /// The mesh asked for last, once it is read.
    pub fn poll(&mut self) -> Option<MeshRead> {
        let result = self.worker.poll()?;
        let (path, restored) = self.reading.take()?;
        Some(MeshRead {
            path,
            restored,
            result,
        })
    }

    /// A mesh is being read.
    pub fn busy(&self) -> bool {
        self.worker.busy()
    }
}

/// A .gltf or .glb file (by its extension).
pub fn is_mesh_file(p: &Path) -> bool {
    p.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| MESH_EXTENSIONS.contains(&e.to_ascii_lowercase().as_str()))
}

/// Read `q.path` and normalise it (its box's centre at the origin, its farthest vertex
/// at distance 1). Err names the file and what is wrong.
pub fn load(q: MeshRequest, _token: &Token) -> Option<Result<Arc<Mesh>, String>> {
    let r = match guarded("reading the mesh", || Mesh::load(&q.path)) {
        Ok(Ok(mut m)) => {
            m.normalise();
            Ok(Arc::new(m))
        }
        Ok(Err(e)) => Err(e.to_string()),
        Err(e) => Err(format!("{}: {e}", q.path.display())),
    };
    Some(r)
}

/// The spec that names the normal texture of the mesh `mesh` (its material's): the
/// image's own path where it is a file the map can be read from as it is (its scale 1),
/// else `MESH#normalTexture`, read through the mesh. None when it has none.
pub fn texture_spec(mesh: &Mesh) -> Option<String> {
    let t = mesh.normal_texture.as_ref()?;
    Some(match &t.source {
        TextureSource::File(p) if t.scale == 1.0 => p.display().to_string(),
        _ => format!("{}{TEXTURE_SUFFIX}", mesh.path.display()),
    })
}

/// The glTF file whose own normal texture `spec` names (`MESH#normalTexture`), if it
/// names one.
pub fn mesh_of_texture(spec: &str) -> Option<&Path> {
    let p = Path::new(spec.strip_suffix(TEXTURE_SUFFIX)?);
    let ext = p.extension()?.to_str()?.to_ascii_lowercase();
    MESH_EXTENSIONS.contains(&ext.as_str()).then_some(p)
}

/// The surface of `spec`: a file or a builtin as the core reads it, or a mesh's own
/// normal texture (`MESH#normalTexture`), read from `mesh` when it is that file's mesh,
/// else from the file (its scale applied; glTF's normal textures are +Y up, so the
/// spec's convention and height options do not apply), with the spec's colour and
/// roughness maps.
pub fn open_map(spec: &MapSpec, mesh: Option<&Arc<Mesh>>) -> ndfscope_core::Result<Surface> {
    let Some(path) = mesh_of_texture(&spec.spec) else {
        return spec.open();
    };
    let read;
    let m: &Mesh = match mesh.filter(|m| m.path == path) {
        Some(m) => m,
        None => {
            read = Mesh::load(path)?;
            &read
        }
    };
    let Some(t) = &m.normal_texture else {
        return Err(ndfscope_core::Error::bad_file(
            path,
            "the mesh's material has no normal texture".to_string(),
        ));
    };
    let mut surface = t.open(path)?;
    if let Some(c) = &spec.color {
        attach_color(&mut surface, load_color_map(c)?, c)?;
    }
    if let Some(r) = &spec.roughness {
        let rm = load_roughness_map(r, spec.roughness_channel, spec.gloss)?;
        attach_roughness(&mut surface, rm, r)?;
    }
    Ok(surface)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_texture_spec_names_its_mesh() {
        assert_eq!(
            mesh_of_texture("/a/b.glb#normalTexture"),
            Some(Path::new("/a/b.glb"))
        );
        assert_eq!(
            mesh_of_texture("b.GLTF#normalTexture"),
            Some(Path::new("b.GLTF"))
        );
        assert_eq!(mesh_of_texture("/a/b.png#normalTexture"), None);
        assert_eq!(mesh_of_texture("/a/b.glb"), None);
        assert_eq!(mesh_of_texture("builtin:tiles"), None);
        assert!(is_mesh_file(Path::new("a/b.glb")) && is_mesh_file(Path::new("B.GLTF")));
        assert!(!is_mesh_file(Path::new("b.glb#normalTexture")));
        assert!(!is_mesh_file(Path::new("b.png")));
    }
}
