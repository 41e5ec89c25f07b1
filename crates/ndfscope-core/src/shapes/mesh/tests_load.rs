//! Loading glTF: the Khronos NormalTangentMirrorTest (authored tangents, and MikkTSpace's
//! without them), flat normals, skipped primitives, buffers beside the file, sparse
//! accessors, the material's normal texture, and every bad file refused with its name.

use std::path::{Path, PathBuf};

use glam::{Vec2, Vec3, Vec4};

use super::buffers::decode_base64;
use super::tests_gltf::{
    TestGltf, TestNode, TestPrim, bumpy_grid, encode_base64, load_embedded, quad, temp_dir,
    uv_sphere,
};
use super::{MAX_TRIANGLES, MaterialNormal, Mesh, TextureSource};
use crate::Error;

fn khronos_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/meshes/NormalTangentMirrorTest")
}

/// The refusal of `r`, checked to name `name`; its message.
fn refused(r: crate::Result<Mesh>, name: &str) -> String {
    let e = match r {
        Ok(m) => panic!(
            "accepted ({} triangles, notes {:?})",
            m.triangle_count(),
            m.notes
        ),
        Err(e) => e,
    };
    let msg = e.to_string();
    assert!(msg.contains(name), "message does not name {name}: {msg}");
    msg
}

/// `g`'s embedded .gltf with `edit` applied to its text, loaded from memory as `name`.
fn edited(g: &TestGltf, name: &str, edit: impl Fn(String) -> String) -> crate::Result<Mesh> {
    let dir = temp_dir(name);
    Mesh::from_bytes(&dir.join(name), edit(g.embedded()).as_bytes())
}

#[test]
fn the_khronos_mirror_test_loads_with_its_tangents() {
    let p = khronos_dir().join("NormalTangentMirrorTest.gltf");
    let m = Mesh::load(&p).unwrap();
    assert_eq!(m.triangle_count(), 15720 / 3);
    assert!(m.notes.is_empty(), "{:?}", m.notes);
    let want = MaterialNormal {
        source: TextureSource::File(khronos_dir().join("NormalTangentMirrorTest_Normal.png")),
        scale: 1.0,
        tex_coord: 0,
    };
    assert_eq!(m.normal_texture, Some(want));
    // The 20 quads whose texcoords are mirrored (40 triangles) have w = -1, the rest
    // +1; the frame is right-handed or not by w.
    let (mut plus, mut minus) = (0, 0);
    for tri in 0..m.triangle_count() as u32 {
        let s = m.surface_at(tri, Vec3::splat(1.0 / 3.0));
        if s.w > 0.0 {
            plus += 1
        } else {
            minus += 1
        }
        assert!((s.point.b - s.w * s.point.n.cross(s.point.t)).length() < 1e-6);
    }
    assert_eq!((plus, minus), (5200, 40));
}

#[test]
fn mikktspace_on_top_left_texcoords_gives_the_tangents_blender_exported() {
    let dir = khronos_dir();
    let p = dir.join("NormalTangentMirrorTest.gltf");
    let authored = Mesh::load(&p).unwrap();
    let text = std::fs::read_to_string(&p).unwrap();
    let stripped = text.replace("\"TANGENT\": 3,", "");
    assert_ne!(text, stripped);
    // Named as a file in the same folder, so that its .bin is found.
    let made = Mesh::from_bytes(&dir.join("no-tangents.gltf"), stripped.as_bytes()).unwrap();
    assert!(made.notes.iter().any(|n| n.contains("MikkTSpace")));
    assert_eq!(made.triangle_count(), authored.triangle_count());
    let (mut n, mut same_w, mut close) = (0, 0, 0);
    let mut worst = 1.0f32;
    for tri in 0..made.triangle_count() as u32 {
        let a = authored.triangle_tangents(tri);
        let b = made.triangle_tangents(tri);
        for k in 0..3 {
            n += 1;
            same_w += (a[k].w == b[k].w) as usize;
            let c = a[k].truncate().dot(b[k].truncate());
            worst = worst.min(c);
            close += (c > 0.1f32.to_radians().cos()) as usize;
        }
    }
    eprintln!("{n} corners: w agrees at {same_w}, within 0.1 degree at {close}, worst cos {worst}");
    // Measured: all 15720 agree in w, the worst within 0.03 degrees.
    assert_eq!(
        same_w, n,
        "the handedness (the texcoords' origin) disagrees"
    );
    assert_eq!(close, n, "{close} of {n} within 0.1 degree");
}

#[test]
fn buffers_beside_the_file_and_the_normal_texture_are_resolved_relative_to_it() {
    let mut g = TestGltf::single(quad());
    g.normal_texture_uri = Some("my%20normals.png".into());
    let (json, bin) = g.json_and_bin(Some("sub%20dir/quad.bin"));
    let dir = temp_dir("beside");
    std::fs::create_dir_all(dir.join("sub dir")).unwrap();
    std::fs::write(dir.join("sub dir/quad.bin"), &bin).unwrap();
    std::fs::write(dir.join("quad.gltf"), &json).unwrap();
    let m = Mesh::load(&dir.join("quad.gltf")).unwrap();
    assert_eq!(m.triangle_count(), 2);
    let nt = m.normal_texture.clone().unwrap();
    assert_eq!(nt.source, TextureSource::File(dir.join("my normals.png")));
    assert_eq!((nt.scale, nt.tex_coord), (0.5, 0));
    // Embedded: a data URI's bytes.
    let png = [0x89u8, b'P', b'N', b'G', 1, 2, 3];
    g.normal_texture_uri = Some(format!("data:image/png;base64,{}", encode_base64(&png)));
    let m = load_embedded(&g, "embedded-texture").unwrap();
    let want = TextureSource::Embedded {
        mime_type: Some("image/png".into()),
        bytes: png.to_vec(),
    };
    assert_eq!(m.normal_texture.unwrap().source, want);
    g.normal_texture_uri = None;
    assert_eq!(
        load_embedded(&g, "no-texture").unwrap().normal_texture,
        None
    );
}

#[test]
fn without_normal_the_normals_are_flat_and_tangent_is_ignored() {
    let mut p = bumpy_grid(8);
    // Nonsense tangents, to be ignored.
    p.tangents = Some(vec![Vec4::new(0.0, 0.0, 1.0, -1.0); p.positions.len()]);
    let m = load_embedded(&TestGltf::single(p), "flat").unwrap();
    assert_eq!(m.vertex_count(), 3 * m.triangle_count());
    assert!(
        m.notes
            .iter()
            .any(|n| n.contains("flat normals") && n.contains("ignored")),
        "{:?}",
        m.notes
    );
    for tri in 0..m.triangle_count() as u32 {
        let s = m.surface_at(tri, Vec3::new(0.2, 0.5, 0.3));
        assert!((s.point.n - s.n_tri).length() < 1e-6);
        assert_eq!(s.point.dndu, Vec3::ZERO);
        // MikkTSpace on a flat triangle: T along dp/du, B up the image, along -dp/dv
        // (not quite: dp/du and dp/dv are not orthogonal on the slopes).
        assert_eq!(s.w, 1.0);
        assert!(s.point.t.dot(s.point.dpdu.normalize()) > 0.9999);
        assert!(s.point.b.dot(-s.point.dpdv.normalize()) > 0.98);
    }
}

#[test]
fn other_modes_are_skipped_with_a_note_and_sparse_accessors_are_read() {
    let mut lines = quad();
    lines.mode = 1;
    let mut g = TestGltf::single(quad());
    g.meshes[0].push(lines);
    let m = load_embedded(&g, "modes").unwrap();
    assert_eq!(m.triangle_count(), 2);
    assert!(
        m.notes
            .iter()
            .any(|n| n.contains("primitive 1") && n.contains("Lines")),
        "{:?}",
        m.notes
    );

    // One triangle whose POSITION has no buffer view: zeros, then sparse values for
    // vertices 1 and 2.
    let mut bin = Vec::new();
    [1u16, 2].iter().for_each(|i| bin.extend(i.to_le_bytes()));
    [1.0f32, 0.0, 0.0, 0.0, 1.0, 0.0]
        .iter()
        .for_each(|f| bin.extend(f.to_le_bytes()));
    [0.0f32, 0.0, 1.0, 0.0, 0.0, 1.0]
        .iter()
        .for_each(|f| bin.extend(f.to_le_bytes()));
    let json = format!(
        r#"{{"asset":{{"version":"2.0"}},"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
        "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0,"TEXCOORD_0":1}}}}]}}],
        "accessors":[
          {{"componentType":5126,"count":3,"type":"VEC3","sparse":{{"count":2,
            "indices":{{"bufferView":0,"componentType":5123}},"values":{{"bufferView":1}}}}}},
          {{"bufferView":2,"componentType":5126,"count":3,"type":"VEC2"}}],
        "bufferViews":[{{"buffer":0,"byteLength":4}},{{"buffer":0,"byteOffset":4,"byteLength":24}},
          {{"buffer":0,"byteOffset":28,"byteLength":24}}],
        "buffers":[{{"byteLength":{},"uri":"data:application/octet-stream;base64,{}"}}]}}"#,
        bin.len(),
        encode_base64(&bin)
    );
    let m = Mesh::from_bytes(Path::new("sparse.gltf"), json.as_bytes()).unwrap();
    assert_eq!(m.triangle(0), [Vec3::ZERO, Vec3::X, Vec3::Y]);
    assert_eq!(m.triangle_texcoords(0)[2], Vec2::new(0.0, 1.0));
}

#[test]
fn base64_decodes_as_the_writer_encodes() {
    for n in 0..20 {
        let b: Vec<u8> = (0..n).map(|i| (i * 37 + 11) as u8).collect();
        assert_eq!(decode_base64(&encode_base64(&b)).unwrap(), b);
    }
    assert_eq!(decode_base64("a b"), None);
}

/// A quad with one change to its primitive.
fn quad_with(f: impl Fn(&mut TestPrim)) -> TestGltf {
    let mut p = quad();
    f(&mut p);
    TestGltf::single(p)
}

#[test]
fn bad_files_are_refused_with_their_name() {
    let dir = temp_dir("bad");
    let at = |name: &str| dir.join(name);

    // Missing, empty, not glTF, a PNG, a truncated GLB.
    let e = Mesh::load(&at("missing.gltf")).err().unwrap();
    assert!(matches!(e, Error::Io { .. }));
    refused(Err(e), "missing.gltf");
    std::fs::write(at("empty.glb"), b"").unwrap();
    refused(Mesh::load(&at("empty.glb")), "empty.glb");
    let m = refused(
        Mesh::from_bytes(&at("words.gltf"), b"hello, world"),
        "words.gltf",
    );
    assert!(m.contains("not a valid glTF"), "{m}");
    refused(
        Mesh::from_bytes(&at("image.glb"), b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR"),
        "image.glb",
    );
    let glb = TestGltf::single(quad()).glb();
    for cut in [8, 20, glb.len() / 2, glb.len() - 4] {
        refused(Mesh::from_bytes(&at("cut.glb"), &glb[..cut]), "cut.glb");
    }

    // Buffers: a missing .bin (both files named), one cut short, bad base64, a view
    // past its buffer, an accessor past its view, a stride below the element size.
    let (json, bin) = TestGltf::single(quad()).json_and_bin(Some("quad.bin"));
    std::fs::write(at("nobin.gltf"), &json).unwrap();
    let m = refused(Mesh::load(&at("nobin.gltf")), "nobin.gltf");
    assert!(m.contains("quad.bin"), "{m}");
    std::fs::write(at("quad.bin"), &bin[..bin.len() / 2]).unwrap();
    std::fs::write(at("shortbin.gltf"), &json).unwrap();
    let m = refused(Mesh::load(&at("shortbin.gltf")), "shortbin.gltf");
    assert!(m.contains("less than its byteLength"), "{m}");
    let q = TestGltf::single(quad());
    refused(
        edited(&q, "base64.gltf", |s| s.replace(";base64,", ";base64,*")),
        "base64.gltf",
    );
    let m = refused(
        edited(&q, "view.gltf", |s| {
            s.replacen(
                r#""byteOffset":0,"byteLength":48"#,
                r#""byteOffset":400,"byteLength":48"#,
                1,
            )
        }),
        "view.gltf",
    );
    assert!(m.contains("runs past the end"), "{m}");
    let m = refused(
        edited(&q, "count.gltf", |s| {
            s.replacen(
                r#""count":4,"type":"VEC3""#,
                r#""count":5,"type":"VEC3""#,
                1,
            )
        }),
        "count.gltf",
    );
    assert!(m.contains("POSITION"), "{m}");
    let m = refused(
        edited(&q, "stride.gltf", |s| {
            s.replacen(
                r#""byteLength":48,"target""#,
                r#""byteLength":48,"byteStride":8,"target""#,
                1,
            )
        }),
        "stride.gltf",
    );
    assert!(m.contains("stride"), "{m}");

    // Content: indices out of range, not a multiple of 3, non-finite values.
    let m = refused(
        load_embedded(&quad_with(|p| p.indices = Some(vec![0, 1, 7])), "range"),
        "range.gltf",
    );
    assert!(m.contains("out of range"), "{m}");
    refused(
        load_embedded(&quad_with(|p| p.indices = Some(vec![0, 1, 2, 3])), "three"),
        "three.gltf",
    );
    let m = refused(
        load_embedded(&quad_with(|p| p.positions[1].y = f32::NAN), "nanpos"),
        "nanpos.gltf",
    );
    assert!(m.contains("POSITION") && m.contains("not finite"), "{m}");
    refused(
        load_embedded(
            &quad_with(|p| p.normals.as_mut().unwrap()[2].x = f32::INFINITY),
            "infnormal",
        ),
        "infnormal.gltf",
    );
    refused(
        load_embedded(
            &quad_with(|p| p.texcoords.as_mut().unwrap()[0].x = f32::NAN),
            "nantc",
        ),
        "nantc.gltf",
    );
    refused(
        load_embedded(
            &quad_with(|p| p.tangents.as_mut().unwrap()[3].w = f32::NAN),
            "nantan",
        ),
        "nantan.gltf",
    );

    // No TEXCOORD_0.
    let m = refused(
        load_embedded(&quad_with(|p| p.texcoords = None), "notc"),
        "notc.gltf",
    );
    assert!(m.contains("needs TEXCOORD_0 for a normal map"), "{m}");

    // No triangles: only lines; an empty scene; a node of zero scale.
    let m = refused(
        load_embedded(&quad_with(|p| p.mode = 1), "lines"),
        "lines.gltf",
    );
    assert!(m.contains("no triangles") && m.contains("Lines"), "{m}");
    let mut g = TestGltf::single(quad());
    g.roots.clear();
    refused(load_embedded(&g, "emptyscene"), "emptyscene.gltf");
    let mut g = TestGltf::single(quad());
    g.nodes[0].scale = Some([0.0, 1.0, 1.0]);
    let m = refused(load_embedded(&g, "zeroscale"), "zeroscale.gltf");
    assert!(m.contains("singular"), "{m}");

    // Unsupported required extensions; a node cycle.
    let mut g = TestGltf::single(quad());
    g.extra.push(r#""extensionsUsed":["KHR_draco_mesh_compression"],"extensionsRequired":["KHR_draco_mesh_compression"]"#.into());
    let m = refused(load_embedded(&g, "draco"), "draco.gltf");
    assert!(m.contains("KHR_draco_mesh_compression"), "{m}");
    let mut g = TestGltf::single(quad());
    g.nodes[0].children = vec![0];
    refused(load_embedded(&g, "cycle"), "cycle.gltf");

    // Over the limits: a claimed index count, instances, the file's size.
    let m = refused(
        edited(&q, "huge.gltf", |s| {
            s.replacen(
                r#""count":6,"type":"SCALAR""#,
                r#""count":12000003,"type":"SCALAR""#,
                1,
            )
        }),
        "huge.gltf",
    );
    assert!(m.contains(&MAX_TRIANGLES.to_string()), "{m}");
    let mut g = TestGltf::single(uv_sphere(32, 16, 1.0, Vec2::new));
    let per = g.meshes[0][0].indices.as_ref().unwrap().len() / 3;
    let copies = MAX_TRIANGLES / per + 1;
    g.nodes = vec![
        TestNode {
            mesh: Some(0),
            ..Default::default()
        };
        copies
    ];
    g.roots = (0..copies).collect();
    let m = refused(load_embedded(&g, "instances"), "instances.gltf");
    assert!(m.contains("over the limit"), "{m}");
    let f = std::fs::File::create(at("big.glb")).unwrap();
    f.set_len(super::MAX_FILE_BYTES + 1).unwrap();
    let m = refused(Mesh::load(&at("big.glb")), "big.glb");
    assert!(m.contains("over the limit"), "{m}");
    let _ = std::fs::remove_file(at("big.glb"));
}

/// Found by fuzzing (fuzz/fuzz_targets/mesh.rs): three panics inside the `gltf` crates,
/// now checked before them. gltf-json's check of POSITION's min and max indexed the
/// accessors with POSITION's own index before that was checked; gltf's Image::source
/// unwraps the URI of an image without a buffer view (and the MIME type of one with);
/// its GLB reader subtracts 12 from the header's declared length unchecked.
#[test]
fn inputs_that_panicked_inside_the_gltf_crates_are_refused_or_noted() {
    let mut glb = TestGltf::single(quad()).glb();
    for n in [0u32, 11] {
        glb[8..12].copy_from_slice(&n.to_le_bytes());
        let m = refused(
            Mesh::from_bytes(Path::new("length.glb"), &glb),
            "length.glb",
        );
        assert!(m.contains("under its own 12"), "{m}");
    }
    let q = TestGltf::single(quad());
    let m = refused(
        edited(&q, "position-index.gltf", |s| {
            s.replacen(r#""POSITION":0"#, r#""POSITION":99"#, 1)
        }),
        "position-index.gltf",
    );
    assert!(m.contains("accessor 99"), "{m}");
    let mut g = TestGltf::single(quad());
    g.normal_texture_uri = Some("n.png".into());
    let m = edited(&g, "image.gltf", |s| s.replace(r#"{"uri":"n.png"}"#, "{}")).unwrap();
    assert_eq!(m.normal_texture, None);
    assert!(
        m.notes.iter().any(|n| n.contains("neither a URI")),
        "{:?}",
        m.notes
    );
    let m = edited(&g, "mime.gltf", |s| {
        s.replace(r#"{"uri":"n.png"}"#, r#"{"bufferView":0}"#)
    })
    .unwrap();
    assert_eq!(m.normal_texture, None);
    assert!(m.notes.iter().any(|n| n.contains("MIME")), "{:?}", m.notes);
}
