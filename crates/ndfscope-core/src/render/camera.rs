//! The views: texel-aligned (one pixel = one texel of a MIP level) and a perspective
//! view of the tiled plane seen at a grazing angle.

use glam::{Vec2, Vec3};

/// A pinhole camera over the plane z = 0, on which the map tiles with period `tile`
/// world units (map x along +x, map rows along -y: row 0 is up the image, +y).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Perspective {
    /// Image size in pixels.
    pub width: usize,
    pub height: usize,
    /// Angle of the view axis above the plane, degrees (small = grazing).
    pub elevation_deg: f32,
    /// Rotation of the camera about the plane normal, degrees.
    pub azimuth_deg: f32,
    /// Distance from the eye to the point looked at, world units.
    pub distance: f32,
    /// Vertical field of view, degrees.
    pub fov_y_deg: f32,
    /// World units per repetition of the map.
    pub tile: f32,
    /// The point looked at, on the plane.
    pub target: Vec2,
    /// Anisotropic filtering of the methods' lookups: the most probes per pixel, one of
    /// 1, 2, 4, 8, 16 (1 = isotropic trilinear); see [`crate::render::aniso`].
    #[serde(default = "one")]
    pub aniso: u32,
    /// The kernel of the methods' lookups (and of the footprint-matched reference).
    #[serde(default)]
    pub lookup: Lookup,
    /// The pixel filter of the supersampled reference.
    #[serde(default)]
    pub pixel_filter: PixelFilter,
}

/// The kernel a method's lookup takes in the perspective view.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum Lookup {
    /// Up to `aniso` trilinear probes along the footprint's major axis, in software
    /// (EXT_texture_filter_anisotropic's reference rule, [`crate::render::aniso`]).
    #[default]
    Probes,
    /// An elliptical Gaussian over the MIP pyramid (Heckbert 1989), the pixel's Gaussian
    /// filter mapped to the texture, eccentricity clamped to `aniso` ([`crate::render::ewa`]).
    Ewa,
    /// The GPU sampler's own trilinear and anisotropic filtering (`anisotropy_clamp` =
    /// `aniso`), one filtered fetch per texture, for methods whose parameters filter
    /// linearly; on the GPU renderer only. The CPU and the footprint-matched reference
    /// take the probes of the rule the hardware approximates in its place, and methods
    /// that blend evaluated lobes keep the probes.
    Hardware,
}

impl Lookup {
    pub const ALL: [Lookup; 3] = [Lookup::Probes, Lookup::Ewa, Lookup::Hardware];

    /// The name on the command line and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            Lookup::Probes => "probes",
            Lookup::Ewa => "ewa",
            Lookup::Hardware => "hardware",
        }
    }

    /// What it is, in words, for figures and labels.
    pub fn describe(self, aniso: u32) -> String {
        match (self, aniso) {
            (Lookup::Probes, 1) => "trilinear".into(),
            (Lookup::Probes, n) => format!("trilinear, up to {n} anisotropic probes"),
            (Lookup::Ewa, n) => format!("EWA (elliptical Gaussian, eccentricity up to {n})"),
            (Lookup::Hardware, 1) => "the GPU sampler's trilinear".into(),
            (Lookup::Hardware, n) => format!("the GPU sampler's trilinear, anisotropy {n}"),
        }
    }
}

/// The weight over the pixel of the supersampled reference (the seed's w: any weight
/// that integrates to 1 over the pixel's neighbourhood).
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum PixelFilter {
    /// Uniform over the pixel's square.
    #[default]
    Box,
    /// Isotropic Gaussian of standard deviation [`GAUSSIAN_SIGMA`] pixels about the
    /// pixel centre, truncated at radius [`GAUSSIAN_RADIUS`] (2 sigma): weight
    /// exp(-2 r^2) for r < 1 pixel, the weight EWA lookups use.
    Gaussian,
}

/// The Gaussian pixel filter's standard deviation, pixels.
pub const GAUSSIAN_SIGMA: f32 = 0.5;
/// The Gaussian pixel filter's radius of truncation, pixels.
pub const GAUSSIAN_RADIUS: f32 = 1.0;

impl PixelFilter {
    pub const ALL: [PixelFilter; 2] = [PixelFilter::Box, PixelFilter::Gaussian];

    pub fn name(self) -> &'static str {
        match self {
            PixelFilter::Box => "box",
            PixelFilter::Gaussian => "gaussian",
        }
    }

    /// The square the filter's samples fall in, as pixel offsets from the pixel's
    /// corner: [0, 1] for the box, the centre +- the radius for the Gaussian.
    pub fn support(self) -> (f32, f32) {
        match self {
            PixelFilter::Box => (0.0, 1.0),
            PixelFilter::Gaussian => (0.5 - GAUSSIAN_RADIUS, 0.5 + GAUSSIAN_RADIUS),
        }
    }

    /// A point of the unit square (stratified samples) moved to the filter's
    /// distribution: pixel coordinates relative to the pixel's corner. Box: itself.
    /// Gaussian: polar inversion of the truncated Gaussian, r = sigma sqrt(-2 ln(1 - u
    /// (1 - exp(-R^2 / (2 sigma^2))))), theta = 2 pi v, about the centre (0.5, 0.5);
    /// strata of the square stay strata of the disc.
    #[inline]
    pub fn warp(self, q: Vec2) -> Vec2 {
        match self {
            PixelFilter::Box => q,
            PixelFilter::Gaussian => {
                let s2 = GAUSSIAN_SIGMA * GAUSSIAN_SIGMA;
                let tail = 1.0 - (-GAUSSIAN_RADIUS * GAUSSIAN_RADIUS / (2.0 * s2)).exp();
                let r = (-2.0 * s2 * (1.0 - q.x * tail).ln()).max(0.0).sqrt();
                let th = std::f32::consts::TAU * q.y;
                Vec2::new(0.5 + r * th.cos(), 0.5 + r * th.sin())
            }
        }
    }
}

crate::parse::named_enum_parse!(Lookup, "lookup");
crate::parse::named_enum_parse!(PixelFilter, "pixel filter");

fn one() -> u32 {
    1
}

impl Default for Perspective {
    fn default() -> Self {
        Perspective {
            width: 512,
            height: 512,
            elevation_deg: 20.0,
            azimuth_deg: 0.0,
            distance: 4.0,
            fov_y_deg: 50.0,
            tile: 1.0,
            target: Vec2::ZERO,
            aniso: 1,
            lookup: Lookup::Probes,
            pixel_filter: PixelFilter::Box,
        }
    }
}

/// A hit of a pixel ray on the plane.
#[derive(Clone, Copy, Debug)]
pub struct Hit {
    /// Level-0 texel coordinates (continuous, not wrapped): x = column, y = row.
    pub texel: Vec2,
    /// Unit direction from the point towards the eye.
    pub to_eye: Vec3,
}

impl Perspective {
    pub fn validate(&self) -> crate::Result<()> {
        let ok = self.width >= 1
            && self.height >= 1
            && self.width <= 8192
            && self.height <= 8192
            && self.elevation_deg > 0.0
            && self.elevation_deg <= 90.0
            && self.distance > 0.0
            && self.distance.is_finite()
            && self.fov_y_deg > 0.0
            && self.fov_y_deg < 170.0
            && self.tile > 0.0
            && self.tile.is_finite()
            && self.target.is_finite()
            && crate::render::aniso::ANISO_LEVELS.contains(&self.aniso);
        if ok {
            Ok(())
        } else {
            Err(crate::Error::invalid(format!(
                "bad perspective view: size {}x{} (1..=8192), elevation {} (0..90], distance {} (>0), fov {} (0..170), tile {} (>0)",
                self.width,
                self.height,
                self.elevation_deg,
                self.distance,
                self.fov_y_deg,
                self.tile
            )))
        }
    }

    /// This camera as the pixel reference sees it: the methods' lookup and anisotropy
    /// do not change the reference (its pixel filter does).
    pub fn reference_camera(&self) -> Perspective {
        Perspective {
            aniso: 1,
            lookup: Lookup::Probes,
            ..*self
        }
    }

    /// Eye position and the camera frame (right, up, forward).
    pub fn frame(&self) -> (Vec3, Vec3, Vec3, Vec3) {
        let el = self.elevation_deg.to_radians();
        let az = self.azimuth_deg.to_radians();
        // Looking along +y (up the map) when azimuth is 0.
        let horiz = Vec3::new(az.sin(), az.cos(), 0.0);
        let forward = (horiz * el.cos() - Vec3::Z * el.sin()).normalize();
        let target = self.target.extend(0.0);
        let eye = target - forward * self.distance;
        let right = forward.cross(Vec3::Z).normalize_or(Vec3::X);
        let up = right.cross(forward);
        (eye, right, up, forward)
    }

    /// Where the ray through image point (px, py) (pixels, y down, continuous) meets the
    /// plane, for a map of `map_w` x `map_h` texels; None above the horizon.
    pub fn hit(&self, px: f32, py: f32, map_w: usize, map_h: usize) -> Option<Hit> {
        let (eye, right, up, forward) = self.frame();
        self.hit_with(eye, right, up, forward, px, py, map_w, map_h)
    }

    /// The unit direction of the ray through image point (px, py) (pixels, y down,
    /// continuous) in the camera frame (right, up, forward) of [`Perspective::frame`].
    #[inline]
    pub fn ray_dir(&self, right: Vec3, up: Vec3, forward: Vec3, px: f32, py: f32) -> Vec3 {
        let t = (self.fov_y_deg.to_radians() * 0.5).tan();
        let aspect = self.width as f32 / self.height as f32;
        let sx = (2.0 * px / self.width as f32 - 1.0) * t * aspect;
        let sy = (1.0 - 2.0 * py / self.height as f32) * t;
        (forward + right * sx + up * sy).normalize()
    }

    #[allow(clippy::too_many_arguments)]
    #[inline]
    pub fn hit_with(
        &self,
        eye: Vec3,
        right: Vec3,
        up: Vec3,
        forward: Vec3,
        px: f32,
        py: f32,
        map_w: usize,
        map_h: usize,
    ) -> Option<Hit> {
        let dir = self.ray_dir(right, up, forward, px, py);
        if dir.z > -1e-6 {
            return None;
        }
        let s = -eye.z / dir.z;
        let p = eye + dir * s;
        let texel = Vec2::new(
            p.x / self.tile * map_w as f32,
            -p.y / self.tile * map_h as f32,
        );
        Some(Hit {
            texel,
            to_eye: (eye - p).normalize(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Gaussian pixel filter's samples: within its radius of the centre, with the
    /// truncated Gaussian's mean squared radius. For density exp(-r^2 / (2 s^2)) on
    /// r < R, E[r^2] = 2 s^2 - R^2 e / (1 - e), e = exp(-R^2 / (2 s^2)) (0.2716 for
    /// s = 1/2, R = 1); 4096 N-rooks samples give it to about 0.003 (the stratified
    /// estimate's spread is far smaller than the i.i.d. 0.2 / 64), so 0.01 is safe.
    #[test]
    fn gaussian_pixel_filter_samples_its_distribution() {
        let mut rng = crate::numerics::rng::Rng::new(3);
        let mut pts = Vec::new();
        crate::render::ground_truth::stratified_samples(4096, &mut rng, &mut pts);
        let (s, r) = (GAUSSIAN_SIGMA, GAUSSIAN_RADIUS);
        let e = (-r * r / (2.0 * s * s)).exp();
        let expect = 2.0 * s * s - r * r * e / (1.0 - e);
        let mut mean_r2 = 0.0f64;
        let mut mean = Vec2::ZERO;
        for q in &pts {
            assert_eq!(PixelFilter::Box.warp(*q), *q);
            let p = PixelFilter::Gaussian.warp(*q) - Vec2::splat(0.5);
            assert!(p.length() <= r + 1e-5, "{p}");
            mean_r2 += p.length_squared() as f64 / pts.len() as f64;
            mean += p / pts.len() as f32;
        }
        assert!(
            (mean_r2 - expect as f64).abs() < 0.01,
            "{mean_r2} vs {expect}"
        );
        assert!(mean.length() < 0.01, "{mean}");
    }

    #[test]
    fn lookups_and_filters_parse_by_name() {
        for l in Lookup::ALL {
            assert_eq!(l.name().parse::<Lookup>().unwrap(), l);
        }
        for f in PixelFilter::ALL {
            assert_eq!(f.name().parse::<PixelFilter>().unwrap(), f);
        }
        let e = "bilinear".parse::<Lookup>().unwrap_err().to_string();
        assert!(e.contains("probes, ewa, hardware"), "{e}");
    }
}
