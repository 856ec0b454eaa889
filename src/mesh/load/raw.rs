//! What a loader hands over before clean-up.

use glam::Vec3;

/// A mesh as a loader hands it over: polygons already triangulated, indices unchecked.
#[derive(Default)]
pub(crate) struct RawMesh {
    pub positions: Vec<Vec3>,
    pub triangles: Vec<[u64; 3]>,
    pub warnings: Vec<String>,
}

impl RawMesh {
    /// Fan-triangulates one polygon; polygons with fewer than three corners are ignored.
    pub fn push_polygon(&mut self, corners: &[u64]) {
        for i in 1..corners.len().saturating_sub(1) {
            self.triangles.push([corners[0], corners[i], corners[i + 1]]);
        }
    }
}
