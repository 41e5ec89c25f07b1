//! Turning linear values into display colours: exposure + tone mapping + sRGB for
//! radiance, and colour scales for densities and signed errors.
//!
//! Tone mapping: `x = I * 2^exposure`, then Reinhard `x / (1 + x)` per channel, then the
//! sRGB transfer curve. Reinhard keeps bright highlights apart (a lobe of exponent 512
//! peaks at 80) where a clamp would flatten them all to white.

/// sRGB encoding of a linear value in [0, 1].
#[inline]
pub fn srgb_encode(x: f32) -> f32 {
    let x = x.clamp(0.0, 1.0);
    if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}

/// sRGB decoding to linear.
#[inline]
pub fn srgb_decode(x: f32) -> f32 {
    if x <= 0.040_45 {
        x / 12.92
    } else {
        ((x + 0.055) / 1.055).powf(2.4)
    }
}

/// A one-channel image in [0, 1] (a lit fraction) as 8-bit grey: clamped, rounded.
pub fn grey8(v: &[f32]) -> Vec<u8> {
    v.iter()
        .map(|x| (x.clamp(0.0, 1.0) * 255.0).round() as u8)
        .collect()
}

/// The exposure (stops) that maps the mean of `img` to 0.25 before tone mapping (0 for
/// a black image).
pub fn auto_exposure(img: &crate::planes::Planes) -> f32 {
    let mean = img.data.iter().map(|&v| v as f64).sum::<f64>() / img.data.len().max(1) as f64;
    if mean > 0.0 {
        (0.25 / mean).log2() as f32
    } else {
        0.0
    }
}

/// One radiance value to an 8-bit display value.
#[inline]
pub fn tonemap(v: f32, exposure: f32) -> u8 {
    let x = (v * exposure.exp2()).max(0.0);
    let x = if x.is_finite() { x / (1.0 + x) } else { 1.0 };
    (srgb_encode(x) * 255.0 + 0.5) as u8
}

/// A 3-channel radiance image to RGB8.
pub fn tonemap_rgb(data: &[f32], exposure: f32) -> Vec<u8> {
    data.iter().map(|&v| tonemap(v, exposure)).collect()
}

/// A perceptual sequential colour scale (an approximation of "inferno"), t in [0, 1].
pub fn sequential(t: f32) -> [u8; 3] {
    const STOPS: [[f32; 3]; 6] = [
        [0.001, 0.000, 0.014],
        [0.258, 0.039, 0.406],
        [0.578, 0.148, 0.404],
        [0.865, 0.317, 0.226],
        [0.988, 0.645, 0.040],
        [0.988, 0.998, 0.645],
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let f = t * (STOPS.len() - 1) as f32;
    let i = (f.floor() as usize).min(STOPS.len() - 2);
    let u = f - i as f32;
    let mut out = [0u8; 3];
    for c in 0..3 {
        let v = STOPS[i][c] * (1.0 - u) + STOPS[i + 1][c] * u;
        out[c] = (v * 255.0 + 0.5) as u8;
    }
    out
}

/// A diverging scale for a signed error e in [-1, 1]: blue (too dark), white (right),
/// red (too bright).
pub fn diverging(e: f32) -> [u8; 3] {
    let e = if e.is_finite() {
        e.clamp(-1.0, 1.0)
    } else {
        0.0
    };
    let (r, g, b) = if e >= 0.0 {
        (1.0, 1.0 - e * 0.85, 1.0 - e)
    } else {
        (1.0 + e, 1.0 + e * 0.75, 1.0)
    };
    [(r * 255.0) as u8, (g * 255.0) as u8, (b * 255.0) as u8]
}

/// RGB8 heatmap of a signed error field, `scale` mapping to full colour.
pub fn error_heatmap(err: &[f32], scale: f32) -> Vec<u8> {
    let s = if scale > 0.0 { 1.0 / scale } else { 0.0 };
    err.iter().flat_map(|&e| diverging(e * s)).collect()
}

/// Colour of a density `v` on a scale whose top is `max`: the sequential scale of
/// sqrt(v / max) (faint tails stay visible); NaN (outside the hemisphere) is dark grey.
pub fn density_color(v: f32, max: f32) -> [u8; 3] {
    if v.is_nan() {
        [40, 40, 40]
    } else {
        sequential((v / max.max(1e-30)).max(0.0).sqrt())
    }
}

/// RGB8 images of `w` x `h` side by side with a 4-pixel dark gap: (pixels, total width).
pub fn side_by_side_rgb8(imgs: &[Vec<u8>], w: usize, h: usize) -> (Vec<u8>, usize) {
    let sized: Vec<(&[u8], usize, usize)> = imgs.iter().map(|i| (i.as_slice(), w, h)).collect();
    let (out, total, _) = side_by_side_sized_rgb8(&sized);
    (out, total)
}

/// RGB8 images (pixels, width, height) of any sizes side by side, top-aligned, with a
/// 4-pixel gap; the gap and the space under a shorter image are dark grey (32).
/// Returns (pixels, total width, height of the tallest). Panics if an image's pixels do
/// not match its size.
pub fn side_by_side_sized_rgb8(imgs: &[(&[u8], usize, usize)]) -> (Vec<u8>, usize, usize) {
    let gap = 4;
    let total = imgs.iter().map(|i| i.1).sum::<usize>() + imgs.len().saturating_sub(1) * gap;
    let height = imgs.iter().map(|i| i.2).max().unwrap_or(0);
    let mut out = vec![32u8; total * height * 3];
    let mut x0 = 0;
    for &(img, w, h) in imgs {
        assert_eq!(img.len(), w * h * 3, "RGB8 image of {w}x{h}");
        for y in 0..h {
            let dst = (y * total + x0) * 3;
            out[dst..dst + w * 3].copy_from_slice(&img[y * w * 3..(y + 1) * w * 3]);
        }
        x0 += w + gap;
    }
    (out, total, height)
}

/// Nearest-neighbour enlargement of an RGB8 image by an integer factor.
pub fn upscale_rgb8(rgb: &[u8], w: usize, h: usize, f: usize) -> Vec<u8> {
    let mut out = Vec::with_capacity(rgb.len() * f * f);
    for y in 0..h * f {
        for x in 0..w * f {
            let i = ((y / f) * w + x / f) * 3;
            out.extend_from_slice(&rgb[i..i + 3]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two images of different sizes: each where it belongs, grey gap and fill.
    #[test]
    fn side_by_side_places_images_of_any_size() {
        let a = [10u8, 11, 12, 13, 14, 15]; // 2x1
        let b = [20u8, 21, 22, 23, 24, 25]; // 1x2
        let (out, w, h) = side_by_side_sized_rgb8(&[(&a, 2, 1), (&b, 1, 2)]);
        assert_eq!((w, h), (7, 2));
        let px = |x: usize, y: usize| &out[(y * w + x) * 3..(y * w + x) * 3 + 3];
        assert_eq!(px(0, 0), [10, 11, 12]);
        assert_eq!(px(1, 0), [13, 14, 15]);
        for x in 2..6 {
            assert_eq!(px(x, 0), [32, 32, 32]);
        }
        assert_eq!(px(6, 0), [20, 21, 22]);
        assert_eq!(px(6, 1), [23, 24, 25]);
        // Under the shorter first image.
        assert_eq!(px(0, 1), [32, 32, 32]);
        assert_eq!(px(1, 1), [32, 32, 32]);
    }

    /// Equal sizes: the same bytes as laying the rows out by hand.
    #[test]
    fn side_by_side_of_equal_sizes_is_rows_with_gaps() {
        let (w, h) = (3, 2);
        let imgs: Vec<Vec<u8>> = (0..3u8)
            .map(|k| (0..w * h * 3).map(|i| k * 50 + i as u8).collect())
            .collect();
        let (out, total) = side_by_side_rgb8(&imgs, w, h);
        assert_eq!(total, 3 * w + 2 * 4);
        let mut expect = Vec::new();
        for y in 0..h {
            for (k, img) in imgs.iter().enumerate() {
                if k > 0 {
                    expect.extend([32u8; 4 * 3]);
                }
                expect.extend_from_slice(&img[y * w * 3..(y + 1) * w * 3]);
            }
        }
        assert_eq!(out, expect);
        assert_eq!(side_by_side_rgb8(&[], w, h), (Vec::new(), 0));
    }
}
