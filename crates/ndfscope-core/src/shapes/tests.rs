//! The shapes against geometry written apart from them, in f64: each ray's first
//! crossing by a brute-force march (a small fixed step, the first sign change of a
//! signed function of the shape, then bisection), the frame and its derivatives by
//! central differences of `position` and of N, the mapping's inverse, n_v's defaults and
//! the poles.

use glam::{DVec3, Vec3};

use super::*;
use crate::numerics::rng::Rng;

/// Settings away from the defaults (and from 1), so that a formula that drops R, h_c, r
/// or L fails.
fn test_shapes() -> Vec<Shape> {
    SHAPES
        .iter()
        .map(|info| Shape {
            tile: 0.7,
            radius: 1.3,
            height: 2.2,
            tube: 0.45,
            tiles_u: 3,
            ..Shape::new(info)
        })
        .collect()
}

/// The shape's size, the unit of every tolerance: the plane's tile, the sphere's and the
/// cylinder's radius, the torus's tube radius r (MATH.md's 1e-5 r).
fn size(s: &Shape) -> f64 {
    match s.info.id {
        "plane" => s.tile as f64,
        "sphere" | "cylinder" => s.radius as f64,
        "torus" => s.tube as f64,
        id => panic!("no test geometry for shape {id}"),
    }
}

/// A radius about the origin that holds the shape (None: the plane).
fn bound(s: &Shape) -> Option<f64> {
    let (r, h, tube) = (s.radius as f64, s.height as f64, s.tube as f64);
    match s.info.id {
        "plane" => None,
        "sphere" => Some(r),
        "cylinder" => Some(r.hypot(h / 2.0)),
        "torus" => Some(r + tube),
        id => panic!("no test geometry for shape {id}"),
    }
}

/// A signed function of the shape, > 0 on the side N points to.
fn signed(s: &Shape, p: DVec3) -> f64 {
    let (r, tube) = (s.radius as f64, s.tube as f64);
    match s.info.id {
        "plane" => p.z,
        "sphere" => p.length() - r,
        "cylinder" => p.x.hypot(p.y) - r,
        "torus" => (p.x.hypot(p.y) - r).hypot(p.z) - tube,
        id => panic!("no test geometry for shape {id}"),
    }
}

/// Whether a zero of `signed` at p is on the shape (the cylinder is cut at |z| = h_c / 2).
fn on_shape(s: &Shape, p: DVec3) -> bool {
    s.info.id != "cylinder" || p.z.abs() <= s.height as f64 / 2.0
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Want {
    Hit(f64),
    Culled,
    Miss,
}

/// The first crossing of the ray o + t d, t > 0, by a march of fixed step (size / 10^4 on
/// the curved shapes, as MATH.md's test asks; the plane's z is linear along a ray, so a
/// step of L / 100 over 10^3 L finds its one root as surely) and 100 bisections: a hit if
/// `signed` goes from + to -, culled if from - to + (a back face).
fn brute(s: &Shape, o: Vec3, d: Vec3) -> Want {
    let (o, d) = (o.as_dvec3(), d.as_dvec3());
    let sz = size(s);
    let (step, t0, t1) = match bound(s) {
        // Points with |t - tc| |d| > b lie farther than b from the origin.
        Some(b) => {
            let tc = -o.dot(d) / d.length_squared();
            let half = 1.01 * b / d.length();
            (1e-4 * sz, (tc - half).max(0.0), tc + half)
        }
        None => (1e-2 * sz, 0.0, 1e3 * sz),
    };
    let f = |t: f64| signed(s, o + t * d);
    let (mut ta, mut fa) = (t0, f(t0));
    let mut k = 1u64;
    loop {
        let tb = (t0 + k as f64 * step).min(t1);
        let fb = f(tb);
        if (fa > 0.0) != (fb > 0.0) {
            let (mut lo, mut hi) = (ta, tb);
            for _ in 0..100 {
                let mid = 0.5 * (lo + hi);
                if (f(mid) > 0.0) == (fa > 0.0) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let t = 0.5 * (lo + hi);
            if t > 0.0 && on_shape(s, o + t * d) {
                return if fa > 0.0 { Want::Hit(t) } else { Want::Culled };
            }
        }
        if tb >= t1 {
            return Want::Miss;
        }
        (ta, fa) = (tb, fb);
        k += 1;
    }
}

/// Tallies of one family of rays against the brute force.
#[derive(Default, Debug)]
struct Tally {
    hits: usize,
    culled: usize,
    misses: usize,
    /// The largest |t - t_brute| / size over the hits at |N.d| >= GRAZING.
    max_along: f64,
    /// The largest |t - t_brute| |N.d| / size over all hits: the error across the surface.
    max_across: f64,
    /// Hits at |N.d| < GRAZING.
    grazing: usize,
}

/// The tolerance, in units of the shape's size: MATH.md's 1e-5 r. f32 rounds the eye
/// (at up to 4 bounds, about 15 r on the torus) and t to 1e-6 r or less, the torus's
/// march stops within 1e-6 r of the surface and its Newton steps round about as much: the
/// errors measured (printed, and in the report) stay well under it.
const TOL: f64 = 1e-5;

/// Below this |N.d| a hit is grazing and t is held across the surface only: along such a
/// ray t is ill-conditioned (a point 1e-7 off the surface moves t by 1e-7 / |N.d|; the
/// torus's Newton steps, limited to 1e-5 r, cannot take the march's last 1e-6 r
/// there), while the hit's position across the surface, which N and the shading read,
/// stays well defined.
const GRAZING: f64 = 0.1;

/// The torus's along-the-ray bound where the hit is not grazing: the march alone stops
/// up to 1e-6 r / |N.d| short (1e-5 r at |N.d| = 0.1; 9.6e-6 r measured without the
/// Newton steps), the Newton steps on the factored quartic take t to f32's rounding
/// (2.3e-6 r measured), so this holds them to their work.
const TORUS_NEWTON_TOL: f64 = 5e-6;

/// Prints a family's tally and holds the torus to [`TORUS_NEWTON_TOL`].
fn report(s: &Shape, tally: &Tally, what: &str) {
    eprintln!("{} {what}: {tally:?}", s.info.id);
    if s.info.id == "torus" {
        assert!(
            tally.max_along <= TORUS_NEWTON_TOL,
            "torus {what}: {:e} r along the ray: {tally:?}",
            tally.max_along
        );
    }
}

/// Checks one ray: the same outcome as the brute force, and on a hit t within TOL size
/// of it across the surface (|dt| |N.d|) and, unless the hit is grazing, along the ray
/// (|dt|); and `surface_at` keeps the hit on the surface.
fn check(s: &Shape, o: Vec3, d: Vec3, tally: &mut Tally, what: &str) {
    let want = brute(s, o, d);
    let got = s.intersect(o, d);
    let sz = size(s);
    match (got, want) {
        (Intersection::Hit(t), Want::Hit(tw)) => {
            tally.hits += 1;
            let p = o.as_dvec3() + tw * d.as_dvec3();
            let n = surface_normal(s, p);
            let cos = n.dot(d.as_dvec3()).abs();
            let err = (t as f64 - tw).abs() / sz;
            tally.max_across = tally.max_across.max(err * cos);
            if cos >= GRAZING {
                tally.max_along = tally.max_along.max(err);
            } else {
                tally.grazing += 1;
            }
            assert!(
                err * cos <= TOL && (cos < GRAZING || err <= TOL),
                "{} {what}: o {o} d {d}: t {t} against {tw}: {err:e} size along the ray, {:e} across (|N.d| {cos})",
                s.info.id,
                err * cos
            );
            // The hit's surface point: on the ray, within the same tolerance across.
            let x = o + t * d;
            let sp = s.surface_at(x);
            let off = (sp.p - x).as_dvec3().dot(n).abs() / sz;
            assert!(
                off <= TOL,
                "{} {what}: o {o} d {d}: surface_at moved the hit {off:e} across",
                s.info.id
            );
        }
        (Intersection::Culled, Want::Culled) => tally.culled += 1,
        (Intersection::Miss, Want::Miss) => tally.misses += 1,
        _ => panic!(
            "{} {what}: o {o} d {d}: {got:?}, the brute force {want:?}",
            s.info.id
        ),
    }
}

/// The outward unit normal at a point of the shape, from `signed`'s gradient.
fn surface_normal(s: &Shape, p: DVec3) -> DVec3 {
    let e = 1e-6 * size(s);
    let g = |a: DVec3| signed(s, p + a * e) - signed(s, p - a * e);
    DVec3::new(g(DVec3::X), g(DVec3::Y), g(DVec3::Z)).normalize()
}

fn unit(rng: &mut Rng) -> DVec3 {
    let z = rng.range(-1.0, 1.0) as f64;
    let phi = rng.range(0.0, std::f32::consts::TAU) as f64;
    let s = (1.0 - z * z).sqrt();
    DVec3::new(s * phi.cos(), s * phi.sin(), z)
}

#[test]
fn random_rays_agree_with_the_brute_force() {
    for s in test_shapes() {
        let mut rng = Rng::new(0x5eed_0001);
        let mut tally = Tally::default();
        let sz = size(&s);
        for i in 0..400 {
            let (o, d) = match bound(&s) {
                Some(b) => {
                    // From 1.5 to 4 bounds away, at a point of the bounding cube
                    // 1.2 bounds wide: most hit, some miss.
                    let o = unit(&mut rng) * b * rng.range(1.5, 4.0) as f64;
                    let aim = DVec3::new(
                        rng.range(-1.2, 1.2) as f64,
                        rng.range(-1.2, 1.2) as f64,
                        rng.range(-1.2, 1.2) as f64,
                    ) * b;
                    (o, (aim - o).normalize())
                }
                None => {
                    // Above and, one in four, below the plane; any direction.
                    let z = if i % 4 == 0 {
                        -rng.range(0.1, 3.0)
                    } else {
                        rng.range(0.1, 3.0)
                    } as f64;
                    let o = DVec3::new(rng.range(-3.0, 3.0) as f64, rng.range(-3.0, 3.0) as f64, z)
                        * sz;
                    let mut d = unit(&mut rng);
                    // No ray so shallow that f32's t (6e-8 t) is the error: the grazing
                    // rays below take those.
                    if d.z.abs() < 0.1 {
                        d.z = 0.1f64.copysign(d.z);
                        d = d.normalize();
                    }
                    (o, d)
                }
            };
            check(&s, o.as_vec3(), d.as_vec3(), &mut tally, "random ray");
        }
        report(&s, &tally, "random rays");
        assert!(
            tally.hits >= 100 && tally.misses >= 20,
            "{} {tally:?}",
            s.info.id
        );
        if s.is_plane() {
            assert!(tally.culled >= 20, "plane: no ray from below: {tally:?}");
        }
    }
}

#[test]
fn grazing_rays_agree_with_the_brute_force() {
    // Rays that touch the surface at a small angle (most hits grazing: held across the
    // surface, see GRAZING).
    for s in test_shapes() {
        let mut rng = Rng::new(0x5eed_0002);
        let mut tally = Tally::default();
        let sz = size(&s) as f32;
        let far = bound(&s).map_or(5.0 * sz, |b| 3.0 * b as f32);
        for i in 0..400 {
            let u = rng.next_f32();
            let v = if s.info.id == "sphere" {
                rng.range(0.05, 0.95)
            } else {
                rng.next_f32()
            };
            let sp = (s.info.surface)(&s, u, v);
            let beta = rng.range(0.0, std::f32::consts::TAU);
            let tan = beta.cos() * sp.t + beta.sin() * sp.b;
            let (o, d) = if i % 2 == 0 {
                // A tangent line moved across by s = +-10^[-4, -2] size: inside or
                // outside a convex part, either on a saddle (the torus's inner half).
                let off =
                    10f32.powf(rng.range(-4.0, -2.0)) * sz * if i % 4 == 0 { 1.0 } else { -1.0 };
                (sp.p + off * sp.n - far * tan, tan)
            } else {
                // Into the surface at 10^[-3, -1.5] radians.
                let a = 10f32.powf(rng.range(-3.0, -1.5));
                let d = (a.cos() * tan - a.sin() * sp.n).normalize();
                (sp.p - far * d, d)
            };
            check(&s, o, d, &mut tally, "grazing ray");
        }
        report(&s, &tally, "grazing rays");
        assert!(tally.hits >= 150, "{} {tally:?}", s.info.id);
        if !s.is_plane() {
            assert!(tally.misses >= 20, "{} {tally:?}", s.info.id);
        }
    }
}

#[test]
fn rays_through_the_torus_hole_agree_with_the_brute_force() {
    let s = test_shapes()
        .into_iter()
        .find(|s| s.info.id == "torus")
        .unwrap();
    let (rr, r) = (s.radius, s.tube);
    let mut rng = Rng::new(0x5eed_0003);
    let mut tally = Tally::default();
    for i in 0..400 {
        // From above or below, at a point of the hole's disc (z = 0, within R - r, the
        // rim grazed where it comes near R - r), or a vertical ray at R - r +- 10^[-4, -2] r.
        let (o, d) = if i % 4 == 3 {
            let rho = rr - r
                + 10f32.powf(rng.range(-4.0, -2.0)) * r * if i % 8 == 3 { 1.0 } else { -1.0 };
            let phi = rng.range(0.0, std::f32::consts::TAU);
            let sign = if i % 16 < 8 { 1.0 } else { -1.0 };
            let o = Vec3::new(rho * phi.cos(), rho * phi.sin(), sign * 3.0 * (rr + r));
            (o, Vec3::new(0.0, 0.0, -sign))
        } else {
            let rho = (rr - r) * rng.next_f32().sqrt();
            let phi = rng.range(0.0, std::f32::consts::TAU);
            let aim = Vec3::new(rho * phi.cos(), rho * phi.sin(), 0.0);
            let mut w = unit(&mut rng).as_vec3();
            w.z = w.z.abs().max(0.2) * if i % 2 == 0 { 1.0 } else { -1.0 };
            let o = aim + w.normalize() * rng.range(2.0, 4.0) * (rr + r);
            (o, (aim - o).normalize())
        };
        check(&s, o, d, &mut tally, "ray through the hole");
    }
    report(&s, &tally, "rays through the hole");
    assert!(tally.hits >= 40 && tally.misses >= 100, "{tally:?}");
}

#[test]
fn back_faces_are_culled() {
    let shapes = test_shapes();
    let by = |id: &str| shapes.iter().find(|s| s.info.id == id).unwrap().clone();
    let (cyl, sphere, plane) = (by("cylinder"), by("sphere"), by("plane"));
    let (r, h) = (cyl.radius, cyl.height);
    let mut rng = Rng::new(0x5eed_0004);
    let mut tally = Tally::default();
    for i in 0..200 {
        let phi = rng.range(0.0, std::f32::consts::TAU);
        let wall = Vec3::new(r * phi.cos(), r * phi.sin(), rng.range(-0.45, 0.45) * h);
        let o = if i % 2 == 0 {
            // Above or below the open ends, seeing the inside wall through them.
            let sign = if i % 4 == 0 { 1.0 } else { -1.0 };
            let rho = rng.range(0.0, 0.5) * r;
            let a = rng.range(0.0, std::f32::consts::TAU);
            Vec3::new(rho * a.cos(), rho * a.sin(), sign * rng.range(0.6, 3.0) * h)
        } else {
            // Inside the tube.
            let rho = rng.range(0.0, 0.9) * r;
            let a = rng.range(0.0, std::f32::consts::TAU);
            Vec3::new(rho * a.cos(), rho * a.sin(), rng.range(-0.45, 0.45) * h)
        };
        let d = (wall - o).normalize();
        assert_eq!(
            cyl.intersect(o, d),
            Intersection::Culled,
            "cylinder: o {o} d {d}"
        );
        check(&cyl, o, d, &mut tally, "ray at the inside");
    }
    assert_eq!(tally.culled, 200, "{tally:?}");
    // The same wall points seen from outside are hits.
    let o = Vec3::new(3.0 * r, 0.0, 0.1 * h);
    assert!(
        matches!(cyl.intersect(o, -Vec3::X), Intersection::Hit(t) if (t - 2.0 * r).abs() < 1e-5)
    );
    // A sphere seen from inside: its first root is the far side, a back face.
    let o = Vec3::new(0.3, -0.2, 0.1) * sphere.radius;
    assert_eq!(
        sphere.intersect(o, Vec3::new(0.6, 0.0, 0.8)),
        Intersection::Culled
    );
    // The plane from below, and from above looking up or along it.
    let up = Vec3::new(0.3, 0.0, 1.0).normalize();
    assert_eq!(
        plane.intersect(Vec3::new(0.0, 0.0, -1.0), up),
        Intersection::Culled
    );
    assert_eq!(
        plane.intersect(Vec3::new(0.0, 0.0, 1.0), up),
        Intersection::Miss
    );
    assert_eq!(
        plane.intersect(
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(1.0, 0.0, -1e-7).normalize()
        ),
        Intersection::Miss
    );
    assert_eq!(
        plane.intersect(Vec3::new(0.0, 0.0, 1.0), -up),
        Intersection::Hit(1.0 / up.z)
    );
}

/// (u, v) on the shape where its frame is tested: the plane's over a few tiles, the
/// sphere's away from the poles (there dp/du = 0; `poles_keep_a_unit_frame` takes them).
fn sample_uv(s: &Shape, rng: &mut Rng) -> (f32, f32) {
    match s.info.id {
        "plane" => (rng.range(-3.0, 3.0), rng.range(-3.0, 3.0)),
        "sphere" => (rng.next_f32(), rng.range(0.02, 0.98)),
        _ => (rng.next_f32(), rng.next_f32()),
    }
}

fn pos(s: &Shape, u: f64, v: f64) -> DVec3 {
    (s.info.position)(s, u as f32, v as f32).as_dvec3()
}

#[test]
fn frame_matches_finite_differences() {
    // Central differences with step 1e-3 in u and v of f32 positions: truncation
    // (2 pi)^3 h^2 / 6 ~ 4e-5 and rounding 1e-7 / h ~ 1e-4 of |dp/du|; the tolerances,
    // 1e-3 of the derivative's length, are ten times that (a dropped factor, sign or
    // 2 pi fails by far more). dN against differences of N likewise: 1e-3 absolute
    // (|N| = 1) plus 1e-3 of |dN|.
    let h = 1e-3f64;
    for s in test_shapes() {
        let mut rng = Rng::new(0x5eed_0005);
        let sz = size(&s);
        let (mut e_dp, mut e_dn) = (0.0f64, 0.0f64);
        for _ in 0..500 {
            let (u, v) = sample_uv(&s, &mut rng);
            let sp = (s.info.surface)(&s, u, v);
            let (uf, vf) = (u as f64, v as f64);
            let what = format!("{} at (u, v) = ({u}, {v})", s.info.id);
            assert_eq!((sp.u, sp.v), (u, v), "{what}");
            assert!(
                (sp.p.as_dvec3() - pos(&s, uf, vf)).length() <= 1e-6 * sz,
                "{what}: p"
            );
            let fu = (pos(&s, uf + h, vf) - pos(&s, uf - h, vf)) / (2.0 * h);
            let fv = (pos(&s, uf, vf + h) - pos(&s, uf, vf - h)) / (2.0 * h);
            let (t, b, n) = (sp.t.as_dvec3(), sp.b.as_dvec3(), sp.n.as_dvec3());
            // The stored derivatives.
            for (got, fd, name) in [(sp.dpdu, fu, "dp/du"), (sp.dpdv, fv, "dp/dv")] {
                let e = (got.as_dvec3() - fd).length() / fd.length();
                e_dp = e_dp.max(e);
                assert!(e <= 1e-3, "{what}: {name} {got} against {fd}: {e:e}");
            }
            // An orthonormal right-handed frame, B = N x T.
            for (a, name) in [(t, "T"), (b, "B"), (n, "N")] {
                assert!(
                    (a.length() - 1.0).abs() < 1e-5,
                    "{what}: |{name}| = {}",
                    a.length()
                );
            }
            assert!(
                t.dot(n).abs() < 1e-5 && t.dot(b).abs() < 1e-5 && b.dot(n).abs() < 1e-5,
                "{what}"
            );
            assert!((n.cross(t) - b).length() < 1e-5, "{what}: B != N x T");
            // T along dp/du, N across dp/du and dp/dv, B along dp/dv made orthogonal.
            assert!(
                (t - fu.normalize()).length() <= 1e-3,
                "{what}: T {t} against {fu}"
            );
            assert!(
                n.dot(fu.normalize()).abs() <= 1e-3 && n.dot(fv.normalize()).abs() <= 1e-3,
                "{what}: N {n}"
            );
            let fv_t = fv - fv.dot(t) * t - fv.dot(n) * n;
            assert!(
                (b - fv_t.normalize()).length() <= 1e-3,
                "{what}: B {b} against {fv}"
            );
            // Outward: the signed function grows along N.
            let p = sp.p.as_dvec3();
            let e = 1e-3 * sz;
            assert!(
                signed(&s, p + e * n) > 0.0 && signed(&s, p - e * n) < 0.0,
                "{what}: N {n} inward"
            );
            // dN against differences of N.
            let nn = |u: f64, v: f64| (s.info.surface)(&s, u as f32, v as f32).n.as_dvec3();
            let fnu = (nn(uf + h, vf) - nn(uf - h, vf)) / (2.0 * h);
            let fnv = (nn(uf, vf + h) - nn(uf, vf - h)) / (2.0 * h);
            for (got, fd, name) in [(sp.dndu, fnu, "dN/du"), (sp.dndv, fnv, "dN/dv")] {
                let e = (got.as_dvec3() - fd).length();
                e_dn = e_dn.max(e / (1.0 + fd.length()));
                assert!(
                    e <= 1e-3 * (1.0 + fd.length()),
                    "{what}: {name} {got} against {fd}: {e:e}"
                );
            }
        }
        eprintln!(
            "{}: largest relative dp error {e_dp:e}, dN error {e_dn:e}",
            s.info.id
        );
    }
}

#[test]
fn frame_against_analytic_curvature() {
    // dN/du = k dp/du along the principal directions: the plane 0, the sphere 1 / R both
    // ways, the cylinder 1 / R round and 0 along, the torus cos theta / (R + r cos theta)
    // round and 1 / r along: independent of the finite differences above.
    let mut rng = Rng::new(0x5eed_0006);
    for s in test_shapes() {
        let (rr, r) = (s.radius, s.tube);
        for _ in 0..100 {
            let (u, v) = sample_uv(&s, &mut rng);
            let sp = (s.info.surface)(&s, u, v);
            let (ku, kv) = match s.info.id {
                "plane" => (0.0, 0.0),
                "sphere" => (1.0 / rr, 1.0 / rr),
                "cylinder" => (1.0 / rr, 0.0),
                _ => {
                    let ct = (std::f32::consts::TAU * v).cos();
                    (ct / (rr + r * ct), 1.0 / r)
                }
            };
            assert!(
                (sp.dndu - ku * sp.dpdu).length() <= 1e-5 * (1.0 + sp.dndu.length()),
                "{} ({u}, {v})",
                s.info.id
            );
            assert!(
                (sp.dndv - kv * sp.dpdv).length() <= 1e-5 * (1.0 + sp.dndv.length()),
                "{} ({u}, {v})",
                s.info.id
            );
        }
    }
}

#[test]
fn poles_keep_a_unit_frame() {
    let s = test_shapes()
        .into_iter()
        .find(|s| s.info.id == "sphere")
        .unwrap();
    for v in [0.0f32, 1.0] {
        for u in [0.0f32, 0.3, 0.77] {
            let sp = (s.info.surface)(&s, u, v);
            let phi = std::f32::consts::TAU * u;
            assert!(
                (sp.t - Vec3::new(-phi.sin(), phi.cos(), 0.0)).length() < 1e-6,
                "T at v {v}"
            );
            assert!(
                sp.dpdu.length() < 1e-6 && (sp.n.z.abs() - 1.0).abs() < 1e-6,
                "v {v}: {sp:?}"
            );
            assert!(
                (sp.b.length() - 1.0).abs() < 1e-6 && sp.b.dot(sp.n).abs() < 1e-6,
                "v {v}: {sp:?}"
            );
        }
        // surface_at the pole itself: u = 0, a finite unit frame.
        let p = Vec3::new(0.0, 0.0, if v == 0.0 { -1.0 } else { 1.0 } * s.radius);
        let sp = s.surface_at(p);
        assert_eq!((sp.u, sp.v), (0.0, v), "{sp:?}");
        assert!(
            (sp.t - Vec3::Y).length() < 1e-6 && (sp.n - p / s.radius).length() < 1e-6,
            "{sp:?}"
        );
    }
    // Near a pole and across the seam, T from surface_at is continuous in the point.
    for s in test_shapes() {
        let mut rng = Rng::new(0x5eed_0007);
        for _ in 0..200 {
            let (u, v) = sample_uv(&s, &mut rng);
            let p = (s.info.position)(&s, u, v);
            let a = s.surface_at(p);
            for k in 0..3 {
                let mut dp = Vec3::ZERO;
                dp[k] = 1e-4 * size(&s) as f32;
                let b = s.surface_at(p + dp);
                assert!(
                    (a.t - b.t).length() < 1e-2 && (a.n - b.n).length() < 1e-2,
                    "{} at (u, v) ({u}, {v}): T {} then {}",
                    s.info.id,
                    a.t,
                    b.t
                );
            }
        }
        let seam = |phi: f32| {
            s.surface_at((s.info.position)(&s, phi / std::f32::consts::TAU, 0.3))
                .t
        };
        assert!(
            (seam(-1e-4) - seam(1e-4)).length() < 1e-3 || s.is_plane(),
            "{}",
            s.info.id
        );
    }
}

#[test]
fn uv_inverts_position() {
    // f32 atan2 and sin/cos: the round trip measured is within 1.2e-7 (one f32 ulp at
    // 1); 2e-6 leaves room for other platforms' libm, and a swapped or mis-scaled
    // coordinate fails by far more. u (and the torus's v) compared on the circle.
    let circ = |a: f32, b: f32| {
        let d = (a - b).rem_euclid(1.0);
        d.min(1.0 - d)
    };
    for s in test_shapes() {
        let mut rng = Rng::new(0x5eed_0008);
        let mut worst = 0.0f32;
        for _ in 0..2000 {
            let (u, v) = match s.info.id {
                "sphere" => (rng.next_f32(), rng.range(0.01, 0.99)),
                _ => sample_uv(&s, &mut rng),
            };
            let p = (s.info.position)(&s, u, v);
            let (u2, v2) = (s.info.uv)(&s, p);
            let (eu, ev) = match s.info.id {
                "plane" => (
                    (u2 - u).abs() / u.abs().max(1.0),
                    (v2 - v).abs() / v.abs().max(1.0),
                ),
                "torus" => (circ(u2, u), circ(v2, v)),
                _ => (circ(u2, u), (v2 - v).abs()),
            };
            if !s.is_plane() {
                assert!((0.0..1.0).contains(&u2), "{}: u {u2}", s.info.id);
            }
            if s.info.id == "torus" {
                assert!((0.0..1.0).contains(&v2), "torus: v {v2}");
            }
            worst = worst.max(eu.max(ev));
            assert!(
                eu <= 2e-6 && ev <= 2e-6,
                "{}: ({u}, {v}) came back ({u2}, {v2})",
                s.info.id
            );
        }
        eprintln!("{}: uv round trip within {worst:e}", s.info.id);
    }
}

#[test]
fn default_tiles_v_values() {
    let by = |id: &str| Shape::new(shape_by_id(id).unwrap());
    let close = |a: f32, b: f32| (a - b).abs() < 1e-5 * b.abs().max(1.0);
    // The plane keeps today's texels at every aspect.
    let plane = Shape::plane(0.7);
    assert_eq!((plane.info.default_tiles_v)(&plane, 1.0), 1.0);
    assert_eq!(plane.tiles_v(512, 256), 1.0);
    // The sphere: n_u / 2 times W / H.
    let sphere = Shape {
        tiles_u: 6,
        ..by("sphere")
    };
    assert!(close((sphere.info.default_tiles_v)(&sphere, 1.0), 3.0));
    assert!(close(sphere.tiles_v(512, 256), 6.0));
    // The cylinder: n_u h_c / (2 pi R) times W / H.
    let cyl = Shape {
        tiles_u: 5,
        radius: 0.8,
        height: 3.0,
        ..by("cylinder")
    };
    let want = 5.0 * 3.0 / (std::f32::consts::TAU * 0.8);
    assert!(close((cyl.info.default_tiles_v)(&cyl, 1.0), want));
    assert!(close(cyl.tiles_v(256, 512), want / 2.0));
    // The torus: max(1, round(n_u r / R W / H)), the aspect before rounding.
    let torus = Shape {
        tiles_u: 4,
        radius: 1.0,
        tube: 0.4,
        ..by("torus")
    };
    let f = |s: &Shape, a: f32| (s.info.default_tiles_v)(s, a);
    assert_eq!(f(&torus, 1.0), 2.0); // 1.6
    assert_eq!(f(&torus, 1.5), 2.0); // 2.4, not round(1.6) * 1.5 = 3
    assert_eq!(f(&torus, 2.0), 3.0); // 3.2
    assert_eq!(f(&torus, 0.25), 1.0); // 0.4, at least 1
    assert_eq!(torus.tiles_v(1024, 256), 6.0); // 6.4
    // A set n_v wins.
    assert_eq!(
        Shape {
            tiles_v: Some(2.5),
            ..torus
        }
        .tiles_v(64, 64),
        2.5
    );
}

#[test]
fn near_pole_is_the_sphere_within_delta() {
    let delta = 2f32.to_radians();
    let sphere = Shape::new(shape_by_id("sphere").unwrap());
    let at = |theta_deg: f32| 0.5 + theta_deg / 180.0;
    let f = |v: f32| (sphere.info.near_pole)(&sphere, 0.3, v, delta);
    assert!(f(0.0) && f(1.0) && f(at(88.5)) && f(at(-88.5)));
    assert!(!f(at(87.5)) && !f(at(-87.5)) && !f(0.5) && !f(at(45.0)));
    // A wider delta takes more.
    assert!((sphere.info.near_pole)(
        &sphere,
        0.3,
        at(80.0),
        15f32.to_radians()
    ));
    for id in ["plane", "cylinder", "torus"] {
        let s = Shape::new(shape_by_id(id).unwrap());
        for v in [0.0, 0.25, 0.5, 1.0] {
            assert!(!(s.info.near_pole)(&s, 0.0, v, delta), "{id} at v {v}");
        }
    }
}

#[test]
fn the_list_of_shapes() {
    let ids: Vec<&str> = SHAPES.iter().map(|s| s.id).collect();
    assert_eq!(ids, ["plane", "sphere", "cylinder", "torus"]);
    for s in SHAPES {
        assert!(std::ptr::eq(shape_by_id(s.id).unwrap(), *s));
        assert!(!s.name.is_empty() && !s.about.is_empty());
        Shape::new(s).validate().unwrap();
    }
    assert!(shape_by_id("cube").is_none());
    assert!(Shape::new(&plane::INFO).is_plane() && !Shape::new(&torus::INFO).is_plane());
}

/// The plane's texels are today's whatever tiles_u says: n_u is 1 there (the CLI's
/// --tiles-u is the curved shapes').
#[test]
fn the_plane_ignores_tiles_per_revolution() {
    let mut s = Shape::plane(0.5);
    s.tiles_u = 4;
    assert_eq!(s.n_u(), 1.0);
    assert_eq!(s.texel(0.25, 0.5, 64, 32), glam::Vec2::new(16.0, -16.0));
    let t = Shape::new(&sphere::INFO);
    assert_eq!(t.n_u(), 4.0);
}
