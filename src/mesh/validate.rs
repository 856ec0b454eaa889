//! Topology checks of a mesh: boundary and non-manifold edges, watertightness.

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
    edge_faces(mesh).topology()
}

/// Every undirected edge `(low, high)` of a mesh with the triangles that use it (in
/// increasing order), and each triangle's edges: built by one sort, no map.
#[derive(Clone, Debug, Default)]
pub struct EdgeFaces {
    /// Each edge's corners, low first, in increasing order.
    pub edges: Vec<(u32, u32)>,
    /// Edge `e`'s triangles are `faces[offsets[e]..offsets[e + 1]]`.
    offsets: Vec<u32>,
    faces: Vec<u32>,
    /// Per triangle, the edge of each side `k` (corners `k` and `k + 1`).
    pub triangle_edges: Vec<[u32; 3]>,
}

impl EdgeFaces {
    /// The triangles around edge `e`.
    pub fn faces(&self, e: u32) -> &[u32] {
        &self.faces[self.offsets[e as usize] as usize..self.offsets[e as usize + 1] as usize]
    }

    pub fn len(&self) -> usize {
        self.edges.len()
    }

    pub fn is_empty(&self) -> bool {
        self.edges.is_empty()
    }

    pub fn topology(&self) -> Topology {
        let mut t = Topology {
            edges: self.len(),
            ..Default::default()
        };
        for e in 0..self.len() as u32 {
            match self.faces(e).len() {
                1 => t.boundary_edges += 1,
                2 => {}
                _ => t.non_manifold_edges += 1,
            }
        }
        t
    }
}

/// The edges of `mesh` and the triangles around each.
pub fn edge_faces(mesh: &Mesh) -> EdgeFaces {
    // (edge key, triangle side): sorted, a side's edge is found by its position.
    let mut sides: Vec<(u64, u32)> = Vec::with_capacity(mesh.triangles.len() * 3);
    for (t, tri) in mesh.triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            sides.push(((a.min(b) as u64) << 32 | a.max(b) as u64, 3 * t as u32 + k as u32));
        }
    }
    sides.sort_unstable();
    let mut out = EdgeFaces {
        edges: Vec::with_capacity(sides.len() / 2 + 1),
        offsets: Vec::with_capacity(sides.len() / 2 + 2),
        faces: Vec::with_capacity(sides.len()),
        triangle_edges: vec![[0; 3]; mesh.triangles.len()],
    };
    for (i, &(key, side)) in sides.iter().enumerate() {
        if i == 0 || sides[i - 1].0 != key {
            out.offsets.push(out.faces.len() as u32);
            out.edges.push(((key >> 32) as u32, key as u32));
        }
        out.faces.push(side / 3);
        out.triangle_edges[(side / 3) as usize][(side % 3) as usize] = (out.edges.len() - 1) as u32;
    }
    out.offsets.push(out.faces.len() as u32);
    out
}
