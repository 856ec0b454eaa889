//! The hand's shape as a triangle mesh, for export and pictures: its collision
//! geometry ([`super::collision`]) drawn, a capsule per finger segment and the palm's
//! rounded slab. Every vertex lies on a primitive's surface and the primitives are
//! convex, so the drawn hand lies inside the hand that collides.

use glam::Vec3;

use super::{Hand, Posture, WristPose};
use crate::mesh::DisplayMesh;

/// A capsule from `a` to `b`: `around` segments around, `rings` rings per cap.
pub fn capsule(a: Vec3, b: Vec3, r: f32, around: u32, rings: u32) -> DisplayMesh {
    let axis = (b - a).normalize_or(Vec3::X);
    let (u, v) = axis.any_orthonormal_pair();
    let mut m = DisplayMesh::default();
    // Rings from the tip of a's cap (-pi/2) to the tip of b's cap (+pi/2).
    let rows: Vec<(f32, Vec3)> = (0..=rings)
        .map(|k| {
            (
                -std::f32::consts::FRAC_PI_2 + std::f32::consts::FRAC_PI_2 * k as f32 / rings as f32,
                a,
            )
        })
        .chain((0..=rings).map(|k| (std::f32::consts::FRAC_PI_2 * k as f32 / rings as f32, b)))
        .collect();
    for (lat, centre) in &rows {
        for s in 0..around {
            let phi = std::f32::consts::TAU * s as f32 / around as f32;
            let n = (u * phi.cos() + v * phi.sin()) * lat.cos() + axis * lat.sin();
            m.positions.push(*centre + n * r);
            m.normals.push(n);
        }
    }
    for row in 0..rows.len() as u32 - 1 {
        for s in 0..around {
            let (i0, i1) = (row * around + s, row * around + (s + 1) % around);
            let (j0, j1) = (i0 + around, i1 + around);
            m.triangles.push([i0, i1, j1]);
            m.triangles.push([i0, j1, j0]);
        }
    }
    m
}

/// A rounded slab: a planar convex quadrilateral (corners in order) swept by a sphere
/// of radius `r`. `arc` segments per corner's arc, `rows` from the bottom face to the
/// top. Every vertex lies on the slab's surface, so the mesh lies inside it.
pub fn rounded_slab(corners: &[Vec3; 4], r: f32, arc: u32, rows: u32) -> DisplayMesh {
    let n = (corners[2] - corners[0])
        .cross(corners[3] - corners[1])
        .normalize_or(Vec3::Z);
    let u = (corners[1] - corners[0]).normalize_or(Vec3::X);
    let v = n.cross(u);
    // In-plane outward normal of edge k (corners k -> k + 1), as an angle about n.
    let edge_angle = |k: usize| {
        let d = corners[(k + 1) % 4] - corners[k];
        let out = d.cross(n);
        out.dot(v).atan2(out.dot(u))
    };
    let mut m = DisplayMesh::default();
    let mut columns = 0u32;
    for k in 0..4 {
        let (mut from, to) = (edge_angle((k + 3) % 4), edge_angle(k));
        while from > to {
            from -= std::f32::consts::TAU;
        }
        for s in 0..=arc {
            let theta = from + (to - from) * s as f32 / arc as f32;
            let radial = u * theta.cos() + v * theta.sin();
            for i in 0..=rows {
                let phi = -std::f32::consts::FRAC_PI_2 + std::f32::consts::PI * i as f32 / rows as f32;
                let dir = radial * phi.cos() + n * phi.sin();
                m.positions.push(corners[k] + dir * r);
                m.normals.push(dir);
            }
            columns += 1;
        }
    }
    let at = |c: u32, i: u32| (c % columns) * (rows + 1) + i;
    let push = |m: &mut DisplayMesh, t: [u32; 3]| {
        let [a, b, c] = t.map(|i| m.positions[i as usize]);
        let face = (b - a).cross(c - a);
        if face.length_squared() < 1e-18 {
            return;
        }
        let outward = m.normals[t[0] as usize] + m.normals[t[1] as usize] + m.normals[t[2] as usize];
        m.triangles.push(if face.dot(outward) >= 0.0 {
            t
        } else {
            [t[0], t[2], t[1]]
        });
    };
    for c in 0..columns {
        for i in 0..rows {
            let (p, q, s, t) = (at(c, i), at(c + 1, i), at(c + 1, i + 1), at(c, i + 1));
            push(&mut m, [p, q, s]);
            push(&mut m, [p, s, t]);
        }
    }
    // The flat faces: the quadrilateral at +-r along n.
    for side in [1.0f32, -1.0] {
        let base = m.positions.len() as u32;
        for c in corners {
            m.positions.push(*c + n * (side * r));
            m.normals.push(n * side);
        }
        push(&mut m, [base, base + 1, base + 2]);
        push(&mut m, [base, base + 2, base + 3]);
    }
    m
}

/// The hand drawn at `pose`, in the hand frame, and the part each vertex belongs to:
/// 0 the palm (which does not move with the posture), `j + 1` joint j's segment (a
/// capsule each).
pub fn drawn_hand(hand: &Hand, pose: &super::Pose) -> (DisplayMesh, Vec<u16>) {
    let mut m = DisplayMesh::default();
    let mut part = Vec::new();
    let palm = &hand.collision.palm;
    m.append(rounded_slab(&palm.corners, palm.radius, 4, 8));
    part.resize(m.positions.len(), 0);
    for c in &hand.collision.capsules {
        let [a, b] = super::collision::segment_of(pose, c.joint);
        m.append(capsule(a, b, c.radius, 12, 3));
        part.resize(m.positions.len(), (c.joint + 1) as u16);
    }
    (m, part)
}

/// The posed hand, in the object's frame.
pub fn posed_hand(hand: &Hand, posture: &Posture, wrist: &WristPose) -> DisplayMesh {
    let (mut m, _) = drawn_hand(hand, &hand.forward(posture));
    let t = wrist.matrix();
    for p in &mut m.positions {
        *p = t.transform_point3(*p);
    }
    for n in &mut m.normals {
        *n = t.transform_vector3(*n).normalize_or_zero();
    }
    m
}
