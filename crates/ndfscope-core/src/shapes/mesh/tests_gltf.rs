//! Test meshes written as glTF by the tests themselves: a small writer (JSON by hand,
//! one buffer, embedded as base64, as a .bin beside it, or in a .glb) and the
//! generators (a UV sphere, a bumpy grid, a quad).

use std::f32::consts::{PI, TAU};
use std::fmt::Write as _;

use glam::{Vec2, Vec3, Vec4};

/// One primitive's attributes.
#[derive(Clone, Default)]
pub struct TestPrim {
    pub positions: Vec<Vec3>,
    pub normals: Option<Vec<Vec3>>,
    pub texcoords: Option<Vec<Vec2>>,
    pub tangents: Option<Vec<Vec4>>,
    pub indices: Option<Vec<u32>>,
    /// glTF mode (4 TRIANGLES).
    pub mode: u32,
}

/// A node: a mesh, a transform (a matrix or TRS, as JSON arrays) and children.
#[derive(Clone, Default)]
pub struct TestNode {
    pub mesh: Option<usize>,
    pub matrix: Option<[f32; 16]>,
    pub translation: Option<[f32; 3]>,
    pub rotation: Option<[f32; 4]>,
    pub scale: Option<[f32; 3]>,
    pub children: Vec<usize>,
}

/// A whole file: meshes of primitives, nodes, the scene's roots, and extra JSON
/// members (as `"key": value` text) for the tests that need them.
#[derive(Clone, Default)]
pub struct TestGltf {
    pub meshes: Vec<Vec<TestPrim>>,
    pub nodes: Vec<TestNode>,
    pub roots: Vec<usize>,
    /// The first material's normal texture image URI (every primitive uses material 0).
    pub normal_texture_uri: Option<String>,
    pub extra: Vec<String>,
}

fn arr(v: &[f32]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x:?}")).collect();
    format!("[{}]", items.join(","))
}

pub fn encode_base64(b: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in b.chunks(3) {
        let n = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            if k <= c.len() {
                s.push(A[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

impl TestGltf {
    /// One mesh of one primitive on one node at the root.
    pub fn single(p: TestPrim) -> TestGltf {
        TestGltf {
            meshes: vec![vec![p]],
            nodes: vec![TestNode {
                mesh: Some(0),
                ..Default::default()
            }],
            roots: vec![0],
            ..Default::default()
        }
    }

    /// The JSON (its buffer's `uri` member as given, None for a GLB's BIN) and the buffer.
    pub fn json_and_bin(&self, uri: Option<&str>) -> (String, Vec<u8>) {
        let mut bin: Vec<u8> = Vec::new();
        let mut views = Vec::new();
        let mut accessors = Vec::new();
        let mut add =
            |bin: &mut Vec<u8>, data: Vec<u8>, count: usize, ty: &str, comp: u32, target: u32| {
                while !bin.len().is_multiple_of(4) {
                    bin.push(0);
                }
                views.push(format!(
                    r#"{{"buffer":0,"byteOffset":{},"byteLength":{},"target":{target}}}"#,
                    bin.len(),
                    data.len()
                ));
                bin.extend(data);
                accessors.push(format!(
                    r#"{{"bufferView":{},"componentType":{comp},"count":{count},"type":"{ty}"}}"#,
                    views.len() - 1
                ));
                accessors.len() - 1
            };
        let f32s = |v: &mut Vec<u8>, x: &[f32]| x.iter().for_each(|f| v.extend(f.to_le_bytes()));
        let mut meshes = Vec::new();
        for m in &self.meshes {
            let mut prims = Vec::new();
            for p in m {
                let mut attrs = Vec::new();
                let mut d = Vec::new();
                p.positions.iter().for_each(|q| f32s(&mut d, &q.to_array()));
                let a = add(&mut bin, d, p.positions.len(), "VEC3", 5126, 34962);
                attrs.push(format!(r#""POSITION":{a}"#));
                if let Some(n) = &p.normals {
                    let mut d = Vec::new();
                    n.iter().for_each(|q| f32s(&mut d, &q.to_array()));
                    let a = add(&mut bin, d, n.len(), "VEC3", 5126, 34962);
                    attrs.push(format!(r#""NORMAL":{a}"#));
                }
                if let Some(t) = &p.texcoords {
                    let mut d = Vec::new();
                    t.iter().for_each(|q| f32s(&mut d, &q.to_array()));
                    let a = add(&mut bin, d, t.len(), "VEC2", 5126, 34962);
                    attrs.push(format!(r#""TEXCOORD_0":{a}"#));
                }
                if let Some(t) = &p.tangents {
                    let mut d = Vec::new();
                    t.iter().for_each(|q| f32s(&mut d, &q.to_array()));
                    let a = add(&mut bin, d, t.len(), "VEC4", 5126, 34962);
                    attrs.push(format!(r#""TANGENT":{a}"#));
                }
                let mut s = format!(
                    r#"{{"attributes":{{{}}},"mode":{},"material":0"#,
                    attrs.join(","),
                    p.mode
                );
                if let Some(ix) = &p.indices {
                    let d: Vec<u8> = ix.iter().flat_map(|i| i.to_le_bytes()).collect();
                    let a = add(&mut bin, d, ix.len(), "SCALAR", 5125, 34963);
                    write!(s, r#","indices":{a}"#).unwrap();
                }
                s.push('}');
                prims.push(s);
            }
            meshes.push(format!(r#"{{"primitives":[{}]}}"#, prims.join(",")));
        }
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        let nodes: Vec<String> = self
            .nodes
            .iter()
            .map(|n| {
                let mut f = Vec::new();
                if let Some(m) = n.mesh {
                    f.push(format!(r#""mesh":{m}"#));
                }
                if let Some(m) = n.matrix {
                    f.push(format!(r#""matrix":{}"#, arr(&m)));
                }
                if let Some(t) = n.translation {
                    f.push(format!(r#""translation":{}"#, arr(&t)));
                }
                if let Some(r) = n.rotation {
                    f.push(format!(r#""rotation":{}"#, arr(&r)));
                }
                if let Some(s) = n.scale {
                    f.push(format!(r#""scale":{}"#, arr(&s)));
                }
                if !n.children.is_empty() {
                    let c: Vec<String> = n.children.iter().map(|c| c.to_string()).collect();
                    f.push(format!(r#""children":[{}]"#, c.join(",")));
                }
                format!("{{{}}}", f.join(","))
            })
            .collect();
        let roots: Vec<String> = self.roots.iter().map(|c| c.to_string()).collect();
        let buffer = match uri {
            Some(u) => format!(r#"{{"byteLength":{},"uri":"{u}"}}"#, bin.len()),
            None => format!(r#"{{"byteLength":{}}}"#, bin.len()),
        };
        let material = match &self.normal_texture_uri {
            Some(u) => format!(
                r#""materials":[{{"normalTexture":{{"index":0,"scale":0.5}}}}],"textures":[{{"source":0}}],"images":[{{"uri":"{u}"}}]"#
            ),
            None => r#""materials":[{}]"#.to_string(),
        };
        let mut json = format!(
            r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[{}]}}],"nodes":[{}],"meshes":[{}],"accessors":[{}],"bufferViews":[{}],"buffers":[{buffer}],{material}"#,
            roots.join(","),
            nodes.join(","),
            meshes.join(","),
            accessors.join(","),
            views.join(","),
        );
        for e in &self.extra {
            write!(json, ",{e}").unwrap();
        }
        json.push('}');
        (json, bin)
    }

    /// A .gltf with its buffer in a base64 data URI.
    pub fn embedded(&self) -> String {
        let (_, bin) = self.json_and_bin(None);
        let uri = format!(
            "data:application/octet-stream;base64,{}",
            encode_base64(&bin)
        );
        self.json_and_bin(Some(&uri)).0
    }

    /// A .glb.
    pub fn glb(&self) -> Vec<u8> {
        let (json, bin) = self.json_and_bin(None);
        let mut j = json.into_bytes();
        while !j.len().is_multiple_of(4) {
            j.push(b' ');
        }
        let total = 12 + 8 + j.len() + 8 + bin.len();
        let mut out = Vec::with_capacity(total);
        out.extend(b"glTF");
        out.extend(2u32.to_le_bytes());
        out.extend((total as u32).to_le_bytes());
        out.extend((j.len() as u32).to_le_bytes());
        out.extend(b"JSON");
        out.extend(j);
        out.extend((bin.len() as u32).to_le_bytes());
        out.extend(b"BIN\0");
        out.extend(bin);
        out
    }
}

/// The UV sphere's parametrisation: phi = 2 pi s, theta = pi (t - 1/2) (t = 0 the south
/// pole), p = r (cos theta cos phi, cos theta sin phi, sin theta).
pub fn sphere_point(r: f32, s: f32, t: f32) -> Vec3 {
    let (ph, th) = (TAU * s, PI * (t - 0.5));
    r * Vec3::new(th.cos() * ph.cos(), th.cos() * ph.sin(), th.sin())
}

/// A UV sphere of `nu` x `nv` quads (the pole rows one triangle each, so no triangle is
/// degenerate), outward and counter-clockwise, normals exact, texcoords tc(s, t) by
/// `tc` (glTF's usual equirectangular mapping is (s, 1 - t): the image's top row at the
/// north pole), no tangents.
pub fn uv_sphere(nu: usize, nv: usize, r: f32, tc: impl Fn(f32, f32) -> Vec2) -> TestPrim {
    let mut p = TestPrim {
        mode: 4,
        ..Default::default()
    };
    let (mut pos, mut nrm, mut uv, mut ix) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for j in 0..=nv {
        for i in 0..=nu {
            let (s, t) = (i as f32 / nu as f32, j as f32 / nv as f32);
            let q = sphere_point(r, s, t);
            pos.push(q);
            nrm.push(q / r);
            uv.push(tc(s, t));
        }
    }
    let at = |i: usize, j: usize| (j * (nu + 1) + i) as u32;
    for j in 0..nv {
        for i in 0..nu {
            let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            if j > 0 {
                ix.extend([a, b, c]);
            }
            if j + 1 < nv {
                ix.extend([a, c, d]);
            }
        }
    }
    p.positions = pos;
    p.normals = Some(nrm);
    p.texcoords = Some(uv);
    p.indices = Some(ix);
    p
}

/// A bumpy height field over [0, 1]^2: `n` x `n` quads (two triangles each, the
/// diagonal alternating), z = 0.05 sin(7x) cos(5y), facing +z, tc = (x, 1 - y).
pub fn bumpy_grid(n: usize) -> TestPrim {
    let h = |x: f32, y: f32| 0.05 * (7.0 * x).sin() * (5.0 * y).cos();
    let mut p = TestPrim {
        mode: 4,
        ..Default::default()
    };
    let (mut pos, mut uv, mut ix) = (Vec::new(), Vec::new(), Vec::new());
    for j in 0..=n {
        for i in 0..=n {
            let (x, y) = (i as f32 / n as f32, j as f32 / n as f32);
            pos.push(Vec3::new(x, y, h(x, y)));
            uv.push(Vec2::new(x, 1.0 - y));
        }
    }
    let at = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    for j in 0..n {
        for i in 0..n {
            let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            if (i + j) % 2 == 0 {
                ix.extend([a, b, c, a, c, d]);
            } else {
                ix.extend([a, b, d, b, c, d]);
            }
        }
    }
    p.positions = pos;
    p.texcoords = Some(uv);
    p.indices = Some(ix);
    p
}

/// The unit square [0, 1]^2 at z = 0 facing +z: two triangles, normals +z, tc = (x,
/// 1 - y), tangents (1, 0, 0, 1) (B = +y, up the image).
pub fn quad() -> TestPrim {
    TestPrim {
        positions: vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ],
        normals: Some(vec![Vec3::Z; 4]),
        texcoords: Some(vec![
            Vec2::new(0.0, 1.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 0.0),
        ]),
        tangents: Some(vec![Vec4::new(1.0, 0.0, 0.0, 1.0); 4]),
        indices: Some(vec![0, 1, 2, 0, 2, 3]),
        mode: 4,
    }
}

/// A fresh folder for one test's files.
pub fn temp_dir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("ndfscope-mesh-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Loads `g` written as an embedded .gltf in a fresh folder.
pub fn load_embedded(g: &TestGltf, tag: &str) -> crate::Result<super::Mesh> {
    let p = temp_dir(tag).join(format!("{tag}.gltf"));
    std::fs::write(&p, g.embedded()).unwrap();
    super::Mesh::load(&p)
}
