//! Reading glTF 2.0: the JSON and GLB container by the `gltf` crate, checked by its
//! validation (every index the JSON holds names an existing object), the buffers and
//! accessors by buffers.rs, then the scene's nodes, the primitives' attributes, flat
//! normals and MikkTSpace tangents where they are missing, and the node transforms.

use std::collections::HashMap;
use std::path::Path;

use glam::{Mat3, Mat4, Vec2, Vec3, Vec4};

use super::buffers::{Buffers, MAX_FILE_BYTES, read_floats, read_indices, uri_bytes, uri_path};
use super::tangents::{self, Prim};
use super::{MaterialNormal, TextureSource, bad};
use crate::{Error, Result};

/// The most triangles a mesh may have (over every node's instance of every primitive).
pub const MAX_TRIANGLES: usize = 4_000_000;
/// The most vertices in all.
const MAX_VERTICES: usize = 4 * MAX_TRIANGLES;
/// The most nodes visited (instances included) and the deepest node hierarchy.
const MAX_NODE_VISITS: usize = 1 << 20;
const MAX_DEPTH: usize = 1024;
/// The required extensions this loader honours (the rest refuse the file): quantized
/// attributes, and material extensions, which do not touch geometry. Not
/// KHR_texture_transform: required, it would move the normal texture's texcoords,
/// which the loader does not apply.
const SUPPORTED_REQUIRED: &[&str] = &[
    "KHR_mesh_quantization",
    "KHR_materials_emissive_strength",
    "KHR_materials_ior",
    "KHR_materials_specular",
    "KHR_materials_transmission",
    "KHR_materials_unlit",
    "KHR_materials_volume",
    "KHR_materials_clearcoat",
    "KHR_materials_sheen",
    "KHR_materials_iridescence",
    "KHR_materials_anisotropy",
    "KHR_materials_dispersion",
];

/// What the loader hands to [`super::Mesh`].
pub(super) struct Loaded {
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    pub tangents: Vec<Vec4>,
    pub texcoords: Vec<Vec2>,
    pub tris: Vec<[u32; 3]>,
    pub normal_texture: Option<MaterialNormal>,
    pub notes: Vec<String>,
}

/// A primitive read in its own space, normals and tangents completed.
fn read_primitive(
    bufs: &mut Buffers,
    prim: &gltf::Primitive,
    what: &str,
    notes: &mut Vec<String>,
) -> Result<Prim> {
    let path = bufs.path;
    let get = |s: gltf::Semantic| prim.get(&s);
    let pos_acc =
        get(gltf::Semantic::Positions).ok_or_else(|| bad(path, format!("{what}: no POSITION")))?;
    let Some(tc_acc) = get(gltf::Semantic::TexCoords(0)) else {
        return Err(bad(
            path,
            format!("{what}: no TEXCOORD_0: needs TEXCOORD_0 for a normal map"),
        ));
    };
    let v3 = |v: [f32; 4]| Vec3::new(v[0], v[1], v[2]);
    let positions: Vec<Vec3> = read_floats(bufs, &pos_acc, 3, &format!("{what} POSITION"))?
        .into_iter()
        .map(v3)
        .collect();
    let n = positions.len();
    let texcoords: Vec<Vec2> = read_floats(bufs, &tc_acc, 2, &format!("{what} TEXCOORD_0"))?
        .into_iter()
        .map(|v| Vec2::new(v[0], v[1]))
        .collect();
    let count_check = |len: usize, name: &str| {
        if len != n {
            Err(bad(
                path,
                format!("{what}: {name} has {len} elements, POSITION {n}"),
            ))
        } else {
            Ok(())
        }
    };
    count_check(texcoords.len(), "TEXCOORD_0")?;
    let tris = read_indices(bufs, prim, n, what)?;
    if tris.len() > MAX_TRIANGLES {
        return Err(too_many(path, tris.len()));
    }
    let mut p = Prim {
        positions,
        normals: Vec::new(),
        texcoords,
        tangents: Vec::new(),
        tris,
    };
    match get(gltf::Semantic::Normals) {
        Some(na) => {
            let normals = read_floats(bufs, &na, 3, &format!("{what} NORMAL"))?;
            count_check(normals.len(), "NORMAL")?;
            p.normals = normals
                .into_iter()
                .map(|v| v3(v).normalize_or_zero())
                .collect();
            if let Some(ta) = get(gltf::Semantic::Tangents) {
                let t = read_floats(bufs, &ta, 4, &format!("{what} TANGENT"))?;
                count_check(t.len(), "TANGENT")?;
                p.tangents = t
                    .into_iter()
                    .map(|v| {
                        let w = if v[3] < 0.0 { -1.0 } else { 1.0 };
                        v3(v).normalize_or_zero().extend(w)
                    })
                    .collect();
            } else {
                notes.push(format!("{what}: no TANGENT: MikkTSpace tangents"));
                tangents::generate(&mut p);
            }
        }
        None => {
            // Flat normals: every corner its own vertex with its triangle's normal.
            let mut q = Prim {
                positions: Vec::with_capacity(p.tris.len() * 3),
                normals: Vec::with_capacity(p.tris.len() * 3),
                texcoords: Vec::with_capacity(p.tris.len() * 3),
                tangents: Vec::new(),
                tris: Vec::with_capacity(p.tris.len()),
            };
            for t in &p.tris {
                let c = t.map(|i| p.positions[i as usize]);
                let nf = (c[1] - c[0]).cross(c[2] - c[0]).normalize_or_zero();
                let base = q.positions.len() as u32;
                for &i in t {
                    q.positions.push(p.positions[i as usize]);
                    q.normals.push(nf);
                    q.texcoords.push(p.texcoords[i as usize]);
                }
                q.tris.push([base, base + 1, base + 2]);
            }
            let ignored = if get(gltf::Semantic::Tangents).is_some() {
                " (its TANGENT ignored, as glTF asks)"
            } else {
                ""
            };
            notes.push(format!(
                "{what}: no NORMAL: flat normals{ignored}, MikkTSpace tangents"
            ));
            p = q;
            tangents::generate(&mut p);
        }
    }
    if prim.morph_targets().next().is_some() {
        notes.push(format!("{what}: morph targets not applied"));
    }
    Ok(p)
}

fn too_many(path: &Path, n: usize) -> Error {
    bad(
        path,
        format!("over {MAX_TRIANGLES} triangles ({n} so far), the limit"),
    )
}

/// The material normal texture of a primitive.
fn material_normal(
    doc: &gltf::Document,
    bufs: &mut Buffers,
    prim: &gltf::Primitive,
    notes: &mut Vec<String>,
) -> Option<MaterialNormal> {
    let nt = prim.material().normal_texture()?;
    let image = nt.texture().source();
    let what = format!("normal texture (image {})", image.index());
    // The crate's Image::source unwraps the URI where there is no buffer view, and the
    // MIME type where there is one: both checked first.
    let json = &doc.as_json().images[image.index()];
    if json.buffer_view.is_none() && json.uri.is_none() {
        notes.push(format!("{what}: neither a URI nor a buffer view: not used"));
        return None;
    }
    if json.buffer_view.is_some() && json.mime_type.is_none() {
        notes.push(format!(
            "{what}: a buffer view without a MIME type: not used"
        ));
        return None;
    }
    let source = match image.source() {
        gltf::image::Source::Uri { uri, mime_type } => {
            if uri.starts_with("data:") {
                match uri_bytes(bufs.path, uri, &what) {
                    Ok((m, bytes)) => TextureSource::Embedded {
                        mime_type: m.or(mime_type.map(str::to_string)),
                        bytes,
                    },
                    Err(e) => {
                        notes.push(format!("{what}: not read: {e}"));
                        return None;
                    }
                }
            } else {
                match uri_path(bufs.path, uri, &what) {
                    Ok(p) => TextureSource::File(p),
                    Err(e) => {
                        notes.push(format!("{what}: not used: {e}"));
                        return None;
                    }
                }
            }
        }
        gltf::image::Source::View { view, mime_type } => match bufs.view(&view) {
            Ok(b) => TextureSource::Embedded {
                mime_type: Some(mime_type.to_string()),
                bytes: b.to_vec(),
            },
            Err(e) => {
                notes.push(format!("{what}: not read: {e}"));
                return None;
            }
        },
    };
    if nt.tex_coord() != 0 {
        notes.push(format!(
            "{what}: reads TEXCOORD_{}, but only TEXCOORD_0 is loaded",
            nt.tex_coord()
        ));
    }
    Some(MaterialNormal {
        source,
        scale: nt.scale(),
        tex_coord: nt.tex_coord(),
    })
}

/// glTF's own checks (every index names an object, enums hold known values, required
/// members are there), which the wrapper the loader walks relies on, less two: the
/// POSITION accessor's min and max, which many exporters leave out and nothing here
/// reads, and the required extensions, checked against [`SUPPORTED_REQUIRED`] instead.
fn validate(path: &Path, doc: &gltf::Document) -> Result<()> {
    use gltf::json::validation::{Error as V, Validate};
    let root = doc.as_json();
    // The crate's check of POSITION's min and max indexes the accessors with POSITION's
    // index before that index is checked (a panic on an out-of-range one): checked first.
    for (i, m) in root.meshes.iter().enumerate() {
        for (j, p) in m.primitives.iter().enumerate() {
            for a in p.attributes.values() {
                if a.value() >= root.accessors.len() {
                    return Err(bad(
                        path,
                        format!(
                            "not a valid glTF 2.0 file: meshes[{i}].primitives[{j}].attributes name accessor {}, of {}",
                            a.value(),
                            root.accessors.len()
                        ),
                    ));
                }
            }
        }
    }
    let mut errors = Vec::new();
    root.validate(root, gltf::json::Path::new, &mut |p, e| {
        let p = p().to_string();
        let ignored = (e == V::Missing && (p.ends_with(".min") || p.ends_with(".max")))
            || p.starts_with("extensionsRequired");
        if !ignored {
            errors.push(format!("{p}: {e}"));
        }
    });
    if errors.is_empty() {
        return Ok(());
    }
    let n = errors.len();
    errors.truncate(5);
    let more = if n > 5 {
        format!(" and {} more", n - 5)
    } else {
        String::new()
    };
    Err(bad(
        path,
        format!("not a valid glTF 2.0 file: {}{more}", errors.join("; ")),
    ))
}

/// Parses and places everything (see the module's notes).
pub(super) fn read_gltf(path: &Path, bytes: &[u8]) -> Result<Loaded> {
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(bad(
            path,
            format!("{} bytes, over the limit of {MAX_FILE_BYTES}", bytes.len()),
        ));
    }
    // The crate subtracts the header's 12 bytes from the length it declares unchecked
    // (an overflow, a panic where overflow checks are on): checked first.
    if bytes.starts_with(b"glTF") {
        let declared = bytes
            .get(8..12)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]));
        if declared.is_none_or(|n| n < 12) {
            return Err(bad(
                path,
                format!(
                    "not a valid GLB file: its header declares {declared:?} bytes in all, under its own 12"
                ),
            ));
        }
    }
    let gltf::Gltf { document, blob } = gltf::Gltf::from_slice_without_validation(bytes)
        .map_err(|e| bad(path, format!("not a valid glTF 2.0 file: {e}")))?;
    validate(path, &document)?;
    let doc = &document;
    for ext in doc.extensions_required() {
        if !SUPPORTED_REQUIRED.contains(&ext) {
            return Err(bad(
                path,
                format!("requires the extension {ext}, which is not supported"),
            ));
        }
    }
    let mut bufs = Buffers {
        path,
        blob,
        data: vec![None; doc.buffers().len()],
        total: 0,
    };
    let mut notes = Vec::new();

    // Root nodes: the default scene's, else the first scene's, else every node that is
    // no node's child.
    let roots: Vec<gltf::Node> = match doc.default_scene().or_else(|| doc.scenes().next()) {
        Some(s) => s.nodes().collect(),
        None => {
            let mut child = vec![false; doc.nodes().len()];
            for n in doc.nodes() {
                for c in n.children() {
                    child[c.index()] = true;
                }
            }
            doc.nodes().filter(|n| !child[n.index()]).collect()
        }
    };

    let mut out = Loaded {
        positions: Vec::new(),
        normals: Vec::new(),
        tangents: Vec::new(),
        texcoords: Vec::new(),
        tris: Vec::new(),
        normal_texture: None,
        notes: Vec::new(),
    };
    // The nodes that place a mesh, with their world matrices.
    let mut instances: Vec<(gltf::Node, Mat4)> = Vec::new();
    let mut visits = 0usize;
    let mut stack: Vec<(gltf::Node, Mat4, usize)> = roots
        .into_iter()
        .rev()
        .map(|n| (n, Mat4::IDENTITY, 0))
        .collect();
    while let Some((node, parent, depth)) = stack.pop() {
        visits += 1;
        if visits > MAX_NODE_VISITS || depth > MAX_DEPTH {
            return Err(bad(
                path,
                format!(
                    "its node hierarchy is over {MAX_DEPTH} deep or over {MAX_NODE_VISITS} node visits (a cycle?)"
                ),
            ));
        }
        let m = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        for c in node.children().collect::<Vec<_>>().into_iter().rev() {
            stack.push((c, m, depth + 1));
        }
        if node.mesh().is_some() {
            instances.push((node, m));
        }
    }
    // The triangle count from the accessors' counts, before anything is read.
    let claimed: u64 = instances
        .iter()
        .filter_map(|(n, _)| n.mesh())
        .flat_map(|m| m.primitives().collect::<Vec<_>>())
        .filter(|p| p.mode() == gltf::mesh::Mode::Triangles)
        .map(|p| {
            let count = p
                .indices()
                .or_else(|| p.get(&gltf::Semantic::Positions))
                .map_or(0, |a| a.count());
            count as u64 / 3
        })
        .sum();
    if claimed > MAX_TRIANGLES as u64 {
        return Err(bad(
            path,
            format!("{claimed} triangles, over the limit of {MAX_TRIANGLES}"),
        ));
    }

    let mut first_prim = true;
    // Each primitive read once, whatever the number of nodes that place it.
    let mut cache: HashMap<(usize, usize), Option<Prim>> = HashMap::new();
    for (node, m) in instances {
        let Some(mesh) = node.mesh() else { continue };
        if node.skin().is_some() {
            notes.push(format!(
                "node {}: its skin is not applied (rest pose)",
                node.index()
            ));
        }
        let m3 = Mat3::from_mat4(m);
        let det = m3.determinant();
        if !m.is_finite() || !det.is_finite() || det == 0.0 {
            notes.push(format!(
                "node {}: a singular or non-finite transform (det {det}): its mesh {} skipped",
                node.index(),
                mesh.index()
            ));
            continue;
        }
        let normal_m = m3.inverse().transpose();
        let mirror = det < 0.0;
        for prim in mesh.primitives() {
            let what = format!("mesh {} primitive {}", mesh.index(), prim.index());
            let key = (mesh.index(), prim.index());
            if let std::collections::hash_map::Entry::Vacant(slot) = cache.entry(key) {
                let p = if prim.mode() != gltf::mesh::Mode::Triangles {
                    notes.push(format!(
                        "{what}: mode {:?}, not TRIANGLES: skipped",
                        prim.mode()
                    ));
                    None
                } else {
                    Some(read_primitive(&mut bufs, &prim, &what, &mut notes)?)
                };
                slot.insert(p);
            }
            let Some(p) = cache.get(&key).and_then(|p| p.as_ref()) else {
                continue;
            };
            if first_prim {
                first_prim = false;
                out.normal_texture = material_normal(doc, &mut bufs, &prim, &mut notes);
            }
            let total = out.tris.len() + p.tris.len();
            if total > MAX_TRIANGLES {
                return Err(too_many(path, total));
            }
            if out.positions.len() + p.positions.len() > MAX_VERTICES {
                return Err(bad(
                    path,
                    format!("over {MAX_VERTICES} vertices, the limit"),
                ));
            }
            let base = out.positions.len() as u32;
            for i in 0..p.positions.len() {
                let pw = m.transform_point3(p.positions[i]);
                if !pw.is_finite() {
                    return Err(bad(
                        path,
                        format!(
                            "{what}: a position is not finite once placed by node {}",
                            node.index()
                        ),
                    ));
                }
                out.positions.push(pw);
                out.normals
                    .push((normal_m * p.normals[i]).normalize_or_zero());
                let t = p.tangents[i];
                let w = if mirror { -t.w } else { t.w };
                out.tangents
                    .push((m3 * t.truncate()).normalize_or_zero().extend(w));
                out.texcoords.push(p.texcoords[i]);
            }
            out.tris.extend(p.tris.iter().map(|t| {
                let t = t.map(|i| i + base);
                if mirror { [t[0], t[2], t[1]] } else { t }
            }));
        }
    }
    if out.tris.is_empty() {
        let why = if notes.is_empty() {
            String::new()
        } else {
            format!(" ({})", notes.join("; "))
        };
        return Err(bad(path, format!("no triangles to show{why}")));
    }
    out.notes = notes;
    Ok(out)
}
