//! Supersampling's cost curve and a method's equivalent spp (MATH.md, "Supersampling's
//! cost curve and the equivalent spp").
//!
//! e(N) is the debiased error of N-spp supersampling against a converged reference and
//! t(N) its render time, for N = 1, 2, 4, ... A method of error e_m and time t_m is
//! worth N_eq samples, found by log-log interpolation of e(N) (straight lines between the
//! measured points in log N, log e). Below the last point's error the curve is extended
//! as e ~ N^-1/2 (Monte Carlo's rate) and the figure is marked as extrapolated; above the
//! first (a method worse than 1 spp) N_eq is under 1 and is reported as such, extended
//! by the same rate. speedup = t(N_eq) / t_m, with t interpolated log-log the same way
//! (and extended in proportion to N past the last point).

/// One point of the curve.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct CostPoint {
    pub spp: usize,
    pub rel_rmse: f64,
    pub seconds: f64,
}

/// A method's place on the curve.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Equivalent {
    /// Samples per pixel that supersampling needs for the method's error.
    pub equivalent_spp: f64,
    /// t(N_eq) / t_m.
    pub speedup: f64,
    /// N_eq lies outside the measured points (the N^-1/2 extension was used).
    pub extrapolated: bool,
}

fn lerp_log(x0: f64, x1: f64, y0: f64, y1: f64, x: f64) -> f64 {
    // y as a power law through (x0, y0) and (x1, y1), evaluated at x (all positive).
    let f = (x.ln() - x0.ln()) / (x1.ln() - x0.ln());
    (y0.ln() + f * (y1.ln() - y0.ln())).exp()
}

/// Time of `n` samples per pixel on the curve.
fn time_at(curve: &[CostPoint], n: f64) -> f64 {
    let first = curve[0];
    let last = curve[curve.len() - 1];
    if n <= first.spp as f64 {
        return first.seconds * n / first.spp as f64;
    }
    if n >= last.spp as f64 {
        return last.seconds * n / last.spp as f64;
    }
    for w in curve.windows(2) {
        let (a, b) = (w[0], w[1]);
        if n <= b.spp as f64 {
            return lerp_log(a.spp as f64, b.spp as f64, a.seconds, b.seconds, n);
        }
    }
    last.seconds
}

/// Where a method of error `e_m` and time `t_m` sits on `curve` (sorted by spp, errors
/// positive). None if the curve is empty or the method's error is not positive.
pub fn equivalent(curve: &[CostPoint], e_m: f64, t_m: f64) -> Option<Equivalent> {
    if curve.is_empty() || !(e_m > 0.0) || curve.iter().any(|p| !(p.rel_rmse > 0.0)) {
        return None;
    }
    let first = curve[0];
    let last = curve[curve.len() - 1];
    // e ~ N^-1/2 beyond the ends: N = N_end (e_end / e)^2.
    let (n, extrapolated) = if e_m >= first.rel_rmse {
        (
            first.spp as f64 * (first.rel_rmse / e_m).powi(2),
            e_m > first.rel_rmse,
        )
    } else if e_m <= last.rel_rmse {
        (
            last.spp as f64 * (last.rel_rmse / e_m).powi(2),
            e_m < last.rel_rmse,
        )
    } else {
        // The first segment whose errors bracket e_m (the curve need not be monotone
        // when the noise of the points shows; take the first crossing).
        let mut found = None;
        for w in curve.windows(2) {
            let (a, b) = (w[0], w[1]);
            if (a.rel_rmse - e_m) * (b.rel_rmse - e_m) <= 0.0 && a.rel_rmse != b.rel_rmse {
                // Interpolate log N linearly in log e.
                let f = (e_m.ln() - a.rel_rmse.ln()) / (b.rel_rmse.ln() - a.rel_rmse.ln());
                let ln_n = (a.spp as f64).ln() + f * ((b.spp as f64).ln() - (a.spp as f64).ln());
                found = Some(ln_n.exp());
                break;
            }
        }
        (found?, false)
    };
    let speedup = if t_m > 0.0 {
        time_at(curve, n) / t_m
    } else {
        f64::INFINITY
    };
    Some(Equivalent {
        equivalent_spp: n,
        speedup,
        extrapolated,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A curve with e = 0.8 / sqrt(N) and t = 0.01 N at N = 1, 2, 4, ..., 64.
    fn curve() -> Vec<CostPoint> {
        (0..7)
            .map(|i| {
                let n = 1usize << i;
                CostPoint {
                    spp: n,
                    rel_rmse: 0.8 / (n as f64).sqrt(),
                    seconds: 0.01 * n as f64,
                }
            })
            .collect()
    }

    /// On an exact power law the interpolation is exact: e = 0.8 / sqrt(N) gives
    /// N = (0.8 / e)^2 inside and outside the points (the extension has the same rate).
    #[test]
    fn power_law_is_inverted_exactly() {
        let c = curve();
        for (e, extrapolated) in [(0.8 / 3.0f64.sqrt(), false), (0.05, true), (1.6, true)] {
            let q = equivalent(&c, e, 0.02).unwrap();
            let want = (0.8 / e).powi(2);
            assert!((q.equivalent_spp / want - 1.0).abs() < 1e-9, "{e}: {q:?}");
            assert_eq!(q.extrapolated, extrapolated, "{e}");
            // t(N) = 0.01 N, so the speedup is 0.01 N / 0.02.
            assert!(
                (q.speedup / (0.01 * want / 0.02) - 1.0).abs() < 1e-9,
                "{q:?}"
            );
        }
        // A measured point maps to itself.
        let q = equivalent(&c, c[3].rel_rmse, 1.0).unwrap();
        assert!((q.equivalent_spp - 8.0).abs() < 1e-9 && !q.extrapolated);
    }

    #[test]
    fn bad_inputs_give_none() {
        assert!(equivalent(&[], 0.1, 1.0).is_none());
        assert!(equivalent(&curve(), 0.0, 1.0).is_none());
        assert!(equivalent(&curve(), f64::NAN, 1.0).is_none());
    }
}
