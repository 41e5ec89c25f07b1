//! Long work says what it costs: before a reference starts, its time is estimated from the
//! work's size and a probe of the real work (the core's `measure::budget`, which the app
//! reads too), and past [`BUDGET_SECONDS`] the command says so in one line and asks for
//! `--force`.

use anyhow::{Result, bail};
pub use ndfscope_core::measure::budget::{
    BUDGET_SECONDS, duration, prefilter_seconds, seconds_per_env_texel, seconds_per_sample,
    seconds_per_sample_lit,
};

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
