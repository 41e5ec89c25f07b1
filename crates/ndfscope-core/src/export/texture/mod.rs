//! Mip chains as engines load them: unsigned-normalised 8/16-bit texels, 16-bit floats
//! (IEEE half) or BC4/BC5 blocks, every level down to 1x1, written as KTX2 ([`ktx2`], written here: no
//! maintained Rust crate writes KTX2) or DDS ([`dds`], its legacy header written here).
//! [`bc`] holds the block encoders. Sizes follow the GPU rule, max(1, n >> k).

pub mod bc;
pub mod dds;
pub mod ktx2;

use crate::pyramid::level_size;

/// Texel formats of a chain.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    R8,
    Rg8,
    Rgb8,
    Rgba8,
    R16,
    Rg16,
    Rgb16,
    Rgba16,
    /// 16-bit floats (IEEE 754 binary16), the value itself.
    R16f,
    Rg16f,
    Rgba16f,
    /// One channel in 4x4 blocks of 8 bytes.
    Bc4,
    /// Two channels in 4x4 blocks of 16 bytes (two BC4 blocks).
    Bc5,
}

impl Format {
    /// Channels of the data.
    pub fn channels(self) -> usize {
        match self {
            Format::R8 | Format::R16 | Format::R16f | Format::Bc4 => 1,
            Format::Rg8 | Format::Rg16 | Format::Rg16f | Format::Bc5 => 2,
            Format::Rgb8 | Format::Rgb16 => 3,
            Format::Rgba8 | Format::Rgba16 | Format::Rgba16f => 4,
        }
    }

    /// Bytes of one channel of an uncompressed texel; 1 for block formats.
    pub fn channel_bytes(self) -> usize {
        match self {
            Format::R16 | Format::Rg16 | Format::Rgb16 | Format::Rgba16 => 2,
            Format::R16f | Format::Rg16f | Format::Rgba16f => 2,
            _ => 1,
        }
    }

    /// Half floats rather than unsigned-normalised integers.
    pub fn is_half(self) -> bool {
        matches!(self, Format::R16f | Format::Rg16f | Format::Rgba16f)
    }

    pub fn is_block(self) -> bool {
        matches!(self, Format::Bc4 | Format::Bc5)
    }

    /// Bytes of one texel, or of one 4x4 block.
    pub fn block_bytes(self) -> usize {
        match self {
            Format::Bc4 => 8,
            Format::Bc5 => 16,
            f => f.channels() * f.channel_bytes(),
        }
    }

    /// Bytes of a `w` x `h` level.
    pub fn level_bytes(self, w: usize, h: usize) -> usize {
        if self.is_block() {
            w.div_ceil(4) * h.div_ceil(4) * self.block_bytes()
        } else {
            w * h * self.block_bytes()
        }
    }

    /// The uncompressed format of `channels` channels and `bits` bits.
    pub fn unorm(channels: usize, bits: u32) -> Option<Format> {
        Some(match (channels, bits) {
            (1, 8) => Format::R8,
            (2, 8) => Format::Rg8,
            (3, 8) => Format::Rgb8,
            (4, 8) => Format::Rgba8,
            (1, 16) => Format::R16,
            (2, 16) => Format::Rg16,
            (3, 16) => Format::Rgb16,
            (4, 16) => Format::Rgba16,
            _ => return None,
        })
    }

    /// The half-float format of `channels` channels (1, 2 or 4: there is no 3-channel
    /// one, as in Vulkan's sampled formats that engines load).
    pub fn half(channels: usize) -> Option<Format> {
        Some(match channels {
            1 => Format::R16f,
            2 => Format::Rg16f,
            4 => Format::Rgba16f,
            _ => return None,
        })
    }
}

/// One level's bytes: rows of texels (16-bit values little-endian) or rows of blocks.
#[derive(Clone, Debug, PartialEq)]
pub struct Level {
    pub width: usize,
    pub height: usize,
    pub data: Vec<u8>,
}

/// A whole chain: level 0 (the largest) first, down to 1x1.
#[derive(Clone, Debug, PartialEq)]
pub struct MipChain {
    pub format: Format,
    pub levels: Vec<Level>,
}

impl MipChain {
    /// A chain from per-level values in [0, 1] (`format.channels()` per texel, rows top
    /// first), clamped to [0, 1] and stored in the format: unsigned-normalised formats
    /// round(v (2^bits - 1)); half floats the nearest binary16 value (ties to even);
    /// block formats quantise to 8 bits and encode each 4x4 block ([`bc`]).
    pub fn from_values(format: Format, levels: &[(usize, usize, Vec<f32>)]) -> MipChain {
        let c = format.channels();
        let levels = levels
            .iter()
            .map(|(w, h, v)| {
                assert_eq!(v.len(), w * h * c, "level of {w}x{h} with {c} channels");
                let data = match format {
                    Format::Bc4 | Format::Bc5 => bc::encode(&quantize8(v), *w, *h, c),
                    f if f.channel_bytes() == 1 => quantize8(v),
                    f if f.is_half() => v
                        .iter()
                        .flat_map(|x| half_bits(x.clamp(0.0, 1.0)).to_le_bytes())
                        .collect(),
                    _ => v
                        .iter()
                        .flat_map(|x| ((x.clamp(0.0, 1.0) * 65535.0).round() as u16).to_le_bytes())
                        .collect(),
                };
                Level {
                    width: *w,
                    height: *h,
                    data,
                }
            })
            .collect();
        MipChain { format, levels }
    }

    /// An error unless the levels follow the GPU rule from level 0 down to 1x1 and each
    /// holds exactly its bytes.
    pub fn validate(&self) -> Result<(), String> {
        let Some(l0) = self.levels.first() else {
            return Err("a mip chain needs at least one level".into());
        };
        let (w, h) = (l0.width, l0.height);
        if w == 0 || h == 0 {
            return Err(format!("level 0 is {w}x{h}"));
        }
        let want = crate::pyramid::level_count(w, h);
        if self.levels.len() != want {
            return Err(format!(
                "{w}x{h} needs {want} levels down to 1x1, the chain has {}",
                self.levels.len()
            ));
        }
        for (k, l) in self.levels.iter().enumerate() {
            let (ew, eh) = level_size(w, h, k);
            if (l.width, l.height) != (ew, eh) {
                return Err(format!(
                    "level {k} is {}x{}, expected {ew}x{eh}",
                    l.width, l.height
                ));
            }
            let bytes = self.format.level_bytes(ew, eh);
            if l.data.len() != bytes {
                return Err(format!(
                    "level {k} holds {} bytes, expected {bytes}",
                    l.data.len()
                ));
            }
        }
        Ok(())
    }
}

/// The binary16 bits of the f16 nearest `v` (ties to even).
pub fn half_bits(v: f32) -> u16 {
    exr::prelude::f16::from_f32(v).to_bits()
}

/// Values in [0, 1] to bytes: round(255 v), clamped.
pub fn quantize8(v: &[f32]) -> Vec<u8> {
    v.iter()
        .map(|x| (x.clamp(0.0, 1.0) * 255.0).round() as u8)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A chain of `format` over a `w` x `h` base whose channel c of texel i at level k
    /// is a known ramp.
    pub(crate) fn ramp_chain(format: Format, w: usize, h: usize) -> MipChain {
        let c = format.channels();
        let levels: Vec<_> = (0..crate::pyramid::level_count(w, h))
            .map(|k| {
                let (lw, lh) = level_size(w, h, k);
                let v = (0..lw * lh * c)
                    .map(|i| ((i * 37 + k * 11) % 101) as f32 / 100.0)
                    .collect();
                (lw, lh, v)
            })
            .collect();
        MipChain::from_values(format, &levels)
    }

    #[test]
    fn chains_follow_the_gpu_rule() {
        for f in [
            Format::Rgba8,
            Format::Rg16,
            Format::Rgba16f,
            Format::Bc5,
            Format::R8,
        ] {
            let c = ramp_chain(f, 20, 6);
            c.validate().unwrap();
            assert_eq!(c.levels.len(), 5);
            assert_eq!((c.levels[4].width, c.levels[4].height), (1, 1));
        }
        let mut c = ramp_chain(Format::R8, 8, 8);
        c.levels.pop();
        assert!(c.validate().unwrap_err().contains("needs 4 levels"));
    }

    #[test]
    fn quantisation_rounds_and_clamps() {
        assert_eq!(
            quantize8(&[0.0, 1.0, 0.5, -1.0, 2.0, 0.2]),
            [0, 255, 128, 0, 255, 51]
        );
        let c = MipChain::from_values(Format::R16, &[(1, 1, vec![0.5])]);
        assert_eq!(c.levels[0].data, 32768u16.to_le_bytes());
    }

    /// Half floats: exact values keep their bits (1.0 is 0x3C00, 0.5 0x3800), values
    /// clamp to [0, 1], and a value between two halves goes to the nearer: in [0.5, 1)
    /// the step is 2^-11, so the ties 0.5 + 2^-12 and 0.5 + 1.5 2^-11 round to the even
    /// neighbour (down, up), 0.5 + 0.75 2^-11 to the next half up.
    #[test]
    fn half_floats_round_to_nearest() {
        let c = MipChain::from_values(Format::Rgba16f, &[(1, 1, vec![1.0, 0.5, 2.0, -1.0])]);
        assert_eq!(c.levels[0].data.len(), 8);
        let bits: Vec<u16> = c.levels[0]
            .data
            .chunks_exact(2)
            .map(|b| u16::from_le_bytes([b[0], b[1]]))
            .collect();
        assert_eq!(bits, [0x3C00, 0x3800, 0x3C00, 0]);
        let step = 2f32.powi(-11);
        assert_eq!(half_bits(0.5 + step / 2.0), 0x3800);
        assert_eq!(half_bits(0.5 + 1.5 * step), 0x3802);
        assert_eq!(half_bits(0.5 + 0.75 * step), 0x3801);
    }
}
