//! DDS files of a mip chain: a 128-byte header in the legacy (Direct3D 9) form, every
//! level in the file, level 0 first. DDS has no 3-channel 8/16-bit formats that readers
//! agree on, so RGB chains are refused here (write RGBA, or RG for normals whose z the
//! shader reconstructs).
//!
//! The header is written here, field by field, as Microsoft's DDS_HEADER and
//! DDS_PIXELFORMAT pages give it: flags DDSD_CAPS | HEIGHT | WIDTH | PIXELFORMAT, with
//! DDSD_PITCH and the row pitch (width x bytes per texel) for uncompressed formats or
//! DDSD_LINEARSIZE and the bytes of level 0 for BC4/BC5, and DDSD_MIPMAPCOUNT with caps
//! DDSCAPS_COMPLEX | DDSCAPS_MIPMAP when there is more than one level (DDSCAPS_TEXTURE
//! always). Each format has the legacy pixel format that DirectXTex's texconv writes
//! without `-dx10` (and that DirectXTex, `ddsfile`, Bevy, Godot and the engines' importers
//! map back to the same DXGI format), except BC4/BC5, which take the older FourCCs "ATI1"
//! and "ATI2" rather than texconv's "BC4U"/"BC5U", since more readers know them:
//!
//! | chain  | pixel format (flags, bits, masks R G B A, or FourCC) | DXGI equivalent      |
//! |--------|------------------------------------------------------|----------------------|
//! | R8     | LUMINANCE, 8, ff                (D3DFMT_L8)          | R8_UNORM             |
//! | RG8    | LUMINANCE + ALPHAPIXELS, 16, ff, A ff00 (A8L8)       | R8G8_UNORM           |
//! | RGBA8  | RGB + ALPHAPIXELS, 32, ff ff00 ff0000 ff000000       | R8G8B8A8_UNORM       |
//! | R16    | LUMINANCE, 16, ffff             (D3DFMT_L16)         | R16_UNORM            |
//! | RG16   | RGB, 32, ffff ffff0000          (D3DFMT_G16R16)      | R16G16_UNORM         |
//! | RGBA16 | FOURCC 36                       (D3DFMT_A16B16G16R16)| R16G16B16A16_UNORM   |
//! | R16F, RG16F, RGBA16F | FOURCC 111, 112, 113 (D3DFMT_R16F ...) | R16.. _FLOAT         |
//! | BC4    | FOURCC "ATI1"                                        | BC4_UNORM            |
//! | BC5    | FOURCC "ATI2"                                        | BC5_UNORM            |
//!
//! Why legacy and not a DX10 header: measured with the readers users have (tests/readers.rs,
//! docs/engine-export.md), Debian 12's Pillow (9.4) reads DX10 files only for
//! R8G8B8A8 and BC5, and NVIDIA Texture Tools 2.0.8's `nvdecompress` decodes every DX10
//! file as zeros; in the legacy form Pillow reads every 8-bit and BC export and
//! nvdecompress RGBA8, RG16 and BC4/BC5. (An earlier version wrote DX10 files through
//! `ddsfile`, whose legacy pixel format for uncompressed DXGI formats, flags DDPF_FOURCC |
//! DDPF_RGB with zero masks, read as black in both.)

use super::{Format, MipChain};

/// The header's size: "DDS " and DDS_HEADER.
pub const HEADER_BYTES: usize = 4 + 124;

const DDSD_CAPS: u32 = 0x1;
const DDSD_HEIGHT: u32 = 0x2;
const DDSD_WIDTH: u32 = 0x4;
const DDSD_PITCH: u32 = 0x8;
const DDSD_PIXELFORMAT: u32 = 0x1000;
const DDSD_MIPMAPCOUNT: u32 = 0x20000;
const DDSD_LINEARSIZE: u32 = 0x80000;
const DDPF_ALPHAPIXELS: u32 = 0x1;
const DDPF_FOURCC: u32 = 0x4;
const DDPF_RGB: u32 = 0x40;
const DDPF_LUMINANCE: u32 = 0x20000;
const DDSCAPS_COMPLEX: u32 = 0x8;
const DDSCAPS_TEXTURE: u32 = 0x1000;
const DDSCAPS_MIPMAP: u32 = 0x400000;

/// DDS_PIXELFORMAT's fields after its size: flags, FourCC, bit count, R, G, B, A masks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PixelFormat {
    pub flags: u32,
    pub fourcc: u32,
    pub bits: u32,
    pub masks: [u32; 4],
}

const fn fourcc(code: u32) -> PixelFormat {
    PixelFormat {
        flags: DDPF_FOURCC,
        fourcc: code,
        bits: 0,
        masks: [0; 4],
    }
}

const fn masked(flags: u32, bits: u32, masks: [u32; 4]) -> PixelFormat {
    PixelFormat {
        flags,
        fourcc: 0,
        bits,
        masks,
    }
}

/// The legacy pixel format of a chain format (the table above), if DDS has one.
pub fn pixel_format(f: Format) -> Option<PixelFormat> {
    Some(match f {
        Format::R8 => masked(DDPF_LUMINANCE, 8, [0xff, 0, 0, 0]),
        Format::Rg8 => masked(DDPF_LUMINANCE | DDPF_ALPHAPIXELS, 16, [0xff, 0, 0, 0xff00]),
        Format::Rgba8 => masked(
            DDPF_RGB | DDPF_ALPHAPIXELS,
            32,
            [0xff, 0xff00, 0xff_0000, 0xff00_0000],
        ),
        Format::R16 => masked(DDPF_LUMINANCE, 16, [0xffff, 0, 0, 0]),
        Format::Rg16 => masked(DDPF_RGB, 32, [0xffff, 0xffff_0000, 0, 0]),
        Format::Rgba16 => fourcc(36),
        Format::R16f => fourcc(111),
        Format::Rg16f => fourcc(112),
        Format::Rgba16f => fourcc(113),
        Format::Bc4 => fourcc(u32::from_le_bytes(*b"ATI1")),
        Format::Bc5 => fourcc(u32::from_le_bytes(*b"ATI2")),
        Format::Rgb8 | Format::Rgb16 => return None,
    })
}

/// The header's 32 words ("DDS " first) for `chain` in pixel format `pf`.
fn header_words(chain: &MipChain, pf: PixelFormat) -> [u32; 32] {
    let l0 = &chain.levels[0];
    let levels = chain.levels.len() as u32;
    let many = levels > 1;
    let (size_flag, pitch) = if chain.format.is_block() {
        (
            DDSD_LINEARSIZE,
            chain.format.level_bytes(l0.width, l0.height),
        )
    } else {
        (DDSD_PITCH, l0.width * chain.format.block_bytes())
    };
    let mut w = [0u32; 32];
    w[0] = u32::from_le_bytes(*b"DDS ");
    w[1] = 124;
    w[2] = DDSD_CAPS
        | DDSD_HEIGHT
        | DDSD_WIDTH
        | DDSD_PIXELFORMAT
        | size_flag
        | if many { DDSD_MIPMAPCOUNT } else { 0 };
    w[3] = l0.height as u32;
    w[4] = l0.width as u32;
    w[5] = pitch as u32;
    w[6] = 0; // depth
    w[7] = levels;
    // 8..19: dwReserved1, zero.
    w[19] = 32;
    w[20] = pf.flags;
    w[21] = pf.fourcc;
    w[22] = pf.bits;
    w[23..27].copy_from_slice(&pf.masks);
    w[27] = DDSCAPS_TEXTURE
        | if many {
            DDSCAPS_COMPLEX | DDSCAPS_MIPMAP
        } else {
            0
        };
    // 28..32: caps 2 to 4 and dwReserved2, zero.
    w
}

/// The file's bytes. The chain must be valid ([`MipChain::validate`]).
pub fn to_bytes(chain: &MipChain) -> Result<Vec<u8>, String> {
    chain.validate()?;
    let pf = pixel_format(chain.format).ok_or_else(|| {
        format!(
            "DDS has no {}-channel format of this depth: write RGBA or RG",
            chain.format.channels()
        )
    })?;
    let data: usize = chain.levels.iter().map(|l| l.data.len()).sum();
    let mut out = Vec::with_capacity(HEADER_BYTES + data);
    for w in header_words(chain, pf) {
        out.extend_from_slice(&w.to_le_bytes());
    }
    for l in &chain.levels {
        out.extend_from_slice(&l.data);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::super::tests::ramp_chain;
    use super::*;
    use ddsfile::{D3DFormat, DataFormat, Dds, DxgiFormat};

    const ALL: [Format; 11] = [
        Format::R8,
        Format::Rg8,
        Format::Rgba8,
        Format::R16,
        Format::Rg16,
        Format::Rgba16,
        Format::R16f,
        Format::Rg16f,
        Format::Rgba16f,
        Format::Bc4,
        Format::Bc5,
    ];

    /// Written here, read back by `ddsfile` (another reader's parse of the header): size,
    /// level count and the bytes of every level in order, BC4/BC5 identified (ddsfile maps
    /// ATI1/ATI2 to DXGI), and each pixel format's bit count, masks or FourCC equal to
    /// those ddsfile declares for the D3D format of the module's table. (ddsfile's own
    /// identification of a read file, `get_d3d_format`, finds only A8B8G8R8 and the
    /// FourCC formats: it reads no masks for luminance formats and a zero B mask where
    /// it expects none, so L8, A8L8, L16 and G16R16 come back None.)
    #[test]
    fn files_read_back_with_ddsfile() {
        for f in ALL {
            let chain = ramp_chain(f, 37, 10);
            let bytes = to_bytes(&chain).unwrap();
            let d = Dds::read(&bytes[..]).unwrap();
            assert!(d.header10.is_none(), "{f:?}: no DX10 header");
            let pf = pixel_format(f).unwrap();
            let d3d = match f {
                Format::R8 => Some(D3DFormat::L8),
                Format::Rg8 => Some(D3DFormat::A8L8),
                Format::Rgba8 => Some(D3DFormat::A8B8G8R8),
                Format::R16 => Some(D3DFormat::L16),
                Format::Rg16 => Some(D3DFormat::G16R16),
                Format::Rgba16 => Some(D3DFormat::A16B16G16R16),
                Format::R16f => Some(D3DFormat::R16F),
                Format::Rg16f => Some(D3DFormat::G16R16F),
                Format::Rgba16f => Some(D3DFormat::A16B16G16R16F),
                _ => None,
            };
            match d3d {
                None => {
                    let want = if f == Format::Bc4 {
                        DxgiFormat::BC4_UNorm
                    } else {
                        DxgiFormat::BC5_UNorm
                    };
                    assert_eq!(d.get_dxgi_format(), Some(want), "{f:?}");
                }
                Some(d3d) => {
                    if let Some(cc) = d3d.get_fourcc() {
                        assert_eq!((pf.flags, pf.fourcc), (DDPF_FOURCC, cc.0), "{f:?}");
                    } else {
                        assert_eq!(Some(pf.bits), d3d.get_bits_per_pixel().map(u32::from));
                        let m = [
                            d3d.r_bit_mask(),
                            d3d.g_bit_mask(),
                            d3d.b_bit_mask(),
                            d3d.a_bit_mask(),
                        ]
                        .map(|m| m.unwrap_or(0));
                        assert_eq!(pf.masks, m, "{f:?}");
                    }
                    if matches!(f, Format::Rgba8 | Format::Rgba16 | Format::R16f) {
                        assert_eq!(d.get_d3d_format(), Some(d3d), "{f:?}");
                    }
                }
            }
            assert_eq!((d.get_width(), d.get_height()), (37, 10));
            assert_eq!(d.get_num_mipmap_levels() as usize, chain.levels.len());
            let want: Vec<u8> = chain.levels.iter().flat_map(|l| l.data.clone()).collect();
            assert_eq!(d.data, want, "{f:?}");
        }
        let err = to_bytes(&ramp_chain(Format::Rgb8, 4, 4)).unwrap_err();
        assert!(err.contains("RGBA"), "{err}");
    }

    /// The header's words as written, for three chains: RGBA8 37x10 (6 levels), BC5
    /// 37x10, and R16 1x1 (one level: no DDSD_MIPMAPCOUNT, DDSCAPS_TEXTURE alone).
    /// Values from Microsoft's DDS pages: flags 0x1007 | PITCH 0x8 or LINEARSIZE 0x80000
    /// | MIPMAPCOUNT 0x20000; caps TEXTURE 0x1000 | COMPLEX 0x8 | MIPMAP 0x400000; the
    /// pixel formats of the table in the module notes.
    #[test]
    fn headers_are_microsofts() {
        let ati2 = u32::from_le_bytes(*b"ATI2");
        for (f, w, h, flags, pitch, levels, caps, pf) in [
            (
                Format::Rgba8,
                37,
                10,
                0x2100f,
                37 * 4,
                6,
                0x401008,
                [0x41, 0, 32, 0xff, 0xff00, 0xff0000, 0xff000000],
            ),
            (
                Format::Bc5,
                37,
                10,
                0xa1007,
                10 * 3 * 16,
                6,
                0x401008,
                [0x4, ati2, 0, 0, 0, 0, 0],
            ),
            (
                Format::R16,
                1,
                1,
                0x100f,
                2,
                1,
                0x1000,
                [0x20000, 0, 16, 0xffff, 0, 0, 0],
            ),
        ] {
            let chain = ramp_chain(f, w, h);
            let bytes = to_bytes(&chain).unwrap();
            let u: Vec<u32> = bytes[..HEADER_BYTES]
                .chunks_exact(4)
                .map(|b| u32::from_le_bytes(b.try_into().unwrap()))
                .collect();
            assert_eq!(&bytes[..4], b"DDS ");
            assert_eq!(u[1..8], [124, flags, h as u32, w as u32, pitch, 0, levels]);
            assert!(u[8..19].iter().all(|&x| x == 0), "{f:?}: reserved");
            assert_eq!(u[19], 32);
            assert_eq!(u[20..27], pf, "{f:?}");
            assert_eq!(u[27..32], [caps, 0, 0, 0, 0], "{f:?}");
            let data: usize = chain.levels.iter().map(|l| l.data.len()).sum();
            assert_eq!(bytes.len(), HEADER_BYTES + data);
        }
    }
}
