//! `--env`: light from an environment instead of `--light` (MATH.md, "Light from an
//! environment"). The flags, and `compare`'s use of them: the quadrature ground truth
//! and every method's environment path in the texel-aligned view.

use anyhow::{Context, Result};
use clap::Args;
use ndfscope_core::lighting::{Environment, Lighting};
use ndfscope_core::methods::EnvRead;
use serde_json::{Value, json};
use std::time::Instant;

/// The environment that lights the surface, when there is one.
#[derive(Args, Debug, Clone)]
pub struct EnvArgs {
    /// Light from an environment instead of --light: an equirectangular OpenEXR or
    /// Radiance .hdr file (row 0 the zenith), or builtin:sky (a sun and a sky
    /// gradient). The ground truth is the quadrature over its texels.
    #[arg(long, value_name = "PATH|builtin:sky")]
    pub env: Option<String>,
    /// Turn the environment about the surface's normal by DEG degrees.
    #[arg(long, value_name = "DEG", default_value_t = 0.0, requires = "env")]
    pub env_rotate: f64,
    /// The environment's resolution for the truth and the methods (its cost grows with
    /// W x H: the reason engines prefilter).
    #[arg(long, value_name = "WxH", default_value = "64x32", requires = "env",
          value_parser = ndfscope_core::parse::size)]
    pub env_size: (usize, usize),
}

/// The environment made ready, and what report.json says of it.
pub struct EnvSetup {
    /// The environment as it lights the surface (turned and resampled).
    pub env: Environment,
    pub lighting: std::sync::Arc<Lighting>,
    pub source: String,
    pub size: (usize, usize),
    pub seconds: f64,
}

impl EnvArgs {
    /// The environment file (or builtin) read and turned, once for the probes and the
    /// setup (None without --env).
    pub fn read(&self) -> Result<Option<Environment>> {
        let Some(spec) = &self.env else {
            return Ok(None);
        };
        let env = Environment::from_spec(spec).with_context(|| format!("--env {spec}"))?;
        Ok(Some(env.rotated(self.env_rotate)))
    }

    /// Small versions of `env` at [`ndfscope_core::measure::budget::PROBE_ENVS`], for a probe of the work's
    /// cost before the real one is prefiltered.
    pub fn probes(env: &Environment) -> Result<ndfscope_core::measure::budget::EnvProbes> {
        Ok(ndfscope_core::measure::budget::env_probes(env)?)
    }

    /// The environment [`EnvArgs::read`], resampled and prefiltered (None without --env).
    pub fn setup(&self, env: Option<Environment>) -> Result<Option<EnvSetup>> {
        let Some(env) = env else {
            return Ok(None);
        };
        let t = Instant::now();
        let (w, h) = self.env_size;
        let env = env
            .resized(w, h)
            .with_context(|| format!("--env-size {w}x{h}"))?;
        let source = if self.env_rotate != 0.0 {
            format!("{}, turned {} degrees", env.source, self.env_rotate)
        } else {
            env.source.clone()
        };
        // The prefilter ladder: up to minutes for a large environment, said as it goes.
        let started = Instant::now();
        let shown = std::sync::atomic::AtomicU32::new(0);
        let lighting = std::sync::Arc::new(Lighting::new(&env, &|f| {
            let tenth = (f * 10.0).floor() as u32;
            let el = started.elapsed().as_secs_f64();
            if el > 2.0
                && f < 1.0
                && tenth > shown.fetch_max(tenth, std::sync::atomic::Ordering::Relaxed)
            {
                eprintln!(
                    "prefiltering the environment {:.0}% ({} left)",
                    f * 100.0,
                    super::budget::duration(el / f.max(1e-6) as f64 * (1.0 - f as f64))
                );
            }
        }));
        Ok(Some(EnvSetup {
            env,
            lighting,
            source,
            size: (w, h),
            seconds: t.elapsed().as_secs_f64(),
        }))
    }
}

impl EnvSetup {
    /// `environment.{exr,png}` in `dir`: the environment as it lights the surface,
    /// equirectangular, row 0 the zenith.
    pub fn write(&self, dir: &std::path::Path, inputs: &[std::path::PathBuf]) -> Result<()> {
        let img = self.env.to_planes();
        let exposure = super::output::auto_exposure(&img);
        super::output::write_radiance(dir, "environment", &img, exposure, inputs)
    }

    /// report.json's "environment" block.
    pub fn json(&self, truth_seconds: f64) -> Value {
        json!({
            "source": self.source,
            "size": [self.size.0, self.size.1],
            "truth_seconds": truth_seconds,
            "prefilter_seconds": self.seconds,
            "measures": format!(
                "the light is the environment (clipped to the upper hemisphere), not --light; \
                 the ground truth is the quadrature over its texels of each texel's exact \
                 shading (R_k of it); each method reads it its own way: {}",
                EnvRead::ALL
                    .map(|e| format!("{} ({})", e.describe(), e.ids().join(", ")))
                    .join("; ")
            ),
        })
    }
}
