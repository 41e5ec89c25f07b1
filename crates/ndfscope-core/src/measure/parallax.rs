//! The parallax and masking figures the command line (and the app) read, as MATH.md's
//! "Parallax and masking towards the viewer" defines them: the wiring of the parallax's
//! pieces to the surface, its shading and its camera, which the parallax cannot hold
//! (it sits below the renderer and the measures in lib.rs's order).
//!
//! - [`Relief`]: the heights the shadows read ([`Heights::of_map`]: a height map's, the
//!   one beside a normal map with its strength fitted, else integrated from the normals)
//!   as a [`HeightField`] (their mean removed), times a relief factor (0: the base plane,
//!   today's images).
//! - [`texel_aligned`]: at level k for a distant view v (the shading's), A by S x S rays
//!   a texel ([`Landing`]), the level-0 shading ([`level0_shading`]: the per-texel
//!   shading today's texel-aligned ground truth reduces, l and h from the shading), GT_k
//!   from it by the same steps, GT*_k and the split ([`split()`]) with its figures
//!   ([`SplitFigures`]) and the seen area's ([`SeenArea`]); [`TexelAligned::method`]
//!   puts a method's image against GT*_k beside GT_k.
//! - [`march_seconds`]: what marching every texel's rays costs, from a probe, said before
//!   the work starts.
//! - [`eye_reference`]: the perspective P* marched from the eye beside P, and P* - P per
//!   sample, from the pixel reference's own samples and seeds
//!   ([`pixel_reference`](crate::measure::reference::pixel_reference)), so that P is that
//!   reference bit for bit, and at strength 0 so is P*.
//!
//! "a vs b" is a's relative RMSE against b as the reference ([`rel_rmse`]), MATH.md's
//! reading of "m vs GT".

use web_time::Instant;

use glam::{DVec2, Vec3};
use rayon::prelude::*;

use crate::Result;
use crate::lobes::Shading;
use crate::lobes::brdf::half_vector;
use crate::map::{LoadOptions, NormalMap};
use crate::measure::metrics;
use crate::measure::noisy::Noisy;
use crate::measure::reference::PixelReference;
use crate::parallax::{
    EyeSample, HeightField, Landing, MarchSettings, PixelSamples, Ray, Split, SplitFigures,
    TexelUnits, eye_halves, march, ray_origins, split,
};
use crate::planes::Planes;
use crate::pyramid;
use crate::render::{
    Perspective, Prepared, Rng, kernel_bounded, pixel_hash, shade_texel, stratified_samples,
};
use crate::shadows::Heights;

/// "a vs b": `a`'s relative RMSE against the reference `b` (b's RMS the denominator).
pub fn rel_rmse(a: &Planes, b: &Planes) -> f64 {
    metrics::compare(b, a).rel_rmse
}

/// The heights a view's rays land on: the shadows' heights, their mean removed, times a
/// relief factor.
#[derive(Clone, Debug)]
pub struct Relief {
    /// The heights as the shadows read them (their source, a height map's strength and
    /// the residual against the normals).
    pub heights: Heights,
    /// The factor the heights are multiplied by (1: as read; 0: the base plane).
    pub factor: f32,
    /// The heights times `factor`, their mean removed (H_lo, H_hi, Dx, Dy).
    pub field: HeightField,
}

impl Relief {
    /// The relief of `heights` times `factor`; at 1 the field is
    /// [`HeightField::from_heights`]'s itself.
    pub fn new(heights: Heights, factor: f32) -> Relief {
        let field = HeightField::from_heights(&heights);
        let field = if factor == 1.0 {
            field
        } else {
            field.scaled(factor)
        };
        Relief {
            heights,
            factor,
            field,
        }
    }

    /// The relief of a map as it was opened (`spec` with `opts`, its normals `normals`),
    /// with the heights [`Heights::of_map`] reads for the shadows, times `factor`.
    pub fn of_map(
        spec: &str,
        opts: &LoadOptions,
        normals: &NormalMap,
        factor: f32,
    ) -> Result<Relief> {
        Ok(Relief::new(Heights::of_map(spec, opts, normals)?, factor))
    }
}

/// Whether `v` looks straight down (v.xy = 0): every ray then lands at its own point,
/// z* = H(y), x* = y, and the parallax and masking vanish (GT* = GT).
pub fn straight_down(v: Vec3) -> bool {
    v.x == 0.0 && v.y == 0.0
}

/// The level-0 shading every texel-aligned truth reduces, row-major: each texel with
/// its own normal, albedo, roughness (and visibility where `p` is shadowed), at the
/// shading's l and h = normalize(l + v): the values today's
/// [`ground_truth_texel_aligned`](crate::render::ground_truth_texel_aligned) reduces.
pub fn level0_shading(p: &Prepared, s: &Shading) -> Vec<Vec3> {
    let (l, h) = (s.l(), s.h());
    let w = p.map.width;
    (0..w * p.map.height)
        .into_par_iter()
        .map(|i| shade_texel(p, i % w, i / w, l, h, s))
        .collect()
}

/// The seen area a(x') of the level-0 texels over the tile (units of one texel's base
/// area).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct SeenArea {
    /// Its mean: 1 up to rounding (every ray lands somewhere).
    pub mean: f64,
    pub min: f64,
    pub max: f64,
    /// The level-0 texels no ray lands in (a = 0), and the map's texels.
    pub hidden: usize,
    pub texels: usize,
}

impl SeenArea {
    /// The figures of the seen areas `a`.
    pub fn of(a: &[f64]) -> SeenArea {
        let n = a.len().max(1) as f64;
        SeenArea {
            mean: a.iter().sum::<f64>() / n,
            min: a.iter().copied().fold(f64::INFINITY, f64::min),
            max: a.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            hidden: a.iter().filter(|&&v| v == 0.0).count(),
            texels: a.len(),
        }
    }

    /// The fraction of the level-0 texels that are hidden.
    pub fn hidden_fraction(&self) -> f64 {
        self.hidden as f64 / self.texels.max(1) as f64
    }
}

/// The texel-aligned truth with parallax and masking at one level and view, with
/// today's and the split.
#[derive(Clone, Debug)]
pub struct TexelAligned {
    /// A(x, x') of the view.
    pub landing: Landing,
    /// The level-0 shading ([`level0_shading`]).
    pub shade: Vec<Vec3>,
    /// Today's GT_k: `R_k[shade]`, [`ground_truth_texel_aligned`]'s bit for bit.
    ///
    /// [`ground_truth_texel_aligned`]: crate::render::ground_truth_texel_aligned
    pub gt: Planes,
    /// GT*_k (`split.truth`), GT^shift_k, GT^vis_k and the offsets.
    pub split: Split,
    /// The split's figures against GT_k.
    pub figures: SplitFigures,
    /// The seen area's figures.
    pub seen: SeenArea,
    /// The wall time of building A, seconds.
    pub landing_seconds: f64,
}

/// One method's image against the truth with parallax and against today's.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct MethodFigures {
    /// rel_rmse(m vs GT*_k).
    pub rel_rmse: f64,
    /// The RMSE of m against GT*_k (the numerator of `rel_rmse`).
    pub rmse: f64,
    /// rel_rmse(m vs GT_k): today's figure.
    pub rel_rmse_vs_gt: f64,
}

impl TexelAligned {
    /// GT*_k.
    pub fn truth(&self) -> &Planes {
        &self.split.truth
    }

    /// A method's level-k image `m` against GT*_k and GT_k.
    pub fn method(&self, m: &Planes) -> MethodFigures {
        let star = metrics::compare(self.truth(), m);
        MethodFigures {
            rel_rmse: star.rel_rmse,
            rmse: star.rmse,
            rel_rmse_vs_gt: rel_rmse(m, &self.gt),
        }
    }
}

/// Level `k` of the texel-aligned view with parallax and masking of `p` shaded by `s`,
/// towards the distant viewer `s.v()`, over `field` (`p`'s size): A by
/// `rays_per_side`^2 rays a texel marched with the default [`MarchSettings`], the
/// level-0 shading, GT_k (`R_k` of it by [`pyramid::level_of`], as today's), and the
/// split with its figures.
///
/// Panics unless v.z > 0, `rays_per_side` >= 1, `field` has `p`'s size and `k` is one
/// of `p`'s levels.
pub fn texel_aligned(
    p: &Prepared,
    s: &Shading,
    field: &HeightField,
    k: usize,
    rays_per_side: usize,
) -> TexelAligned {
    let (w, h) = (p.map.width, p.map.height);
    assert_eq!((field.width, field.height), (w, h), "the heights' size");
    let t = Instant::now();
    let landing = Landing::new(field, s.v(), rays_per_side, &MarchSettings::default());
    let landing_seconds = t.elapsed().as_secs_f64();
    let shade = level0_shading(p, s);
    let gt = pyramid::level_of((w, h), k, 3, |x, y, out| {
        out.copy_from_slice(&shade[y * w + x].to_array())
    });
    let split = split(&landing, &p.footprints, &shade, &gt, k);
    let figures = split.figures(&gt, rel_rmse);
    let seen = SeenArea::of(&landing.seen_area());
    TexelAligned {
        landing,
        shade,
        gt,
        split,
        figures,
        seen,
        landing_seconds,
    }
}

/// The rays [`march_seconds`] times.
pub const PROBE_RAYS: usize = 4096;

/// The wall time, all cores together, of marching the `rays_per_side`^2 rays of every
/// level-0 texel of `field` towards `v` with `settings`: from a probe of the rays of
/// texels spread evenly over the tile (every n-th: [`PROBE_RAYS`] rays, or one texel's
/// where a texel has more), on one thread, the faster of two runs, divided by rayon's
/// threads. A ray's cost is its
/// steps, (H_hi - H_lo) cot e_v / Delta, which the probe's rays share with the tile's.
///
/// Panics unless v.z > 0 and `rays_per_side` >= 1.
pub fn march_seconds(
    field: &HeightField,
    v: Vec3,
    rays_per_side: usize,
    settings: &MarchSettings,
) -> f64 {
    let per_texel = rays_per_side * rays_per_side;
    let texels = field.width * field.height;
    let probe = (PROBE_RAYS / per_texel).clamp(1, texels);
    let base = Ray::new(DVec2::ZERO, v);
    let run = || {
        let t = Instant::now();
        let mut z = 0.0;
        for j in 0..probe {
            let x = j * texels / probe;
            for y in ray_origins(x % field.width, x / field.width, rays_per_side) {
                z += march(field, &Ray { y, ..base }, settings).z;
            }
        }
        std::hint::black_box(z);
        t.elapsed().as_secs_f64()
    };
    let best = run().min(run());
    best / (probe * per_texel) as f64 * (texels * per_texel) as f64
        / rayon::current_num_threads().max(1) as f64
}

/// The pixel reference's samples of one camera, seed and shading, as the parallax's
/// perspective reference takes them.
struct CameraSamples<'a> {
    p: &'a Prepared,
    s: &'a Shading,
    cam: &'a Perspective,
    frame: (Vec3, Vec3, Vec3, Vec3),
    seed: u64,
}

impl PixelSamples for CameraSamples<'_> {
    fn bounded(&self, px: usize, py: usize) -> bool {
        let (mw, mh) = (self.p.map.width, self.p.map.height);
        kernel_bounded(self.cam, px as f32 + 0.5, py as f32 + 0.5, mw, mh)
    }

    /// As [`pixel_reference_halves`](crate::measure::reference::pixel_reference_halves)
    /// draws them: the same generator per pixel and half, the same warp and hits.
    fn samples(&self, px: usize, py: usize, part: u64, n: usize, out: &mut Vec<Option<EyeSample>>) {
        let mut rng =
            Rng::new(self.seed ^ part.wrapping_mul(0xD1B5_4A32_D192_ED03) ^ pixel_hash(px, py));
        let mut pts = Vec::with_capacity(n);
        stratified_samples(n, &mut rng, &mut pts);
        let (eye, right, up, forward) = self.frame;
        let (mw, mh) = (self.p.map.width, self.p.map.height);
        out.extend(pts.iter().map(|q| {
            let q = self.cam.pixel_filter.warp(*q);
            let (fx, fy) = (px as f32 + q.x, py as f32 + q.y);
            self.cam
                .hit_with(eye, right, up, forward, fx, fy, mw, mh)
                .map(|h| EyeSample {
                    texel: h.texel,
                    to_eye: h.to_eye,
                })
        }));
    }

    fn shade(&self, x: usize, y: usize, to_eye: Vec3) -> Vec3 {
        let l = self.s.l();
        shade_texel(self.p, x, y, l, half_vector(l, to_eye), self.s)
    }
}

/// The perspective reference marched from the eye, beside today's.
#[derive(Clone, Debug)]
pub struct EyeReference {
    /// P*: each sample shades the level-0 texel holding its visible point x*.
    pub star: Noisy,
    /// P* - P, per sample (shade at x* minus shade at y), with its own variance.
    pub difference: Noisy,
    /// P with its horizon and spp: [`pixel_reference`]'s bit for bit.
    ///
    /// [`pixel_reference`]: crate::measure::reference::pixel_reference
    pub plain: PixelReference,
    /// Samples marched (those of the pixels whose kernel is bounded), those whose
    /// landing texel is not the one under y, and the march's samples of g over them.
    pub marched: usize,
    pub moved: usize,
    pub steps: usize,
}

impl EyeReference {
    /// The fraction of the marched samples that moved to another texel.
    pub fn moved_fraction(&self) -> f64 {
        self.moved as f64 / self.marched.max(1) as f64
    }
}

/// P* and P* - P of `cam`'s view of `p` shaded by `s`, each sample's ray marched over
/// `field` (`p`'s heights, texel units: [`TexelUnits`] of the camera's tile) with the
/// default [`MarchSettings`], from the samples `pixel_reference(p, s, cam, spp, seed)`
/// draws: its P bit for bit, and at strength 0 (x* = y) P* too.
///
/// Panics if `field` is not of `p`'s size.
pub fn eye_reference(
    p: &Prepared,
    s: &Shading,
    cam: &Perspective,
    field: &HeightField,
    spp: usize,
    seed: u64,
) -> EyeReference {
    let pixels = CameraSamples {
        p,
        s,
        cam,
        frame: cam.frame(),
        seed,
    };
    let units = TexelUnits::new(p.map.width, p.map.height, cam.tile);
    let h = eye_halves(
        (cam.width, cam.height),
        spp,
        field,
        &units,
        &MarchSettings::default(),
        &pixels,
    );
    let noisy = |h: &[Planes; 2]| Noisy::from_halves(&h[0], &h[1]);
    EyeReference {
        star: noisy(&h.star),
        difference: noisy(&h.difference),
        plain: PixelReference {
            image: noisy(&h.plain),
            horizon: h.horizon,
            spp: h.spp,
        },
        marched: h.marched,
        moved: h.moved,
        steps: h.steps,
    }
}

#[cfg(test)]
#[path = "parallax_tests.rs"]
mod tests;
