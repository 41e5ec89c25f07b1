//! exp, ln and sin_cos on eight f32 lanes, by polynomials: fast where full accuracy is not needed
//! (the E-step of the vMF fit, the Gaussian's contour integral), exactly the same bits on
//! every target.

use super::lanes::{F8, LANES};

// Index loops over the lanes are what the vectoriser reads best.
#[allow(clippy::needless_range_loop)]
impl F8 {
    /// exp(x) for x < 88 (0 below -87), to about 2e-7 (1 + |x|) relative: 2^t = 2^i 2^f, i the
    /// nearest integer (the 1.5 * 2^23 rounding trick) and a degree-6 Taylor polynomial of
    /// 2^f on |f| <= 1/2. One step at a time over the lanes, so each step vectorises.
    #[inline(always)]
    pub fn exp(self) -> F8 {
        const MAGIC: f32 = 12_582_912.0;
        let t = self.map(|x| {
            let t = x * std::f32::consts::LOG2_E;
            if t > -126.0 { t } else { -126.0 }
        });
        let r = t.map(|t| t + MAGIC);
        let f = t.map2(r, |t, r| t - (r - MAGIC));
        let y = f * F8::splat(std::f32::consts::LN_2);
        let mut p = F8::splat(1.0 / 720.0);
        for c in [1.0 / 120.0, 1.0 / 24.0, 1.0 / 6.0, 0.5, 1.0, 1.0] {
            p = p * y + F8::splat(c);
        }
        let mut out = [0f32; LANES];
        for t in 0..LANES {
            let i = r.0[t].to_bits().wrapping_sub(MAGIC.to_bits());
            out[t] = f32::from_bits(i.wrapping_add(127) << 23);
        }
        let e = F8(out) * p;
        self.map2(e, |x, e| if x < -87.0 { 0.0 } else { e })
    }

    /// ln(s) for s in [1, 2^24) (only there), to about 1e-6 absolute: s = 2^e m with m in
    /// [1, 2), ln m = 2 atanh z = 2 (z + z^3/3 + ... + z^9/9), z = (m - 1)/(m + 1) <= 1/3.
    #[inline(always)]
    pub fn ln(self) -> F8 {
        let mut e = [0f32; LANES];
        let mut m = [0f32; LANES];
        for t in 0..LANES {
            let b = self.0[t].to_bits();
            e[t] = ((b >> 23) as i32 - 127) as f32;
            m[t] = f32::from_bits((b & 0x007f_ffff) | 0x3f80_0000);
        }
        ln_series(F8(e), F8(m))
    }

    /// ln(s) for any positive normal s, to about 1e-9 absolute plus f32 rounding: as
    /// [`F8::ln`], with the mantissa taken in [sqrt(1/2), sqrt(2)) so that |z| <= 0.172
    /// (the series' first omitted term is below 1e-9).
    #[inline(always)]
    pub fn ln_pos(self) -> F8 {
        let mut e = [0f32; LANES];
        let mut m = [0f32; LANES];
        for t in 0..LANES {
            let b = self.0[t].to_bits();
            let big = (b & 0x007f_ffff) > 0x0035_04f3;
            e[t] = ((b >> 23) as i32 - 127 + big as i32) as f32;
            let ex = if big { 0x3f00_0000 } else { 0x3f80_0000 };
            m[t] = f32::from_bits((b & 0x007f_ffff) | ex);
        }
        ln_series(F8(e), F8(m))
    }

    /// (sin x, cos x) for |x| <= 1e5 (x is clamped there), to about 2e-7 absolute plus
    /// the rounding of x: x = k pi/2 + y, k the nearest integer, y by a three-part
    /// Cody-Waite reduction (the first part, 1.5703125, times k is exact for |k| < 2^16),
    /// then the minimax polynomials of Cephes' sinf and cosf on |y| <= pi/4 and the
    /// quadrant's swap and signs.
    #[inline(always)]
    pub fn sin_cos(self) -> (F8, F8) {
        const MAGIC: f32 = 12_582_912.0;
        let x = self.map(|x| x.clamp(-1e5, 1e5));
        let r = x.map(|x| x * std::f32::consts::FRAC_2_PI + MAGIC);
        let k = r.map(|r| r - MAGIC);
        let y = ((x - k * F8::splat(1.570_312_5)) - k * F8::splat(4.837_513e-4))
            - k * F8::splat(7.549_79e-8);
        let z = y * y;
        let s = y + y
            * z
            * (F8::splat(-1.666_665_5e-1)
                + z * (F8::splat(8.332_161e-3) + z * F8::splat(-1.951_529_6e-4)));
        let c = F8::splat(1.0) - F8::splat(0.5) * z
            + z * z
                * (F8::splat(4.166_664_6e-2)
                    + z * (F8::splat(-1.388_731_6e-3) + z * F8::splat(2.443_315_7e-5)));
        let mut sn = [0f32; LANES];
        let mut cs = [0f32; LANES];
        for t in 0..LANES {
            let q = r.0[t].to_bits().wrapping_sub(MAGIC.to_bits()) & 3;
            let (a, b) = if q & 1 == 0 {
                (s.0[t], c.0[t])
            } else {
                (c.0[t], s.0[t])
            };
            sn[t] = if q & 2 == 0 { a } else { -a };
            cs[t] = if (q + 1) & 2 == 0 { b } else { -b };
        }
        (F8(sn), F8(cs))
    }
}

/// e ln 2 + ln m, ln m = 2 atanh z = 2 (z + z^3/3 + ... + z^9/9), z = (m - 1)/(m + 1): the
/// series both lane logs end with.
#[inline(always)]
fn ln_series(e: F8, m: F8) -> F8 {
    let one = F8::splat(1.0);
    let z = (m - one) / (m + one);
    let z2 = z * z;
    let mut p = F8::splat(1.0 / 9.0);
    for c in [1.0 / 7.0, 1.0 / 5.0, 1.0 / 3.0, 1.0] {
        p = p * z2 + F8::splat(c);
    }
    e * F8::splat(std::f32::consts::LN_2) + F8::splat(2.0) * z * p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lane_exp_and_ln_are_accurate() {
        // exp to 4e-7 (1 + |x|) relative on [-87, 0] (the rounding of x log2 e grows with
        // |x|) and exactly 0 below; ln to 2e-6 absolute on [1, 8].
        for i in 0..=8700 {
            let x = -(i as f32) * 0.01;
            let got = F8::splat(x).exp().0[0] as f64;
            let want = (x as f64).exp();
            let tol = 4e-7 * (1.0 - x as f64) * want;
            assert!((got - want).abs() <= tol, "exp({x}) = {got}, not {want}");
        }
        assert_eq!(F8::splat(-87.5).exp().0[0], 0.0);
        assert_eq!(F8::splat(-1e30).exp().0[0], 0.0);
        for i in 0..=7000 {
            let s = 1.0 + i as f32 * 1e-3;
            let got = F8::splat(s).ln().0[0] as f64;
            assert!((got - (s as f64).ln()).abs() < 2e-6, "ln({s}) = {got}");
        }
    }

    #[test]
    fn lane_ln_pos_and_sin_cos_are_accurate() {
        // ln_pos to 3e-7 + 1.2e-7 |ln s| absolute over 1e-30 to 1e30 (the f32 rounding of
        // the series' terms, and two roundings of the result by half a unit in the last
        // place, up to 1.2e-7 |ln s| together); sin_cos to 3e-7 absolute on |x| <= 100 (rounding of x
        // reduced by k pi/2 adds about 1e-7 |x| / 2^16 there).
        let mut worst = 0.0f64;
        for i in 0..=60000 {
            let s = 10f64.powf(-30.0 + i as f64 * 1e-3) as f32;
            let got = F8::splat(s).ln_pos().0[0] as f64;
            let want = (s as f64).ln();
            let err = (got - want).abs();
            worst = worst.max(err / (3e-7 + 1.2e-7 * want.abs()));
            assert!(
                err < 3e-7 + 1.2e-7 * want.abs(),
                "ln({s}) = {got}, not {want}"
            );
        }
        println!("ln_pos worst {worst:.2} of the tolerance");
        let mut worst = 0.0f64;
        for i in -100_000..=100_000 {
            let x = i as f32 * 1e-3;
            let (s, c) = F8::splat(x).sin_cos();
            let (ws, wc) = (x as f64).sin_cos();
            let err = (s.0[0] as f64 - ws).abs().max((c.0[0] as f64 - wc).abs());
            worst = worst.max(err);
            assert!(err < 3e-7, "sin_cos({x}) = {:?}, {:?}", s.0[0], c.0[0]);
        }
        println!("sin_cos worst {worst:.2e}");
    }
}
