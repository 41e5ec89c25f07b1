// The plane z = 0 (plane.rs): p(u, v) = (L u, L v, 0), the world's frame. The GPU's pane
// on the plane is today's perspective pane (pane.wgsl's `ray_hit`), which this file
// mirrors; it is here so that every shape has its file.

fn plane_intersect(s: ShapeSettings, o: vec3f, d: vec3f) -> f32 {
    if o.z > 0.0 && d.z < -1e-6 {
        return -o.z / d.z;
    }
    return SHAPE_MISS;
}

fn plane_uv(s: ShapeSettings, p: vec3f) -> vec2f {
    return vec2f(p.x / s.tile, p.y / s.tile);
}

fn plane_surface(s: ShapeSettings, u: f32, v: f32) -> ShapeSurface {
    var out: ShapeSurface;
    out.p = vec3f(s.tile * u, s.tile * v, 0.0);
    out.u = u;
    out.v = v;
    out.t = vec3f(1.0, 0.0, 0.0);
    out.b = vec3f(0.0, 1.0, 0.0);
    out.n = vec3f(0.0, 0.0, 1.0);
    out.dpdu = vec3f(s.tile, 0.0, 0.0);
    out.dpdv = vec3f(0.0, s.tile, 0.0);
    out.dndu = vec3f(0.0);
    out.dndv = vec3f(0.0);
    return out;
}
