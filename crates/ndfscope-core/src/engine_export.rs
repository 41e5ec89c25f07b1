//! Writing the engine pair ([`crate::engine_chain`]) to files: one DDS or KTX2 file per
//! chain, or one PNG per level, named from a base path.
//!
//! | container | normals                           | roughness (--orm: ORM)          |
//! |-----------|-----------------------------------|---------------------------------|
//! | ktx2      | RGB 8/16, BC5 (RG) with bc        | R 8/16, BC4 with bc; ORM RGB    |
//! | dds       | RGBA 8/16 (A = 1), BC5 with bc    | R 8/16, BC4 with bc; ORM RGBA   |
//! | png       | RGB 8/16 per level                | grey 8/16 per level; ORM RGB    |
//!
//! DXGI has no 3-channel 8/16-bit formats, hence RGBA in DDS. Files are
//! `<base>_normal.<ext>` and `<base>_roughness.<ext>` (`<base>_orm.<ext>` with ORM);
//! PNG levels are `<base>_normal_<k>.png`, `<base>_roughness_<k>.png`. The base is the
//! given path less its extension when that extension is the container's. Every file is
//! written atomically and none may be an input.

use crate::engine_chain::{
    ChainRule, EngineLevel, NormalLayout, RoughnessInput, RoughnessLayout, engine_levels,
    normal_chain, roughness_chain,
};
use crate::error::{Error, Result};
use crate::export::{refuse_overwrite, write_atomic};
use crate::map::NormalMap;
use crate::texture::{Format, MipChain, dds, ktx2};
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
        Ok(())
    }

    fn normal_layout(&self) -> NormalLayout {
        match (self.bc, self.container) {
            (true, _) => NormalLayout::Rg,
            (false, Container::Dds) => NormalLayout::Rgba,
            (false, _) => NormalLayout::Rgb,
        }
    }

    fn roughness_layout(&self) -> RoughnessLayout {
        match (self.orm, self.container) {
            (false, _) => RoughnessLayout::R,
            (true, Container::Dds) => RoughnessLayout::Orma,
            (true, _) => RoughnessLayout::Orm,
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
            normal_chain(
                levels,
                self.normal_layout(),
                self.bits,
                self.bc,
                self.flip_y,
            ),
            roughness_chain(levels, self.roughness_layout(), self.bits, self.bc),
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
fn write_png_level(path: &Path, format: Format, level: &crate::texture::Level) -> Result<()> {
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
