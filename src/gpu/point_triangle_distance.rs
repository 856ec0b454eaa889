//! Host side of `shaders/point_triangle_distance.wgsl`: brute-force distances from
//! query points to triangles. CPU twin: [`crate::mesh::closest_point::point_triangle_distance`].

use glam::Vec3;
use wgpu::util::DeviceExt;

use super::structs::{GpuTriangle, PointTriangleParams};
use super::{GpuContext, GpuError};

const WORKGROUP: u32 = 64;

/// `out[q * triangles.len() + t]` = distance from `queries[q]` to `triangles[t]`.
pub fn point_triangle_distance(
    ctx: &GpuContext,
    queries: &[Vec3],
    triangles: &[[Vec3; 3]],
) -> Result<Vec<f32>, GpuError> {
    let (nq, nt) = (queries.len(), triangles.len());
    if nq == 0 || nt == 0 {
        return Ok(Vec::new());
    }
    let device = &ctx.device;
    let max_out = (ctx.limits.max_storage_buffer_binding_size as u64 / 4).min(u32::MAX as u64 / 2);
    // Queries per submission so that the output fits one binding.
    let per_batch = ((max_out / nt as u64).max(1) as usize).min(nq);
    if per_batch as u64 * (nt as u64) > max_out {
        return Err(GpuError::Validation(format!(
            "{nt} triangles do not fit one storage binding"
        )));
    }
    let module =
        super::shaders::module(device, "point_triangle_distance").map_err(|e| GpuError::Validation(e.to_string()))?;
    let pipeline = ctx.checked(|| ctx.compute_pipeline("point_triangle_distance", &module))?;
    let tris: Vec<GpuTriangle> = triangles.iter().map(|&t| GpuTriangle::new(t)).collect();
    let tri_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("triangles"),
        contents: bytemuck::cast_slice(&tris),
        usage: wgpu::BufferUsages::STORAGE,
    });
    let mut out = Vec::with_capacity(nq * nt);
    for chunk in queries.chunks(per_batch) {
        let pairs = (chunk.len() * nt) as u32;
        let groups = pairs.div_ceil(WORKGROUP);
        let max_groups = ctx.limits.max_compute_workgroups_per_dimension;
        let (gx, gy) = if groups <= max_groups {
            (groups, 1)
        } else {
            (max_groups, groups.div_ceil(max_groups))
        };
        let params = PointTriangleParams {
            queries: chunk.len() as u32,
            triangles: nt as u32,
            row_stride: gx * WORKGROUP,
            _pad: 0,
        };
        let q4: Vec<[f32; 4]> = chunk.iter().map(|p| p.extend(0.0).to_array()).collect();
        let param_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("params"),
            contents: bytemuck::bytes_of(&params),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let q_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("queries"),
            contents: bytemuck::cast_slice(&q4),
            usage: wgpu::BufferUsages::STORAGE,
        });
        let size = pairs as u64 * 4;
        let d_buf = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("distances"),
            size,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let entries = super::bindings::POINT_TRIANGLE_DISTANCE
            .entries(&[
                ("params", &param_buf),
                ("queries", &q_buf),
                ("triangles", &tri_buf),
                ("distances", &d_buf),
            ])
            .map_err(GpuError::Validation)?;
        ctx.checked(|| {
            let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("point_triangle_distance"),
                layout: &pipeline.get_bind_group_layout(0),
                entries: &entries,
            });
            let mut encoder = device.create_command_encoder(&Default::default());
            {
                let mut pass = encoder.begin_compute_pass(&Default::default());
                pass.set_pipeline(&pipeline);
                pass.set_bind_group(0, &bind, &[]);
                pass.dispatch_workgroups(gx, gy, 1);
            }
            ctx.queue.submit([encoder.finish()]);
        })?;
        let bytes = ctx.read_buffer(&d_buf, size)?;
        out.extend_from_slice(bytemuck::cast_slice::<u8, f32>(&bytes));
    }
    Ok(out)
}
