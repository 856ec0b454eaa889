//! Turning what a loader read into a clean [`Mesh`]: units applied, coordinates and
//! indices checked, duplicate vertices merged, zero-area triangles dropped.

use std::collections::HashMap;

use glam::Vec3;

use super::load::{LoadOptions, RawMesh};
use super::{Mesh, MeshErrorKind};

/// A triangle counts as degenerate when its doubled area is below this fraction of the
/// square of its longest edge (a sine of the largest angle below 1e-9): zero area to
/// the precision of f32 coordinates, and no usable normal.
pub const DEGENERATE_RELATIVE_AREA: f64 = 1e-9;

pub(crate) struct Finished {
    pub mesh: Mesh,
    pub degenerate_removed: usize,
    pub duplicates_merged: usize,
}

pub(crate) fn finish(raw: RawMesh, factor: f64) -> Result<Finished, MeshErrorKind> {
    if raw.triangles.is_empty() {
        return Err(MeshErrorKind::NoTriangles);
    }
    let mut positions = Vec::with_capacity(raw.positions.len());
    for (vertex, p) in raw.positions.iter().enumerate() {
        if let Some(&value) = p.to_array().iter().find(|v| !v.is_finite()) {
            return Err(MeshErrorKind::NonFinite { vertex, value });
        }
        let q = (p.as_dvec3() * factor).as_vec3();
        if let Some(&value) = q.to_array().iter().find(|v| !v.is_finite()) {
            return Err(MeshErrorKind::NonFinite { vertex, value });
        }
        // +0.0 turns -0.0 into 0.0 so that welding sees one vertex.
        positions.push(q + Vec3::ZERO);
    }
    let n = positions.len();
    for (triangle, tri) in raw.triangles.iter().enumerate() {
        if let Some(&index) = tri.iter().find(|&&i| i >= n as u64) {
            return Err(MeshErrorKind::IndexOutOfRange {
                triangle,
                index,
                vertices: n,
            });
        }
    }

    // Merge bit-identical positions.
    let mut first_at: HashMap<[u32; 3], u32> = HashMap::with_capacity(n);
    let mut remap = Vec::with_capacity(n);
    let mut welded: Vec<Vec3> = Vec::with_capacity(n);
    for p in &positions {
        let key = p.to_array().map(f32::to_bits);
        let id = *first_at.entry(key).or_insert_with(|| {
            welded.push(*p);
            (welded.len() - 1) as u32
        });
        remap.push(id);
    }
    let duplicates_merged = n - welded.len();

    let mut triangles = Vec::with_capacity(raw.triangles.len());
    let mut degenerate_removed = 0;
    for tri in &raw.triangles {
        let t = tri.map(|i| remap[i as usize]);
        if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || is_degenerate(t.map(|i| welded[i as usize])) {
            degenerate_removed += 1;
        } else {
            triangles.push(t);
        }
    }
    if triangles.is_empty() {
        return Err(MeshErrorKind::AllDegenerate(raw.triangles.len()));
    }

    Ok(Finished {
        mesh: Mesh::compact(&welded, triangles),
        degenerate_removed,
        duplicates_merged,
    })
}

/// Whether a triangle has zero area to f32 precision (see [`DEGENERATE_RELATIVE_AREA`]).
pub fn is_degenerate(corners: [Vec3; 3]) -> bool {
    let [a, b, c] = corners.map(|p| p.as_dvec3());
    let longest = (b - a)
        .length_squared()
        .max((c - b).length_squared())
        .max((a - c).length_squared());
    let doubled_area = (b - a).cross(c - a).length();
    !(doubled_area > DEGENERATE_RELATIVE_AREA * longest)
}

/// Warnings for sizes that suggest the wrong `--units`: a graspable object is
/// between a few millimetres and a few metres across.
pub(crate) fn unit_warnings(mesh: &Mesh, options: &LoadOptions) -> Vec<String> {
    let Some((lo, hi)) = mesh.bounds() else {
        return Vec::new();
    };
    let size = (hi - lo).max_element() as f64;
    if size > 10.0 {
        vec![format!(
            "the object is {size:.1} m across (read as {:?} x {}); if the file is in millimetres or centimetres pass --units mm or --units cm",
            options.units, options.scale
        )]
    } else if size < 0.005 {
        vec![format!(
            "the object is only {:.2} mm across (read as {:?} x {}); pass --units or --scale if the file is in larger units",
            size * 1e3,
            options.units,
            options.scale
        )]
    } else {
        Vec::new()
    }
}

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
