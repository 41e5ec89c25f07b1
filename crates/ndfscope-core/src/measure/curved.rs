//! The truth on a curved surface and the figures there (MATH.md, "Curved surfaces and
//! geometric specular antialiasing", "The truth" and "Figures").
//!
//! - The pixel reference P: the plane's stratified samples in two halves, each a ray from
//!   the eye whose hit x_s shades the level-0 texel under its (x, y) with the world light
//!   and its own viewer taken into the frame at x_s; a miss adds 0 (and makes the pixel
//!   an edge pixel). P0, from the same samples and hits, takes the light and each
//!   sample's viewer into the frame at the pixel's centre x_c instead: the pixel without
//!   its geometric part (P0 = P on the plane). P - P0 is debiased by its own halves.
//! - The footprint-matched reference F: the method's taps at x_c, their texels shaded at
//!   the centre's light and half vector in the frame at x_c
//!   ([`crate::measure::reference::footprint_reference_with`]).
//! - The split: geometric = rel_rmse(P0 vs P), footprint = rel_rmse(F vs P0), NDF =
//!   rel_rmse(m vs F), total = rel_rmse(m vs P), each debiased, over the pixels that are
//!   not edge pixels ([`Edge`], counted by cause).
//! - Geometric specular AA: each rule of [`GSAA_RULES`] maps the alpha of every GGX lobe
//!   the method's taps declare ([`crate::methods::Texel::ggx_lobes`]), from the view's
//!   dN/dx, dN/dy at x_c (Godot's from the method's own shading normals of neighbouring
//!   pixels); the family's floor fits c in alpha'^2 = alpha^2 + c S on `fit`.

use glam::Vec3;
use rayon::prelude::*;

use crate::lobes::Shading;
use crate::lobes::brdf::half_vector;
use crate::lobes::ggx;
use crate::measure::noisy::{Debiased, Noisy, debiased_rel_rmse};
use crate::methods::{Baked, Texel};
use crate::planes::Planes;
use crate::render::curved::{CurvedPixel, Edge, ShapeView};
use crate::render::{Prepared, Rng, pixel_hash, shade_texel, stratified_samples};
use crate::rules::gsaa::{GSAA_RULES, GsaaInput, GsaaRule, TextureRule, widened};

/// The pixel reference on a shape, the same pixel without its geometric part, and the
/// edge pixels.
#[derive(Clone, Debug)]
pub struct ShapeReference {
    /// P.
    pub image: Noisy,
    /// P0: the same samples shaded in the frame at the pixel's centre.
    pub centred: Noisy,
    /// P - P0 with the variance of its own halves.
    pub geometric: Noisy,
    /// Why each pixel is left out (None: counted).
    pub edge: Vec<Option<Edge>>,
    /// Samples per pixel, both halves.
    pub spp: usize,
}

impl ShapeReference {
    /// The pixels counted in the figures.
    pub fn mask(&self) -> Vec<bool> {
        self.edge.iter().map(|e| e.is_none()).collect()
    }

    /// Edge pixels by cause, in [`Edge::ALL`]'s order.
    pub fn edge_counts(&self) -> Vec<(Edge, usize)> {
        Edge::ALL
            .iter()
            .map(|&e| (e, self.edge.iter().filter(|x| **x == Some(e)).count()))
            .collect()
    }
}

/// The reference with `spp` samples per pixel (rounded up to even, at least 2) in two
/// halves. On the plane its samples, seeds and values are
/// [`crate::measure::reference::pixel_reference`]'s.
pub fn shape_reference(
    p: &Prepared,
    s: &Shading,
    view: &ShapeView,
    spp: usize,
    seed: u64,
) -> ShapeReference {
    let half = spp.div_ceil(2).max(1);
    let cam = &view.cam;
    let (w, h) = (cam.width, cam.height);
    let (mw, mh) = (p.map.width, p.map.height);
    let frame = view.frame();
    let l = s.l();
    let plane = view.shape.is_plane();
    let mut halves = [(); 4].map(|_| Planes::new(w, h, 3));
    let mut edge = vec![None; w * h];
    let [pa, pb, qa, qb] = &mut halves;
    pa.data
        .par_chunks_mut(w * 3)
        .zip(pb.data.par_chunks_mut(w * 3))
        .zip(qa.data.par_chunks_mut(w * 3))
        .zip(qb.data.par_chunks_mut(w * 3))
        .zip(edge.par_chunks_mut(w))
        .enumerate()
        .for_each(|(py, ((((ra, rb), sa), sb), re))| {
            let mut pts = Vec::with_capacity(half);
            for px in 0..w {
                let (fx, fy) = (px as f32 + 0.5, py as f32 + 0.5);
                let centre = view.pixel(&frame, (mw, mh), fx, fy);
                let mut cause = match &centre {
                    None => Some(Edge::Miss),
                    Some(c) if !c.bounded => Some(Edge::Differential),
                    Some(c) if c.pole => Some(Edge::Pole),
                    Some(_) => None,
                };
                for (part, (row, row0)) in
                    [(0u64, (&mut *ra, &mut *sa)), (1u64, (&mut *rb, &mut *sb))]
                {
                    let mut rng = Rng::new(
                        seed ^ part.wrapping_mul(0xD1B5_4A32_D192_ED03) ^ pixel_hash(px, py),
                    );
                    stratified_samples(half, &mut rng, &mut pts);
                    let (mut acc, mut acc0) = (Vec3::ZERO, Vec3::ZERO);
                    for q in &pts {
                        let q = cam.pixel_filter.warp(*q);
                        let (o, d) = view.ray(&frame, px as f32 + q.x, py as f32 + q.y);
                        let Some((x_s, sp)) = view.trace(o, d) else {
                            cause.get_or_insert(Edge::Miss);
                            continue;
                        };
                        if view.near_pole(&sp) {
                            cause.get_or_insert(Edge::Pole);
                        }
                        if let (false, Some(c)) = (plane, &centre)
                            && c.bounded
                        {
                            let pred = c.centre.p + (q.x - 0.5) * c.dpdx + (q.y - 0.5) * c.dpdy;
                            if (x_s - pred).length() > c.dpdx.length() + c.dpdy.length() {
                                cause.get_or_insert(Edge::Sheet);
                            }
                        }
                        let t = view.shape.texel(sp.u, sp.v, mw, mh);
                        let x = (t.x.floor() as i64).rem_euclid(mw as i64) as usize;
                        let y = (t.y.floor() as i64).rem_euclid(mh as i64) as usize;
                        let e = (o - x_s).normalize();
                        let (ls, vs) = (sp.to_local(l), sp.to_local(e));
                        acc += shade_texel(p, x, y, ls, half_vector(ls, vs), s);
                        if let Some(c) = &centre {
                            let (lc, vc) = (c.centre.to_local(l), c.centre.to_local(e));
                            acc0 += shade_texel(p, x, y, lc, half_vector(lc, vc), s);
                        }
                    }
                    let n = half as f32;
                    row[px * 3..px * 3 + 3].copy_from_slice(&(acc / n).to_array());
                    row0[px * 3..px * 3 + 3].copy_from_slice(&(acc0 / n).to_array());
                }
                re[px] = cause;
            }
        });
    let [pa, pb, qa, qb] = halves;
    let diff = |x: &Planes, y: &Planes| {
        let mut d = x.clone();
        d.data.iter_mut().zip(&y.data).for_each(|(a, b)| *a -= b);
        d
    };
    ShapeReference {
        image: Noisy::from_halves(&pa, &pb),
        centred: Noisy::from_halves(&qa, &qb),
        geometric: Noisy::from_halves(&diff(&pa, &qa), &diff(&pb, &qb)),
        edge,
        spp: 2 * half,
    }
}

/// The debiased relative RMS of a noisy difference D = X - Y (its variance its own, from
/// paired halves) against the reference `g`: sqrt(max(0, mean[D^2 - V_D]) / mean[G^2 -
/// V_G]) over `mask`.
pub fn debiased_rel_rms_of_difference(d: &Noisy, g: &Noisy, mask: &[bool]) -> Debiased {
    let (mut sd, mut svd, mut sg2, mut sgv) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let c = g.mean.channels;
    let mut pixels = 0;
    for (p, &m) in mask.iter().enumerate() {
        if !m {
            continue;
        }
        pixels += 1;
        for i in p * c..(p + 1) * c {
            let x = d.mean.data[i] as f64;
            sd += x * x;
            svd += d.variance.data[i] as f64;
            let y = g.mean.data[i] as f64;
            sg2 += y * y;
            sgv += g.variance.data[i] as f64;
        }
    }
    let rms2 = (sg2 - sgv).max(0.0);
    let ratio = |a: f64| if rms2 > 0.0 { (a / rms2).sqrt() } else { 0.0 };
    Debiased {
        rel_rmse: ratio((sd - svd).max(0.0)),
        rel_rmse_raw: if sg2 > 0.0 { (sd / sg2).sqrt() } else { 0.0 },
        pixels,
    }
}

/// One GGX lobe a pixel's taps declare, ready for a rule: its cosine with the pixel's
/// half vector, its alpha, its weight (the tap's times the lobe's) and the texture rule
/// of its texel.
#[derive(Clone, Copy, Debug)]
pub struct PixelLobe {
    pub cos: f32,
    pub alpha: f32,
    pub w: f32,
    pub texture: Option<TextureRule>,
}

/// What a method gives at one pixel of a shape, split so that a geometric AA rule can be
/// applied after it: the diffuse part, the specular lobes (None where a texel declares no
/// GGX lobes), its own radiance, its world shading normal and the view's dN.
#[derive(Clone, Debug)]
pub struct PixelLobes {
    pub diffuse: Vec3,
    pub lobes: Option<Vec<PixelLobe>>,
    /// The method's own radiance (no rule).
    pub own: Vec3,
    /// normalize(sum of w axis) in world, the method's shading normal (the frame's N
    /// where it declares no lobes).
    pub normal: Vec3,
    pub dndx2: f32,
    pub dndy2: f32,
}

/// [`PixelLobes`] of `baked` at every pixel of the view (None where the centre ray
/// misses).
pub fn method_lobes(
    p: &Prepared,
    baked: &Baked,
    s: &Shading,
    view: &ShapeView,
) -> Vec<Option<PixelLobes>> {
    let cam = &view.cam;
    let frame = view.frame();
    let size = (p.map.width, p.map.height, baked.level_count());
    let eval = baked.method.evaluator(s.alpha);
    let linear = baked.method.linear();
    let c = baked.channels();
    let mut out = vec![None; cam.width * cam.height];
    out.par_chunks_mut(cam.width)
        .enumerate()
        .for_each(|(py, row)| {
            let mut par = vec![0.0f32; c];
            let mut acc = vec![0.0f32; c];
            for (px, slot) in row.iter_mut().enumerate() {
                let Some((cp, taps)) = view.kernel(&frame, size, px as f32 + 0.5, py as f32 + 0.5)
                else {
                    continue;
                };
                let (l, v) = (cp.centre.to_local(s.l()), cp.centre.to_local(cp.to_eye));
                let hv = half_vector(l, v);
                let mut albedo = Vec3::ZERO;
                for &(k, x, y, w) in &taps {
                    albedo += p.albedo_at(k, x, y) * w;
                }
                let mut lobes = Some(Vec::new());
                let (mut diffuse, mut own, mut axis) = (Vec3::ZERO, Vec3::ZERO, Vec3::ZERO);
                let mut add = |t: &dyn Texel, w: f32| {
                    if s.kd != 0.0 {
                        diffuse += w * s.kd * t.diffuse_albedo(l, albedo);
                    }
                    own += w * crate::render::texel_radiance(t, albedo, l, hv, s);
                    match (t.ggx_lobes(), lobes.as_mut()) {
                        (Some(ls), Some(list)) => {
                            let texture = t.texture_rule();
                            for g in ls {
                                axis += w * g.w * g.axis;
                                list.push(PixelLobe {
                                    cos: g.axis.dot(hv),
                                    alpha: g.alpha,
                                    w: w * g.w,
                                    texture,
                                });
                            }
                        }
                        _ => lobes = None,
                    }
                };
                if linear {
                    acc.iter_mut().for_each(|a| *a = 0.0);
                    for &(k, x, y, w) in &taps {
                        baked.params(k, x, y, &mut par);
                        acc.iter_mut().zip(&par).for_each(|(a, q)| *a += w * q);
                    }
                    add(eval.prepare(&acc).as_ref(), 1.0);
                } else {
                    for &(k, x, y, w) in &taps {
                        baked.params(k, x, y, &mut par);
                        add(eval.prepare(&par).as_ref(), w);
                    }
                }
                let normal = cp.centre.to_world(axis).normalize_or(cp.centre.n);
                *slot = Some(PixelLobes {
                    diffuse,
                    lobes,
                    own,
                    normal,
                    dndx2: cp.dndx.length_squared(),
                    dndy2: cp.dndy.length_squared(),
                });
            }
        });
    out
}

/// Godot's S_n at every pixel: |n_r - n|^2 + |n_d - n|^2 of the method's shading
/// normals, one-pixel differences as dFdx takes them (backward where the right or lower
/// neighbour misses; 0 where both neighbours of an axis do).
pub fn shading_normal_spread(lobes: &[Option<PixelLobes>], width: usize) -> Vec<f32> {
    let height = lobes.len() / width.max(1);
    let n = |x: i64, y: i64| -> Option<Vec3> {
        if x < 0 || y < 0 || x >= width as i64 || y >= height as i64 {
            return None;
        }
        lobes[y as usize * width + x as usize]
            .as_ref()
            .map(|l| l.normal)
    };
    (0..lobes.len())
        .map(|i| {
            let (x, y) = ((i % width) as i64, (i / width) as i64);
            let Some(c) = n(x, y) else { return 0.0 };
            let axis = |f: Option<Vec3>, b: Option<Vec3>| match (f, b) {
                (Some(f), _) => (f - c).length_squared(),
                (None, Some(b)) => (c - b).length_squared(),
                (None, None) => 0.0,
            };
            axis(n(x + 1, y), n(x - 1, y)) + axis(n(x, y + 1), n(x, y - 1))
        })
        .collect()
}

/// How a pixel's lobes are widened.
#[derive(Clone, Copy)]
pub enum Widen<'a> {
    /// A geometric AA rule as its engine writes it.
    Rule(&'a GsaaRule),
    /// The family's form alpha'^2 = alpha^2 + c S, no clamp.
    Family(f32),
}

/// The image of `lobes` with every GGX lobe widened by `how` (s_n: Godot's spread per
/// pixel); None where a pixel's texels declare no GGX lobes (the rules are GGX's).
pub fn widened_image(
    lobes: &[Option<PixelLobes>],
    s_n: &[f32],
    (width, height): (usize, usize),
    ks: f32,
    how: Widen,
) -> Option<Planes> {
    let mut out = Planes::new(width, height, 3);
    for (i, l) in lobes.iter().enumerate() {
        let Some(l) = l else { continue };
        let list = l.lobes.as_ref()?;
        let mut spec = 0.0f32;
        for g in list {
            let a = match how {
                Widen::Rule(r) => (r.apply)(&GsaaInput {
                    alpha: g.alpha,
                    texture: g.texture,
                    dndx2: l.dndx2,
                    dndy2: l.dndy2,
                    s_n: s_n[i],
                }),
                Widen::Family(c) => widened(g.alpha, c, l.dndx2 + l.dndy2),
            };
            spec += g.w * ggx::lobe(g.cos, a);
        }
        let v = l.diffuse + Vec3::splat(ks * spec);
        out.data[i * 3..i * 3 + 3].copy_from_slice(&v.to_array());
    }
    Some(out)
}

/// The method's own image from its lobes (what [`crate::render::curved::method_on_shape`]
/// renders, from the same taps).
pub fn own_image(lobes: &[Option<PixelLobes>], (width, height): (usize, usize)) -> Planes {
    let mut out = Planes::new(width, height, 3);
    for (i, l) in lobes.iter().enumerate() {
        if let Some(l) = l {
            out.data[i * 3..i * 3 + 3].copy_from_slice(&l.own.to_array());
        }
    }
    out
}

/// The footprint-matched reference of the method's kernel on the shape, in `spp`
/// samples where a tap is large.
pub fn shape_footprint_reference(
    p: &Prepared,
    s: &Shading,
    view: &ShapeView,
    spp: usize,
    seed: u64,
) -> Noisy {
    let frame = view.frame();
    let size = (p.map.width, p.map.height, p.level_count());
    let l = s.l();
    crate::measure::reference::footprint_reference_with(
        p,
        s,
        (view.cam.width, view.cam.height),
        spp,
        seed,
        |px, py| {
            let (c, taps): (CurvedPixel, _) =
                view.kernel(&frame, size, px as f32 + 0.5, py as f32 + 0.5)?;
            let (lt, vt) = (c.centre.to_local(l), c.centre.to_local(c.to_eye));
            Some((taps, lt, half_vector(lt, vt)))
        },
    )
}

/// The rules of `ids` ("all", "none" or a comma-separated list of gsaa ids), refused in
/// one line naming the bad one.
pub fn parse_rules(list: &str) -> crate::Result<Vec<&'static GsaaRule>> {
    match list.trim() {
        "none" => Ok(Vec::new()),
        "all" => Ok(GSAA_RULES.to_vec()),
        ids => ids
            .split(',')
            .map(|id| {
                crate::rules::gsaa::gsaa_by_id(id.trim()).ok_or_else(|| {
                    crate::Error::invalid(format!(
                        "unknown geometric AA rule '{}' (none, all, {})",
                        id.trim(),
                        GSAA_RULES
                            .iter()
                            .map(|r| r.id)
                            .collect::<Vec<_>>()
                            .join(", ")
                    ))
                })
            })
            .collect(),
    }
}

/// The family's floor on one view: c* of alpha'^2 = alpha^2 + c S on `fit`'s lobes
/// against the reference, and the debiased figures there.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct Floor {
    pub c: f32,
    /// Against P.
    pub total: Debiased,
    /// Against F.
    pub ndf: Debiased,
}

/// [`Floor`] of `lobes` (fit's) against `reference` (P) and `footprint` (F), over
/// `mask`; None where the lobes are not all GGX.
pub fn family_floor(
    lobes: &[Option<PixelLobes>],
    size: (usize, usize),
    ks: f32,
    reference: &Noisy,
    footprint: &Noisy,
    mask: &[bool],
) -> Option<Floor> {
    widened_image(lobes, &[], size, ks, Widen::Family(0.0))?;
    let zeros = vec![0.0f32; lobes.len()];
    // Var P does not depend on c: the sum of squares alone is minimised.
    let err = |c: f32| {
        let img = widened_image(lobes, &zeros, size, ks, Widen::Family(c)).expect("GGX lobes");
        let mut e = 0.0f64;
        for (p, &m) in mask.iter().enumerate() {
            if m {
                for i in p * 3..p * 3 + 3 {
                    let d = (img.data[i] - reference.mean.data[i]) as f64;
                    e += d * d;
                }
            }
        }
        e
    };
    let (c, _) = crate::rules::gsaa::fit_coefficient(err);
    let img = Noisy::exact(widened_image(lobes, &zeros, size, ks, Widen::Family(c))?);
    Some(Floor {
        c,
        total: debiased_rel_rmse(&img, reference, Some(mask)),
        ndf: debiased_rel_rmse(&img, footprint, Some(mask)),
    })
}

/// RMSE / max(P) over `mask`, debiased as rel_rmse is: sqrt(max(0, mean[(m - G)^2 - V]))
/// over the largest reference value counted.
pub fn rmse_over_max(m: &Noisy, g: &Noisy, mask: &[bool]) -> f64 {
    let (mut se, mut sv, mut n, mut max) = (0.0f64, 0.0f64, 0usize, 0.0f32);
    for (p, &k) in mask.iter().enumerate() {
        if !k {
            continue;
        }
        for i in p * 3..p * 3 + 3 {
            let d = (m.mean.data[i] - g.mean.data[i]) as f64;
            se += d * d;
            sv += (g.variance.data[i] + m.variance.data[i]) as f64;
            max = max.max(g.mean.data[i]);
            n += 1;
        }
    }
    if n == 0 || max <= 0.0 {
        return 0.0;
    }
    ((se - sv).max(0.0) / n as f64).sqrt() / max as f64
}

/// One method with one geometric AA rule (or none) on a shape.
#[derive(Clone, Debug, serde::Serialize)]
pub struct RuleFigure {
    /// The rule's id, or "none".
    pub rule: &'static str,
    /// Against P.
    pub total: Debiased,
    /// Against F (the method's kernel with a perfect NDF).
    pub ndf: Debiased,
    pub rmse_over_max: f64,
    /// The time to apply the rule to the method's lobes and make its image, s (the
    /// method's own render time is [`ShapeMethodFigures::seconds`]).
    pub seconds: f64,
}

/// One method on a shape.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ShapeMethodFigures {
    pub id: &'static str,
    /// F vs P0, of this method's kernel.
    pub footprint: Debiased,
    /// m vs F.
    pub ndf: Debiased,
    /// m vs P.
    pub total: Debiased,
    pub rmse_over_max: f64,
    /// Its render (lobes and image), s.
    pub seconds: f64,
    /// "none" first, then each rule asked for (empty where the method declares no GGX
    /// lobes: the rules are GGX's).
    pub geometric_aa: Vec<RuleFigure>,
}

/// The figures of `methods` (baked over `p`) and `rules` on the view: the split per
/// method, each rule's figures, with `footprint(i)` the footprint-matched reference of
/// method i's kernel (they share one kernel: one F serves all).
pub fn method_figures(
    p: &Prepared,
    s: &Shading,
    view: &ShapeView,
    reference: &ShapeReference,
    footprint: &Noisy,
    baked: &Baked,
    rules: &[&'static GsaaRule],
) -> (ShapeMethodFigures, Vec<Option<PixelLobes>>) {
    let mask = reference.mask();
    let size = (view.cam.width, view.cam.height);
    let t = web_time::Instant::now();
    let lobes = method_lobes(p, baked, s, view);
    let own = Noisy::exact(own_image(&lobes, size));
    let seconds = t.elapsed().as_secs_f64();
    let s_n = shading_normal_spread(&lobes, size.0);
    let figure = |rule: &'static str, img: &Noisy, secs: f64| RuleFigure {
        rule,
        total: debiased_rel_rmse(img, &reference.image, Some(&mask)),
        ndf: debiased_rel_rmse(img, footprint, Some(&mask)),
        rmse_over_max: rmse_over_max(img, &reference.image, &mask),
        seconds: secs,
    };
    let mut geometric_aa = Vec::new();
    if lobes.iter().flatten().all(|l| l.lobes.is_some()) && s.lobe == crate::lobes::Lobe::Ggx {
        geometric_aa.push(figure("none", &own, 0.0));
        for r in rules {
            let t = web_time::Instant::now();
            let img = widened_image(&lobes, &s_n, size, s.ks, Widen::Rule(r)).expect("GGX lobes");
            let secs = t.elapsed().as_secs_f64();
            geometric_aa.push(figure(r.id, &Noisy::exact(img), secs));
        }
    }
    let out = ShapeMethodFigures {
        id: baked.method.info().id,
        footprint: debiased_rel_rmse(footprint, &reference.centred, Some(&mask)),
        ndf: debiased_rel_rmse(&own, footprint, Some(&mask)),
        total: debiased_rel_rmse(&own, &reference.image, Some(&mask)),
        rmse_over_max: rmse_over_max(&own, &reference.image, &mask),
        seconds,
        geometric_aa,
    };
    (out, lobes)
}

#[cfg(test)]
#[path = "curved_mesh_tests.rs"]
mod mesh_tests;
#[cfg(test)]
#[path = "curved_tests.rs"]
mod tests;
