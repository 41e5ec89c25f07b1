//! A glTF mesh as the view's shape (MATH.md, "mesh (glTF 2.0)"), held to the analytic
//! shapes it approximates: a big quad is the plane, a fine UV sphere is the sphere.

use std::sync::Arc;

use glam::{Vec2, Vec3, Vec4};

use super::*;
use crate::lobes::Lobe;
use crate::methods::Baked;
use crate::render::Perspective;
use crate::render::curved::{NormalDerivative, POLE_DEG, method_on_shape};
use crate::shapes::mesh::Mesh;
use crate::shapes::mesh::tests_gltf::{TestGltf, TestPrim, load_embedded, uv_sphere};
use crate::shapes::{Shape, sphere};

fn prepared(name: &str) -> Prepared {
    Prepared::new(crate::map::open(name, &Default::default()).unwrap())
}

/// The plane z = 0 over [-a, a]^2 as two triangles, with the plane's texel mapping
/// (texel (W x, -H y) at tile 1: tc = (x, -y)) and its frame (T = +x, B = +y).
fn big_quad(a: f32) -> Mesh {
    let p = TestPrim {
        positions: vec![
            Vec3::new(-a, -a, 0.0),
            Vec3::new(a, -a, 0.0),
            Vec3::new(a, a, 0.0),
            Vec3::new(-a, a, 0.0),
        ],
        normals: Some(vec![Vec3::Z; 4]),
        texcoords: Some(vec![
            Vec2::new(-a, a),
            Vec2::new(a, a),
            Vec2::new(a, -a),
            Vec2::new(-a, -a),
        ]),
        tangents: Some(vec![Vec4::new(1.0, 0.0, 0.0, 1.0); 4]),
        indices: Some(vec![0, 1, 2, 0, 2, 3]),
        mode: 4,
    };
    load_embedded(&TestGltf::single(p), "view-quad").unwrap()
}

/// A UV sphere of radius 1 with the analytic sphere's texel mapping at n_u = 4 on a
/// square map (n_v = 2): texel (4 W s, -2 H t), so tc = (4 s, -2 t).
fn mesh_sphere(nu: usize, nv: usize) -> Mesh {
    let p = uv_sphere(nu, nv, 1.0, |s, t| Vec2::new(4.0 * s, -2.0 * t));
    load_embedded(&TestGltf::single(p), &format!("view-sphere-{nu}")).unwrap()
}

fn on_mesh(m: Mesh, cam: Perspective) -> ShapeView {
    ShapeView {
        shape: Shape::mesh(Arc::new(m)),
        cam,
        pole_deg: POLE_DEG,
        dn: NormalDerivative::Analytic,
    }
}

/// A quad that covers the view is the plane: each pixel's centre texel, its one-pixel
/// differences and its frame are the plane view's to f32 rounding (the plane's dx are
/// the neighbours' hits on the plane, the mesh's the barycentric differentials on the
/// triangle's plane: the same numbers by another path, to 1e-3 texels and 1e-4 of |dx|
/// on texel coordinates below 3000, where f32 holds about 2e-4), and every method's
/// image is the plane's (to 1e-4 of its peak at 99% of the pixels; a tap's level or
/// probe may round the other way where the footprint sits on a level's boundary).
#[test]
fn a_quad_covering_the_view_is_the_plane() {
    let cam = Perspective {
        width: 40,
        height: 30,
        elevation_deg: 35.0,
        aniso: 4,
        ..Perspective::default()
    };
    let plane = ShapeView::plane(cam);
    let mesh = on_mesh(big_quad(60.0), cam);
    assert!(mesh.validate().is_ok());
    let (f, size) = (plane.frame(), (64, 64));
    let mut seen = 0;
    for py in 0..30 {
        for px in 0..40 {
            let (x, y) = (px as f32 + 0.5, py as f32 + 0.5);
            let (Some(a), Some(b)) = (plane.pixel(&f, size, x, y), mesh.pixel(&f, size, x, y))
            else {
                continue;
            };
            if !a.bounded {
                continue;
            }
            assert!(b.bounded, "{px},{py}");
            assert!(
                (a.texel - b.texel).length() < 1e-3,
                "{px},{py}: {} {}",
                a.texel,
                b.texel
            );
            for (da, db) in [(a.dx, b.dx), (a.dy, b.dy)] {
                assert!(
                    (da - db).length() < 1e-3 + 1e-4 * da.length(),
                    "{px},{py}: {da} {db}"
                );
            }
            let c = b.centre;
            assert!((c.t - Vec3::X).length() < 1e-6 && (c.b - Vec3::Y).length() < 1e-6);
            assert!((c.n - Vec3::Z).length() < 1e-6);
            assert_eq!((b.dndx, b.dndy), (Vec3::ZERO, Vec3::ZERO));
            assert!((a.to_eye - b.to_eye).length() < 1e-5);
            seen += 1;
        }
    }
    assert!(seen > 800, "{seen}");

    let p = prepared("builtin:bumps@64x64");
    let s = Shading {
        lobe: Lobe::Ggx,
        roughness: 0.3,
        ..Shading::default()
    };
    for entry in crate::methods::METHODS.iter().take(4) {
        let m = (entry.make)(&Default::default())
            .with_base(crate::methods::Base::Ggx { roughness: 0.3 });
        let baked = Baked::new(m, p.map.clone(), &p.footprints, usize::MAX, &|_| {});
        let a = method_on_shape(&p, &baked, &s, &plane);
        let b = method_on_shape(&p, &baked, &s, &mesh);
        let peak = a.data.iter().fold(0f32, |m, v| m.max(v.abs()));
        let close = a
            .data
            .chunks(3)
            .zip(b.data.chunks(3))
            .filter(|(x, y)| x.iter().zip(*y).all(|(u, v)| (u - v).abs() <= 1e-4 * peak))
            .count();
        assert!(
            close as f32 >= 0.99 * (40 * 30) as f32,
            "{}: {close} pixels of 1200 agree",
            entry.info.id
        );
    }
}

/// On a UV sphere of 256 x 128 quads the truth and the methods are the sphere's: with
/// the same camera, seeds and texel mapping, the reference P, its centred twin P0 and
/// fit's image agree with the analytic sphere's to 1% of the peak over the pixels that are edge pixels in neither, at 97% of them (the facets stand
/// 1 - cos(pi / 256) = 8e-5 of the radius inside the sphere and the interpolated normals
/// are within 1e-4 rad of the sphere's, so the texels met and the shading agree but
/// where a sample lands across a texel boundary: then under GGX 0.3 on the bumps one
/// pixel's mean moves by up to 20x, which is why the figure is a share of pixels, not an
/// RMS); with a flat map (the plain case, no texels to cross) P and P - P0 agree to 0.2%
/// and 2% relative RMS (measured 0.1% and 0.6%); a wrong sign of tc.y, a wrong tangent
/// plane or a missing differential is off by O(1) at most pixels. The edge pixels are
/// the sphere's but for a ring one pixel wide at the silhouette and the poles (at most
/// 2% of the pixels differ in being edge).
#[test]
fn a_fine_uv_sphere_is_the_sphere() {
    let cam = Perspective {
        width: 64,
        height: 48,
        elevation_deg: 20.0,
        distance: 4.0,
        fov_y_deg: 30.0,
        target: Vec2::ZERO,
        ..Perspective::default()
    };
    let analytic = ShapeView {
        shape: Shape::new(&sphere::INFO),
        cam,
        pole_deg: POLE_DEG,
        dn: NormalDerivative::Analytic,
    };
    let mesh = on_mesh(mesh_sphere(256, 128), cam);
    let p = prepared("builtin:bumps@64x64");
    let s = Shading {
        lobe: Lobe::Ggx,
        roughness: 0.3,
        ..Shading::default()
    };
    let ra = shape_reference(&p, &s, &analytic, 32, 11);
    let rb = shape_reference(&p, &s, &mesh, 32, 11);
    let both: Vec<bool> = ra
        .edge
        .iter()
        .zip(&rb.edge)
        .map(|(a, b)| a.is_none() && b.is_none())
        .collect();
    let counted = both.iter().filter(|b| **b).count();
    let differ = ra
        .edge
        .iter()
        .zip(&rb.edge)
        .filter(|(a, b)| a.is_none() != b.is_none())
        .count();
    assert!(counted > 600, "{counted} pixels in both");
    assert!(
        differ as f32 <= 0.02 * (64 * 48) as f32,
        "{differ} pixels edge in one only"
    );
    let rel = |a: &Planes, b: &Planes| {
        let (mut d2, mut g2) = (0f64, 0f64);
        for (i, m) in both.iter().enumerate() {
            if *m {
                for c in 0..3 {
                    let (x, y) = (a.data[i * 3 + c] as f64, b.data[i * 3 + c] as f64);
                    d2 += (x - y) * (x - y);
                    g2 += x * x;
                }
            }
        }
        (d2 / g2).sqrt()
    };
    // The share of the pixels where two images agree to 1% of the first one's peak.
    let agree = |a: &Planes, b: &Planes| {
        let peak = a.data.iter().fold(0f32, |m, v| m.max(v.abs()));
        let n = (0..64 * 48)
            .filter(|&i| both[i])
            .filter(|&i| {
                (0..3).all(|c| (a.data[i * 3 + c] - b.data[i * 3 + c]).abs() <= 0.01 * peak)
            })
            .count();
        n as f64 / counted as f64
    };
    let (a_p, a_p0) = (
        agree(&ra.image.mean, &rb.image.mean),
        agree(&ra.centred.mean, &rb.centred.mean),
    );
    let m = (crate::methods::fit::ENTRY.make)(&Default::default())
        .with_base(crate::methods::Base::Ggx { roughness: 0.3 });
    let baked = Baked::new(m, p.map.clone(), &p.footprints, usize::MAX, &|_| {});
    let a_fit = agree(
        &method_on_shape(&p, &baked, &s, &analytic),
        &method_on_shape(&p, &baked, &s, &mesh),
    );
    // The plain case: a flat map, where no texel boundary is crossed.
    let flat = prepared("builtin:flat@64x64");
    let (fa, fb) = (
        shape_reference(&flat, &s, &analytic, 32, 11),
        shape_reference(&flat, &s, &mesh, 32, 11),
    );
    let (e_p, e_g) = (
        rel(&fa.image.mean, &fb.image.mean),
        rel(&fa.geometric.mean, &fb.geometric.mean),
    );
    println!(
        "mesh vs sphere: pixels within 1% of the peak: P {a_p:.4}, P0 {a_p0:.4}, fit {a_fit:.4}; plain: P {e_p:.2e}, P - P0 {e_g:.2e}"
    );
    assert!(
        a_p > 0.97 && a_p0 > 0.97 && a_fit > 0.97,
        "{a_p} {a_p0} {a_fit}"
    );
    assert!(e_p < 2e-3 && e_g < 0.02, "{e_p} {e_g}");
}

/// Rays that meet the mesh's back faces miss, and the mesh's differential rays are the
/// first-order change of its texel coordinates: on a UV sphere of 64 x 32 quads, where
/// the pixel and its neighbours a twentieth of a pixel either side hit the same
/// triangle and n.v > 0.4, the central difference of their texels equals dx to 2% at
/// 98% of those pixels (the texel is affine on the triangle's plane, so what is left is
/// the perspective's second order over the one-pixel step, as on the analytic shapes'
/// test; a wrong barycentric or tangent plane is off by O(1)).
#[test]
fn a_mesh_pixels_differentials_are_its_texels_change() {
    let cam = Perspective {
        width: 64,
        height: 48,
        elevation_deg: 30.0,
        distance: 5.0,
        fov_y_deg: 30.0,
        target: Vec2::ZERO,
        ..Perspective::default()
    };
    let view = on_mesh(mesh_sphere(64, 32), cam);
    let f = view.frame();
    let size = (256, 256);
    let Some(m) = view.shape.mesh.clone() else {
        unreachable!()
    };
    let (mut good, mut all) = (0, 0);
    for py in 0..48 {
        for px in 0..64 {
            let (x, y) = (px as f32 + 0.5, py as f32 + 0.5);
            let Some(c) = view.pixel(&f, size, x, y) else {
                continue;
            };
            let tri = |x: f32, y: f32| {
                let (o, d) = view.ray(&f, x, y);
                m.intersect(o, d).hit().map(|h| h.tri)
            };
            let h = 0.05;
            let (Some(r), Some(l)) = (
                view.pixel(&f, size, x + h, y),
                view.pixel(&f, size, x - h, y),
            ) else {
                continue;
            };
            if !c.bounded
                || c.centre.n.dot(c.to_eye) < 0.4
                || tri(x + h, y) != tri(x, y)
                || tri(x - h, y) != tri(x, y)
            {
                continue;
            }
            let central = (r.texel - l.texel) / (2.0 * h);
            all += 1;
            if (central - c.dx).length() < 0.02 * c.dx.length() {
                good += 1;
            }
            assert!(
                c.dpdx
                    .dot(
                        m.surface_at(tri(x, y).unwrap(), Vec3::splat(1.0 / 3.0))
                            .n_tri
                    )
                    .abs()
                    < 1e-4 * c.dpdx.length().max(1e-6)
            );
        }
    }
    assert!(all > 300, "{all}");
    assert!(good as f32 > 0.98 * all as f32, "{good} of {all}");
    // From inside the sphere every ray meets a back face: nothing is drawn.
    let inside = on_mesh(
        mesh_sphere(16, 8),
        Perspective {
            distance: 0.5,
            ..cam
        },
    );
    let f = inside.frame();
    assert!((0..48).all(|py| (0..64).all(|px| {
        inside
            .pixel(&f, size, px as f32 + 0.5, py as f32 + 0.5)
            .is_none()
    })));
}
