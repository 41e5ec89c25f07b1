// Spherical harmonics (src/methods/sh.rs, src/sh.rs): f_A(h) = max(0, sum_l lambda_l
// sum_m p_lm Y_lm(h)), the Funk-Hecke factors lambda_l of the clamped cosine power by
// brdf::cosine_power_lambdas, Y_lm by the Cartesian recurrence of sh::eval_with (its
// constants computed here in closed form instead of tabulated). The order L follows
// from the channel count (L + 1)^2. Under GGX (sh/ggx.rs) the channels are
// q_lm = lambda_l(alpha_x) Y_lm(n_x), (L + 1)^2 of them, then 9 unweighted bands 0..2
// for the diffuse term and the mean roughness: (L + 1)^2 + 10; the specular series
// takes the q_lm as they are (factors 1).

// MAX_LAYERS (declared before this file by sh.rs and sh_color.rs): 169 channels at the
// highest order, 12 (179 under GGX).
const SH_MAX_ORDER: u32 = 12u;

/// Channels after the (L + 1)^2 specular ones under GGX: sh::ggx::DIFFUSE_COEFFS + 1.
const SH_GGX_EXTRA: u32 = 10u;

fn sh_order() -> u32 {
    var n = channels();
    if ggx() {
        n = n - min(n, SH_GGX_EXTRA);
    }
    n = clamp(n, 1u, 169u);
    return min(u32(round(sqrt(f32(n)))) - 1u, SH_MAX_ORDER);
}

/// sum_l lambda_l(a) sum_m p_lm Y_lm(d) for the kernel (a + 1)/(2 pi) max(0, t)^a, over
/// bands 0..=order of the coefficients from channel `off`; a < 0: every factor 1.
fn sh_series(p: ptr<function, Params>, d: vec3f, a: f32, order: u32, off: u32) -> f32 {
    // brdf::cosine_power_lambdas
    var lam: array<f32, 13>;
    for (var l = 0u; l <= order; l++) {
        if a < 0.0 {
            lam[l] = 1.0;
        } else if l == 0u {
            lam[l] = 1.0;
        } else if l == 1u {
            lam[l] = (a + 1.0) / (a + 2.0);
        } else {
            let lf = f32(l);
            lam[l] = lam[l - 2u] * (a - lf + 2.0) / (a + lf + 1.0);
        }
    }
    let u = normalize_or_z(d);
    var c = 1.0;
    var s = 0.0;
    // prod_{j <= m} (2j - 1) / (2j), for the diagonal constants.
    var dprod = 1.0;
    var sum = 0.0;
    for (var m = 0u; m <= order; m++) {
        let mf = f32(m);
        if m > 0u {
            dprod *= (2.0 * mf - 1.0) / (2.0 * mf);
        }
        // K_mm (2m - 1)!! (times sqrt 2 for m > 0)
        var diag = sqrt((2.0 * mf + 1.0) / (4.0 * PI) * dprod);
        if m > 0u {
            diag = diag * sqrt(2.0);
        }
        var q2 = 0.0;
        var q1 = diag;
        var l = m;
        loop {
            let base = off + l * l + l;
            if m == 0u {
                sum += lam[l] * par(p, base) * q1;
            } else {
                sum += lam[l] * (par(p, base + m) * (q1 * c) + par(p, base - m) * (q1 * s));
            }
            l += 1u;
            if l > order {
                break;
            }
            let lf = f32(l);
            let dd = lf * lf - mf * mf;
            let ca = sqrt((4.0 * lf * lf - 1.0) / dd);
            var cb = 0.0;
            if l >= m + 2u {
                cb = -sqrt(((lf - 1.0) * (lf - 1.0) - mf * mf) * (2.0 * lf + 1.0) / ((2.0 * lf - 3.0) * dd));
            }
            let q = ca * u.z * q1 + cb * q2;
            q2 = q1;
            q1 = q;
        }
        let nc = u.x * c - u.y * s;
        s = u.x * s + u.y * c;
        c = nc;
    }
    return sum;
}

fn method_specular(p: ptr<function, Params>, h: vec3f) -> f32 {
    if ggx() {
        return max(sh_series(p, h, -1.0, sh_order(), 0u), 0.0);
    }
    return max(sh_series(p, h, alpha(), sh_order(), 0u), 0.0);
}

fn method_diffuse(p: ptr<function, Params>, l: vec3f) -> f32 {
    if ggx() {
        let nc = (sh_order() + 1u) * (sh_order() + 1u);
        return max(sh_series(p, l, 1.0, 2u, nc), 0.0);
    }
    return max(sh_series(p, l, 1.0, sh_order(), 0u), 0.0);
}

// Under an environment (EnvRead::ShProduct, read by the GPU renderer's environment pass,
// which defines env_sh(i), the clipped environment's coefficient e_i = Lighting::sh()).

/// The specular series before the clamp (ShEval::specular_unclamped; under GGX
/// ShGgxEval's). Summed over the environment's texels at h = normalize(omega_j + v),
/// times E_j dOmega_j, it is sum_lm lambda_l p_lm g_lm(v), the SH product with the
/// environment's half-vector projection (Lighting::half_sh) that Texel::env_specular
/// takes, then clamps at 0.
fn method_specular_unclamped(p: ptr<function, Params>, h: vec3f) -> f32 {
    if ggx() {
        return sh_series(p, h, -1.0, sh_order(), 0u);
    }
    return sh_series(p, h, alpha(), sh_order(), 0u);
}

/// sum_i lambda_l(a) p_(off + i) e_i over the coefficients of bands 0..=order, in index
/// order (ShEval::env_series).
fn sh_env_series(p: ptr<function, Params>, a: f32, order: u32, off: u32) -> vec3f {
    var s = vec3f(0.0);
    var lam2 = 1.0;
    var lam1 = 1.0;
    for (var l = 0u; l <= order; l++) {
        var lam = 1.0;
        if l == 1u {
            lam = (a + 1.0) / (a + 2.0);
        } else if l >= 2u {
            let lf = f32(l);
            lam = lam2 * (a - lf + 2.0) / (a + lf + 1.0);
        }
        for (var i = l * l; i < (l + 1u) * (l + 1u); i++) {
            s += env_sh(i) * (lam * par(p, off + i));
        }
        lam2 = lam1;
        lam1 = lam;
    }
    return s;
}

/// Texel::env_diffuse: the clamped cosine's series against the environment's
/// coefficients (Ramamoorthi & Hanrahan 2001), clamped at 0.
fn method_env_diffuse(p: ptr<function, Params>) -> vec3f {
    if ggx() {
        let nc = (sh_order() + 1u) * (sh_order() + 1u);
        return max(sh_env_series(p, 1.0, 2u, nc), vec3f(0.0));
    }
    return max(sh_env_series(p, 1.0, sh_order(), 0u), vec3f(0.0));
}
