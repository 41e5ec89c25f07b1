//! MikkTSpace tangents for a primitive without TANGENT (bevy_mikktspace, byte for byte
//! the reference implementation), on glTF's top-left texcoords turned to MikkTSpace's
//! bottom-left ones: (tc.x, 1 - tc.y). Then T follows dp/d(tc.x) and B = w cross(N, T)
//! follows -dp/d(tc.y), up the image (the module's notes say why).
//!
//! MikkTSpace gives a tangent per corner; corners of one vertex usually agree, but at a
//! texcoord mirror or a sharp change they do not: the vertex is then split, one copy per
//! distinct tangent, so that every corner keeps its own.

use std::collections::HashMap;

use glam::{Vec2, Vec3, Vec4};

/// One primitive in its own space, corners counter-clockwise.
pub(super) struct Prim {
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    pub texcoords: Vec<Vec2>,
    pub tangents: Vec<Vec4>,
    pub tris: Vec<[u32; 3]>,
}

struct Geometry<'a> {
    p: &'a Prim,
    /// Per corner (3 per triangle), None until MikkTSpace sets it.
    out: Vec<Option<Vec4>>,
}

impl bevy_mikktspace::Geometry for Geometry<'_> {
    fn num_faces(&self) -> usize {
        self.p.tris.len()
    }
    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }
    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.p.positions[self.p.tris[face][vert] as usize].to_array()
    }
    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        self.p.normals[self.p.tris[face][vert] as usize].to_array()
    }
    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        let t = self.p.texcoords[self.p.tris[face][vert] as usize];
        [t.x, 1.0 - t.y]
    }
    fn set_tangent(
        &mut self,
        tangent_space: Option<bevy_mikktspace::TangentSpace>,
        face: usize,
        vert: usize,
    ) {
        self.out[face * 3 + vert] = tangent_space.map(|t| Vec4::from_array(t.tangent_encoded()));
    }
}

/// Sets `p.tangents` by MikkTSpace, splitting vertices whose corners differ. A corner
/// MikkTSpace leaves without a tangent (a degenerate triangle with no neighbour) gets a
/// zero tangent, w = +1: [`super::Mesh::surface_at`] falls back to dp/du made orthogonal
/// to N there.
pub(super) fn generate(p: &mut Prim) {
    let mut g = Geometry {
        p,
        out: vec![None; p.tris.len() * 3],
    };
    // Its error type has no values.
    let _ = bevy_mikktspace::generate_tangents(&mut g);
    let out = g.out;
    let mut tangents = vec![None::<Vec4>; p.positions.len()];
    let mut split: HashMap<(u32, [u32; 4]), u32> = HashMap::new();
    for (f, tri) in p.tris.iter_mut().enumerate() {
        for (k, corner) in tri.iter_mut().enumerate() {
            let t = out[f * 3 + k].unwrap_or(Vec4::new(0.0, 0.0, 0.0, 1.0));
            let v = *corner as usize;
            match tangents[v] {
                None => tangents[v] = Some(t),
                Some(t0) if t0 == t => {}
                Some(_) => {
                    let key = (*corner, t.to_array().map(f32::to_bits));
                    let new = *split.entry(key).or_insert_with(|| {
                        p.positions.push(p.positions[v]);
                        p.normals.push(p.normals[v]);
                        p.texcoords.push(p.texcoords[v]);
                        tangents.push(Some(t));
                        (p.positions.len() - 1) as u32
                    });
                    *corner = new;
                }
            }
        }
    }
    p.tangents = tangents
        .into_iter()
        .map(|t| t.unwrap_or(Vec4::new(0.0, 0.0, 0.0, 1.0)))
        .collect();
}
