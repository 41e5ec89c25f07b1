//! Camera paths of the perspective view (MATH.md, "Motion: shimmer, measured"): frame t of
//! F moves the camera of a base view, and a path loops so that shimmer can be measured
//! over one loop.
//!
//! - `pan`: the texture moves under a fixed camera (the target moves by -t delta in level-0
//!   texels along x, delta = S W / F: S whole tiles a loop when the speed S is a whole
//!   number, which loops; otherwise driven by tau(t) = min(t, F - t), which loops too).
//! - `subpixel`: Lottes' loop, the camera shifted along its right vector by tau(t) s,
//!   s = 4 c D S / (F Y): the image centre moves 0 -> S pixels -> 0 (F = 8, S = 1 gives
//!   Lottes' quarter pixels).
//! - `dolly`: D_t = D_0 beta^tau(t), beta = 2^(S / 8): the level of detail sweeps
//!   log2 beta a frame, 2 levels over the default 32 frames.
//! - `orbit`: az_t = az_0 + 5 S t degrees; loops when 5 S F is a whole number of turns
//!   (the default 72 frames), else an open path.
//!
//! Every path keeps the light fixed in the plane's frame.

use super::camera::Perspective;
use glam::Vec2;

/// The kinds of camera path, by the names the command line and the app use.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum PathKind {
    #[default]
    Pan,
    Subpixel,
    Dolly,
    Orbit,
}

crate::parse::named_enum_parse!(PathKind, "camera path");

impl PathKind {
    pub const ALL: [PathKind; 4] = [
        PathKind::Pan,
        PathKind::Subpixel,
        PathKind::Dolly,
        PathKind::Orbit,
    ];

    pub fn name(self) -> &'static str {
        match self {
            PathKind::Pan => "pan",
            PathKind::Subpixel => "subpixel",
            PathKind::Dolly => "dolly",
            PathKind::Orbit => "orbit",
        }
    }

    /// The frame count a path has when none is given (one loop).
    pub fn default_frames(self) -> usize {
        match self {
            PathKind::Pan => 32,
            PathKind::Subpixel => 8,
            PathKind::Dolly => 32,
            PathKind::Orbit => 72,
        }
    }

    /// What the path shows, for the app and the docs.
    pub fn describe(self) -> &'static str {
        match self {
            PathKind::Pan => "the texture slides under a fixed camera, one tile a loop",
            PathKind::Subpixel => {
                "the camera shifts by up to one pixel and back (Lottes' loop): aliasing \
                 seen as the dependence on the sub-pixel phase"
            }
            PathKind::Dolly => "the camera moves in and out: the MIP level sweeps",
            PathKind::Orbit => "the camera turns around the target: the footprints turn",
        }
    }
}

/// The most frames a path may have.
pub const MAX_FRAMES: usize = 1024;

/// A camera path: its kind, its frame count F and its speed S (1 is the default).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CameraPath {
    pub kind: PathKind,
    pub frames: usize,
    pub speed: f32,
}

impl CameraPath {
    pub fn new(kind: PathKind, frames: usize, speed: f32) -> crate::Result<CameraPath> {
        let p = CameraPath {
            kind,
            frames,
            speed,
        };
        p.validate()?;
        Ok(p)
    }

    /// Frames in 2..=MAX_FRAMES (even where the path runs there and back), speed in
    /// (0, 64].
    pub fn validate(&self) -> crate::Result<()> {
        let name = self.kind.name();
        if !(2..=MAX_FRAMES).contains(&self.frames) {
            return Err(crate::Error::invalid(format!(
                "{name} path: --frames {} must be between 2 and {MAX_FRAMES}",
                self.frames
            )));
        }
        if self.ping_pong() && self.frames % 2 != 0 {
            return Err(crate::Error::invalid(format!(
                "{name} path: --frames {} must be even (the path runs there and back)",
                self.frames
            )));
        }
        if !(self.speed.is_finite() && self.speed > 0.0 && self.speed <= 64.0) {
            return Err(crate::Error::invalid(format!(
                "{name} path: --speed {} must be a number in (0, 64]",
                self.speed
            )));
        }
        Ok(())
    }

    /// Driven by tau(t) = min(t, F - t) (there and back).
    fn ping_pong(&self) -> bool {
        match self.kind {
            PathKind::Pan => self.speed.fract() != 0.0,
            PathKind::Subpixel | PathKind::Dolly => true,
            PathKind::Orbit => false,
        }
    }

    /// Frame F equals frame 0: the differences wrap around (t - 1 read mod F).
    pub fn loops(&self) -> bool {
        match self.kind {
            PathKind::Pan | PathKind::Subpixel | PathKind::Dolly => true,
            PathKind::Orbit => {
                let turns = 5.0 * self.speed as f64 * self.frames as f64 / 360.0;
                (turns - turns.round()).abs() < 1e-9
            }
        }
    }

    /// Every frame keeps each pixel's ray, footprint and half vector (pan and subpixel,
    /// up to the sub-pixel shift): the static/shimmer split is defined.
    pub fn fixed_geometry(&self) -> bool {
        matches!(self.kind, PathKind::Pan | PathKind::Subpixel) && self.loops()
    }

    fn tau(&self, t: usize) -> f32 {
        let t = t % self.frames;
        t.min(self.frames - t) as f32
    }

    /// The camera of frame `t` (mod F) of a path from `base`.
    pub fn camera(&self, base: &Perspective, t: usize) -> Perspective {
        let f = self.frames as f32;
        let mut cam = *base;
        match self.kind {
            PathKind::Pan => {
                // delta = S W / F level-0 texels a frame: the target moves by -t delta L / W
                // = -t S L / F world units along x.
                let steps = if self.ping_pong() {
                    self.tau(t)
                } else {
                    (t % self.frames) as f32
                };
                cam.target = base.target - Vec2::new(steps * self.speed * base.tile / f, 0.0);
            }
            PathKind::Subpixel => {
                let c = (base.fov_y_deg.to_radians() / 2.0).tan();
                let s = 4.0 * c * base.distance * self.speed / (f * base.height as f32);
                let az = base.azimuth_deg.to_radians();
                let right = Vec2::new(az.cos(), -az.sin());
                cam.target = base.target + right * (self.tau(t) * s);
            }
            PathKind::Dolly => {
                let beta = 2f32.powf(self.speed / 8.0);
                cam.distance = base.distance * beta.powf(self.tau(t));
            }
            PathKind::Orbit => {
                cam.azimuth_deg = base.azimuth_deg + 5.0 * self.speed * (t % self.frames) as f32;
            }
        }
        cam
    }

    /// Every frame's camera.
    pub fn cameras(&self, base: &Perspective) -> Vec<Perspective> {
        (0..self.frames).map(|t| self.camera(base, t)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn base() -> Perspective {
        Perspective {
            width: 64,
            height: 48,
            ..Perspective::default()
        }
    }

    /// A loop's frame F is its frame 0 (the camera itself, or for pan the texture one
    /// whole tile on), and frame 1 differs from frame 0.
    #[test]
    fn paths_loop() {
        let b = base();
        for kind in PathKind::ALL {
            let p = CameraPath::new(kind, kind.default_frames(), 1.0).unwrap();
            assert!(p.loops(), "{kind:?}");
            let (c0, c1) = (p.camera(&b, 0), p.camera(&b, 1));
            assert_ne!(c0, c1, "{kind:?}");
            let end = p.camera(&b, p.frames);
            assert_eq!(end, c0, "{kind:?}");
            if kind == PathKind::Pan {
                // F steps of one frame move the texture exactly one tile.
                let step = c0.target.x - c1.target.x;
                assert!((step * p.frames as f32 - b.tile).abs() < 1e-5, "{step}");
            }
        }
        // An orbit of 70 frames at 5 degrees is not a whole turn: an open path.
        assert!(!CameraPath::new(PathKind::Orbit, 70, 1.0).unwrap().loops());
    }

    /// The sub-pixel loop moves the image centre by 2 / F pixel a step, up to S pixels.
    #[test]
    fn the_subpixel_loop_moves_the_centre_one_pixel() {
        let b = base();
        let p = CameraPath::new(PathKind::Subpixel, 8, 1.0).unwrap();
        let mid = p.camera(&b, 4);
        // The target moved along the camera's right vector by s tau(4) = 2 c D / Y world
        // units; at depth D one world unit spans Y / (2 c D) pixels.
        let c = (b.fov_y_deg.to_radians() / 2.0).tan();
        let moved = (mid.target - b.target).length();
        let pixels = moved * b.height as f32 / (2.0 * c * b.distance);
        assert!((pixels - 1.0).abs() < 1e-5, "{pixels}");
    }

    #[test]
    fn bad_paths_are_refused_in_one_line() {
        for (kind, f, s) in [
            (PathKind::Pan, 1, 1.0),
            (PathKind::Subpixel, 7, 1.0),
            (PathKind::Dolly, 32, 0.0),
            (PathKind::Orbit, 72, f32::NAN),
            (PathKind::Pan, MAX_FRAMES + 1, 1.0),
        ] {
            let e = CameraPath::new(kind, f, s).unwrap_err().to_string();
            assert!(!e.contains('\n') && e.contains(kind.name()), "{e}");
        }
        assert_eq!("Dolly".parse::<PathKind>().unwrap(), PathKind::Dolly);
        assert!("spin".parse::<PathKind>().is_err());
    }
}
