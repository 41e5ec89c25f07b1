//! DDS files of a mip chain, through the `ddsfile` crate: a DX10 header with the DXGI
//! format, every level in the file, level 0 first. DXGI has no 3-channel 8/16-bit
//! formats, so RGB chains are refused here (write RGBA, or RG for normals whose z the
//! shader reconstructs).

use super::{Format, MipChain};
use ddsfile::{AlphaMode, D3D10ResourceDimension, Dds, DxgiFormat, NewDxgiParams};

/// The DXGI format of a chain format, if DDS has one.
pub fn dxgi_format(f: Format) -> Option<DxgiFormat> {
    Some(match f {
        Format::R8 => DxgiFormat::R8_UNorm,
        Format::Rg8 => DxgiFormat::R8G8_UNorm,
        Format::Rgba8 => DxgiFormat::R8G8B8A8_UNorm,
        Format::R16 => DxgiFormat::R16_UNorm,
        Format::Rg16 => DxgiFormat::R16G16_UNorm,
        Format::Rgba16 => DxgiFormat::R16G16B16A16_UNorm,
        Format::R16f => DxgiFormat::R16_Float,
        Format::Rg16f => DxgiFormat::R16G16_Float,
        Format::Rgba16f => DxgiFormat::R16G16B16A16_Float,
        Format::Bc4 => DxgiFormat::BC4_UNorm,
        Format::Bc5 => DxgiFormat::BC5_UNorm,
        Format::Rgb8 | Format::Rgb16 => return None,
    })
}

/// The file's bytes. The chain must be valid ([`MipChain::validate`]).
pub fn to_bytes(chain: &MipChain) -> Result<Vec<u8>, String> {
    chain.validate()?;
    let format = dxgi_format(chain.format).ok_or_else(|| {
        format!(
            "DDS has no {}-channel format of this depth: write RGBA or RG",
            chain.format.channels()
        )
    })?;
    let l0 = &chain.levels[0];
    let mut dds = Dds::new_dxgi(NewDxgiParams {
        height: l0.height as u32,
        width: l0.width as u32,
        depth: None,
        format,
        mipmap_levels: Some(chain.levels.len() as u32),
        array_layers: None,
        caps2: None,
        is_cubemap: false,
        resource_dimension: D3D10ResourceDimension::Texture2D,
        alpha_mode: AlphaMode::Unknown,
    })
    .map_err(|e| format!("DDS: {e}"))?;
    let data: Vec<u8> = chain
        .levels
        .iter()
        .flat_map(|l| l.data.iter().copied())
        .collect();
    if data.len() != dds.data.len() {
        return Err(format!(
            "DDS expects {} bytes of levels, the chain has {}",
            dds.data.len(),
            data.len()
        ));
    }
    dds.data = data;
    let mut out = Vec::new();
    dds.write(&mut out).map_err(|e| format!("DDS: {e}"))?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::super::tests::ramp_chain;
    use super::*;

    /// Written and read back by `ddsfile`: format, size, level count and the bytes of
    /// every level in order.
    #[test]
    fn files_read_back_with_ddsfile() {
        for f in [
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
        ] {
            let chain = ramp_chain(f, 37, 10);
            let bytes = to_bytes(&chain).unwrap();
            let d = Dds::read(&bytes[..]).unwrap();
            assert_eq!(d.get_dxgi_format(), dxgi_format(f), "{f:?}");
            assert_eq!((d.get_width(), d.get_height()), (37, 10));
            assert_eq!(d.get_num_mipmap_levels() as usize, chain.levels.len());
            let want: Vec<u8> = chain.levels.iter().flat_map(|l| l.data.clone()).collect();
            assert_eq!(d.get_data(0).unwrap(), &want[..], "{f:?}");
        }
        let err = to_bytes(&ramp_chain(Format::Rgb8, 4, 4)).unwrap_err();
        assert!(err.contains("RGBA"), "{err}");
    }
}
