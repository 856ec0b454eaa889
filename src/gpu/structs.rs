//! `#[repr(C)]` twins of the WGSL structs, byte for byte (tests/shaders.rs checks them
//! against naga's layout).

use bytemuck::{Pod, Zeroable};
use glam::Vec3;

pub use crate::mesh::BvhNode;

/// `Triangle` in shaders/shared/geometry.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuTriangle {
    pub a: [f32; 4],
    pub b: [f32; 4],
    pub c: [f32; 4],
}

impl GpuTriangle {
    pub fn new([a, b, c]: [Vec3; 3]) -> Self {
        Self {
            a: a.extend(0.0).to_array(),
            b: b.extend(0.0).to_array(),
            c: c.extend(0.0).to_array(),
        }
    }
}

/// `Params` in shaders/point_triangle_distance.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct PointTriangleParams {
    pub queries: u32,
    pub triangles: u32,
    pub row_stride: u32,
    pub _pad: u32,
}

/// Every twin with the WGSL struct name it mirrors, its size and field offsets.
pub fn layouts() -> Vec<(&'static str, &'static str, usize, Vec<usize>)> {
    use std::mem::{offset_of, size_of};
    vec![
        (
            "geometry",
            "Triangle",
            size_of::<GpuTriangle>(),
            vec![
                offset_of!(GpuTriangle, a),
                offset_of!(GpuTriangle, b),
                offset_of!(GpuTriangle, c),
            ],
        ),
        (
            "point_triangle_distance",
            "Params",
            size_of::<PointTriangleParams>(),
            vec![
                offset_of!(PointTriangleParams, queries),
                offset_of!(PointTriangleParams, triangles),
                offset_of!(PointTriangleParams, row_stride),
                offset_of!(PointTriangleParams, _pad),
            ],
        ),
        (
            "bvh",
            "BvhNode",
            size_of::<BvhNode>(),
            vec![
                offset_of!(BvhNode, min),
                offset_of!(BvhNode, left_first),
                offset_of!(BvhNode, max),
                offset_of!(BvhNode, count),
            ],
        ),
    ]
}
