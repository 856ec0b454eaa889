//! Turning what a loader read into a clean [`Mesh`]: units applied, coordinates and
//! indices checked, duplicate vertices merged, zero-area triangles dropped; and the
//! warnings for sizes that suggest the wrong unit.

use std::collections::HashMap;

use glam::Vec3;

use super::options::LoadOptions;
use super::raw::RawMesh;
use crate::mesh::triangle::is_degenerate;
use crate::mesh::{Mesh, MeshErrorKind};

pub(crate) struct Finished {
    pub mesh: Mesh,
    pub degenerate_removed: usize,
    pub duplicates_merged: usize,
}

pub(crate) fn finish(raw: RawMesh, factor: f64) -> Result<Finished, MeshErrorKind> {
    if raw.triangles.is_empty() {
        return Err(MeshErrorKind::NoTriangles);
    }
    let mut positions = Vec::with_capacity(raw.positions.len());
    for (vertex, p) in raw.positions.iter().enumerate() {
        if let Some(&value) = p.to_array().iter().find(|v| !v.is_finite()) {
            return Err(MeshErrorKind::NonFinite { vertex, value });
        }
        let q = (p.as_dvec3() * factor).as_vec3();
        if let Some(&value) = q.to_array().iter().find(|v| !v.is_finite()) {
            return Err(MeshErrorKind::NonFinite { vertex, value });
        }
        // +0.0 turns -0.0 into 0.0 so that welding sees one vertex.
        positions.push(q + Vec3::ZERO);
    }
    let n = positions.len();
    for (triangle, tri) in raw.triangles.iter().enumerate() {
        if let Some(&index) = tri.iter().find(|&&i| i >= n as u64) {
            return Err(MeshErrorKind::IndexOutOfRange {
                triangle,
                index,
                vertices: n,
            });
        }
    }

    // Merge bit-identical positions.
    let mut first_at: HashMap<[u32; 3], u32> = HashMap::with_capacity(n);
    let mut remap = Vec::with_capacity(n);
    let mut welded: Vec<Vec3> = Vec::with_capacity(n);
    for p in &positions {
        let key = p.to_array().map(f32::to_bits);
        let id = *first_at.entry(key).or_insert_with(|| {
            welded.push(*p);
            (welded.len() - 1) as u32
        });
        remap.push(id);
    }
    let duplicates_merged = n - welded.len();

    let mut triangles = Vec::with_capacity(raw.triangles.len());
    let mut degenerate_removed = 0;
    for tri in &raw.triangles {
        let t = tri.map(|i| remap[i as usize]);
        if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || is_degenerate(t.map(|i| welded[i as usize])) {
            degenerate_removed += 1;
        } else {
            triangles.push(t);
        }
    }
    if triangles.is_empty() {
        return Err(MeshErrorKind::AllDegenerate(raw.triangles.len()));
    }

    Ok(Finished {
        mesh: Mesh::compact(&welded, triangles),
        degenerate_removed,
        duplicates_merged,
    })
}

/// Warnings for sizes that suggest the wrong `--units`: a graspable object is
/// between a few millimetres and a few metres across.
pub(crate) fn unit_warnings(mesh: &Mesh, options: &LoadOptions) -> Vec<String> {
    let Some((lo, hi)) = mesh.bounds() else {
        return Vec::new();
    };
    let size = (hi - lo).max_element() as f64;
    if size > 10.0 {
        vec![format!(
            "the object is {size:.1} m across (read as {:?} x {}); if the file is in millimetres or centimetres pass --units mm or --units cm",
            options.units, options.scale
        )]
    } else if size < 0.005 {
        vec![format!(
            "the object is only {:.2} mm across (read as {:?} x {}); pass --units or --scale if the file is in larger units",
            size * 1e3,
            options.units,
            options.scale
        )]
    } else {
        Vec::new()
    }
}
