//! Long work says what it costs: before a reference starts, its time is estimated from the
//! work's size and a probe of the real work, and past [`BUDGET_SECONDS`] the command says
//! so in one line and asks for `--force`.

use anyhow::{Result, bail};
use ndfscope_core::lighting::Lighting;
use ndfscope_core::lobes::Shading;
use ndfscope_core::render::{Perspective, Prepared, supersampled_perspective};
use std::sync::Arc;
use std::time::Instant;

/// The time a command may take before it asks for `--force`: ten minutes.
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
/// of 8 x 6 pixels of the same view at 2 samples a pixel (the shading, its environment
/// and the camera are the real work's), the faster of two runs.
pub fn seconds_per_sample(p: &Prepared, s: &Shading, cam: &Perspective) -> f64 {
    let probe = Perspective {
        width: 8,
        height: 6,
        ..*cam
    };
    let samples = (probe.width * probe.height * 2) as f64;
    let mut best = f64::INFINITY;
    for k in 0..2 {
        let t = Instant::now();
        let img = supersampled_perspective(p, s, &probe, 2, 0x9B0B_E000 + k);
        std::hint::black_box(&img);
        best = best.min(t.elapsed().as_secs_f64());
    }
    // The probe's rows run in parallel as the real work's do, but 6 rows keep at most 6
    // cores busy: count the probe as if it used them all (an estimate on the low side
    // by at most that ratio on a machine of more cores).
    let cores = rayon::current_num_threads().max(1) as f64;
    best / samples * (cores.min(probe.height as f64) / cores)
}

/// The environments a probe lights the view with, before the real one is made (the cost
/// of a sample is linear in the environment's texels: the truth sums them all).
pub const PROBE_ENVS: [(usize, usize); 2] = [(64, 32), (128, 64)];

/// [`seconds_per_sample`] under an environment of `w` x `h` texels, from probes under two
/// small ones (`lit[i]` at [`PROBE_ENVS`]`[i]`), extrapolated linearly in the texel count.
pub fn seconds_per_sample_lit(
    p: &Prepared,
    s: &Shading,
    cam: &Perspective,
    lit: &[Arc<Lighting>; 2],
    (w, h): (usize, usize),
) -> f64 {
    let t: Vec<f64> = lit
        .iter()
        .map(|l| seconds_per_sample(&p.lit_by(l.clone()), s, cam))
        .collect();
    let n: Vec<f64> = PROBE_ENVS.iter().map(|(a, b)| (a * b) as f64).collect();
    let slope = ((t[1] - t[0]) / (n[1] - n[0])).max(0.0);
    t[1] + slope * ((w * h) as f64 - n[1]).max(0.0)
}

/// Say the estimate, and refuse past the budget unless `force`.
pub fn check(what: &str, estimate: f64, force: bool) -> Result<()> {
    if estimate > BUDGET_SECONDS && !force {
        bail!(
            "{what} would take about {} on this machine, past the {} budget: add --force to run it, or ask for less",
            duration(estimate),
            duration(BUDGET_SECONDS)
        );
    }
    eprintln!("{what}: about {} on this machine", duration(estimate));
    Ok(())
}
