// Shared code of every pass: the pane uniform block, the base lobes, camera rays and hits,
// the footprint's derivatives and probes, and tone mapping. It declares no bindings (each
// pass file declares its own), so it can be prepended to any of them. Every function
// follows its Rust counterpart (named in its comment) operation for operation.

const PI: f32 = 3.14159265358979;
/// Stands for f32::INFINITY where a neighbouring pixel's ray misses the plane.
const BIG: f32 = 1e30;

/// One pane's settings for its radiance pass (method or ground truth). Mirrors
/// `PaneUniforms` in uniforms.rs field for field (a test compares the two); every vec3f
/// is followed by a 4-byte member, so neither side has implicit padding.
struct PaneUniforms {
    // The perspective camera (Perspective::frame), tan(fov_y / 2), the pane's aspect
    // ratio, the world size of one tile of the map.
    eye: vec3f,
    tan_half_fov_y: f32,
    right: vec3f,
    aspect: f32,
    up: vec3f,
    tile: f32,
    forward: vec3f,
    // 0: texel-aligned view, 1: perspective.
    view_kind: u32,
    // Shading: unit direction to the light, Blinn-Phong exponent; unit view direction of
    // the texel-aligned view, diffuse weight; half vector of the two, specular weight.
    light_dir: vec3f,
    alpha: f32,
    view_dir: vec3f,
    kd: f32,
    half_dir: vec3f,
    ks: f32,
    // Texel-aligned view: level-k texel coordinates of the pane centre, screen pixels per
    // texel, the level k shown.
    center: vec2f,
    zoom: f32,
    level: u32,
    pane_size: vec2u,
    // Level-0 map size.
    map_size: vec2u,
    // The pyramid shown: levels, channels, array layers (channels / 4 rounded up),
    // whether its parameters filter linearly.
    levels: u32,
    channels: u32,
    layers: u32,
    linear_params: u32,
    // An albedo map is bound (else albedo 1).
    has_albedo: u32,
    // Supersampled ground truth: samples per pixel, seed, row stride of the N-rooks
    // pattern (coprime to spp).
    spp: u32,
    seed: u32,
    lattice_stride: u32,
    // Anisotropic filtering: the most probes per pixel (1 = isotropic trilinear); the
    // base lobe (0 Blinn-Phong, 1 GGX) and GGX's constant roughness where the surface has
    // no roughness map.
    max_aniso: u32,
    lobe: u32,
    roughness: f32,
    // Of `channels`, the last ones that carry colour.
    color_channels: u32,
    // The methods' lookup (scene::Lookup: 0 probes, 1 EWA, 2 the sampler's own
    // filtering) and the reference's pixel filter (scene::PixelFilter: 0 box, 1
    // Gaussian).
    lookup: u32,
    pixel_filter: u32,
    // A method pane shadowed by a horizon-map method's own vis_eval
    // (pane_vis_eval.wgsl): the light's elevation and fractional azimuth index
    // (vis::light_index); 0 otherwise.
    vis_elevation: f32,
    vis_azimuth: f32,
    // A shape view (pane_shape.wgsl): level-0 texels per unit of (u, v), the shape's
    // index in shapes::SHAPES and its radius, height and tube; the geometric specular AA
    // rule (0 none, else its index in GSAA_RULES plus 1) and how its dN/dx is taken (0
    // analytic, 1 one-pixel differences).
    shape_per_uv: vec2f,
    shape: u32,
    shape_radius: f32,
    shape_height: f32,
    shape_tube: f32,
    gsaa: u32,
    gsaa_dn: u32,
}

/// glam's `normalize_or(Vec3::Z)`.
fn normalize_or_z(v: vec3f) -> vec3f {
    let len = length(v);
    if len > 0.0 && len < BIG {
        return v * (1.0 / len);
    }
    return vec3f(0.0, 0.0, 1.0);
}

/// vmf::mean_length, A(kappa) = coth(kappa) - 1/kappa. The CPU has f64; in f32 the
/// difference cancels for small kappa, so the series is used up to 0.5 (its next term
/// is below 3e-7 of the value there).
fn vmf_mean_length(k: f32) -> f32 {
    if !(k > 0.0) {
        return 0.0;
    }
    if k < 0.5 {
        let k2 = k * k;
        return k * (1.0 / 3.0 - k2 * (1.0 / 45.0 - k2 * (2.0 / 945.0 - k2 * (1.0 / 4725.0))));
    }
    let e = exp(-2.0 * k);
    return (1.0 + e) / (1.0 - e) - 1.0 / k;
}

/// brdf::blinn_phong.
fn blinn_phong(n_dot_h: f32, alpha: f32) -> f32 {
    if n_dot_h <= 0.0 {
        return 0.0;
    }
    return (alpha + 1.0) / (2.0 * PI) * pow(n_dot_h, alpha);
}

/// ggx::ALPHA_MIN.
const GGX_ALPHA_MIN: f32 = 0.002;

/// ggx::alpha_from_roughness.
fn ggx_alpha_from_roughness(r_in: f32) -> f32 {
    var r = 1.0;
    if r_in == r_in && abs(r_in) < BIG {
        r = clamp(r_in, 0.0, 1.0);
    }
    return max(r * r, GGX_ALPHA_MIN);
}

/// ggx::lobe, D(t) t with D(t) = alpha^2 / (pi ((alpha^2 - 1) t^2 + 1)^2), 0 for t <= 0.
fn ggx_lobe(t: f32, alpha: f32) -> f32 {
    if t <= 0.0 {
        return 0.0;
    }
    let a2 = alpha * alpha;
    let q = (a2 - 1.0) * t * t + 1.0;
    return a2 / (PI * q * q) * t;
}

/// brdf::lambert.
fn lambert(n_dot_l: f32) -> f32 {
    return max(n_dot_l, 0.0) / PI;
}

/// brdf::half_vector.
fn half_vector(l: vec3f, v: vec3f) -> vec3f {
    return normalize_or_z(l + v);
}

/// A ray's hit on the plane z = 0 (scene::Hit); `ok` false above the horizon.
struct Hit {
    ok: bool,
    texel: vec2f,
    to_eye: vec3f,
}

/// Perspective::hit_with for image point (px, py) of a pane of the uniform block's size.
fn ray_hit(u: PaneUniforms, px: f32, py: f32) -> Hit {
    var out: Hit;
    let t = u.tan_half_fov_y;
    let aspect = u.aspect;
    let w = f32(u.pane_size.x);
    let h = f32(u.pane_size.y);
    let sx = (2.0 * px / w - 1.0) * t * aspect;
    let sy = (1.0 - 2.0 * py / h) * t;
    let dir = normalize(u.forward + u.right * sx + u.up * sy);
    if dir.z > -1e-6 {
        out.ok = false;
        return out;
    }
    let s = -u.eye.z / dir.z;
    let p = u.eye + dir * s;
    out.ok = true;
    out.texel = vec2f(p.x / u.tile * f32(u.map_size.x), -p.y / u.tile * f32(u.map_size.y));
    out.to_eye = normalize(u.eye - p);
    return out;
}

/// aniso::probes: where to probe for one pixel (N trilinear probes at one level of
/// detail, equal weights, along the major axis of the footprint).
struct Probes {
    lod: f32,
    count: u32,
    first: vec2f,
    step: vec2f,
}

/// render::pixel_kernel's derivatives: the level-0 texel offsets of the hits one pixel
/// right and one pixel down; `ok` false when either misses the plane (the footprint
/// is unbounded).
struct Derivs {
    ok: bool,
    dx: vec2f,
    dy: vec2f,
}

fn derivs_at(u: PaneUniforms, c: Hit, px: f32, py: f32) -> Derivs {
    var out: Derivs;
    let hx = ray_hit(u, px + 1.0, py);
    let hy = ray_hit(u, px, py + 1.0);
    out.ok = hx.ok && hy.ok;
    out.dx = hx.texel - c.texel;
    out.dy = hy.texel - c.texel;
    return out;
}

/// aniso::probes of derivatives `d`.
fn probes_of(u: PaneUniforms, d: Derivs) -> Probes {
    var out: Probes;
    out.count = 1u;
    out.first = vec2f(0.0);
    out.step = vec2f(0.0);
    if !d.ok {
        // Unbounded footprint: one probe at the top of the pyramid.
        out.lod = BIG;
        return out;
    }
    let px_len = length(d.dx);
    let py_len = length(d.dy);
    var pmax = px_len;
    var pmin = py_len;
    var major = d.dx;
    if py_len > px_len {
        pmax = py_len;
        pmin = px_len;
        major = d.dy;
    }
    pmax = max(pmax, 1e-6);
    let max_aniso = max(u.max_aniso, 1u);
    var n = max_aniso;
    if pmin > 0.0 {
        let ratio = pmax / pmin;
        if ratio < f32(max_aniso) {
            n = clamp(u32(ceil(ratio)), 1u, max_aniso);
        }
    }
    out.count = n;
    out.step = major / f32(n);
    out.first = major * (0.5 / f32(n) - 0.5);
    out.lod = log2(pmax / f32(n));
    return out;
}

/// scene::GAUSSIAN_SIGMA, scene::GAUSSIAN_RADIUS.
const GAUSSIAN_SIGMA: f32 = 0.5;
const GAUSSIAN_RADIUS: f32 = 1.0;

/// scene::PixelFilter::warp: a point of the unit square moved to the pixel filter's
/// distribution (box: itself; Gaussian: polar inversion of the truncated Gaussian).
fn pixel_warp(q: vec2f, gaussian: bool) -> vec2f {
    if !gaussian {
        return q;
    }
    let s2 = GAUSSIAN_SIGMA * GAUSSIAN_SIGMA;
    let tail = 1.0 - exp(-GAUSSIAN_RADIUS * GAUSSIAN_RADIUS / (2.0 * s2));
    let r = sqrt(max(-2.0 * s2 * log(1.0 - q.x * tail), 0.0));
    let th = 2.0 * PI * q.y;
    return vec2f(0.5 + r * cos(th), 0.5 + r * sin(th));
}

/// pyramid::level_size.
fn level_size(u: PaneUniforms, k: u32) -> vec2u {
    return max(u.map_size >> vec2u(k), vec2u(1u));
}

/// rem_euclid of a texel index.
fn wrap(i: vec2i, n: vec2u) -> vec2i {
    let m = vec2i(n);
    return ((i % m) + m) % m;
}

/// The level-k texel under pixel (px, py) of the texel-aligned view (nearest, wrapping).
fn texel_aligned_texel(u: PaneUniforms, px: u32, py: u32, k: u32) -> vec2i {
    let half_size = vec2f(f32(u.pane_size.x), f32(u.pane_size.y)) * 0.5;
    let t = u.center + (vec2f(f32(px), f32(py)) + 0.5 - half_size) / u.zoom;
    return wrap(vec2i(floor(t)), level_size(u, k));
}

/// color::srgb_encode.
fn srgb_encode(x_in: f32) -> f32 {
    let x = clamp(x_in, 0.0, 1.0);
    if x <= 0.0031308 {
        return 12.92 * x;
    }
    return 1.055 * pow(x, 1.0 / 2.4) - 0.055;
}

/// color::srgb_decode.
fn srgb_decode(x: f32) -> f32 {
    if x <= 0.04045 {
        return x / 12.92;
    }
    return pow((x + 0.055) / 1.055, 2.4);
}

/// color::tonemap before the sRGB curve: exposure, then Reinhard (non-finite -> 1).
fn reinhard(v: f32, exposure: f32) -> f32 {
    let x = max(v * exp2(exposure), 0.0);
    if x < BIG {
        return x / (1.0 + x);
    }
    return 1.0;
}

/// color::diverging, as display values in [0, 1] (quantised to bytes as there).
fn diverging(e_in: f32) -> vec3f {
    var e = 0.0;
    if e_in == e_in && abs(e_in) < BIG {
        e = clamp(e_in, -1.0, 1.0);
    }
    var c: vec3f;
    if e >= 0.0 {
        c = vec3f(1.0, 1.0 - e * 0.85, 1.0 - e);
    } else {
        c = vec3f(1.0 + e, 1.0 + e * 0.75, 1.0);
    }
    return floor(c * 255.0) / 255.0;
}

/// A 32-bit integer hash (PCG output permutation), for the jitter of the ground truth.
fn pcg(v: u32) -> u32 {
    let state = v * 747796405u + 2891336453u;
    let word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

/// Uniform in [0, 1) from a hash.
fn unit_float(h: u32) -> f32 {
    return f32(h >> 8u) / 16777216.0;
}

/// Output of the full-screen triangle of the display pass and the blit.
struct VsOut {
    @builtin(position) pos: vec4f,
    @location(0) uv: vec2f,
}

/// One triangle covering the viewport; uv (0, 0) at the top left.
@vertex
fn fullscreen(@builtin(vertex_index) i: u32) -> VsOut {
    let uv = vec2f(f32((i << 1u) & 2u), f32(i & 2u));
    var o: VsOut;
    o.pos = vec4f(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, 0.0, 1.0);
    o.uv = uv;
    return o;
}

/// One lobe of a method that reads an environment by prefiltered lookups
/// (`EnvRead::Lobes`; a method's `fn method_lobe(p, j)`): Texel::phong_lobes' axis,
/// exponent and weight, or under GGX Texel::ggx_lobes' axis, alpha and weight.
struct EnvLobe {
    axis: vec3f,
    sharpness: f32,
    w: f32,
}
