// 3D Gaussian of normals (src/methods/gaussian.rs): Sigma = M2 - M1 M1^T + I / alpha,
// f_A(h) = G(h) / Z on the sphere. Z follows the Rust scheme step by step, in f32: the
// closed form when Sigma is isotropic, otherwise (2 pi)^(3/2) sqrt(det Sigma) 2 f_S(1),
// f_S(1) by the Bromwich integral on the bent contour through the Newton saddle, the
// same nodes in the saddle's frame (one at a time here). Its eigen-solve is cyclic
// Jacobi rotations (the Rust one, sym3::eigen, takes the isolated eigenvalue in closed
// form; both give the eigen-system to f32's precision here). Where f32 would cancel (1 - exp(-x) for small x) a series
// stands in; the tolerances that stop f64 iterations are loosened to f32's precision.

const MAX_LAYERS: u32 = 3u;
/// gaussian::COV_NOISE, MIN_EXTRA, MAX_EXTRA; the contour constants.
const G_COV_NOISE: f32 = 1e-6;
const G_MIN_EXTRA: f32 = 1e-6;
const G_MAX_EXTRA: f32 = 1e3;
const G_CONTOUR_NODES: u32 = 64u;
const G_CONTOUR_STEP: f32 = 0.25;
const G_RAY_SLOPE: f32 = 0.5;
const G_CONTOUR_CUT: f32 = 20.0;

/// The lobe in its eigenframe (gaussian::Lobe).
struct GLobe {
    m: vec3f,
    axes: array<vec3f, 3>,
    var_: vec3f,
    mu: vec3f,
    ln_z: f32,
}

fn g_sym_eigen(s: array<f32, 6>, vals: ptr<function, vec3f>, vecs: ptr<function, array<vec3f, 3>>) {
    var a = array<array<f32, 3>, 3>(
        array<f32, 3>(s[0], s[3], s[4]),
        array<f32, 3>(s[3], s[1], s[5]),
        array<f32, 3>(s[4], s[5], s[2]),
    );
    var v = array<array<f32, 3>, 3>(
        array<f32, 3>(1.0, 0.0, 0.0),
        array<f32, 3>(0.0, 1.0, 0.0),
        array<f32, 3>(0.0, 0.0, 1.0),
    );
    var scale = 0.0;
    for (var i = 0u; i < 3u; i++) {
        for (var j = 0u; j < 3u; j++) {
            scale = max(scale, abs(a[i][j]));
        }
    }
    if !(scale > 0.0 && scale < BIG) {
        *vals = vec3f(0.0);
        *vecs = array<vec3f, 3>(vec3f(1.0, 0.0, 0.0), vec3f(0.0, 1.0, 0.0), vec3f(0.0, 0.0, 1.0));
        return;
    }
    let pairs = array<vec2u, 3>(vec2u(0u, 1u), vec2u(0u, 2u), vec2u(1u, 2u));
    for (var sweep = 0u; sweep < 12u; sweep++) {
        let off = abs(a[0][1]) + abs(a[0][2]) + abs(a[1][2]);
        if off <= 1e-9 * scale {
            break;
        }
        for (var r = 0u; r < 3u; r++) {
            let p = pairs[r].x;
            let q = pairs[r].y;
            let apq = a[p][q];
            if abs(apq) <= 1e-30 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * apq);
            var t = sign(theta) / (abs(theta) + sqrt(theta * theta + 1.0));
            if theta == 0.0 {
                t = 1.0;
            }
            let c = 1.0 / sqrt(t * t + 1.0);
            let sn = t * c;
            let r = 3u - p - q;
            a[p][p] -= t * apq;
            a[q][q] += t * apq;
            a[p][q] = 0.0;
            a[q][p] = 0.0;
            let arp = a[r][p];
            let arq = a[r][q];
            a[r][p] = c * arp - sn * arq;
            a[r][q] = sn * arp + c * arq;
            a[p][r] = a[r][p];
            a[q][r] = a[r][q];
            for (var k = 0u; k < 3u; k++) {
                let vp = v[k][p];
                let vq = v[k][q];
                v[k][p] = c * vp - sn * vq;
                v[k][q] = sn * vp + c * vq;
            }
        }
    }
    *vals = vec3f(a[0][0], a[1][1], a[2][2]);
    *vecs = array<vec3f, 3>(
        vec3f(v[0][0], v[1][0], v[2][0]),
        vec3f(v[0][1], v[1][1], v[2][1]),
        vec3f(v[0][2], v[1][2], v[2][2]),
    );
}

/// gaussian::ln_z_isotropic.
fn g_ln_z_isotropic(s: f32, d: f32) -> f32 {
    let x = 2.0 * d / s;
    var ratio: f32;
    if x < 0.1 {
        // (1 - exp(-x)) / d = (2 / s) (1 - x/2 + x^2/6 - x^3/24 + x^4/120 ...)
        ratio = 2.0 / s * (1.0 - x * (0.5 - x * (1.0 / 6.0 - x * (1.0 / 24.0 - x * (1.0 / 120.0)))));
    } else {
        ratio = (1.0 - exp(-x)) / d;
    }
    return log(2.0 * PI * s) + log(ratio) - (1.0 - d) * (1.0 - d) / (2.0 * s);
}

fn c_mul(a: vec2f, b: vec2f) -> vec2f {
    return vec2f(a.x * b.x - a.y * b.y, a.x * b.y + a.y * b.x);
}

/// A square root of u given r = |u| (laplace::nodes8's, one lane).
fn c_sqrt(u: vec2f, r: f32) -> vec2f {
    if u.x >= 0.0 {
        let a = sqrt(0.5 * (r + u.x));
        return vec2f(a, u.y / (2.0 * a));
    }
    let b = sqrt(0.5 * (r - u.x));
    return vec2f(u.y / (2.0 * b), b);
}

/// laplace::nodes8, one node: exp(phi(z) - phi0) (xy) and Re(phi(z) - phi0) (z) at
/// z = t0 + dz, in the saddle's frame: phi(z) - phi0 = lin dz + dz^2 sum_i ga_i / w_i
/// - 1/2 sum_i ln w_i, w_i = 1 + a_i dz (no cancellation in f32).
fn g_node(dz: vec2f, a: vec3f, ga: vec3f, lin: f32) -> vec3f {
    let w0 = vec2f(1.0 + a.x * dz.x, a.x * dz.y);
    let w1 = vec2f(1.0 + a.y * dz.x, a.y * dz.y);
    let w2 = vec2f(1.0 + a.z * dz.x, a.z * dz.y);
    let left = u32(w0.x < 0.0) + u32(w1.x < 0.0) + u32(w2.x < 0.0);
    let w01 = c_mul(w0, w1);
    let p = c_mul(w01, w2);
    let num = ga.x * c_mul(w1, w2) + ga.y * c_mul(w0, w2) + ga.z * w01;
    let n = dot(p, p);
    let q = vec2f(num.x * p.x + num.y * p.y, num.y * p.x - num.x * p.y) / n;
    let e = c_mul(vec2f(dz.x * dz.x - dz.y * dz.y, 2.0 * dz.x * dz.y), q);
    let x = lin * dz.x + e.x;
    let theta = lin * dz.y + e.y;
    let r = sqrt(n);
    var root = c_sqrt(p, r);
    let mids = array<vec2f, 4>(
        vec2f(0.38268343, 0.92387953),
        vec2f(-0.38268343, 0.92387953),
        vec2f(-0.92387953, 0.38268343),
        vec2f(-0.92387953, -0.38268343),
    );
    if dot(root, mids[left]) < 0.0 {
        root = -root;
    }
    let ln_r = log(r);
    let e_re = x - 0.5 * ln_r;
    let mag = exp(min(e_re - 0.5 * ln_r, 80.0));
    let w = c_mul(vec2f(mag * cos(theta), mag * sin(theta)), vec2f(root.x, -root.y));
    return vec3f(w, e_re);
}

/// laplace::laplace's derivs: phi', phi'' and phi''' on the real axis, one division per
/// factor.
fn g_derivs(t: f32, v: vec3f, m2: vec3f) -> vec3f {
    var d = vec3f(1.0, 0.0, 0.0);
    for (var i = 0u; i < 3u; i++) {
        let r = 1.0 / (1.0 + 2.0 * v[i] * t);
        let a = v[i] * r;
        let w = m2[i] * r * r;
        d.x -= a + w;
        d.y += 2.0 * a * a + 4.0 * a * w;
        d.z -= 8.0 * a * a * a + 24.0 * a * a * w;
    }
    return d;
}

/// gaussian::laplace_ln_f.
fn g_laplace_ln_f(v: vec3f, mu: vec3f) -> f32 {
    let m2 = mu * mu;
    let vmax = max(max(v.x, v.y), v.z);
    var t = 0.0;
    if g_derivs(0.0, v, m2).x > 0.0 {
        let lo = -1.0 / (2.0 * vmax);
        t = max((vmax - 1.0) / (2.0 * vmax), lo * (1.0 - 1e-6));
    }
    for (var it = 0u; it < 100u; it++) {
        // laplace::laplace: Newton on g^(-1/2) - 1, g = 1 - phi'.
        let d = g_derivs(t, v, m2);
        let g = 1.0 - d.x;
        let step = 2.0 * g * (sqrt(g) - 1.0) / d.y;
        if !(step > 0.0) || !(step < BIG) {
            break;
        }
        t += step;
        if step <= 1e-7 * (1.0 + abs(t)) {
            break;
        }
    }
    let dt = g_derivs(t, v, m2);
    let c2 = dt.y;
    let b = 1.0 / sqrt(c2);
    let k = min(max(-dt.z / (6.0 * c2), 0.0), G_RAY_SLOPE / (2.0 * b));
    let c = max(2.0 * b * b * k, 1e-30);
    var phi0 = t;
    var prod = 1.0;
    var a: vec3f;
    var ga: vec3f;
    var g_sum = 0.0;
    for (var i = 0u; i < 3u; i++) {
        let u = 1.0 + 2.0 * v[i] * t;
        prod *= u;
        phi0 -= m2[i] * t / u;
        a[i] = 2.0 * v[i] / u;
        let g = m2[i] / (u * u);
        ga[i] = g * a[i];
        g_sum += g;
    }
    phi0 -= 0.5 * log(prod);
    let lin = 1.0 - g_sum;
    // sinh(u_j) and cosh(u_j) - 1 by the addition formulas (laplace::NODE_TABLE).
    let sh_h = 0.25261232;
    let cm_h = 0.031413100;
    var sh = 0.0;
    var cm = 0.0;
    var sum = 0.5 * b;
    for (var j = 1u; j <= G_CONTOUR_NODES; j++) {
        let u = f32(j) * G_CONTOUR_STEP;
        let sh_next = sh * (1.0 + cm_h) + (1.0 + cm) * sh_h;
        cm = cm * (1.0 + cm_h) + cm_h + sh * sh_h;
        sh = sh_next;
        let e = g_node(vec2f(-c * cm, b * sh), a, ga, lin);
        if e.z < -G_CONTOUR_CUT {
            if u > 2.0 {
                break;
            }
            continue;
        }
        let w = c_mul(e.xy, vec2f(b * (1.0 + cm), c * sh));
        sum += w.x;
    }
    let integral = sum * G_CONTOUR_STEP / PI;
    if integral > 0.0 && integral < BIG {
        return phi0 + log(integral);
    }
    return phi0 - 0.5 * log(2.0 * PI * c2);
}

/// gaussian::ln_z.
fn g_ln_z(v: vec3f, mu: vec3f) -> f32 {
    let vmax = max(max(v.x, v.y), v.z);
    let vmin = min(min(v.x, v.y), v.z);
    if vmax - vmin <= 1e-12 * vmax {
        let s = (v.x + v.y + v.z) / 3.0;
        return g_ln_z_isotropic(s, length(mu));
    }
    return 1.5 * log(2.0 * PI) + 0.5 * log(v.x * v.y * v.z) + log(2.0)
        + g_laplace_ln_f(v, mu);
}

/// gaussian::Lobe::new.
fn g_lobe(p: ptr<function, Params>, extra_in: f32) -> GLobe {
    var q: array<f32, 9>;
    var finite = true;
    for (var i = 0u; i < 9u; i++) {
        q[i] = par(p, i);
        if !(abs(q[i]) < BIG) {
            finite = false;
        }
    }
    if !finite {
        q = array<f32, 9>(0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0);
    }
    var lobe: GLobe;
    let m = vec3f(q[0], q[1], q[2]);
    lobe.m = m;
    let c = array<f32, 6>(
        q[3] - m.x * m.x,
        q[4] - m.y * m.y,
        q[5] - m.z * m.z,
        q[6] - m.x * m.y,
        q[7] - m.x * m.z,
        q[8] - m.y * m.z,
    );
    var cov: vec3f;
    var axes: array<vec3f, 3>;
    g_sym_eigen(c, &cov, &axes);
    for (var i = 0u; i < 3u; i++) {
        if !(cov[i] > G_COV_NOISE) {
            cov[i] = 0.0;
        }
    }
    var extra = G_MIN_EXTRA;
    if extra_in >= G_MIN_EXTRA {
        extra = min(extra_in, G_MAX_EXTRA);
    }
    lobe.axes = axes;
    lobe.var_ = cov + vec3f(extra);
    lobe.mu = vec3f(dot(axes[0], m), dot(axes[1], m), dot(axes[2], m));
    lobe.ln_z = g_ln_z(lobe.var_, lobe.mu);
    return lobe;
}

fn method_specular(p: ptr<function, Params>, h: vec3f) -> f32 {
    // Under GGX the base lobe's variance is half the stored mean alpha^2 (channel 9).
    var extra = 1.0 / alpha();
    if ggx() {
        extra = 0.5 * (*p)[2].y;
    }
    let lobe = g_lobe(p, extra);
    let d = normalize_or_z(h) - lobe.m;
    var q = 0.0;
    for (var i = 0u; i < 3u; i++) {
        let t = dot(lobe.axes[i], d);
        q += t * t / lobe.var_[i];
    }
    let v = exp(-0.5 * q - lobe.ln_z);
    if v < BIG {
        return v;
    }
    return 0.0;
}

fn method_diffuse(p: ptr<function, Params>, l: vec3f) -> f32 {
    let v = max(dot((*p)[0].xyz, l), 0.0) / PI;
    if v < BIG {
        return v;
    }
    return 0.0;
}
