// The methods' lookup kernels in the perspective view, part of the method pass (after
// pane.wgsl, whose `visit` each tap is handed to): trilinear taps (render::
// trilinear_taps), anisotropic probes of them (render::pixel_kernel) and EWA (ewa.rs),
// each walked tap by tap with no array of taps. `mode` says what `visit` does with a
// tap; `p`, `v`, `albedo` are what it adds into.

/// The taps of render::trilinear_taps at level-0 texel coordinates `t`, weights times
/// `share`; taps with zero weight are left out, as there.
fn trilinear_walk(
    mode: u32,
    t: vec2f,
    lod_in: f32,
    share: f32,
    l: vec3f,
    h: vec3f,
    p: ptr<function, Params>,
    v: ptr<function, vec3f>,
    albedo: ptr<function, vec3f>,
) {
    let levels = U.levels;
    let lod = clamp(lod_in, 0.0, f32(levels - 1u));
    let k0 = u32(floor(lod));
    let k1 = min(k0 + 1u, levels - 1u);
    let f = lod - f32(k0);
    let mw = f32(U.map_size.x);
    let mh = f32(U.map_size.y);
    for (var lv = 0u; lv < 2u; lv++) {
        var k = k0;
        var wk = 1.0 - f;
        if lv == 1u {
            k = k1;
            wk = f;
        }
        if wk <= 0.0 {
            continue;
        }
        let size = level_size(U, k);
        let x = t.x * f32(size.x) / mw - 0.5;
        let y = t.y * f32(size.y) / mh - 0.5;
        let x0 = floor(x);
        let y0 = floor(y);
        let fx = x - x0;
        let fy = y - y0;
        for (var dy = 0; dy < 2; dy++) {
            var wy = 1.0 - fy;
            if dy == 1 {
                wy = fy;
            }
            for (var dx = 0; dx < 2; dx++) {
                var wx = 1.0 - fx;
                if dx == 1 {
                    wx = fx;
                }
                let wt = wk * wx * wy;
                if wt <= 0.0 {
                    continue;
                }
                let xy = wrap(vec2i(i32(x0) + dx, i32(y0) + dy), size);
                visit(mode, k, xy, wt * share, l, h, p, v, albedo);
            }
        }
    }
}

/// render::pixel_kernel's probes: each the trilinear taps at the probes' level of
/// detail, with weight 1/N.
fn probes_walk(
    mode: u32,
    c: Hit,
    d: Derivs,
    l: vec3f,
    h: vec3f,
    p: ptr<function, Params>,
    v: ptr<function, vec3f>,
    albedo: ptr<function, vec3f>,
) {
    let pr = probes_of(U, d);
    let share = 1.0 / f32(pr.count);
    for (var j = 0u; j < pr.count; j++) {
        trilinear_walk(mode, c.texel + pr.first + pr.step * f32(j), pr.lod, share, l, h, p, v, albedo);
    }
}

/// ewa::Sym2 [[a, b], [b, c]] as (a, b, c).
struct Eigen {
    l1: f32,
    l2: f32,
    e: vec2f,
}

/// ewa::Sym2::eigen.
fn sym_eigen(s: vec3f) -> Eigen {
    var out: Eigen;
    let m = 0.5 * (s.x + s.z);
    let d = sqrt(0.25 * (s.x - s.z) * (s.x - s.z) + s.y * s.y);
    out.l1 = m + d;
    out.l2 = max(m - d, 0.0);
    if abs(s.y) > 1e-12 * (abs(s.x) + abs(s.z)) && s.y != 0.0 {
        let e = vec2f(out.l1 - s.z, s.y);
        let n = length(e);
        if n > 0.0 && n < BIG {
            out.e = e / n;
        } else {
            out.e = vec2f(1.0, 0.0);
        }
    } else if s.x >= s.z {
        out.e = vec2f(1.0, 0.0);
    } else {
        out.e = vec2f(0.0, 1.0);
    }
    return out;
}

/// ewa::Sym2::from_eigen.
fn sym_from_eigen(l1: f32, l2: f32, e: vec2f) -> vec3f {
    let f = vec2f(-e.y, e.x);
    return vec3f(
        l1 * e.x * e.x + l2 * f.x * f.x,
        l1 * e.x * e.y + l2 * f.x * f.y,
        l1 * e.y * e.y + l2 * f.y * f.y,
    );
}

/// ewa::level_taps: the taps of one level, weights summing to `wk` (the weights' sum
/// is taken first, then each tap is visited with its share). `visit` has one call site
/// here, and this function one in `ewa_walk`: a method's evaluation, inlined into every
/// call site of `visit`, is compiled once for EWA (a heavy evaluation copied more often
/// measurably slows every pane of the method).
fn ewa_level(
    mode: u32,
    k: u32,
    t: vec2f,
    cov: vec3f,
    wk: f32,
    l: vec3f,
    h: vec3f,
    p: ptr<function, Params>,
    v: ptr<function, vec3f>,
    albedo: ptr<function, vec3f>,
) {
    let size = level_size(U, k);
    let sx = f32(size.x) / f32(U.map_size.x);
    let sy = f32(size.y) / f32(U.map_size.y);
    let eg = sym_eigen(vec3f(cov.x * sx * sx, cov.y * sx * sy, cov.z * sy * sy));
    let side = f32(max(size.x, size.y));
    let ck = sym_from_eigen(clamp(eg.l1, 1.0, side * side), clamp(eg.l2, 1.0, side * side), eg.e);
    let det = ck.x * ck.z - ck.y * ck.y;
    let ma = ck.z / det;
    let mb = -ck.y / det;
    let mc = ck.x / det;
    let centre = vec2f(t.x * sx - 0.5, t.y * sy - 0.5);
    let ry = sqrt(ck.z);
    var j0 = i32(ceil(centre.y - ry));
    var j1 = i32(floor(centre.y + ry));
    var sum = 0.0;
    // Not reached (a disc of radius 1 holds a texel centre): the nearest texel alone.
    var nearest = false;
    for (var sweep = 0u; sweep < 2u; sweep++) {
        for (var j = j0; j <= j1; j++) {
            let qy = f32(j) - centre.y;
            let disc = mb * mb * qy * qy - ma * (mc * qy * qy - 1.0);
            var i0 = i32(ceil(centre.x + (-mb * qy - sqrt(max(disc, 0.0))) / ma));
            var i1 = i32(floor(centre.x + (-mb * qy + sqrt(max(disc, 0.0))) / ma));
            if nearest {
                i0 = i32(round(centre.x));
                i1 = i0;
            } else if disc <= 0.0 {
                continue;
            }
            for (var i = i0; i <= i1; i++) {
                let qx = f32(i) - centre.x;
                let r2 = ma * qx * qx + 2.0 * mb * qx * qy + mc * qy * qy;
                var wt = exp(-EWA_ALPHA * r2);
                if nearest {
                    wt = 1.0;
                } else if r2 >= 1.0 {
                    continue;
                }
                if sweep == 0u {
                    sum += wt;
                } else {
                    visit(mode, k, wrap(vec2i(i, j), size), wt * wk / sum, l, h, p, v, albedo);
                }
            }
        }
        if sweep == 0u && sum <= 0.0 {
            nearest = true;
            sum = 1.0;
            j0 = i32(round(centre.y));
            j1 = j0;
        }
    }
}

/// ewa::ALPHA.
const EWA_ALPHA: f32 = 2.0;

/// ewa::taps: the eccentricity clamp, the level of the minor semi-axis, and the taps of
/// the two levels about it; an unbounded footprint reads the top level.
fn ewa_walk(
    mode: u32,
    c: Hit,
    d: Derivs,
    l: vec3f,
    h: vec3f,
    p: ptr<function, Params>,
    v: ptr<function, vec3f>,
    albedo: ptr<function, vec3f>,
) {
    let top = U.levels - 1u;
    // The levels read and their weights: the top alone, or floor(lod) and the next.
    var ks = vec2u(top, top);
    var ws = vec2f(1.0, 0.0);
    var cov = vec3f(0.0);
    if d.ok {
        let eg = sym_eigen(vec3f(
            d.dx.x * d.dx.x + d.dy.x * d.dy.x,
            d.dx.x * d.dx.y + d.dy.x * d.dy.y,
            d.dx.y * d.dx.y + d.dy.y * d.dy.y,
        ));
        let major = max(sqrt(eg.l1), 1e-6);
        let minor = max(sqrt(eg.l2), major / f32(max(U.max_aniso, 1u)));
        cov = sym_from_eigen(major * major, minor * minor, eg.e);
        let lod = clamp(log2(minor), 0.0, f32(top));
        let k0 = u32(floor(lod));
        let f = lod - f32(k0);
        ks = vec2u(k0, min(k0 + 1u, top));
        ws = vec2f(1.0 - f, f);
    }
    for (var n = 0u; n < 2u; n++) {
        if ws[n] > 0.0 {
            ewa_level(mode, ks[n], c.texel, cov, ws[n], l, h, p, v, albedo);
        }
    }
}

/// The kernel of the uniform block's lookup (the sampler's own filtering aside).
fn kernel_walk(
    mode: u32,
    c: Hit,
    d: Derivs,
    l: vec3f,
    h: vec3f,
    p: ptr<function, Params>,
    v: ptr<function, vec3f>,
    albedo: ptr<function, vec3f>,
) {
    if U.lookup == 1u {
        ewa_walk(mode, c, d, l, h, p, v, albedo);
    } else {
        probes_walk(mode, c, d, l, h, p, v, albedo);
    }
}
