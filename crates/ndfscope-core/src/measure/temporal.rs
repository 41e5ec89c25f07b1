//! Shimmer, measured (MATH.md, "Motion: shimmer, measured"): the frames of a camera path,
//! each with its own supersampled reference in two independent halves, and a method's
//! frames held to them.
//!
//! - Q = (1/F) sum_{t,p} (R_t^2 - V_t), the reference's debiased mean square (p: the
//!   pixels kept in every frame, Omega, and their channels).
//! - still = sqrt(max(0, (1/F) sum (E_t^2 - U_t)) / Q), E_t = I_t - R_t, U_t = V_t + W_t
//!   (W_t the method's own variance where it is itself a Monte Carlo estimate, else 0).
//! - The temporal-difference error TDE^2 = max(0, n) / Q, n = (1/|T|) sum_{t in T} sum_p
//!   [(E_t - E_{t-1})^2 - U_t - U_{t-1}] (D^I_t - D^R_t = E_t - E_{t-1}); T = 0..F on a
//!   loop (t - 1 read mod F), 1..F on an open path. Unbiased for the squared change of
//!   the error between frames, whatever the reference's sample count.
//! - Its standard error: per pixel and half h, U^h_p = sum_{t in T} (D^I_t - D^h_t)^2 and
//!   d_p = U^a_p - U^b_p; SE^2 = sum_p d_p^2 / (4 |T|^2) (the reference's noise; a method
//!   given as halves adds its own the same way, the two independent). Reported as the
//!   standard error of TDE^2 (`tde_squared_std_error` = SE / Q), as TDE's range
//!   sqrt(max(0, n -+ 2 SE) / Q), and as `tde_std_error`, its first-order standard error
//!   SE / (2 Q max(TDE, sqrt(SE / Q))) (floored where TDE is within its noise).
//! - On a loop over one viewing geometry (pan and subpixel): static and shimmer, with
//!   S_tot = S_static + S_shim exactly; each figure sqrt(max(0, S) / Q).
//! - The flicker map phi_p over RMS(R) = sqrt(Q / |Omega|); its pixel mean of squares
//!   (unclamped) is TDE^2. The clamp biases the map up where the reference is noisy: the
//!   figures come from the sums, never the map.

use crate::lobes::Shading;
use crate::measure::cost_curve::{self, CostPoint, Equivalent};
use crate::measure::reference::{Halves, pixel_reference_halves};
use crate::planes::Planes;
use crate::render::{Perspective, Prepared, supersampled_perspective};
use web_time::Instant;

/// The seed term of frame `t`: every frame's samples are independent of every other's.
pub fn frame_seed(seed: u64, t: usize) -> u64 {
    seed ^ (t as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15)
}

/// A path's references: frame t's two halves, the pixels kept in every frame and whether
/// the path loops.
#[derive(Clone, Debug)]
pub struct ReferenceFrames {
    pub halves: Vec<Halves>,
    /// Omega: true where the pixel is counted (inside the horizon in every frame).
    pub omega: Vec<bool>,
    pub loops: bool,
}

/// One frame's mean and variance at pixel `i`, channel `c`, from its halves.
#[inline]
fn mean_var(h: &Halves, j: usize) -> (f64, f64) {
    let (a, b) = (h.a.data[j] as f64, h.b.data[j] as f64);
    ((a + b) / 2.0, (a - b) * (a - b) / 4.0)
}

impl ReferenceFrames {
    /// Supersample every frame's camera with `spp` samples a pixel, frame t with the seed
    /// [`frame_seed`]`(seed, t)`; `progress(t)` after each frame.
    pub fn render(
        p: &Prepared,
        s: &Shading,
        cams: &[Perspective],
        spp: usize,
        seed: u64,
        loops: bool,
        progress: &dyn Fn(usize),
    ) -> ReferenceFrames {
        let halves: Vec<Halves> = cams
            .iter()
            .enumerate()
            .map(|(t, cam)| {
                let h = pixel_reference_halves(p, s, cam, spp, frame_seed(seed, t));
                progress(t);
                h
            })
            .collect();
        ReferenceFrames::from_halves(halves, loops)
    }

    /// From halves already rendered (frames of one size).
    pub fn from_halves(halves: Vec<Halves>, loops: bool) -> ReferenceFrames {
        assert!(halves.len() >= 2, "a path has at least two frames");
        let n = halves[0].horizon.len();
        let omega = (0..n)
            .map(|i| halves.iter().all(|h| !h.horizon[i]))
            .collect();
        ReferenceFrames {
            halves,
            omega,
            loops,
        }
    }

    pub fn frames(&self) -> usize {
        self.halves.len()
    }

    pub fn spp(&self) -> usize {
        self.halves[0].spp
    }

    /// The frames' means R_t.
    pub fn means(&self) -> Vec<Planes> {
        self.halves
            .iter()
            .map(|h| {
                let mut m = h.a.clone();
                for (x, y) in m.data.iter_mut().zip(&h.b.data) {
                    *x = (*x + *y) / 2.0;
                }
                m
            })
            .collect()
    }

    /// The pairs (t, t - 1) the differences are taken over.
    pub fn pairs(&self) -> Vec<(usize, usize)> {
        let f = self.frames();
        if self.loops {
            (0..f).map(|t| (t, (t + f - 1) % f)).collect()
        } else {
            (1..f).map(|t| (t, t - 1)).collect()
        }
    }

    /// The counted channel values: (pixel, index into data) for every p in Omega.
    fn counted(&self) -> Vec<(usize, usize)> {
        let ch = self.halves[0].a.channels;
        self.omega
            .iter()
            .enumerate()
            .filter(|(_, k)| **k)
            .flat_map(|(i, _)| (0..ch).map(move |c| (i, i * ch + c)))
            .collect()
    }

    /// Q = (1/F) sum_{t,p} (R_t^2 - V_t).
    pub fn q(&self) -> f64 {
        let idx = self.counted();
        let mut q = 0.0;
        for h in &self.halves {
            for &(_, j) in &idx {
                let (r, v) = mean_var(h, j);
                q += r * r - v;
            }
        }
        q / self.frames() as f64
    }

    /// The reference's relative standard error per frame, sqrt(mean V / Q) pooled.
    pub fn rel_std_error(&self) -> f64 {
        let idx = self.counted();
        let mut v = 0.0;
        for h in &self.halves {
            for &(_, j) in &idx {
                v += mean_var(h, j).1;
            }
        }
        (v / self.frames() as f64 / self.q()).max(0.0).sqrt()
    }

    /// The reference's temporal noise sqrt((1/|T|) sum_{t,p} (V_t + V_{t-1}) / Q): the TDE
    /// a perfect method shows against this reference before debiasing.
    pub fn temporal_noise(&self) -> f64 {
        let idx = self.counted();
        let pairs = self.pairs();
        let mut v = 0.0;
        for &(t, u) in &pairs {
            for &(_, j) in &idx {
                v += mean_var(&self.halves[t], j).1 + mean_var(&self.halves[u], j).1;
            }
        }
        (v / pairs.len() as f64 / self.q()).max(0.0).sqrt()
    }
}

/// A method's frames: its images, exact, or as two halves of a Monte Carlo estimate
/// (whose own noise is then taken out as the reference's is).
pub enum MethodFrames<'a> {
    Exact(&'a [Planes]),
    Halves(&'a [Halves]),
}

impl MethodFrames<'_> {
    fn len(&self) -> usize {
        match self {
            MethodFrames::Exact(f) => f.len(),
            MethodFrames::Halves(f) => f.len(),
        }
    }

    /// I_t and W_t at index j.
    #[inline]
    fn at(&self, t: usize, j: usize) -> (f64, f64) {
        match self {
            MethodFrames::Exact(f) => (f[t].data[j] as f64, 0.0),
            MethodFrames::Halves(f) => mean_var(&f[t], j),
        }
    }

    /// Its halves at index j, if it has them.
    #[inline]
    fn halves_at(&self, t: usize, j: usize) -> Option<(f64, f64)> {
        match self {
            MethodFrames::Exact(_) => None,
            MethodFrames::Halves(f) => Some((f[t].a.data[j] as f64, f[t].b.data[j] as f64)),
        }
    }
}

/// A method's temporal figures against a path's references.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TemporalFigures {
    /// sqrt(max(0, n) / Q).
    pub tde: f64,
    /// First-order standard error of `tde` (floored where TDE is within its noise).
    pub tde_std_error: f64,
    /// n / Q, unclamped (negative where the debiasing overshoots a TDE near 0).
    pub tde_squared: f64,
    /// SE / Q: the standard error of `tde_squared`.
    pub tde_squared_std_error: f64,
    /// sqrt(max(0, n -+ 2 SE) / Q).
    pub tde_low: f64,
    pub tde_high: f64,
    /// The still error pooled over the frames.
    pub still_rel_rmse_mean: f64,
    /// The debiased still error of each frame (its own Q).
    pub still_rel_rmse_per_frame: Vec<f64>,
    /// Defined on a loop over one viewing geometry.
    #[serde(rename = "static")]
    pub static_: Option<f64>,
    pub shimmer: Option<f64>,
    /// A clamp at 0 acted on the total, static or shimmer (then total^2 is not
    /// static^2 + shimmer^2).
    pub split_clamped: bool,
}

/// The figures of `m` against `r`; `fixed_geometry` asks for the static/shimmer split
/// (a loop over one viewing geometry; see MATH.md).
pub fn figures(r: &ReferenceFrames, m: &MethodFrames, fixed_geometry: bool) -> TemporalFigures {
    let f = r.frames();
    assert_eq!(m.len(), f, "one method frame per reference frame");
    let idx = r.counted();
    let q = r.q();
    let pairs = r.pairs();
    let npix = r.omega.len();
    // E_t and U_t at every counted value.
    let e = |t: usize, j: usize| {
        let (i, w) = m.at(t, j);
        let (rr, v) = mean_var(&r.halves[t], j);
        (i - rr, v + w)
    };
    // Still, per frame and pooled.
    let mut tot = 0.0;
    let mut per_frame = Vec::with_capacity(f);
    for t in 0..f {
        let (mut s, mut qt) = (0.0, 0.0);
        for &(_, j) in &idx {
            let (et, ut) = e(t, j);
            s += et * et - ut;
            let (rr, v) = mean_var(&r.halves[t], j);
            qt += rr * rr - v;
        }
        tot += s;
        per_frame.push((s.max(0.0) / qt).sqrt());
    }
    let s_tot = tot / f as f64;
    // TDE and its standard error.
    let mut n = 0.0;
    let mut ua = vec![0.0f64; npix];
    let mut ub = vec![0.0f64; npix];
    let mut ia = vec![0.0f64; npix];
    let mut ib = vec![0.0f64; npix];
    for &(t, u) in &pairs {
        for &(i, j) in &idx {
            let (et, ut) = e(t, j);
            let (eu, uu) = e(u, j);
            let d = et - eu;
            n += d * d - ut - uu;
            let (it, _) = m.at(t, j);
            let (iu, _) = m.at(u, j);
            let di = it - iu;
            let h = |x: &Halves, y: &Halves| {
                (
                    x.a.data[j] as f64 - y.a.data[j] as f64,
                    x.b.data[j] as f64 - y.b.data[j] as f64,
                )
            };
            let (da, db) = h(&r.halves[t], &r.halves[u]);
            ua[i] += (di - da).powi(2);
            ub[i] += (di - db).powi(2);
            if let (Some((at, bt)), Some((au, bu))) = (m.halves_at(t, j), m.halves_at(u, j)) {
                let dr = {
                    let (rt, _) = mean_var(&r.halves[t], j);
                    let (ru, _) = mean_var(&r.halves[u], j);
                    rt - ru
                };
                ia[i] += ((at - au) - dr).powi(2);
                ib[i] += ((bt - bu) - dr).powi(2);
            }
        }
    }
    let nt = pairs.len() as f64;
    n /= nt;
    let se2: f64 = (0..npix)
        .map(|i| (ua[i] - ub[i]).powi(2) + (ia[i] - ib[i]).powi(2))
        .sum::<f64>()
        / (4.0 * nt * nt);
    let se = se2.sqrt();
    let tde = (n.max(0.0) / q).sqrt();
    let floor = (se / q).sqrt();
    // Static and shimmer.
    let (static_, shimmer, split_clamped) = if fixed_geometry && r.loops {
        let (mut s_static, mut s_shim_raw, mut u_sum) = (0.0, 0.0, 0.0);
        for &(_, j) in &idx {
            let vals: Vec<(f64, f64)> = (0..f).map(|t| e(t, j)).collect();
            let ebar = vals.iter().map(|v| v.0).sum::<f64>() / f as f64;
            let us: f64 = vals.iter().map(|v| v.1).sum();
            s_static += ebar * ebar - us / (f * f) as f64;
            s_shim_raw += vals.iter().map(|v| (v.0 - ebar).powi(2)).sum::<f64>();
            u_sum += us;
        }
        let ff = f as f64;
        let s_shim = s_shim_raw / ff - (1.0 - 1.0 / ff) * u_sum / ff;
        let clamped = s_tot < 0.0 || s_static < 0.0 || s_shim < 0.0;
        (
            Some((s_static.max(0.0) / q).sqrt()),
            Some((s_shim.max(0.0) / q).sqrt()),
            clamped,
        )
    } else {
        (None, None, s_tot < 0.0)
    };
    TemporalFigures {
        tde,
        tde_std_error: se / (2.0 * q * tde.max(floor).max(f64::MIN_POSITIVE)),
        tde_squared: n / q,
        tde_squared_std_error: se / q,
        tde_low: ((n - 2.0 * se).max(0.0) / q).sqrt(),
        tde_high: ((n + 2.0 * se).max(0.0) / q).sqrt(),
        still_rel_rmse_mean: (s_tot.max(0.0) / q).sqrt(),
        still_rel_rmse_per_frame: per_frame,
        static_,
        shimmer,
        split_clamped,
    }
}

/// The flicker map phi_p / RMS(R) (channels summed, 0 outside Omega) and, beside it, the
/// reference's own temporal noise sqrt((1/|T|) sum_t (V_t + V_{t-1})) / RMS(R) per pixel.
pub fn flicker_map(r: &ReferenceFrames, m: &MethodFrames) -> (Vec<f32>, Vec<f32>) {
    let ch = r.halves[0].a.channels;
    let npix = r.omega.len();
    let pairs = r.pairs();
    let kept = r.omega.iter().filter(|k| **k).count().max(1);
    let rms = (r.q().max(0.0) / kept as f64).sqrt().max(f64::MIN_POSITIVE);
    let mut phi = vec![0.0f32; npix];
    let mut noise = vec![0.0f32; npix];
    for i in 0..npix {
        if !r.omega[i] {
            continue;
        }
        let (mut s, mut v) = (0.0f64, 0.0f64);
        for &(t, u) in &pairs {
            for c in 0..ch {
                let j = i * ch + c;
                let (it, wt) = m.at(t, j);
                let (iu, wu) = m.at(u, j);
                let (rt, vt) = mean_var(&r.halves[t], j);
                let (ru, vu) = mean_var(&r.halves[u], j);
                let d = (it - rt) - (iu - ru);
                s += d * d - vt - vu - wt - wu;
                v += vt + vu;
            }
        }
        let nt = pairs.len() as f64;
        phi[i] = ((s / nt).max(0.0).sqrt() / rms) as f32;
        noise[i] = ((v / nt).sqrt() / rms) as f32;
    }
    (phi, noise)
}

/// How supersampling's samples move from frame to frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Pattern {
    /// New stratified jittered positions every frame: its noise flickers.
    Fresh,
    /// The same pixel-relative positions every frame, drawn once.
    Fixed,
}

impl Pattern {
    pub const ALL: [Pattern; 2] = [Pattern::Fresh, Pattern::Fixed];

    pub fn name(self) -> &'static str {
        match self {
            Pattern::Fresh => "fresh",
            Pattern::Fixed => "fixed",
        }
    }
}

/// One point of supersampling's temporal curve.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TemporalPoint {
    pub pattern: Pattern,
    pub spp: usize,
    pub tde: f64,
    pub still_rel_rmse_mean: f64,
    /// Render time of one frame (the mean over the path).
    pub seconds: f64,
}

/// Supersampling as a method on every frame, N = 1, 2, 4, ... below the reference's spp,
/// with fresh and fixed patterns (seeds distinct from the reference's).
pub fn supersampling_curve(
    p: &Prepared,
    s: &Shading,
    cams: &[Perspective],
    r: &ReferenceFrames,
    seed: u64,
    progress: &dyn Fn(&str),
) -> Vec<TemporalPoint> {
    let mut out = Vec::new();
    for pattern in Pattern::ALL {
        let mut n = 1;
        while n < r.spp() {
            progress(&format!(
                "supersampling at {n} spp, {} pattern",
                pattern.name()
            ));
            let base = seed ^ (0xC0FFEE + n as u64) ^ 0x7E3F_0000_0000;
            let t0 = Instant::now();
            let frames: Vec<Planes> = cams
                .iter()
                .enumerate()
                .map(|(t, cam)| {
                    let sd = match pattern {
                        Pattern::Fresh => frame_seed(base, t),
                        Pattern::Fixed => base,
                    };
                    supersampled_perspective(p, s, cam, n, sd)
                })
                .collect();
            let seconds = t0.elapsed().as_secs_f64() / cams.len() as f64;
            let fg = figures(r, &MethodFrames::Exact(&frames), false);
            out.push(TemporalPoint {
                pattern,
                spp: n,
                tde: fg.tde,
                still_rel_rmse_mean: fg.still_rel_rmse_mean,
                seconds,
            });
            n *= 2;
        }
    }
    out
}

/// A method's temporal equivalent spp on one pattern's curve: log-log interpolation of
/// TDE(N) at the method's TDE, as for the still cost curve
/// ([`cost_curve::equivalent`]: the first crossing, extrapolated as N^-1/2 past the ends).
pub fn temporal_equivalent(
    curve: &[TemporalPoint],
    pattern: Pattern,
    tde: f64,
    seconds_per_frame: f64,
) -> Option<Equivalent> {
    let pts: Vec<CostPoint> = curve
        .iter()
        .filter(|p| p.pattern == pattern)
        .map(|p| CostPoint {
            spp: p.spp,
            rel_rmse: p.tde,
            seconds: p.seconds,
        })
        .collect();
    cost_curve::equivalent(&pts, tde, seconds_per_frame)
}

/// Whether a pattern's TDE falls with N at every step (a fixed pattern's may not).
pub fn falls_monotonically(curve: &[TemporalPoint], pattern: Pattern) -> bool {
    let t: Vec<f64> = curve
        .iter()
        .filter(|p| p.pattern == pattern)
        .map(|p| p.tde)
        .collect();
    t.windows(2).all(|w| w[1] <= w[0])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A made-up path: frames of 4x3 pixels, the exact reference (equal halves) and a
    /// method whose error is known, so that every figure is known in closed form.
    fn exact_frames(f: usize, signal: impl Fn(usize, usize) -> f32) -> ReferenceFrames {
        let halves = (0..f)
            .map(|t| {
                let mut a = Planes::new(4, 3, 3);
                for (j, x) in a.data.iter_mut().enumerate() {
                    *x = signal(t, j);
                }
                Halves {
                    b: a.clone(),
                    a,
                    horizon: vec![false; 12],
                    spp: 2,
                }
            })
            .collect();
        ReferenceFrames::from_halves(halves, true)
    }

    /// On a loop with an exact reference, TDE^2 = 2 (1 - rho_1) shimmer^2 (MATH.md), and
    /// total^2 = static^2 + shimmer^2.
    #[test]
    fn tde_and_shimmer_agree_on_a_loop() {
        let f = 8;
        let r = exact_frames(f, |t, j| 1.0 + 0.1 * ((t * 7 + j * 3) % 5) as f32);
        let imgs: Vec<Planes> = (0..f)
            .map(|t| {
                let mut m = r.means()[t].clone();
                for (j, x) in m.data.iter_mut().enumerate() {
                    *x += 0.05 + 0.02 * (((t * 3 + j) % 4) as f32 - 1.5);
                }
                m
            })
            .collect();
        let fg = figures(&r, &MethodFrames::Exact(&imgs), true);
        let (st, sh) = (fg.static_.unwrap(), fg.shimmer.unwrap());
        assert!(!fg.split_clamped);
        assert!((fg.still_rel_rmse_mean.powi(2) - st * st - sh * sh).abs() < 1e-12);
        // rho_1 pooled over the counted values.
        let means = r.means();
        let (mut num, mut den) = (0.0, 0.0);
        for j in 0..36 {
            let e: Vec<f64> = (0..f)
                .map(|t| imgs[t].data[j] as f64 - means[t].data[j] as f64)
                .collect();
            let ebar = e.iter().sum::<f64>() / f as f64;
            for t in 0..f {
                num += (e[t] - ebar) * (e[(t + f - 1) % f] - ebar);
                den += (e[t] - ebar).powi(2);
            }
        }
        let rho = num / den;
        let want = 2.0 * (1.0 - rho) * sh * sh;
        assert!(
            (fg.tde.powi(2) - want).abs() < 1e-9 * want.max(1e-12),
            "{} vs {want}",
            fg.tde.powi(2)
        );
        assert_eq!(fg.tde_squared_std_error, 0.0);
    }
}
