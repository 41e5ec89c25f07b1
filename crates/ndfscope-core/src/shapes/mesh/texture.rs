//! A glTF material's own normal texture as the map ([`MaterialNormal::open`]): what
//! `render --mesh` and the app's mesh use when no map is chosen. glTF's normal textures
//! are tangent-space with +Y (green) up the image, the OpenGL convention, which is how
//! ndfscope reads a map by default; `normalTexture.scale` s multiplies the decoded
//! normal's x and y before it is normalised (glTF 2.0, 3.9.3: normalize((2 sample - 1)
//! (s, s, 1))). Uses: error, map.

use std::path::{Path, PathBuf};

use glam::Vec3;

use super::{MaterialNormal, TextureSource};
use crate::Result;
use crate::map::load::{load_normal_map, load_normal_map_from_bytes};
use crate::map::{LoadOptions, NormalMap, Surface};

impl MaterialNormal {
    /// The file or the name errors give it: the image's own path, or
    /// `MESH#normalTexture` for an image inside the glTF file `mesh`.
    pub fn label(&self, mesh: &Path) -> PathBuf {
        match &self.source {
            TextureSource::File(p) => p.clone(),
            TextureSource::Embedded { .. } => {
                PathBuf::from(format!("{}#normalTexture", mesh.display()))
            }
        }
    }

    /// Decodes the texture into a surface (normals only), its scale applied; an error
    /// names the image (or the glTF file holding it) and what is wrong.
    pub fn open(&self, mesh: &Path) -> Result<Surface> {
        let opts = LoadOptions::default();
        let mut normals = match &self.source {
            TextureSource::File(p) => load_normal_map(p, &opts)?,
            TextureSource::Embedded { bytes, .. } => {
                load_normal_map_from_bytes(&self.label(mesh), bytes, &opts)?
            }
        };
        apply_scale(&mut normals, self.scale);
        Ok(Surface {
            normals,
            albedo: None,
            roughness: None,
        })
    }
}

/// normalize((s n.x, s n.y, n.z)) at every texel (nothing at s = 1); a texel left with
/// no length (s = 0 on a texel (x, y, 0)) becomes (0, 0, 1).
fn apply_scale(m: &mut NormalMap, s: f32) {
    if s == 1.0 || !s.is_finite() {
        return;
    }
    for n in &mut m.normals {
        let v = Vec3::new(s * n.x, s * n.y, n.z);
        *n = v.try_normalize().unwrap_or(Vec3::Z);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The scale tilts each normal as glTF says: x and y scaled, then normalised; s = 1
    /// leaves the map bit for bit; s = 0 makes it flat.
    #[test]
    fn the_scale_multiplies_x_and_y() {
        let raw = vec![Vec3::new(0.6, 0.0, 0.8), Vec3::new(0.0, -0.28, 0.96)];
        let base = NormalMap::from_normals(2, 1, raw, "t", "test");
        let mut m = base.clone();
        apply_scale(&mut m, 1.0);
        assert_eq!(m.normals, base.normals);
        apply_scale(&mut m, 0.5);
        let want = Vec3::new(0.3, 0.0, 0.8).normalize();
        assert!((m.normals[0] - want).length() < 1e-6, "{}", m.normals[0]);
        let want = Vec3::new(0.0, -0.14, 0.96).normalize();
        assert!((m.normals[1] - want).length() < 1e-6);
        let mut f = base.clone();
        apply_scale(&mut f, 0.0);
        assert!(f.normals.iter().all(|n| (*n - Vec3::Z).length() < 1e-6));
    }
}
