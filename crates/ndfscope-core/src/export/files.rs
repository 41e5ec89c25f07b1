//! Renders and baked pyramids to files: OpenEXR (linear float) and PNG (display).
//!
//! Every write is atomic: the bytes go to a temporary file beside the target, which is
//! then renamed over it, so a reader never sees half a file and a failed write leaves
//! the old file as it was. [`refuse_overwrite`] keeps outputs off the input files.

use crate::error::{Error, Result};
use crate::methods::Baked;
use crate::planes::Planes;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Write a file atomically through `fill`, which receives the temporary file.
pub fn write_atomic(
    path: &Path,
    fill: impl FnOnce(&mut std::fs::File) -> Result<()>,
) -> Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .ok_or_else(|| Error::invalid(format!("{}: not a file name", path.display())))?;
    let tmp = dir.join(format!(
        ".{}.tmp-{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let werr = |e: std::io::Error| Error::Write {
        path: path.to_path_buf(),
        source: e,
    };
    let result = (|| {
        let mut f = std::fs::File::create(&tmp).map_err(werr)?;
        fill(&mut f)?;
        f.flush().map_err(werr)?;
        f.sync_all().map_err(werr)?;
        drop(f);
        std::fs::rename(&tmp, path).map_err(werr)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Error unless `out` is none of `inputs` (compared after resolving links and `..`).
pub fn refuse_overwrite(out: &Path, inputs: &[PathBuf]) -> Result<()> {
    let canon = |p: &Path| std::fs::canonicalize(p).ok();
    if let Some(o) = canon(out) {
        for i in inputs {
            if canon(i).as_deref() == Some(o.as_path()) {
                return Err(Error::invalid(format!(
                    "{}: refusing to overwrite an input file",
                    out.display()
                )));
            }
        }
    }
    Ok(())
}

/// RGB8 pixels to a PNG file.
pub fn write_png_rgb8(path: &Path, width: usize, height: usize, rgb: &[u8]) -> Result<()> {
    assert_eq!(rgb.len(), width * height * 3);
    write_atomic(path, |f| {
        use image::ImageEncoder;
        let enc = image::codecs::png::PngEncoder::new(std::io::BufWriter::new(f));
        enc.write_image(
            rgb,
            width as u32,
            height as u32,
            image::ExtendedColorType::Rgb8,
        )
        .map_err(|e| Error::bad_file(path, format!("cannot encode PNG: {e}")))
    })
}

/// RGB8 frames of one size to an animated PNG (APNG: browsers play it, and a viewer that
/// knows only PNG shows the first frame), looping forever, `fps` frames a second.
pub fn write_apng_rgb8(
    path: &Path,
    width: usize,
    height: usize,
    frames: &[Vec<u8>],
    fps: u16,
) -> Result<()> {
    assert!(!frames.is_empty() && fps > 0);
    for f in frames {
        assert_eq!(f.len(), width * height * 3);
    }
    let enc_err = |e: png::EncodingError| Error::bad_file(path, format!("cannot encode APNG: {e}"));
    write_atomic(path, |f| {
        let mut enc = png::Encoder::new(std::io::BufWriter::new(f), width as u32, height as u32);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_animated(frames.len() as u32, 0).map_err(enc_err)?;
        enc.set_frame_delay(1, fps).map_err(enc_err)?;
        let mut w = enc.write_header().map_err(enc_err)?;
        for frame in frames {
            w.write_image_data(frame).map_err(enc_err)?;
        }
        w.finish().map_err(enc_err)
    })
}

/// A 3-channel image as linear float RGB OpenEXR.
pub fn write_exr_rgb(path: &Path, img: &Planes) -> Result<()> {
    assert_eq!(img.channels, 3);
    let names = ["R", "G", "B"].map(String::from);
    write_exr_layers(path, &[(None, img, &names[..])])
}

/// Layers (name, planes, channel names) into one OpenEXR file, 32-bit float, lossless
/// (ZIP per 16 lines). Layers may differ in size.
pub fn write_exr_layers(
    path: &Path,
    layers: &[(Option<String>, &Planes, &[String])],
) -> Result<()> {
    use exr::prelude::*;
    let mut list: Vec<Layer<AnyChannels<FlatSamples>>> = Vec::new();
    let (mut w0, mut h0) = (1, 1);
    for (name, img, names) in layers {
        assert_eq!(names.len(), img.channels);
        w0 = w0.max(img.width);
        h0 = h0.max(img.height);
        let n = img.len_texels();
        let mut chans: SmallVec<[AnyChannel<FlatSamples>; 4]> = SmallVec::new();
        for (c, cname) in names.iter().enumerate() {
            let mut v = Vec::with_capacity(n);
            v.extend(img.data.iter().skip(c).step_by(img.channels));
            chans.push(AnyChannel::new(cname.as_str(), FlatSamples::F32(v)));
        }
        let attrs = match name {
            Some(s) => LayerAttributes::named(s.as_str()),
            None => LayerAttributes::default(),
        };
        list.push(Layer::new(
            (img.width, img.height),
            attrs,
            Encoding::SMALL_LOSSLESS,
            AnyChannels::sort(chans),
        ));
    }
    let image = Image::from_layers(
        ImageAttributes::new(IntegerBounds::from_dimensions((w0, h0))),
        SmallVec::<[_; 2]>::from_vec(list),
    );
    write_atomic(path, |f| {
        image
            .write()
            .to_buffered(std::io::BufWriter::new(f))
            .map_err(|e| crate::Error::bad_file(path, format!("cannot write OpenEXR: {e}")))
    })
}

/// A method's whole pyramid, every level and channel, as a multi-part OpenEXR file:
/// one part per level, named `level00`, `level01`, ..., with the method's channel names,
/// 32-bit floats, ZIP ([`BakeLayout::FULL`]).
pub fn write_bake_exr(path: &Path, baked: &Baked) -> Result<()> {
    write_bake_exr_with(path, baked, &BakeLayout::FULL).map(|_| ())
}

/// The lossless compressions a bake can be written with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExrCompression {
    /// Stored as is, one scan line a block.
    None,
    /// Run-length, one scan line a block.
    Rle,
    /// zlib over 16 scan lines (OpenEXR's ZIP).
    Zip,
    /// Wavelet and Huffman over 32 scan lines (OpenEXR's PIZ).
    Piz,
}

impl ExrCompression {
    pub const ALL: [ExrCompression; 4] = [
        ExrCompression::None,
        ExrCompression::Rle,
        ExrCompression::Zip,
        ExrCompression::Piz,
    ];

    pub fn id(self) -> &'static str {
        match self {
            ExrCompression::None => "none",
            ExrCompression::Rle => "rle",
            ExrCompression::Zip => "zip",
            ExrCompression::Piz => "piz",
        }
    }

    /// The compression of an id (`none`, `rle`, `zip`, `piz`).
    pub fn from_id(id: &str) -> Option<ExrCompression> {
        Self::ALL.into_iter().find(|c| c.id() == id)
    }

    fn exr(self) -> exr::compression::Compression {
        use exr::compression::Compression as C;
        match self {
            ExrCompression::None => C::Uncompressed,
            ExrCompression::Rle => C::RLE,
            ExrCompression::Zip => C::ZIP16,
            ExrCompression::Piz => C::PIZ,
        }
    }
}

/// Which levels of a bake go to the file, and how.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BakeLayout {
    /// The lowest level written; the file holds `from_level..level_count()`.
    pub from_level: usize,
    /// 16-bit float channels (else 32-bit).
    pub half: bool,
    pub compression: ExrCompression,
}

impl BakeLayout {
    /// Every level, level 0 included, 32-bit floats, ZIP: what `bake` wrote at first.
    pub const FULL: BakeLayout = BakeLayout {
        from_level: 0,
        half: false,
        compression: ExrCompression::Zip,
    };
}

/// A bake's levels `layout.from_level..baked.level_count()` (each one a level the bake
/// holds) as a multi-part OpenEXR file, one part per level named `levelKK` after its
/// level k, the method's channel names, 16- or 32-bit floats. The parts are streamed:
/// blocks of scan lines are made from the bake a batch at a time and compressed on every
/// core, so the file never exists in memory as a whole (level 0 is encoded a row at a
/// time). Returns the levels written.
pub fn write_bake_exr_with(path: &Path, baked: &Baked, layout: &BakeLayout) -> Result<Vec<usize>> {
    use exr::block::writer::ChunksWriter;
    use exr::meta::attribute::{ChannelDescription, SampleType};
    use exr::meta::header::Header;
    use exr::prelude::*;
    let top = baked.level_count();
    if layout.from_level >= top {
        return Err(crate::Error::invalid(format!(
            "level {} does not exist: the bake has levels 0..={}",
            layout.from_level,
            top - 1
        )));
    }
    let levels: Vec<usize> = (layout.from_level..top).collect();
    if let Some(&k) = levels.iter().find(|&&k| !baked.holds(k)) {
        return Err(crate::Error::invalid(format!(
            "level {k} is not in this bake (levels {}..{} are)",
            baked.first,
            baked.level_count()
        )));
    }
    if layout.half && !baked.method.half_floats_hold_it() {
        return Err(crate::Error::invalid(format!(
            "{} stores numbers a 16-bit float cannot hold (its weight and axis angle packed \
             as one integer): write its bake with 32-bit floats (without --half)",
            baked.method.info().id
        )));
    }
    let names = baked.method.channel_names();
    // OpenEXR lists a part's channels sorted by name; `order[i]` is the method's channel
    // stored i-th.
    let mut order: Vec<usize> = (0..names.len()).collect();
    order.sort_by(|&a, &b| names[a].as_bytes().cmp(names[b].as_bytes()));
    let sample = if layout.half {
        SampleType::F16
    } else {
        SampleType::F32
    };
    let (w0, h0) = baked.size(levels[0]);
    let shared = ImageAttributes::new(IntegerBounds::from_dimensions((w0, h0)));
    let headers: exr::meta::Headers = levels
        .iter()
        .map(|&k| {
            let chans = order
                .iter()
                .map(|&c| ChannelDescription::named(names[c].as_str(), sample))
                .collect();
            Header::new(
                Text::from(format!("level{k:02}").as_str()),
                baked.size(k),
                chans,
            )
            .with_encoding(
                layout.compression.exr(),
                exr::meta::BlockDescription::ScanLines,
                LineOrder::Increasing,
            )
            .with_shared_attributes(shared.clone())
        })
        .collect();
    let channels = names.len();
    let bytes = if layout.half { 2 } else { 4 };
    // One block: for each scan line, for each channel in file order, the line's values.
    let block = |index: exr::block::BlockIndex| -> Vec<u8> {
        let k = levels[index.layer];
        let (w, _) = baked.size(k);
        let (x0, y0) = (index.pixel_position.x(), index.pixel_position.y());
        let (bw, bh) = (index.pixel_size.x(), index.pixel_size.y());
        let mut out = vec![0u8; bw * bh * channels * bytes];
        let mut row0 = Vec::new();
        let stored = (k > 0).then(|| baked.level(k));
        for (y, line) in (y0..y0 + bh).zip(out.chunks_exact_mut(bw * channels * bytes)) {
            let row: &[f32] = match &stored {
                Some(p) => &p.data[(y * w + x0) * channels..(y * w + x0 + bw) * channels],
                None => {
                    row0.resize(bw * channels, 0.0);
                    for (i, t) in row0.chunks_exact_mut(channels).enumerate() {
                        baked.params(0, x0 + i, y, t);
                    }
                    &row0
                }
            };
            let texels = row.chunks_exact(channels);
            for (&c, dst) in order.iter().zip(line.chunks_exact_mut(bw * bytes)) {
                if layout.half {
                    for (d, t) in dst.chunks_exact_mut(2).zip(texels.clone()) {
                        d.copy_from_slice(&f16::from_f32(t[c]).to_ne_bytes());
                    }
                } else {
                    for (d, t) in dst.chunks_exact_mut(4).zip(texels.clone()) {
                        d.copy_from_slice(&t[c].to_ne_bytes());
                    }
                }
            }
        }
        out
    };
    let err =
        |e: exr::error::Error| crate::Error::bad_file(path, format!("cannot write OpenEXR: {e}"));
    // The blocks into the file, in file order.
    let write_blocks = |file: std::io::BufWriter<EarlyWriteback<'_>>| {
        exr::block::write(file, headers, true, |meta, writer| {
            // Blocks are made a batch at a time on every core (the shuffle into channel
            // rows and the f16 rounding cost as much as the compression) by a thread of
            // their own, one batch ahead of this one, which hands them to the compressor
            // in file order (uncompressed blocks are written here, one after the other,
            // while the next batch is made); a batch holds at most BATCH blocks.
            use rayon::prelude::*;
            const BATCH: usize = 64;
            let indices: Vec<_> =
                exr::block::enumerate_ordered_header_block_indices(&meta.headers).collect();
            std::thread::scope(|scope| {
                let (tx, rx) = std::sync::mpsc::sync_channel(1);
                let indices = &indices;
                let block = &block;
                scope.spawn(move || {
                    for batch in indices.chunks(BATCH) {
                        let made: Vec<_> = batch
                            .par_iter()
                            .map(|&(i, index)| {
                                let data = block(index);
                                (i, exr::block::UncompressedBlock { index, data })
                            })
                            .collect();
                        if tx.send(made).is_err() {
                            break;
                        }
                    }
                });
                writer
                    .on_progress(|_| ())
                    .compress_all_blocks_parallel(&meta, rx.into_iter().flatten())
            })
        })
        .map_err(err)
    };
    // Uncompressed blocks are one scan line each, written as a short header and the
    // line: a large buffer turns thousands of small writes into a few large ones.
    const WRITE_BUFFER: usize = 4 << 20;
    write_atomic(path, |f| {
        // The disk is started on what is written while the rest is written (see
        // `EarlyWriteback`); the file is synced whole before its rename all the same.
        let early = f.try_clone().ok();
        std::thread::scope(|scope| {
            let (ask, asked) = std::sync::mpsc::sync_channel::<()>(1);
            if let Some(early) = &early {
                scope.spawn(move || {
                    for () in asked {
                        let _ = early.sync_data();
                    }
                });
            }
            let file = EarlyWriteback {
                file: f,
                written: 0,
                ask: early.is_some().then_some(ask),
            };
            let file = std::io::BufWriter::with_capacity(WRITE_BUFFER, file);
            write_blocks(file)
        })
    })?;
    Ok(levels)
}

/// Passes writes on to the file and, every [`EarlyWriteback::STEP`] bytes, asks for the
/// file's data to be synced on another thread (a request still pending is not
/// repeated). Syncing makes the disk write what the page cache holds so far while this
/// thread goes on writing, so the sync before the rename ([`write_atomic`]) waits for
/// the last part alone instead of the whole file: for the tens of MiB of a bake on a
/// disk of a few hundred MB/s, that wait is most of the writing.
struct EarlyWriteback<'a> {
    file: &'a mut std::fs::File,
    written: u64,
    ask: Option<std::sync::mpsc::SyncSender<()>>,
}

impl EarlyWriteback<'_> {
    const STEP: u64 = 8 << 20;
}

impl std::io::Write for EarlyWriteback<'_> {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        let n = self.file.write(b)?;
        let before = self.written;
        self.written += n as u64;
        if self.written / Self::STEP > before / Self::STEP
            && let Some(ask) = &self.ask
        {
            let _ = ask.try_send(());
        }
        Ok(n)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.file.flush()
    }
}

impl std::io::Seek for EarlyWriteback<'_> {
    fn seek(&mut self, to: std::io::SeekFrom) -> std::io::Result<u64> {
        self.file.seek(to)
    }
}

/// Read every layer of an OpenEXR file as (layer name, planes with channels in file
/// order, channel names). For tests and for reading back bakes.
pub fn read_exr_layers(path: &Path) -> Result<Vec<(String, Planes, Vec<String>)>> {
    use exr::prelude::*;
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .all_layers()
        .all_attributes()
        .from_file(path)
        .map_err(|e| crate::Error::bad_file(path, format!("cannot read OpenEXR: {e}")))?;
    let mut out = Vec::new();
    for layer in image.layer_data {
        let (w, h) = (layer.size.0, layer.size.1);
        let chans = &layer.channel_data.list;
        let mut p = Planes::new(w, h, chans.len());
        let mut names = Vec::new();
        for (c, ch) in chans.iter().enumerate() {
            names.push(ch.name.to_string());
            for (i, v) in ch.sample_data.values_as_f32().enumerate() {
                p.data[i * chans.len() + c] = v;
            }
        }
        let name = layer
            .attributes
            .layer_name
            .map(|t| t.to_string())
            .unwrap_or_default();
        out.push((name, p, names));
    }
    Ok(out)
}
