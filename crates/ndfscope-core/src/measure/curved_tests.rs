use super::*;
use crate::lobes::Lobe;
use crate::measure::reference::pixel_reference;
use crate::render::Perspective;
use crate::render::curved::{NormalDerivative, POLE_DEG};
use crate::shapes::{Shape, sphere};

fn prepared(name: &str) -> Prepared {
    Prepared::new(crate::map::open(name, &Default::default()).unwrap())
}

fn ggx(roughness: f32) -> Shading {
    Shading {
        lobe: Lobe::Ggx,
        roughness,
        kd: 0.3,
        ks: 1.0,
        ..Shading::default()
    }
}

/// A sphere of radius 1 spanning about `span` pixels of a `w` x `h` view (fov 30).
fn sphere_view(w: usize, h: usize, span: f32) -> ShapeView {
    let fov = 30f32;
    // The sphere's angular diameter 2 asin(R / d) over the pixels' fov / h.
    let half_angle = 0.5 * span * fov.to_radians() / h as f32;
    ShapeView {
        shape: Shape::new(&sphere::INFO),
        cam: Perspective {
            width: w,
            height: h,
            elevation_deg: 20.0,
            distance: 1.0 / half_angle.sin(),
            fov_y_deg: fov,
            ..Perspective::default()
        },
        pole_deg: POLE_DEG,
        dn: NormalDerivative::Analytic,
    }
}

/// The first value where `a` and `b` differ, named.
fn same(a: &[f32], b: &[f32], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}");
    if let Some(i) = a.iter().zip(b).position(|(x, y)| x != y) {
        panic!("{what}: value {i} (pixel {}): {} and {}", i / 3, a[i], b[i]);
    }
}

/// On the plane the shape's reference is today's pixel reference, bit for bit (the
/// same samples, seeds and texels; the frame is the world's), P0 is P, and the edge
/// pixels are today's horizon.
#[test]
fn on_the_plane_the_reference_is_todays() {
    let p = prepared("builtin:bumps@64x64");
    let s = ggx(0.3);
    let cam = Perspective {
        width: 48,
        height: 32,
        elevation_deg: 12.0,
        ..Perspective::default()
    };
    let today = pixel_reference(&p, &s, &cam, 8, 7);
    let here = shape_reference(&p, &s, &ShapeView::plane(cam), 8, 7);
    same(&today.image.mean.data, &here.image.mean.data, "P");
    same(
        &today.image.variance.data,
        &here.image.variance.data,
        "Var P",
    );
    // P0 needs the centre's frame: where the centre ray misses (an edge pixel) it is 0.
    let keep = |img: &Planes| -> Vec<f32> {
        img.data
            .chunks(3)
            .zip(here.mask())
            .filter(|(_, m)| *m)
            .flat_map(|(v, _)| v.to_vec())
            .collect()
    };
    same(&keep(&here.image.mean), &keep(&here.centred.mean), "P0");
    assert!(keep(&here.geometric.mean).iter().all(|v| *v == 0.0));
    assert_eq!(today.mask(), here.mask());
    assert!(
        today.horizon_pixels() > 0,
        "the view should reach the horizon"
    );
}

/// The independent check (the issue's): on the plain sphere under GGX at roughness 0.2,
/// the reference at 16 pixels spread over the disc equals a direct integration of the
/// pixel written here with its own intersection (the quadratic in f64) and shading
/// (Lambert and GGX's D(t) t from their formulas; a flat map's normal is N), 4096
/// uniform samples each. The tolerance is 4 standard errors of the difference, each
/// estimate's variance bounded by the direct samples' variance over its count (the
/// reference's stratified samples have less): a false failure has a chance of about
/// 16 x 6e-5.
#[test]
fn the_plain_sphere_reference_matches_a_direct_integration() {
    let p = prepared("builtin:flat@64x64");
    let s = ggx(0.2);
    let view = sphere_view(96, 64, 40.0);
    let spp = 4096;
    let r = shape_reference(&p, &s, &view, spp, 11);
    let (eye, right, up, forward) = view.frame();
    let l = s.l().as_dvec3();
    let alpha = (0.2f64 * 0.2).max(0.002);
    let shade = |px: f32, py: f32| -> Option<f64> {
        let d = view.cam.ray_dir(right, up, forward, px, py).as_dvec3();
        let o = eye.as_dvec3();
        // |o + t d|^2 = 1.
        let b = o.dot(d);
        let c = o.dot(o) - 1.0;
        let disc = b * b - c;
        if disc < 0.0 {
            return None;
        }
        let t = -b - disc.sqrt();
        if t <= 0.0 {
            return None;
        }
        let n = o + d * t;
        let v = (o - n).normalize();
        let h = (l + v).normalize();
        let nh = n.dot(h).max(0.0);
        let a2 = alpha * alpha;
        let q = (a2 - 1.0) * nh * nh + 1.0;
        let spec = a2 / (std::f64::consts::PI * q * q) * nh;
        let diff = n.dot(l).max(0.0) / std::f64::consts::PI;
        Some(s.kd as f64 * diff + s.ks as f64 * spec)
    };
    let mut rng = crate::render::Rng::new(5);
    let (w, h) = (96usize, 64usize);
    // Pixels of the disc: centre (48, 32), radius about 20; 16 on a 4 x 4 grid.
    let mut checked = 0;
    for gy in 0..4 {
        for gx in 0..4 {
            let (px, py) = (48 - 12 + gx * 8, 32 - 12 + gy * 8);
            let i = py * w + px;
            assert!(
                r.edge[i].is_none(),
                "pixel {px},{py} is an edge pixel: {:?}",
                r.edge[i]
            );
            let (mut sum, mut sum2) = (0.0f64, 0.0f64);
            for _ in 0..4096 {
                let x = px as f32 + rng.next_f32();
                let y = py as f32 + rng.next_f32();
                let v = shade(x, y).expect("an inner pixel's samples hit");
                sum += v;
                sum2 += v * v;
            }
            let mean = sum / 4096.0;
            let var = (sum2 / 4096.0 - mean * mean).max(0.0);
            let g = r.image.mean.data[i * 3] as f64;
            let tol = 4.0 * (var / 4096.0 + var / spp as f64).sqrt() + 1e-6 * mean.abs();
            assert!(
                (g - mean).abs() <= tol,
                "pixel {px},{py}: {g} vs {mean} (tol {tol})"
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 16);
    let _ = h;
}

/// On the plane (S = 0) the rules add nothing to a method's image: every rule but
/// godot's (S_n sees the map) and hdrp-projected's (it moves alpha^2 > 1/2 and adds the
/// texture variance) gives the method's own image to f32 rounding.
#[test]
fn on_the_plane_the_rules_add_nothing() {
    let p = prepared("builtin:bumps@64x64");
    let s = ggx(0.4);
    let view = ShapeView::plane(Perspective {
        width: 32,
        height: 24,
        elevation_deg: 40.0,
        ..Perspective::default()
    });
    let m = (crate::methods::fit::ENTRY.make)(&Default::default())
        .with_base(crate::methods::Base::Ggx { roughness: 0.4 });
    let baked = Baked::new(m, p.map.clone(), &p.footprints, usize::MAX, &|_| {});
    let lobes = method_lobes(&p, &baked, &s, &view);
    let own = own_image(&lobes, (32, 24));
    let s_n = shading_normal_spread(&lobes, 32);
    for r in GSAA_RULES {
        let img = widened_image(&lobes, &s_n, (32, 24), s.ks, Widen::Rule(r)).unwrap();
        let d = crate::measure::metrics::max_abs_error(&own, &img);
        if r.id == "gsaa-godot" {
            assert!(d > 1e-3, "godot's limiter sees the map: {d}");
        } else if r.id != "gsaa-hdrp-projected" {
            assert!(d < 1e-4, "{}: {d}", r.id);
        }
    }
}

/// On the plain sphere the family's floor is at most every rule's error (its c is
/// fitted against the same reference, and no rule of the form alpha^2 + c S does better
/// on the view), and the floor lowers the error relative to no rule.
#[test]
fn the_floor_is_at_most_every_rules_error_on_the_plain_sphere() {
    let p = prepared("builtin:flat@64x64");
    let s = ggx(0.2);
    let view = sphere_view(96, 64, 48.0);
    let r = shape_reference(&p, &s, &view, 64, 3);
    let f = shape_footprint_reference(&p, &s, &view, 64, 4);
    let m = (crate::methods::fit::ENTRY.make)(&Default::default())
        .with_base(crate::methods::Base::Ggx { roughness: 0.2 });
    let baked = Baked::new(m, p.map.clone(), &p.footprints, usize::MAX, &|_| {});
    let (fig, lobes) = method_figures(&p, &s, &view, &r, &f, &baked, GSAA_RULES);
    let mask = r.mask();
    let floor = family_floor(&lobes, (96, 64), s.ks, &r.image, &f, &mask).unwrap();
    assert!(floor.c > 0.0, "{floor:?}");
    let none = fig.geometric_aa[0].total.rel_rmse;
    assert!(floor.total.rel_rmse < none, "{floor:?} vs none {none}");
    for g in &fig.geometric_aa {
        // The floor minimises the raw squared error; the debiased figure subtracts the
        // same constant (Var P) from every candidate, so the order holds to rounding.
        assert!(
            floor.total.rel_rmse <= g.total.rel_rmse + 1e-9,
            "{}: {} < floor {:?}",
            g.rule,
            g.total.rel_rmse,
            floor
        );
    }
    let geometric = debiased_rel_rms_of_difference(&r.geometric, &r.image, &mask);
    assert!(
        geometric.rel_rmse > 0.01,
        "curvature spreads the normals: {geometric:?}"
    );
}

/// The method's own image made from its lobes is its render on the shape
/// ([`crate::render::curved::method_on_shape`]) to f32 rounding (the same taps, the
/// terms summed in another order), on the plane and on a sphere, for a method whose
/// parameters filter linearly and one that blends evaluated lobes.
#[test]
fn the_lobes_give_the_methods_own_image() {
    let p = prepared("builtin:bumps@64x64");
    let s = ggx(0.3);
    let c = Perspective {
        width: 48,
        height: 32,
        elevation_deg: 25.0,
        ..Perspective::default()
    };
    for view in [ShapeView::plane(c), sphere_view(48, 32, 24.0)] {
        for entry in [
            &crate::methods::linear::ENTRY,
            &crate::methods::vmf::ENTRY,
            &crate::methods::fit::ENTRY,
        ] {
            let m = (entry.make)(&Default::default())
                .with_base(crate::methods::Base::Ggx { roughness: 0.3 });
            let baked = Baked::new(m, p.map.clone(), &p.footprints, usize::MAX, &|_| {});
            let lobes = method_lobes(&p, &baked, &s, &view);
            let own = own_image(&lobes, (48, 32));
            let render = crate::render::curved::method_on_shape(&p, &baked, &s, &view);
            let peak = render.data.iter().fold(0.0f32, |a, b| a.max(*b));
            let d = crate::measure::metrics::max_abs_error(&render, &own);
            assert!(
                d <= 1e-5 * peak.max(1.0),
                "{} on {}: {d} (peak {peak})",
                entry.info.id,
                view.shape.info.id
            );
        }
    }
}
