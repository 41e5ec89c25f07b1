//! BC4 and BC5 block compression (one and two channels, 4x4 texels per block).
//!
//! A BC4 block stores two 8-bit endpoints r0 > r1 and a 3-bit index per texel into the
//! palette r0, r1, (6 r0 + r1) / 7, ..., (r0 + 6 r1) / 7 (the eight-value mode);
//! r0 = max and r1 = min of the block, each texel takes the nearest palette value, so
//! the error is at most (max - min) / 14 plus rounding. A flat block stores r0 = r1 and
//! index 0. BC5 is a BC4 block of red followed by one of green. Texels outside the level
//! (edges of levels not a multiple of 4, and the 2x2 and 1x1 levels) repeat the nearest
//! texel inside.

/// The eight palette values of endpoints (r0, r1) in the eight-value mode (r0 > r1) or
/// the six-value mode (r0 <= r1), as a decoder computes them.
pub fn palette(r0: u8, r1: u8) -> [f32; 8] {
    let (a, b) = (r0 as f32, r1 as f32);
    let mut p = [a, b, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    if r0 > r1 {
        for (i, v) in p.iter_mut().enumerate().skip(2) {
            let t = (i - 1) as f32;
            *v = ((7.0 - t) * a + t * b) / 7.0;
        }
    } else {
        for (i, v) in p.iter_mut().enumerate().take(6).skip(2) {
            let t = (i - 1) as f32;
            *v = ((5.0 - t) * a + t * b) / 5.0;
        }
        p[6] = 0.0;
        p[7] = 255.0;
    }
    p
}

/// One BC4 block of 16 values (row-major).
pub fn encode_block(v: &[u8; 16]) -> [u8; 8] {
    let (mx, mn) = (*v.iter().max().unwrap(), *v.iter().min().unwrap());
    let mut out = [0u8; 8];
    out[0] = mx;
    out[1] = mn;
    if mx == mn {
        return out;
    }
    let pal = palette(mx, mn);
    let mut bits = 0u64;
    for (i, &x) in v.iter().enumerate() {
        let mut best = (f32::INFINITY, 0u64);
        for (j, p) in pal.iter().enumerate() {
            let d = (p - x as f32).abs();
            if d < best.0 {
                best = (d, j as u64);
            }
        }
        bits |= best.1 << (3 * i);
    }
    out[2..8].copy_from_slice(&bits.to_le_bytes()[..6]);
    out
}

/// The 16 values of a BC4 block (row-major), as a decoder reads them (rounded).
pub fn decode_block(b: &[u8; 8]) -> [u8; 16] {
    let pal = palette(b[0], b[1]);
    let mut bits = [0u8; 8];
    bits[..6].copy_from_slice(&b[2..8]);
    let bits = u64::from_le_bytes(bits);
    let mut out = [0u8; 16];
    for (i, o) in out.iter_mut().enumerate() {
        *o = pal[((bits >> (3 * i)) & 7) as usize].round() as u8;
    }
    out
}

/// Encode a `w` x `h` level of `channels` (1: BC4, 2: BC5) interleaved 8-bit channels.
pub fn encode(v: &[u8], w: usize, h: usize, channels: usize) -> Vec<u8> {
    assert!(channels == 1 || channels == 2);
    assert_eq!(v.len(), w * h * channels);
    let (bw, bh) = (w.div_ceil(4), h.div_ceil(4));
    let mut out = Vec::with_capacity(bw * bh * 8 * channels);
    for by in 0..bh {
        for bx in 0..bw {
            for c in 0..channels {
                let mut block = [0u8; 16];
                for (i, t) in block.iter_mut().enumerate() {
                    let x = (bx * 4 + i % 4).min(w - 1);
                    let y = (by * 4 + i / 4).min(h - 1);
                    *t = v[(y * w + x) * channels + c];
                }
                out.extend_from_slice(&encode_block(&block));
            }
        }
    }
    out
}

/// Decode a level encoded by [`encode`] back to interleaved 8-bit channels.
pub fn decode(data: &[u8], w: usize, h: usize, channels: usize) -> Vec<u8> {
    let bw = w.div_ceil(4);
    let mut out = vec![0u8; w * h * channels];
    for (b, chunk) in data.chunks_exact(8).enumerate() {
        let c = b % channels;
        let block = b / channels;
        let (bx, by) = (block % bw, block / bw);
        let vals = decode_block(chunk.try_into().unwrap());
        for (i, v) in vals.iter().enumerate() {
            let (x, y) = (bx * 4 + i % 4, by * 4 + i / 4);
            if x < w && y < h {
                out[(y * w + x) * channels + c] = *v;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every texel decodes within (max - min) / 14 + 0.5 of its value (the palette's
    /// half step plus the decoder's rounding), on random blocks and on a ramp; flat
    /// blocks decode exactly.
    #[test]
    fn error_is_bounded_by_half_a_palette_step() {
        let mut rng = crate::render::Rng::new(5);
        for case in 0..2000 {
            let mut v = [0u8; 16];
            let lo = (rng.next_u64() % 200) as u8;
            let span = (rng.next_u64() % 56) as u8 * (case % 5) as u8;
            for x in v.iter_mut() {
                *x = lo.saturating_add((rng.next_u64() % (span as u64 + 1)) as u8);
            }
            let d = decode_block(&encode_block(&v));
            let (mx, mn) = (*v.iter().max().unwrap(), *v.iter().min().unwrap());
            let bound = (mx - mn) as f32 / 14.0 + 0.5;
            for (a, b) in v.iter().zip(&d) {
                assert!((*a as f32 - *b as f32).abs() <= bound, "{v:?} -> {d:?}");
            }
            if mx == mn {
                assert_eq!(v, d);
            }
        }
    }

    #[test]
    fn levels_round_trip_with_edges() {
        for (w, h) in [(5usize, 3usize), (1, 1), (2, 2), (8, 4)] {
            for c in [1, 2] {
                let v: Vec<u8> = (0..w * h * c).map(|i| (i * 29 % 256) as u8).collect();
                let e = encode(&v, w, h, c);
                assert_eq!(e.len(), w.div_ceil(4) * h.div_ceil(4) * 8 * c);
                let d = decode(&e, w, h, c);
                // Values of a block span at most 255: half a step is 18.2 + 0.5.
                for (a, b) in v.iter().zip(&d) {
                    assert!((*a as i32 - *b as i32).abs() <= 19, "{w}x{h}x{c}");
                }
            }
        }
    }
}
