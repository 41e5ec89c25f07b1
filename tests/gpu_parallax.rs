//! The GPU's texel-aligned panes with a parallax method (`View::TexelAlignedParallax`)
//! against the CPU's `measure::parallax_methods::method_at` at `ParallaxPoints`' uv', on
//! a Vulkan device (lavapipe in CI). Without one these tests fail, unless
//! NDFSCOPE_SKIP_GPU=1 (then they say so and are counted as skipped).
//!
//! Tolerances. As tests/gpu.rs holds every method: max |GPU - CPU| <= 1e-3 * peak + 1e-4
//! and a relative RMSE under 1e-3. The CPU computes uv' in f64 (then reads the taps at
//! its f32 rounding), the GPU in f32 from per-view constants computed in f64 (u, unit v,
//! pom's J and step): uv' differs by about 1e-6 of the shift, a tap weight by as little,
//! and the shading as tests/gpu.rs explains. pom's march compares g_j <= 0 in f32 where
//! the CPU does in f64, so a ray grazing a sample's height could end a step apart; its
//! segment crossing makes uv' continuous where the profile crosses once, so that moves
//! uv' only where a sliver is entered and left within one step: the test allows 0.1% of
//! the values beyond the bound for pom (measured on lavapipe: none, see the report it
//! prints).
//!
//! The masking methods (smith-slope, horizon-mask) against `ParallaxReads::image`: the
//! same bound at every value, each test says why it holds in f32.
//!
//! (A test binary of its own, linking wgpu again, so that the parallax work does not touch
//! tests/gpu.rs; its five tests run in about 20 s on lavapipe, 2 cores.)

use glam::{DVec2, DVec3, Vec2, Vec3};
use ndfscope_core::lobes::Shading;
use ndfscope_core::map::{ColorMap, NormalMap, Surface};
use ndfscope_core::measure::parallax::Relief;
use ndfscope_core::measure::parallax_methods::{ParallaxPoints, ParallaxReads, method_at};
use ndfscope_core::methods::{Baked, Base, MethodSettings};
use ndfscope_core::parallax::HeightField;
use ndfscope_core::parallax::methods::{
    HORIZON_MASK, Mask, PARALLAX_METHODS, ParallaxMethod, SMITH_SLOPE,
};
use ndfscope_core::parallax::offset::{LevelHeights, ParallaxSettings};
use ndfscope_core::planes::Planes;
use ndfscope_core::render::{self, Prepared};
use ndfscope_core::shadows::Heights;
use ndfscope_gpu::{Display, GpuContext, GpuRenderer, Light, PaneDesc, PaneSource, Parallax, View};

#[path = "support/gpu_context.rs"]
mod gpu_context;
use gpu_context::context;

/// The shadows' test field (shadows::test_field's formula) at 128 x 128, heights 0 to 6
/// level-0 texels: a bump with ridges whose parallax at 15 degrees spans several level-2
/// texels.
fn heights() -> Heights {
    heights_of(128, 128)
}

/// The same formula at `w` x `h`.
fn heights_of(w: usize, h: usize) -> Heights {
    let tau = std::f32::consts::TAU;
    let raw: Vec<f32> = (0..w * h)
        .map(|i| {
            let (x, r) = ((i % w) as f32, (i / w) as f32);
            ((tau * 3.0 * x / w as f32).sin() * (tau * 2.0 * r / h as f32).cos()).max(0.0)
                + 0.3 * (tau * (5.0 * x / w as f32 + 4.0 * r / h as f32)).sin()
        })
        .collect();
    Heights::from_height_map(w, h, &raw, 6.0, false)
}

/// The surface of `heights`' normals with a colour map (so the albedo's taps are read).
fn surface_of(heights: &Heights) -> Prepared {
    let (w, h) = (heights.width, heights.height);
    let normals = NormalMap::from_normals(w, h, heights.normals(), "heights", "test");
    let texels = (0..w * h)
        .map(|i| {
            let (u, v) = ((i % w) as f32 / w as f32, (i / w) as f32 / h as f32);
            Vec3::new(0.5 + 0.4 * u, 0.8 - 0.3 * v, 0.3 + 0.4 * (u * v))
        })
        .collect();
    Prepared::new(Surface {
        normals,
        albedo: Some(ColorMap {
            width: w,
            height: h,
            texels,
        }),
        roughness: None,
    })
}

/// The view of elevation `e_deg` degrees at azimuth 30 degrees (tangent frame).
fn view(e_deg: f64) -> Vec3 {
    let (e, phi) = (e_deg.to_radians(), 30f64.to_radians());
    DVec3::new(e.cos() * phi.cos(), e.cos() * phi.sin(), e.sin()).as_vec3()
}

fn shading(v: Vec3) -> Shading {
    Shading {
        alpha: 32.0,
        kd: 0.3,
        view: v,
        ..Shading::default()
    }
}

/// The methods held here: linear, gaussian, lean (linear parameters), vmf (its lobes
/// blend: each tap evaluated), and an engine rule (filament's).
const METHOD_IDS: [&str; 5] = ["linear", "gaussian", "lean", "vmf", "filament"];

fn bake(p: &Prepared, s: &Shading, id: &str) -> Baked {
    let e = ndfscope_core::methods::by_id(id).expect("a method of METHODS");
    p.bake(
        e.build_for(&MethodSettings::default(), Base::of(s)),
        &|_| {},
    )
}

/// The texel-aligned pane of method `id` at level `k`, with parallax `parallax` (None:
/// today's `View::TexelAligned`).
fn pane(
    p: &Prepared,
    id: &'static str,
    s: Shading,
    k: usize,
    parallax: Option<Parallax>,
) -> PaneDesc {
    let (w, h) = p.level_size(k);
    let center = Vec2::new(p.map.width as f32, p.map.height as f32) * 0.5;
    let view = match parallax {
        Some(parallax) => View::TexelAlignedParallax {
            level: k,
            center,
            zoom: 1.0,
            parallax,
        },
        None => View::TexelAligned {
            level: k,
            center,
            zoom: 1.0,
        },
    };
    PaneDesc {
        source: PaneSource::Method(id),
        view,
        shading: s,
        spp: 1,
        seed: 1,
        exposure: -2.0,
        display: Display::Radiance,
        width: w as u32,
        height: h as u32,
        light: Light::Direction,
    }
}

/// Render one pane and read its radiance back; None when nothing was drawn.
fn draw(ctx: &GpuContext, r: &mut GpuRenderer, d: &PaneDesc) -> Option<Planes> {
    let mut enc = ctx.device.create_command_encoder(&Default::default());
    let drawn = r.render_radiance(&ctx.device, &ctx.queue, &mut enc, 0, d, None);
    ctx.queue.submit([enc.finish()]);
    drawn.then(|| r.read_radiance(&ctx.device, &ctx.queue, 0))
}

/// How `got` departs from `want`.
struct Departure {
    max_err: f32,
    peak: f32,
    rel_rmse: f64,
    /// Values beyond 1e-3 * peak + 1e-4.
    beyond: usize,
    values: usize,
}

fn departure(got: &Planes, want: &Planes) -> Departure {
    assert_eq!((got.width, got.height), (want.width, want.height));
    let peak = want.data.iter().fold(0.0f32, |m, v| m.max(v.abs()));
    let bound = 1e-3 * peak + 1e-4;
    let (mut se, mut sr, mut max_err, mut beyond) = (0.0f64, 0.0f64, 0.0f32, 0);
    for (a, b) in got.data.iter().zip(&want.data) {
        assert!(a.is_finite(), "non-finite GPU value");
        let e = (a - b).abs();
        max_err = max_err.max(e);
        beyond += (e > bound) as usize;
        se += ((a - b) as f64).powi(2);
        sr += (*b as f64).powi(2);
    }
    Departure {
        max_err,
        peak,
        rel_rmse: (se / sr.max(1e-30)).sqrt(),
        beyond,
        values: got.data.len(),
    }
}

/// The CPU's image of `baked` read where parallax method `m` reads level `k`.
fn cpu_image(
    p: &Prepared,
    baked: &Baked,
    s: &Shading,
    field: &HeightField,
    m: &'static ParallaxMethod,
    k: usize,
    settings: &ParallaxSettings,
) -> Planes {
    let (w, h) = p.level_size(k);
    let offsets = vec![DVec2::ZERO; w * h];
    let lh = LevelHeights::new(field, k);
    let points = ParallaxPoints::new(m, &lh, field, s.v(), &offsets, settings);
    method_at(p, baked, s, k, &points.uv)
}

/// Every point method of PARALLAX_METHODS (offset, offset-limited, pom; `none`, today's
/// pane) on the GPU against the CPU's `method_at` at its uv', at elevations 15 and 45
/// degrees, levels 2 and 3, for linear, gaussian, lean, vmf and filament's rule; pom also
/// with its step counts moved (4, 64). The masking methods are held by
/// `smith_slope_matches_the_cpu` and `horizon_mask_matches_the_cpu` (skipped here). Each
/// point method's image departs from none's by far more than the tolerance (the parallax
/// reaches the GPU).
#[test]
fn parallax_methods_match_the_cpu() {
    let Some(ctx) = context() else { return };
    let hts = heights();
    let p = surface_of(&hts);
    let relief = Relief::new(hts, 1.0);
    let field = &relief.field;
    let mut r = GpuRenderer::new(&ctx.device, wgpu::TextureFormat::Rgba8Unorm);
    r.set_surface(&ctx.device, &ctx.queue, &p);
    r.set_heights(&ctx.device, &ctx.queue, field);
    let moved = ParallaxSettings {
        pom_min_steps: 4,
        pom_max_steps: 64,
    };
    let mut compared = 0;
    let mut worst_rel = 0.0f64;
    let mut worst_max = 0.0f32;
    for id in METHOD_IDS {
        let s0 = shading(view(45.0));
        let baked = bake(&p, &s0, id);
        r.set_bake(&ctx.device, &ctx.queue, &p, &baked);
        for e in [15.0, 45.0] {
            let s = shading(view(e));
            for k in [2usize, 3] {
                let today = draw(&ctx, &mut r, &pane(&p, id, s, k, None)).expect("drawn");
                let cpu_none = render::method_texel_aligned(&p, &baked, &s, k);
                for m in PARALLAX_METHODS.iter().filter(|m| m.mask == Mask::None) {
                    let mut runs = vec![ParallaxSettings::default()];
                    if m.id == "pom" {
                        runs.push(moved);
                    }
                    for settings in runs {
                        let par = Parallax {
                            method: m.id,
                            settings,
                        };
                        let d = pane(&p, id, s, k, Some(par));
                        let name = format!(
                            "{id} + {} (pom steps {}..{}) e {e} level {k}",
                            m.id, settings.pom_min_steps, settings.pom_max_steps
                        );
                        assert_eq!(d.check(), Ok(()), "{name}");
                        let got = draw(&ctx, &mut r, &d).expect("drawn");
                        let want = cpu_image(&p, &baked, &s, field, m, k, &settings);
                        let dep = departure(&got, &want);
                        let moved_by = departure(&want, &cpu_none).rel_rmse;
                        println!(
                            "{name}: max abs error {:.3e} (peak {:.3}), rel RMSE {:.3e}, \
                             {} of {} values beyond the bound; CPU image vs none: rel RMSE {moved_by:.3e}",
                            dep.max_err, dep.peak, dep.rel_rmse, dep.beyond, dep.values
                        );
                        assert!(dep.peak > 0.0, "{name}: black reference");
                        assert!(
                            dep.rel_rmse < 1e-3,
                            "{name}: relative RMSE {}",
                            dep.rel_rmse
                        );
                        let allowed = if m.id == "pom" { dep.values / 1000 } else { 0 };
                        assert!(
                            dep.beyond <= allowed,
                            "{name}: {} values beyond 1e-3 * {} + 1e-4 (max {}), {allowed} allowed",
                            dep.beyond,
                            dep.peak,
                            dep.max_err
                        );
                        if m.mask == Mask::None && m.id != "none" {
                            assert!(
                                moved_by > 0.03,
                                "{name}: moved from none by {moved_by} only"
                            );
                        }
                        if m.id == "none" {
                            // Today's pane, bit for bit.
                            let bits =
                                |p: &Planes| p.data.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                            assert_eq!(bits(&got), bits(&today), "{name}: not today's pane");
                        }
                        worst_rel = worst_rel.max(dep.rel_rmse);
                        worst_max = worst_max.max(dep.max_err / dep.peak);
                        compared += 1;
                    }
                }
            }
        }
    }
    println!(
        "{compared} panes compared; worst max abs error {worst_max:.3e} of the peak, worst \
         rel RMSE {worst_rel:.3e}"
    );
    // 5 methods x 2 elevations x 2 levels x (none, offset, offset-limited, pom x 2).
    assert_eq!(compared, 5 * 2 * 2 * 5);
}

/// smith-slope on the GPU (pane_parallax.wgsl's smith_factors, f32) against the CPU's
/// `ParallaxReads::image(&SMITH_SLOPE, ..)` (smith_factors in f64 from the same f32
/// moments) for linear, gaussian, lean, vmf and filament's rule, at levels 0, 2, 3: within tests/gpu.rs's bound (max |GPU - CPU| <= 1e-3 * peak +
/// 1e-4 at every value, relative RMSE under 1e-3). Why that bound holds for f32: the
/// moments are the same f32 values on both sides; Sigma_n = M - Bbar Bbar^T is formed by
/// fma and Sigma_c as e K without cancellation, so the f32 factors carry a few ulps of
/// relative error where Sigma_n is not far below rounding (the guard), and rho_v =
/// exp(ln G - ln Z_v) moves by |ln G| ulps (about 1e-6 where |ln G| < 10); erfcc's own
/// error (1.2e-7) is shared. The worst is printed (measured on lavapipe: see the report).
/// Besides 15 and 45 degrees, a grazing view and light (4 and 1.5 degrees) meet the
/// diffuse guard and G's tail (c_0 / s_0 < -3, the continued fraction) at levels 2 and
/// 3 (asserted, counted from the CPU's moments); measured there up to 5e-5 of the peak.
/// At level 0 (Sigma_n = 0, rho_v = 1, the factor 1) the pane is the method's own
/// texel-aligned pane bit for bit. At levels 2 and 3 the masking moves the image (from
/// the method's own, CPU) by more than the tolerance, so the factors reach the GPU. A
/// smith-slope pane without the moments uploaded draws nothing.
#[test]
fn smith_slope_matches_the_cpu() {
    let Some(ctx) = context() else { return };
    let hts = heights();
    let p = surface_of(&hts);
    let relief = Relief::new(hts, 1.0);
    let mut r = GpuRenderer::new(&ctx.device, wgpu::TextureFormat::Rgba8Unorm);
    r.set_surface(&ctx.device, &ctx.queue, &p);
    r.set_heights(&ctx.device, &ctx.queue, &relief.field);
    let settings = ParallaxSettings::default();
    let par = Parallax::new(SMITH_SLOPE.id);
    {
        let s = shading(view(45.0));
        let baked = bake(&p, &s, "linear");
        r.set_bake(&ctx.device, &ctx.queue, &p, &baked);
        let d = pane(&p, "linear", s, 2, Some(par));
        assert_eq!(d.check(), Ok(()));
        assert!(!r.has_slope_moments());
        assert!(
            draw(&ctx, &mut r, &d).is_none(),
            "drawn without the moments"
        );
    }
    r.set_slope_moments(&ctx.device, &ctx.queue, &p);
    assert!(r.has_slope_moments());
    // The reads per shading and level (the baked methods share them).
    let grazing = {
        let (e, phi) = (1.5f64.to_radians(), 200f64.to_radians());
        Shading {
            light: DVec3::new(e.cos() * phi.cos(), e.cos() * phi.sin(), e.sin()).as_vec3(),
            ..shading(view(4.0))
        }
    };
    let mut reads = Vec::new();
    // The guards and G's tail met at levels 2 and 3.
    let (mut guarded, mut tails) = (0usize, 0usize);
    for (e, s) in [
        ("15", shading(view(15.0))),
        ("45", shading(view(45.0))),
        ("4, light at 1.5", grazing),
    ] {
        for k in [0usize, 2, 3] {
            let (w, h) = p.level_size(k);
            let offsets = vec![DVec2::ZERO; w * h];
            let rd = ParallaxReads::new(&p, &relief, &s, k, &offsets, &settings);
            println!(
                "e {e} level {k}: faces away {} and diffuse guarded {} of {} texels",
                rd.counts.faces_away, rd.counts.diffuse_guarded, rd.counts.texels
            );
            if k > 0 {
                // (Level 0's Sigma_n is rounding, 0 by smith_factors' guard.)
                let tail = tail_texels(&rd, s.v());
                println!("e {e} level {k}: c_0 / s_0 below -3 (G's tail) at {tail} texels");
                guarded += rd.counts.diffuse_guarded;
                tails += tail;
            }
            reads.push((e, k, s, rd));
        }
    }
    let (mut worst_max, mut worst_rel) = (0.0f32, 0.0f64);
    let mut compared = 0;
    for id in METHOD_IDS {
        let baked = bake(&p, &shading(view(45.0)), id);
        r.set_bake(&ctx.device, &ctx.queue, &p, &baked);
        for (e, k, s, rd) in &reads {
            let (e, k, s) = (*e, *k, *s);
            let name = format!("{id} + smith-slope e {e} level {k}");
            let got = draw(&ctx, &mut r, &pane(&p, id, s, k, Some(par))).expect("drawn");
            let want = rd.image(&SMITH_SLOPE, &p, &baked, &s);
            let dep = departure(&got, &want);
            let own = render::method_texel_aligned(&p, &baked, &s, k);
            let masked_by = departure(&want, &own);
            println!(
                "{name}: max abs error {:.3e} (peak {:.3}, {:.3e} of it), rel RMSE {:.3e}, \
                 {} of {} values beyond the bound; CPU masked vs own: max {:.3e} of the \
                 peak, rel RMSE {:.3e}",
                dep.max_err,
                dep.peak,
                dep.max_err / dep.peak,
                dep.rel_rmse,
                dep.beyond,
                dep.values,
                masked_by.max_err / masked_by.peak,
                masked_by.rel_rmse
            );
            assert!(dep.peak > 0.0, "{name}: black reference");
            assert!(
                dep.rel_rmse < 1e-3,
                "{name}: relative RMSE {}",
                dep.rel_rmse
            );
            assert_eq!(
                dep.beyond, 0,
                "{name}: values beyond 1e-3 * {} + 1e-4 (max {})",
                dep.peak, dep.max_err
            );
            if k == 0 {
                let today = draw(&ctx, &mut r, &pane(&p, id, s, k, None)).expect("drawn");
                let bits = |p: &Planes| p.data.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                assert_eq!(
                    bits(&got),
                    bits(&today),
                    "{name}: not the method's own pane"
                );
            } else {
                assert!(
                    masked_by.max_err > 1e-3 * masked_by.peak + 1e-4,
                    "{name}: the masking moves the CPU image by {} only",
                    masked_by.max_err
                );
            }
            worst_max = worst_max.max(dep.max_err / dep.peak);
            worst_rel = worst_rel.max(dep.rel_rmse);
            compared += 1;
        }
    }
    println!(
        "smith-slope: {compared} panes compared; worst max abs error {worst_max:.3e} of the \
         peak, worst rel RMSE {worst_rel:.3e}"
    );
    assert_eq!(compared, 5 * 3 * 3);
    assert!(guarded > 0, "the diffuse guard is not met");
    assert!(tails > 0, "G's tail is not met");
}

/// horizon-mask on the GPU (pane_parallax.wgsl's horizon_texel: T's level-0 texels with
/// R_k's composite weights times the uploaded W_x) against the CPU's
/// `ParallaxReads::image(&HORIZON_MASK, ..)` (`HorizonMask::image`) for linear, gaussian,
/// lean, vmf and filament's rule (linear parameters: W-weighted parameters and albedo;
/// vmf: the W factor on its own value), at elevations 15 and 45 degrees and 4 degrees
/// (where the horizon hides much), levels 0, 2, 3: within tests/gpu.rs's bound at every
/// value, relative RMSE under 1e-3 (the same W_x on both sides, from the CPU; the
/// weighted sums differ by f32 summation order, R_k level by level on the CPU and the
/// composite weights once here, about 1e-7 relative, below the shading's own GPU-CPU
/// difference). At level 0 the image is the method's own (W par / W) within the same
/// bound; at levels 2 and 3 the masking moves it by more than the bound. Weights made
/// for another view draw nothing. Also on a 100 x 76 map (fractional R_k weights),
/// linear and vmf at 15 degrees, levels 2 and 3.
#[test]
fn horizon_mask_matches_the_cpu() {
    let Some(ctx) = context() else { return };
    let hts = heights();
    let p = surface_of(&hts);
    let relief = Relief::new(hts, 1.0);
    let mut r = GpuRenderer::new(&ctx.device, wgpu::TextureFormat::Rgba8Unorm);
    r.set_surface(&ctx.device, &ctx.queue, &p);
    r.set_heights(&ctx.device, &ctx.queue, &relief.field);
    let settings = ParallaxSettings::default();
    let par = Parallax::new(HORIZON_MASK.id);
    let bakes: Vec<(&str, Baked)> = METHOD_IDS
        .iter()
        .map(|&id| (id, bake(&p, &shading(view(45.0)), id)))
        .collect();
    {
        let (id, baked) = &bakes[0];
        r.set_bake(&ctx.device, &ctx.queue, &p, baked);
        let d = pane(&p, id, shading(view(30.0)), 2, Some(par));
        assert_eq!(d.check(), Ok(()));
        assert!(draw(&ctx, &mut r, &d).is_none(), "drawn without weights");
        r.set_horizon_mask(&ctx.device, &ctx.queue, &p, &relief, &shading(view(31.0)));
        assert!(
            draw(&ctx, &mut r, &d).is_none(),
            "drawn with another view's weights"
        );
    }
    let (mut worst_max, mut worst_rel) = (0.0f32, 0.0f64);
    let mut compared = 0;
    for e in [15.0, 45.0, 4.0] {
        let s = shading(view(e));
        r.set_horizon_mask(&ctx.device, &ctx.queue, &p, &relief, &s);
        assert_eq!(r.horizon_mask_view(), Some(s.v()));
        for k in [0usize, 2, 3] {
            let (w, h) = p.level_size(k);
            let offsets = vec![DVec2::ZERO; w * h];
            let rd = ParallaxReads::new(&p, &relief, &s, k, &offsets, &settings);
            println!(
                "e {e} level {k}: seen fraction {:.3}, {} of {} texels all hidden",
                rd.horizon.seen_fraction,
                rd.horizon.all_hidden,
                w * h
            );
            for (id, baked) in &bakes {
                r.set_bake(&ctx.device, &ctx.queue, &p, baked);
                let name = format!("{id} + horizon-mask e {e} level {k}");
                let got = draw(&ctx, &mut r, &pane(&p, id, s, k, Some(par))).expect("drawn");
                let want = rd.image(&HORIZON_MASK, &p, baked, &s);
                let dep = departure(&got, &want);
                let own = render::method_texel_aligned(&p, baked, &s, k);
                let masked_by = departure(&want, &own);
                println!(
                    "{name}: max abs error {:.3e} (peak {:.3}, {:.3e} of it), rel RMSE {:.3e}, \
                     {} of {} values beyond the bound; CPU masked vs own: max {:.3e} of the \
                     peak, rel RMSE {:.3e}",
                    dep.max_err,
                    dep.peak,
                    dep.max_err / dep.peak,
                    dep.rel_rmse,
                    dep.beyond,
                    dep.values,
                    masked_by.max_err / masked_by.peak,
                    masked_by.rel_rmse
                );
                assert!(dep.peak > 0.0, "{name}: black reference");
                assert!(
                    dep.rel_rmse < 1e-3,
                    "{name}: relative RMSE {}",
                    dep.rel_rmse
                );
                assert_eq!(
                    dep.beyond, 0,
                    "{name}: values beyond 1e-3 * {} + 1e-4 (max {})",
                    dep.peak, dep.max_err
                );
                if k == 0 {
                    let from_own = departure(&got, &own);
                    assert_eq!(
                        from_own.beyond, 0,
                        "{name}: level 0 is not the method's own (max {})",
                        from_own.max_err
                    );
                } else {
                    assert!(
                        masked_by.max_err > 1e-3 * masked_by.peak + 1e-4,
                        "{name}: the masking moves the CPU image by {} only",
                        masked_by.max_err
                    );
                }
                worst_max = worst_max.max(dep.max_err / dep.peak);
                worst_rel = worst_rel.max(dep.rel_rmse);
                compared += 1;
            }
        }
    }
    println!(
        "horizon-mask: {compared} panes compared; worst max abs error {worst_max:.3e} of the \
         peak, worst rel RMSE {worst_rel:.3e}"
    );
    assert_eq!(compared, 5 * 3 * 3);
    // A map whose sides do not halve exactly (100 x 76: level 3 is 12 x 9 of 25 x 19),
    // where R_k's composite weights are fractional: the same bound.
    let hts = heights_of(100, 76);
    let p = surface_of(&hts);
    let relief = Relief::new(hts, 1.0);
    r.set_surface(&ctx.device, &ctx.queue, &p);
    r.set_heights(&ctx.device, &ctx.queue, &relief.field);
    let s = shading(view(15.0));
    r.set_horizon_mask(&ctx.device, &ctx.queue, &p, &relief, &s);
    for id in ["linear", "vmf"] {
        let baked = bake(&p, &s, id);
        r.set_bake(&ctx.device, &ctx.queue, &p, &baked);
        for k in [2usize, 3] {
            let (w, h) = p.level_size(k);
            let offsets = vec![DVec2::ZERO; w * h];
            let rd = ParallaxReads::new(&p, &relief, &s, k, &offsets, &settings);
            let name = format!("{id} + horizon-mask on 100 x 76, level {k} ({w} x {h})");
            let got = draw(&ctx, &mut r, &pane(&p, id, s, k, Some(par))).expect("drawn");
            let dep = departure(&got, &rd.image(&HORIZON_MASK, &p, &baked, &s));
            println!(
                "{name}: max abs error {:.3e} of the peak, rel RMSE {:.3e}",
                dep.max_err / dep.peak,
                dep.rel_rmse
            );
            assert!(
                dep.beyond == 0 && dep.rel_rmse < 1e-3,
                "{name}: max {} (peak {}), rel RMSE {}",
                dep.max_err,
                dep.peak,
                dep.rel_rmse
            );
        }
    }
}

/// The level's texels whose Z_v = G(c_0, s_0) is read in G's tail (c_0 / s_0 < -3,
/// `masking::g_pos`' continued fraction), from the moments without smith_factors' guard.
fn tail_texels(rd: &ParallaxReads, v: Vec3) -> usize {
    use ndfscope_core::parallax::masking::{ViewMasking, slope_gaussian};
    let v = DVec3::new(v.x as f64, v.y as f64, v.z as f64);
    rd.moments
        .moments
        .data
        .chunks(5)
        .filter(|m| {
            let m = [m[0], m[1], m[2], m[3], m[4]].map(f64::from);
            let bbar = DVec2::new(m[0], m[1]);
            let vm = ViewMasking::new(v, bbar, slope_gaussian(bbar, [m[2], m[3], m[4]], 0.0));
            vm.s0 > 0.0 && vm.c0 / vm.s0 < -3.0
        })
        .count()
}

/// Towards the vertical the parallax vanishes. Straight down (v = (0, 0, 1), u = 0)
/// every point method reads the base point itself: its GPU image is today's pane within
/// 1e-6 of the peak (f32: the taps' weights are 1 and 0 there). At 89 degrees the shift
/// is at most max |H_k| cot 89 degrees, about 0.1 level-0 texel here: the GPU still equals
/// the CPU's `method_at` within the tolerances above, and its departure from none (rel
/// RMSE) is at most 0.15 of the one at 80 degrees (a small shift moves the image
/// linearly: offset's shift is H_k cot e, offset-limited's H_k cos e, a ratio of 0.10
/// either way). Not within 1e-3 of the peak of none: on these 6-texel heights, with
/// alpha 32, a tenth of a level-0 texel moves a level-2 pixel by up to 2.9% of the peak
/// (measured; the report prints each).
#[test]
fn near_vertical_views_read_the_base_point() {
    let Some(ctx) = context() else { return };
    let hts = heights();
    let p = surface_of(&hts);
    let relief = Relief::new(hts, 1.0);
    let field = &relief.field;
    let mut r = GpuRenderer::new(&ctx.device, wgpu::TextureFormat::Rgba8Unorm);
    r.set_surface(&ctx.device, &ctx.queue, &p);
    r.set_heights(&ctx.device, &ctx.queue, field);
    let settings = ParallaxSettings::default();
    for id in METHOD_IDS {
        let baked = bake(&p, &shading(view(89.0)), id);
        r.set_bake(&ctx.device, &ctx.queue, &p, &baked);
        for k in [2usize, 3] {
            // (The departure from none, rel RMSE, per elevation.)
            let mut moved = Vec::new();
            for e in [90.0, 89.0, 80.0] {
                let s = shading(if e == 90.0 { Vec3::Z } else { view(e) });
                let none = draw(&ctx, &mut r, &pane(&p, id, s, k, None)).expect("drawn");
                for m in PARALLAX_METHODS.iter().filter(|m| m.mask == Mask::None) {
                    let name = format!("{id} + {} at {e} degrees, level {k}", m.id);
                    let d = pane(&p, id, s, k, Some(Parallax::new(m.id)));
                    let got = draw(&ctx, &mut r, &d).expect("drawn");
                    let from_none = departure(&got, &none);
                    let cpu = departure(&got, &cpu_image(&p, &baked, &s, field, m, k, &settings));
                    println!(
                        "{name}: from none max {:.3e} of the peak, rel RMSE {:.3e}; \
                         against the CPU max {:.3e} of the peak",
                        from_none.max_err / from_none.peak,
                        from_none.rel_rmse,
                        cpu.max_err / cpu.peak
                    );
                    assert!(
                        cpu.beyond == 0 && cpu.rel_rmse < 1e-3,
                        "{name}: against the CPU max {} (peak {}), rel RMSE {}",
                        cpu.max_err,
                        cpu.peak,
                        cpu.rel_rmse
                    );
                    if e == 90.0 {
                        assert!(
                            from_none.max_err <= 1e-6 * from_none.peak,
                            "{name}: {} from none straight down (peak {})",
                            from_none.max_err,
                            from_none.peak
                        );
                    }
                    moved.push((m.id, e, from_none.rel_rmse));
                }
            }
            for m in PARALLAX_METHODS
                .iter()
                .filter(|m| m.mask == Mask::None && m.id != "none")
            {
                let at = |e: f64| {
                    moved
                        .iter()
                        .find(|(id, el, _)| *id == m.id && *el == e)
                        .map(|t| t.2)
                        .unwrap()
                };
                let (near, far) = (at(89.0), at(80.0));
                println!(
                    "{id} + {} level {k}: departure from none at 89 degrees {:.3} of the one at 80",
                    m.id,
                    near / far
                );
                assert!(
                    far > 0.0 && near <= 0.15 * far,
                    "{id} + {} level {k}: {near} vs {far}",
                    m.id
                );
            }
        }
    }
}

/// A parallax pane without heights uploaded draws nothing; the ground truth with a
/// parallax method and a shadowed parallax pane are refused by `check`, named.
#[test]
fn parallax_panes_the_gpu_does_not_draw_are_refused() {
    let Some(ctx) = context() else { return };
    let hts = heights();
    let p = surface_of(&hts);
    let s = shading(view(30.0));
    let mut r = GpuRenderer::new(&ctx.device, wgpu::TextureFormat::Rgba8Unorm);
    r.set_surface(&ctx.device, &ctx.queue, &p);
    let baked = bake(&p, &s, "linear");
    r.set_bake(&ctx.device, &ctx.queue, &p, &baked);
    let d = pane(&p, "linear", s, 2, Some(Parallax::new("pom")));
    assert_eq!(d.check(), Ok(()));
    assert!(!r.has_heights());
    assert!(draw(&ctx, &mut r, &d).is_none(), "drawn without heights");
    let gt = PaneDesc {
        source: PaneSource::GroundTruth,
        ..d.clone()
    };
    assert!(gt.check().unwrap_err().contains("GT*"));
    let shadowed = PaneDesc {
        light: Light::Shadowed { vis: "smith" },
        ..d.clone()
    };
    assert!(shadowed.check().unwrap_err().contains("pom"));
    let unknown = pane(&p, "linear", s, 2, Some(Parallax::new("nonsense")));
    assert!(unknown.check().unwrap_err().contains("nonsense"));
}
