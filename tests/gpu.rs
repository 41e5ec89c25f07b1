//! The GPU renderer against the CPU reference renderer, on a Vulkan device (lavapipe in
//! CI). Without one these tests fail, unless NDFSCOPE_SKIP_GPU=1.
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
use ndfscope_core::methods::{METHODS, MethodSettings, all_settings};
use ndfscope_core::planes::Planes;
use ndfscope_core::render::{self, Prepared, Rng};
use ndfscope_core::scene::{Perspective, Shading};
use ndfscope_gpu::{Display, GpuContext, GpuRenderer, PaneDesc, PaneSource, View};

/// A Vulkan device, or None (skip) with NDFSCOPE_SKIP_GPU=1; fails otherwise.
fn context() -> Option<GpuContext> {
    let skip = std::env::var("NDFSCOPE_SKIP_GPU").is_ok_and(|v| v == "1");
    match GpuContext::headless() {
        Ok(c) => {
            assert_eq!(c.info.backend, wgpu::Backend::Vulkan);
            println!(
                "GPU: {} ({:?}, driver {} {})",
                c.info.name, c.info.device_type, c.info.driver, c.info.driver_info
            );
            Some(c)
        }
        Err(e) if skip => {
            ndfscope_core::skip::skip(&format!("NDFSCOPE_SKIP_GPU=1 and no device: {e}"));
            None
        }
        Err(e) => panic!(
            "{e}\nThe GPU tests need a Vulkan device: install mesa-vulkan-drivers (lavapipe) \
             and libvulkan1, or set NDFSCOPE_SKIP_GPU=1 to skip them."
        ),
    }
}

/// A bumpy 128x128 surface: sines of several scales plus per-texel noise, and a colour map.
fn surface() -> Prepared {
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
        roughness: None,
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
        // Isotropic trilinear, and anisotropic filtering of up to 16 probes.
        for aniso in [1, 16] {
            let cam = Perspective { aniso, ..camera() };
            cases.push((
                format!("perspective aniso {aniso}"),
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
    // Supersampled perspective, statistically.
    let cam = camera();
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
    println!("supersampled 256 spp vs CPU 1024 spp: GPU rel RMSE {gpu_rel:.4}, CPU {cpu_rel:.4}");
    assert!(gpu_rel < 0.05, "GPU supersampling rel RMSE {gpu_rel}");
    assert!(
        gpu_rel <= 1.5 * cpu_rel + 1e-3,
        "GPU {gpu_rel} vs CPU {cpu_rel}"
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
            ..base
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
                let want = ndfscope_core::color::tonemap(rad0.data[i * 3 + c], -2.0) as i32;
                worst.0 = worst.0.max((shown0[i * 4 + c] as i32 - want).abs());
            }
            let e: f32 = (0..3)
                .map(|c| rad1.data[i * 3 + c] - rad0.data[i * 3 + c])
                .sum::<f32>()
                / 3.0;
            let want = ndfscope_core::color::diverging(e / 0.05);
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
