//! The texel-aligned truth with parallax and masking and its split (MATH.md, "Parallax and
//! masking towards the viewer"): strength 0 is today's GT_k bit for bit; A's rows sum to
//! 1 and the seen area averages 1; a flat field lands every ray at home; a fully seen
//! facet has the seen area (v.n_g) / (n_g.z v.z); the figures on the shipped bricks.

use web_time::Instant;

use glam::{DVec3, Vec3};

use super::*;
use crate::lobes::Shading;
use crate::map::{self, LoadOptions, NormalMap, Surface};
use crate::measure::metrics;
use crate::planes::Planes;
use crate::render::{Prepared, ground_truth_texel_aligned, shade_texel};
use crate::shadows::Heights;

/// The view direction of elevation `e_deg` degrees and azimuth `phi_deg` (tangent frame).
fn view(e_deg: f64, phi_deg: f64) -> Vec3 {
    let (e, phi) = (e_deg.to_radians(), phi_deg.to_radians());
    DVec3::new(e.cos() * phi.cos(), e.cos() * phi.sin(), e.sin()).as_vec3()
}

/// A surface of the normals of `heights` (their own gradient).
fn surface_of(heights: &Heights) -> Prepared {
    let normals = NormalMap::from_normals(
        heights.width,
        heights.height,
        heights.normals(),
        "heights",
        "test",
    );
    Prepared::new(Surface {
        normals,
        albedo: None,
        roughness: None,
    })
}

/// A shading with some diffuse and a view `v`.
fn shading(v: Vec3) -> Shading {
    Shading {
        alpha: 32.0,
        kd: 0.3,
        view: v,
        ..Shading::default()
    }
}

/// The level-0 shading every truth reduces: each texel with its own normal, at the
/// view's l and h (as today's GT_k shades it).
fn shades(p: &Prepared, s: &Shading) -> Vec<Vec3> {
    let (l, h) = (s.l(), s.h());
    let (w, hh) = (p.map.width, p.map.height);
    (0..w * hh)
        .map(|i| shade_texel(p, i % w, i / w, l, h, s))
        .collect()
}

/// "a vs b": a's relative RMSE against the reference b.
fn rel(a: &Planes, b: &Planes) -> f64 {
    metrics::compare(b, a).rel_rmse
}

fn bits(p: &Planes) -> Vec<u32> {
    p.data.iter().map(|v| v.to_bits()).collect()
}

/// At strength 0 every ray lands in its own texel: A is the identity, GT*_k is today's
/// GT_k bit for bit at every level, so is GT^vis_k (64 x 64 halves exactly, R_k[1] = 1),
/// and GT^shift_k agrees within f32 rounding (its f64 sum over the composite footprint
/// against the f32 steps: a relative 1e-6 covers the 6 steps' 2^-24 each). The same
/// field at strength 1 is not the identity (the test could fail).
#[test]
fn strength_zero_gives_todays_truth_bit_for_bit() {
    let heights = crate::shadows::test_field();
    let p = surface_of(&heights);
    let flat = HeightField::from_heights(&heights).scaled(0.0);
    for (e, phi) in [(10.0, 30.0), (60.0, 200.0)] {
        let s = shading(view(e, phi));
        let shade = shades(&p, &s);
        let landing = Landing::new(&flat, s.v(), DEFAULT_RAYS_PER_SIDE, &Default::default());
        assert!(landing.is_identity(), "e_v {e}");
        assert_eq!(landing.entries(), 64 * 64);
        for k in 0..p.level_count() {
            let gt = ground_truth_texel_aligned(&p, &s, k);
            let sp = split(&landing, &p.footprints, &shade, &gt, k);
            assert_eq!(bits(&sp.truth), bits(&gt), "GT* at level {k}, e_v {e}");
            assert_eq!(bits(&sp.vis), bits(&gt), "GT^vis at level {k}, e_v {e}");
            let f = sp.figures(&gt, rel);
            assert_eq!((f.floor, f.which_only, f.all_hidden), (0.0, 0.0, 0));
            assert!(f.where_only < 1e-6 && f.rms_offset == 0.0, "{f:?}");
        }
    }
    let relief = HeightField::from_heights(&heights);
    let landing = Landing::new(&relief, view(10.0, 30.0), 4, &Default::default());
    assert!(!landing.is_identity());
}

/// sum_x' A(x, x') = 1 for every base texel and mean a(x') = 1 over the tile, on the
/// smooth bumps (6 texels tall) and on independent heights, at a grazing and a steep
/// view, with S = 4 and S = 3. With S = 4 the shares are multiples of 1/16 and their
/// sums are exact in f32 (held to equality); with S = 3 each share k/9 is rounded to f32
/// (at most 2^-25 relative each, 9 of them): held within 1e-6. The seen area is never
/// negative, and at 15 degrees some of the bumps' texels are hidden (a = 0) while the
/// mean stays 1: masking moves base area, it does not lose it.
#[test]
fn every_row_of_a_sums_to_one_and_the_seen_area_averages_one() {
    let sharp = {
        let mut rng = crate::numerics::rng::Rng::new(28);
        let h: Vec<f32> = (0..32 * 32).map(|_| rng.range(0.0, 3.0)).collect();
        HeightField::new(32, 32, &h)
    };
    let smooth = HeightField::from_heights(&crate::shadows::test_field());
    for (name, field) in [("smooth", &smooth), ("sharp", &sharp)] {
        for e in [15.0, 45.0] {
            for s in [4, 3] {
                let landing = Landing::new(field, view(e, 70.0), s, &Default::default());
                let n = field.width * field.height;
                for x in 0..n {
                    let sum: f32 = landing.row(x).map(|(_, w)| w).sum();
                    if s == 4 {
                        assert_eq!(sum, 1.0, "{name} e_v {e}: row {x}");
                    } else {
                        assert!((sum - 1.0).abs() < 1e-6, "{name} e_v {e} S {s}: {sum}");
                    }
                }
                let a = landing.seen_area();
                let mean = a.iter().sum::<f64>() / n as f64;
                let hidden = a.iter().filter(|&&v| v == 0.0).count();
                println!(
                    "{name:>6} e_v {e:>4} S {s}: mean a {mean:.9}, hidden texels {hidden} of {n}, \
                     largest a {:.3}, {:.2} entries a row",
                    a.iter().copied().fold(0.0, f64::max),
                    landing.entries() as f64 / n as f64
                );
                assert!(a.iter().all(|&v| v >= 0.0));
                assert!(
                    (mean - 1.0).abs() < 1e-6,
                    "{name} e_v {e} S {s}: mean a {mean}"
                );
                if name == "smooth" && e == 15.0 {
                    assert!(hidden > 0, "no texel of the bumps hidden at 15 degrees");
                }
            }
        }
    }
}

/// A flat field (any constant: it loses its mean) lands every ray in its own texel at
/// every view down to 2 degrees, and its mean heights are 0: A is the identity.
#[test]
fn a_constant_field_lands_every_ray_in_its_own_texel() {
    for c in [2.5f32, -7.0, 0.0] {
        let field = HeightField::new(24, 16, &[c; 24 * 16]);
        for (e, phi) in [(2.0, 10.0), (30.0, 135.0), (89.0, 300.0)] {
            let landing = Landing::new(&field, view(e, phi), 4, &Default::default());
            assert!(landing.is_identity(), "height {c}, e_v {e}");
            assert!((0..24 * 16).all(|x| landing.mean_height(x) == 0.0));
            assert!(landing.seen_area().iter().all(|&a| a == 1.0));
        }
    }
}

/// A sawtooth of planar facets of slope `s` texels a texel, `period` texels long,
/// along the columns (`along_rows` false: H grows with the column) or along the rows
/// (H grows with the row), `periods` of them, 4 texels wide across.
fn sawtooth(s: f32, period: usize, periods: usize, along_rows: bool) -> HeightField {
    let (long, across) = (period * periods, 4);
    let (w, h) = if along_rows {
        (across, long)
    } else {
        (long, across)
    };
    let heights: Vec<f32> = (0..w * h)
        .map(|i| {
            let t = if along_rows { i / w } else { i % w };
            s * (t % period) as f32
        })
        .collect();
    HeightField::new(w, h, &heights)
}

/// MATH.md's facet check: a fully seen facet of geometric normal n_g has the seen area
/// (v.n_g) / (n_g.z v.z). The field is a sawtooth: ramps of slope s = 1/4 rising over 16
/// texels (centres 1/2 .. 15 1/2 of each period), then a cliff down to 0 within one cell;
/// the bilinear H is planar over the ramp, so texels 1..14 of a period lie on one facet.
/// The view is at 30 degrees along the sawtooth, from either side, and the sawtooth runs
/// along the columns or along the rows (the image's y is the tangent frame's -y: n_g is
/// normalize(-s, 0, 1) along the columns, normalize(0, s, 1) along the rows).
///
/// - Facing the ramps (the eye on the side they rise away from): a = 1 + s cot e_v =
///   1.433. The crest (15 1/2, 3.75) hides the next period's start up to where the ray
///   grazing it, falling tan e_v a texel, meets the next ramp z = s (x - 16 1/2): at x =
///   (3.75 + 15.5 tan e_v + 16.5 s) / (tan e_v + s) = 20.33, so texels 0..3 of a period
///   are hidden (a = 0; a ray that misses the crest's sliver lands at that boundary, in
///   texel 4), and 5..14 fully seen.
/// - From the other side: a = 1 - s cot e_v = 0.567 over texels 1..14, nothing hidden
///   (tan e_v > s), the cliffs facing the eye.
///
/// Tolerance from S: the rays of one sub-row are 1/S apart in y, and on a fully seen
/// facet the rays landing in a texel are those whose y lies in an interval of length a,
/// which holds a S rays give or take one: each texel's a is within 1/S of the facet's
/// (S = 4: 0.25), and the mean over k neighbouring texels within 1/(k S) (their union is
/// one interval). The march's x* (exact to 1e-5 texel of travel) moves a count only if
/// a ray lies that close to a texel's edge. Checked at S = 4 and at S = 8.
#[test]
fn a_fully_seen_facet_has_the_seen_area_of_its_slope() {
    let (s, period, e) = (0.25f32, 16usize, 30.0);
    for along_rows in [false, true] {
        let field = sawtooth(s, period, 4, along_rows);
        let n_g = if along_rows {
            DVec3::new(0.0, s as f64, 1.0).normalize()
        } else {
            DVec3::new(-s as f64, 0.0, 1.0).normalize()
        };
        // Azimuths along the sawtooth's direction in the tangent frame: +x (columns),
        // or -y (rows grow down): the first faces the ramps' backs.
        let (behind, facing) = if along_rows {
            (270.0, 90.0)
        } else {
            (0.0, 180.0)
        };
        for (phi, seen) in [(facing, 5..15), (behind, 1..15)] {
            let v = view(e, phi);
            let vd = v.as_dvec3();
            let expected = vd.dot(n_g) / (n_g.z * vd.z);
            for rays in [4, 8] {
                let landing = Landing::new(&field, v, rays, &Default::default());
                let a = landing.seen_area();
                let at = |p: usize, t: usize, across: usize| {
                    let long = p * period + t;
                    if along_rows {
                        a[long * field.width + across]
                    } else {
                        a[across * field.width + long]
                    }
                };
                let tol = 1.0 / rays as f64 + 1e-6;
                let k = seen.len() as f64;
                let mut worst = 0.0f64;
                for p in 0..4 {
                    for across in 0..4 {
                        let values: Vec<f64> = seen.clone().map(|t| at(p, t, across)).collect();
                        for &got in &values {
                            worst = worst.max((got - expected).abs());
                            assert!(
                                (got - expected).abs() <= tol,
                                "rows {along_rows} phi {phi} S {rays}: a {got} against {expected}"
                            );
                        }
                        let mean = values.iter().sum::<f64>() / k;
                        assert!(
                            (mean - expected).abs() <= 1.0 / (k * rays as f64) + 1e-6,
                            "rows {along_rows} phi {phi} S {rays}: mean a {mean} against {expected}"
                        );
                        if phi == facing {
                            for t in 0..4 {
                                assert_eq!(at(p, t, across), 0.0, "texel {t} of a period seen");
                            }
                        }
                    }
                }
                println!(
                    "sawtooth along {} phi {phi:>5} S {rays}: facet a {expected:.4}, worst texel off \
                     by {worst:.4} (tolerance {tol:.4})",
                    if along_rows { "rows" } else { "columns" }
                );
            }
        }
    }
}

/// The split on the shipped bricks (the normal map with its height map beside it, the
/// strength fitted to the normals' slopes as the shadows read it), at a grazing (15
/// degrees) and a steeper (45 degrees) view, levels 0..4: the figures printed, with the
/// cost of A for 256 x 256 at S = 4 (and the floor at S = 8 beside S = 4's). Held: every
/// figure finite, the floor positive at 15 degrees and larger there than at 45 at every
/// level (relief moves and hides more at grazing views), A's rows summing to 1.
#[test]
fn the_split_on_the_bricks_at_a_grazing_and_a_steep_view() {
    let spec = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/maps/adsk_bricks_10_normal_256.exr"
    );
    let p = Prepared::new(map::open(spec, &LoadOptions::default()).unwrap());
    let heights = Heights::of_map(spec, &LoadOptions::default(), &p.map).unwrap();
    let field = HeightField::from_heights(&heights);
    println!(
        "bricks {}x{}: heights {}; relief {:.2} texels (H_lo {:.2}, H_hi {:.2})",
        field.width,
        field.height,
        heights.describe_with(|f| f.file_name().unwrap().to_string_lossy().into_owned()),
        field.hi - field.lo,
        field.lo,
        field.hi
    );
    assert!(
        heights.companion.is_some(),
        "the bricks' height map was not found"
    );
    let mut floors = Vec::new();
    for e in [15.0, 45.0] {
        let s = shading(view(e, 30.0));
        let shade = shades(&p, &s);
        let t0 = Instant::now();
        let landing = Landing::new(&field, s.v(), DEFAULT_RAYS_PER_SIDE, &Default::default());
        let cost = t0.elapsed().as_secs_f64();
        let a = landing.seen_area();
        let n = a.len();
        println!(
            "e_v {e}: A for {}x{} at S = {}: {cost:.2} s ({} rays), {:.2} entries a row, \
             hidden texels {:.2}%",
            field.width,
            field.height,
            DEFAULT_RAYS_PER_SIDE,
            n * DEFAULT_RAYS_PER_SIDE * DEFAULT_RAYS_PER_SIDE,
            landing.entries() as f64 / n as f64,
            100.0 * a.iter().filter(|&&v| v == 0.0).count() as f64 / n as f64
        );
        assert!((0..n).all(|x| landing.row(x).map(|(_, w)| w).sum::<f32>() == 1.0));
        let t1 = Instant::now();
        let fine = Landing::new(&field, s.v(), CHECK_RAYS_PER_SIDE, &Default::default());
        let fine_cost = t1.elapsed().as_secs_f64();
        let mut level_floors = Vec::new();
        for k in 0..=4 {
            let gt = ground_truth_texel_aligned(&p, &s, k);
            let f = split(&landing, &p.footprints, &shade, &gt, k).figures(&gt, rel);
            let floor8 = rel(&gt, &truth_level(&fine, &shade, k));
            println!(
                "  level {k}: floor {:.4} (S = 8: {floor8:.4}), where {:.4}, which {:.4}; \
                 shift vs GT* {:.4}, vis vs GT* {:.4}; RMS |o_T| {:.3} texels, all hidden {} of {}",
                f.floor,
                f.where_only,
                f.which_only,
                f.shift_vs_truth,
                f.vis_vs_truth,
                f.rms_offset,
                f.all_hidden,
                f.texels
            );
            for x in [
                f.floor,
                f.where_only,
                f.which_only,
                f.shift_vs_truth,
                f.vis_vs_truth,
                floor8,
            ] {
                assert!(x.is_finite(), "level {k}: {f:?}");
            }
            level_floors.push(f.floor);
        }
        println!("  (A at S = 8: {fine_cost:.2} s)");
        floors.push(level_floors);
    }
    for (k, (grazing, steep)) in floors[0].iter().zip(&floors[1]).enumerate() {
        assert!(*grazing > 0.0, "level {k}: no floor at 15 degrees");
        assert!(
            grazing > steep,
            "level {k}: floor {grazing} at 15 degrees, {steep} at 45"
        );
    }
}
