use super::*;
use crate::render::cpu::{method_perspective, pixel_kernel};
use crate::shapes::{Shape, sphere, torus};

fn cam(w: usize, h: usize) -> Perspective {
    Perspective {
        width: w,
        height: h,
        ..Perspective::default()
    }
}

/// On the plane the view is today's: every pixel's kernel (taps, texel, viewer,
/// boundedness) is bit for bit [`pixel_kernel`]'s, under each lookup.
#[test]
fn on_the_plane_the_kernel_is_todays() {
    for lookup in crate::render::Lookup::ALL {
        let c = Perspective {
            lookup,
            aniso: 4,
            ..cam(40, 30)
        };
        let view = ShapeView::plane(c);
        let f = view.frame();
        let (mw, mh, levels) = (64, 64, 7);
        let mut seen = 0;
        for py in 0..c.height {
            for px in 0..c.width {
                let (x, y) = (px as f32 + 0.5, py as f32 + 0.5);
                let today = pixel_kernel(&c, x, y, mw, mh, levels, c.aniso);
                let here = view.kernel(&f, (mw, mh, levels), x, y);
                match (today, here) {
                    (None, None) => {}
                    (Some(k), Some((p, taps))) => {
                        assert_eq!(k.taps, taps, "{px},{py}");
                        assert_eq!(k.texel, p.texel);
                        assert_eq!(k.to_eye, p.to_eye);
                        assert_eq!(k.bounded, p.bounded);
                        assert_eq!(p.dndx, Vec3::ZERO);
                        seen += 1;
                    }
                    (a, b) => panic!("{px},{py}: {:?} vs {:?}", a.is_some(), b.is_some()),
                }
            }
        }
        assert!(seen > 600, "{seen}");
    }
}

/// On a sphere and a torus the one-pixel differences in texels are the first-order
/// change of the texel coordinates: the central difference of the hits a twentieth of a
/// pixel either side, (t(x + h) - t(x - h)) / 2h, equals dx up to a term of order h^2
/// (near the sphere's poles, where a pixel spans a hundred texels of u, the one-pixel
/// difference itself is off by 20%: the mapping is not linear over the pixel). dx is
/// pbrt's: the ray one pixel right met on the tangent plane, a forward difference there,
/// which departs from the derivative where the tangent plane is seen grazing (n.v below
/// 0.3: 2% at 0.33, 12% at 0.09, measured). Where n.v > 0.4 the two agree to 2% of |dx|
/// at at least 98% of the inner pixels (a wrong
/// (A^T A)^-1 A^T or a swapped sign is off by O(1); f32 texel coordinates of up to 1024
/// carry about 1e-4 each, 1e-3 over the step).
#[test]
fn differentials_predict_the_neighbours_texels() {
    for info in [&sphere::INFO, &torus::INFO] {
        let view = ShapeView {
            shape: Shape::new(info),
            cam: Perspective {
                distance: 6.0,
                elevation_deg: 30.0,
                fov_y_deg: 30.0,
                ..cam(96, 64)
            },
            pole_deg: POLE_DEG,
            dn: NormalDerivative::Analytic,
        };
        let f = view.frame();
        let size = (256, 256);
        let (mut good, mut all) = (0, 0);
        for py in 0..64 {
            for px in 0..96 {
                let (x, y) = (px as f32 + 0.5, py as f32 + 0.5);
                let Some(c) = view.pixel(&f, size, x, y) else {
                    continue;
                };
                let h = 0.05;
                let Some(r) = view.pixel(&f, size, x + h, y) else {
                    continue;
                };
                let Some(l) = view.pixel(&f, size, x - h, y) else {
                    continue;
                };
                if !c.bounded
                    || c.pole
                    || c.centre.n.dot(c.to_eye) < 0.4
                    || (r.centre.n - c.centre.n).length() > 0.2
                    || (l.centre.n - c.centre.n).length() > 0.2
                {
                    continue;
                }
                // The seam: texel x wraps at W n_u.
                let wrap = Vec2::new(256.0 * view.shape.tiles_u as f32, 0.0);
                let unwrap = |m: Vec2| {
                    [m, m - wrap, m + wrap]
                        .into_iter()
                        .min_by(|a, b| a.length().total_cmp(&b.length()))
                        .unwrap()
                };
                let central = (unwrap(r.texel - c.texel) + unwrap(c.texel - l.texel)) / (2.0 * h);
                all += 1;
                if (central - c.dx).length() < 0.02 * c.dx.length() {
                    good += 1;
                } else if std::env::var("DEBUG_CURVED").is_ok() {
                    eprintln!(
                        "{px},{py} v {:.3} n.v {:.3} err {:.3} dx {} central {}",
                        c.centre.v,
                        c.centre.n.dot(c.to_eye),
                        (central - c.dx).length() / c.dx.length(),
                        c.dx,
                        central
                    );
                }
                // dp/dx lies in the tangent plane.
                assert!(c.dpdx.dot(c.centre.n).abs() < 1e-4 * c.dpdx.length().max(1e-6));
            }
        }
        assert!(all > 400, "{}: {all}", info.id);
        assert!(
            good as f32 > 0.98 * all as f32,
            "{}: {good} of {all}",
            info.id
        );
    }
}

/// The two normal derivatives agree where N turns slowly: on a sphere about 100 pixels
/// across, the pixel difference of N at the neighbours' hits and the analytic dN/dx
/// agree to 10% of |dN/dx| where N faces the eye (n.v > 0.5): the forward difference is
/// the first-order term plus a second-order one of relative size about half a pixel
/// over the sphere's radius in pixels divided by n.v (0.5 / (49 x 0.5) = 0.02 at worst
/// here, up to the change of foreshortening; 0.06 was measured at n.v = 0.3).
#[test]
fn pixel_difference_of_n_agrees_with_the_analytic_one() {
    let mk = |dn| ShapeView {
        shape: Shape::new(&sphere::INFO),
        cam: Perspective {
            distance: 5.0,
            fov_y_deg: 30.0,
            ..cam(128, 128)
        },
        pole_deg: POLE_DEG,
        dn,
    };
    let (a, b) = (
        mk(NormalDerivative::Analytic),
        mk(NormalDerivative::PixelDifference),
    );
    let f = a.frame();
    let mut n = 0;
    for py in (20..108).step_by(7) {
        for px in (20..108).step_by(7) {
            let (x, y) = (px as f32 + 0.5, py as f32 + 0.5);
            let (Some(p), Some(q)) = (a.pixel(&f, (64, 64), x, y), b.pixel(&f, (64, 64), x, y))
            else {
                continue;
            };
            if p.pole || p.centre.n.dot(p.to_eye) < 0.5 {
                continue;
            }
            let e = (p.dndx - q.dndx).length() / p.dndx.length();
            assert!(e < 0.1, "{px},{py}: {} vs {}", p.dndx, q.dndx);
            n += 1;
        }
    }
    assert!(n > 30, "{n}");
}

/// On the plane a method's render on the shape is today's perspective render, bit for
/// bit (the frame is the world's, the taps the same).
#[test]
fn on_the_plane_a_method_renders_as_today() {
    let p = Prepared::new(crate::map::open("builtin:bumps@32x32", &Default::default()).unwrap());
    let s = Shading::default();
    let c = cam(32, 24);
    for entry in crate::methods::METHODS.iter().take(4) {
        let m = (entry.make)(&Default::default());
        let baked = Baked::new(m, p.map.clone(), &p.footprints, usize::MAX, &|_| {});
        let today = method_perspective(&p, &baked, &s, &c);
        let here = method_on_shape(&p, &baked, &s, &ShapeView::plane(c));
        assert_eq!(today.data, here.data, "{}", entry.info.id);
    }
}
