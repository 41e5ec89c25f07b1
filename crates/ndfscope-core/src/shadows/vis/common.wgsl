// What every visibility method's WGSL may call (src/shadows/vis/mod.rs, moments.rs).
// The caller defines vis_load(i) (the i-th stored float of the texel being shaded),
// vis_azimuths(), vis_thresholds(), vis_esm_c() and vis_vsm_bleeding().

const VIS_MOMENT_BIAS: f32 = 3e-5;

struct VisAround {
    i0: u32,
    i1: u32,
    w: f32,
}

/// vis::around: the two azimuth indices around the fractional index a, and the
/// weight of the second.
fn vis_around(a: f32) -> VisAround {
    let k = vis_azimuths();
    let i0 = min(u32(max(floor(a), 0.0)), k - 1u);
    return VisAround(i0, (i0 + 1u) % k, a - f32(i0));
}

/// moments::moments_of_one_minus.
fn vis_moments_of_one_minus(m: vec4f) -> vec4f {
    return vec4f(
        1.0 - m.x,
        1.0 - 2.0 * m.x + m.y,
        1.0 - 3.0 * m.x + 3.0 * m.y - m.z,
        1.0 - 4.0 * m.x + 6.0 * m.y - 4.0 * m.z + m.w,
    );
}

/// moments::hamburger_4msm: the sharp lower bound G of P(z < zf) from the moments
/// (biased here as there), clamped to [0, 1].
fn vis_hamburger_4msm(b_in: vec4f, zf: f32) -> f32 {
    let b = (1.0 - VIS_MOMENT_BIAS) * b_in + VIS_MOMENT_BIAS * 0.5;
    let z0 = zf;
    let l32_d22 = -b.x * b.y + b.z;
    let d22 = -b.x * b.x + b.y;
    let squared_depth_variance = -b.y * b.y + b.w;
    let d33_d22 = squared_depth_variance * d22 - l32_d22 * l32_d22;
    let inv_d22 = 1.0 / d22;
    let l32 = l32_d22 * inv_d22;
    var c = vec3f(1.0, z0, z0 * z0);
    c.y -= b.x;
    c.z -= b.y + l32 * c.y;
    c.y *= inv_d22;
    c.z *= d22 / d33_d22;
    c.y -= l32 * c.z;
    c.x -= c.y * b.x + c.z * b.y;
    let p = c.y / c.z;
    let q = c.x / c.z;
    let d = max(p * p * 0.25 - q, 0.0);
    let r = sqrt(d);
    let z1 = -p * 0.5 - r;
    let z2 = -p * 0.5 + r;
    var sw = vec4f(0.0);
    if z2 < z0 {
        sw = vec4f(z1, z0, 1.0, 1.0);
    } else if z1 < z0 {
        sw = vec4f(z0, z1, 0.0, 1.0);
    }
    let quotient = (sw.x * z2 - b.x * (sw.x + z2) + b.y) / ((z2 - sw.y) * (z0 - z1));
    let g = sw.z + sw.w * quotient;
    // Not finite (a NaN fails both comparisons, an infinity the second).
    if !(abs(g) <= 3.0e38) {
        return 0.0;
    }
    return clamp(g, 0.0, 1.0);
}
