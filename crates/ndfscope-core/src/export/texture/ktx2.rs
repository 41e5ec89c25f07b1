//! A KTX2 writer (KTX File Format Specification 2.0) for one 2D texture with a full mip
//! chain: no supercompression, one basic data format descriptor, one key/value pair
//! (KTXwriter). Small on purpose: the layout below is the whole format as used here,
//! and the tests read every file back with the `ktx2` crate.
//!
//! File: 80-byte header (identifier, vkFormat, typeSize, size, levelCount, ...; the
//! index of the DFD, KVD and SGD sections), the level index (24 bytes a level, level 0
//! first), the DFD, the KVD, then the levels' data from the smallest level to level 0,
//! each at an offset aligned to lcm(texel block size, 4). All numbers little-endian.
//! Channels are linear (transfer function linear, primaries BT.709): normals and
//! roughness are data, not colour. The DFD follows the Khronos Data Format
//! Specification as KTX-Software writes it: one sample per channel (RGBSDA ids R 0,
//! G 1, B 2, A 15) at bit offset c x bits, unsigned-normalised samples from 0 to
//! 2^bits - 1; half floats flagged float and signed (channel type | 0xC0) with the
//! 32-bit float bits of -1.0 and 1.0 as lower and upper, as for every SFLOAT format;
//! BC4/BC5 one 64-bit sample a block channel in 4x4 texel blocks.
//!
//! Engines load only some of these: three.js's KTX2Loader reads R8, RG8, RGBA8 (UNORM
//! or SRGB), RGBA16 UNORM and the 16/32-bit float formats (no 3-channel 8/16-bit
//! ones), wgpu has no 3-channel formats at all; the export writes only what both load
//! (`crate::export::engine_export`).

use super::{Format, MipChain};

const IDENTIFIER: [u8; 12] = [
    0xAB, 0x4B, 0x54, 0x58, 0x20, 0x32, 0x30, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A,
];

/// Vulkan's VkFormat of a chain format.
pub fn vk_format(f: Format) -> u32 {
    match f {
        Format::R8 => 9,
        Format::Rg8 => 16,
        Format::Rgb8 => 23,
        Format::Rgba8 => 37,
        Format::R16 => 70,
        Format::Rg16 => 77,
        Format::Rgb16 => 84,
        Format::Rgba16 => 91,
        Format::R16f => 76,
        Format::Rg16f => 83,
        Format::Rgba16f => 97,
        Format::Bc4 => 139,
        Format::Bc5 => 141,
    }
}

/// KHR_DF_MODEL_RGBSDA, KHR_DF_MODEL_BC4, KHR_DF_MODEL_BC5.
fn color_model(f: Format) -> u8 {
    match f {
        Format::Bc4 => 131,
        Format::Bc5 => 132,
        _ => 1,
    }
}

fn gcd(a: usize, b: usize) -> usize {
    if b == 0 { a } else { gcd(b, a % b) }
}

/// The basic data format descriptor block of `f`.
fn dfd_block(f: Format) -> Vec<u8> {
    // (bit offset, bit length, channel type, lower, upper) per sample.
    let samples: Vec<(u16, u8, u8, u32, u32)> = match f {
        Format::Bc4 => vec![(0, 64, 0, 0, u32::MAX)],
        Format::Bc5 => vec![(0, 64, 0, 0, u32::MAX), (64, 64, 1, 0, u32::MAX)],
        _ => {
            let bits = 8 * f.channel_bytes();
            // KHR_DF_SAMPLE_DATATYPE_FLOAT | KHR_DF_SAMPLE_DATATYPE_SIGNED.
            let (flags, lower, upper) = if f.is_half() {
                (0xC0, (-1.0f32).to_bits(), 1.0f32.to_bits())
            } else {
                (0, 0, (1u32 << bits) - 1)
            };
            // RGBSDA channel ids: R 0, G 1, B 2, A 15.
            let ids = [0u8, 1, 2, 15];
            (0..f.channels())
                .map(|c| ((c * bits) as u16, bits as u8, ids[c] | flags, lower, upper))
                .collect()
        }
    };
    let size = 24 + 16 * samples.len();
    let mut b = Vec::with_capacity(size);
    b.extend_from_slice(&0u32.to_le_bytes()); // vendor 0 (Khronos), type 0 (basic)
    b.extend_from_slice(&2u16.to_le_bytes()); // version 2
    b.extend_from_slice(&(size as u16).to_le_bytes());
    b.extend_from_slice(&[color_model(f), 1, 1, 0]); // BT.709, linear, straight alpha
    let dim = if f.is_block() { 3 } else { 0 };
    b.extend_from_slice(&[dim, dim, 0, 0]);
    let mut planes = [0u8; 8];
    planes[0] = f.block_bytes() as u8;
    b.extend_from_slice(&planes);
    for (offset, len, channel, lower, upper) in samples {
        b.extend_from_slice(&offset.to_le_bytes());
        b.push(len - 1);
        b.push(channel);
        b.extend_from_slice(&[0, 0, 0, 0]); // sample position
        b.extend_from_slice(&lower.to_le_bytes());
        b.extend_from_slice(&upper.to_le_bytes());
    }
    debug_assert_eq!(b.len(), size);
    b
}

/// The file's bytes. The chain must be valid ([`MipChain::validate`]).
pub fn to_bytes(chain: &MipChain, writer: &str) -> Result<Vec<u8>, String> {
    chain.validate()?;
    let f = chain.format;
    let n = chain.levels.len();
    let index_end = 80 + 24 * n;
    let mut dfd = Vec::new();
    let block = dfd_block(f);
    dfd.extend_from_slice(&((4 + block.len()) as u32).to_le_bytes());
    dfd.extend_from_slice(&block);
    let mut kvd = Vec::new();
    let kv = format!("KTXwriter\0{writer}\0");
    kvd.extend_from_slice(&(kv.len() as u32).to_le_bytes());
    kvd.extend_from_slice(kv.as_bytes());
    while kvd.len() % 4 != 0 {
        kvd.push(0);
    }
    let dfd_offset = index_end;
    let kvd_offset = dfd_offset + dfd.len();
    let align = {
        let b = f.block_bytes();
        b * 4 / gcd(b, 4)
    };
    // Level data, smallest level first.
    let mut pos = kvd_offset + kvd.len();
    let mut offsets = vec![0usize; n];
    for k in (0..n).rev() {
        pos = pos.div_ceil(align) * align;
        offsets[k] = pos;
        pos += chain.levels[k].data.len();
    }
    let mut out = Vec::with_capacity(pos);
    out.extend_from_slice(&IDENTIFIER);
    let l0 = &chain.levels[0];
    let type_size = if f.is_block() {
        1
    } else {
        f.channel_bytes() as u32
    };
    for v in [
        vk_format(f),
        type_size,
        l0.width as u32,
        l0.height as u32,
        0, // depth
        0, // layers
        1, // faces
        n as u32,
        0, // no supercompression
        dfd_offset as u32,
        dfd.len() as u32,
        kvd_offset as u32,
        kvd.len() as u32,
    ] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out.extend_from_slice(&0u64.to_le_bytes()); // sgd offset
    out.extend_from_slice(&0u64.to_le_bytes()); // sgd length
    for (k, l) in chain.levels.iter().enumerate() {
        let len = l.data.len() as u64;
        out.extend_from_slice(&(offsets[k] as u64).to_le_bytes());
        out.extend_from_slice(&len.to_le_bytes());
        out.extend_from_slice(&len.to_le_bytes());
    }
    out.extend_from_slice(&dfd);
    out.extend_from_slice(&kvd);
    for k in (0..n).rev() {
        out.resize(offsets[k], 0);
        out.extend_from_slice(&chain.levels[k].data);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::super::tests::ramp_chain;
    use super::*;

    const ALL: [Format; 13] = [
        Format::R8,
        Format::Rg8,
        Format::Rgb8,
        Format::Rgba8,
        Format::R16,
        Format::Rg16,
        Format::Rgb16,
        Format::Rgba16,
        Format::R16f,
        Format::Rg16f,
        Format::Rgba16f,
        Format::Bc4,
        Format::Bc5,
    ];

    /// Every format and a non-square, non-power-of-two size, read back by the `ktx2`
    /// crate: format, size, level count, each level's bytes, the writer's name, and the
    /// DFD and typeSize equal to those the crate builds for the format from its own table
    /// (after KTX-Software's: channel ids and qualifiers, bit offsets and lengths, sample
    /// lower and upper, bytesPlane0, block size, BT.709 and linear transfer).
    #[test]
    fn files_read_back_with_the_ktx2_crate() {
        for f in ALL {
            let chain = ramp_chain(f, 37, 10);
            let bytes = to_bytes(&chain, "ndfscope test").unwrap();
            let r = ktx2::Reader::new(&bytes[..]).unwrap_or_else(|e| panic!("{f:?}: {e:?}"));
            let h = r.header();
            let format = ktx2::Format::new(vk_format(f)).unwrap();
            assert_eq!(h.format, Some(format), "{f:?}");
            assert_eq!((h.pixel_width, h.pixel_height), (37, 10));
            assert_eq!(h.level_count as usize, chain.levels.len());
            assert_eq!(h.level_count, 6);
            for (k, level) in r.levels().enumerate() {
                assert_eq!(level.data, &chain.levels[k].data[..], "{f:?} level {k}");
            }
            let dfd = r.basic_dfd().expect("a basic DFD");
            let (want, type_size) = ktx2::dfd::Basic::from_format(format).unwrap();
            assert_eq!(dfd, &want, "{f:?}");
            assert_eq!(h.type_size, type_size, "{f:?}");
            assert_eq!(dfd.transfer_function, Some(ktx2::TransferFunction::Linear));
            assert_eq!(dfd.sample_information.len(), f.channels(), "{f:?}");
            // The value is stored NUL-terminated, as the specification asks.
            assert_eq!(r.writer(), Some("ndfscope test\0"));
        }
    }

    /// The half-float samples in bytes, as the Khronos Data Format Specification lays
    /// them out: channel byte 0xC0 | id (float, signed), lower -1.0f, upper 1.0f.
    #[test]
    fn half_float_samples_are_flagged_float() {
        let block = dfd_block(Format::Rgba16f);
        assert_eq!(block.len(), 24 + 4 * 16);
        assert_eq!(block[16], 8, "bytesPlane0");
        for (c, id) in [0u8, 1, 2, 15].into_iter().enumerate() {
            let s = &block[24 + 16 * c..][..16];
            assert_eq!(u16::from_le_bytes([s[0], s[1]]), 16 * c as u16);
            assert_eq!((s[2], s[3]), (15, 0xC0 | id));
            assert_eq!(&s[8..12], &0xBF80_0000u32.to_le_bytes());
            assert_eq!(&s[12..16], &0x3F80_0000u32.to_le_bytes());
        }
    }

    #[test]
    fn levels_are_aligned_and_smallest_first() {
        let chain = ramp_chain(Format::Rgba16, 9, 9);
        let bytes = to_bytes(&chain, "t").unwrap();
        let n = chain.levels.len();
        let offset =
            |k: usize| u64::from_le_bytes(bytes[80 + 24 * k..88 + 24 * k].try_into().unwrap());
        for k in 0..n {
            assert_eq!(offset(k) % 8, 0, "level {k}");
            if k + 1 < n {
                assert!(
                    offset(k + 1) < offset(k),
                    "level {} before level {k}",
                    k + 1
                );
            }
        }
        assert_eq!(offset(0) as usize + chain.levels[0].data.len(), bytes.len());
    }
}
