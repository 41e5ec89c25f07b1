// A method's texel-aligned pane with a parallax method (View::TexelAlignedParallax), the
// end of its radiance pass (after pane.wgsl, pane_light.wgsl, pane_plane.wgsl and
// kernels.wgsl): measure::parallax_methods::method_at for one pixel. Level-k texel T's
// centre y (level-0 texels on the image), uv' as parallax::offset computes it from the
// level's mean heights H_k (`heights`, mip k), then the method read bilinearly at level k
// around uv' (render::trilinear_taps at lod k, kernels.wgsl's `trilinear_walk`) and
// evaluated as render::radiance_at_taps: the parameters blended where they filter
// linearly, else each tap evaluated and blended. Today's texel_aligned (pane.wgsl) is
// not used: `none` draws through it, unchanged.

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
}

@group(0) @binding(20) var<uniform> P: ParallaxUniforms;
/// H_k = R_k H in x, mip k = level k (LevelHeights::field).
@group(0) @binding(21) var heights: texture_2d<f32>;

// The branches, as src/parallax.rs derives them from each method's `uv`.
const PARALLAX_NONE: u32 = 0u;
const PARALLAX_OFFSET: u32 = 1u;
const PARALLAX_OFFSET_LIMITED: u32 = 2u;
const PARALLAX_POM: u32 = 3u;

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

/// measure::parallax_methods::method_at for one pixel.
fn parallax_texel(px: u32, py: u32) -> vec3f {
    let k = U.level;
    let xy = texel_aligned_texel(U, px, py, k);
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
