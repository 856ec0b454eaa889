//! GPU tests. They need an adapter — lavapipe in CI — and FAIL without one. A user
//! without any Vulkan driver may set GRASPFORGE_SKIP_GPU_TESTS=1 to skip them
//! explicitly; CI never sets it.

use crate::common;
use common::shared;

use glam::Vec3;
use graspforge::gpu::{GpuContext, point_triangle_distance::point_triangle_distance};
use graspforge::mesh::{self, closest_point, sample};
use rand::SeedableRng;

fn context() -> Option<GpuContext> {
    common::gpu_context()
}

#[test]
fn adapter_reports_its_limits() {
    let Some(ctx) = context() else { return };
    let r = ctx.report();
    assert!(!r.name.is_empty());
    assert!(r.limits.max_storage_buffer_binding_size >= 128 << 20, "{:?}", r.limits);
    assert!(r.limits.max_storage_buffers_per_shader_stage >= 8);
}

#[test]
fn point_triangle_distance_matches_cpu_twin() {
    let Some(ctx) = context() else { return };
    let (m, _) = mesh::load(&shared("meshes/stanford/bunny_1000.ply"), &Default::default()).unwrap();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
    let mut queries = sample::near_surface_points(&m, 96, 0.005, &mut rng);
    queries.extend(sample::box_points(&m, 32, 0.5, &mut rng));
    let tris: Vec<[Vec3; 3]> = (0..m.triangles.len()).map(|t| m.corners(t)).collect();
    let gpu = point_triangle_distance(&ctx, &queries, &tris).unwrap();
    let cpu = closest_point::point_triangle_distance(&queries, &tris);
    assert_eq!(gpu.len(), queries.len() * tris.len());
    let worst = gpu.iter().zip(&cpu).map(|(g, c)| (g - c).abs()).fold(0.0f32, f32::max);
    assert!(worst < 1e-6, "largest GPU-CPU difference {worst} m");
    // The minimum over triangles is the mesh distance.
    let surface = mesh::Surface::new(m);
    for (q, row) in queries.iter().zip(gpu.chunks(tris.len())) {
        let min = row.iter().copied().fold(f32::INFINITY, f32::min);
        let d = surface.closest_point(*q).distance;
        assert!((min - d).abs() <= 1e-6 * d.max(1e-3), "{min} vs {d}");
    }
}
