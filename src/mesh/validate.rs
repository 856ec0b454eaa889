//! Topology checks of a mesh: boundary and non-manifold edges, watertightness.

use std::collections::HashMap;

use super::Mesh;

/// Edge topology: how many edges have one face (boundary) or more than two (non-manifold).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct Topology {
    pub edges: usize,
    pub boundary_edges: usize,
    pub non_manifold_edges: usize,
}

impl Topology {
    pub fn watertight(&self) -> bool {
        self.boundary_edges == 0 && self.non_manifold_edges == 0
    }
}

/// Counts the faces around every undirected edge.
pub fn topology(mesh: &Mesh) -> Topology {
    let faces = edge_faces(mesh);
    let mut t = Topology {
        edges: faces.len(),
        ..Default::default()
    };
    for count in faces.values() {
        match count.len() {
            1 => t.boundary_edges += 1,
            2 => {}
            _ => t.non_manifold_edges += 1,
        }
    }
    t
}

/// Every undirected edge `(low, high)` with the triangles that use it.
pub fn edge_faces(mesh: &Mesh) -> HashMap<(u32, u32), Vec<u32>> {
    let mut map: HashMap<(u32, u32), Vec<u32>> = HashMap::with_capacity(mesh.triangles.len() * 3 / 2);
    for (t, tri) in mesh.triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            map.entry((a.min(b), a.max(b))).or_default().push(t as u32);
        }
    }
    map
}
