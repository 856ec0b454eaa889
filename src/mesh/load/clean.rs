//! Turning what a loader read into a clean [`Mesh`]: units applied, coordinates and
//! indices checked, duplicate vertices merged, zero-area triangles dropped; and the
//! warnings for sizes that suggest the wrong unit.

use std::collections::HashMap;

use glam::Vec3;

use super::options::{HAND_LENGTH_M, HAND_SCALE_M, LoadOptions, Units};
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

/// The largest side of the box around the triangles' corners (file units), or
/// `None` when no corner is finite.
pub(crate) fn raw_size(raw: &RawMesh) -> Option<f64> {
    let mut lo = glam::DVec3::splat(f64::INFINITY);
    let mut hi = -lo;
    for &i in raw.triangles.iter().flatten() {
        if let Some(p) = raw.positions.get(i as usize).filter(|p| p.is_finite()) {
            lo = lo.min(p.as_dvec3());
            hi = hi.max(p.as_dvec3());
        }
    }
    (lo.x <= hi.x).then(|| (hi - lo).max_element())
}

/// The options to read `raw` with: `--units auto` resolved from its size (metres
/// unless that is out of hand scale and millimetres or centimetres are not), and the
/// note saying what auto chose when it was not metres.
pub(crate) fn resolve(raw: &RawMesh, options: &LoadOptions) -> (LoadOptions, Option<String>) {
    if options.units != Units::Auto {
        return (*options, None);
    }
    let size = raw_size(raw).unwrap_or(0.0);
    let [lo, hi] = HAND_SCALE_M;
    let in_metres = size * options.scale;
    let units = if (lo..=hi).contains(&in_metres) {
        Units::M
    } else {
        Units::for_size(size, options.scale).unwrap_or(Units::M)
    };
    let resolved = LoadOptions { units, ..*options };
    let note = (units != Units::M).then(|| {
        format!(
            "--units auto: read in {} ({:.3} m across; in metres it would be {})",
            units.word(),
            size * resolved.factor(),
            metres(in_metres)
        )
    });
    (resolved, note)
}

/// A length for a message: metres, or millimetres under a centimetre.
fn metres(m: f64) -> String {
    if m < 0.01 {
        format!("{:.2} mm", m * 1e3)
    } else {
        format!("{m:.1} m")
    }
}

/// The largest side of `mesh` (metres) when it is out of hand scale
/// ([`HAND_SCALE_M`]); `None` for an object a hand can grasp (or an empty mesh).
pub fn out_of_hand_scale(mesh: &Mesh) -> Option<f64> {
    let (lo, hi) = mesh.bounds()?;
    let size = (hi - lo).max_element() as f64;
    let [small, large] = HAND_SCALE_M;
    (!(small..=large).contains(&size)).then_some(size)
}

/// The warning for an object out of hand scale ([`HAND_SCALE_M`]): its size, the
/// hand's, and the unit that would read it within hand scale.
pub(crate) fn unit_warnings(mesh: &Mesh, options: &LoadOptions) -> Vec<String> {
    let Some(size) = out_of_hand_scale(mesh) else {
        return Vec::new();
    };
    let [small, large] = HAND_SCALE_M;
    let fix = match Units::for_size(size / options.factor(), options.scale) {
        Some(u) if u != options.units => format!(
            "if the file is in {} pass --units {} (or --units auto)",
            u.word(),
            u.name()
        ),
        _ => "pass --units or --scale to read it at hand scale".to_string(),
    };
    vec![format!(
        "the object is {} across read in {} (x {}), a hand {HAND_LENGTH_M} m long: out of hand scale ({} to {large} m); {fix}",
        metres(size),
        options.units.word(),
        options.scale,
        metres(small),
    )]
}
