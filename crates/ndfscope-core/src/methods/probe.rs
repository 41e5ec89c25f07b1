//! **Probe** (a test method, built only with the `test-method` feature).
//!
//! Stores: the normal n and a gain g (4 numbers); g is the setting `probe_gain`, the
//! same for every texel, so it survives the reduction unchanged.
//!
//! Evaluates: linear MIP with the exponent multiplied by g: specular
//! s(n_A, h) with exponent g alpha, diffuse max(0, n_A.l)/pi. At the default g = 1 it
//! is linear MIP, so every shared test holds it to linear's expectations.
//!
//! Under GGX: stores n, g and the perceptual roughness r (5 numbers); linear MIP's GGX
//! lobe with alpha divided by g (a gain sharpens, as on the exponent).
//!
//! It exists to prove that the list of methods is the only place a method is named:
//! registered by one line in `METHODS`, it must appear in the command line's method
//! list, get its generated `--probe-gain` flag and app slider, and render on the CPU
//! and on the GPU alike (tests/registry.rs).

use super::Base;
use super::linear::{GgxTexel, LinearTexel, mean_normal};
use super::{
    EnvRead, Evaluator, Expect, Method, MethodEntry, MethodInfo, MethodSettings, Setting, Stat,
    TableRow, Texel, VGroove,
};
use glam::Vec3;
use std::sync::Arc;

pub static INFO: MethodInfo = MethodInfo {
    id: "probe",
    name: "Probe (test method: linear MIP with a gain on the exponent)",
    source: include_str!("probe.rs"),
    wgsl: include_str!("probe.wgsl"),
    settings: &[&PROBE_GAIN],
    default_pane: false,
    color: None,
    expect: Expect {
        // At its default gain of 1 it is linear MIP, exact at level 0.
        exact_at_level0: true,
        lobe_is_density: true,
        vgroove: VGroove::OnePeakBetween,
        filters_the_ndf: false,
    },
    table: TableRow {
        stores: "n (3)",
        right: "nothing: it exists to test the list of methods (tests/registry.rs)",
        wrong: "linear MIP with a gain on the exponent",
    },
    env: EnvRead::Lobes,
    rule: None,
};

pub const ENTRY: MethodEntry = MethodEntry {
    info: &INFO,
    make: |s: &MethodSettings| {
        Arc::new(Probe {
            gain: s.get(&PROBE_GAIN) as f32,
            ggx: None,
        })
    },
};

/// The gain on the exponent.
pub static PROBE_GAIN: Setting = Setting {
    key: "probe_gain",
    label: "Probe gain g",
    help: "the probe's gain on the exponent",
    min: 1,
    max: 4,
    default: 1,
};

pub struct Probe {
    gain: f32,
    /// Some(constant roughness): built for GGX.
    ggx: Option<f32>,
}

impl Method for Probe {
    fn info(&self) -> &'static MethodInfo {
        &INFO
    }
    fn channels(&self) -> usize {
        if self.ggx.is_some() { 5 } else { 4 }
    }
    fn base(&self) -> Base {
        match self.ggx {
            Some(roughness) => Base::Ggx { roughness },
            None => Base::BlinnPhong,
        }
    }
    fn with_base(self: Arc<Self>, base: Base) -> Arc<dyn Method> {
        Arc::new(Probe {
            gain: self.gain,
            ggx: match base {
                Base::Ggx { roughness } => Some(roughness),
                Base::BlinnPhong => None,
            },
        })
    }
    fn bake_key(&self) -> super::BakeKey {
        match self.ggx {
            Some(r) => super::base::ggx_key(INFO.id, vec![self.gain as usize], r),
            None => super::BakeKey {
                id: INFO.id,
                values: vec![self.gain as usize],
            },
        }
    }
    fn encode(&self, n: Vec3, out: &mut [f32]) {
        self.encode_texel(n, self.ggx.unwrap_or(0.0), out)
    }
    fn encode_texel(&self, n: Vec3, r: f32, out: &mut [f32]) {
        out[..4].copy_from_slice(&[n.x, n.y, n.z, self.gain]);
        if self.ggx.is_some() {
            out[4] = r;
        }
    }
    fn evaluator(&self, alpha: f32) -> Box<dyn Evaluator> {
        Box::new(ProbeEval {
            alpha,
            ggx: self.ggx.is_some(),
        })
    }
}

struct ProbeEval {
    alpha: f32,
    ggx: bool,
}

impl Evaluator for ProbeEval {
    fn prepare<'a>(&'a self, p: &'a [f32]) -> Box<dyn Texel + 'a> {
        if self.ggx {
            return Box::new(GgxTexel {
                n: mean_normal(p),
                alpha: crate::lobes::ggx::alpha_from_roughness(p[4]) / p[3].max(1.0),
                rule: None,
            });
        }
        // Linear MIP's texel, with the exponent times the stored gain.
        Box::new(LinearTexel {
            n: mean_normal(p),
            alpha: self.alpha * p[3],
        })
    }
    fn stats(&self, p: &[f32]) -> Vec<Stat> {
        vec![Stat::new("gain", vec![p[3]])]
    }
}
