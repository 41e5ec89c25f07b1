//! Writing the engine pair ([`crate::export::engine_chain`]) to files: one DDS or KTX2 file per
//! chain, or one PNG per level, named from a base path.
//!
//! | container | normals (rgba; rg)                          | roughness; --orm: ORM      |
//! |-----------|---------------------------------------------|----------------------------|
//! | ktx2 8    | RGBA8 (A = 1); RG8                          | R8; RGBA8 (A = 1)          |
//! | ktx2 16   | RGBA16F (A = 1); RG16F                      | R16F; RGBA16F (A = 1)      |
//! | dds 8/16  | RGBA 8/16 (A = 1); RG 8/16                  | R 8/16; RGBA 8/16 (A = 1)  |
//! | png 8/16  | RGB 8/16 per level; refused                 | grey 8/16; RGB 8/16        |
//! | --bc      | BC5 (x, y) in DDS and KTX2                  | BC4 (no ORM)               |
//!
//! KTX2 holds only formats that three.js's KTX2Loader and wgpu (so Bevy) sample: 8-bit
//! UNORM with 1, 2 or 4 channels, and 16 bits as half floats (three.js reads 16-bit
//! UNORM only as RGBA, wgpu only behind a native feature), never 3 channels. Half
//! floats hold the same values as the UNORM formats (normals (v + 1) / 2, roughness p'),
//! rounded to the nearest f16: an error of at most 2^-12 (2.4e-4) in [0, 1], against
//! 2^-17 for 16-bit UNORM and 2^-9 for 8-bit. DXGI has no 3-channel 8/16-bit formats
//! either, hence RGBA in DDS (16-bit DDS stays UNORM, which DXGI samples as such).
//! PNG has no two-channel colour layout (grey + alpha is no RG to an importer), so `rg`
//! is refused there; a PNG normal map is RGB, as importers expect. Files are
//! `<base>_normal.<ext>` and `<base>_roughness.<ext>` (`<base>_orm.<ext>` with ORM);
//! PNG levels are `<base>_normal_<k>.png`, `<base>_roughness_<k>.png`. The base is the
//! given path less its extension when that extension is the container's. Every file is
//! written atomically and none may be an input.

use crate::error::{Error, Result};
use crate::export::engine_chain::{
    ChainRule, EngineLevel, RoughnessInput, engine_levels, normal_chain, roughness_chain,
};
use crate::export::texture::{Format, MipChain, dds, ktx2};
use crate::export::{refuse_overwrite, write_atomic};
use crate::map::NormalMap;
use std::path::{Path, PathBuf};

/// The files' container.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Container {
    Dds,
    Ktx2,
    Png,
}

impl Container {
    pub const ALL: [Container; 3] = [Container::Dds, Container::Ktx2, Container::Png];

    pub fn id(self) -> &'static str {
        match self {
            Container::Dds => "dds",
            Container::Ktx2 => "ktx2",
            Container::Png => "png",
        }
    }

    pub fn from_id(id: &str) -> Option<Container> {
        Self::ALL.into_iter().find(|c| c.id() == id)
    }
}

/// The channels of uncompressed normals.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum NormalChannels {
    /// x, y, z and alpha 1 (PNG: x, y, z).
    #[default]
    Rgba,
    /// x and y only; the shader rebuilds z = sqrt(1 - x^2 - y^2), as for BC5.
    Rg,
}

impl NormalChannels {
    pub const ALL: [NormalChannels; 2] = [NormalChannels::Rgba, NormalChannels::Rg];

    pub fn id(self) -> &'static str {
        match self {
            NormalChannels::Rgba => "rgba",
            NormalChannels::Rg => "rg",
        }
    }

    pub fn from_id(id: &str) -> Option<NormalChannels> {
        Self::ALL.into_iter().find(|c| c.id() == id)
    }
}

/// What to export.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EngineExport {
    pub rule: ChainRule,
    pub container: Container,
    /// 8 or 16.
    pub bits: u32,
    /// BC5 normals and BC4 roughness (DDS and KTX2, 8-bit).
    pub bc: bool,
    /// Roughness in glTF's ORM green channel.
    pub orm: bool,
    /// Write normals in the DirectX convention (-y).
    pub flip_y: bool,
    /// The channels of uncompressed normals (`bc` writes BC5, x and y, either way).
    pub normal_channels: NormalChannels,
}

impl EngineExport {
    /// An error naming the conflict, if the choices do not go together.
    pub fn check(&self) -> Result<()> {
        if self.bits != 8 && self.bits != 16 {
            return Err(Error::invalid(format!("--bits {}: 8 or 16", self.bits)));
        }
        if self.bc {
            if self.container == Container::Png {
                return Err(Error::invalid(
                    "--bc: PNG holds no block-compressed data; use dds or ktx2",
                ));
            }
            if self.bits != 8 {
                return Err(Error::invalid(
                    "--bc: BC4 and BC5 are 8-bit; leave out --bits 16",
                ));
            }
            if self.orm {
                return Err(Error::invalid(
                    "--bc with --orm: ORM has three channels and BC4 holds one; leave out one",
                ));
            }
        }
        if self.normal_channels == NormalChannels::Rg && self.container == Container::Png {
            return Err(Error::invalid(
                "--normal-channels rg: PNG has no two-channel colour layout; use dds or ktx2, \
                 or rgba (a PNG normal map is RGB)",
            ));
        }
        Ok(())
    }

    /// The texel format of `channels` channels in this export's container and depth:
    /// half floats for 16-bit KTX2, unsigned-normalised integers otherwise.
    fn plain_format(&self, channels: usize) -> Format {
        let f = if self.container == Container::Ktx2 && self.bits == 16 {
            Format::half(channels)
        } else {
            Format::unorm(channels, self.bits)
        };
        f.expect("1, 2 or 4 channels (3 in PNG) of 8 or 16 bits")
    }

    /// The normal chain's format (see the module notes).
    pub fn normal_format(&self) -> Format {
        if self.bc {
            return Format::Bc5;
        }
        let channels = match (self.normal_channels, self.container) {
            (NormalChannels::Rg, _) => 2,
            (NormalChannels::Rgba, Container::Png) => 3,
            (NormalChannels::Rgba, _) => 4,
        };
        self.plain_format(channels)
    }

    /// The roughness (or ORM) chain's format (see the module notes).
    pub fn roughness_format(&self) -> Format {
        match (self.orm, self.container) {
            (false, _) if self.bc => Format::Bc4,
            (false, _) => self.plain_format(1),
            (true, Container::Png) => self.plain_format(3),
            (true, _) => self.plain_format(4),
        }
    }

    /// The files this export writes for `base` (see the module notes), normals first.
    pub fn outputs(&self, base: &Path, levels: usize) -> Vec<PathBuf> {
        let ext = self.container.id();
        let stem = match base.extension().and_then(|e| e.to_str()) {
            Some(e) if e.eq_ignore_ascii_case(ext) => base.with_extension(""),
            _ => base.to_path_buf(),
        };
        let name = |part: &str, k: Option<usize>| {
            let mut s = stem.as_os_str().to_owned();
            s.push(format!("_{part}"));
            if let Some(k) = k {
                s.push(format!("_{k}"));
            }
            s.push(format!(".{ext}"));
            PathBuf::from(s)
        };
        let rough = if self.orm { "orm" } else { "roughness" };
        match self.container {
            Container::Png => (0..levels)
                .map(|k| name("normal", Some(k)))
                .chain((0..levels).map(|k| name(rough, Some(k))))
                .collect(),
            _ => vec![name("normal", None), name(rough, None)],
        }
    }

    /// The two chains of `levels`.
    pub fn chains(&self, levels: &[EngineLevel]) -> (MipChain, MipChain) {
        (
            normal_chain(levels, self.normal_format(), self.flip_y),
            roughness_chain(levels, self.roughness_format()),
        )
    }
}

/// Build and write the pair: returns the files written. `progress(f)` gets the fraction
/// done. Nothing is written when a choice conflicts or an output is an input (or `base`
/// itself is one).
pub fn write_engine_export(
    map: &NormalMap,
    roughness: RoughnessInput<'_>,
    export: &EngineExport,
    base: &Path,
    inputs: &[PathBuf],
    progress: &(dyn Fn(f32) + Sync),
) -> Result<Vec<PathBuf>> {
    export.check()?;
    let n = crate::pyramid::level_count(map.width, map.height);
    let outputs = export.outputs(base, n);
    refuse_overwrite(base, inputs)?;
    for o in &outputs {
        refuse_overwrite(o, inputs)?;
    }
    progress(0.0);
    let levels = engine_levels(map, roughness, export.rule, &|f| progress(0.4 * f))?;
    progress(0.4);
    let (normals, rough) = export.chains(&levels);
    progress(0.7);
    match export.container {
        Container::Png => {
            let chains = [&normals, &rough];
            for (i, path) in outputs.iter().enumerate() {
                let chain = chains[i / n];
                write_png_level(path, chain.format, &chain.levels[i % n])?;
            }
        }
        c => {
            for (path, chain) in outputs.iter().zip([&normals, &rough]) {
                let bytes = if c == Container::Dds {
                    dds::to_bytes(chain)
                } else {
                    ktx2::to_bytes(chain, concat!("ndfscope ", env!("CARGO_PKG_VERSION")))
                }
                .map_err(|e| Error::bad_file(path, e))?;
                write_atomic(path, |f| {
                    use std::io::Write;
                    f.write_all(&bytes).map_err(|e| Error::Write {
                        path: path.clone(),
                        source: e,
                    })
                })?;
            }
        }
    }
    progress(1.0);
    Ok(outputs)
}

/// One uncompressed level as a PNG: grey, or RGB, 8 or 16 bits.
fn write_png_level(
    path: &Path,
    format: Format,
    level: &crate::export::texture::Level,
) -> Result<()> {
    use image::ExtendedColorType as T;
    let color = match format {
        Format::R8 => T::L8,
        Format::Rgb8 => T::Rgb8,
        Format::R16 => T::L16,
        Format::Rgb16 => T::Rgb16,
        f => {
            return Err(Error::invalid(format!("{f:?} is not written as PNG")));
        }
    };
    // The chain holds 16-bit values little-endian; the encoder takes them in the
    // machine's order.
    let bytes: Vec<u8> = if format.channel_bytes() == 2 {
        level
            .data
            .chunks_exact(2)
            .flat_map(|b| u16::from_le_bytes([b[0], b[1]]).to_ne_bytes())
            .collect()
    } else {
        level.data.clone()
    };
    write_atomic(path, |f| {
        use image::ImageEncoder;
        image::codecs::png::PngEncoder::new(std::io::BufWriter::new(f))
            .write_image(&bytes, level.width as u32, level.height as u32, color)
            .map_err(|e| Error::bad_file(path, format!("cannot encode PNG: {e}")))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn export(container: Container, bits: u32, rg: bool, orm: bool) -> EngineExport {
        EngineExport {
            rule: ChainRule::None,
            container,
            bits,
            bc: false,
            orm,
            flip_y: false,
            normal_channels: if rg {
                NormalChannels::Rg
            } else {
                NormalChannels::Rgba
            },
        }
    }

    /// The module's table: KTX2 never 3 channels and 16 bits as half floats, DDS RGBA or
    /// RG, PNG RGB; `rg` refused for PNG; BC5/BC4 whatever the channels.
    #[test]
    fn formats_follow_the_table() {
        use Container::*;
        use Format as F;
        let cases = [
            (Ktx2, 8, false, false, F::Rgba8, F::R8),
            (Ktx2, 8, true, true, F::Rg8, F::Rgba8),
            (Ktx2, 16, false, true, F::Rgba16f, F::Rgba16f),
            (Ktx2, 16, true, false, F::Rg16f, F::R16f),
            (Dds, 8, false, true, F::Rgba8, F::Rgba8),
            (Dds, 16, true, false, F::Rg16, F::R16),
            (Dds, 16, false, true, F::Rgba16, F::Rgba16),
            (Png, 8, false, true, F::Rgb8, F::Rgb8),
            (Png, 16, false, false, F::Rgb16, F::R16),
        ];
        for (c, bits, rg, orm, n, r) in cases {
            let e = export(c, bits, rg, orm);
            e.check().unwrap();
            assert_eq!((e.normal_format(), e.roughness_format()), (n, r), "{e:?}");
        }
        let e = export(Png, 8, true, false).check().unwrap_err().to_string();
        assert!(
            e.contains("--normal-channels rg") && e.contains("PNG"),
            "{e}"
        );
        for (c, rg) in [(Ktx2, false), (Dds, true)] {
            let e = EngineExport {
                bc: true,
                ..export(c, 8, rg, false)
            };
            e.check().unwrap();
            assert_eq!((e.normal_format(), e.roughness_format()), (F::Bc5, F::Bc4));
        }
        assert_eq!(NormalChannels::from_id("rg"), Some(NormalChannels::Rg));
        assert_eq!(NormalChannels::from_id("rgb"), None);
    }
}
