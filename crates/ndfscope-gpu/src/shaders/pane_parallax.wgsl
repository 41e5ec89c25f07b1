// A method's texel-aligned pane with a parallax method (View::TexelAlignedParallax), the
// end of its radiance pass (after pane.wgsl, pane_light.wgsl, pane_plane.wgsl and
// kernels.wgsl): measure::parallax_methods::method_at for one pixel. Level-k texel T's
// centre y (level-0 texels on the image), uv' as parallax::offset computes it from the
// level's mean heights H_k (`heights`, mip k), then the method read bilinearly at level k
// around uv' (render::trilinear_taps at lod k, kernels.wgsl's `trilinear_walk`) and
// evaluated as render::radiance_at_taps: the parameters blended where they filter
// linearly, else each tap evaluated and blended. Today's texel_aligned (pane.wgsl) is
// not used: `none` draws through it, unchanged. smith-slope (PARALLAX_SMITH_SLOPE) reads
// T's own texel (uv' = y) and masks it by the level's slope moments (`moments`, below):
// measure::parallax_masks::smith_factors in f32, shaded as smith_at_taps. horizon-mask
// (PARALLAX_HORIZON_MASK) reads T's level-0 texels weighted by R_k and W_x as
// HorizonMask::image does.

/// uniforms.rs's ParallaxUniforms.
struct ParallaxUniforms {
    kind: u32,
    steps: u32,
    h_lo: f32,
    h_hi: f32,
    u: vec2f,
    vxy: vec2f,
    scale: vec2f,
    dz: f32,
    pad0: u32,
    view: vec3f,
    extra: f32,
}

@group(0) @binding(20) var<uniform> P: ParallaxUniforms;
/// H_k = R_k H in x, mip k = level k (LevelHeights::field).
@group(0) @binding(21) var heights: texture_2d<f32>;
/// smith-slope's SlopeMoments at mip k = level k: layer 0 (Bx, By, Bx^2, By^2), layer 1
/// (Bx By) in x (src/parallax.rs's GpuSlopeMoments).
@group(0) @binding(22) var moments: texture_2d_array<f32>;
/// horizon-mask's W_x per level-0 texel in x (src/parallax.rs's GpuHorizonMask).
@group(0) @binding(23) var horizon_w: texture_2d<f32>;
/// The pane level's footprints (GpuHorizonMask::taps): [0] x starts, [1] x taps, [2] y
/// starts, [3] y taps (offsets); a level-k column i's taps are pairs (level-0 column,
/// weight's bits) from x taps + 2 start[i] to x taps + 2 start[i + 1]; rows likewise.
@group(0) @binding(24) var<storage, read> horizon_taps: array<u32>;

// The branches, as src/parallax.rs derives them from each method's `uv`.
const PARALLAX_NONE: u32 = 0u;
const PARALLAX_OFFSET: u32 = 1u;
const PARALLAX_OFFSET_LIMITED: u32 = 2u;
const PARALLAX_POM: u32 = 3u;
const PARALLAX_SMITH_SLOPE: u32 = 4u;
const PARALLAX_HORIZON_MASK: u32 = 5u;

/// LevelHeights::sample: H_k at level-0 image point `p`, bilinear between level-k texel
/// centres, wrapping (HeightField::sample at p * scale).
fn height_at(p: vec2f) -> f32 {
    let k = U.level;
    let size = level_size(U, k);
    let q = p * P.scale - 0.5;
    let c = floor(q);
    let a = q - c;
    let i = vec2i(c);
    let h00 = textureLoad(heights, wrap(i, size), i32(k)).x;
    let h10 = textureLoad(heights, wrap(i + vec2i(1, 0), size), i32(k)).x;
    let h01 = textureLoad(heights, wrap(i + vec2i(0, 1), size), i32(k)).x;
    let h11 = textureLoad(heights, wrap(i + vec2i(1, 1), size), i32(k)).x;
    let top = h00 + (h10 - h00) * a.x;
    let bottom = h01 + (h11 - h01) * a.x;
    return top + (bottom - top) * a.y;
}

/// offset::pom_hit's uv': the march from H_hi in J steps (the last at H_lo exactly),
/// ended at the first g <= 0 by the crossing of the ray's and the sampled profile's
/// segments.
fn pom_uv(y: vec2f) -> vec2f {
    let lo = P.h_lo;
    let hi = P.h_hi;
    let steps = max(P.steps, 1u);
    var z_prev = hi;
    var g_prev = hi - height_at(y + hi * P.u);
    for (var j = 1u; j <= steps; j++) {
        var z = hi - f32(j) * P.dz;
        if j == steps {
            z = lo;
        }
        let g = z - height_at(y + z * P.u);
        if g <= 0.0 || j == steps {
            var f = 0.0;
            if g_prev > g {
                f = clamp(g_prev / (g_prev - g), 0.0, 1.0);
            }
            let zc = z_prev - f * (z_prev - z);
            return y + zc * P.u;
        }
        z_prev = z;
        g_prev = g;
    }
    return y + lo * P.u;
}

/// The parallax method's uv' for base point y (parallax::offset).
fn parallax_uv(y: vec2f) -> vec2f {
    if P.kind == PARALLAX_OFFSET {
        return y + height_at(y) * P.u;
    }
    if P.kind == PARALLAX_OFFSET_LIMITED {
        return y + height_at(y) * P.vxy;
    }
    if P.kind == PARALLAX_POM {
        return pom_uv(y);
    }
    return y;
}

// ---- smith-slope (parallax/masking.rs, measure/parallax_masks.rs, in f32) ----

/// f32's machine epsilon (the CPU's `f32::EPSILON`).
const SMITH_EPS: f32 = 1.1920929e-7;
/// parallax_masks::DIFFUSE_GUARD.
const DIFFUSE_GUARD: f32 = 0.01;
/// masking::MIN_DET and its square root.
const SMITH_MIN_DET: f32 = 1e-14;
const SMITH_SQRT_MIN_DET: f32 = 1e-7;
/// 1 / sqrt(2 pi), ln(1 / sqrt(2 pi)).
const INV_SQRT_TAU: f32 = 0.39894228;
const LN_INV_SQRT_TAU: f32 = -0.9189385;
/// masking::G_TAIL and G_TAIL_TERMS.
const G_TAIL: f32 = -3.0;
const G_TAIL_TERMS: i32 = 40;
/// ln G for G = 0.
const LN_ZERO: f32 = -1e30;
/// ln of f64's smallest subnormal: a Z_v below it is 0 on the CPU (faces away).
const LN_F64_MIN: f32 = -744.44;

/// Numerical Recipes' erfcc, as shadows::vis::erfc (fractional error below 1.2e-7 in
/// exact arithmetic; in f32 the polynomial adds a few ulps and exp its own: Vulkan allows
/// 3 + 2 |x| ulps, about 1e-5 relative at z = 7, where erfc is 4e-23).
fn erfcc(x: f32) -> f32 {
    let z = abs(x);
    let t = 1.0 / (1.0 + 0.5 * z);
    let poly = -z * z - 1.26551223 + t * (1.00002368 + t * (0.37409196 + t * (0.09678418
        + t * (-0.18628806 + t * (0.27886807 + t * (-1.13520398 + t * (1.48851587
        + t * (-0.82215223 + t * 0.17087277))))))));
    let ans = t * exp(poly);
    if x >= 0.0 {
        return ans;
    }
    return 2.0 - ans;
}

/// Phi(x) = erfc(-x / sqrt(2)) / 2.
fn std_cdf(x: f32) -> f32 {
    return 0.5 * erfcc(-x * 0.70710678);
}

/// phi(x).
fn std_pdf(x: f32) -> f32 {
    return INV_SQRT_TAU * exp(-0.5 * x * x);
}

/// Laplace's continued fraction of Mills' ratio at x > 3 (masking::g_pos): (T_0, T_1),
/// Phi(-x) = phi(x) / T_0, G = s phi(x) / (T_0 T_1).
fn mills(x: f32) -> vec2f {
    var tk = x;
    for (var k = G_TAIL_TERMS - 1; k >= 1; k--) {
        tk = x + f32(k + 1) / tk;
    }
    return vec2f(x + 1.0 / tk, tk);
}

/// ln G(c, s), G(c, s) = c Phi(c / s) + s phi(c / s) (masking::g_pos; max(0, c) for
/// s = 0; LN_ZERO for 0). In logs so that a ratio of two G's far in the tail (where f32
/// underflows below 1e-38 and f64 does not) is still formed: above c / s = -3, ln s +
/// ln(t Phi(t) + phi(t)) (t Phi + phi >= 3.8e-4 there), below, ln s - x^2 / 2 +
/// ln phi(0) - ln(T_0 T_1).
fn ln_g(c: f32, s: f32) -> f32 {
    if !(s > 0.0) {
        if c > 0.0 {
            return log(c);
        }
        return LN_ZERO;
    }
    let t = c / s;
    if t >= G_TAIL {
        return log(s) + log(t * std_cdf(t) + std_pdf(t));
    }
    let x = -t;
    let m = mills(x);
    return log(s) - 0.5 * x * x + LN_INV_SQRT_TAU - log(m.x * m.y);
}

/// Phi(c / s) / G(c, s) for s > 0 (Bbar_v's share; T_1 / s in the tail).
fn front_share(c: f32, s: f32) -> f32 {
    let t = c / s;
    if t >= G_TAIL {
        let cdf = std_cdf(t);
        return cdf / (s * (t * cdf + std_pdf(t)));
    }
    return mills(-t).y / s;
}

/// parallax_masks::smith_factors at level-k texel xy (its moments, read whole: the base
/// point's taps are the texel itself, weight 1), light l, half vector h: (rho_v, the
/// diffuse factor). In f32 where the CPU computes in f64:
/// - Sigma_n = M - Bbar Bbar^T by fma (the residual M - B^2 without a rounding of B^2
///   where the device fuses, else within an ulp of B^2), and the CPU's guard: a residual
///   at or below 4 eps M is rounding, Sigma_n's entry 0 (a single normal, level 0, has
///   Sigma_n = 0 exactly, so rho_v = 1 and the factor 1 exactly there);
/// - Sigma_c = Sigma_n - Sigma_n Sigma^-1 Sigma_n as e K (K = Sigma_n Sigma^-1, Sigma =
///   Sigma_n + e I, e lean's base variance widened as lean's MIN_DET does): the same
///   matrix without the cancellation;
/// - rho_v = G(c_0 + kv . t, s_c) / Z_v as exp(ln G - ln Z_v) ([`ln_g`]); Z_v = 0
///   (s_0 = 0 and c_0 <= 0, or below f64's range) faces away: rho 1, factor 1.
fn smith_factors(k: u32, xy: vec2i, l: vec3f, h_in: vec3f) -> vec2f {
    let a = textureLoad(moments, xy, 0, i32(k));
    let mxy = textureLoad(moments, xy, 1, i32(k)).x;
    let bbar = a.xy;
    let rx = -fma(bbar.x, bbar.x, -a.z);
    let ry = -fma(bbar.y, bbar.y, -a.w);
    let flat_x = rx <= 4.0 * SMITH_EPS * a.z;
    let flat_y = ry <= 4.0 * SMITH_EPS * a.w;
    var sxx = max(rx, 0.0);
    var syy = max(ry, 0.0);
    if flat_x {
        sxx = 0.0;
    }
    if flat_y {
        syy = 0.0;
    }
    var sxy = 0.0;
    if !(flat_x || flat_y) {
        let lim = sqrt(sxx * syy) * 0.999999;
        sxy = clamp(-fma(bbar.x, bbar.y, -mxy), -lim, lim);
    }
    let sn = mat2x2f(vec2f(sxx, sxy), vec2f(sxy, syy));
    let vxy = P.view.xy;
    let c0 = P.view.z + dot(vxy, bbar);
    let s0 = sqrt(max(dot(vxy, sn * vxy), 0.0));
    let ln_z = ln_g(c0, s0);
    let faces_away = ln_z < LN_F64_MIN;
    // lean's conditional pieces (LeanMask::new).
    var kv = vec2f(0.0);
    var sc = 0.0;
    if sxx != 0.0 || syy != 0.0 || sxy != 0.0 {
        var e = P.extra;
        var det = (sxx + e) * (syy + e) - sxy * sxy;
        if det < SMITH_MIN_DET {
            e += SMITH_SQRT_MIN_DET;
            det = (sxx + e) * (syy + e) - sxy * sxy;
        }
        let inv = mat2x2f(vec2f(syy + e, -sxy), vec2f(-sxy, sxx + e)) * (1.0 / det);
        let gain = sn * inv;
        let cxy = 0.5 * e * (gain[0].y + gain[1].x);
        let sig_c = mat2x2f(vec2f(max(e * gain[0].x, 0.0), cxy), vec2f(cxy, max(e * gain[1].y, 0.0)));
        sc = sqrt(max(dot(vxy, sig_c * vxy), 0.0));
        kv = transpose(gain) * vxy;
    }
    let h = normalize(h_in);
    let t = h.xy / h.z - bbar;
    var rho = 1.0;
    if !faces_away {
        let c = c0 + dot(kv, t);
        if s0 > 0.0 || sc > 0.0 {
            rho = exp(ln_g(c, sc) - ln_z);
        } else {
            rho = max(c, 0.0) / c0;
        }
    }
    let n0 = normalize(vec3f(bbar, 1.0));
    let d0 = max(dot(n0, l), 0.0);
    var dfac = 1.0;
    if d0 >= DIFFUSE_GUARD && !faces_away && s0 > 0.0 {
        let bv = bbar + (sn * vxy) * front_share(c0, s0);
        dfac = max(dot(normalize(vec3f(bv, 1.0)), l), 0.0) / d0;
    }
    return vec2f(rho, dfac);
}

/// parallax_masks::smith_at_taps' shading of one texel: kd dfac D_A + ks rho f_A.
fn smith_radiance(p: ptr<function, Params>, albedo: vec3f, l: vec3f, h: vec3f, f: vec2f) -> vec3f {
    var v = vec3f(0.0);
    if U.kd != 0.0 {
        v += (U.kd * f.y) * method_diffuse_albedo(p, l, albedo);
    }
    if U.ks != 0.0 {
        v += vec3f((U.ks * f.x) * view_specular(p, h));
    }
    return v;
}

// ---- horizon-mask (measure/parallax_masks.rs, HorizonMask::image) ----

/// HorizonMask::image at level-k texel xy: over T's level-0 texels x (R_k's weights
/// w_x), a method whose parameters filter linearly reads sum w_x W_x par_x / sum w_x
/// W_x (the albedo likewise) and is shaded once; one that does not (each tap shaded)
/// takes its own level-k value times (sum w_x W_x r_x / sum w_x W_x) / sum w_x r_x per
/// channel (r_x its level-0 radiance; 1 where that is 0). Where sum w_x W_x = 0, its own
/// value. (The CPU sums R_k level by level in f32, here the composite weights in one
/// f32 sum: they agree to the sums' rounding.)
fn horizon_texel(k: u32, xy: vec2i, l: vec3f, h: vec3f) -> vec3f {
    let ox = horizon_taps[0] + u32(xy.x);
    let otx = horizon_taps[1];
    let oy = horizon_taps[2] + u32(xy.y);
    let oty = horizon_taps[3];
    let linear = U.linear_params != 0u;
    var acc: Params;
    var albedo = vec3f(0.0);
    var wr = vec3f(0.0);
    var plain = vec3f(0.0);
    var wt = 0.0;
    for (var j = horizon_taps[oy]; j < horizon_taps[oy + 1u]; j++) {
        let y0 = i32(horizon_taps[oty + 2u * j]);
        let wy = bitcast<f32>(horizon_taps[oty + 2u * j + 1u]);
        for (var i = horizon_taps[ox]; i < horizon_taps[ox + 1u]; i++) {
            let x0 = i32(horizon_taps[otx + 2u * i]);
            let wx = bitcast<f32>(horizon_taps[otx + 2u * i + 1u]);
            let q = vec2i(x0, y0);
            let w = wy * wx;
            let ww = w * textureLoad(horizon_w, q, 0).x;
            wt += ww;
            if linear {
                add_params(0u, q, ww, &acc);
                albedo += albedo_at(0u, q) * ww;
            } else {
                var p0: Params;
                load_params(0u, q, &p0);
                let r = radiance(&p0, albedo_at(0u, q), l, h);
                wr += r * ww;
                plain += r * w;
            }
        }
    }
    var own: Params;
    load_params(k, xy, &own);
    let mine = radiance(&own, albedo_at(k, xy), l, h);
    if !(wt > 0.0) {
        return mine;
    }
    if linear {
        for (var i = 0u; i < layers(); i++) {
            acc[i] = acc[i] / wt;
        }
        return radiance(&acc, albedo / wt, l, h);
    }
    var out = mine;
    for (var c = 0; c < 3; c++) {
        if plain[c] > 0.0 {
            out[c] = mine[c] * (wr[c] / wt) / plain[c];
        }
    }
    return out;
}

/// measure::parallax_methods::method_at for one pixel (smith-slope: ParallaxReads'
/// smith image at the base point; horizon-mask: HorizonMask::image).
fn parallax_texel(px: u32, py: u32) -> vec3f {
    let k = U.level;
    let xy = texel_aligned_texel(U, px, py, k);
    if P.kind == PARALLAX_SMITH_SLOPE {
        // uv' = y, T's centre: its one tap is T itself with weight 1, so the
        // parameters (and the albedo) are T's whether they blend or each tap is shaded.
        var q: Params;
        load_params(k, xy, &q);
        let f = smith_factors(k, xy, U.light_dir, U.half_dir);
        return smith_radiance(&q, albedo_at(k, xy), U.light_dir, U.half_dir, f);
    }
    if P.kind == PARALLAX_HORIZON_MASK {
        return horizon_texel(k, xy, U.light_dir, U.half_dir);
    }
    let size = level_size(U, k);
    // T's centre in level-0 texels (parallax_methods' texel_centre).
    let y = (vec2f(xy) + 0.5) * vec2f(U.map_size) / vec2f(size);
    let t = parallax_uv(y);
    let lod = f32(k);
    let l = U.light_dir;
    let h = U.half_dir;
    var acc: Params;
    var v = vec3f(0.0);
    var albedo = vec3f(1.0);
    if U.has_albedo != 0u {
        albedo = vec3f(0.0);
        trilinear_walk(ADD_ALBEDO, t, lod, 1.0, l, h, &acc, &v, &albedo);
    }
    if U.linear_params != 0u {
        // Parameters that filter linearly: interpolate, then evaluate once.
        trilinear_walk(ADD_PARAMS, t, lod, 1.0, l, h, &acc, &v, &albedo);
        return lit_radiance(&acc, albedo, l, h);
    }
    // Otherwise blend the evaluated taps (shading is linear in the NDF).
    trilinear_walk(ADD_RADIANCE, t, lod, 1.0, l, h, &acc, &v, &albedo);
    return v;
}

@compute @workgroup_size(8, 8)
fn pane_parallax_main(@builtin(global_invocation_id) gid: vec3u) {
    if gid.x >= U.pane_size.x || gid.y >= U.pane_size.y {
        return;
    }
    textureStore(out_radiance, gid.xy, vec4f(parallax_texel(gid.x, gid.y), 1.0));
}
