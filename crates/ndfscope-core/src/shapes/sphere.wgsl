// The sphere of radius R (sphere.rs): the stable quadratic with the discriminant as
// R^2 - |o x d|^2, its back faces culled; phi = 2 pi u, theta = pi (v - 1/2), cos theta
// clamped at 0, T from its formula.

fn sphere_intersect(s: ShapeSettings, o: vec3f, d: vec3f) -> f32 {
    let r2 = s.radius * s.radius;
    let b = dot(d, o);
    let q0 = dot(o, o) - r2;
    let oxd = cross(o, d);
    let disc = r2 - dot(oxd, oxd);
    if disc < 0.0 {
        return SHAPE_MISS;
    }
    let r = shape_stable_roots(1.0, b, q0, disc);
    // The lower root a front face; an upper one first (the eye inside) or a tangent ray
    // culled.
    if r.ok && r.lo > 0.0 && disc > 0.0 {
        return r.lo;
    }
    return SHAPE_MISS;
}

fn sphere_uv(s: ShapeSettings, p: vec3f) -> vec2f {
    let theta = atan2(p.z, shape_hypot(p.x, p.y));
    return vec2f(shape_turn_of(p.y, p.x), clamp(theta / SHAPE_PI + 0.5, 0.0, 1.0));
}

fn sphere_surface(s: ShapeSettings, u: f32, v: f32) -> ShapeSurface {
    let phi = SHAPE_TAU * u;
    let theta = SHAPE_PI * (v - 0.5);
    let sp = sin(phi);
    let cp = cos(phi);
    let st = sin(theta);
    let ct = max(cos(theta), 0.0);
    let r = s.radius;
    var out: ShapeSurface;
    out.n = vec3f(ct * cp, ct * sp, st);
    out.p = r * out.n;
    out.u = u;
    out.v = v;
    out.t = vec3f(-sp, cp, 0.0);
    out.b = vec3f(-st * cp, -st * sp, ct);
    out.dpdu = (SHAPE_TAU * r * ct) * out.t;
    out.dpdv = (SHAPE_PI * r) * out.b;
    out.dndu = out.dpdu / r;
    out.dndv = out.dpdv / r;
    return out;
}
