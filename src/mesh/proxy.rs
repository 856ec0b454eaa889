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
    simplify_to(mesh, target_triangles, f32::MAX)
}

/// The coarsest copy of `mesh` of at most about `most_triangles` whose deviation
/// estimate stays within `deviation_m` (metres); the copy of `most_triangles` when
/// even that deviates more (or when the coarsest would have fewer than 4 triangles).
pub fn simplify_within(mesh: &Mesh, most_triangles: usize, deviation_m: f32) -> (Mesh, ProxyReport) {
    let most = simplify(mesh, most_triangles);
    if most.1.error_m > deviation_m || most.1.proxy_triangles == most.1.original_triangles {
        return most;
    }
    let positions: &[u8] = bytemuck::cast_slice(&mesh.positions);
    let adapter = meshopt::VertexDataAdapter::new(positions, 12, 0).expect("Vec3 positions are 12-byte vertices");
    let scale = meshopt::simplify_scale(&adapter);
    let coarse = simplify_to(mesh, 1, deviation_m / scale);
    if coarse.1.proxy_triangles >= 4 && coarse.1.proxy_triangles <= most.1.proxy_triangles {
        coarse
    } else {
        most
    }
}

/// Simplifies `mesh` to about `target_triangles`, each collapse's error (relative to
/// the mesh's extent, meshoptimizer's scale) within `target_error`.
fn simplify_to(mesh: &Mesh, target_triangles: usize, target_error: f32) -> (Mesh, ProxyReport) {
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
        target_error,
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
