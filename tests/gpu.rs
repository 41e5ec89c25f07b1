//! The GPU renderer against the CPU reference renderer, on a Vulkan device (lavapipe in
//! CI). Without one these tests fail, unless NDFSCOPE_SKIP_GPU=1.
//!
//! (Over 800 lines on purpose: one idea, the GPU held to the CPU, with one set of helpers
//! and one device; a second file would be a second test binary linking wgpu again, which
//! costs the 2-core CI more than it saves. The panes on shapes are in gpu/shapes.rs, a
//! module of this binary.)
//!
//! Tolerances. The GPU evaluates the same f32 formulas (the CPU uses f64 for the SH basis
//! and the Funk-Hecke factors); `pow`, `exp`, `sqrt` and fused multiply-adds differ in the
//! last bits, and a lobe of exponent alpha turns a relative error e of n.h into alpha e.
//! So every method is held to max |GPU - CPU| <= 1e-3 * peak + 1e-4 (peak = the largest
//! CPU value) and a relative RMSE < 1e-3: a hundred times what f32 rounding explains, a
//! hundredth of what a wrong formula, tap or level gives. The texel-aligned ground truth
//! sums the same weights in the same order: 1e-4 * peak + 1e-5. The supersampled ground
//! truth draws other random numbers than the CPU, so it is compared statistically against
//! a CPU estimate of 1024 spp: its relative RMSE must be under 5% and no more than 1.5x
//! that of the CPU's own 256-spp estimate.

use glam::{Vec2, Vec3};
use ndfscope_core::map::{ColorMap, NormalMap, Surface};
use ndfscope_core::methods::{Base, METHODS, MethodSettings, all_settings};
use ndfscope_core::planes::Planes;
use ndfscope_core::render::{self, Prepared, Rng};
use ndfscope_core::{lobes::Shading, render::Lookup, render::Perspective, render::PixelFilter};
use ndfscope_gpu::{Display, GpuContext, GpuRenderer, Light, PaneDesc, PaneSource, View};

/// The panes on shapes (`View::Shape`), in a file of their own in this binary.
#[path = "gpu/shapes.rs"]
mod shapes;

#[path = "support/gpu_context.rs"]
mod gpu_context;
use gpu_context::context;

/// A bumpy 128x128 surface: sines of several scales plus per-texel noise, and a colour map.
fn surface() -> Prepared {
    surface_with(false)
}

/// [`surface`], with a roughness map when `rough` (0.35 to 0.8 in stripes plus noise:
/// GGX alphas 0.12 to 0.64, where f32 rounding of n.h, amplified by at most
/// 4 / alpha^2 = 280, stays far below the tolerances).
fn surface_with(rough: bool) -> Prepared {
    let (w, h) = (128usize, 128usize);
    let mut rng = Rng::new(7);
    let tau = std::f32::consts::TAU;
    let mut normals = Vec::with_capacity(w * h);
    let mut colors = Vec::with_capacity(w * h);
    for y in 0..h {
        for x in 0..w {
            let (u, v) = (x as f32 / w as f32, y as f32 / h as f32);
            let sx = 0.5 * (tau * 4.0 * u).cos() + 0.2 * (tau * 16.0 * (u + v)).sin();
            let sy = 0.4 * (tau * 3.0 * v).sin() + 0.15 * (tau * 32.0 * u).cos();
            let n = Vec3::new(
                sx + 0.3 * (rng.next_f32() - 0.5),
                sy + 0.3 * (rng.next_f32() - 0.5),
                1.0,
            );
            normals.push(n);
            colors.push(Vec3::new(
                0.5 + 0.4 * u,
                0.8 - 0.3 * v,
                0.3 + 0.5 * rng.next_f32(),
            ));
        }
    }
    Prepared::new(Surface {
        normals: NormalMap::from_normals(w, h, normals, "test", "test"),
        albedo: Some(ColorMap {
            width: w,
            height: h,
            texels: colors,
        }),
        roughness: rough.then(|| {
            let mut rng = Rng::new(11);
            ndfscope_core::map::RoughnessMap {
                width: w,
                height: h,
                texels: (0..w * h)
                    .map(|i| 0.35 + 0.3 * ((i % w) / 16 % 2) as f32 + 0.15 * rng.next_f32())
                    .collect(),
            }
        }),
    })
}

fn shading() -> Shading {
    Shading {
        kd: 0.3,
        ..Shading::default()
    }
}

fn camera() -> Perspective {
    Perspective {
        width: 128,
        height: 96,
        ..Perspective::default()
    }
}

fn desc(source: PaneSource, view: View, w: usize, h: usize) -> PaneDesc {
    PaneDesc {
        source,
        view,
        shading: shading(),
        spp: 256,
        seed: 1,
        exposure: -2.0,
        display: Display::Radiance,
        width: w as u32,
        height: h as u32,
        light: Light::Direction,
    }
}

fn texel_view(p: &Prepared, k: usize) -> (View, usize, usize) {
    let (w, h) = p.level_size(k);
    let view = View::TexelAligned {
        level: k,
        center: Vec2::new(p.map.width as f32, p.map.height as f32) * 0.5,
        zoom: 1.0,
    };
    (view, w, h)
}

/// Render one pane and read its radiance back.
fn draw(ctx: &GpuContext, r: &mut GpuRenderer, pane: usize, d: &PaneDesc) -> Planes {
    let mut enc = ctx.device.create_command_encoder(&Default::default());
    r.render(&ctx.device, &ctx.queue, &mut enc, pane, d);
    ctx.queue.submit([enc.finish()]);
    r.read_radiance(&ctx.device, &ctx.queue, pane)
}

/// (max abs error, relative RMSE, peak) of `got` against `want`.
fn compare(got: &Planes, want: &Planes) -> (f32, f64, f32) {
    assert_eq!((got.width, got.height), (want.width, want.height));
    let mut max_err = 0.0f32;
    let (mut se, mut sr) = (0.0f64, 0.0f64);
    let mut peak = 0.0f32;
    for (a, b) in got.data.iter().zip(&want.data) {
        assert!(a.is_finite(), "non-finite GPU value");
        max_err = max_err.max((a - b).abs());
        peak = peak.max(b.abs());
        se += ((a - b) as f64).powi(2);
        sr += (*b as f64).powi(2);
    }
    (max_err, (se / sr.max(1e-30)).sqrt(), peak)
}

#[test]
fn methods_match_the_cpu_renderer() {
    let Some(ctx) = context() else { return };
    let p = surface();
    let s = shading();
    let mut r = GpuRenderer::new(&ctx.device, wgpu::TextureFormat::Rgba8Unorm);
    r.set_surface(&ctx.device, &ctx.queue, &p);
    // The defaults, and every declared setting moved off its default (so a setting
    // reaches the GPU as it reaches the CPU).
    let mut moved = MethodSettings::default();
    for d in all_settings() {
        moved.set(d, if d.default > d.min { d.min } else { d.max });
    }
    let mut checked = 0;
    let runs = METHODS.iter().flat_map(|e| {
        let mut v = vec![(e, MethodSettings::default())];
        if !e.info.settings.is_empty() {
            v.push((e, moved.clone()));
        }
        v
    });
    for (entry, settings) in runs {
        let id = entry.id();
        let baked = p.bake((entry.make)(&settings), &|_| {});
        let id_key = baked.method.bake_key();
        r.set_bake(&ctx.device, &ctx.queue, &p, &baked);
        let mut cases = Vec::new();
        for k in [0usize, 2] {
            let (view, w, h) = texel_view(&p, k);
            let want = render::method_texel_aligned(&p, &baked, &s, k);
            cases.push((
                format!("level {k}"),
                desc(PaneSource::Method(id), view, w, h),
                want,
            ));
        }
        // Isotropic trilinear, anisotropic filtering of up to 16 probes, and EWA lookups
        // (eccentricity up to 16).
        for (aniso, lookup) in [(1, Lookup::Probes), (16, Lookup::Probes), (16, Lookup::Ewa)] {
            let cam = Perspective {
                aniso,
                lookup,
                ..camera()
            };
            cases.push((
                format!("perspective {} aniso {aniso}", lookup.name()),
                desc(
                    PaneSource::Method(id),
                    View::Perspective(cam),
                    cam.width,
                    cam.height,
                ),
                render::method_perspective(&p, &baked, &s, &cam),
            ));
        }
        for (name, d, want) in cases {
            let got = draw(&ctx, &mut r, 0, &d);
            let (max_err, rel, peak) = compare(&got, &want);
            println!(
                "{id_key} {name}: max abs error {max_err:.3e} (peak {peak:.3}), rel RMSE {rel:.3e}"
            );
            assert!(peak > 0.0, "{id_key} {name}: black reference");
            assert!(
                max_err <= 1e-3 * peak + 1e-4,
                "{id_key} {name}: max abs error {max_err} > 1e-3 * {peak} + 1e-4"
            );
            assert!(rel < 1e-3, "{id_key} {name}: relative RMSE {rel}");
        }
        checked += 1;
    }
    let with_settings = METHODS
        .iter()
        .filter(|e| !e.info.settings.is_empty())
        .count();
    assert_eq!(checked, METHODS.len() + with_settings);
}

/// The hardware lookup (the GPU sampler's own trilinear and anisotropic filtering) of
/// every method whose parameters filter linearly, against the software rule it
/// approximates (the probes, drawn by the same renderer). Hardware filtering is the
/// implementation's own (its weights have 8 fractional bits on most GPUs, its level of
/// detail and its anisotropic footprint are approximations the Vulkan specification
/// allows), so the bound is loose: trilinear within 10% relative RMSE (lavapipe:
/// 1-4%); anisotropic filtering is only reported (lavapipe's departs by tens of
/// percent: it is what the README's table measures), and must draw a finite, lit pane.
/// Methods that blend evaluated lobes (vmf) keep the probes under this lookup: equal to
/// the software pane to f32 rounding.
#[test]
fn hardware_lookup_departs_little_from_the_rule() {
    let Some(ctx) = context() else { return };
    let p = surface();
    let mut r = GpuRenderer::new(&ctx.device, wgpu::TextureFormat::Rgba8Unorm);
    r.set_surface(&ctx.device, &ctx.queue, &p);
    for entry in METHODS {
        let baked = p.bake((entry.make)(&MethodSettings::default()), &|_| {});
        r.set_bake(&ctx.device, &ctx.queue, &p, &baked);
        let id = entry.id();
        for aniso in [1, 16] {
            let pane = |lookup| {
                let cam = Perspective {
                    aniso,
                    lookup,
                    ..camera()
                };
                desc(
                    PaneSource::Method(id),
                    View::Perspective(cam),
                    cam.width,
                    cam.height,
                )
            };
            let rule = draw(&ctx, &mut r, 0, &pane(Lookup::Probes));
            let hw = draw(&ctx, &mut r, 0, &pane(Lookup::Hardware));
            let (max_err, rel, peak) = compare(&hw, &rule);
            println!(
                "{id} hardware aniso {aniso}: rel RMSE {rel:.4} against the rule (max {max_err:.3e}, peak {peak:.3})"
            );
            assert!(
                hw.data.iter().any(|v| *v > 0.0),
                "{id}: black hardware pane"
            );
            if !baked.method.linear() {
                assert!(
                    max_err <= 1e-6 * peak,
                    "{id}: blends lobes, keeps the probes"
                );
            } else if aniso == 1 {
                assert!(rel < 0.1, "{id}: hardware trilinear departs by {rel}");
            }
        }
    }
}

#[test]
fn ground_truth_matches_the_cpu() {
    let Some(ctx) = context() else { return };
    let p = surface();
    let s = shading();
    let mut r = GpuRenderer::new(&ctx.device, wgpu::TextureFormat::Rgba8Unorm);
    r.set_surface(&ctx.device, &ctx.queue, &p);
    // Exact texel-aligned ground truth, every level (the GPU reduction of shaded texels).
    for k in 0..p.level_count() {
        let (view, w, h) = texel_view(&p, k);
        let got = draw(&ctx, &mut r, 0, &desc(PaneSource::GroundTruth, view, w, h));
        let want = render::ground_truth_texel_aligned(&p, &s, k);
        let (max_err, rel, peak) = compare(&got, &want);
        println!(
            "ground truth level {k}: max abs error {max_err:.3e} (peak {peak:.3}), rel RMSE {rel:.3e}"
        );
        assert!(
            max_err <= 1e-4 * peak + 1e-5,
            "level {k}: {max_err} (peak {peak})"
        );
    }
    // Supersampled perspective, statistically, with either pixel filter; the two filters
    // give references apart by more than the noise (so the filter reaches the GPU).
    let mut refs = Vec::new();
    for pixel_filter in PixelFilter::ALL {
        let cam = Perspective {
            pixel_filter,
            ..camera()
        };
        let d = desc(
            PaneSource::GroundTruth,
            View::Perspective(cam),
            cam.width,
            cam.height,
        );
        let got = draw(&ctx, &mut r, 1, &d);
        let reference = render::supersampled_perspective(&p, &s, &cam, 1024, 99);
        let cpu256 = render::supersampled_perspective(&p, &s, &cam, 256, 5);
        let (_, gpu_rel, _) = compare(&got, &reference);
        let (_, cpu_rel, _) = compare(&cpu256, &reference);
        let f = pixel_filter.name();
        println!(
            "supersampled ({f}) 256 spp vs CPU 1024 spp: GPU rel RMSE {gpu_rel:.4}, CPU {cpu_rel:.4}"
        );
        assert!(gpu_rel < 0.05, "{f}: GPU supersampling rel RMSE {gpu_rel}");
        assert!(
            gpu_rel <= 1.5 * cpu_rel + 1e-3,
            "{f}: GPU {gpu_rel} vs CPU {cpu_rel}"
        );
        refs.push((reference, cpu_rel));
    }
    let (_, apart, _) = compare(&refs[1].0, &refs[0].0);
    println!("Gaussian against box pixel filter: rel RMSE {apart:.4}");
    assert!(
        apart > 2.0 * refs[0].1,
        "the filters differ by {apart} only"
    );
}

#[test]
fn display_matches_color_tonemap() {
    let Some(ctx) = context() else { return };
    let p = surface();
    let entry = &METHODS[0];
    let baked = p.bake((entry.make)(&MethodSettings::default()), &|_| {});
    for format in [
        wgpu::TextureFormat::Rgba8Unorm,
        wgpu::TextureFormat::Rgba8UnormSrgb,
        wgpu::TextureFormat::Bgra8UnormSrgb,
    ] {
        let mut r = GpuRenderer::new(&ctx.device, format);
        r.set_surface(&ctx.device, &ctx.queue, &p);
        r.set_bake(&ctx.device, &ctx.queue, &p, &baked);
        let cam = camera();
        let (w, h) = (cam.width, cam.height);
        let base = desc(PaneSource::Method(entry.id()), View::Perspective(cam), w, h);
        let gt = PaneDesc {
            source: PaneSource::GroundTruth,
            spp: 16,
            ..base.clone()
        };
        let err = PaneDesc {
            display: Display::ErrorAgainst {
                reference: 0,
                scale: 0.05,
            },
            ..base
        };
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        r.render(&ctx.device, &ctx.queue, &mut enc, 0, &gt);
        r.render(&ctx.device, &ctx.queue, &mut enc, 1, &err);
        ctx.queue.submit([enc.finish()]);
        let rad0 = r.read_radiance(&ctx.device, &ctx.queue, 0);
        let rad1 = r.read_radiance(&ctx.device, &ctx.queue, 1);
        let shown0 = r.read_display(&ctx.device, &ctx.queue, 0);
        let shown1 = r.read_display(&ctx.device, &ctx.queue, 1);
        assert_eq!(shown0.len(), w * h * 4);
        let mut worst = (0i32, 0i32);
        for i in 0..w * h {
            for c in 0..3 {
                let want = ndfscope_core::export::color::tonemap(rad0.data[i * 3 + c], -2.0) as i32;
                worst.0 = worst.0.max((shown0[i * 4 + c] as i32 - want).abs());
            }
            let e: f32 = (0..3)
                .map(|c| rad1.data[i * 3 + c] - rad0.data[i * 3 + c])
                .sum::<f32>()
                / 3.0;
            let want = ndfscope_core::export::color::diverging(e / 0.05);
            for c in 0..3 {
                worst.1 = worst
                    .1
                    .max((shown1[i * 4 + c] as i32 - want[c] as i32).abs());
            }
        }
        println!(
            "{format:?}: worst tonemap difference {} / 255, error colours {} / 255",
            worst.0, worst.1
        );
        assert!(worst.0 <= 1 && worst.1 <= 1, "{format:?}: {worst:?}");
    }
}

/// Under GGX with a roughness map (and without one, at the shading's constant), every
/// method's GGX layout and the texel-aligned ground truth on the GPU against the CPU,
/// with the tolerances above.
#[test]
fn ggx_matches_the_cpu_renderer() {
    let Some(ctx) = context() else { return };
    for (name, rough) in [("roughness map", true), ("roughness 0.45", false)] {
        let p = surface_with(rough);
        let s = Shading {
            lobe: ndfscope_core::lobes::Lobe::Ggx,
            roughness: 0.45,
            ..shading()
        };
        let mut r = GpuRenderer::new(&ctx.device, wgpu::TextureFormat::Rgba8Unorm);
        r.set_surface(&ctx.device, &ctx.queue, &p);
        let with = |d: PaneDesc| PaneDesc { shading: s, ..d };
        for k in [0, 1, 3] {
            let (view, w, h) = texel_view(&p, k);
            let got = draw(
                &ctx,
                &mut r,
                0,
                &with(desc(PaneSource::GroundTruth, view, w, h)),
            );
            let want = render::ground_truth_texel_aligned(&p, &s, k);
            let (max_err, _, peak) = compare(&got, &want);
            println!(
                "{name}: GGX ground truth level {k}: max abs error {max_err:.3e} (peak {peak:.3})"
            );
            assert!(
                max_err <= 1e-4 * peak + 1e-5,
                "{name} level {k}: {max_err} (peak {peak})"
            );
        }
        for entry in METHODS {
            let id = entry.id();
            let baked = p.bake(
                entry.build_for(&MethodSettings::default(), Base::of(&s)),
                &|_| {},
            );
            r.set_bake(&ctx.device, &ctx.queue, &p, &baked);
            let mut cases = Vec::new();
            for k in [0usize, 2] {
                let (view, w, h) = texel_view(&p, k);
                cases.push((
                    format!("level {k}"),
                    with(desc(PaneSource::Method(id), view, w, h)),
                    render::method_texel_aligned(&p, &baked, &s, k),
                ));
            }
            let cam = camera();
            cases.push((
                "perspective".to_string(),
                with(desc(
                    PaneSource::Method(id),
                    View::Perspective(cam),
                    cam.width,
                    cam.height,
                )),
                render::method_perspective(&p, &baked, &s, &cam),
            ));
            for (case, d, want) in cases {
                let got = draw(&ctx, &mut r, 0, &d);
                let (max_err, rel, peak) = compare(&got, &want);
                println!(
                    "{name}: GGX {id} {case}: max abs error {max_err:.3e} (peak {peak:.3}), rel RMSE {rel:.3e}"
                );
                assert!(peak > 0.0, "{name} {id} {case}: black reference");
                assert!(
                    max_err <= 1e-3 * peak + 1e-4,
                    "{name} {id} {case}: max abs error {max_err} > 1e-3 * {peak} + 1e-4"
                );
                assert!(rel < 1e-3, "{name} {id} {case}: relative RMSE {rel}");
            }
        }
    }
}

/// Every visibility method's WGSL against its CPU evaluation, on stored texels the CPU
/// made from a bumpy height field (levels 0 and 2 of each method's own storage) and a
/// light or receiver depth of its own per texel. Tolerance: 2e-4 absolute. The WGSL
/// evaluates the same f32 formulas (smith's CPU evaluation is in f64 from the f32
/// moments; its V^ stays within 1e-5 of that in f32), so only `sin`, `exp`, `tan` and
/// contractions differ in the last bits; but a hard test (a mean horizon, a depth
/// against a stored one) may flip where its two sides are within those bits: at most
/// 0.2% of the texels may differ by more (seen on lavapipe: none, and at most 3.6e-5).
#[test]
fn visibility_methods_match_the_cpu() {
    use ndfscope_core::pyramid;
    use ndfscope_core::shadows::Heights;
    use ndfscope_core::shadows::vis::{
        HorizonSettings, ShadowMapSettings, TexelInput, VIS_METHODS, VisKind, horizon_map,
    };
    let Some(ctx) = context() else { return };
    let (w, h) = (64usize, 64usize);
    let tau = std::f32::consts::TAU;
    let mut rng = Rng::new(11);
    let raw: Vec<f32> = (0..w * h)
        .map(|i| {
            let (x, r) = ((i % w) as f32 / w as f32, (i / w) as f32 / h as f32);
            ((tau * 3.0 * x).sin() * (tau * 2.0 * r).cos()).max(0.0)
                + 0.3 * (tau * (5.0 * x + 4.0 * r)).sin()
        })
        .collect();
    let heights = Heights::from_height_map(w, h, &raw, 6.0, false);
    let normals = heights.normals();
    let hs = HorizonSettings::default();
    let ss = ShadowMapSettings::default();
    let horizon = horizon_map(&heights, &hs);
    // Occluder depths for the shadow-map methods' storage: the field's normalised
    // heights, as a shadow map of a vertical light holds them.
    let (lo, hi) = heights
        .h
        .iter()
        .fold((f32::MAX, f32::MIN), |(a, b), &v| (a.min(v), b.max(v)));
    for m in VIS_METHODS {
        for k in [0usize, 2] {
            let (stored, args, cpu): (Planes, Vec<[f32; 2]>, Vec<f32>) = match &m.kind {
                VisKind::Horizon(hm) => {
                    let n = (hm.floats)(&hs);
                    let level = pyramid::level_of((w, h), k, n, |x, y, o| {
                        let i = y * w + x;
                        let input = TexelInput {
                            theta: &horizon.data[i * hs.azimuths..(i + 1) * hs.azimuths],
                            normal: normals[i],
                        };
                        (hm.encode)(&hs, &input, o)
                    });
                    let args: Vec<[f32; 2]> = (0..level.len_texels())
                        .map(|_| {
                            let e = 0.03 + 1.3 * rng.next_f32();
                            [e, hs.azimuths as f32 * rng.next_f32()]
                        })
                        .collect();
                    let cpu = args
                        .iter()
                        .enumerate()
                        .map(|(i, a)| (hm.eval)(&hs, &level.data[i * n..(i + 1) * n], a[0], a[1]))
                        .collect();
                    (level, args, cpu)
                }
                VisKind::ShadowMap(sm) => {
                    let n = sm.floats;
                    let level = pyramid::level_of((w, h), k, n, |x, y, o| {
                        (sm.encode)(&ss, 1.0 - (heights.h[y * w + x] - lo) / (hi - lo), o)
                    });
                    let args: Vec<[f32; 2]> = (0..level.len_texels())
                        .map(|_| [1.05 * rng.next_f32(), 0.0])
                        .collect();
                    let cpu = args
                        .iter()
                        .enumerate()
                        .map(|(i, a)| (sm.eval)(&ss, &level.data[i * n..(i + 1) * n], a[0]))
                        .collect();
                    (level, args, cpu)
                }
            };
            let gpu = ndfscope_gpu::evaluate_vis(&ctx, m, &hs, &ss, &stored.data, &args);
            let diffs: Vec<f32> = gpu.iter().zip(&cpu).map(|(g, c)| (g - c).abs()).collect();
            let far = diffs.iter().filter(|d| **d > 2e-4).count();
            let near_max = diffs
                .iter()
                .copied()
                .filter(|d| *d <= 2e-4)
                .fold(0.0f32, f32::max);
            let (lit, n) = (cpu.iter().filter(|v| **v > 0.5).count(), cpu.len());
            println!(
                "{} level {k}: {far} of {n} beyond 2e-4, max within {near_max:.2e}, {lit} lit",
                m.id
            );
            // Lights and depths that both light and shadow, so that a constant fails.
            assert!(lit > 0 && lit < n, "{} level {k}: {lit} of {n} lit", m.id);
            assert!(gpu.iter().all(|v| v.is_finite()), "{}", m.id);
            assert!(
                far as f64 <= 0.002 * n as f64,
                "{} level {k}: {far} of {n} texels differ by more than 2e-4",
                m.id
            );
        }
    }
}

/// max |GPU - CPU| <= 1e-3 * peak + 1e-4 and relative RMSE < 1e-3 (the methods'
/// tolerances above), with a lit reference, on all but a fraction `far` of the values
/// (0: all); prints the figures and returns (max error over the others, rel RMSE, peak).
fn assert_method_close(what: &str, got: &Planes, want: &Planes, far: f64) -> (f32, f64, f32) {
    let (max_err, rel, peak) = compare(got, want);
    let bound = 1e-3 * peak + 1e-4;
    let diffs = got.data.iter().zip(&want.data).map(|(a, b)| (a - b).abs());
    let beyond = diffs.clone().filter(|d| *d > bound).count();
    let within = diffs.filter(|d| *d <= bound).fold(0.0f32, f32::max);
    println!(
        "{what}: max abs error {max_err:.3e} (peak {peak:.3}), rel RMSE {rel:.3e}, {beyond} of {} values beyond the bound",
        got.data.len()
    );
    assert!(peak > 0.0, "{what}: black reference");
    assert!(
        beyond as f64 <= far * got.data.len() as f64,
        "{what}: {beyond} values beyond 1e-3 * {peak} + 1e-4 (max abs error {max_err})"
    );
    assert!(rel < 1e-3, "{what}: relative RMSE {rel}");
    (within, rel, peak)
}

/// A bumpy height field of 64x64 texels (sines of a few scales, strength 6) and the
/// surface of its normals with a colour map: a relief that shadows itself.
fn relief() -> (ndfscope_core::shadows::Heights, Prepared) {
    let (w, h) = (64usize, 64usize);
    let tau = std::f32::consts::TAU;
    let mut rng = Rng::new(13);
    let raw: Vec<f32> = (0..w * h)
        .map(|i| {
            let (x, r) = ((i % w) as f32 / w as f32, (i / w) as f32 / h as f32);
            ((tau * 3.0 * x).sin() * (tau * 2.0 * r).cos()).max(0.0)
                + 0.3 * (tau * (5.0 * x + 4.0 * r)).sin()
                + 0.05 * rng.next_f32()
        })
        .collect();
    let heights = ndfscope_core::shadows::Heights::from_height_map(w, h, &raw, 6.0, false);
    let colors = (0..w * h)
        .map(|i| {
            let (u, v) = ((i % w) as f32 / w as f32, (i / w) as f32 / h as f32);
            Vec3::new(0.5 + 0.4 * u, 0.8 - 0.3 * v, 0.3 + 0.5 * rng.next_f32())
        })
        .collect();
    let p = Prepared::new(Surface {
        normals: NormalMap::from_normals(w, h, heights.normals(), "relief", "test"),
        albedo: Some(ColorMap {
            width: w,
            height: h,
            texels: colors,
        }),
        roughness: None,
    });
    (heights, p)
}

/// With shadows, every visibility method on the panes of a method whose parameters
/// filter linearly (linear) and of one that blends evaluated taps (vmf), in the
/// texel-aligned view (levels 0 and 2) and the perspective view (isotropic probes, 16
/// probes, EWA), and every method under the default visibility method in the
/// perspective view, against the CPU renderer on the shadowed surface
/// (`Prepared::with_shadowing`), with the methods' tolerances (with EWA on all but 0.5%
/// of the values, [`ewa_allowance`]). A horizon-map method's panes evaluate V^ at the
/// taps with its own WGSL from its stored values (`set_vis_store`), a shadow-map
/// method's read the V^ pyramid made on the CPU (`set_visibility`). Either way the
/// tolerance is the unshadowed panes': the pyramid holds the CPU's own numbers, and the
/// stored values are the CPU's own bits too (`vis::stored_levels`, the levels
/// `visibility_pyramid` evaluates), so the GPU's V^ differs from the CPU's only by the
/// rounding of the WGSL's `sin`, `tan`, `exp` and erfc (smith's CPU evaluation is in
/// f64), within 3.6e-5 ([`visibility_methods_match_the_cpu`]): times a shading at most
/// the peak, a thirtieth of the bound 1e-3 * peak. (horizon-linear's hard test of the
/// light against the mean horizon could flip where the two are within those bits; it
/// was not seen.) The horizon-map methods' panes then follow a light moved to
/// another azimuth and elevation with nothing uploaded again, against the CPU under
/// that light, to the same tolerances. The shadowed ground truth, every
/// level, to 1e-4 * peak + 1e-5 (it sums the same weights in the same order), and the
/// supersampled one statistically (as above). The shadows must matter: each reference
/// departs from the unshadowed one by more than ten times the relative tolerance.
#[test]
fn shadows_match_the_cpu_renderer() {
    use ndfscope_core::render::shadowed::{Shadowing, visibility_pyramid};
    use ndfscope_core::shadows::vis::{
        DEFAULT_VIS, HorizonSettings, ShadowMapSettings, VIS_METHODS, horizon_map, vis_by_id,
    };
    let Some(ctx) = context() else { return };
    let (heights, p) = relief();
    let e = 20f32.to_radians();
    let s = Shading {
        light: Vec3::new(0.8 * e.cos(), 0.6 * e.cos(), e.sin()),
        kd: 0.8,
        ks: 0.3,
        alpha: 24.0,
        ..Shading::default()
    };
    let hs = HorizonSettings::default();
    let ss = ShadowMapSettings::default();
    let horizon = horizon_map(&heights, &hs);
    let truth = ndfscope_core::shadows::horizon::visibility(&heights, s.l(), hs.radius).data;
    let lit = truth.iter().filter(|v| **v > 0.5).count();
    assert!(
        lit > truth.len() / 4 && lit < truth.len(),
        "{lit} lit texels"
    );
    let mut r = GpuRenderer::new(&ctx.device, wgpu::TextureFormat::Rgba8Unorm);
    r.set_surface(&ctx.device, &ctx.queue, &p);
    r.set_shadows(&ctx.device, &ctx.queue, &truth);
    let mut surfaces = Vec::new();
    for m in VIS_METHODS {
        let pyr = visibility_pyramid(m, &hs, &ss, &heights, &p.map.normals, Some(&horizon), s.l())
            .unwrap();
        r.set_visibility(&ctx.device, &ctx.queue, m.id, 0, &pyr);
        // The horizon-map methods' stored values, preferred to their pyramid; a
        // shadow-map method's are refused (its V^ needs a shadow map of each light).
        let stored = r.set_vis_store(
            &ctx.device,
            &ctx.queue,
            m,
            &hs,
            &heights,
            &p.map.normals,
            Some(&horizon),
        );
        assert_eq!(
            stored.is_ok(),
            m.horizon().is_some(),
            "{}: {stored:?}",
            m.id
        );
        assert_eq!(r.has_vis_store(m.id), m.horizon().is_some());
        let sh = Shadowing {
            truth: truth.clone(),
            panes: Some((m.id, pyr)),
            visibility_only: false,
        };
        surfaces.push((m.id, p.without_shadowing().with_shadowing(sh)));
    }
    let shadowed = |id: &str| &surfaces.iter().find(|(i, _)| *i == id).unwrap().1;
    let with = |d: PaneDesc, vis| PaneDesc {
        shading: s,
        light: Light::Shadowed { vis },
        ..d
    };
    let cams =
        [(1, Lookup::Probes), (16, Lookup::Probes), (16, Lookup::Ewa)].map(|(aniso, lookup)| {
            Perspective {
                width: 64,
                height: 48,
                aniso,
                lookup,
                ..Perspective::default()
            }
        });
    let mut worst = (0.0f32, 0.0f64);
    // Per visibility method: the worst max error over the bound, the worst rel RMSE.
    let mut per_vis: Vec<(&str, f32, f64)> = VIS_METHODS.iter().map(|m| (m.id, 0.0, 0.0)).collect();
    let mut track = |vis: &str, w: (f32, f64, f32)| {
        let f = w.0 / (1e-3 * w.2 + 1e-4);
        worst.0 = worst.0.max(f);
        worst.1 = worst.1.max(w.1);
        let e = per_vis.iter_mut().find(|e| e.0 == vis).unwrap();
        e.1 = e.1.max(f);
        e.2 = e.2.max(w.1);
    };
    // Every visibility method on linear and on the first method that blends evaluated
    // taps; the default one on every other method.
    let blend = METHODS
        .iter()
        .find(|e| !(e.make)(&MethodSettings::default()).linear())
        .expect("a method that blends its taps")
        .id();
    for entry in METHODS {
        let id = entry.id();
        let baked = p.bake(
            entry.build_for(&MethodSettings::default(), Base::of(&s)),
            &|_| {},
        );
        r.set_bake(&ctx.device, &ctx.queue, &p, &baked);
        let full = id == METHODS[0].id() || id == blend;
        let vis_list: Vec<&'static str> = if full {
            VIS_METHODS.iter().map(|m| m.id).collect()
        } else {
            vec![DEFAULT_VIS.id]
        };
        for vis in vis_list {
            let sp = shadowed(vis);
            let mut cases = Vec::new();
            let levels: &[usize] = if full { &[0, 2] } else { &[2] };
            for &k in levels {
                let (view, w, h) = texel_view(&p, k);
                cases.push((
                    format!("level {k}"),
                    with(desc(PaneSource::Method(id), view, w, h), vis),
                    render::method_texel_aligned(sp, &baked, &s, k),
                    render::method_texel_aligned(&p, &baked, &s, k),
                ));
            }
            for cam in cams.iter().filter(|c| full || c.aniso == 16) {
                let view = View::Perspective(*cam);
                cases.push((
                    format!("perspective {} aniso {}", cam.lookup.name(), cam.aniso),
                    with(
                        desc(PaneSource::Method(id), view, cam.width, cam.height),
                        vis,
                    ),
                    render::method_perspective(sp, &baked, &s, cam),
                    render::method_perspective(&p, &baked, &s, cam),
                ));
            }
            let mut apart = 0.0f64;
            for (name, d, want, plain) in cases {
                let got = draw(&ctx, &mut r, 0, &d);
                let what = format!("{id} under {vis} {name}");
                let far = ewa_allowance(&d);
                let r = assert_method_close(&what, &got, &want, far);
                if far == 0.0 {
                    track(vis, r);
                }
                apart = apart.max(compare(&plain, &want).1);
            }
            // (smith at level 0 is [n . l > 0], which the shading has already.)
            assert!(
                apart > 0.01,
                "{id} under {vis}: the shadows change the pane by {apart} only"
            );
        }
    }
    // A light at another azimuth and elevation: the horizon-map methods' panes follow
    // it with nothing uploaded again (only the pane's uniforms change).
    let e2 = 28f32.to_radians();
    let (c2, s2) = (200f32.to_radians().cos(), 200f32.to_radians().sin());
    let moved = Shading {
        light: Vec3::new(c2 * e2.cos(), s2 * e2.cos(), e2.sin()),
        ..s
    };
    let linear_baked = p.bake(
        METHODS[0].build_for(&MethodSettings::default(), Base::of(&moved)),
        &|_| {},
    );
    r.set_bake(&ctx.device, &ctx.queue, &p, &linear_baked);
    for m in VIS_METHODS.iter().filter(|m| m.horizon().is_some()) {
        let pyr = visibility_pyramid(
            m,
            &hs,
            &ss,
            &heights,
            &p.map.normals,
            Some(&horizon),
            moved.l(),
        )
        .unwrap();
        let sp = p.without_shadowing().with_shadowing(Shadowing {
            truth: truth.clone(),
            panes: Some((m.id, pyr)),
            visibility_only: false,
        });
        let lit_by = |d: PaneDesc| PaneDesc {
            shading: moved,
            ..with(d, m.id)
        };
        let id = METHODS[0].id();
        let mut apart = 0.0f64;
        let (view, w, h) = texel_view(&p, 2);
        let cam = cams[1];
        for (name, d, want, old) in [
            (
                "level 2",
                lit_by(desc(PaneSource::Method(id), view, w, h)),
                render::method_texel_aligned(&sp, &linear_baked, &moved, 2),
                render::method_texel_aligned(shadowed(m.id), &linear_baked, &moved, 2),
            ),
            (
                "perspective probes aniso 16",
                lit_by(desc(
                    PaneSource::Method(id),
                    View::Perspective(cam),
                    cam.width,
                    cam.height,
                )),
                render::method_perspective(&sp, &linear_baked, &moved, &cam),
                render::method_perspective(shadowed(m.id), &linear_baked, &moved, &cam),
            ),
        ] {
            let got = draw(&ctx, &mut r, 0, &d);
            let what = format!("{id} under {} with the light moved, {name}", m.id);
            track(m.id, assert_method_close(&what, &got, &want, 0.0));
            apart = apart.max(compare(&old, &want).1);
        }
        // The old light's V^ would not do (smith's least: it sees the facets alone).
        assert!(
            apart > 0.01,
            "{}: the light's move changes V^ by {apart} only",
            m.id
        );
    }
    r.set_bake(
        &ctx.device,
        &ctx.queue,
        &p,
        &p.bake(
            METHODS[0].build_for(&MethodSettings::default(), Base::of(&s)),
            &|_| {},
        ),
    );
    for (vis, f, rel) in &per_vis {
        let how = if vis_by_id(vis).unwrap().horizon().is_some() {
            "its WGSL at the taps"
        } else {
            "the CPU's V^ pyramid"
        };
        println!(
            "shadowed panes under {vis} ({how}): worst max error {f:.4} of the bound, worst rel RMSE {rel:.2e}"
        );
    }
    println!(
        "shadowed panes: worst max error {:.3} of the bound, worst rel RMSE {:.2e}",
        worst.0, worst.1
    );
    // The shadowed ground truth: texel-aligned, every level; supersampled statistically.
    let sp = shadowed(DEFAULT_VIS.id);
    for k in 0..p.level_count() {
        let (view, w, h) = texel_view(&p, k);
        let d = with(
            desc(PaneSource::GroundTruth, view.clone(), w, h),
            DEFAULT_VIS.id,
        );
        let got = draw(&ctx, &mut r, 1, &d);
        let want = render::ground_truth_texel_aligned(sp, &s, k);
        let (max_err, _, peak) = compare(&got, &want);
        println!("shadowed ground truth level {k}: max abs error {max_err:.3e} (peak {peak:.3})");
        assert!(
            max_err <= 1e-4 * peak + 1e-5,
            "level {k}: {max_err} (peak {peak})"
        );
        if k <= 2 {
            let plain = render::ground_truth_texel_aligned(&p, &s, k);
            let (_, apart, _) = compare(&plain, &want);
            assert!(
                apart > 0.01,
                "level {k}: the shadows change the truth by {apart} only"
            );
        }
    }
    let cam = Perspective {
        width: 64,
        height: 48,
        ..Perspective::default()
    };
    let d = with(
        desc(
            PaneSource::GroundTruth,
            View::Perspective(cam),
            cam.width,
            cam.height,
        ),
        DEFAULT_VIS.id,
    );
    let got = draw(&ctx, &mut r, 1, &d);
    let reference = render::supersampled_perspective(sp, &s, &cam, 1024, 99);
    let cpu256 = render::supersampled_perspective(sp, &s, &cam, 256, 5);
    let plain = render::supersampled_perspective(&p, &s, &cam, 1024, 99);
    let (_, gpu_rel, _) = compare(&got, &reference);
    let (_, cpu_rel, _) = compare(&cpu256, &reference);
    let (_, apart, _) = compare(&plain, &reference);
    println!(
        "shadowed supersampled 256 spp vs CPU 1024 spp: GPU rel RMSE {gpu_rel:.4}, CPU {cpu_rel:.4}, unshadowed {apart:.4}"
    );
    assert!(
        gpu_rel < 0.05 && gpu_rel <= 1.5 * cpu_rel + 1e-3,
        "GPU {gpu_rel} vs CPU {cpu_rel}"
    );
    assert!(
        apart > 4.0 * gpu_rel,
        "the shadows change the reference by {apart} only"
    );
    // Without the data a shadowed pane is not drawn: the light's (the truth, the V^
    // pyramids) goes with clear_shadows, the stored values of every light with
    // clear_vis_stores.
    r.clear_shadows();
    let (view, w, h) = texel_view(&p, 0);
    let d = with(
        desc(PaneSource::GroundTruth, view.clone(), w, h),
        DEFAULT_VIS.id,
    );
    let mut enc = ctx.device.create_command_encoder(&Default::default());
    assert!(!r.render_radiance(&ctx.device, &ctx.queue, &mut enc, 0, &d, None));
    let pane = |vis| {
        with(
            desc(PaneSource::Method(METHODS[0].id()), view.clone(), w, h),
            vis,
        )
    };
    let shadow_map = VIS_METHODS.iter().find(|m| m.horizon().is_none()).unwrap();
    assert!(r.render_radiance(
        &ctx.device,
        &ctx.queue,
        &mut enc,
        0,
        &pane(DEFAULT_VIS.id),
        None
    ));
    assert!(!r.render_radiance(
        &ctx.device,
        &ctx.queue,
        &mut enc,
        0,
        &pane(shadow_map.id),
        None
    ));
    r.clear_vis_stores();
    assert!(!r.render_radiance(
        &ctx.device,
        &ctx.queue,
        &mut enc,
        0,
        &pane(DEFAULT_VIS.id),
        None
    ));
}

/// The fraction of a pane's values that may be beyond the methods' bound: 0.5% with EWA
/// lookups, else none. EWA's kernel is cut at r^2 = 1, where its weight is still e^-2
/// of the peak's, so a tap that the GPU's f32 r^2 and the CPU's put on either side of 1
/// moves a pixel by a few percent of its value. The directional tests' bound hides it
/// under their bright peaks (the same pixel of their camera is 1% off there); under a
/// dimmer light or a shadow it shows: seen on lavapipe, at most 6 of 9216 values (two
/// pixels), up to 3% of their value, the relative RMSE still under 7e-4.
fn ewa_allowance(d: &PaneDesc) -> f64 {
    match d.view.camera() {
        Some(c) if c.lookup == Lookup::Ewa => 0.005,
        _ => 0.0,
    }
}

/// The built-in sky (its sun at the default light's direction) at 32x16, rotated so that
/// no symmetry of the surface hides a wrong axis, made ready as the CPU reads it.
fn small_sky() -> std::sync::Arc<ndfscope_core::lighting::Lighting> {
    let env = ndfscope_core::lighting::Environment::sky(32, 16, true).rotated(37.0);
    std::sync::Arc::new(ndfscope_core::lighting::Lighting::new(&env, &|_| {}))
}

/// Under an environment, every method under Blinn-Phong and GGX, in the texel-aligned
/// view (levels 0 and 2) and the perspective view (4 probes; and EWA under
/// Blinn-Phong), against the CPU renderer on the surface lit by it (`Prepared::lit_by`),
/// each reading the light its own way (its `EnvRead`: prefiltered lookups of its lobes,
/// its SH series against the environment's, or the quadrature of its own lobe; the
/// diffuse term by the quadrature of its D_A or its SH product). Tolerances: the
/// methods' (max |GPU - CPU| <= 1e-3 * peak + 1e-4, relative RMSE < 1e-3; with EWA on
/// all but 0.5% of the values, [`ewa_allowance`]). The GPU
/// evaluates the same f32 formulas with these differences, each far inside them: the
/// ladder's lookups find their texel by f32 atan2 where the CPU has f64 (a position
/// off by about 1e-5 texel, times the gradient of the prefiltered light); sh's specular
/// term is the sum over the environment's texels of its series (the CPU's f64
/// half-vector projection, summed the other way round); GGX's mean cosine is a series
/// in f32 where the CPU has f64; sums over a few hundred texels round in another order.
/// The ground truth: every texel-aligned level to 1e-4 * peak + 1e-5 (the same sums in
/// the same order), and the supersampled one statistically (as above). The environment
/// must matter: each reference is far from the same method under the directional light.
#[test]
fn environment_matches_the_cpu_renderer() {
    let Some(ctx) = context() else { return };
    let lighting = small_sky();
    let mut worst = (0.0f32, 0.0f64);
    let blend = METHODS
        .iter()
        .find(|e| !(e.make)(&MethodSettings::default()).linear())
        .expect("a method that blends its taps")
        .id();
    for lobe in [
        ndfscope_core::lobes::Lobe::BlinnPhong,
        ndfscope_core::lobes::Lobe::Ggx,
    ] {
        let p = surface_with(lobe == ndfscope_core::lobes::Lobe::Ggx);
        let lit = p.lit_by(lighting.clone());
        let s = Shading {
            lobe,
            alpha: 32.0,
            ..shading()
        };
        let mut r = GpuRenderer::new(&ctx.device, wgpu::TextureFormat::Rgba8Unorm);
        r.set_surface(&ctx.device, &ctx.queue, &p);
        r.set_environment(&ctx.device, &lighting).unwrap();
        let with = |d: PaneDesc| PaneDesc {
            shading: s,
            light: Light::Environment,
            ..d
        };
        let probes = Perspective {
            width: 48,
            height: 32,
            aniso: 4,
            ..Perspective::default()
        };
        let ewa = Perspective {
            aniso: 16,
            lookup: Lookup::Ewa,
            ..probes
        };
        for entry in METHODS {
            let id = entry.id();
            let baked = p.bake(
                entry.build_for(&MethodSettings::default(), Base::of(&s)),
                &|_| {},
            );
            r.set_bake(&ctx.device, &ctx.queue, &p, &baked);
            let mut cases = Vec::new();
            for k in [0usize, 2] {
                let (view, w, h) = texel_view(&p, k);
                cases.push((
                    format!("level {k}"),
                    with(desc(PaneSource::Method(id), view, w, h)),
                    render::method_texel_aligned(&lit, &baked, &s, k),
                    render::method_texel_aligned(&p, &baked, &s, k),
                ));
            }
            // EWA (whose taps the directional tests hold) on linear and on the first
            // method that blends evaluated taps, the others' environment reads being the
            // same whatever the lookup.
            let mut cams = vec![probes];
            if lobe == ndfscope_core::lobes::Lobe::BlinnPhong
                && (id == METHODS[0].id() || id == blend)
            {
                cams.push(ewa);
            }
            for cam in &cams {
                let view = View::Perspective(*cam);
                cases.push((
                    format!("perspective {} aniso {}", cam.lookup.name(), cam.aniso),
                    with(desc(PaneSource::Method(id), view, cam.width, cam.height)),
                    render::method_perspective(&lit, &baked, &s, cam),
                    render::method_perspective(&p, &baked, &s, cam),
                ));
            }
            for (name, d, want, plain) in cases {
                let got = draw(&ctx, &mut r, 0, &d);
                let what = format!("{lobe:?} {id} under the sky {name}");
                let far = ewa_allowance(&d);
                let (e, rel, peak) = assert_method_close(&what, &got, &want, far);
                if far == 0.0 {
                    worst.0 = worst.0.max(e / (1e-3 * peak + 1e-4));
                    worst.1 = worst.1.max(rel);
                }
                let (_, apart, _) = compare(&plain, &want);
                assert!(
                    apart > 0.05,
                    "{what}: the environment changes the pane by {apart} only"
                );
            }
        }
        for k in [0, 1, 3] {
            let (view, w, h) = texel_view(&p, k);
            let got = draw(
                &ctx,
                &mut r,
                1,
                &with(desc(PaneSource::GroundTruth, view, w, h)),
            );
            let want = render::ground_truth_texel_aligned(&lit, &s, k);
            let (max_err, _, peak) = compare(&got, &want);
            println!(
                "{lobe:?} ground truth under the sky, level {k}: max abs error {max_err:.3e} (peak {peak:.3})"
            );
            assert!(
                max_err <= 1e-4 * peak + 1e-5,
                "level {k}: {max_err} (peak {peak})"
            );
        }
        let cam = Perspective {
            width: 32,
            height: 24,
            ..Perspective::default()
        };
        let d = with(desc(
            PaneSource::GroundTruth,
            View::Perspective(cam),
            cam.width,
            cam.height,
        ));
        let got = draw(&ctx, &mut r, 1, &d);
        let reference = render::supersampled_perspective(&lit, &s, &cam, 1024, 99);
        let cpu256 = render::supersampled_perspective(&lit, &s, &cam, 256, 5);
        let (_, gpu_rel, _) = compare(&got, &reference);
        let (_, cpu_rel, _) = compare(&cpu256, &reference);
        println!(
            "{lobe:?} supersampled under the sky, 256 spp vs CPU 1024 spp: GPU rel RMSE {gpu_rel:.4}, CPU {cpu_rel:.4}"
        );
        assert!(
            gpu_rel < 0.05 && gpu_rel <= 1.5 * cpu_rel + 1e-3,
            "GPU {gpu_rel} vs CPU {cpu_rel}"
        );
    }
    println!(
        "panes under the sky (EWA aside): worst max error {:.3} of the bound, worst rel RMSE {:.2e}",
        worst.0, worst.1
    );
}
