// Where a perspective pixel's centre is on a shape, part of a method's radiance pass
// (after pane.wgsl, the shapes' common WGSL, each shape's own file and the dispatch
// shaders.rs writes from shapes::SHAPES: `shape_intersect`, `shape_uv`, `shape_surface`
// on U.shape): render::curved::ShapeView::pixel. The centre ray (the camera's ray as
// `ray_hit` makes it) meets the shape at x_c, its (u, v) and frame; the rays through the
// centres one pixel right and one pixel down meet the tangent plane at x_c (pbrt-v4's
// ComputeDifferentials: N.d < 0 and t > 0, else the footprint is unbounded and the
// kernel reads the top level), dp/dx and dp/dy give (du, dv) per pixel by
// (A^T A)^-1 A^T, A = [dp/du dp/dv], and (du, dv) times the texels per unit of (u, v) the
// plane's one-pixel differences. The light and the viewer go to the method in the frame
// at x_c (T, B, N).

/// A perspective pixel's centre: its hit (`ok` false where the ray misses; texel
/// coordinates, and the viewer in the frame), the kernel's derivatives and the light in
/// the frame.
struct ViewPixel {
    c: Hit,
    d: Derivs,
    l: vec3f,
}

fn shape_settings() -> ShapeSettings {
    return ShapeSettings(U.tile, U.shape_radius, U.shape_height, U.shape_tube);
}

/// Perspective::ray_dir for image point (px, py), as `ray_hit` computes it.
fn shape_ray_dir(px: f32, py: f32) -> vec3f {
    let t = U.tan_half_fov_y;
    let aspect = U.aspect;
    let w = f32(U.pane_size.x);
    let h = f32(U.pane_size.y);
    let sx = (2.0 * px / w - 1.0) * t * aspect;
    let sy = (1.0 - 2.0 * py / h) * t;
    return normalize(U.forward + U.right * sx + U.up * sy);
}

/// ShapeView::trace: the ray's first front-face hit x = o + d t and the surface there
/// (`ok` false where it misses or meets a back face).
struct ShapeTrace {
    ok: bool,
    x: vec3f,
    c: ShapeSurface,
}

fn shape_trace(o: vec3f, d: vec3f) -> ShapeTrace {
    var out: ShapeTrace;
    let s = shape_settings();
    let t = shape_intersect(s, o, d);
    if !(t >= 0.0) {
        return out;
    }
    out.ok = true;
    out.x = o + d * t;
    let uv = shape_uv(s, out.x);
    out.c = shape_surface(s, uv.x, uv.y);
    return out;
}

/// One differential ray (through image point (qx, qy)) met on the tangent plane at x_c:
/// dp and its (du, dv); `ok` false where it misses that plane.
struct ShapeDifferential {
    ok: bool,
    dp: vec3f,
    duv: vec2f,
}

fn shape_differential(c: ShapeSurface, xc: vec3f, qx: f32, qy: f32) -> ShapeDifferential {
    var out: ShapeDifferential;
    let a = c.dpdu;
    let b = c.dpdv;
    let aa = dot(a, a);
    let ab = dot(a, b);
    let bb = dot(b, b);
    let det = aa * bb - ab * ab;
    let o2 = U.eye;
    let d2 = shape_ray_dir(qx, qy);
    let nd = dot(c.n, d2);
    if !(nd < 0.0) || !(det > 0.0) {
        return out;
    }
    let t = dot(c.n, xc - o2) / nd;
    if !(t > 0.0 && t <= 3.40282347e38) {
        return out;
    }
    out.ok = true;
    out.dp = o2 + d2 * t - xc;
    let ra = dot(a, out.dp);
    let rb = dot(b, out.dp);
    out.duv = vec2f(bb * ra - ab * rb, aa * rb - ab * ra) / det;
    return out;
}

/// |dN/dx|^2 and |dN/dy|^2 at the pixel's centre, as U.gsaa_dn takes them (set where a
/// geometric AA rule reads them: U.gsaa != 0).
var<private> gsaa_dn2: vec2f;

/// ShapeView::pixel's PixelDifference: N at the hit of the neighbour at image point `q`
/// minus N here, or N here minus N at the opposite neighbour's (`back`) where that ray
/// misses, or `fallback` (the analytic dN) where both do. (On the torus a pixel then
/// marches at most five rays, 5 10^4 steps, with the kernel's loops still under
/// lavapipe's 65535 iterations an invocation.)
fn shape_normal_difference(c: ShapeSurface, q: vec2f, back: vec2f, fallback: vec3f) -> vec3f {
    let o = U.eye;
    let f = shape_trace(o, shape_ray_dir(q.x, q.y));
    if f.ok {
        return f.c.n - c.n;
    }
    let b = shape_trace(o, shape_ray_dir(back.x, back.y));
    if b.ok {
        return c.n - b.c.n;
    }
    return fallback;
}

fn view_pixel(fx: f32, fy: f32) -> ViewPixel {
    var out: ViewPixel;
    let o = U.eye;
    let tr = shape_trace(o, shape_ray_dir(fx, fy));
    if !tr.ok {
        return out;
    }
    let c = tr.c;
    let rx = shape_differential(c, tr.x, fx + 1.0, fy);
    let ry = shape_differential(c, tr.x, fx, fy + 1.0);
    out.c.ok = true;
    out.c.texel = U.shape_per_uv * vec2f(c.u, c.v);
    out.c.to_eye = shape_to_local(c, normalize(o - tr.x));
    out.d.ok = rx.ok && ry.ok;
    out.d.dx = rx.duv * U.shape_per_uv;
    out.d.dy = ry.duv * U.shape_per_uv;
    out.l = shape_to_local(c, U.light_dir);
    if U.gsaa != 0u {
        // dN/du du/dx + dN/dv dv/dx ((du, dv) zero where the differential fails).
        var dndx = c.dndu * rx.duv.x + c.dndv * rx.duv.y;
        var dndy = c.dndu * ry.duv.x + c.dndv * ry.duv.y;
        if U.gsaa_dn == 1u {
            dndx = shape_normal_difference(c, vec2f(fx + 1.0, fy), vec2f(fx - 1.0, fy), dndx);
            dndy = shape_normal_difference(c, vec2f(fx, fy + 1.0), vec2f(fx, fy - 1.0), dndy);
        }
        gsaa_dn2 = vec2f(dot(dndx, dndx), dot(dndy, dndy));
    }
    return out;
}
