//! Long work says what it costs: before a reference, a cost curve, a shimmer measurement
//! or a truth under an environment starts, its time is estimated from the work's size and
//! a probe of the real work (its shading, its light, its camera), so that past
//! [`BUDGET_SECONDS`] the command line can ask for `--force` and the app for a "Start
//! anyway" (both read these functions; neither runs the work to know its cost).

use crate::Result;
use crate::lighting::{Environment, Lighting};
use crate::lobes::Shading;
use crate::map::procedural;
use crate::render::{
    Perspective, Prepared, ground_truth_env_texel_aligned, supersampled_perspective,
};
use std::sync::Arc;
use web_time::Instant;

/// The time a command or a window's job may take before it asks: ten minutes.
pub const BUDGET_SECONDS: f64 = 600.0;

/// "12 s", "3 min" or "1.2 h".
pub fn duration(secs: f64) -> String {
    if secs < 90.0 {
        format!("{secs:.0} s")
    } else if secs < 5400.0 {
        format!("{:.0} min", secs / 60.0)
    } else {
        format!("{:.1} h", secs / 3600.0)
    }
}

/// The wall time of one supersampled sample of `cam`'s view, all cores together: a probe
/// of the same view (the shading, its environment and the camera are the real work's)
/// at 2 samples a pixel, from 8 x 6 pixels doubled in each direction until a run takes
/// 20 ms (a smaller probe's time is its fixed costs, the thread pool's dispatch and the
/// image, not its samples; at most 256 x 192 pixels), the faster of two runs at that size.
/// It runs on a thread pool of its own, as many threads as rayon's: in the app another
/// job may hold rayon's pool for seconds, and a probe queued behind it would time the
/// wait; beside it, the probe shares the cores as the real work will.
pub fn seconds_per_sample(p: &Prepared, s: &Shading, cam: &Perspective) -> f64 {
    const SPP: usize = 2;
    let cores = rayon::current_num_threads().max(1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(cores)
        .thread_name(|i| format!("cost probe {i}"))
        .build()
        .ok();
    let run = |probe: &Perspective, seed: u64| {
        let work = || supersampled_perspective(p, s, probe, SPP, 0x9B0B_E000 + seed);
        let t = Instant::now();
        let img = match &pool {
            Some(pool) => pool.install(work),
            None => work(),
        };
        std::hint::black_box(&img);
        t.elapsed().as_secs_f64()
    };
    let mut probe = Perspective {
        width: 8,
        height: 6,
        ..*cam
    };
    let mut seed = 0;
    let mut t = run(&probe, seed);
    while t < 0.02 && probe.width < 256 {
        probe.width *= 2;
        probe.height *= 2;
        seed += 1;
        t = run(&probe, seed);
    }
    let best = t.min(run(&probe, seed + 1));
    let samples = (probe.width * probe.height * SPP) as f64;
    // The probe's rows run in parallel as the real work's do, but a probe of few rows
    // keeps at most that many cores busy: count it as if it used them all (an estimate
    // on the low side by at most that ratio on a machine of more cores).
    let cores = cores as f64;
    best / samples * (cores.min(probe.height as f64) / cores)
}

/// The environments a probe lights the view with, before the real one is made (the cost
/// of a sample is linear in the environment's texels: the truth sums them all).
pub const PROBE_ENVS: [(usize, usize); 2] = [(64, 32), (128, 64)];

/// Small versions of an environment at [`PROBE_ENVS`], prefiltered, and how long each
/// prefilter took: probes of the work's cost before the real one is prefiltered.
pub struct EnvProbes {
    pub lit: [Arc<Lighting>; 2],
    pub prefilter_seconds: [f64; 2],
}

/// [`EnvProbes`] of `env`.
pub fn env_probes(env: &Environment) -> Result<EnvProbes> {
    let [a, b] = PROBE_ENVS;
    let lit = |(w, h): (usize, usize)| -> Result<(Arc<Lighting>, f64)> {
        let small = env.resized(w, h)?;
        let t = Instant::now();
        let l = Arc::new(Lighting::new(&small, &|_| {}));
        Ok((l, t.elapsed().as_secs_f64()))
    };
    let ((la, ta), (lb, tb)) = (lit(a)?, lit(b)?);
    Ok(EnvProbes {
        lit: [la, lb],
        prefilter_seconds: [ta, tb],
    })
}

/// The prefilter of the environment at `w` x `h` texels (`Lighting::new`), from the
/// probes' times: a power of the texel count fitted through the two (its exponent held
/// between 1 and 1.5: each level of the ladder is made at up to the environment's
/// resolution, and its lobes' reach in texels grows with it), so on the high side.
pub fn prefilter_seconds(probes: &EnvProbes, (w, h): (usize, usize)) -> f64 {
    let [t0, t1] = probes.prefilter_seconds;
    let n: Vec<f64> = PROBE_ENVS.iter().map(|(a, b)| (a * b) as f64).collect();
    let n_want = (w * h) as f64;
    if n_want <= n[1] {
        return t1 * n_want / n[1];
    }
    let exponent = ((t1 / t0.max(1e-9)).ln() / (n[1] / n[0]).ln()).clamp(1.0, 1.5);
    t1 * (n_want / n[1]).powf(exponent)
}

/// `t[1]` extrapolated linearly in the texel count from the probes' times `t` at
/// [`PROBE_ENVS`] to an environment of `w` x `h` texels (never below the larger probe's).
fn extrapolate(t: [f64; 2], (w, h): (usize, usize)) -> f64 {
    let n: Vec<f64> = PROBE_ENVS.iter().map(|(a, b)| (a * b) as f64).collect();
    let slope = ((t[1] - t[0]) / (n[1] - n[0])).max(0.0);
    t[1] + slope * ((w * h) as f64 - n[1]).max(0.0)
}

/// [`seconds_per_sample`] under an environment of `w` x `h` texels, from probes under two
/// small ones (`lit[i]` at [`PROBE_ENVS`]`[i]`), extrapolated linearly in the texel count.
pub fn seconds_per_sample_lit(
    p: &Prepared,
    s: &Shading,
    cam: &Perspective,
    lit: &[Arc<Lighting>; 2],
    size: (usize, usize),
) -> f64 {
    let t = [0, 1].map(|i| seconds_per_sample(&p.lit_by(lit[i].clone()), s, cam));
    extrapolate(t, size)
}

/// The wall time of the quadrature truth under an environment of `w` x `h` texels
/// (`ground_truth_env_texel_aligned`), per level-0 texel: probes of 16 x 16 texels under
/// two small versions of it (`lit[i]` at [`PROBE_ENVS`]`[i]`), the faster of two runs
/// each, linear in the environment's texel count. A method that reads the environment
/// by quadrature costs about as much per texel of its level.
pub fn seconds_per_env_texel(s: &Shading, lit: &[Arc<Lighting>; 2], size: (usize, usize)) -> f64 {
    let probe = Prepared::new(procedural::builtin("tiles", 16, 16).expect("a builtin map"));
    let time = |l: &Lighting| {
        (0..2)
            .map(|_| {
                let t = Instant::now();
                std::hint::black_box(ground_truth_env_texel_aligned(&probe, s, l, 0, &|_| {}));
                t.elapsed().as_secs_f64() / 256.0
            })
            .fold(f64::INFINITY, f64::min)
    };
    extrapolate([time(&lit[0]), time(&lit[1])], size)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations_read_in_the_unit_that_fits() {
        assert_eq!(duration(12.4), "12 s");
        assert_eq!(duration(180.0), "3 min");
        assert_eq!(duration(2.0 * 3600.0), "2.0 h");
    }

    #[test]
    fn the_extrapolation_is_linear_in_texels_and_never_below_the_probe() {
        let n0 = (64 * 32) as f64;
        let n1 = (128 * 64) as f64;
        // 1 s per texel of the environment, from 0.
        let t = [n0, n1];
        assert!((extrapolate(t, (256, 128)) - (256 * 128) as f64).abs() < 1e-6);
        assert_eq!(extrapolate(t, (32, 16)), n1);
        // A probe that got faster under more texels (noise): flat, not falling.
        assert_eq!(extrapolate([2.0, 1.0], (4096, 2048)), 1.0);
    }

    #[test]
    fn the_prefilter_grows_as_a_power_of_the_texels_between_1_and_1_5() {
        let env = Environment::from_spec("builtin:sky").unwrap();
        let mut p = env_probes(&env).unwrap();
        // 4 times the texels took 5 times as long: exponent log 5 / log 4.
        p.prefilter_seconds = [0.2, 1.0];
        let e = 5f64.ln() / 4f64.ln();
        let got = prefilter_seconds(&p, (512, 256));
        assert!((got - 16f64.powf(e)).abs() < 1e-9, "{got}");
        // Noise that made the larger probe faster: linear, never falling.
        p.prefilter_seconds = [1.0, 0.5];
        assert!((prefilter_seconds(&p, (512, 256)) - 8.0).abs() < 1e-9);
        // Quadratic probes: held at 1.5.
        p.prefilter_seconds = [0.1, 1.6];
        assert!((prefilter_seconds(&p, (512, 256)) - 1.6 * 64.0).abs() < 1e-9);
    }
}
