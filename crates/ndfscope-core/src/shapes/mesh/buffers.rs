//! The buffers and accessors of a glTF file: buffers read when first used (the GLB's
//! BIN chunk, `data:` URIs, files beside the glTF), and accessors read with every range
//! checked before it is read (the `gltf` crate's own readers slice without checking),
//! sparse substitutions applied, integers normalised as the accessor says.

use std::path::{Path, PathBuf};

use gltf::accessor::{DataType, Dimensions};

use super::bad;
use super::load::MAX_TRIANGLES;
use crate::{Error, Result};

/// The largest .gltf, .glb or buffer file read, and the most bytes of buffers in all.
pub const MAX_FILE_BYTES: u64 = 1 << 30;
/// The most elements one accessor may have.
pub(super) const MAX_ELEMENTS: usize = 3 * MAX_TRIANGLES;

/// Reads `file` (the glTF itself or a buffer it names) up to [`MAX_FILE_BYTES`]; errors
/// name `gltf` and say what `file` is.
pub(super) fn read_limited(gltf: &Path, file: &Path, what: &str) -> Result<Vec<u8>> {
    let io = |e: std::io::Error| {
        if file == gltf {
            Error::Io {
                path: gltf.to_path_buf(),
                source: e,
            }
        } else {
            bad(gltf, format!("cannot read {what} {}: {e}", file.display()))
        }
    };
    let meta = std::fs::metadata(file).map_err(io)?;
    if meta.len() > MAX_FILE_BYTES {
        return Err(bad(
            gltf,
            format!(
                "{what} {} is {} bytes, over the limit of {MAX_FILE_BYTES}",
                file.display(),
                meta.len()
            ),
        ));
    }
    std::fs::read(file).map_err(io)
}

/// The buffers, read when first used.
pub(super) struct Buffers<'a> {
    pub path: &'a Path,
    pub blob: Option<Vec<u8>>,
    pub data: Vec<Option<Vec<u8>>>,
    pub total: u64,
}

impl Buffers<'_> {
    fn get(&mut self, b: &gltf::Buffer) -> Result<&[u8]> {
        let index = b.index();
        if self.data[index].is_none() {
            let mut bytes = match b.source() {
                gltf::buffer::Source::Bin => self.blob.take().ok_or_else(|| {
                    bad(self.path, format!("buffer {index} is the GLB's BIN chunk, which is missing (or named twice)"))
                })?,
                gltf::buffer::Source::Uri(uri) => {
                    uri_bytes(self.path, uri, &format!("buffer {index}"))?.1
                }
            };
            if bytes.len() < b.length() {
                return Err(bad(
                    self.path,
                    format!(
                        "buffer {index} holds {} bytes, less than its byteLength {} (cut short?)",
                        bytes.len(),
                        b.length()
                    ),
                ));
            }
            bytes.truncate(b.length());
            self.total += bytes.len() as u64;
            if self.total > MAX_FILE_BYTES {
                return Err(bad(
                    self.path,
                    format!("its buffers hold over {MAX_FILE_BYTES} bytes, the limit"),
                ));
            }
            self.data[index] = Some(bytes);
        }
        Ok(self.data[index].as_deref().unwrap_or(&[]))
    }

    /// The bytes of a buffer view, checked to lie in its buffer.
    pub(super) fn view(&mut self, v: &gltf::buffer::View) -> Result<&[u8]> {
        let path = self.path;
        let (buffer, off, len) = (v.buffer(), v.offset(), v.length());
        let index = buffer.index();
        let data = self.get(&buffer)?;
        off.checked_add(len)
            .and_then(|end| data.get(off..end))
            .ok_or_else(|| {
                bad(
                    path,
                    format!(
                        "buffer view {} (bytes {off}..{}) runs past the end of buffer {index} ({} bytes)",
                        v.index(),
                        off as u128 + len as u128,
                        data.len()
                    ),
                )
            })
    }
}

/// The bytes a URI names: a `data:` URI decoded, else a file relative to the glTF's
/// folder (percent-decoded). Returns the MIME type a data URI states.
pub(super) fn uri_bytes(path: &Path, uri: &str, what: &str) -> Result<(Option<String>, Vec<u8>)> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (head, payload) = rest
            .split_once(',')
            .ok_or_else(|| bad(path, format!("{what}: a data URI without a comma")))?;
        let (mime, base64) = match head.strip_suffix(";base64") {
            Some(m) => (m, true),
            None => (head, false),
        };
        let bytes = if base64 {
            decode_base64(payload)
                .ok_or_else(|| bad(path, format!("{what}: its data URI is not valid base64")))?
        } else {
            percent_decode(payload).into_bytes()
        };
        let mime = (!mime.is_empty()).then(|| mime.to_string());
        return Ok((mime, bytes));
    }
    let file = uri_path(path, uri, what)?;
    Ok((None, read_limited(path, &file, what)?))
}

/// The file a relative URI names, beside the glTF file.
pub(super) fn uri_path(path: &Path, uri: &str, what: &str) -> Result<PathBuf> {
    if uri.contains("://") || uri.starts_with('/') || uri.starts_with('\\') {
        return Err(bad(
            path,
            format!("{what}: the URI {uri:?} is not a relative file reference"),
        ));
    }
    let dir = path.parent().unwrap_or(Path::new(""));
    Ok(dir.join(percent_decode(uri)))
}

fn percent_decode(s: &str) -> String {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let hex = |c: u8| (c as char).to_digit(16);
        if b[i] == b'%'
            && let (Some(h), Some(l)) = (
                b.get(i + 1).and_then(|&c| hex(c)),
                b.get(i + 2).and_then(|&c| hex(c)),
            )
        {
            out.push((h * 16 + l) as u8);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Standard base64 (padding optional); None on any other character.
pub(super) fn decode_base64(s: &str) -> Option<Vec<u8>> {
    let s = s.trim_end_matches('=');
    let mut out = Vec::with_capacity(s.len() / 4 * 3 + 3);
    let (mut acc, mut bits) = (0u32, 0u32);
    for c in s.bytes() {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            _ => return None,
        };
        acc = (acc << 6) | v as u32;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    Some(out)
}

/// One component, as f32: floats as they are; integers normalised where the accessor
/// says so (glTF 2.0, 3.11), else converted.
fn component(t: DataType, normalized: bool, b: &[u8]) -> f32 {
    match t {
        DataType::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
        DataType::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32,
        DataType::U8 if normalized => b[0] as f32 / 255.0,
        DataType::U8 => b[0] as f32,
        DataType::I8 if normalized => (b[0] as i8 as f32 / 127.0).max(-1.0),
        DataType::I8 => b[0] as i8 as f32,
        DataType::U16 if normalized => u16::from_le_bytes([b[0], b[1]]) as f32 / 65535.0,
        DataType::U16 => u16::from_le_bytes([b[0], b[1]]) as f32,
        DataType::I16 if normalized => {
            (i16::from_le_bytes([b[0], b[1]]) as f32 / 32767.0).max(-1.0)
        }
        DataType::I16 => i16::from_le_bytes([b[0], b[1]]) as f32,
    }
}

/// Reads `n` strided elements of `size` bytes from `offset` in `data`, each through `f`;
/// an error message if they do not fit.
fn strided<T>(
    data: &[u8],
    offset: usize,
    stride: usize,
    size: usize,
    n: usize,
    f: impl Fn(&[u8]) -> T,
) -> std::result::Result<Vec<T>, String> {
    if n == 0 {
        return Ok(Vec::new());
    }
    let end = (n as u128 - 1) * stride as u128 + offset as u128 + size as u128;
    if end > data.len() as u128 {
        return Err(format!(
            "needs bytes {offset}..{end} of a buffer view of {} bytes",
            data.len()
        ));
    }
    Ok((0..n)
        .map(|i| f(&data[offset + i * stride..offset + i * stride + size]))
        .collect())
}

/// An accessor's elements as f32 vectors of `want` components (sparse substitutions
/// applied); `what` names it in errors ("mesh 0 primitive 1 POSITION").
pub(super) fn read_floats(
    bufs: &mut Buffers,
    a: &gltf::Accessor,
    want: usize,
    what: &str,
) -> Result<Vec<[f32; 4]>> {
    let path = bufs.path;
    let dims = a.dimensions().multiplicity();
    if dims != want {
        return Err(bad(
            path,
            format!(
                "{what}: accessor {} has {dims} components, not {want}",
                a.index()
            ),
        ));
    }
    let ty = a.data_type();
    let csize = ty.size();
    let size = csize * dims;
    let n = a.count();
    if n > MAX_ELEMENTS {
        return Err(bad(
            path,
            format!(
                "{what}: accessor {} has {n} elements, over the limit of {MAX_ELEMENTS}",
                a.index()
            ),
        ));
    }
    let normalized = a.normalized();
    let elem = |b: &[u8]| {
        let mut v = [0.0f32; 4];
        for (c, x) in v.iter_mut().enumerate().take(dims) {
            *x = component(ty, normalized, &b[c * csize..]);
        }
        v
    };
    let err = |m: String| bad(path, format!("{what}: accessor {} {m}", a.index()));
    let mut out = match a.view() {
        Some(view) => {
            let stride = view.stride().unwrap_or(size);
            if stride < size {
                return Err(err(format!(
                    "has a byte stride {stride} below its element size {size}"
                )));
            }
            let data = bufs.view(&view)?;
            strided(data, a.offset(), stride, size, n, elem).map_err(err)?
        }
        None => vec![[0.0; 4]; n],
    };
    if let Some(sp) = a.sparse() {
        let m = sp.count();
        if m > n {
            return Err(err(format!(
                "has {m} sparse values, more than its {n} elements"
            )));
        }
        let iv = sp.indices();
        let (isize, ity) = match iv.index_type() {
            gltf::accessor::sparse::IndexType::U8 => (1, DataType::U8),
            gltf::accessor::sparse::IndexType::U16 => (2, DataType::U16),
            gltf::accessor::sparse::IndexType::U32 => (4, DataType::U32),
        };
        let idata = bufs.view(&iv.view())?;
        let idx = strided(idata, iv.offset(), isize, isize, m, |b| {
            component(ity, false, b) as usize
        })
        .map_err(|e| err(format!("sparse indices {e}")))?;
        let vv = sp.values();
        let vdata = bufs.view(&vv.view())?;
        let vals = strided(vdata, vv.offset(), size, size, m, elem)
            .map_err(|e| err(format!("sparse values {e}")))?;
        for (i, v) in idx.into_iter().zip(vals) {
            *out.get_mut(i)
                .ok_or_else(|| err(format!("has a sparse index {i} past its {n} elements")))? = v;
        }
    }
    if let Some(i) = out.iter().position(|v| !v.iter().all(|x| x.is_finite())) {
        return Err(err(format!(
            "element {i} is not finite: {:?}",
            &out[i][..dims]
        )));
    }
    Ok(out)
}

/// A primitive's triangle corners (indices checked against `vertices`).
pub(super) fn read_indices(
    bufs: &mut Buffers,
    prim: &gltf::Primitive,
    vertices: usize,
    what: &str,
) -> Result<Vec<[u32; 3]>> {
    let path = bufs.path;
    let flat: Vec<u32> = match prim.indices() {
        None => (0..vertices as u32).collect(),
        Some(a) => {
            if a.dimensions() != Dimensions::Scalar
                || !matches!(a.data_type(), DataType::U8 | DataType::U16 | DataType::U32)
            {
                return Err(bad(
                    path,
                    format!(
                        "{what}: indices accessor {} is not unsigned integer scalars",
                        a.index()
                    ),
                ));
            }
            // Read as floats would lose u32 precision: the raw integers.
            read_u32s(bufs, &a, what)?
        }
    };
    if !flat.len().is_multiple_of(3) {
        return Err(bad(
            path,
            format!(
                "{what}: {} indices, not a multiple of 3 (TRIANGLES)",
                flat.len()
            ),
        ));
    }
    if let Some(&i) = flat.iter().find(|&&i| i as usize >= vertices) {
        return Err(bad(
            path,
            format!("{what}: index {i} out of range (the primitive has {vertices} vertices)"),
        ));
    }
    Ok(flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect())
}

/// An unsigned integer scalar accessor's values, exactly (a sparse one is refused).
fn read_u32s(bufs: &mut Buffers, a: &gltf::Accessor, what: &str) -> Result<Vec<u32>> {
    let path = bufs.path;
    let ty = a.data_type();
    let size = ty.size();
    let n = a.count();
    if n > MAX_ELEMENTS {
        return Err(bad(
            path,
            format!(
                "{what}: indices accessor {} has {n} elements, over the limit of {MAX_ELEMENTS}",
                a.index()
            ),
        ));
    }
    let int = |b: &[u8]| match size {
        1 => b[0] as u32,
        2 => u16::from_le_bytes([b[0], b[1]]) as u32,
        _ => u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
    };
    let err = |m: String| bad(path, format!("{what}: indices accessor {} {m}", a.index()));
    if a.sparse().is_some() {
        return Err(err("is sparse (not supported for indices)".into()));
    }
    let Some(view) = a.view() else {
        return Err(err("has no buffer view".into()));
    };
    let stride = view.stride().unwrap_or(size).max(size);
    let data = bufs.view(&view)?;
    strided(data, a.offset(), stride, size, n, int).map_err(err)
}
