//! The maps every method starts from: loading, conventions, roughness, heights, procedural maps. Uses: error, parse, planes, pyramid, numerics.
//!
//! Normal maps and colour maps: the data every method starts from.
//!
//! Tangent space, z is the geometric normal. Texel (x, y): x is the column, y the row,
//! row 0 the top of the image. Normal y points UP the image (towards row 0), as in an
//! OpenGL normal map; DirectX maps are flipped on load.
//!
//! Maps come from files ([`load`]: normal, height and colour maps with size limits and
//! typed errors), from height fields ([`height`]), or from the builtin procedural
//! surfaces ([`procedural`]); [`open`] takes either a file path or `builtin:NAME[@WxH]`,
//! and [`MapSpec`] is that text with its load options, colour map and roughness map, as
//! the command line and the app both carry it. Roughness maps: [`roughness`].
//! [`convention`] guesses a map's green-channel convention from its data.

use std::path::{Path, PathBuf};

use glam::Vec3;

use crate::error::{Error, Result};

pub mod convention;
pub mod height;
pub mod load;
pub mod memory;
pub mod procedural;
pub(crate) mod raster;
pub mod roughness;

pub(crate) use convention::guess_convention_of;
pub use convention::{guess_convention, guess_convention_as_stored};
pub use height::{height_to_normals, non_finite_heights, scaled_heights};
pub use load::{
    LoadOptions, MAX_SIDE, MAX_TEXELS, load_color_map, load_height_values, load_normal_map,
};
pub use procedural::{BUILTINS, BuiltinInfo, DEFAULT_BUILTIN, builtin};
pub use roughness::{
    RoughnessChannel, RoughnessMap, load_roughness_map, load_roughness_map_from_bytes,
};

/// Unit normals, row-major, row 0 at the top.
#[derive(Clone, Debug)]
pub struct NormalMap {
    pub width: usize,
    pub height: usize,
    pub normals: Vec<Vec3>,
    /// What was learnt and changed while making the map (for `info` and the app).
    pub report: MapReport,
}

/// Linear RGB albedo, row-major, row 0 at the top.
#[derive(Clone, Debug)]
pub struct ColorMap {
    pub width: usize,
    pub height: usize,
    pub texels: Vec<Vec3>,
}

/// A normal map and an optional colour map and roughness map of the same size.
#[derive(Clone, Debug)]
pub struct Surface {
    pub normals: NormalMap,
    pub albedo: Option<ColorMap>,
    /// Perceptual roughness per texel for the GGX lobe; None: the shading's constant.
    pub roughness: Option<RoughnessMap>,
}

/// Green-channel convention of a normal map.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Convention {
    /// OpenGL: +Y (green) points up the image.
    OpenGl,
    /// DirectX: -Y, green points down the image.
    DirectX,
}

/// How a float map stores its vectors.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FloatEncoding {
    /// Components in [-1, 1].
    Signed,
    /// Components stored as (n + 1) / 2 in [0, 1].
    Encoded,
}

/// Counts and facts about a loaded or generated map.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct MapReport {
    /// File path or `builtin:NAME`.
    pub source: String,
    /// e.g. "png", "jpeg", "tga", "exr", "builtin", "height".
    pub format: String,
    /// Bits per channel of the file (8, 16, 32 for float, 16 for half).
    pub bit_depth: u32,
    /// Channels in the file (1 grey, 2 grey+alpha, 3 RGB, 4 RGBA).
    pub channels: u32,
    /// Encoding used for a float map (detected or overridden); None for integer maps.
    pub float_encoding: Option<FloatEncoding>,
    /// Convention applied on load.
    pub convention: Option<Convention>,
    /// Convention guessed from the data (integrability of the normal field).
    pub convention_guess: Option<Convention>,
    /// NaN, infinite or zero texels replaced by (0, 0, 1).
    pub repaired_invalid: usize,
    /// Back-facing texels (n.z <= 0) given n.z = 1e-3 and renormalised.
    pub repaired_back_facing: usize,
    /// Some(s) when the normals were made from a height map with strength s.
    pub height_strength: Option<f32>,
    /// The height map was read as a depth map (1 - h).
    pub depth: bool,
    /// Non-finite heights (NaN, infinite) of a height map, given the mean of the finite
    /// heights before the normals were made ([`scaled_heights`]); 0 for a normal map.
    pub repaired_heights: usize,
}

impl NormalMap {
    /// A map from normals as given (each repaired and normalised, counts kept).
    pub fn from_normals(
        width: usize,
        height: usize,
        raw: Vec<Vec3>,
        source: &str,
        format: &str,
    ) -> Self {
        assert_eq!(raw.len(), width * height);
        let mut report = MapReport {
            source: source.to_string(),
            format: format.to_string(),
            ..Default::default()
        };
        let normals = raw.into_iter().map(|n| repair(n, &mut report)).collect();
        NormalMap {
            width,
            height,
            normals,
            report,
        }
    }

    #[inline]
    pub fn at(&self, x: usize, y: usize) -> Vec3 {
        self.normals[y * self.width + x]
    }

    /// A uniform map (every texel the same normal).
    pub fn constant(width: usize, height: usize, n: Vec3) -> Self {
        NormalMap::from_normals(
            width,
            height,
            vec![n; width * height],
            "constant",
            "builtin",
        )
    }
}

/// The repair rule of MATH.md: NaN, infinite or zero becomes (0,0,1); back-facing
/// (n.z <= 0) gets n.z = 1e-3 and is renormalised, keeping its azimuth.
pub fn repair(n: Vec3, report: &mut MapReport) -> Vec3 {
    if !n.is_finite() || n.length_squared() < 1e-20 {
        report.repaired_invalid += 1;
        return Vec3::Z;
    }
    let mut n = n.normalize();
    if n.z <= 0.0 {
        report.repaired_back_facing += 1;
        let xy = glam::Vec2::new(n.x, n.y);
        if xy.length_squared() < 1e-20 {
            // Straight down: no azimuth to keep.
            return Vec3::Z;
        }
        n = Vec3::new(n.x, n.y, 1e-3).normalize();
    }
    n
}

impl ColorMap {
    pub fn constant(width: usize, height: usize, c: Vec3) -> Self {
        ColorMap {
            width,
            height,
            texels: vec![c; width * height],
        }
    }
    #[inline]
    pub fn at(&self, x: usize, y: usize) -> Vec3 {
        self.texels[y * self.width + x]
    }
}

/// Default size of a builtin surface named without a size.
pub const DEFAULT_BUILTIN_SIZE: (usize, usize) = (512, 512);

/// What names a builtin surface rather than a file: `builtin:NAME[@WxH]`.
pub const BUILTIN_PREFIX: &str = "builtin:";

/// `NAME[@WxH]` of a builtin spec, None for a file path. The one place that reads the
/// prefix.
pub fn builtin_part(spec: &str) -> Option<&str> {
    spec.strip_prefix(BUILTIN_PREFIX)
}

/// Opens a surface: `builtin:NAME` (512x512), `builtin:NAME@WxH`, or else a file path
/// (a normal map, or a height map when `opts.height_strength` is set). Colour maps are
/// not loaded here; see [`attach_color`] or [`MapSpec::open`]. Builtins bring their own
/// colour map, if any.
pub fn open(spec: &str, opts: &LoadOptions) -> Result<Surface> {
    if let Some(rest) = builtin_part(spec) {
        let (name, (w, h)) = match rest.split_once('@') {
            None => (rest, DEFAULT_BUILTIN_SIZE),
            Some((name, size)) => (name, parse_size(size)?),
        };
        return builtin(name, w, h);
    }
    let normals = load_normal_map(Path::new(spec), opts)?;
    Ok(Surface {
        normals,
        albedo: None,
        roughness: None,
    })
}

/// Which map, how to read it, and an optional colour map: everything [`open`] and
/// [`attach_color`] need. Serialisable (the app keeps it in its settings); a missing
/// field takes its default, so an older or partial record still reads.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct MapSpec {
    /// A file path or `builtin:NAME[@WxH]`.
    pub spec: String,
    /// How to decode a file (ignored by builtins).
    pub options: LoadOptions,
    /// A colour map (sRGB) of the normal map's size, multiplying the diffuse term.
    pub color: Option<PathBuf>,
    /// A roughness map (linear) of the normal map's size, for the GGX lobe.
    pub roughness: Option<PathBuf>,
    /// Its channel; None: G of an RGB(A) image, the grey channel of a grey one.
    pub roughness_channel: Option<RoughnessChannel>,
    /// The roughness map holds gloss: r = 1 - value.
    pub gloss: bool,
}

impl MapSpec {
    /// A file path or `builtin:NAME[@WxH]`, default options, no colour map.
    pub fn new(spec: impl Into<String>) -> Self {
        MapSpec {
            spec: spec.into(),
            options: LoadOptions::default(),
            color: None,
            roughness: None,
            roughness_channel: None,
            gloss: false,
        }
    }

    /// The builtin surface `NAME` or `NAME@WxH`.
    pub fn builtin(name: &str) -> Self {
        MapSpec::new(format!("{BUILTIN_PREFIX}{name}"))
    }

    /// Names a builtin surface (not a file).
    pub fn is_builtin(&self) -> bool {
        builtin_part(&self.spec).is_some()
    }

    /// The files this spec reads (the map unless builtin, then the colour map and the
    /// roughness map): what an export must never write over.
    pub fn input_files(&self) -> Vec<PathBuf> {
        let mut v = Vec::new();
        if !self.is_builtin() {
            v.push(PathBuf::from(&self.spec));
        }
        v.extend(self.color.clone());
        v.extend(self.roughness.clone());
        v
    }

    /// The surface: the map read with the options, the colour map and the roughness map
    /// attached.
    pub fn open(&self) -> Result<Surface> {
        let mut surface = open(&self.spec, &self.options)?;
        if let Some(c) = &self.color {
            let cm = load_color_map(c)?;
            attach_color(&mut surface, cm, c)?;
        }
        if let Some(r) = &self.roughness {
            let rm = load_roughness_map(r, self.roughness_channel, self.gloss)?;
            attach_roughness(&mut surface, rm, r)?;
        }
        Ok(surface)
    }
}

impl Default for MapSpec {
    /// The default builtin surface.
    fn default() -> Self {
        MapSpec::builtin(DEFAULT_BUILTIN)
    }
}

/// Parses "WxH" (also "W" for a square), checked against the load limits.
fn parse_size(s: &str) -> Result<(usize, usize)> {
    let (w, h) = crate::parse::size(s).map_err(|e| {
        Error::invalid(format!(
            "bad size in a builtin name ({e}), e.g. builtin:tiles@512x512"
        ))
    })?;
    let (w, h) = (w as u64, h as u64);
    if w > MAX_SIDE || h > MAX_SIDE || w.saturating_mul(h) > MAX_TEXELS {
        return Err(Error::invalid(format!(
            "builtin size {w}x{h} is larger than the limit ({MAX_SIDE} per side, {MAX_TEXELS} texels)"
        )));
    }
    Ok((w as usize, h as usize))
}

/// Attaches a colour map to a surface; it must have the normal map's size. On a
/// mismatch the error names the colour file and both sizes.
pub fn attach_color(surface: &mut Surface, color: ColorMap, color_path: &Path) -> Result<()> {
    let n = &surface.normals;
    if color.width != n.width || color.height != n.height {
        return Err(Error::bad_file(
            color_path,
            format!(
                "the colour map is {}x{} texels but the normal map ({}) is {}x{}; they must be the same size",
                color.width, color.height, n.report.source, n.width, n.height
            ),
        ));
    }
    surface.albedo = Some(color);
    Ok(())
}

/// Attaches a roughness map to a surface; it must have the normal map's size. On a
/// mismatch the error names the roughness file and both sizes.
pub fn attach_roughness(
    surface: &mut Surface,
    roughness: RoughnessMap,
    roughness_path: &Path,
) -> Result<()> {
    let n = &surface.normals;
    if roughness.width != n.width || roughness.height != n.height {
        return Err(Error::bad_file(
            roughness_path,
            format!(
                "the roughness map is {}x{} texels but the normal map ({}) is {}x{}; they must be the same size",
                roughness.width, roughness.height, n.report.source, n.width, n.height
            ),
        ));
    }
    surface.roughness = Some(roughness);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_builtin_spec_reads_no_file() {
        let s = MapSpec::builtin("tiles@16x8");
        assert_eq!(s.spec, "builtin:tiles@16x8");
        assert!(s.is_builtin());
        assert!(s.input_files().is_empty());
        let surface = s.open().unwrap();
        assert_eq!((surface.normals.width, surface.normals.height), (16, 8));
        assert!(MapSpec::default().is_builtin());
    }

    #[test]
    fn a_file_spec_lists_its_inputs_and_names_a_missing_file() {
        let mut s = MapSpec::new("no/such/dir/normal.png");
        s.color = Some(PathBuf::from("no/such/dir/albedo.png"));
        assert!(!s.is_builtin());
        assert_eq!(
            s.input_files(),
            [
                PathBuf::from("no/such/dir/normal.png"),
                PathBuf::from("no/such/dir/albedo.png")
            ]
        );
        let e = s.open().unwrap_err().to_string();
        assert!(e.contains("normal.png"), "{e}");
        // A builtin's colour map is an input too, and is read after the surface.
        let mut b = MapSpec::builtin("tiles@8x8");
        b.color = Some(PathBuf::from("no/such/dir/albedo.png"));
        assert_eq!(b.input_files(), [PathBuf::from("no/such/dir/albedo.png")]);
        let e = b.open().unwrap_err().to_string();
        assert!(e.contains("albedo.png"), "{e}");
        // The roughness map is an input, read after the colour map.
        let mut r = MapSpec::builtin("tiles@8x8");
        r.roughness = Some(PathBuf::from("no/such/dir/rough.png"));
        assert_eq!(r.input_files(), [PathBuf::from("no/such/dir/rough.png")]);
        let e = r.open().unwrap_err().to_string();
        assert!(e.contains("rough.png"), "{e}");
    }

    #[test]
    fn a_roughness_map_of_another_size_is_refused() {
        let mut s = MapSpec::builtin("tiles@8x4").open().unwrap();
        let p = Path::new("maps/rough.png");
        let e = attach_roughness(&mut s, RoughnessMap::constant(4, 8, 0.5), p)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("maps/rough.png") && e.contains("4x8") && e.contains("8x4"),
            "{e}"
        );
        assert!(s.roughness.is_none());
        attach_roughness(&mut s, RoughnessMap::constant(8, 4, 0.5), p).unwrap();
        assert_eq!(s.roughness.as_ref().unwrap().at(7, 3), 0.5);
    }
}
