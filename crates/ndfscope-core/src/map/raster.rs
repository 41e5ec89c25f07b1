//! Decoding image files into a [`Raster`]: PNG (8 and 16 bit, grey, grey+alpha, RGB,
//! RGBA), JPEG, TGA and OpenEXR (half and float). The format is found from the content,
//! not the extension (TGA, which has no signature, is recognised by its extension). The
//! size is read from the header and checked ([`check_size`]) before any texel buffer is
//! allocated (for OpenEXR, also the memory its channels would take), and the decoders
//! get limits too, as a second line of defence.

use std::io::Cursor;
use std::path::Path;

use rayon::prelude::*;

use super::load::{MAX_SIDE, MAX_TEXELS, check_size};
use crate::error::{Error, Result};

/// Memory the image decoders may allocate: the largest accepted image at 16-bit RGBA,
/// plus room for the decoder's own buffers.
const DECODER_MAX_ALLOC: u64 = MAX_TEXELS * 8 + (256 << 20);

/// Memory the OpenEXR decoder may allocate for the samples of a layer: four float
/// channels of the largest accepted image (1 GiB).
const EXR_MAX_SAMPLE_BYTES: u64 = MAX_TEXELS * 4 * 4;

/// Texel values as read from the file, interleaved, `stride` values per texel.
pub(crate) enum Samples {
    U8(Vec<u8>),
    U16(Vec<u16>),
    F32(Vec<f32>),
}

/// A decoded image before it becomes normals, heights or colours.
pub(crate) struct Raster {
    pub width: usize,
    pub height: usize,
    /// Channels in the file (1 grey, 2 grey+alpha, 3 RGB, 4 RGBA).
    pub channels: u32,
    /// Bits per channel of the file.
    pub bit_depth: u32,
    /// "png", "jpeg", "tga" or "exr".
    pub format: &'static str,
    /// Values per texel in `samples` (equal to `channels`).
    pub stride: usize,
    pub samples: Samples,
}

impl Raster {
    /// Channel `c` of every texel as f32; integers scaled to [0, 1].
    pub(crate) fn channel(&self, c: usize) -> Vec<f32> {
        let s = self.stride;
        match &self.samples {
            Samples::U8(v) => v.par_chunks_exact(s).map(|t| t[c] as f32 / 255.0).collect(),
            Samples::U16(v) => v
                .par_chunks_exact(s)
                .map(|t| t[c] as f32 / 65535.0)
                .collect(),
            Samples::F32(v) => v.par_chunks_exact(s).map(|t| t[c]).collect(),
        }
    }

    pub(crate) fn is_float(&self) -> bool {
        matches!(self.samples, Samples::F32(_))
    }
}

/// Reads the file into memory (one held in [`super::memory`] first), refusing an
/// unreadable one.
pub(crate) fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    if let Some(b) = super::memory::get(path) {
        return Ok(b.to_vec());
    }
    std::fs::read(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })
}

pub(crate) const PNG_SIGNATURE: &[u8] = b"\x89PNG\r\n\x1a\n";
const EXR_MAGIC: &[u8] = &[0x76, 0x2f, 0x31, 0x01];

/// The file's extension, lower case ("" if none).
fn extension(path: &Path) -> String {
    path.extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase()
}

/// Words for content that is no supported image, to help the user see what it is.
fn describe_unknown(bytes: &[u8]) -> String {
    let head = &bytes[..bytes.len().min(4096)];
    let text = match std::str::from_utf8(head) {
        Ok(s) => Some(s),
        // A multi-byte character cut at the end of the sample is still text.
        Err(e) if e.valid_up_to() + 4 >= head.len() && e.error_len().is_none() => {
            std::str::from_utf8(&head[..e.valid_up_to()]).ok()
        }
        Err(_) => None,
    };
    let looks_text = text.is_some_and(|s| {
        s.chars()
            .all(|c| !c.is_control() || c == '\n' || c == '\r' || c == '\t')
    });
    if looks_text {
        "it looks like a text file, not an image (supported: PNG, JPEG, TGA, OpenEXR)".into()
    } else {
        "the content is not a supported image (PNG, JPEG, TGA or OpenEXR)".into()
    }
}

/// Decodes the content of a file into a [`Raster`], checking the size from the header
/// first. `path` names the content in errors and gives the extension (for TGA).
pub(crate) fn read_raster(path: &Path, bytes: &[u8]) -> Result<Raster> {
    if bytes.is_empty() {
        return Err(Error::bad_file(path, "the file is empty"));
    }
    let ext = extension(path);
    if bytes.starts_with(EXR_MAGIC) {
        return read_exr(path, bytes);
    }
    let format = match image::guess_format(bytes) {
        Ok(f @ (image::ImageFormat::Png | image::ImageFormat::Jpeg)) => f,
        Ok(other) => {
            return Err(Error::bad_file(
                path,
                format!(
                    "the file is a {other:?} image, which is not supported \
                     (supported: PNG, JPEG, TGA, OpenEXR)"
                ),
            ));
        }
        // TGA has no signature: trust the extension, the decoder checks the rest.
        Err(_) if ext == "tga" => image::ImageFormat::Tga,
        Err(_) => {
            let mut reason = describe_unknown(bytes);
            if matches!(ext.as_str(), "png" | "jpg" | "jpeg" | "exr") {
                reason = format!(
                    "the name ends in .{ext} but the content is not such an image; {reason}"
                );
            }
            return Err(Error::bad_file(path, reason));
        }
    };
    read_with_image(path, bytes, format)
}

/// Width and height from a PNG's IHDR chunk, read by hand so that a huge size is refused
/// even when the rest of the file is missing.
pub(crate) fn png_header_size(path: &Path, bytes: &[u8]) -> Result<(u64, u64)> {
    if bytes.len() < 24 || &bytes[12..16] != b"IHDR" {
        return Err(Error::bad_file(
            path,
            "truncated or damaged PNG: the IHDR header is missing or cut short",
        ));
    }
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    Ok((w as u64, h as u64))
}

fn read_with_image(path: &Path, bytes: &[u8], format: image::ImageFormat) -> Result<Raster> {
    use image::ImageDecoder;
    let name: &'static str = match format {
        image::ImageFormat::Png => "png",
        image::ImageFormat::Jpeg => "jpeg",
        _ => "tga",
    };
    if bytes.starts_with(PNG_SIGNATURE) {
        let (w, h) = png_header_size(path, bytes)?;
        check_size(path, w, h)?;
    }
    let upper = name.to_ascii_uppercase();
    let decode_err = |e: image::ImageError| {
        Error::bad_file(
            path,
            format!("cannot decode the {upper} image (damaged or cut short?): {e}"),
        )
    };
    let mut limits = image::Limits::default();
    limits.max_alloc = Some(DECODER_MAX_ALLOC);
    let mut reader = image::ImageReader::with_format(Cursor::new(bytes), format);
    reader.limits(limits.clone());
    let mut decoder = reader.into_decoder().map_err(decode_err)?;
    let (w, h) = decoder.dimensions();
    check_size(path, w as u64, h as u64)?;
    limits.max_image_width = Some(MAX_SIDE as u32);
    limits.max_image_height = Some(MAX_SIDE as u32);
    decoder.set_limits(limits).map_err(decode_err)?;
    // 8-bit layouts are decoded straight into a buffer of ours, advised to huge pages
    // (the decoder writes every byte of it); the others through `DynamicImage`.
    let eight_bit = match decoder.color_type() {
        image::ColorType::L8 => Some(1),
        image::ColorType::La8 => Some(2),
        image::ColorType::Rgb8 => Some(3),
        image::ColorType::Rgba8 => Some(4),
        _ => None,
    };
    if let Some(channels) = eight_bit {
        let mut buf = vec![0u8; w as usize * h as usize * channels as usize];
        crate::pyramid::advise_huge_pages(&buf);
        decoder.read_image(&mut buf).map_err(decode_err)?;
        return Ok(Raster {
            width: w as usize,
            height: h as usize,
            channels,
            bit_depth: 8,
            format: name,
            stride: channels as usize,
            samples: Samples::U8(buf),
        });
    }
    let img = image::DynamicImage::from_decoder(decoder).map_err(decode_err)?;
    let (width, height) = (img.width() as usize, img.height() as usize);
    use image::DynamicImage as D;
    let (channels, bit_depth, samples) = match img {
        D::ImageLuma8(b) => (1, 8, Samples::U8(b.into_raw())),
        D::ImageLumaA8(b) => (2, 8, Samples::U8(b.into_raw())),
        D::ImageRgb8(b) => (3, 8, Samples::U8(b.into_raw())),
        D::ImageRgba8(b) => (4, 8, Samples::U8(b.into_raw())),
        D::ImageLuma16(b) => (1, 16, Samples::U16(b.into_raw())),
        D::ImageLumaA16(b) => (2, 16, Samples::U16(b.into_raw())),
        D::ImageRgb16(b) => (3, 16, Samples::U16(b.into_raw())),
        D::ImageRgba16(b) => (4, 16, Samples::U16(b.into_raw())),
        D::ImageRgb32F(b) => (3, 32, Samples::F32(b.into_raw())),
        D::ImageRgba32F(b) => (4, 32, Samples::F32(b.into_raw())),
        other => (4, 32, Samples::F32(other.into_rgba32f().into_raw())),
    };
    Ok(Raster {
        width,
        height,
        channels,
        bit_depth,
        format: name,
        stride: channels as usize,
        samples,
    })
}

/// The last part of an EXR channel name ("normal.R" -> "r"), lower case.
fn exr_base_name(name: &str) -> String {
    name.rsplit('.').next().unwrap_or(name).to_ascii_lowercase()
}

fn read_exr(path: &Path, bytes: &[u8]) -> Result<Raster> {
    use exr::prelude::{FlatSamples, ReadChannels, ReadLayers, Vec2, read};
    let exr_err = |e: exr::error::Error| {
        Error::bad_file(
            path,
            format!("cannot decode the OpenEXR image (damaged or cut short?): {e}"),
        )
    };
    let meta =
        exr::meta::MetaData::read_from_buffered(Cursor::new(bytes), false).map_err(exr_err)?;
    if meta.headers.is_empty() {
        return Err(Error::bad_file(path, "the OpenEXR file has no layers"));
    }
    for header in meta.headers.iter() {
        let (w, h) = (
            header.layer_size.width() as u64,
            header.layer_size.height() as u64,
        );
        check_size(path, w, h)?;
        // The decoder allocates every channel at full size before it reads a block, so
        // the header alone decides the memory: refuse what the largest accepted RGBA
        // float image would not need.
        let channels = header.channels.list.len() as u64;
        let bytes: u64 = header
            .channels
            .list
            .iter()
            .map(|c| w * h * c.sample_type.bytes_per_sample() as u64)
            .sum();
        if bytes > EXR_MAX_SAMPLE_BYTES {
            return Err(Error::bad_file(
                path,
                format!(
                    "the OpenEXR image has {channels} channels of {w}x{h} texels, {:.1} GiB of \
                     samples, more than the limit of {} GiB",
                    bytes as f64 / (1u64 << 30) as f64,
                    EXR_MAX_SAMPLE_BYTES >> 30
                ),
            ));
        }
    }
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_buffered(Cursor::new(bytes))
        .map_err(exr_err)?;
    let layer = image.layer_data;
    let (width, height) = (layer.size.width(), layer.size.height());
    let list = &layer.channel_data.list;
    if list.is_empty() {
        return Err(Error::bad_file(path, "the OpenEXR layer has no channels"));
    }
    let names: Vec<String> = list
        .iter()
        .map(|c| exr_base_name(&c.name.to_string()))
        .collect();
    let find = |wanted: &[&str]| {
        wanted
            .iter()
            .find_map(|w| names.iter().position(|n| n == w))
    };
    // Channels are stored alphabetically; put them back in R, G, B, A order.
    let mut order: Vec<usize> = Vec::new();
    if let (Some(r), Some(g)) = (find(&["r", "x"]), find(&["g", "y"])) {
        order.push(r);
        order.push(g);
        if let Some(b) = find(&["b", "z"]) {
            order.push(b);
            if let Some(a) = find(&["a"]) {
                order.push(a);
            }
        }
    } else {
        // One channel (a height map): luminance, red, or else the first listed.
        order.push(find(&["y", "r", "l", "h", "height", "z"]).unwrap_or(0));
    }
    let mut bit_depth = 16;
    let mut planes: Vec<Vec<f32>> = Vec::with_capacity(order.len());
    for &i in &order {
        let ch = &list[i];
        if ch.sampling != Vec2(1, 1) {
            return Err(Error::bad_file(
                path,
                format!(
                    "the OpenEXR channel {} is subsampled, which is not supported",
                    ch.name
                ),
            ));
        }
        planes.push(match &ch.sample_data {
            FlatSamples::F16(v) => v.par_iter().map(|h| h.to_f32()).collect(),
            FlatSamples::F32(v) => {
                bit_depth = 32;
                v.clone()
            }
            FlatSamples::U32(_) => {
                return Err(Error::bad_file(
                    path,
                    format!(
                        "the OpenEXR channel {} holds unsigned integers, not float data",
                        ch.name
                    ),
                ));
            }
        });
    }
    let channels = planes.len() as u32;
    let n = width * height;
    let stride = planes.len();
    // Two channels (x and y only) stay two: z is reconstructed once the encoding is known.
    let mut data = vec![0.0f32; n * stride];
    data.par_chunks_exact_mut(stride)
        .enumerate()
        .for_each(|(i, t)| {
            for (c, p) in planes.iter().enumerate() {
                t[c] = p[i];
            }
        });
    Ok(Raster {
        width,
        height,
        channels,
        bit_depth,
        format: "exr",
        stride,
        samples: Samples::F32(data),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_content_is_described() {
        assert!(describe_unknown(b"hello world\n").contains("text"));
        assert!(describe_unknown("caf\u{e9}".as_bytes()).contains("text"));
        assert!(!describe_unknown(&[0, 1, 2, 255, 254, 0]).contains("text"));
    }

    #[test]
    fn exr_channel_names() {
        assert_eq!(exr_base_name("normal.R"), "r");
        assert_eq!(exr_base_name("G"), "g");
    }
}
