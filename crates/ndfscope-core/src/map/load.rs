//! Reading normal maps, height maps and colour maps from files.
//!
//! PNG (8 and 16 bit, grey, grey+alpha, RGB, RGBA), JPEG, TGA and OpenEXR (half and
//! float). The format is found from the content, not the extension (TGA, which has no
//! signature, is recognised by its extension). The image size is read from the header
//! and checked against [`MAX_SIDE`] and [`MAX_TEXELS`] (for OpenEXR, also the memory
//! its channels would take) before any texel buffer is allocated, and the decoders get
//! limits too, as a second line of defence.
//!
//! Normal maps are linear data: 8/16-bit texels decode as n = normalize(2c - 1), never
//! through sRGB. Float maps are signed or encoded (MATH.md's rule, or the user's
//! override). Every texel goes through [`repair`], counted in the report.
//!
//! The `*_from_bytes` entry points take a file's content already in memory (the path
//! only names it); the path API reads the file and calls them. Fuzzed: fuzz/.
//!
//! The files' decoders and their size checks are in `raster.rs`; this file turns what
//! they read into normals, heights and colours.

use std::io::Cursor;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

use glam::Vec3;
use rayon::prelude::*;

use super::raster::{PNG_SIGNATURE, Samples, png_header_size, read_bytes, read_raster};
use super::{ColorMap, Convention, FloatEncoding, MapReport, NormalMap, repair};
use crate::error::{Error, Result};

/// Largest accepted width or height, in texels.
pub const MAX_SIDE: u64 = 16384;
/// Largest accepted texel count (8192 x 8192): larger images are refused before decoding.
pub const MAX_TEXELS: u64 = 1 << 26;

/// How to interpret a file.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct LoadOptions {
    /// The map is a DirectX (-Y) map: flip n.y on load.
    pub directx: bool,
    /// How a float map stores its vectors; None detects it by MATH.md's rule.
    pub float_encoding: Option<FloatEncoding>,
    /// Some(s): the file is a height map, converted to normals with strength s (in
    /// texel units, see [`height_to_normals`](super::height_to_normals)).
    pub height_strength: Option<f32>,
    /// The height map is a depth map: 1 - h is used.
    pub depth: bool,
    /// Leave the guess of the convention to the caller: `MapReport::convention_guess`
    /// stays None, for a caller that makes it (with
    /// [`guess_convention_as_stored`](super::guess_convention_as_stored)) while it does
    /// other work. Not kept with the settings.
    #[serde(skip)]
    pub defer_convention_guess: bool,
}

/// Checks a size against [`MAX_SIDE`] and [`MAX_TEXELS`] (and refuses an empty image).
pub fn check_size(path: &Path, width: u64, height: u64) -> Result<()> {
    if width == 0 || height == 0 {
        return Err(Error::bad_file(
            path,
            format!("the image is {width}x{height} texels: it has no texels"),
        ));
    }
    if width > MAX_SIDE || height > MAX_SIDE || width * height > MAX_TEXELS {
        let limit = if width > MAX_SIDE || height > MAX_SIDE {
            MAX_SIDE
        } else {
            // Within the per-side limit but too many texels: quote the square limit.
            (MAX_TEXELS as f64).sqrt() as u64
        };
        return Err(Error::TooLarge {
            path: path.to_path_buf(),
            width,
            height,
            limit,
        });
    }
    Ok(())
}

/// MATH.md's rule: a float map is encoded (in \[0, 1\]) unless its x or y channel goes below
/// -0.1 or the mean of x and y is below 0.25. Non-finite texels are ignored.
pub fn detect_float_encoding(xy: impl IntoParallelIterator<Item = (f32, f32)>) -> FloatEncoding {
    let (min, sum, count) = xy
        .into_par_iter()
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .map(|(x, y)| (x.min(y), x as f64 + y as f64, 1usize))
        .reduce(
            || (f32::INFINITY, 0.0, 0),
            |a, b| (a.0.min(b.0), a.1 + b.1, a.2 + b.2),
        );
    if count == 0 {
        return FloatEncoding::Encoded;
    }
    let mean = sum / (2.0 * count as f64);
    if min < -0.1 || mean < 0.25 {
        FloatEncoding::Signed
    } else {
        FloatEncoding::Encoded
    }
}

/// Decodes texels (`stride` values each) with `decode` and repairs them, in parallel,
/// in one pass; the repair counts are added to `report`. The normals go into `ready`
/// when it is a vector of the right length already mapped (see [`ready_normals`]), else
/// straight into a new vector by every core (no zero-filled vector first), its buffer
/// advised to huge pages.
fn decode_repair<T: Sync>(
    values: &[T],
    stride: usize,
    report: &mut MapReport,
    ready: Option<Vec<Vec3>>,
    decode: impl Fn(&[T]) -> Vec3 + Sync,
) -> Vec<Vec3> {
    if let Some(mut out) = ready.filter(|v| v.len() == values.len() / stride) {
        let (invalid, back) = out
            .par_chunks_mut(4096)
            .zip(values.par_chunks(4096 * stride))
            .map(|(dst, src)| {
                let mut r = MapReport::default();
                // RGB and RGBA at a stride the compiler knows (no bounds checks, one
                // loop it can unroll); other layouts at the raster's stride.
                match stride {
                    3 => decode_chunk::<T, 3>(dst, src, &decode, &mut r),
                    4 => decode_chunk::<T, 4>(dst, src, &decode, &mut r),
                    _ => {
                        for (d, t) in dst.iter_mut().zip(src.chunks_exact(stride)) {
                            *d = repair(decode(t), &mut r);
                        }
                    }
                }
                (r.repaired_invalid, r.repaired_back_facing)
            })
            .reduce(|| (0, 0), |a, b| (a.0 + b.0, a.1 + b.1));
        report.repaired_invalid += invalid;
        report.repaired_back_facing += back;
        return out;
    }
    let totals = [AtomicUsize::new(0), AtomicUsize::new(0)];
    let mut out = Vec::with_capacity(values.len() / stride);
    crate::pyramid::advise_huge_pages(&out);
    values
        .par_chunks_exact(stride)
        .with_min_len(4096)
        .map_init(
            || Tally {
                report: MapReport::default(),
                totals: &totals,
            },
            |tally, t| repair(decode(t), &mut tally.report),
        )
        .collect_into_vec(&mut out);
    report.repaired_invalid += totals[0].load(Ordering::Relaxed);
    report.repaired_back_facing += totals[1].load(Ordering::Relaxed);
    out
}

/// Decodes and repairs one chunk of texels of `S` samples each.
#[inline(always)]
fn decode_chunk<T, const S: usize>(
    dst: &mut [Vec3],
    src: &[T],
    decode: &impl Fn(&[T]) -> Vec3,
    r: &mut MapReport,
) {
    let (texels, _) = src.as_chunks::<S>();
    for (d, t) in dst.iter_mut().zip(texels) {
        *d = repair(decode(t), r);
    }
}

/// The repair counts of one parallel job, added to `totals` when the job ends.
struct Tally<'a> {
    report: MapReport,
    totals: &'a [AtomicUsize; 2],
}

impl Drop for Tally<'_> {
    fn drop(&mut self) {
        self.totals[0].fetch_add(self.report.repaired_invalid, Ordering::Relaxed);
        self.totals[1].fetch_add(self.report.repaired_back_facing, Ordering::Relaxed);
    }
}

/// A zeroed vector for the normals of a PNG or JPEG file, its pages mapped (advised to
/// huge pages), made from the header alone: [`load_normal_map_from_bytes`] makes it on
/// a thread of its own while the image decodes on this one, so that mapping the tens of
/// MiB of a large map costs no time of its own. None for other formats and for sizes
/// [`check_size`] refuses. A damaged file whose header passes the size checks costs the
/// zeroing of that vector before the decoder refuses it (the decoder allocates its own
/// buffer of that size too).
fn ready_normals(path: &Path, bytes: &[u8]) -> Option<Vec<Vec3>> {
    let (w, h) = if bytes.starts_with(PNG_SIGNATURE) {
        png_header_size(path, bytes).ok()?
    } else if image::guess_format(bytes).ok()? == image::ImageFormat::Jpeg {
        let r = image::ImageReader::with_format(Cursor::new(bytes), image::ImageFormat::Jpeg);
        let (w, h) = r.into_dimensions().ok()?;
        (w as u64, h as u64)
    } else {
        return None;
    };
    check_size(path, w, h).ok()?;
    let n = (w * h) as usize;
    let mut v = Vec::with_capacity(n);
    crate::pyramid::advise_huge_pages(&v);
    v.resize(n, Vec3::ZERO);
    Some(v)
}

/// Repairs every texel in parallel, summing the counts into `report`.
pub(crate) fn repair_all(raw: Vec<Vec3>, report: &mut MapReport) -> Vec<Vec3> {
    let mut out = raw;
    let (invalid, back) = out
        .par_chunks_mut(4096)
        .map(|chunk| {
            let mut r = MapReport::default();
            for n in chunk.iter_mut() {
                *n = repair(*n, &mut r);
            }
            (r.repaired_invalid, r.repaired_back_facing)
        })
        .reduce(|| (0, 0), |a, b| (a.0 + b.0, a.1 + b.1));
    report.repaired_invalid += invalid;
    report.repaired_back_facing += back;
    out
}

/// Loads a normal map (or, with `opts.height_strength`, a height map converted to
/// normals). The report records the file's format, bit depth, channels, float encoding,
/// the convention applied, the convention guessed from the data, and the repairs.
pub fn load_normal_map(path: &Path, opts: &LoadOptions) -> Result<NormalMap> {
    load_normal_map_from_bytes(path, &read_bytes(path)?, opts)
}

/// [`load_normal_map`] on a file's content already in memory: `path` names it in the
/// errors and the report, and its extension identifies a TGA file.
pub fn load_normal_map_from_bytes(
    path: &Path,
    bytes: &[u8],
    opts: &LoadOptions,
) -> Result<NormalMap> {
    // The normals' vector is made ready while the image decodes (decoding uses one core).
    #[cfg(not(target_arch = "wasm32"))]
    let (raster, ready) = std::thread::scope(|s| {
        let ready =
            (opts.height_strength.is_none()).then(|| s.spawn(|| ready_normals(path, bytes)));
        let raster = read_raster(path, bytes);
        (raster, ready.and_then(|t| t.join().ok().flatten()))
    });
    // A browser page's wasm32 has no threads: one after the other.
    #[cfg(target_arch = "wasm32")]
    let (raster, ready) = {
        let ready = opts
            .height_strength
            .is_none()
            .then(|| ready_normals(path, bytes))
            .flatten();
        (read_raster(path, bytes), ready)
    };
    let raster = raster?;
    let source = path.display().to_string();
    if let Some(strength) = opts.height_strength {
        if !strength.is_finite() {
            return Err(Error::invalid(format!(
                "the height strength must be a finite number, not {strength}"
            )));
        }
        let h = raster.channel(0);
        let mut map = super::height_to_normals(
            raster.width,
            raster.height,
            &h,
            strength,
            opts.depth,
            &source,
        );
        let r = &mut map.report;
        r.format = raster.format.to_string();
        r.bit_depth = raster.bit_depth;
        r.channels = raster.channels;
        return Ok(map);
    }
    if raster.channels < 3 && !(raster.is_float() && raster.channels == 2) {
        return Err(Error::bad_file(
            path,
            format!(
                "the image has {} channel{} ({}): it looks like a height map, not a normal map; \
                 load it with --height STRENGTH to convert it",
                raster.channels,
                if raster.channels == 1 { "" } else { "s" },
                if raster.channels == 1 {
                    "grey"
                } else {
                    "grey and alpha"
                },
            ),
        ));
    }
    let mut report = MapReport {
        source,
        format: raster.format.to_string(),
        bit_depth: raster.bit_depth,
        channels: raster.channels,
        ..Default::default()
    };
    // y is flipped while decoding; the flip negates the curl score exactly, so the
    // guess for the file as stored is the opposite of the guess for the flipped data.
    let fy = if opts.directx { -1.0 } else { 1.0 };
    let s = raster.stride;
    let normals = match &raster.samples {
        Samples::F32(v) => {
            let enc = opts.float_encoding.unwrap_or_else(|| {
                detect_float_encoding(v.par_chunks_exact(s).map(|t| (t[0], t[1])))
            });
            report.float_encoding = Some(enc);
            let (a, b) = match enc {
                FloatEncoding::Encoded => (2.0, -1.0),
                FloatEncoding::Signed => (1.0, 0.0),
            };
            decode_repair(v, s, &mut report, ready, |t| {
                let (x, y) = (a * t[0] + b, a * t[1] + b);
                // x and y only: the unit normal's z.
                let z = if s >= 3 {
                    a * t[2] + b
                } else {
                    (1.0 - x * x - y * y).max(0.0).sqrt()
                };
                Vec3::new(x, fy * y, z)
            })
        }
        Samples::U8(v) => {
            let lut: [f32; 256] = std::array::from_fn(|c| 2.0 * c as f32 / 255.0 - 1.0);
            decode_repair(v, s, &mut report, ready, |t| {
                Vec3::new(
                    lut[t[0] as usize],
                    fy * lut[t[1] as usize],
                    lut[t[2] as usize],
                )
            })
        }
        Samples::U16(v) => decode_repair(v, s, &mut report, ready, |t| {
            let d = |c: u16| 2.0 * c as f32 / 65535.0 - 1.0;
            Vec3::new(d(t[0]), fy * d(t[1]), d(t[2]))
        }),
    };
    let (width, height) = (raster.width, raster.height);
    drop(raster);
    if !opts.defer_convention_guess {
        report.convention_guess = super::convention::as_stored(
            super::guess_convention_of(width, height, &normals),
            opts.directx,
        );
    }
    report.convention = Some(if opts.directx {
        Convention::DirectX
    } else {
        Convention::OpenGl
    });
    let map = NormalMap {
        width,
        height,
        normals,
        report,
    };
    Ok(map)
}

/// The values of a height (or depth) map's first channel as stored, row-major, with its
/// size: (width, height, values). The scaling to texel units is
/// [`scaled_heights`](super::scaled_heights)'s.
pub fn load_height_values(path: &Path) -> Result<(usize, usize, Vec<f32>)> {
    let raster = read_raster(path, &read_bytes(path)?)?;
    Ok((raster.width, raster.height, raster.channel(0)))
}

/// Loads a colour map as linear RGB: 8/16-bit files are sRGB-decoded, EXR is taken as
/// linear, grey becomes (g, g, g); alpha is ignored.
pub fn load_color_map(path: &Path) -> Result<ColorMap> {
    load_color_map_from_bytes(path, &read_bytes(path)?)
}

/// [`load_color_map`] on a file's content already in memory (`path` names it in errors).
pub fn load_color_map_from_bytes(path: &Path, bytes: &[u8]) -> Result<ColorMap> {
    let raster = read_raster(path, bytes)?;
    let s = raster.stride;
    // Grey (and grey + alpha) repeats the first channel.
    let (r, g, b) = if s >= 3 { (0, 1, 2) } else { (0, 0, 0) };
    let texels: Vec<Vec3> = match &raster.samples {
        Samples::U8(v) => {
            let lut: Vec<f32> = (0..256).map(|c| srgb_to_linear(c as f32 / 255.0)).collect();
            v.par_chunks_exact(s)
                .map(|t| Vec3::new(lut[t[r] as usize], lut[t[g] as usize], lut[t[b] as usize]))
                .collect()
        }
        Samples::U16(v) => {
            let lut: Vec<f32> = (0..65536)
                .map(|c| srgb_to_linear(c as f32 / 65535.0))
                .collect();
            v.par_chunks_exact(s)
                .map(|t| Vec3::new(lut[t[r] as usize], lut[t[g] as usize], lut[t[b] as usize]))
                .collect()
        }
        // Linear already; negative and non-finite values become 0.
        Samples::F32(v) => v
            .par_chunks_exact(s)
            .map(|t| {
                let c = Vec3::new(t[r], t[g], t[b]);
                if c.is_finite() {
                    c.max(Vec3::ZERO)
                } else {
                    Vec3::ZERO
                }
            })
            .collect(),
    };
    Ok(ColorMap {
        width: raster.width,
        height: raster.height,
        texels,
    })
}

/// The sRGB transfer function, inverted (IEC 61966-2-1).
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn size_limits() {
        let p = Path::new("x.png");
        assert!(check_size(p, 1, 1).is_ok());
        assert!(check_size(p, 8192, 8192).is_ok());
        assert!(check_size(p, 16384, 4096).is_ok());
        assert!(matches!(
            check_size(p, 16385, 1),
            Err(Error::TooLarge { .. })
        ));
        assert!(matches!(
            check_size(p, 8193, 8192),
            Err(Error::TooLarge { .. })
        ));
        assert!(matches!(check_size(p, 0, 5), Err(Error::BadFile { .. })));
    }

    #[test]
    fn srgb_decoding() {
        assert_eq!(srgb_to_linear(0.0), 0.0);
        assert!((srgb_to_linear(1.0) - 1.0).abs() < 1e-6);
        assert!((srgb_to_linear(0.5) - 0.21404).abs() < 1e-4);
    }

    #[test]
    fn parallel_decode_repairs_and_counts_like_one_texel_at_a_time() {
        // 300x200 + 5 texels (many parallel blocks, a last group of five): every 7th
        // NaN, every 11th back-facing.
        let n = 300 * 200 + 5;
        let values: Vec<f32> = (0..n)
            .flat_map(|i| {
                let a = i as f32 * 0.001;
                if i % 7 == 0 {
                    [f32::NAN, 0.0, 1.0]
                } else if i % 11 == 0 {
                    [a.sin(), a.cos(), -0.5]
                } else if i % 13 == 0 {
                    // Normalisation's edge cases: a length just over the invalid
                    // threshold, a normal in the plane, one too long for f32 squares,
                    // one too short to have a direction.
                    [
                        [1.01e-10, 0.0, 0.0],
                        [0.6, 0.8, 0.0],
                        [3e19, 1.0, 4e19],
                        [0.0, 3e-11, 5e-11],
                    ][i % 4]
                } else {
                    [a.sin() * 0.3, a.cos() * 0.2, 1.0]
                }
            })
            .collect();
        let mut report = MapReport::default();
        let out = decode_repair(&values, 3, &mut report, None, |t| {
            Vec3::new(t[0], t[1], t[2])
        });
        // Into a vector made ready beforehand: the same normals and counts.
        let mut again = MapReport::default();
        let ready = Some(vec![Vec3::ZERO; n]);
        let into = decode_repair(&values, 3, &mut again, ready, |t| {
            Vec3::new(t[0], t[1], t[2])
        });
        let mut serial = MapReport::default();
        let expect: Vec<Vec3> = values
            .chunks_exact(3)
            .map(|t| repair(Vec3::new(t[0], t[1], t[2]), &mut serial))
            .collect();
        let bits = |v: &[Vec3]| {
            v.iter()
                .map(|n| n.to_array().map(f32::to_bits))
                .collect::<Vec<_>>()
        };
        assert_eq!(bits(&out), bits(&expect));
        assert_eq!(bits(&into), bits(&expect));
        assert_eq!(
            (again.repaired_invalid, again.repaired_back_facing),
            (report.repaired_invalid, report.repaired_back_facing)
        );
        let edge = |i: &usize| i % 7 != 0 && i % 11 != 0 && i % 13 == 0;
        let invalid = (0..n)
            .filter(|i| i % 7 == 0 || edge(i) && i % 4 == 3)
            .count();
        let back = (0..n).filter(|i| i % 7 != 0 && (i % 11 == 0 || edge(i) && i % 4 != 3));
        assert_eq!(report.repaired_invalid, invalid);
        assert_eq!(report.repaired_back_facing, back.count());
        assert_eq!(report.repaired_invalid, serial.repaired_invalid);
        assert_eq!(report.repaired_back_facing, serial.repaired_back_facing);
    }

    /// A float height map (one-channel OpenEXR, 32x24) with 100 NaN and infinite
    /// texels loads with 100 repaired heights (no longer "repaired 0", counted as the
    /// lowest): its normals are finite, none of them repaired, and the holes take the
    /// mean of the finite heights.
    #[test]
    fn non_finite_heights_are_repaired_and_counted() {
        use exr::prelude::*;
        let (w, h) = (32usize, 24usize);
        let holes = |i: usize| i % 7 == 3 && i < 700;
        let values: Vec<f32> = (0..w * h)
            .map(|i| match (holes(i), i % 3) {
                (true, 0) => f32::INFINITY,
                (true, 1) => f32::NEG_INFINITY,
                (true, _) => f32::NAN,
                _ => ((i % w) as f32 * 0.3).sin() + (i / w) as f32 * 0.05,
            })
            .collect();
        assert_eq!((0..w * h).filter(|&i| holes(i)).count(), 100);
        let list: SmallVec<[AnyChannel<FlatSamples>; 4]> =
            SmallVec::from_vec(vec![AnyChannel::new("Y", FlatSamples::F32(values.clone()))]);
        let layer = Layer::new(
            (w, h),
            LayerAttributes::default(),
            Encoding::SMALL_LOSSLESS,
            AnyChannels::sort(list),
        );
        let mut bytes = Vec::new();
        Image::from_layer(layer)
            .write()
            .to_buffered(Cursor::new(&mut bytes))
            .unwrap();
        let opts = LoadOptions {
            height_strength: Some(4.0),
            ..Default::default()
        };
        let map = load_normal_map_from_bytes(Path::new("holes.exr"), &bytes, &opts).unwrap();
        assert_eq!(map.report.repaired_heights, 100);
        assert_eq!(map.report.repaired_invalid, 0);
        assert!(map.normals.iter().all(|n| n.is_finite() && n.z > 0.0));
        // The heights the shadows and the parallax read: finite, the holes at the mean.
        let hs = super::super::scaled_heights(&values, 4.0, false);
        assert!(hs.iter().all(|v| v.is_finite()));
        let finite: Vec<f32> = (0..w * h).filter(|&i| !holes(i)).map(|i| hs[i]).collect();
        let mean = finite.iter().sum::<f32>() / finite.len() as f32;
        let hole = hs[3];
        assert!((hole - mean).abs() < 1e-4, "{hole} vs {mean}");
        assert_eq!(super::super::non_finite_heights(&values), 100);
    }

    #[test]
    fn normals_are_made_ready_from_png_and_jpeg_headers_only() {
        let rgb =
            image::RgbImage::from_fn(5, 3, |x, y| image::Rgb([x as u8 * 40, y as u8 * 60, 255]));
        for format in [image::ImageFormat::Png, image::ImageFormat::Jpeg] {
            let mut bytes = Vec::new();
            rgb.write_to(&mut Cursor::new(&mut bytes), format).unwrap();
            let v = ready_normals(Path::new("m"), &bytes).unwrap();
            assert_eq!(v.len(), 15, "{format:?}");
        }
        // A PNG cut short after its header: still its size (the decoder refuses it later).
        let mut png = Vec::new();
        rgb.write_to(&mut Cursor::new(&mut png), image::ImageFormat::Png)
            .unwrap();
        assert_eq!(
            ready_normals(Path::new("m"), &png[..40]).map(|v| v.len()),
            Some(15)
        );
        assert!(ready_normals(Path::new("m.tga"), b"not an image").is_none());
        // A size the loader refuses is not allocated.
        let mut huge = b"\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR".to_vec();
        huge.extend_from_slice(&20000u32.to_be_bytes());
        huge.extend_from_slice(&20000u32.to_be_bytes());
        assert!(ready_normals(Path::new("m.png"), &huge).is_none());
    }
}
