//! What the fuzz targets share: running a loader on bytes in memory and checking what
//! it promises about a map it accepts. A refusal (an `Err`) is a correct answer; a
//! panic, an abort, a hang or a broken promise is a finding.

use std::path::Path;

use ndfscope_core::map::load::{
    LoadOptions, load_color_map_from_bytes, load_normal_map_from_bytes,
};
use ndfscope_core::map::{ColorMap, FloatEncoding, NormalMap, RoughnessChannel, RoughnessMap};

/// Options picked from the input's length, so that the fuzzer reaches every option by
/// adding or removing trailing bytes (which PNG, JPEG and EXR decoders ignore).
pub fn options_for(data: &[u8]) -> LoadOptions {
    LoadOptions {
        directx: data.len() % 2 == 1,
        float_encoding: match data.len() % 3 {
            0 => None,
            1 => Some(FloatEncoding::Signed),
            _ => Some(FloatEncoding::Encoded),
        },
        height_strength: None,
        depth: false,
        ..Default::default()
    }
}

/// Height strengths tried by the height target, picked by the input's length: zero,
/// ordinary, negative, and one so large that slopes overflow to infinity.
pub const STRENGTHS: [f32; 5] = [0.0, 1.0, 8.0, -3.0, 1e30];

/// The promises of a loaded normal map: the size agrees with the texels, within the
/// limits, and every normal is a finite, unit, front-facing vector (the repair rule).
pub fn check_normals(m: &NormalMap) {
    assert!(m.width >= 1 && m.height >= 1, "empty map accepted");
    assert!(
        (m.width as u64) <= ndfscope_core::map::MAX_SIDE
            && (m.height as u64) <= ndfscope_core::map::MAX_SIDE
    );
    assert_eq!(m.normals.len(), m.width * m.height, "texel count");
    for n in &m.normals {
        assert!(n.is_finite(), "non-finite normal {n}");
        // Normalised in f32: a few ulp away from 1.
        assert!((n.length() - 1.0).abs() < 1e-4, "not unit: {n}");
        assert!(n.z > 0.0, "back-facing normal {n}");
    }
}

/// The promises of a loaded colour map: the size agrees, colours finite and >= 0.
pub fn check_colors(c: &ColorMap) {
    assert!(c.width >= 1 && c.height >= 1, "empty map accepted");
    assert_eq!(c.texels.len(), c.width * c.height, "texel count");
    for t in &c.texels {
        assert!(t.is_finite() && t.min_element() >= 0.0, "bad colour {t}");
    }
}

/// The roughness loader's channel and gloss flag, picked from the input's length (as
/// [`options_for`]): no channel (the default), each of the five, with and without gloss.
pub fn roughness_options_for(data: &[u8]) -> (Option<RoughnessChannel>, bool) {
    let i = data.len() % 6;
    let channel = (i > 0).then(|| RoughnessChannel::ALL[i - 1]);
    (channel, (data.len() / 6) % 2 == 1)
}

/// The promises of a loaded roughness map: the size agrees, every value in [0, 1].
pub fn check_roughness(r: &RoughnessMap) {
    assert!(r.width >= 1 && r.height >= 1, "empty map accepted");
    assert_eq!(r.texels.len(), r.width * r.height, "texel count");
    for &t in &r.texels {
        assert!((0.0..=1.0).contains(&t), "roughness {t} outside [0, 1]");
    }
}

/// Runs the normal-map and colour-map loaders on `data`, named `name` (its extension
/// matters only for TGA, which has no signature).
pub fn run_loaders(name: &str, data: &[u8]) {
    let path = Path::new(name);
    if let Ok(m) = load_normal_map_from_bytes(path, data, &options_for(data)) {
        check_normals(&m);
    }
    if let Ok(c) = load_color_map_from_bytes(path, data) {
        check_colors(&c);
    }
}

/// The environment loader (OpenEXR and Radiance .hdr, found by content) on bytes in
/// memory, and its promises about an environment it accepts: the size agrees with the
/// texels, about 2:1, every radiance finite and non-negative; turned and resampled it
/// keeps them.
pub fn run_env(data: &[u8]) {
    use ndfscope_core::lighting::Environment;
    let Ok(e) = Environment::from_bytes(Path::new("fuzz.env"), data) else {
        return;
    };
    let check = |e: &Environment| {
        assert!(e.width >= 1 && e.height >= 1, "empty environment accepted");
        assert_eq!(e.texels.len(), e.width * e.height, "texel count");
        for t in &e.texels {
            assert!(t.is_finite() && t.min_element() >= 0.0, "bad radiance {t}");
        }
    };
    check(&e);
    let aspect = e.width as f64 / e.height as f64;
    assert!(
        (1.5..=2.5).contains(&aspect),
        "{}x{} accepted",
        e.width,
        e.height
    );
    check(&e.rotated(37.0));
    if let Ok(small) = e.resized(8, 4) {
        check(&small);
    }
}

/// The glTF mesh loader on bytes in memory (named as a .glb in a folder that does not
/// exist, so that no URI reaches a file), and its promises about a mesh it accepts:
/// within the triangle limit, finite positions and texcoords, unit (or zero) normals and
/// tangents with w = +-1; rays at its box meet it with finite hits and surfaces.
pub fn run_mesh(data: &[u8]) {
    use ndfscope_core::shapes::mesh::{MAX_TRIANGLES, Mesh};
    let Ok(m) = Mesh::from_bytes(Path::new("/nonexistent-fuzz-dir/fuzz.glb"), data) else {
        return;
    };
    let n = m.triangle_count();
    assert!((1..=MAX_TRIANGLES).contains(&n), "{n} triangles accepted");
    let unit_or_zero = |l: f32| l == 0.0 || (l - 1.0).abs() < 1e-4;
    for t in 0..n as u32 {
        for p in m.triangle(t) {
            assert!(p.is_finite(), "position {p}");
        }
        for c in m.triangle_texcoords(t) {
            assert!(c.is_finite(), "texcoord {c}");
        }
        for v in m.triangle_normals(t) {
            assert!(unit_or_zero(v.length()), "normal {v}");
        }
        for v in m.triangle_tangents(t) {
            assert!(unit_or_zero(v.truncate().length()), "tangent {v}");
            assert!(v.w == 1.0 || v.w == -1.0, "tangent w {}", v.w);
        }
    }
    let (lo, hi) = m.bounds();
    let c = (lo + hi) * 0.5;
    let r = (hi - lo).length().max(1e-3);
    for k in 0..16 {
        let a = k as f32 * 0.7;
        let o = c + glam::Vec3::new(a.cos(), a.sin(), 0.5 * (k as f32 - 8.0) / 8.0) * 2.0 * r;
        let Some(h) = m.nearest(o, c - o) else {
            continue;
        };
        assert!(h.t.is_finite() && h.b.is_finite(), "{h:?}");
        let s = m.surface(&h);
        assert!(s.point.p.is_finite() && s.tc.is_finite(), "{s:?}");
        assert!(s.point.n.is_finite() && s.point.t.is_finite() && s.point.b.is_finite());
    }
}
