//! Wavefront OBJ through `tobj`: every object and group, polygons fan-triangulated.
//! Materials are not needed; a referenced `.mtl` that is missing is only a warning.

use std::cell::RefCell;
use std::path::Path;

use glam::Vec3;

use super::raw::RawMesh;
use crate::mesh::{MeshErrorKind, malformed};

pub(super) fn parse(path: &Path, bytes: &[u8]) -> Result<RawMesh, MeshErrorKind> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let missing = RefCell::new(Vec::new());
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    let (models, _materials) = tobj::load_obj_buf(&mut &bytes[..], &options, |mtl: &Path| {
        let full = dir.join(mtl);
        if full.is_file() {
            tobj::load_mtl(&full)
        } else {
            missing.borrow_mut().push(mtl.display().to_string());
            Err(tobj::LoadError::OpenFileFailed)
        }
    })
    .map_err(|e| match e {
        tobj::LoadError::ReadError => malformed("OBJ", "not a text file (unreadable or invalid UTF-8)"),
        other => malformed("OBJ", other.to_string()),
    })?;

    let mut raw = RawMesh::default();
    for model in &models {
        let m = &model.mesh;
        let base = raw.positions.len() as u64;
        raw.positions
            .extend(m.positions.chunks_exact(3).map(|p| Vec3::new(p[0], p[1], p[2])));
        raw.triangles.extend(
            m.indices
                .chunks_exact(3)
                .map(|t| [base + t[0] as u64, base + t[1] as u64, base + t[2] as u64]),
        );
    }
    for mtl in missing.into_inner() {
        raw.warnings.push(format!(
            "material library '{mtl}' is missing; materials are not needed and were ignored"
        ));
    }
    Ok(raw)
}
