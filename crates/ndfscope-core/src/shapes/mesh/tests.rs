//! The mesh's geometry: the BVH against brute force, watertightness, culling, node
//! transforms, the frame and its derivatives, MikkTSpace's orientation. Loading and
//! refusals are in tests_load.rs.

use std::f32::consts::{PI, TAU};

use glam::{Quat, Vec2, Vec3};

use super::tests_gltf::{
    TestGltf, TestNode, bumpy_grid, load_embedded, quad, sphere_point, temp_dir, uv_sphere,
};
use super::{Mesh, MeshIntersection};
use crate::numerics::rng::Rng;

fn unit(rng: &mut Rng) -> Vec3 {
    loop {
        let v = Vec3::new(
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
        );
        let l = v.length();
        if l > 1e-3 && l <= 1.0 {
            return v / l;
        }
    }
}

fn equirect(s: f32, t: f32) -> Vec2 {
    Vec2::new(s, 1.0 - t)
}

/// The sphere mesh of `nu` x `nv` quads, radius 1, as an embedded .gltf.
fn sphere_mesh(nu: usize, nv: usize, tag: &str) -> Mesh {
    load_embedded(&TestGltf::single(uv_sphere(nu, nv, 1.0, equirect)), tag).unwrap()
}

/// Compares the BVH's nearest hit with brute force on `n` rays; returns the hits.
fn compare(m: &Mesh, rays: impl Iterator<Item = (Vec3, Vec3)>) -> (usize, usize) {
    let (mut n, mut hits) = (0, 0);
    for (o, d) in rays {
        let a = m.nearest(o, d);
        let b = m.nearest_brute_force(o, d);
        assert_eq!(a, b, "ray {o} {d}");
        n += 1;
        hits += a.is_some() as usize;
    }
    (n, hits)
}

#[test]
fn the_bvh_finds_the_brute_force_nearest_hit_gltf_and_glb() {
    let g = TestGltf::single(uv_sphere(64, 32, 1.0, equirect));
    let dir = temp_dir("bvh");
    let (pg, pb) = (dir.join("sphere.gltf"), dir.join("sphere.glb"));
    std::fs::write(&pg, g.embedded()).unwrap();
    std::fs::write(&pb, g.glb()).unwrap();
    let a = Mesh::load(&pg).unwrap();
    let b = Mesh::load(&pb).unwrap();
    assert_eq!(a.triangle_count(), 64 * 32 * 2 - 2 * 64);
    assert_eq!(a.triangle_count(), b.triangle_count());
    for t in 0..a.triangle_count() as u32 {
        assert_eq!(a.triangle(t), b.triangle(t));
    }
    let mut rng = Rng::new(7);
    // From outside towards points near the sphere, and from inside.
    let outside = (0..20000).map(|_| {
        let o = unit(&mut rng) * rng.range(1.5, 4.0);
        let target = unit(&mut rng) * rng.range(0.0, 1.3);
        (o, (target - o).normalize())
    });
    let (n, hits) = compare(&a, outside.collect::<Vec<_>>().into_iter());
    assert!(hits > n / 2, "{hits} of {n}");
    let inside = (0..3000).map(|_| (unit(&mut rng) * rng.range(0.0, 0.9), unit(&mut rng)));
    let (n, hits) = compare(&b, inside.collect::<Vec<_>>().into_iter());
    assert_eq!(hits, n, "every ray from inside meets the closed sphere");
}

#[test]
fn the_bvh_finds_the_brute_force_nearest_hit_in_a_triangle_soup() {
    // Overlapping random triangles of every size, and many copies of one triangle
    // (equal centroids: the median split) with equal t (ties to the lower index).
    let mut rng = Rng::new(11);
    let mut p = super::tests_gltf::TestPrim {
        mode: 4,
        ..Default::default()
    };
    let mut pos = Vec::new();
    for k in 0..3000 {
        let c = Vec3::new(
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
        );
        let s = if k % 10 == 0 { 0.8 } else { 0.05 };
        for _ in 0..3 {
            pos.push(c + unit(&mut rng) * s);
        }
    }
    let same = [
        Vec3::new(0.0, 0.0, 2.0),
        Vec3::new(0.3, 0.0, 2.0),
        Vec3::new(0.0, 0.3, 2.0),
    ];
    for _ in 0..500 {
        pos.extend(same);
    }
    p.texcoords = Some(pos.iter().map(|q| q.truncate()).collect());
    p.positions = pos;
    let m = load_embedded(&TestGltf::single(p), "soup").unwrap();
    // 500 coincident triangles make a deep tree: its traversal stack is as deep.
    let (depth, stack) = m.bvh.depth();
    assert!(stack > depth, "depth {depth}, stack {stack}");
    let rays = (0..5000).map(|_| {
        let o = unit(&mut rng) * 3.0;
        let t = Vec3::new(
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 2.2),
        );
        (o, (t - o).normalize())
    });
    let (n, hits) = compare(&m, rays.collect::<Vec<_>>().into_iter());
    assert!(hits > n / 4, "{hits} of {n}");
    // Straight down through the stack of copies: the lowest index of the 500.
    let h = m.nearest(Vec3::new(0.05, 0.05, 5.0), Vec3::NEG_Z).unwrap();
    assert_eq!(h.tri, 3000);
    assert_eq!(
        m.nearest_brute_force(Vec3::new(0.05, 0.05, 5.0), Vec3::NEG_Z)
            .unwrap()
            .tri,
        3000
    );
}

#[test]
fn rays_through_shared_edges_and_vertices_never_slip_through() {
    let n = 48;
    let m = load_embedded(&TestGltf::single(bumpy_grid(n)), "watertight").unwrap();
    let mut rng = Rng::new(3);
    let h = |x: f32, y: f32| 0.05 * (7.0 * x).sin() * (5.0 * y).cos();
    let at = |i: usize, j: usize| {
        let (x, y) = (i as f32 / n as f32, j as f32 / n as f32);
        Vec3::new(x, y, h(x, y))
    };
    let (mut rays, mut misses, mut culled_misses) = (0, 0, 0);
    for j in 1..n {
        for i in 1..n {
            let v = at(i, j);
            // The vertex itself, and points on the edges to its right, above, and on the
            // diagonal (both directions of the alternating diagonals).
            let mut targets = vec![v];
            for k in 1..4 {
                let f = k as f32 / 4.0;
                targets.push(v.lerp(at(i + 1, j), f));
                targets.push(v.lerp(at(i, j + 1), f));
                targets.push(v.lerp(at(i + 1, j + 1), f));
                targets.push(at(i + 1, j).lerp(at(i, j + 1), f));
            }
            for t in targets {
                // Steeper than the surface's steepest slope (0.35, 19 degrees), so that
                // the ray crosses it at the target and does not merely touch a crease
                // there (a grazing ray from outside the grid may arrive below it and
                // touch an edge from underneath: a true miss).
                let up = loop {
                    let u = unit(&mut rng);
                    if u.z.abs() > 0.5 {
                        break u * u.z.signum();
                    }
                };
                let o = t + up * rng.range(0.5, 3.0);
                rays += 1;
                if m.intersect(o, t - o) == MeshIntersection::Miss {
                    misses += 1;
                }
                // From below: the back faces, culled, but never a miss.
                let o = t - up * rng.range(0.5, 3.0);
                if m.intersect(o, t - o) == MeshIntersection::Miss {
                    culled_misses += 1;
                }
            }
        }
    }
    assert_eq!((misses, culled_misses), (0, 0), "of {rays} rays each way");
    assert_eq!(rays, 47 * 47 * 13);
}

#[test]
fn back_faces_are_culled_and_told_from_misses() {
    let m = sphere_mesh(32, 16, "cull");
    let h = m.intersect(Vec3::new(0.0, 0.0, 5.0), Vec3::NEG_Z);
    let MeshIntersection::Hit(hit) = h else {
        panic!("{h:?}")
    };
    // The north pole's cap lies at z = 1 exactly (its vertex), below it at the sides.
    assert!((hit.t - 4.0).abs() < 0.02, "{}", hit.t);
    assert_eq!(h.to_intersection(), crate::shapes::Intersection::Hit(hit.t));
    let s = m.surface(&hit);
    assert!(s.n_tri.dot(Vec3::NEG_Z) < 0.0);
    let c = m.intersect(Vec3::ZERO, Vec3::new(0.3, 0.2, 0.9).normalize());
    assert!(matches!(c, MeshIntersection::Culled(_)), "{c:?}");
    assert_eq!(c.to_intersection(), crate::shapes::Intersection::Culled);
    assert_eq!(c.hit(), None);
    let miss = m.intersect(Vec3::new(0.0, 0.0, 5.0), Vec3::Z);
    assert_eq!(miss, MeshIntersection::Miss);
    assert_eq!(miss.to_intersection(), crate::shapes::Intersection::Miss);
    // Degenerate rays miss.
    assert_eq!(
        m.intersect(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO),
        MeshIntersection::Miss
    );
    assert_eq!(m.intersect(Vec3::NAN, Vec3::Z), MeshIntersection::Miss);
}

#[test]
fn node_transforms_place_positions_normals_and_tangents() {
    // Root: translate (1, 2, 3); child: rotate 90 degrees about z and scale 2.
    let q = Quat::from_rotation_z(PI / 2.0);
    let mut g = TestGltf::single(quad());
    g.nodes = vec![
        TestNode {
            translation: Some([1.0, 2.0, 3.0]),
            children: vec![1],
            ..Default::default()
        },
        TestNode {
            mesh: Some(0),
            rotation: Some(q.to_array()),
            scale: Some([2.0, 2.0, 2.0]),
            ..Default::default()
        },
        // A matrix node (column-major): translate (5, 0, 0).
        TestNode {
            mesh: Some(0),
            matrix: Some([
                1., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1., 0., 5., 0., 0., 1.,
            ]),
            ..Default::default()
        },
    ];
    g.roots = vec![0, 2];
    let m = load_embedded(&g, "nodes").unwrap();
    assert_eq!(m.triangle_count(), 4);
    // Local (0.25, 0.5, 0) -> scaled (0.5, 1, 0) -> rotated (-1, 0.5, 0) -> (0, 2.5, 3).
    let h = m
        .intersect(Vec3::new(0.0, 2.5, 10.0), Vec3::NEG_Z)
        .hit()
        .unwrap();
    assert!((h.t - 7.0).abs() < 1e-5, "{}", h.t);
    let s = m.surface(&h);
    assert!((s.point.p - Vec3::new(0.0, 2.5, 3.0)).length() < 1e-5);
    assert!((s.tc - Vec2::new(0.25, 0.5)).length() < 1e-6, "{}", s.tc);
    assert!((s.point.t - Vec3::Y).length() < 1e-6, "T = {}", s.point.t);
    assert!((s.point.n - Vec3::Z).length() < 1e-6);
    assert!((s.point.b + Vec3::X).length() < 1e-6, "B = {}", s.point.b);
    // The texcoords' Jacobian: tc.x grows along T over 2 units, tc.y falls along B.
    assert!(
        (s.point.dpdu - 2.0 * Vec3::Y).length() < 1e-5,
        "{}",
        s.point.dpdu
    );
    assert!(
        (s.point.dpdv - 2.0 * Vec3::X).length() < 1e-5,
        "{}",
        s.point.dpdv
    );
    let h = m
        .intersect(Vec3::new(5.5, 0.5, 1.0), Vec3::NEG_Z)
        .hit()
        .unwrap();
    assert!((m.surface(&h).point.p - Vec3::new(5.5, 0.5, 0.0)).length() < 1e-6);
}

#[test]
fn normals_go_by_the_inverse_transpose_and_mirrors_keep_fronts_and_bitangents() {
    // The unit sphere scaled by (2, 1, 1): the ellipsoid x^2/4 + y^2 + z^2 = 1, whose
    // normal at (2x, y, z) is along (x / 2, y, z).
    let mut g = TestGltf::single(uv_sphere(16, 8, 1.0, equirect));
    g.nodes[0].scale = Some([2.0, 1.0, 1.0]);
    let m = load_embedded(&g, "ellipsoid").unwrap();
    for tri in (0..m.triangle_count() as u32).step_by(7) {
        let s = m.surface_at(tri, Vec3::X);
        let p = s.point.p;
        let want = Vec3::new(p.x / 4.0, p.y, p.z).normalize();
        assert!(
            (s.point.n - want).length() < 1e-5,
            "{} vs {want}",
            s.point.n
        );
    }
    // A mirror (det < 0): the quad at x in [-1, 0], still facing +z counter-clockwise,
    // T = M x = -x and B = M y = y (w negated).
    let mut g = TestGltf::single(quad());
    g.nodes[0].scale = Some([-1.0, 1.0, 1.0]);
    let m = load_embedded(&g, "mirror").unwrap();
    let h = m.intersect(Vec3::new(-0.3, 0.6, 1.0), Vec3::NEG_Z);
    let MeshIntersection::Hit(h) = h else {
        panic!("a mirrored front face was culled: {h:?}")
    };
    let s = m.surface(&h);
    assert_eq!(s.w, -1.0);
    assert!((s.point.t + Vec3::X).length() < 1e-6, "{}", s.point.t);
    assert!((s.point.b - Vec3::Y).length() < 1e-6, "{}", s.point.b);
    assert!((s.tc - Vec2::new(0.3, 0.4)).length() < 1e-6, "{}", s.tc);
    let from_below = m.intersect(Vec3::new(-0.3, 0.6, -1.0), Vec3::Z);
    assert!(matches!(from_below, MeshIntersection::Culled(_)));
}

/// The analytic frame of the sphere at (s, t): dp/ds, dp/dt, east and north.
fn sphere_derivatives(s: f32, t: f32) -> (Vec3, Vec3) {
    let h = 1e-3;
    let ds = (sphere_point(1.0, s + h, t) - sphere_point(1.0, s - h, t)) / (2.0 * h);
    let dt = (sphere_point(1.0, s, t + h) - sphere_point(1.0, s, t - h)) / (2.0 * h);
    (ds, dt)
}

#[test]
fn the_frame_is_orthonormal_and_its_derivatives_match_the_parametrisation() {
    let m = sphere_mesh(96, 48, "frame");
    let mut rng = Rng::new(5);
    let (mut checked, mut worst, mut worst_n) = (0, 0.0f32, 0.0f32);
    for _ in 0..3000 {
        let o = unit(&mut rng) * 3.0;
        let Some(h) = m.intersect(o, -o.normalize()).hit() else {
            continue;
        };
        let s = m.surface(&h);
        let sp = s.point;
        assert!((sp.t.length() - 1.0).abs() < 1e-5 && (sp.n.length() - 1.0).abs() < 1e-5);
        assert!(sp.t.dot(sp.n).abs() < 1e-5, "T.N = {}", sp.t.dot(sp.n));
        assert!((sp.b - s.w * sp.n.cross(sp.t)).length() < 1e-6);
        assert_eq!((sp.u, sp.v), (s.tc.x, s.tc.y));
        // Exact: dn is the derivative of N along db, bary_of inverts dp.
        let db = Vec3::new(-0.3, 0.1, 0.2) * 1e-3;
        let n2 = m.surface_at(h.tri, h.b + db).point.n;
        let n0 = m.surface_at(h.tri, h.b - db).point.n;
        let fd = (n2 - n0) / 2.0;
        assert!(
            (s.dn(db) - fd).length() < 1e-3 * fd.length() + 1e-7,
            "{} vs {fd}",
            s.dn(db)
        );
        assert!((s.bary_of(sp.p + s.dp(db)) - (h.b + db)).length() < 1e-5);
        // A differential ray beside the hit's, on the triangle's plane.
        let (o2, d2) = (o + sp.t * 1e-3, -o.normalize());
        let q = s.plane_hit(o2, d2).unwrap();
        assert!((q - (o2 + d2 * (q - o2).length())).length() < 1e-5);
        let (db, dtc, dn) = s.differentials(q);
        let s2 = m.surface_at(h.tri, h.b + db);
        assert!((s2.tc - s.tc - dtc).length() < 1e-6, "{dtc}");
        assert!((s2.point.n - sp.n - dn).length() < 0.05 * dn.length() + 1e-6);
        assert_eq!(s.plane_hit(o2, -d2), None);
        // Against the parametrisation (tc = (s, 1 - t)), away from the poles.
        let (ps, pt) = (s.tc.x, 1.0 - s.tc.y);
        let lat = PI * (pt - 0.5);
        if lat.abs() > 1.1 || !s.uv_jacobian {
            continue;
        }
        let (ds, dt) = sphere_derivatives(ps, pt);
        // dp/d(tc.x) = dp/ds, dp/d(tc.y) = -dp/dt; dN likewise (N = p on the unit sphere).
        // A flat triangle's Jacobian is its chord's, constant over it: off the tangent
        // by about a cell's angle h = pi / 48 in direction, and in length by the change
        // of |dp/ds| = 2 pi cos(lat) over a row, h tan|lat|. The error over that bound.
        let bound = PI / 48.0 * (1.0 + lat.abs().tan());
        let rel = |a: Vec3, b: Vec3| (a - b).length() / b.length() / bound;
        worst = worst.max(rel(sp.dpdu, ds)).max(rel(sp.dpdv, -dt));
        worst_n = worst_n.max(rel(sp.dndu, ds)).max(rel(sp.dndv, -dt));
        // T along dp/d(tc.x), B up the image (along -dp/d(tc.y) = north).
        assert!(
            sp.t.dot(ds.normalize()) > 0.999,
            "T {} vs {}",
            sp.t,
            ds.normalize()
        );
        assert!(
            sp.b.dot(dt.normalize()) > 0.999,
            "B {} vs {}",
            sp.b,
            dt.normalize()
        );
        checked += 1;
    }
    assert!(checked > 1000, "{checked}");
    eprintln!("dp over {checked} hits: worst error / bound {worst}, dN {worst_n}");
    assert!(worst < 1.0 && worst_n < 1.0, "{worst} {worst_n}");
}

/// MikkTSpace on the sphere without TANGENT, texcoords by `tc`: at every vertex of a
/// triangle away from the poles, T and B against the analytic `want(s, t)` (east and
/// north), w against `w`.
fn check_mikktspace(
    tc: fn(f32, f32) -> Vec2,
    w: f32,
    want: fn(Vec3, Vec3) -> (Vec3, Vec3),
    tag: &str,
) {
    let (nu, nv) = (128, 64);
    let m = load_embedded(&TestGltf::single(uv_sphere(nu, nv, 1.0, tc)), tag).unwrap();
    assert!(
        m.notes.iter().any(|n| n.contains("MikkTSpace")),
        "{:?}",
        m.notes
    );
    let (mut worst_t, mut worst_b, mut corners) = (1.0f32, 1.0f32, 0);
    for tri in 0..m.triangle_count() as u32 {
        let ps = m.triangle(tri);
        let ts = m.triangle_tangents(tri);
        let ns = m.triangle_normals(tri);
        for k in 0..3 {
            let p = ps[k];
            let lat = p.z.clamp(-1.0, 1.0).asin();
            if lat.abs() > 70f32.to_radians() {
                continue;
            }
            let lon = p.y.atan2(p.x);
            let (s, t) = ((lon / TAU).rem_euclid(1.0), lat / PI + 0.5);
            let (ds, dt) = sphere_derivatives(s, t);
            let (wt, wb) = want(ds.normalize(), dt.normalize());
            assert_eq!(ts[k].w, w, "w at {p}");
            let tt = ts[k].truncate();
            let b = ts[k].w * ns[k].cross(tt);
            worst_t = worst_t.min(tt.dot(wt));
            worst_b = worst_b.min(b.dot(wb));
            corners += 1;
        }
    }
    assert!(corners > 20000);
    // 2 degrees (a vertex's tangent averages its triangles').
    let tol = 2f32.to_radians().cos();
    eprintln!("{tag}: worst cos {worst_t} {worst_b}");
    assert!(
        worst_t > tol && worst_b > tol,
        "{tag}: cos {worst_t} {worst_b}"
    );
}

#[test]
fn mikktspace_tangents_follow_the_texcoords_on_gltf_top_left_origin() {
    // The image's top row at the north pole: T east, B north (up the image), w = +1.
    check_mikktspace(|s, t| Vec2::new(s, 1.0 - t), 1.0, |e, n| (e, n), "mikk");
    // Mirrored in x (tc.x = 1 - s): T west, B still north, w = -1.
    check_mikktspace(
        |s, t| Vec2::new(1.0 - s, 1.0 - t),
        -1.0,
        |e, n| (-e, n),
        "mikk-mirror-x",
    );
    // Mirrored in y (the top row at the south pole): T east, B south, w = -1.
    check_mikktspace(Vec2::new, -1.0, |e, n| (e, -n), "mikk-mirror-y");
}

/// `normalise` puts the box's centre at the origin and the farthest vertex at 1, turns
/// glTF's +Y up to +Z (and its front +Z to -y), moves every hit with it (a ray moved,
/// scaled and turned the same way meets the same triangle at the same barycentrics,
/// with the normal turned and the same texcoords), and the rebuilt BVH still finds the
/// brute-force nearest hit.
#[test]
fn normalise_centres_and_scales_and_keeps_the_hits() {
    let p = uv_sphere(32, 16, 3.0, equirect);
    let shifted = super::tests_gltf::TestPrim {
        positions: p
            .positions
            .iter()
            .map(|q| *q + Vec3::new(5.0, -2.0, 1.0))
            .collect(),
        ..p
    };
    let g = TestGltf::single(shifted);
    let before = load_embedded(&g, "normalise-a").unwrap();
    let mut after = load_embedded(&g, "normalise-b").unwrap();
    assert_eq!(after.placement(), None);
    let (c, s) = after.normalise();
    assert_eq!(after.placement(), Some((c, s)));
    assert!((c - Vec3::new(5.0, -2.0, 1.0)).length() < 1e-4, "{c}");
    assert!((s - 1.0 / 3.0).abs() < 1e-5, "{s}");
    let (lo, hi) = after.bounds();
    assert!(((lo + hi) * 0.5).length() < 1e-3 && (hi - lo).max_element() <= 2.0 + 1e-3);
    let far = (0..after.triangle_count() as u32)
        .flat_map(|t| after.triangle(t))
        .map(|q| q.length())
        .fold(0f32, f32::max);
    assert!((far - 1.0).abs() < 1e-5, "{far}");
    let mut rng = Rng::new(3);
    let rays: Vec<(Vec3, Vec3)> = (0..4000)
        .map(|_| {
            let o = unit(&mut rng) * rng.range(1.5, 4.0);
            let target = unit(&mut rng) * rng.range(0.0, 1.2);
            (o, (target - o).normalize())
        })
        .collect();
    let (n, hits) = compare(&after, rays.iter().copied());
    assert!(hits > n / 3, "{hits} of {n}");
    // The inverse turn: (x, y, z) -> (x, z, -y).
    let back = |v: Vec3| Vec3::new(v.x, v.z, -v.y);
    assert_eq!(
        back(super::y_up_to_z_up(Vec3::new(1.0, 2.0, 3.0))),
        Vec3::new(1.0, 2.0, 3.0)
    );
    assert_eq!(super::y_up_to_z_up(Vec3::Y), Vec3::Z, "glTF's up is +z");
    assert_eq!(
        super::y_up_to_z_up(Vec3::Z),
        -Vec3::Y,
        "glTF's front faces -y"
    );
    for (o, d) in rays {
        let (Some(a), Some(b)) = (
            before.nearest(c + back(o) / s, back(d)),
            after.nearest(o, d),
        ) else {
            continue;
        };
        assert_eq!(a.tri, b.tri);
        assert!((a.b - b.b).abs().max_element() < 1e-3, "{} {}", a.b, b.b);
        let (sa, sb) = (before.surface(&a), after.surface(&b));
        assert!((super::y_up_to_z_up(sa.point.n) - sb.point.n).length() < 1e-4);
        assert!((super::y_up_to_z_up(sa.point.t) - sb.point.t).length() < 1e-4);
        assert!((sa.tc - sb.tc).length() < 1e-4);
    }
}
