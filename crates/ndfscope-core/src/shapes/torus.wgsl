// The torus of radii R > r about the z axis (torus.rs): the ray clipped to the slab
// |z| <= r and the cylinder x^2 + y^2 <= (R + r)^2 (each widened by 1e-5 r), marched
// there by the exact distance g (no step crosses the surface: the first root), g <= 1e-6 r
// a hit, leaving the interval or TORUS_MAX_STEPS steps a miss; then up to two Newton steps
// on the factored quartic, each kept if it moves t by < 1e-5 r; N.d >= 0 culled.
// The march's loop runs at most 10^4 times, under the 65535 loop iterations lavapipe
// allows an invocation in all, with room for the kernel's loops after it (and for the
// four neighbours' rays a pane's one-pixel dN marches: 5 10^4 in all, pane_shape.wgsl).

/// torus::MAX_STEPS.
const TORUS_MAX_STEPS: u32 = 10000u;

/// The exact distance to the torus, negative inside.
fn torus_distance(s: ShapeSettings, p: vec3f) -> f32 {
    let rho = shape_hypot(p.x, p.y);
    return shape_hypot(rho - s.radius, p.z) - s.tube;
}

/// The part [t0, t1] of t >= 0 in the bounding box (x, y: t0 > t1 where there is none).
fn torus_clip(s: ShapeSettings, o: vec3f, d: vec3f) -> vec2f {
    let none = vec2f(1.0, 0.0);
    let pad = 1e-5 * s.tube;
    var t0 = 0.0;
    var t1 = 3.0e38;
    let zr = s.tube + pad;
    if d.z == 0.0 {
        if abs(o.z) > zr {
            return none;
        }
    } else {
        let a = (-zr - o.z) / d.z;
        let b = (zr - o.z) / d.z;
        t0 = max(t0, min(a, b));
        t1 = min(t1, max(a, b));
    }
    let rb = s.radius + s.tube + pad;
    let a = d.x * d.x + d.y * d.y;
    let c = o.x * o.x + o.y * o.y - rb * rb;
    if a == 0.0 {
        if c > 0.0 {
            return none;
        }
    } else {
        let b = o.x * d.x + o.y * d.y;
        let cr = o.x * d.y - o.y * d.x;
        let disc = a * rb * rb - cr * cr;
        if disc < 0.0 {
            return none;
        }
        let r = shape_stable_roots(a, b, c, disc);
        if !r.ok {
            return none;
        }
        t0 = max(t0, r.lo);
        t1 = min(t1, r.hi);
    }
    if t0 <= t1 {
        return vec2f(t0, t1);
    }
    return none;
}

fn torus_intersect(s: ShapeSettings, o: vec3f, d: vec3f) -> f32 {
    let span = torus_clip(s, o, d);
    if !(span.x <= span.y) {
        return SHAPE_MISS;
    }
    let eps = 1e-6 * s.tube;
    var t = span.x;
    var hit = false;
    for (var i = 0u; i < TORUS_MAX_STEPS; i++) {
        let g = torus_distance(s, o + t * d);
        if g <= eps {
            hit = true;
            break;
        }
        t += g;
        if t > span.y {
            break;
        }
    }
    if !hit {
        return SHAPE_MISS;
    }
    let rr = s.radius * s.radius;
    let r2 = s.tube * s.tube;
    for (var i = 0u; i < 2u; i++) {
        let p = o + t * d;
        let k = dot(p, p) + rr - r2;
        // f4 = (k - 2 R rho) (k + 2 R rho), its first factor g (g + 2 r).
        let rho = shape_hypot(p.x, p.y);
        let g = shape_hypot(rho - s.radius, p.z) - s.tube;
        let f = g * (g + 2.0 * s.tube) * (k + 2.0 * s.radius * rho);
        let df = 4.0 * k * dot(p, d) - 8.0 * rr * (p.x * d.x + p.y * d.y);
        let step = -f / df;
        // NaN (df = 0) fails the test too.
        if abs(step) < 1e-5 * s.tube {
            t += step;
        } else {
            break;
        }
    }
    let p = o + t * d;
    let rho = shape_hypot(p.x, p.y);
    let k = (rho - s.radius) / rho;
    let n = vec3f(k * p.x, k * p.y, p.z);
    if dot(n, d) >= 0.0 {
        return SHAPE_MISS;
    }
    return t;
}

fn torus_uv(s: ShapeSettings, p: vec3f) -> vec2f {
    return vec2f(shape_turn_of(p.y, p.x), shape_turn_of(p.z, shape_hypot(p.x, p.y) - s.radius));
}

fn torus_surface(s: ShapeSettings, u: f32, v: f32) -> ShapeSurface {
    let phi = SHAPE_TAU * u;
    let theta = SHAPE_TAU * v;
    let sp = sin(phi);
    let cp = cos(phi);
    let st = sin(theta);
    let ct = cos(theta);
    let w = s.radius + s.tube * ct;
    var out: ShapeSurface;
    out.t = vec3f(-sp, cp, 0.0);
    out.b = vec3f(-st * cp, -st * sp, ct);
    out.p = vec3f(w * cp, w * sp, s.tube * st);
    out.u = u;
    out.v = v;
    out.n = vec3f(ct * cp, ct * sp, st);
    out.dpdu = (SHAPE_TAU * w) * out.t;
    out.dpdv = (SHAPE_TAU * s.tube) * out.b;
    out.dndu = (SHAPE_TAU * ct) * out.t;
    out.dndv = SHAPE_TAU * out.b;
    return out;
}
