// Where a perspective pixel's centre is, part of a method's radiance pass (after
// pane.wgsl): on the tiled plane (render::pixel_kernel's hit and one-pixel differences),
// the light and the viewer in the world's frame, the plane's.

/// A perspective pixel's centre: its hit (`ok` false where the ray misses), the kernel's
/// derivatives and the light, in the frame the method evaluates in.
struct ViewPixel {
    c: Hit,
    d: Derivs,
    l: vec3f,
}

fn view_pixel(fx: f32, fy: f32) -> ViewPixel {
    var out: ViewPixel;
    out.c = ray_hit(U, fx, fy);
    if !out.c.ok {
        return out;
    }
    out.d = derivs_at(U, out.c, fx, fy);
    out.l = U.light_dir;
    return out;
}

/// The specular term radiance() adds: the method's own.
fn view_specular(p: ptr<function, Params>, h: vec3f) -> f32 {
    return method_specular(p, h);
}
