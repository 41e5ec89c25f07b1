//! What the parallax's tests share (measure/parallax_tests.rs, parallax_methods_tests.rs,
//! parallax_masks_tests.rs): a surface whose normals are a height field's own, a view by
//! its elevation and azimuth, the shading they use, images as bits and bakes of a few
//! methods.

use glam::{DVec3, Vec3};

use crate::lobes::Shading;
use crate::map::{NormalMap, Surface};
use crate::methods::{Baked, Base, MethodSettings};
use crate::planes::Planes;
use crate::render::Prepared;
use crate::shadows::Heights;

/// The surface of `heights`' own normals.
pub(crate) fn surface_of(heights: &Heights) -> Prepared {
    let normals = NormalMap::from_normals(
        heights.width,
        heights.height,
        heights.normals(),
        "heights",
        "test",
    );
    Prepared::new(Surface {
        normals,
        albedo: None,
        roughness: None,
    })
}

/// The view direction of elevation `e_deg` degrees and azimuth `phi_deg` (tangent frame).
pub(crate) fn view(e_deg: f64, phi_deg: f64) -> Vec3 {
    let (e, phi) = (e_deg.to_radians(), phi_deg.to_radians());
    DVec3::new(e.cos() * phi.cos(), e.cos() * phi.sin(), e.sin()).as_vec3()
}

/// Blinn-Phong 32 with a diffuse part, towards `v`.
pub(crate) fn shading(v: Vec3) -> Shading {
    Shading {
        alpha: 32.0,
        kd: 0.3,
        view: v,
        ..Shading::default()
    }
}

pub(crate) fn bits(p: &Planes) -> Vec<u32> {
    p.data.iter().map(|v| v.to_bits()).collect()
}

/// Level `k` of the methods `ids` (vmf's lobes blend, the others filter linearly).
pub(crate) fn bakes(p: &Prepared, s: &Shading, k: usize, ids: &[&str]) -> Vec<Baked> {
    ids.iter()
        .map(|id| {
            let e = crate::methods::by_id(id).unwrap();
            let m = e.build_for(&MethodSettings::default(), Base::of(s));
            p.bake_levels(m, k..=k, &|_| {})
        })
        .collect()
}
