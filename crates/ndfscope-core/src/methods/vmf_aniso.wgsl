// Anisotropic lobes (src/methods/vmf_aniso.rs): 6 lobes of 5 channels, (1024 round(16383 a)
// + angle step, oct x, oct y, v1, v2), the mean alpha^2 last under GGX. Each lobe
// convolved with Blinn-Phong in the Ashikhmin-Shirley form, or an anisotropic GGX lobe.
// The parameters do not filter linearly: pane.wgsl blends the evaluated taps. Under an
// environment (EnvRead::Quadrature): the quadrature of method_specular.

struct AnisoLobe {
    w: f32,
    mu: vec3f,
    e1: vec3f,
    e2: vec3f,
    v1: f32,
    v2: f32,
}

fn aniso_sign(x: f32) -> f32 {
    return select(-1.0, 1.0, x >= 0.0);
}

/// lobe::oct_dec.
fn aniso_oct_dec(x: f32, y: f32) -> vec3f {
    let z = 1.0 - abs(x) - abs(y);
    var q = vec2f(x, y);
    if z < 0.0 {
        q = vec2f((1.0 - abs(y)) * aniso_sign(x), (1.0 - abs(x)) * aniso_sign(y));
    }
    return normalize(vec3f(q, z));
}

/// glam's Vec3::any_orthonormal_pair (Duff et al. 2017), the frame of the stored angle.
fn aniso_frame(n: vec3f) -> array<vec3f, 2> {
    let s = select(-1.0, 1.0, n.z >= 0.0);
    let a = -1.0 / (s + n.z);
    let b = n.x * n.y * a;
    return array<vec3f, 2>(
        vec3f(1.0 + s * n.x * n.x * a, s * b, -s * n.x),
        vec3f(b, s + n.y * n.y * a, -n.y),
    );
}

/// Lobe j (weight 0 when unused): lobe::Lobe::load.
fn aniso_lobe(p: ptr<function, Params>, j: u32) -> AnisoLobe {
    let packed = u32(max(par(p, 5u * j), 0.0));
    let w = f32(packed / 1024u) / 16383.0;
    if !(w > 0.0) {
        return AnisoLobe(0.0, vec3f(0.0, 0.0, 1.0), vec3f(1.0, 0.0, 0.0), vec3f(0.0, 1.0, 0.0), 1.0, 1.0);
    }
    let mu = aniso_oct_dec(par(p, 5u * j + 1u), par(p, 5u * j + 2u));
    let f = aniso_frame(mu);
    // lobe::angle_of_step: beyond pi/2 the same axis turned by -pi.
    let st = packed % 1024u;
    var cs = vec2f(0.0, 1.0);
    if st < 512u {
        let th = f32(st) / 1024.0 * PI;
        cs = vec2f(cos(th), sin(th));
    } else if st > 512u {
        let th = f32(1024u - st) / 1024.0 * PI;
        cs = vec2f(cos(th), -sin(th));
    }
    let e1 = normalize(cs.x * f[0] + cs.y * f[1]);
    let v1 = max(par(p, 5u * j + 3u), 1e-6);
    let v2 = max(par(p, 5u * j + 4u), 1e-6);
    return AnisoLobe(w, mu, e1, cross(mu, e1), v1, v2);
}

/// vmf_aniso::lobe_sharpness.
fn aniso_sharpness(v: f32, a2: f32) -> f32 {
    if ggx() {
        return clamp(sqrt(max(a2, 0.0) + 2.0 * v), GGX_ALPHA_MIN, 1.0);
    }
    return 1.0 / (v + 1.0 / alpha());
}

fn method_specular(p: ptr<function, Params>, h: vec3f) -> f32 {
    var s = 0.0;
    let a2 = par(p, channels() - 1u);
    for (var j = 0u; j < 6u; j++) {
        let l = aniso_lobe(p, j);
        let c = dot(l.mu, h);
        if !(l.w > 0.0) || c <= 0.0 {
            continue;
        }
        let s1 = aniso_sharpness(l.v1, a2);
        let s2 = aniso_sharpness(l.v2, a2);
        let u = dot(h, l.e1);
        let v = dot(h, l.e2);
        if ggx() {
            // vmf_aniso::ggx_aniso.
            let x = u / s1;
            let y = v / s2;
            let q = x * x + y * y + c * c;
            s += l.w * c / (PI * s1 * s2 * q * q);
        } else {
            // vmf_aniso::ashikhmin_shirley.
            let t = u * u + v * v;
            var e = s1;
            if t > 0.0 {
                e = (s1 * u * u + s2 * v * v) / t;
            }
            s += l.w * sqrt((s1 + 1.0) * (s2 + 1.0)) / (2.0 * PI) * pow(c, e);
        }
    }
    return s;
}

fn method_diffuse(p: ptr<function, Params>, l: vec3f) -> f32 {
    var s = 0.0;
    for (var j = 0u; j < 6u; j++) {
        let o = aniso_lobe(p, j);
        if o.w > 0.0 {
            s += o.w * vmf_mean_length(2.0 / (o.v1 + o.v2)) * max(dot(o.mu, l), 0.0);
        }
    }
    return s / PI;
}
