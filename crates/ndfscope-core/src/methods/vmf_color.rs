//! **vMF mixtures with colour per lobe** (Han et al. 2007's lobes, each carrying the
//! colour of the normals it was fitted to).
//!
//! Stores: the vmf method's K lobes (and, under GGX, its mean alpha^2), then one RGB
//! albedo per lobe: 3K more numbers (18 at the default K = 6, 48 in all with the lobes;
//! 12 and 32 at K = 4).
//!
//! Bakes: the lobes exactly as vmf fits them (the same EM, start and budget); then, with
//! the fitted lobes fixed, each level-0 texel x of the footprint belongs to lobe j in
//! proportion to its responsibility r_xj = a_j vMF(n_x; mu_j, kappa_j) / sum_i a_i
//! vMF(n_x; mu_i, kappa_i) (the E-step of the fit, in log space), and lobe j's colour is
//! c_j = sum_x w_x r_xj albedo_x / sum_x w_x r_xj, w_x the footprint weights of R_k. At
//! level 0 the one lobe's colour is the texel's albedo.
//!
//! Evaluates: the specular lobe and the NDF as vmf; the diffuse term carries the colours,
//! D_A = sum_j a_j c_j A(kappa_j) max(0, mu_j.l) / pi, instead of R_k albedo times vmf's
//! D_A. Exact at level 0 up to A(10^6) = 1 - 10^-6.
//!
//! Gets right: colour that follows the facets. Where the dark mortar of a brick map sits
//! on the tilted walls of its grooves, the lobes of the walls carry the dark colour and
//! the lobe of the brick faces the bright one, so a light that grazes one wall darkens
//! the texel as the truth does; no method that filters the albedo on its own can.
//!
//! Gets wrong: colour that varies within a lobe. Two texels of one normal and two
//! colours share one lobe and one mean colour, so the covariance of colour and shading
//! inside a lobe (a lobe that spans a groove's curved wall) is lost; and everything vmf
//! gets wrong about the lobes themselves.
//!
//! Source: MATH.md's per-lobe colour from the EM's responsibilities; E. Heitz, D.
//! Nowrouzezahrai, P. Poulin and F. Neyret, "Filtering color mapped textures and surfaces",
//! I3D 2013, for colour as a function of position on the microsurface, correlated with
//! its normals (their colour per direction of normals, here one colour per lobe).

use super::colored::{ColorPart, Colored, rgb_names};
use super::vmf::{DEFAULT_LOBES, LOBE_CHANNELS, VMF_LOBES, Vmf, log_norm, mean_length};
use super::{
    ColorInfo, EnvRead, MethodEntry, MethodInfo, MethodSettings, Source, Stat, TableRow, Texel,
};
use crate::planes::Planes;
use crate::pyramid::{Footprints, level_size};
use glam::{DVec3, Vec3};
use rayon::prelude::*;
use std::f32::consts::PI;
use std::sync::Arc;

pub static INFO: MethodInfo = MethodInfo {
    id: "vmf-colour",
    name: "vMF mixture with colour per lobe",
    source: include_str!("vmf_color.rs"),
    wgsl: concat!(
        "const MAX_LAYERS: u32 = 17u;\n",
        include_str!("vmf.wgsl"),
        include_str!("vmf_color.wgsl")
    ),
    settings: &[&VMF_LOBES],
    default_pane: false,
    color: Some(ColorInfo {
        base: &super::vmf::INFO,
        carries: "per lobe",
        floats: 3 * DEFAULT_LOBES,
        exact_at_level0: true,
        below_base: true,
    }),
    expect: super::vmf::EXPECT,
    table: TableRow {
        stores: "vmf's lobes and one RGB albedo per lobe (5K + 3K: 48 at the default K = 6, 32 at K = 4)",
        right: "colour that follows the facets: exact at level 0, below independent filtering at levels 1 to 7 of the brick map with its colour",
        wrong: "colour varying within one lobe; above level 7 there, worse than vmf (each lobe's colour multiplies its own diffuse error); everything vmf gets wrong",
    },
    env: EnvRead::Lobes,
    rule: None,
};

pub const ENTRY: MethodEntry = MethodEntry {
    info: &INFO,
    make: |s: &MethodSettings| {
        let k = VMF_LOBES.clamp(s.get(&VMF_LOBES));
        Arc::new(Colored::new(&INFO, Arc::new(Vmf::new(k)), LobeColors { k }))
    },
};

/// One RGB albedo per lobe, K lobes.
#[derive(Clone, Copy, Debug)]
pub struct LobeColors {
    pub k: usize,
}

impl ColorPart for LobeColors {
    fn floats(&self) -> usize {
        3 * self.k
    }
    fn channel_names(&self) -> Vec<String> {
        rgb_names("c", self.k)
    }
    fn encode(&self, _n: Vec3, albedo: Vec3, out: &mut [f32]) {
        out.fill(0.0);
        out[..3].copy_from_slice(&albedo.to_array());
    }
    fn diffuse(&self, _t: &dyn Texel, base: &[f32], color: &[f32], _albedo: Vec3, l: Vec3) -> Vec3 {
        let mut d = Vec3::ZERO;
        for (lobe, c) in base.chunks_exact(LOBE_CHANNELS).zip(color.chunks_exact(3)) {
            if lobe[0] > 0.0 {
                let mu = Vec3::new(lobe[1], lobe[2], lobe[3]);
                let s = lobe[0] * mean_length(lobe[4]) * mu.dot(l).max(0.0) / PI;
                d += Vec3::from_slice(c) * s;
            }
        }
        d
    }
    fn stats(&self, color: &[f32]) -> Vec<Stat> {
        vec![Stat::new("lobe colours (r, g, b per lobe)", color.to_vec())]
    }
    fn fit_level(&self, base: &Planes, src: &Source, fp: &Footprints, k: usize) -> Option<Planes> {
        Some(lobe_colors(base, src, fp, k, self.k))
    }
}

/// Each lobe's colour at level k: the responsibility-weighted mean albedo of the level-0
/// texels under each texel, with the lobes of `level` (K = `lobes`) held fixed.
pub fn lobe_colors(
    level: &Planes,
    src: &Source,
    fp: &Footprints,
    k: usize,
    lobes: usize,
) -> Planes {
    let (w, h) = level_size(fp.width, fp.height, k);
    assert_eq!(
        (level.width, level.height),
        (w, h),
        "level {k} of another size"
    );
    let mut out = Planes::new(w, h, 3 * lobes);
    let (xt, yt) = (&fp.x[k], &fp.y[k]);
    out.data
        .par_chunks_mut(w * 3 * lobes)
        .enumerate()
        .for_each(|(j, row)| {
            // Per lobe: log(a_j) + log norm(kappa_j), the mean, kappa (f64).
            let mut lob: Vec<(f64, DVec3, f64)> = Vec::with_capacity(lobes);
            let mut acc = vec![(DVec3::ZERO, 0.0f64); lobes];
            let mut logp = vec![0.0f64; lobes];
            for i in 0..w {
                lob.clear();
                for c in level.texel(i, j).chunks_exact(LOBE_CHANNELS).take(lobes) {
                    let (a, kappa) = (c[0] as f64, c[4] as f64);
                    let mu = DVec3::new(c[1] as f64, c[2] as f64, c[3] as f64);
                    let base = if a > 0.0 {
                        a.ln() + log_norm(kappa)
                    } else {
                        f64::NEG_INFINITY
                    };
                    lob.push((base, mu, kappa));
                }
                acc.iter_mut().for_each(|a| *a = (DVec3::ZERO, 0.0));
                for (y, wy) in yt.taps(j) {
                    for (x, wx) in xt.taps(i) {
                        let (x, y) = (x as usize, y as usize);
                        let n = src.map.at(x, y).as_dvec3();
                        let wt = (wx * wy) as f64;
                        // log of a_j vMF(n; mu_j, kappa_j), kappa (mu.n - 1) as
                        // -kappa |mu - n|^2 / 2 (stable at kappa = 10^6).
                        let mut m = f64::NEG_INFINITY;
                        for (lp, &(b, mu, kappa)) in logp.iter_mut().zip(&lob) {
                            *lp = b - 0.5 * kappa * (mu - n).length_squared();
                            m = m.max(*lp);
                        }
                        if !m.is_finite() {
                            continue;
                        }
                        let sum: f64 = logp.iter().map(|lp| (lp - m).exp()).sum();
                        let albedo = src.albedo(x, y).as_dvec3();
                        for (a, lp) in acc.iter_mut().zip(&logp) {
                            let r = wt * (lp - m).exp() / sum;
                            a.0 += albedo * r;
                            a.1 += r;
                        }
                    }
                }
                let o = &mut row[i * 3 * lobes..(i + 1) * 3 * lobes];
                for (c, a) in o.chunks_exact_mut(3).zip(&acc) {
                    if a.1 > 0.0 {
                        c.copy_from_slice(&(a.0 / a.1).as_vec3().to_array());
                    }
                }
            }
        });
    out
}
