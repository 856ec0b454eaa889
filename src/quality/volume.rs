//! The hand–object overlap volume on a 1 mm voxel grid: the voxels whose centres are
//! inside both a primitive of the hand (a segment's capsule, the palm's slab) and the
//! object (signed distance below 0). The grid is fixed in the object frame (voxel
//! centres at (i + 1/2) mm), so that the same grasp gives the same count.
//!
//! Only primitives that reach into the object are voxelised, and each over its own
//! box; a 4 mm block whose centre is farther from the surface than its half-diagonal
//! is inside or outside as a whole and costs one query, so a grasp costs a few
//! thousand signed-distance queries at most.

use std::collections::HashSet;

use glam::{IVec3, Vec3, Vec3A};

use crate::hand::collision::{Core, Primitive};
use crate::hand::{Hand, Posture, WristPose};
use crate::mesh::Surface;
use crate::mesh::segment::{point_quad, point_segment_distance};

/// The voxel's edge (metres).
pub const VOXEL_M: f32 = 0.001;
/// Voxels per block edge.
const BLOCK: i32 = 4;

fn inside_core(core: &Core, radius: f32, p: Vec3) -> bool {
    let q = Vec3A::from(p);
    match core {
        Core::Segment([a, b]) => point_segment_distance(q, (*a).into(), (*b).into()) < radius,
        Core::Quad(c) => point_quad(q, &c.map(Vec3A::from)).0 < radius * radius,
    }
}

fn centre(v: IVec3) -> Vec3 {
    (v.as_vec3() + Vec3::splat(0.5)) * VOXEL_M
}

/// The overlap of the posed hand's primitives with the object, in cm^3.
pub fn overlap_cm3(surface: &Surface, hand: &Hand, posture: &Posture, wrist: &WristPose) -> f64 {
    let pose = hand.forward(posture);
    overlap_of(surface, &hand.collision.place(&pose, &wrist.matrix()))
}

/// The overlap of the union of `prims` (object frame) with the object, in cm^3.
pub fn overlap_of(surface: &Surface, prims: &[Primitive]) -> f64 {
    let Some((lo, hi)) = surface.mesh.bounds() else {
        return 0.0;
    };
    let mut inside: HashSet<IVec3> = HashSet::new();
    let half_diagonal = 0.5 * 3f32.sqrt() * BLOCK as f32 * VOXEL_M;
    for prim in prims {
        let points: Vec<Vec3> = match prim.core {
            Core::Segment(s) => s.to_vec(),
            Core::Quad(q) => q.to_vec(),
        };
        // Only a primitive some part of which is inside the object overlaps it: the
        // surface comes within its radius, or (none does) its core is inside.
        let reach = surface.proximity(prim.core, prim.radius).is_some()
            || points.iter().any(|&p| surface.signed_distance(p).distance < 0.0);
        if !reach {
            continue;
        }
        let r = Vec3::splat(prim.radius);
        let (plo, phi) = points.iter().fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(a, b), &p| (a.min(p - r), b.max(p + r)),
        );
        let (blo, bhi) = (plo.max(lo), phi.min(hi));
        if blo.cmpgt(bhi).any() {
            continue;
        }
        let (vlo, vhi) = ((blo / VOXEL_M).floor().as_ivec3(), (bhi / VOXEL_M).floor().as_ivec3());
        let span = vhi - vlo + IVec3::ONE;
        let blocks = (span + IVec3::splat(BLOCK - 1)) / BLOCK;
        for bx in 0..blocks.x {
            for by in 0..blocks.y {
                for bz in 0..blocks.z {
                    let b0 = vlo + IVec3::new(bx, by, bz) * BLOCK;
                    let b1 = (b0 + IVec3::splat(BLOCK - 1)).min(vhi);
                    let mid = 0.5 * (centre(b0) + centre(b1));
                    let sd = surface.signed_distance(mid).distance;
                    let whole = sd.abs() > half_diagonal;
                    if whole && sd > 0.0 {
                        continue;
                    }
                    for x in b0.x..=b1.x {
                        for y in b0.y..=b1.y {
                            for z in b0.z..=b1.z {
                                let v = IVec3::new(x, y, z);
                                let p = centre(v);
                                if inside.contains(&v) || !inside_core(&prim.core, prim.radius, p) {
                                    continue;
                                }
                                if whole || surface.signed_distance(p).distance < 0.0 {
                                    inside.insert(v);
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    inside.len() as f64 * f64::from(VOXEL_M * 100.0).powi(3)
}

/// The overlap of a closed skin (`skin`, object frame: a rig's skin posed by
/// skinning) with the object, in cm^3: the voxels inside both, over the box of the
/// skin's vertices that are inside the object (grown by 3 mm).
pub fn skin_overlap_cm3(surface: &Surface, skin: &Surface) -> f64 {
    let inside: Vec<Vec3> = skin
        .mesh
        .positions
        .iter()
        .copied()
        .filter(|&p| {
            surface
                .signed_distance_within(p, 0.05)
                .is_some_and(|s| s.distance < 0.0)
        })
        .collect();
    if inside.is_empty() {
        return 0.0;
    }
    let grow = Vec3::splat(0.003);
    let (lo, hi) = inside.iter().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(a, b), &p| (a.min(p - grow), b.max(p + grow)),
    );
    let (vlo, vhi) = ((lo / VOXEL_M).floor().as_ivec3(), (hi / VOXEL_M).floor().as_ivec3());
    let mut count = 0usize;
    for x in vlo.x..=vhi.x {
        for y in vlo.y..=vhi.y {
            for z in vlo.z..=vhi.z {
                let p = centre(IVec3::new(x, y, z));
                if surface.signed_distance(p).distance < 0.0 && skin.signed_distance(p).distance < 0.0 {
                    count += 1;
                }
            }
        }
    }
    count as f64 * f64::from(VOXEL_M * 100.0).powi(3)
}
