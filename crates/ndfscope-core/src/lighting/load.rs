//! Where environments come from: OpenEXR and Radiance `.hdr` files, and the built-in
//! sky. [`Environment::from_spec`] reads "builtin:sky", "builtin:sky-nosun" or a path.

use super::image::{Environment, row_above_horizon, texel_solid_angle, uv_direction};
use crate::error::{Error, Result};
use crate::map::raster::{Samples, read_bytes, read_raster};
use glam::Vec3;
use std::io::Cursor;
use std::path::Path;

/// The prefix of the built-in environments.
pub const BUILTIN_SKY: &str = "builtin:sky";
/// The built-in sky without its sun (a smooth environment).
pub const BUILTIN_SKY_NOSUN: &str = "builtin:sky-nosun";
/// The size the built-in sky is made at (resample with [`Environment::resized`]).
pub const SKY_SIZE: (usize, usize) = (256, 128);

/// The built-in sky's sun: the direction of [`crate::lobes::Shading`]'s default light,
/// normalize(-0.4, 0.3, 0.866) (elevation 60 degrees, azimuth 143.13 degrees from +x
/// towards +y), so that the default view sees its mirror reflection.
pub fn sun_direction() -> Vec3 {
    Vec3::new(-0.4, 0.3, 0.866).normalize()
}
/// Angular radius of the sun's disc, degrees.
pub const SUN_RADIUS_DEG: f64 = 2.0;
/// Radiance of the sky at the zenith, at the horizon and of the ground (below it).
pub const SKY_ZENITH: Vec3 = Vec3::new(0.05, 0.10, 0.25);
pub const SKY_HORIZON: Vec3 = Vec3::new(0.20, 0.22, 0.25);
pub const SKY_GROUND: Vec3 = Vec3::new(0.05, 0.045, 0.04);

/// Ratio of width to height accepted for an equirectangular file (2:1 up to rounding
/// and a little more).
const ASPECT_RANGE: (f64, f64) = (1.5, 2.5);

impl Environment {
    /// "builtin:sky", "builtin:sky-nosun" or the path of an OpenEXR or Radiance `.hdr`
    /// file.
    pub fn from_spec(spec: &str) -> Result<Environment> {
        let t = spec.trim();
        match t {
            BUILTIN_SKY => Ok(Environment::sky(SKY_SIZE.0, SKY_SIZE.1, true)),
            BUILTIN_SKY_NOSUN => Ok(Environment::sky(SKY_SIZE.0, SKY_SIZE.1, false)),
            _ if t.starts_with("builtin:") => Err(Error::invalid(format!(
                "unknown environment '{t}' (built in: {BUILTIN_SKY}, {BUILTIN_SKY_NOSUN})"
            ))),
            _ => Environment::load(Path::new(t)),
        }
    }

    /// The built-in sky at `w` x `h` (see the constants of this module):
    /// - sky, z > 0: SKY_HORIZON + (SKY_ZENITH - SKY_HORIZON) z, linear in z = cos theta;
    /// - ground, z <= 0: SKY_GROUND (clipped away by every use, shown in pictures);
    /// - with `sun`: a white disc of angular radius [`SUN_RADIUS_DEG`] at
    ///   [`sun_direction`], added to the sky, of total power sum E dOmega = (1, 1, 1)
    ///   exactly (the directional light's intensity 1; radiance 1 / (2 pi (1 - cos 2
    ///   degrees)) = 261.3 inside the disc). Each texel near the sun gets the fraction of
    ///   16 x 16 area-uniform sub-samples (in u and cos theta) that fall in the disc;
    ///   then the sun's texels are scaled so that its power is exactly 1 (and with no
    ///   sub-sample in the disc, all of it goes to the texel of the sun's centre).
    ///
    /// The sky is evaluated at each texel's centre direction. Clamped to at least 1x1.
    pub fn sky(w: usize, h: usize, sun: bool) -> Environment {
        let (w, h) = (w.max(1), h.max(1));
        let mut texels = Vec::with_capacity(w * h);
        for j in 0..h {
            for i in 0..w {
                let d = super::image::texel_direction(w, h, i, j);
                texels.push(if row_above_horizon(h, j) {
                    SKY_HORIZON + (SKY_ZENITH - SKY_HORIZON) * d.z.max(0.0)
                } else {
                    SKY_GROUND
                });
            }
        }
        if sun {
            add_sun(&mut texels, w, h);
        }
        let name = if sun { BUILTIN_SKY } else { BUILTIN_SKY_NOSUN };
        let source = if (w, h) == SKY_SIZE {
            name.to_string()
        } else {
            format!("{name} at {w}x{h}")
        };
        Environment::new(w, h, texels, source).expect("the built-in sky is well formed")
    }

    /// An OpenEXR or Radiance `.hdr` file, found by its content (the signature), not its
    /// extension. Errors name the file and say what is wrong: unreadable, neither
    /// format, damaged, too large (the maps' limits), or not about twice as wide as tall
    /// (an equirectangular image is 2:1; between 1.5 and 2.5 is accepted). One channel
    /// is read as grey; NaN, infinite and negative values become 0, counted in
    /// [`Environment::repaired`] and said in [`Environment::source`].
    pub fn load(path: &Path) -> Result<Environment> {
        Self::from_bytes(path, &read_bytes(path)?)
    }

    /// [`Environment::load`] of a file's bytes already read (`path` names it in errors).
    pub fn from_bytes(path: &Path, bytes: &[u8]) -> Result<Environment> {
        let (w, h, texels, format) =
            if bytes.starts_with(b"#?RADIANCE") || bytes.starts_with(b"#?RGBE") {
                let (w, h, t) = read_hdr(path, bytes)?;
                (w, h, t, "Radiance HDR")
            } else if bytes.starts_with(&[0x76, 0x2f, 0x31, 0x01]) {
                let (w, h, t) = read_exr(path, bytes)?;
                (w, h, t, "OpenEXR")
            } else if bytes.is_empty() {
                return Err(Error::bad_file(path, "the file is empty"));
            } else {
                return Err(Error::bad_file(
                    path,
                    "not an HDR environment: the content is neither OpenEXR nor Radiance .hdr \
                 (an environment is linear radiance; 8-bit images are not accepted)",
                ));
            };
        let aspect = w as f64 / h as f64;
        if !(ASPECT_RANGE.0..=ASPECT_RANGE.1).contains(&aspect) {
            return Err(Error::bad_file(
                path,
                format!(
                    "the image is {w}x{h}: an equirectangular environment is twice as wide \
                     as it is tall (2:1; {}..{} accepted)",
                    ASPECT_RANGE.0, ASPECT_RANGE.1
                ),
            ));
        }
        let mut env = Environment::new(w, h, texels, path.display().to_string())
            .map_err(|e| Error::bad_file(path, e.to_string()))?;
        env.source = format!("{} ({format}, {w}x{h})", path.display());
        if env.repaired > 0 {
            env.source.push_str(&format!(
                "; {} NaN, infinite or negative values set to 0",
                env.repaired
            ));
        }
        Ok(env)
    }
}

/// Adds the sun's disc to the sky (see [`Environment::sky`]).
fn add_sun(texels: &mut [Vec3], w: usize, h: usize) {
    const SUB: usize = 16;
    let s = sun_direction();
    let cos_r = SUN_RADIUS_DEG.to_radians().cos();
    // A texel is tested when its centre is within the disc's radius plus its diagonal.
    let texel_diag = (2.0 * std::f64::consts::PI / w as f64).hypot(std::f64::consts::PI / h as f64);
    let reach = (SUN_RADIUS_DEG.to_radians() + texel_diag)
        .min(std::f64::consts::PI)
        .cos();
    let mut frac = vec![0.0f64; w * h];
    let mut power = 0.0f64;
    for j in 0..h {
        let (ct, cb) = (
            super::image::row_edge_cos(h, j),
            super::image::row_edge_cos(h, j + 1),
        );
        for i in 0..w {
            let c = super::image::texel_direction(w, h, i, j);
            if (c.dot(s) as f64) < reach {
                continue;
            }
            let mut hits = 0usize;
            for a in 0..SUB {
                let u = (i as f64 + (a as f64 + 0.5) / SUB as f64) / w as f64;
                for b in 0..SUB {
                    let z = ct + (cb - ct) * (b as f64 + 0.5) / SUB as f64;
                    let d = uv_direction(u, z.clamp(-1.0, 1.0).acos() / std::f64::consts::PI);
                    if d.dot(s) as f64 >= cos_r {
                        hits += 1;
                    }
                }
            }
            let f = hits as f64 / (SUB * SUB) as f64;
            frac[j * w + i] = f;
            power += f * texel_solid_angle(w, h, j);
        }
    }
    if power <= 0.0 {
        // A sun smaller than every sub-sample: all of it in the texel of its centre.
        let (u, v) = super::image::direction_uv(s);
        let i = ((u * w as f64) as usize).min(w - 1);
        let j = ((v * h as f64) as usize).min(h - 1);
        frac[j * w + i] = 1.0;
        power = texel_solid_angle(w, h, j);
    }
    for (t, f) in texels.iter_mut().zip(&frac) {
        if *f > 0.0 {
            *t += Vec3::splat((f / power) as f32);
        }
    }
}

/// A Radiance `.hdr` file (RGBE) as linear RGB.
fn read_hdr(path: &Path, bytes: &[u8]) -> Result<(usize, usize, Vec<Vec3>)> {
    use image::ImageDecoder;
    let err = |e: image::ImageError| {
        Error::bad_file(
            path,
            format!("cannot decode the Radiance HDR image (damaged or cut short?): {e}"),
        )
    };
    let dec = image::codecs::hdr::HdrDecoder::new(Cursor::new(bytes)).map_err(err)?;
    let (w, h) = dec.dimensions();
    crate::map::load::check_size(path, w as u64, h as u64)?;
    let img = image::DynamicImage::from_decoder(dec).map_err(err)?;
    let rgb = img.into_rgb32f();
    let texels = rgb
        .into_raw()
        .chunks_exact(3)
        .map(|c| Vec3::new(c[0], c[1], c[2]))
        .collect();
    Ok((w as usize, h as usize, texels))
}

/// An OpenEXR file's first layer as linear RGB (one channel: grey), through the maps'
/// OpenEXR reader (its size and memory checks).
fn read_exr(path: &Path, bytes: &[u8]) -> Result<(usize, usize, Vec<Vec3>)> {
    let r = read_raster(path, bytes)?;
    let Samples::F32(v) = &r.samples else {
        return Err(Error::bad_file(
            path,
            "the OpenEXR image holds no float data",
        ));
    };
    let s = r.stride;
    let texels = v
        .chunks_exact(s)
        .map(|c| match s {
            1 | 2 => Vec3::splat(c[0]),
            _ => Vec3::new(c[0], c[1], c[2]),
        })
        .collect();
    Ok((r.width, r.height, texels))
}
