//! **LEAN mapping** (Olano & Baker 2010).
//!
//! Stores: the slopes B = (n.x/n.z, n.y/n.z) and their second moments
//! M = (Bx^2, By^2, Bx By): 5 numbers, all averaged by the MIP reduction (n.z is clamped
//! to at least 1e-3 first).
//!
//! Evaluates: Sigma = M - B B^T + (1/alpha) I, a 2D Gaussian of slopes (the base lobe
//! adds variance 1/alpha). With t = (h.x/h.z, h.y/h.z) - B the slope density is
//! P(t) = exp(-1/2 t^T Sigma^-1 t) / (2 pi sqrt(det Sigma)); per solid angle
//! f_A(h) = P(t) / h.z^3. Diffuse: max(0, normalize(Bx, By, 1).l)/pi.
//!
//! Gets right: anisotropy. Scratches and grooves give elongated highlights, and the lobe
//! filters exactly as MIP hardware filters.
//!
//! Gets wrong: one Gaussian only, so two facet directions (a V-groove) merge into one
//! elongated lobe between them; slopes blow up at grazing normals; at level 0 the slope
//! Gaussian is close to, not equal to, Blinn-Phong.
//!
//! Under GGX: stores B, M and alpha^2 (6 numbers), all averaged, and evaluates GGX in
//! slope space instead of a Gaussian: P(t) = 1 / (pi sqrt(det A) (1 + t^T A^-1 t)^2),
//! f_A(h) = P(t) / h.z^3, a density (the anisotropic GGX of slope matrix A). GGX has no
//! finite slope variance; the stand-in matches peaks (the Gaussian of covariance S peaks
//! as the GGX of A = 2 S), so the footprint's slope covariance enters as
//! A = R_k alpha^2 I + 2 (M - B B^T). With n = z at level 0 this is the texel's GGX lobe
//! exactly; a tilted normal's lobe is shifted in slope space rather than rotated, which
//! is this method's error at level 0: measured 1.8e-3 of the peak (RMSE / max)
//! against the ground truth at roughness 0.3.
//!
//! Source: M. Olano and D. Baker, "LEAN mapping", I3D 2010.

use super::Base;
use super::{
    EnvRead, Evaluator, Expect, Method, MethodEntry, MethodInfo, MethodSettings, Stat, TableRow,
    Texel, VGroove,
};
use crate::lobes::brdf::lambert;
use crate::lobes::ggx;
use glam::{Vec2, Vec3};
use std::cell::Cell;
use std::f32::consts::PI;
use std::sync::Arc;

pub static INFO: MethodInfo = MethodInfo {
    id: "lean",
    name: "LEAN (Gaussian of slopes)",
    source: include_str!("lean.rs"),
    wgsl: concat!("const MAX_LAYERS: u32 = 2u;\n", include_str!("lean.wgsl")),
    settings: &[],
    default_pane: false,
    color: None,
    expect: EXPECT,
    table: TableRow {
        stores: "slopes B, and Bx^2, By^2, BxBy (5)",
        right: "anisotropy (scratches), hardware-filterable",
        wrong: "one Gaussian of slopes: a V-groove merges into one elongated lobe; slopes blow up at grazing normals",
    },
    env: EnvRead::Quadrature,
    rule: None,
};

/// What the shared tests hold lean to (its colour carrier shares it).
pub const EXPECT: Expect = Expect {
    exact_at_level0: false,
    lobe_is_density: true,
    vgroove: VGroove::ElongatedAcross,
    filters_the_ndf: true,
};

pub const ENTRY: MethodEntry = MethodEntry {
    info: &INFO,
    make: |_s: &MethodSettings| Arc::new(Lean),
};

pub struct Lean;

/// Smallest n.z used to form slopes.
pub const MIN_NZ: f32 = 1e-3;
/// Smallest determinant of Sigma accepted; below it Sigma is widened isotropically.
const MIN_DET: f32 = 1e-14;

impl Method for Lean {
    fn info(&self) -> &'static MethodInfo {
        &INFO
    }
    fn channels(&self) -> usize {
        5
    }
    fn encode(&self, n: Vec3, out: &mut [f32]) {
        let nz = n.z.max(MIN_NZ);
        let b = Vec2::new(n.x / nz, n.y / nz);
        out.copy_from_slice(&[b.x, b.y, b.x * b.x, b.y * b.y, b.x * b.y]);
    }
    fn with_base(self: Arc<Self>, base: Base) -> Arc<dyn Method> {
        match base {
            Base::BlinnPhong => self,
            Base::Ggx { roughness } => Arc::new(LeanGgx { roughness }),
        }
    }
    fn evaluator(&self, alpha: f32) -> Box<dyn Evaluator> {
        Box::new(LeanEval { alpha })
    }
}

/// LEAN under GGX: B, M and alpha^2, all averaged; GGX in slope space.
pub struct LeanGgx {
    roughness: f32,
}

impl Method for LeanGgx {
    fn info(&self) -> &'static MethodInfo {
        &INFO
    }
    fn channels(&self) -> usize {
        6
    }
    fn ggx_roughness(&self) -> Option<f32> {
        Some(self.roughness)
    }
    fn with_base(self: Arc<Self>, base: Base) -> Arc<dyn Method> {
        match base {
            Base::BlinnPhong => Arc::new(Lean),
            Base::Ggx { roughness } => Arc::new(LeanGgx { roughness }),
        }
    }
    fn encode(&self, n: Vec3, out: &mut [f32]) {
        self.encode_texel(n, self.roughness, out)
    }
    fn encode_texel(&self, n: Vec3, r: f32, out: &mut [f32]) {
        Lean.encode(n, &mut out[..5]);
        let a = ggx::alpha_from_roughness(r);
        out[5] = a * a;
    }
    fn evaluator(&self, _alpha: f32) -> Box<dyn Evaluator> {
        Box::new(LeanGgxEval)
    }
}

/// The GGX slope distribution of matrix A = alpha2 I + 2 s (s = the slope covariance
/// xx, yy, xy), centred on `b`, ready for evaluation.
#[derive(Clone, Copy, Debug)]
struct GgxSlopes {
    b: Vec2,
    /// A^-1 (xx, yy, xy).
    inv: [f32; 3],
    /// 1 / (pi sqrt(det A)).
    norm: f32,
}

impl GgxSlopes {
    fn new(b: Vec2, s: [f32; 3], alpha2: f32) -> Self {
        let a2 = alpha2.max(ggx::ALPHA_MIN * ggx::ALPHA_MIN);
        let (axx, ayy) = (a2 + 2.0 * s[0], a2 + 2.0 * s[1]);
        let lim = (axx * ayy).sqrt() * 0.999_999;
        let axy = (2.0 * s[2]).clamp(-lim, lim);
        let det = (axx * ayy - axy * axy).max(a2 * a2 * 1e-6);
        GgxSlopes {
            b,
            inv: [ayy / det, axx / det, -axy / det],
            norm: 1.0 / (PI * det.sqrt()),
        }
    }

    /// Per-solid-angle density at direction `h`.
    fn at(&self, h: Vec3) -> f32 {
        if h.z <= 0.0 {
            return 0.0;
        }
        let t = Vec2::new(h.x / h.z, h.y / h.z) - self.b;
        let q = self.inv[0] * t.x * t.x + 2.0 * self.inv[2] * t.x * t.y + self.inv[1] * t.y * t.y;
        let d = 1.0 + q;
        self.norm / (d * d * h.z * h.z * h.z)
    }
}

struct LeanGgxEval;

/// A texel under GGX: the GGX slope density, and LEAN's diffuse and NDF.
struct LeanGgxTexel<'a> {
    spec: GgxSlopes,
    t: LeanTexel<'a>,
}

impl Texel for LeanGgxTexel<'_> {
    fn specular(&self, h: Vec3) -> f32 {
        self.spec.at(h)
    }
    fn diffuse(&self, l: Vec3) -> f32 {
        self.t.diffuse(l)
    }
    fn ndf(&self, n: Vec3, blur: f32) -> f32 {
        self.t.ndf(n, blur)
    }
}

impl Evaluator for LeanGgxEval {
    fn prepare<'a>(&'a self, p: &'a [f32]) -> Box<dyn Texel + 'a> {
        let (b, s) = slope_gaussian(p, 0.0);
        Box::new(LeanGgxTexel {
            spec: GgxSlopes::new(b, s, p[5]),
            t: LeanTexel {
                p,
                spec: Density::new(b, s),
                n: Vec3::new(p[0], p[1], 1.0).normalize(),
                ndf: Cell::new(None),
            },
        })
    }
    fn stats(&self, p: &[f32]) -> Vec<Stat> {
        let mut v = LeanEval { alpha: 1.0 }.stats(p);
        v.push(Stat::new("mean alpha^2", vec![p[5]]));
        v
    }
}

/// Mean slope and 2x2 covariance (xx, yy, xy) of the parameters, plus `extra` on the diagonal.
fn slope_gaussian(p: &[f32], extra: f32) -> (Vec2, [f32; 3]) {
    let b = Vec2::new(p[0], p[1]);
    let sxx = (p[2] - b.x * b.x).max(0.0) + extra;
    let syy = (p[3] - b.y * b.y).max(0.0) + extra;
    let mut sxy = p[4] - b.x * b.y;
    // Keep Sigma positive definite under rounding.
    let lim = (sxx * syy).sqrt() * 0.999_999;
    sxy = sxy.clamp(-lim, lim);
    (b, [sxx, syy, sxy])
}

/// The slope Gaussian (b, s) ready for evaluation: its covariance kept positive
/// definite and the normaliser of its density.
#[derive(Clone, Copy, Debug)]
struct Density {
    b: Vec2,
    sxx: f32,
    syy: f32,
    sxy: f32,
    det: f32,
    /// 2 pi sqrt(det).
    norm: f32,
}

impl Density {
    fn new(b: Vec2, s: [f32; 3]) -> Self {
        let [sxx, syy, mut sxy] = s;
        let mut det = sxx * syy - sxy * sxy;
        let (mut sxx, mut syy) = (sxx, syy);
        if det < MIN_DET {
            let e = MIN_DET.sqrt();
            sxx += e;
            syy += e;
            sxy *= 0.999;
            det = sxx * syy - sxy * sxy;
        }
        Density {
            b,
            sxx,
            syy,
            sxy,
            det,
            norm: 2.0 * PI * det.sqrt(),
        }
    }

    /// Per-solid-angle density at direction `h`.
    fn at(&self, h: Vec3) -> f32 {
        if h.z <= 0.0 {
            return 0.0;
        }
        let t = Vec2::new(h.x / h.z, h.y / h.z) - self.b;
        // Sigma^-1 = [syy, -sxy; -sxy, sxx] / det
        let q =
            (self.syy * t.x * t.x - 2.0 * self.sxy * t.x * t.y + self.sxx * t.y * t.y) / self.det;
        let p = (-0.5 * q).exp() / self.norm;
        p / (h.z * h.z * h.z)
    }
}

struct LeanEval {
    alpha: f32,
}

/// A texel: the specular density, the normal of the mean slope, and the NDF's density
/// at the last blur asked for.
struct LeanTexel<'a> {
    p: &'a [f32],
    spec: Density,
    n: Vec3,
    ndf: Cell<Option<(u32, Density)>>,
}

impl Texel for LeanTexel<'_> {
    fn specular(&self, h: Vec3) -> f32 {
        self.spec.at(h)
    }
    fn diffuse(&self, l: Vec3) -> f32 {
        lambert(self.n.dot(l))
    }
    fn ndf(&self, n: Vec3, blur: f32) -> f32 {
        let d = match self.ndf.get() {
            Some((b, d)) if b == blur.to_bits() => d,
            _ => {
                let (b, s) = slope_gaussian(self.p, blur);
                let d = Density::new(b, s);
                self.ndf.set(Some((blur.to_bits(), d)));
                d
            }
        };
        d.at(n)
    }
}

impl Evaluator for LeanEval {
    fn prepare<'a>(&'a self, p: &'a [f32]) -> Box<dyn Texel + 'a> {
        let (b, s) = slope_gaussian(p, 1.0 / self.alpha);
        Box::new(LeanTexel {
            p,
            spec: Density::new(b, s),
            n: Vec3::new(p[0], p[1], 1.0).normalize(),
            ndf: Cell::new(None),
        })
    }
    fn stats(&self, p: &[f32]) -> Vec<Stat> {
        let (b, s) = slope_gaussian(p, 0.0);
        let tr = s[0] + s[1];
        let det = s[0] * s[1] - s[2] * s[2];
        let disc = ((tr * tr / 4.0) - det).max(0.0).sqrt();
        vec![
            Stat::new("mean slope B", vec![b.x, b.y]),
            Stat::new("slope covariance (xx, yy, xy)", s.to_vec()),
            Stat::new(
                "slope covariance eigenvalues",
                vec![tr / 2.0 + disc, (tr / 2.0 - disc).max(0.0)],
            ),
        ]
    }
}
