//! `ndfscope render --shape`: the map on a sphere, a cylinder and a torus (MATH.md,
//! "Curved surfaces and geometric specular antialiasing"), end to end: report.json's
//! shape, figures, geometric AA and plain blocks; bad values refused in one line before
//! any work; the plane through the shape's path gives today's figures.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ndfscope-curved-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ndfscope"))
        .args(args)
        .output()
        .unwrap()
}

fn report(out: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap()
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// The plain sphere with every rule: the report has the shape, the split, every rule's
/// figures for every GGX method, the floor and the plain block; the floor's error is at
/// most every rule's on fit (its c is fitted against the same reference), and the
/// images of every combination are written.
#[test]
fn a_sphere_with_every_rule_reports_every_combination() {
    let out = tmp("sphere");
    let o = run(&[
        "render",
        "--map",
        "builtin:flat@64x64",
        "--shape",
        "sphere",
        "--size",
        "96x64",
        "--distance",
        "4",
        "--lobe",
        "ggx",
        "--roughness",
        "0.2",
        "--methods",
        "linear,fit,hdrp",
        "--geometric-aa",
        "all",
        "--spp",
        "32",
        "--footprint-spp",
        "16",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r = report(&out);
    assert_eq!(r["shape"]["id"], "sphere");
    assert_eq!(num(&r["shape"]["tiles_v"]), 2.0, "n_u / 2 on the sphere");
    let f = &r["figures"];
    assert!(num(&f["pixels"]) > 500.0, "{}", f["pixels"]);
    assert!(num(&f["edge_pixels"]["miss"]) > 0.0);
    assert!(num(&f["geometric"]) > 0.0);
    let rules = r["geometric_aa_rules"].as_array().unwrap();
    assert_eq!(rules.len(), 7);
    for m in ["linear", "fit", "hdrp"] {
        let g = f["methods"][m]["geometric_aa"].as_object().unwrap();
        assert_eq!(g.len(), 8, "{m}: none and seven rules");
        for (id, v) in g {
            assert!(num(&v["rel_rmse"]).is_finite(), "{m} {id}");
            assert!(num(&v["rel_rmse_ndf"]).is_finite(), "{m} {id}");
            if id != "none" {
                assert!(out.join(format!("geometric_aa/{m}+{id}.png")).exists());
            }
        }
    }
    let floor = num(&f["floor"]["rel_rmse"]);
    for (id, v) in f["methods"]["fit"]["geometric_aa"].as_object().unwrap() {
        assert!(
            floor <= num(&v["rel_rmse"]) + 1e-9,
            "{id}: {v} below the floor {floor}"
        );
    }
    // The map is flat: the plain block is the same view's, its figures the same.
    assert_eq!(r["plain"]["geometric"], f["geometric"]);
}

/// Bad shapes, rules and combinations are refused in one line, before any work (no
/// output folder is made).
#[test]
fn bad_values_are_refused_before_any_work() {
    for (args, want) in [
        (vec!["--shape", "cone"], "unknown shape 'cone'"),
        (
            vec!["--shape", "sphere", "--geometric-aa", "gsaa-nope"],
            "unknown geometric AA rule",
        ),
        (vec!["--shape", "torus", "--tube", "2"], "tube < radius"),
        (
            vec!["--shape", "sphere", "--shadows"],
            "does not take --shadows",
        ),
        (
            vec!["--shape", "sphere", "--geometric-aa", "all"],
            "use --lobe ggx",
        ),
        (vec!["--geometric-aa", "all"], "--shape"),
    ] {
        let out =
            std::env::temp_dir().join(format!("ndfscope-curved-never-{}", std::process::id()));
        let mut all = vec!["render", "--map", "builtin:flat@16x16", "--size", "16x8"];
        all.extend(args.iter().copied());
        all.extend(["--out", out.to_str().unwrap()]);
        let o = run(&all);
        assert!(!o.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(want), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?} made its output folder");
    }
}

/// `--shape plane` goes through the shapes' code and gives today's figures: the same
/// reference and images, so the same debiased errors.
#[test]
fn the_plane_through_the_shapes_path_is_todays_render() {
    let common = [
        "render",
        "--map",
        "builtin:bumps@64x64",
        "--size",
        "48x32",
        "--elevation",
        "25",
        "--lobe",
        "ggx",
        "--roughness",
        "0.3",
        "--methods",
        "linear,vmf",
        "--spp",
        "16",
    ];
    let (a, b) = (tmp("today"), tmp("plane"));
    let mut x: Vec<&str> = common.to_vec();
    x.extend(["--out", a.to_str().unwrap()]);
    let mut y: Vec<&str> = common.to_vec();
    y.extend(["--shape", "plane", "--out", b.to_str().unwrap()]);
    for args in [&x, &y] {
        let o = run(args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let (ra, rb) = (report(&a), report(&b));
    for m in ["linear", "vmf"] {
        for k in ["rel_rmse", "rel_rmse_ndf", "rmse"] {
            let (p, q) = (num(&ra["methods"][m][k]), num(&rb["methods"][m][k]));
            assert!(
                (p - q).abs() <= 1e-9 * p.abs().max(1.0),
                "{m} {k}: {p} today, {q} here"
            );
        }
    }
}

/// A glTF file of a UV sphere (radius 2 about (3, 0, 1), its poles on glTF's up axis
/// +Y, `nu` x `nv` quads, normals, texcoords (2 s, 1 - t)) in `dir`, its material's normal texture `texture` (a URI
/// beside it) if given, its buffer embedded as base64.
fn write_sphere_gltf(dir: &Path, name: &str, texture: Option<&str>) -> PathBuf {
    let (nu, nv) = (24usize, 12usize);
    let (mut pos, mut nrm, mut uv, mut ix) = (vec![], vec![], vec![], vec![]);
    for j in 0..=nv {
        for i in 0..=nu {
            let (s, t) = (i as f32 / nu as f32, j as f32 / nv as f32);
            let (ph, th) = (std::f32::consts::TAU * s, std::f32::consts::PI * (t - 0.5));
            // glTF's axes (+Y up): ndfscope's (cos th cos ph, cos th sin ph, sin th)
            // once the loader turns +Y up to +Z.
            let n = [th.cos() * ph.cos(), th.sin(), -th.cos() * ph.sin()];
            pos.extend([3.0 + 2.0 * n[0], 2.0 * n[1], 1.0 + 2.0 * n[2]]);
            nrm.extend(n);
            uv.extend([2.0 * s, 1.0 - t]);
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
    let mut bin: Vec<u8> = Vec::new();
    for v in pos.iter().chain(&nrm).chain(&uv) {
        bin.extend(v.to_le_bytes());
    }
    for i in &ix {
        bin.extend(i.to_le_bytes());
    }
    let nv3 = pos.len() / 3;
    let (lp, ln, lu) = (pos.len() * 4, nrm.len() * 4, uv.len() * 4);
    let (lo, hi) = ([1.0f32, -2.0, -1.0], [5.0f32, 2.0, 3.0]);
    let material = match texture {
        Some(uri) => format!(
            r#","materials":[{{"normalTexture":{{"index":0}}}}],"textures":[{{"source":0}}],"images":[{{"uri":"{uri}"}}]"#
        ),
        None => String::new(),
    };
    let json = format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0,"NORMAL":1,"TEXCOORD_0":2}},"indices":3{mat}}}]}}],
"buffers":[{{"byteLength":{len},"uri":"data:application/octet-stream;base64,{b64}"}}],
"bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":{lp}}},{{"buffer":0,"byteOffset":{lp},"byteLength":{ln}}},{{"buffer":0,"byteOffset":{o2},"byteLength":{lu}}},{{"buffer":0,"byteOffset":{o3},"byteLength":{li}}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":{nv3},"type":"VEC3","min":{lo:?},"max":{hi:?}}},{{"bufferView":1,"componentType":5126,"count":{nv3},"type":"VEC3"}},{{"bufferView":2,"componentType":5126,"count":{nv3},"type":"VEC2"}},{{"bufferView":3,"componentType":5125,"count":{ni},"type":"SCALAR"}}]{material}}}"#,
        mat = if texture.is_some() {
            r#","material":0"#
        } else {
            ""
        },
        len = bin.len(),
        b64 = base64(&bin),
        o2 = lp + ln,
        o3 = lp + ln + lu,
        li = ix.len() * 4,
        ni = ix.len(),
    );
    let p = dir.join(name);
    std::fs::write(&p, json).unwrap();
    p
}

fn base64(b: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in b.chunks(3) {
        let n = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            s.push(if k <= c.len() {
                A[(n >> (18 - 6 * k) & 63) as usize] as char
            } else {
                '='
            });
        }
    }
    s
}

/// A 32 x 32 normal map of ripples along x (an OpenGL-convention PNG).
fn write_ripples(path: &Path) {
    let img = image::RgbImage::from_fn(32, 32, |x, _| {
        let sx = 0.5 * (x as f32 * std::f32::consts::TAU / 8.0).sin();
        let n = [sx, 0.0, 1.0];
        let l = (n[0] * n[0] + 1.0f32).sqrt();
        image::Rgb(n.map(|c| ((c / l * 0.5 + 0.5) * 255.0).round() as u8))
    });
    img.save(path).unwrap();
}

/// `render --mesh` with no --map: the mesh's own normal texture is the map; the mesh
/// is centred and scaled (its box's centre (3, 0, 1) and radius 2 reported), every
/// method's figures are there with pixels counted, and with --map the map given is used
/// instead; with --geometric-aa every rule reports on the mesh as on a shape.
#[test]
fn a_mesh_renders_with_its_own_normal_texture_or_the_map_given() {
    let out = tmp("mesh");
    let src = tmp("mesh-src");
    write_ripples(&src.join("ripples.png"));
    let gltf = write_sphere_gltf(&src, "ball.gltf", Some("ripples.png"));
    let common = [
        "render",
        "--mesh",
        gltf.to_str().unwrap(),
        "--size",
        "64x48",
        "--distance",
        "4",
        "--lobe",
        "ggx",
        "--roughness",
        "0.3",
        "--methods",
        "linear,fit",
        "--spp",
        "16",
        "--footprint-spp",
        "8",
    ];
    let mut a: Vec<&str> = common.to_vec();
    a.extend(["--out", out.to_str().unwrap()]);
    let o = run(&a);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r = report(&out);
    assert_eq!(r["shape"]["id"], "mesh");
    let m = &r["shape"]["mesh"];
    assert_eq!(num(&m["triangles"]) as usize, 24 * 12 * 2 - 2 * 24);
    let c: Vec<f64> = m["centre"].as_array().unwrap().iter().map(num).collect();
    assert!(
        (c[0] - 3.0).abs() < 1e-4 && c[1].abs() < 1e-4 && (c[2] - 1.0).abs() < 1e-4,
        "{c:?}"
    );
    assert!((num(&m["scale"]) - 0.5).abs() < 1e-5, "{m}");
    assert!(
        m["normal_texture"]
            .as_str()
            .unwrap()
            .ends_with("ripples.png"),
        "{m}"
    );
    assert!(
        r["map"]["source"]
            .as_str()
            .unwrap()
            .ends_with("ripples.png"),
        "{}",
        r["map"]
    );
    assert!(
        r["shape"]["radius"].is_null(),
        "a mesh has no radius: {}",
        r["shape"]
    );
    let counted = num(&r["figures"]["pixels"]);
    assert!(num(&r["figures"]["geometric"]) > 0.0, "the mesh is curved");
    assert!(counted > 400.0, "{}", r["figures"]);
    for id in ["linear", "fit"] {
        let e = num(&r["methods"][id]["rel_rmse"]);
        assert!(e.is_finite() && e > 0.0 && e < 1.0, "{id}: {e}");
    }
    assert!(out.join("supersampled.png").exists() || out.join("supersampled.exr").exists());
    // The map given wins, and the rules report on the mesh.
    let out2 = tmp("mesh-map");
    let mut b: Vec<&str> = common.to_vec();
    b.extend([
        "--map",
        "builtin:bumps@64x64",
        "--geometric-aa",
        "gsaa-filament,gsaa-unreal",
    ]);
    b.extend(["--out", out2.to_str().unwrap()]);
    let o = run(&b);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r = report(&out2);
    assert_eq!(r["map"]["source"], "builtin:bumps");
    let g = r["figures"]["methods"]["fit"]["geometric_aa"]
        .as_object()
        .unwrap_or_else(|| panic!("{}", r["figures"]["methods"]["fit"]));
    assert_eq!(g.len(), 3, "none and two rules: {g:?}");
    assert!(g.values().all(|v| num(&v["rel_rmse"]).is_finite()));
    assert!(r["plain"].is_object());
}

/// Bad meshes are refused in one line naming the file, before any output is made: not
/// glTF, a truncated file, no normal texture and no --map, --mesh with --shape.
#[test]
fn bad_meshes_are_refused_naming_the_file() {
    let src = tmp("mesh-bad");
    let good = write_sphere_gltf(&src, "plain.gltf", None);
    let text = std::fs::read_to_string(&good).unwrap();
    let cut = src.join("cut.gltf");
    std::fs::write(&cut, &text[..text.len() / 2]).unwrap();
    let junk = src.join("junk.glb");
    std::fs::write(&junk, b"glTF\x02\x00\x00\x00nonsense").unwrap();
    let out =
        std::env::temp_dir().join(format!("ndfscope-curved-never-mesh-{}", std::process::id()));
    for (args, want) in [
        (
            vec![
                "--mesh",
                cut.to_str().unwrap(),
                "--map",
                "builtin:flat@16x16",
            ],
            "cut.gltf",
        ),
        (
            vec![
                "--mesh",
                junk.to_str().unwrap(),
                "--map",
                "builtin:flat@16x16",
            ],
            "junk.glb",
        ),
        (vec!["--mesh", good.to_str().unwrap()], "no normal texture"),
        (
            vec![
                "--mesh",
                good.to_str().unwrap(),
                "--shape",
                "sphere",
                "--map",
                "builtin:flat@16x16",
            ],
            "cannot be used with",
        ),
        (
            vec![
                "--mesh",
                src.join("absent.glb").to_str().unwrap(),
                "--map",
                "builtin:flat@16x16",
            ],
            "absent.glb",
        ),
        (vec![], "--map is needed"),
        (
            vec![
                "--mesh",
                good.to_str().unwrap(),
                "--map",
                "builtin:flat@16x16",
                "--renderer",
                "gpu",
            ],
            "--mesh does not take --renderer gpu",
        ),
    ] {
        let mut all = vec!["render", "--size", "16x8"];
        all.extend(args.iter().copied());
        all.extend(["--out", out.to_str().unwrap()]);
        let o = run(&all);
        assert!(!o.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(want), "{args:?}: {err}");
        assert!(err.trim().lines().count() <= 5, "{args:?}: {err}");
        assert!(!out.exists(), "{args:?} made its output folder");
    }
}
