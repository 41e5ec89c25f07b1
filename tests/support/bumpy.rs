//! Test surfaces shared by tests/methods.rs and tests/memory.rs.
#![allow(dead_code)]

use glam::Vec3;
use ndfscope_core::map::{NormalMap, Surface};
use ndfscope_core::render::{Prepared, Rng};

/// A map of normals drawn around +z with slopes up to `spread`, narrower in y.
pub fn bumpy(w: usize, h: usize, seed: u64, spread: f32) -> NormalMap {
    let mut rng = Rng::new(seed);
    let raw: Vec<Vec3> = (0..w * h)
        .map(|_| {
            let a = rng.next_f32() * std::f32::consts::TAU;
            let t = rng.next_f32().sqrt() * spread;
            Vec3::new(t * a.cos(), t * a.sin() * 0.6, 1.0)
        })
        .collect();
    NormalMap::from_normals(w, h, raw, "test", "test")
}

/// The map prepared without a colour map.
pub fn prepared(map: NormalMap) -> Prepared {
    Prepared::new(Surface {
        normals: map,
        albedo: None,
        roughness: None,
    })
}
