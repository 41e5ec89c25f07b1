//! The GPU's panes on shapes (`View::Shape`) against `render::curved::method_on_shape`,
//! part of tests/gpu.rs (one test binary, one device).
//!
//! Tolerances: the methods' (tests/gpu.rs's header: max |GPU - CPU| <= 1e-3 * peak +
//! 1e-4, relative RMSE < 1e-3; with EWA 0.5% of the values may be beyond the bound, as
//! `ewa_allowance` says), with one more allowance: the silhouette. Where the centre ray
//! grazes the shape the GPU's f32 root and the CPU's may fall on either side of hit and
//! miss, and where the differential rays graze the tangent plane, on either side of a
//! bounded footprint and the pyramid's top: a pixel whose CPU hit, or bounded footprint,
//! differs from one of its four neighbours' (a silhouette pixel) may be beyond the
//! bound, and those are counted and left out of the RMSE. At most
//! [`SILHOUETTE_ALLOWANCE`] of a pane's silhouette pixels may be (seen on lavapipe: none
//! of the 49,602 silhouette pixels of the 168 panes; with the probes max |GPU - CPU| at
//! most 1.2e-4 of the peak and relative RMSE at most 7.3e-5, with EWA 9.0e-4 and 4.3e-4
//! with at most one pixel a pane beyond the bound).

use super::{camera, compare, context, desc, draw, ewa_allowance, shading, surface, surface_with};
use glam::Vec3;
use ndfscope_core::lobes::{Lobe, Shading};
use ndfscope_core::methods::{Base, MethodSettings, by_id};
use ndfscope_core::planes::Planes;
use ndfscope_core::render::curved::{NormalDerivative, POLE_DEG, ShapeView, method_on_shape};
use ndfscope_core::render::{Lookup, Perspective, Prepared};
use ndfscope_core::shapes::{SHAPES, Shape};
use ndfscope_gpu::{GpuRenderer, Light, PaneDesc, PaneSource, View};

/// The fraction of a pane's silhouette pixels that may be beyond the bound.
const SILHOUETTE_ALLOWANCE: f64 = 0.01;

/// The methods held to the CPU on every shape: linear, gaussian, sh, vmf (blends its
/// evaluated taps), lean, fit and an engine rule.
const SHAPE_METHODS: [&str; 7] = ["linear", "gaussian", "sh", "vmf", "lean", "fit", "filament"];

/// The light of `view`'s pane: the shading's, but on the cylinder, whose normals are
/// horizontal, a light from below the horizon on the eye's side, so that its highlight
/// shows (the camera sees it from above).
fn lit(view: &ShapeView, s: &Shading) -> Shading {
    match view.shape.info.id {
        "cylinder" => Shading {
            light: Vec3::new(0.3, -0.8, -0.45),
            ..*s
        },
        _ => *s,
    }
}

/// Every shape of `SHAPES` at its defaults, seen from 30 degrees above its equator.
fn views() -> Vec<ShapeView> {
    SHAPES
        .iter()
        .map(|info| ShapeView {
            shape: Shape::new(info),
            cam: Perspective {
                elevation_deg: 30.0,
                azimuth_deg: 20.0,
                ..camera()
            },
            pole_deg: POLE_DEG,
            dn: NormalDerivative::Analytic,
        })
        .collect()
}

/// Per pixel, whether it lies on the silhouette: its CPU centre hit or bounded footprint
/// differs from one of its four neighbours'.
fn silhouette(view: &ShapeView, p: &Prepared) -> (Vec<bool>, usize) {
    let (w, h) = (view.cam.width, view.cam.height);
    let f = view.frame();
    let state: Vec<u8> = (0..w * h)
        .map(|i| {
            let (x, y) = ((i % w) as f32 + 0.5, (i / w) as f32 + 0.5);
            match view.pixel(&f, (p.map.width, p.map.height), x, y) {
                None => 0,
                Some(c) if !c.bounded => 1,
                Some(_) => 2,
            }
        })
        .collect();
    let hits = state.iter().filter(|s| **s > 0).count();
    let at = |x: i64, y: i64| {
        (x >= 0 && y >= 0 && x < w as i64 && y < h as i64)
            .then(|| state[y as usize * w + x as usize])
    };
    let edge = (0..w * h)
        .map(|i| {
            let (x, y) = ((i % w) as i64, (i / w) as i64);
            [(1, 0), (-1, 0), (0, 1), (0, -1)]
                .iter()
                .any(|(dx, dy)| at(x + dx, y + dy).is_some_and(|s| s != state[i]))
        })
        .collect();
    (edge, hits)
}

/// The methods' bound on `got` against `want` but at silhouette pixels (counted, left out
/// of the RMSE); a fraction `far` of the other values may be beyond it. Returns (max
/// error of the others, rel RMSE, peak, silhouette pixels beyond, silhouette pixels).
fn assert_shape_close(
    what: &str,
    got: &Planes,
    want: &Planes,
    edge: &[bool],
    far: f64,
) -> (f32, f64, f32, usize, usize) {
    let (_, _, peak) = compare(got, want);
    let bound = 1e-3 * peak + 1e-4;
    let (mut beyond_edge, mut beyond) = (0usize, 0usize);
    let (mut max_err, mut se, mut sr) = (0.0f32, 0.0f64, 0.0f64);
    for (i, &e) in edge.iter().enumerate() {
        let px = i * 3..i * 3 + 3;
        let errs: Vec<f32> = got.data[px.clone()]
            .iter()
            .zip(&want.data[px.clone()])
            .map(|(a, b)| (a - b).abs())
            .collect();
        if e && errs.iter().any(|d| *d > bound) {
            beyond_edge += 1;
            continue;
        }
        for (d, b) in errs.iter().zip(&want.data[px]) {
            if *d > bound {
                beyond += 1;
            } else {
                max_err = max_err.max(*d);
            }
            se += (*d as f64).powi(2);
            sr += (*b as f64).powi(2);
        }
    }
    let rel = (se / sr.max(1e-30)).sqrt();
    let edges = edge.iter().filter(|e| **e).count();
    println!(
        "{what}: max abs error {max_err:.3e} (peak {peak:.3}), rel RMSE {rel:.3e}, {beyond} values beyond the bound, {beyond_edge} of {edges} silhouette pixels"
    );
    assert!(peak > 0.0, "{what}: black reference");
    assert!(
        beyond as f64 <= far * got.data.len() as f64,
        "{what}: {beyond} values beyond 1e-3 * {peak} + 1e-4"
    );
    assert!(
        beyond_edge as f64 <= SILHOUETTE_ALLOWANCE * edges as f64,
        "{what}: {beyond_edge} of {edges} silhouette pixels beyond the bound"
    );
    assert!(rel < 1e-3, "{what}: relative RMSE {rel}");
    (max_err, rel, peak, beyond_edge, edges)
}

/// Every shape, the methods of [`SHAPE_METHODS`] under Blinn-Phong and GGX (with a
/// roughness map), each lookup (isotropic trilinear, 16 anisotropic probes, EWA of
/// eccentricity up to 16): the GPU's pane on the shape against `method_on_shape`.
#[test]
fn methods_on_shapes_match_the_cpu() {
    let Some(ctx) = context() else { return };
    let lobes = [
        ("Blinn-Phong", surface(), shading()),
        (
            "GGX",
            surface_with(true),
            Shading {
                lobe: Lobe::Ggx,
                roughness: 0.45,
                ..shading()
            },
        ),
    ];
    let mut worst: Vec<(String, f32, f64, usize, usize)> = Vec::new();
    for (lobe, p, s) in &lobes {
        let mut r = GpuRenderer::new(&ctx.device, wgpu::TextureFormat::Rgba8Unorm);
        r.set_surface(&ctx.device, &ctx.queue, p);
        let edges: Vec<_> = views().iter().map(|v| silhouette(v, p)).collect();
        for id in SHAPE_METHODS {
            let entry = by_id(id).expect("a method of METHODS");
            let baked = p.bake(
                entry.build_for(&MethodSettings::default(), Base::of(s)),
                &|_| {},
            );
            r.set_bake(&ctx.device, &ctx.queue, p, &baked);
            for (view, (edge, hits)) in views().iter().zip(&edges) {
                assert!(
                    *hits > 2000,
                    "{}: {hits} pixels on the shape",
                    view.shape.info.id
                );
                for (aniso, lookup) in
                    [(1, Lookup::Probes), (16, Lookup::Probes), (16, Lookup::Ewa)]
                {
                    let view = ShapeView {
                        cam: Perspective {
                            aniso,
                            lookup,
                            ..view.cam
                        },
                        ..view.clone()
                    };
                    let s = &lit(&view, s);
                    let d = PaneDesc {
                        shading: *s,
                        ..desc(
                            PaneSource::Method(id),
                            View::Shape {
                                view: view.clone(),
                                gsaa: None,
                            },
                            view.cam.width,
                            view.cam.height,
                        )
                    };
                    assert_eq!(d.check(), Ok(()));
                    let got = draw(&ctx, &mut r, 0, &d);
                    let want = method_on_shape(p, &baked, s, &view);
                    let what = format!(
                        "{} {lobe} {id} {} aniso {aniso}",
                        view.shape.info.id,
                        lookup.name()
                    );
                    let (e, rel, peak, be, ne) =
                        assert_shape_close(&what, &got, &want, edge, ewa_allowance(&d));
                    worst.push((what, e / peak, rel, be, ne));
                }
            }
        }
    }
    for info in SHAPES {
        let of = |w: &&(String, f32, f64, usize, usize)| w.0.starts_with(&format!("{} ", info.id));
        let max_rel_err = worst.iter().filter(of).map(|w| w.1).fold(0.0, f32::max);
        let max_rmse = worst.iter().filter(of).map(|w| w.2).fold(0.0, f64::max);
        let beyond: usize = worst.iter().filter(of).map(|w| w.3).sum();
        let edges: usize = worst.iter().filter(of).map(|w| w.4).sum();
        println!(
            "{}: max abs error / peak {max_rel_err:.3e}, rel RMSE at most {max_rmse:.3e}, {beyond} of {edges} silhouette pixels beyond the bound",
            info.id
        );
    }
}

/// On the plane a shape view is today's perspective pane, bit for bit; and what the
/// renderer cannot draw on a shape (shadows, an environment, the ground truth, bad
/// settings) it refuses with a reason and draws nothing, without a panic.
#[test]
fn shape_panes_on_the_plane_and_refused() {
    let Some(ctx) = context() else { return };
    let p = surface();
    let s = shading();
    let mut r = GpuRenderer::new(&ctx.device, wgpu::TextureFormat::Rgba8Unorm);
    r.set_surface(&ctx.device, &ctx.queue, &p);
    let entry = by_id("vmf").unwrap();
    let baked = p.bake((entry.make)(&MethodSettings::default()), &|_| {});
    r.set_bake(&ctx.device, &ctx.queue, &p, &baked);
    let cam = camera();
    let (w, h) = (cam.width, cam.height);
    let plane = ShapeView::plane(cam);
    let today = draw(
        &ctx,
        &mut r,
        0,
        &desc(PaneSource::Method("vmf"), View::Perspective(cam), w, h),
    );
    let on_plane = draw(
        &ctx,
        &mut r,
        0,
        &desc(
            PaneSource::Method("vmf"),
            View::Shape {
                view: plane.clone(),
                gsaa: None,
            },
            w,
            h,
        ),
    );
    assert_eq!(
        today.data, on_plane.data,
        "the plane's shape view is today's pane"
    );
    let (edge, _) = silhouette(&plane, &p);
    assert_shape_close(
        "plane vmf probes aniso 1",
        &on_plane,
        &method_on_shape(&p, &baked, &s, &plane),
        &edge,
        0.0,
    );
    let sphere = views()[1].clone();
    let method = desc(
        PaneSource::Method("vmf"),
        View::Shape {
            view: sphere.clone(),
            gsaa: None,
        },
        w,
        h,
    );
    let refused = [
        (
            PaneDesc {
                light: Light::Shadowed { vis: "horizon" },
                ..method.clone()
            },
            "shadows",
        ),
        (
            PaneDesc {
                light: Light::Environment,
                ..method.clone()
            },
            "environment",
        ),
        (
            desc(
                PaneSource::GroundTruth,
                View::Shape {
                    view: sphere.clone(),
                    gsaa: None,
                },
                w,
                h,
            ),
            "ground truth",
        ),
        (
            PaneDesc {
                view: View::Shape {
                    view: ShapeView {
                        shape: Shape {
                            radius: -1.0,
                            ..sphere.shape.clone()
                        },
                        ..sphere.clone()
                    },
                    gsaa: None,
                },
                ..method.clone()
            },
            "radius",
        ),
    ];
    for (d, word) in refused {
        let why = d.check().expect_err(word);
        println!("refused: {why}");
        assert!(why.contains(word), "{why}");
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        assert!(!r.render_radiance(&ctx.device, &ctx.queue, &mut enc, 0, &d, None));
        ctx.queue.submit([enc.finish()]);
    }
    // The sphere itself is drawn.
    let got = draw(&ctx, &mut r, 0, &method);
    assert!(got.data.iter().any(|v| *v > 0.0));
}

/// Every geometric specular AA rule the GPU draws (all but gsaa-godot, refused) on its
/// paired method (its engine's texture rule, or fit) and on vmf (a rule per tap's lobe),
/// under GGX, on a sphere seen from afar (S about 0.01 inside, more at the silhouette)
/// with dN/dx analytic and as one-pixel differences, and on the plane (S = 0: only
/// hdrp-projected and hdrp's texture variance change anything): the GPU's pane against
/// `measure::curved::widened_image` of the CPU's lobes, with the tolerances above. Each
/// rule must move the sphere's image by more than ten times the bound somewhere (under
/// one of the two derivatives: gsaa-unreal, a floor, moves it at the silhouette only,
/// where the analytic dN is the larger), so the test sees the rule applied. And what the GPU does not draw is refused with a reason.
#[test]
fn geometric_aa_rules_match_the_cpu() {
    use ndfscope_core::measure::curved::{Widen, method_lobes, own_image, widened_image};
    use ndfscope_core::methods::gsaa_pairing;
    use ndfscope_core::rules::gsaa::GSAA_RULES;
    let Some(ctx) = context() else { return };
    let p = surface();
    let s = Shading {
        lobe: Lobe::Ggx,
        roughness: 0.3,
        ..shading()
    };
    let mut r = GpuRenderer::new(&ctx.device, wgpu::TextureFormat::Rgba8Unorm);
    r.set_surface(&ctx.device, &ctx.queue, &p);
    let far = ShapeView {
        cam: Perspective {
            distance: 7.0,
            ..views()[1].cam
        },
        ..views()[1].clone()
    };
    let views = [
        ("sphere analytic", far.clone()),
        (
            "sphere pixel-difference",
            ShapeView {
                dn: NormalDerivative::PixelDifference,
                ..far.clone()
            },
        ),
        ("plane", ShapeView::plane(camera())),
    ];
    let edges: Vec<_> = views.iter().map(|(_, v)| silhouette(v, &p).0).collect();
    let (w, h) = (camera().width, camera().height);
    let zeros = vec![0.0f32; w * h];
    for rule in GSAA_RULES {
        let d0 = desc(PaneSource::Method("fit"), View::Perspective(camera()), w, h);
        if rule.id == "gsaa-godot" {
            let d = PaneDesc {
                shading: s,
                view: View::Shape {
                    view: far.clone(),
                    gsaa: Some(rule.id),
                },
                ..d0
            };
            let why = d.check().expect_err("godot is refused");
            println!("refused: {why}");
            assert!(why.contains("dpdx"), "{why}");
            continue;
        }
        for id in [gsaa_pairing(rule).id(), "vmf"] {
            // The most the rule moves the sphere's image, in bounds.
            let mut most = 0.0f32;
            let entry = by_id(id).unwrap();
            let baked = p.bake(
                entry.build_for(&MethodSettings::default(), Base::of(&s)),
                &|_| {},
            );
            r.set_bake(&ctx.device, &ctx.queue, &p, &baked);
            for ((name, view), edge) in views.iter().zip(&edges) {
                let lobes = method_lobes(&p, &baked, &s, view);
                let want = widened_image(&lobes, &zeros, (w, h), s.ks, Widen::Rule(rule))
                    .expect("GGX lobes");
                let d = PaneDesc {
                    shading: s,
                    view: View::Shape {
                        view: view.clone(),
                        gsaa: Some(rule.id),
                    },
                    ..desc(PaneSource::Method(id), View::Perspective(camera()), w, h)
                };
                assert_eq!(d.check(), Ok(()));
                let got = draw(&ctx, &mut r, 0, &d);
                let what = format!("{} {id} {name}", rule.id);
                let (_, _, peak, _, _) = assert_shape_close(&what, &got, &want, edge, 0.0);
                let (moved, _, _) = compare(&want, &own_image(&lobes, (w, h)));
                println!("{what}: the rule moves the image by up to {moved:.3e}");
                if name.starts_with("sphere") {
                    most = most.max(moved / (1e-3 * peak + 1e-4));
                }
            }
            assert!(
                most > 10.0,
                "{} {id}: the rule moves the sphere by {most} bounds only",
                rule.id
            );
        }
    }
    // Refused: a rule under Blinn-Phong, on a method that gives no GGX lobes, unknown.
    let on = |id, shading, gsaa| PaneDesc {
        shading,
        view: View::Shape {
            view: far.clone(),
            gsaa,
        },
        ..desc(PaneSource::Method(id), View::Perspective(camera()), w, h)
    };
    for (d, word) in [
        (on("fit", shading(), Some("gsaa-filament")), "GGX"),
        (on("sh", s, Some("gsaa-filament")), "method_lobe"),
        (on("fit", s, Some("gsaa-none")), "unknown"),
    ] {
        let why = d.check().expect_err(word);
        println!("refused: {why}");
        assert!(why.contains(word), "{why}");
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        assert!(!r.render_radiance(&ctx.device, &ctx.queue, &mut enc, 0, &d, None));
    }
}
