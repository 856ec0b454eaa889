//! Optimization proxy: a simplified copy of the object (meshoptimizer's edge-collapse
//! simplifier) for fast evaluation, while the original is kept for display.

use super::Mesh;
use super::triangle::is_degenerate;

/// What simplification achieved.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct ProxyReport {
    pub original_triangles: usize,
    pub proxy_triangles: usize,
    /// meshoptimizer's deviation estimate, in metres.
    pub error_m: f32,
}

/// Simplifies `mesh` to about `target_triangles` (never more than it has). Borders are
/// locked, so open scans keep their holes where they were.
pub fn simplify(mesh: &Mesh, target_triangles: usize) -> (Mesh, ProxyReport) {
    let original = mesh.triangles.len();
    if target_triangles >= original {
        return (
            mesh.clone(),
            ProxyReport {
                original_triangles: original,
                proxy_triangles: original,
                error_m: 0.0,
            },
        );
    }
    let indices: Vec<u32> = mesh.triangles.iter().flatten().copied().collect();
    let positions: &[u8] = bytemuck::cast_slice(&mesh.positions);
    let adapter = meshopt::VertexDataAdapter::new(positions, 12, 0).expect("Vec3 positions are 12-byte vertices");
    let mut relative_error = 0.0f32;
    let simplified = meshopt::simplify(
        &indices,
        &adapter,
        target_triangles.max(1) * 3,
        f32::MAX,
        meshopt::SimplifyOptions::LockBorder,
        Some(&mut relative_error),
    );
    let scale = meshopt::simplify_scale(&adapter);
    let out = Mesh::compact(
        &mesh.positions,
        simplified
            .chunks_exact(3)
            .map(|t| [t[0], t[1], t[2]])
            .filter(|t| !is_degenerate(t.map(|v| mesh.positions[v as usize]))),
    );
    let report = ProxyReport {
        original_triangles: original,
        proxy_triangles: out.triangles.len(),
        error_m: relative_error * scale,
    };
    (out, report)
}
