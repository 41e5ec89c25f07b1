// LEAN (src/methods/lean.rs): a 2D Gaussian of slopes, Sigma = M - B B^T + I / alpha,
// as a density per solid angle of half vectors. MAX_LAYERS is declared before this file
// by lean.rs and lean_color.rs.

/// lean::MIN_DET and its square root.
const LEAN_MIN_DET: f32 = 1e-14;
const LEAN_MIN_DET_SQRT: f32 = 1e-7;

/// Covariance (xx, yy, xy) of lean::slope_gaussian, `extra` added on the diagonal.
fn lean_cov(p: ptr<function, Params>, extra: f32) -> vec3f {
    let b = (*p)[0].xy;
    let sxx = max((*p)[0].z - b.x * b.x, 0.0) + extra;
    let syy = max((*p)[0].w - b.y * b.y, 0.0) + extra;
    var sxy = (*p)[1].x - b.x * b.y;
    let lim = sqrt(sxx * syy) * 0.999999;
    sxy = clamp(sxy, -lim, lim);
    return vec3f(sxx, syy, sxy);
}

/// lean::density.
fn lean_density(b: vec2f, s: vec3f, h: vec3f) -> f32 {
    if h.z <= 0.0 {
        return 0.0;
    }
    var sxx = s.x;
    var syy = s.y;
    var sxy = s.z;
    var det = sxx * syy - sxy * sxy;
    if det < LEAN_MIN_DET {
        sxx += LEAN_MIN_DET_SQRT;
        syy += LEAN_MIN_DET_SQRT;
        sxy *= 0.999;
        det = sxx * syy - sxy * sxy;
    }
    let t = vec2f(h.x / h.z, h.y / h.z) - b;
    let q = (syy * t.x * t.x - 2.0 * sxy * t.x * t.y + sxx * t.y * t.y) / det;
    let d = exp(-0.5 * q) / (2.0 * PI * sqrt(det));
    return d / (h.z * h.z * h.z);
}

/// lean::GgxSlopes: the GGX slope density of A = alpha2 I + 2 s (s the slope
/// covariance xx, yy, xy) at direction h.
fn lean_ggx_density(b: vec2f, s: vec3f, alpha2: f32, h: vec3f) -> f32 {
    if h.z <= 0.0 {
        return 0.0;
    }
    let a2 = max(alpha2, GGX_ALPHA_MIN * GGX_ALPHA_MIN);
    let axx = a2 + 2.0 * s.x;
    let ayy = a2 + 2.0 * s.y;
    let lim = sqrt(axx * ayy) * 0.999999;
    let axy = clamp(2.0 * s.z, -lim, lim);
    let det = max(axx * ayy - axy * axy, a2 * a2 * 1e-6);
    let t = vec2f(h.x / h.z, h.y / h.z) - b;
    let q = (ayy * t.x * t.x - 2.0 * axy * t.x * t.y + axx * t.y * t.y) / det;
    let d = 1.0 + q;
    return 1.0 / (PI * sqrt(det)) / (d * d * h.z * h.z * h.z);
}

fn method_specular(p: ptr<function, Params>, h: vec3f) -> f32 {
    if ggx() {
        return lean_ggx_density((*p)[0].xy, lean_cov(p, 0.0), (*p)[1].y, h);
    }
    return lean_density((*p)[0].xy, lean_cov(p, 1.0 / alpha()), h);
}

fn method_diffuse(p: ptr<function, Params>, l: vec3f) -> f32 {
    return lambert(dot(normalize(vec3f((*p)[0].x, (*p)[0].y, 1.0)), l));
}
