//! Anisotropic filtering as GPUs do it: the reference rule of
//! EXT_texture_filter_anisotropic (MATH.md, "Anisotropic filtering").
//!
//! Px, Py are the lengths of the screen-axis derivatives of the level-0 texel
//! coordinates, Pmax >= Pmin. N = min(ceil(Pmax / Pmin), max_aniso) trilinear probes at
//! lod = log2(Pmax / N), at offsets ((i + 0.5) / N - 0.5) d_major, i = 0..N-1, where
//! d_major is the derivative vector of the major axis; equal weights. max_aniso = 1 is
//! the isotropic trilinear rule (lod = log2 Pmax). The WGSL pane shader implements the
//! same rule.

use glam::Vec2;

/// The anisotropy levels offered (the GPU's usual set).
pub const ANISO_LEVELS: [u32; 5] = [1, 2, 4, 8, 16];

/// Where to probe for one pixel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Probes {
    /// Level of detail of every probe (before clamping to the pyramid).
    pub lod: f32,
    /// Probes N, 1..=max_aniso.
    pub count: u32,
    /// Offset of probe 0 from the pixel centre's texel coordinates.
    pub first: Vec2,
    /// Offset from one probe to the next.
    pub step: Vec2,
}

impl Probes {
    /// Texel-coordinate offset of probe i.
    pub fn offset(&self, i: u32) -> Vec2 {
        self.first + self.step * i as f32
    }
}

/// The probes for derivatives `dx` (one pixel right) and `dy` (one pixel down) of the
/// level-0 texel coordinates. A derivative that is not finite (a neighbour's ray misses
/// the plane) gives one probe at an infinite level of detail: the top of the pyramid.
pub fn probes(dx: Vec2, dy: Vec2, max_aniso: u32) -> Probes {
    let (px, py) = (dx.length(), dy.length());
    let (pmax, pmin, major) = if px >= py { (px, py, dx) } else { (py, px, dy) };
    if !pmax.is_finite() || !major.is_finite() {
        return Probes {
            lod: f32::INFINITY,
            count: 1,
            first: Vec2::ZERO,
            step: Vec2::ZERO,
        };
    }
    let pmax = pmax.max(1e-6);
    let max_aniso = max_aniso.max(1);
    let ratio = if pmin > 0.0 {
        pmax / pmin
    } else {
        f32::INFINITY
    };
    let n = if ratio.is_finite() {
        (ratio.ceil() as u32).clamp(1, max_aniso)
    } else {
        max_aniso
    };
    let step = major / n as f32;
    Probes {
        lod: (pmax / n as f32).log2(),
        count: n,
        first: major * (0.5 / n as f32 - 0.5),
        step,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn isotropic_footprints_take_one_probe() {
        let p = probes(Vec2::new(2.0, 0.0), Vec2::new(0.0, 2.0), 16);
        assert_eq!((p.count, p.lod), (1, 1.0));
        assert_eq!(p.offset(0), Vec2::ZERO);
    }

    /// An 8:1 footprint: 8 probes at level 0 with max 16, spaced one texel apart along
    /// the major axis and centred; 4 probes at level 1 with max 4; with max 1 the
    /// isotropic rule, lod = log2(8) = 3.
    #[test]
    fn the_reference_rule() {
        let (dx, dy) = (Vec2::new(8.0, 0.0), Vec2::new(0.0, 1.0));
        let p = probes(dx, dy, 16);
        assert_eq!((p.count, p.lod), (8, 0.0));
        let xs: Vec<f32> = (0..8).map(|i| p.offset(i).x).collect();
        assert_eq!(xs, [-3.5, -2.5, -1.5, -0.5, 0.5, 1.5, 2.5, 3.5]);
        let p = probes(dx, dy, 4);
        assert_eq!((p.count, p.lod), (4, 1.0));
        let xs: Vec<f32> = (0..4).map(|i| p.offset(i).x).collect();
        assert_eq!(xs, [-3.0, -1.0, 1.0, 3.0]);
        let p = probes(dx, dy, 1);
        assert_eq!((p.count, p.lod), (1, 3.0));
        // The major axis may be the vertical one, and N rounds up: 2.5:1 takes 3.
        let p = probes(Vec2::new(0.0, 1.0), Vec2::new(0.0, 2.5), 16);
        assert_eq!(p.count, 3);
        assert!((p.lod - (2.5f32 / 3.0).log2()).abs() < 1e-6);
        assert!((p.offset(0).y + 2.5 / 3.0).abs() < 1e-6 && p.offset(0).x == 0.0);
    }

    #[test]
    fn misses_and_degenerate_footprints() {
        let p = probes(Vec2::new(f32::INFINITY, 0.0), Vec2::new(0.0, 1.0), 16);
        assert_eq!((p.count, p.lod), (1, f32::INFINITY));
        let p = probes(Vec2::new(4.0, 0.0), Vec2::ZERO, 8);
        assert_eq!((p.count, p.lod), (8, -1.0));
        assert!(p.offset(0).is_finite());
    }
}
