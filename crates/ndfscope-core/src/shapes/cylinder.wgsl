// The open cylinder of radius R and height h_c (cylinder.rs): the stable quadratic in
// (x, y) with the discriminant as a R^2 - (o.x d.y - o.y d.x)^2, each root counted where
// |z| <= h_c / 2, the inside culled.

fn cylinder_intersect(s: ShapeSettings, o: vec3f, d: vec3f) -> f32 {
    let r = s.radius;
    let a = d.x * d.x + d.y * d.y;
    if a == 0.0 {
        return SHAPE_MISS;
    }
    let b = o.x * d.x + o.y * d.y;
    let q0 = o.x * o.x + o.y * o.y - r * r;
    let c = o.x * d.y - o.y * d.x;
    let disc = a * r * r - c * c;
    if disc < 0.0 {
        return SHAPE_MISS;
    }
    let roots = shape_stable_roots(a, b, q0, disc);
    if !roots.ok {
        return SHAPE_MISS;
    }
    let lo = roots.lo;
    // The lower root is the outside; the upper one first (in through an open end) or a
    // tangent ray is culled.
    if lo > 0.0 && abs(o.z + lo * d.z) <= 0.5 * s.height && disc > 0.0 {
        return lo;
    }
    return SHAPE_MISS;
}

fn cylinder_uv(s: ShapeSettings, p: vec3f) -> vec2f {
    return vec2f(shape_turn_of(p.y, p.x), p.z / s.height + 0.5);
}

fn cylinder_surface(s: ShapeSettings, u: f32, v: f32) -> ShapeSurface {
    let phi = SHAPE_TAU * u;
    let sp = sin(phi);
    let cp = cos(phi);
    var out: ShapeSurface;
    out.t = vec3f(-sp, cp, 0.0);
    out.p = vec3f(s.radius * cp, s.radius * sp, s.height * (v - 0.5));
    out.u = u;
    out.v = v;
    out.b = vec3f(0.0, 0.0, 1.0);
    out.n = vec3f(cp, sp, 0.0);
    out.dpdu = (SHAPE_TAU * s.radius) * out.t;
    out.dpdv = vec3f(0.0, 0.0, s.height);
    out.dndu = SHAPE_TAU * out.t;
    out.dndv = vec3f(0.0);
    return out;
}
