//! Meshes for display and export: positions with per-vertex normals.

use glam::Vec3;

use super::Mesh;

/// A mesh with per-vertex normals.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DisplayMesh {
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    pub triangles: Vec<[u32; 3]>,
}

impl DisplayMesh {
    /// Adds another mesh's triangles.
    pub fn append(&mut self, other: DisplayMesh) {
        let base = self.positions.len() as u32;
        self.positions.extend(other.positions);
        self.normals.extend(other.normals);
        self.triangles
            .extend(other.triangles.into_iter().map(|t| t.map(|i| i + base)));
    }

    /// A mesh with smooth (area-weighted) vertex normals.
    pub fn smooth(mesh: &Mesh) -> DisplayMesh {
        DisplayMesh {
            normals: vertex_normals(mesh),
            positions: mesh.positions.clone(),
            triangles: mesh.triangles.clone(),
        }
    }
}

/// Vertex normals of a mesh, area-weighted.
pub fn vertex_normals(mesh: &Mesh) -> Vec<Vec3> {
    let mut n = vec![Vec3::ZERO; mesh.positions.len()];
    for (t, tri) in mesh.triangles.iter().enumerate() {
        let [a, b, c] = mesh.corners(t);
        let f = (b - a).cross(c - a);
        for &v in tri {
            n[v as usize] += f;
        }
    }
    n.into_iter().map(|v| v.normalize_or(Vec3::Z)).collect()
}
