//! The hand's shape: a posed hand as a triangle mesh, for export and pictures: a capsule per finger
//! segment (radius: the segment's sensor) and a palm slab through the MCP joints, the
//! thumb's CMC and the wrist, as thick as the palm sensors.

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

/// The palm as a slab: an outline in the hand frame extruded by +-`half` along z.
fn slab(outline: &[Vec3], half: f32) -> DisplayMesh {
    let mut m = DisplayMesh::default();
    let n = outline.len() as u32;
    let centre = outline.iter().copied().sum::<Vec3>() / n as f32;
    for (side, z) in [(1.0f32, half), (-1.0, -half)] {
        let base = m.positions.len() as u32;
        m.positions.push(centre + Vec3::Z * z);
        m.normals.push(Vec3::Z * side);
        for p in outline {
            m.positions.push(*p + Vec3::Z * z);
            m.normals.push(Vec3::Z * side);
        }
        for k in 0..n {
            let (a, b) = (base + 1 + k, base + 1 + (k + 1) % n);
            m.triangles.push(if side > 0.0 { [base, a, b] } else { [base, b, a] });
        }
    }
    // The rim, with outward normals.
    for k in 0..n as usize {
        let (p, q) = (outline[k], outline[(k + 1) % n as usize]);
        let out = (q - p).cross(Vec3::Z).normalize_or_zero();
        let out = if out.dot(p - centre) < 0.0 { -out } else { out };
        let base = m.positions.len() as u32;
        for c in [
            p + Vec3::Z * half,
            q + Vec3::Z * half,
            q - Vec3::Z * half,
            p - Vec3::Z * half,
        ] {
            m.positions.push(c);
            m.normals.push(out);
        }
        let ccw = (q - p).cross(Vec3::Z).dot(out) > 0.0;
        if ccw {
            m.triangles.push([base, base + 3, base + 2]);
            m.triangles.push([base, base + 2, base + 1]);
        } else {
            m.triangles.push([base, base + 1, base + 2]);
            m.triangles.push([base, base + 2, base + 3]);
        }
    }
    m
}

/// The posed hand, in the object's frame.
pub fn posed_hand(hand: &Hand, posture: &Posture, wrist: &WristPose) -> DisplayMesh {
    let pose = hand.forward(posture);
    let mut m = DisplayMesh::default();
    // The palm in the hand frame (it does not move with the posture), then the digits.
    let palm_half = hand
        .sensors
        .iter()
        .find(|s| s.name == "palm_center")
        .map_or(0.012, |s| s.radius);
    let j = |i: usize| hand.joints[i].rest;
    let wrist_width = 0.5 * (j(0).y - j(6).y);
    let outline = [
        Vec3::new(0.0, -0.6 * wrist_width, 0.0),
        j(6),
        j(9),
        j(3),
        j(0),
        j(12) + Vec3::new(0.0, 0.2 * wrist_width, 0.0),
        Vec3::new(0.0, 0.6 * wrist_width, 0.0),
    ];
    m.append(slab(&outline, palm_half));
    for d in 0..5 {
        for k in 0..3 {
            let i = 3 * d + k;
            let a = pose.positions[i];
            let b = if k == 2 { pose.tips[d] } else { pose.positions[i + 1] };
            let r = hand
                .sensors
                .iter()
                .find(|s| s.joint == Some(i))
                .map_or(0.008, |s| s.radius);
            m.append(capsule(a, b, r, 12, 3));
        }
    }
    let t = wrist.matrix();
    for p in &mut m.positions {
        *p = t.transform_point3(*p);
    }
    for n in &mut m.normals {
        *n = t.transform_vector3(*n).normalize_or_zero();
    }
    m
}
