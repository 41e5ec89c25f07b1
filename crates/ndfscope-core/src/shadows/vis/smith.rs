//! smith (LEADR, Dupuy et al. 2013): no storage beyond lean's five slope moments,
//! B = n.xy / n.z (= -grad H) and M = E[B B^T]. Along the light's azimuth
//! d = (cos phi_l, sin phi_l): mu = tan e_l, the mean height slope m = -B_bar . d, the
//! slope variance sigma^2 = d^T (M - B_bar B_bar^T) d (the footprint's own; no base-lobe
//! term), nu = (mu - m) / (sqrt 2 sigma) (the mean plane sheared flat: exact geometry),
//! Lambda = (exp(-nu^2) / (nu sqrt pi) - erfc(nu)) / 2,
//! V^ = (1 - erfc(nu) / 2) / (1 + Lambda) (the facets facing the light, times Smith's
//! shadowing), and V^ = 0 if mu <= m. At level 0 (sigma = 0) it is [n . l > 0]: Smith
//! sees no occluder further than the facet itself.

use super::{HorizonMethod, HorizonSettings, TexelInput, VisExpect, VisKind, VisMethod};

pub static METHOD: VisMethod = VisMethod {
    id: "smith",
    name: "Smith shadowing of the slope distribution (LEADR)",
    teaching: "Reads the footprint's mean and covariance of slopes (LEAN's five moments) and \
Smith's statistical shadowing of a random surface with those slopes. It needs no horizon \
map, and it knows nothing of the actual neighbours: a tall wall a few texels away casts no \
shadow at level 0, where it is just the test n . l > 0.",
    wgsl: include_str!("smith.wgsl"),
    expect: VisExpect {
        exact_at_level0: false,
        upper_bound: false,
        near_at_level3: false,
    },
    kind: VisKind::Horizon(HorizonMethod {
        floats: |_| 5,
        encode,
        eval,
    }),
};

fn encode(_: &HorizonSettings, t: &TexelInput, out: &mut [f32]) {
    let n = t.normal;
    let z = n.z.max(crate::shadows::heights::MIN_NZ);
    let (bx, by) = (n.x / z, n.y / z);
    out.copy_from_slice(&[bx, by, bx * bx, bx * by, by * by]);
}

fn eval(s: &HorizonSettings, t: &[f32], e: f32, a: f32) -> f32 {
    let phi = std::f32::consts::TAU * a / s.azimuths as f32;
    let (dx, dy) = (phi.cos() as f64, phi.sin() as f64);
    // The central moments in f32, as the stored ones were made: exactly 0 at level 0.
    let (cxx, cxy, cyy) = (t[2] - t[0] * t[0], t[3] - t[0] * t[1], t[4] - t[1] * t[1]);
    let (bx, by) = (t[0] as f64, t[1] as f64);
    let mu = (e as f64).tan();
    let m = -(bx * dx + by * dy);
    if mu <= m {
        return 0.0;
    }
    let var = (dx * dx * cxx as f64 + 2.0 * dx * dy * cxy as f64 + dy * dy * cyy as f64).max(0.0);
    if var < 1e-12 {
        return 1.0;
    }
    let nu = (mu - m) / (std::f64::consts::SQRT_2 * var.sqrt());
    let ec = erfc(nu);
    let lambda = ((-nu * nu).exp() / (nu * std::f64::consts::PI.sqrt()) - ec) / 2.0;
    ((1.0 - ec / 2.0) / (1.0 + lambda)) as f32
}

/// The complementary error function (Numerical Recipes' erfcc: fractional error below
/// 1.2e-7 everywhere).
pub fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let poly = -z * z - 1.265_512_23
        + t * (1.000_023_68
            + t * (0.374_091_96
                + t * (0.096_784_18
                    + t * (-0.186_288_06
                        + t * (0.278_868_07
                            + t * (-1.135_203_98
                                + t * (1.488_515_87 + t * (-0.822_152_23 + t * 0.170_872_77))))))));
    let ans = t * poly.exp();
    if x >= 0.0 { ans } else { 2.0 - ans }
}
