//! Mesh file loaders: OBJ, PLY, STL and glTF 2.0 / GLB, all into metres.

mod clean;
mod gltf;
mod obj;
mod options;
mod ply;
mod raw;
mod stl;

use std::path::Path;
use std::time::Instant;

pub use clean::out_of_hand_scale;
pub use gltf::check_primitive as check_gltf_primitive;
pub use options::{HAND_LENGTH_M, HAND_SCALE_M, LoadOptions, LoadReport, Units};

use super::{Mesh, MeshError, MeshErrorKind};

/// Loads the mesh at `path`, choosing the format from its extension.
///
/// ```no_run
/// use graspforge::mesh::{load, LoadOptions, Units};
/// let (mesh, report) = load("part.stl".as_ref(), &LoadOptions { units: Units::Mm, scale: 1.0 })?;
/// println!("{} triangles, {} degenerate dropped", mesh.triangles.len(), report.degenerate_removed);
/// # Ok::<(), graspforge::mesh::MeshError>(())
/// ```
pub fn load(path: &Path, options: &LoadOptions) -> Result<(Mesh, LoadReport), MeshError> {
    let start = Instant::now();
    let err = |kind| MeshError::new(path, kind);
    if format_of(path).is_none() {
        // Refuse before reading, but still say when the file is not there at all.
        std::fs::metadata(path).map_err(|e| err(e.into()))?;
    }
    let bytes = std::fs::read(path).map_err(|e| err(e.into()))?;
    let (mesh, mut report) = load_bytes(path, &bytes, options)?;
    report.load_seconds = start.elapsed().as_secs_f64();
    Ok((mesh, report))
}

/// The embedded demo object (`assets/objects/bottle.obj`): a 20 cm bottle, metres, +z up.
pub const DEMO_OBJECT: (&str, &[u8]) = (
    "embedded-demo/bottle.obj",
    include_bytes!("../../../assets/objects/bottle.obj"),
);

/// Loads the embedded demo object.
pub fn load_demo(options: &LoadOptions) -> Result<(Mesh, LoadReport), MeshError> {
    load_bytes(Path::new(DEMO_OBJECT.0), DEMO_OBJECT.1, options)
}

fn format_of(path: &Path) -> Option<&'static str> {
    let ext = path.extension()?.to_str()?.to_ascii_lowercase();
    Some(match ext.as_str() {
        "obj" => "OBJ",
        "ply" => "PLY",
        "stl" => "STL",
        "gltf" | "glb" => "glTF",
        _ => return None,
    })
}

/// A mesh given as arrays (vertex positions in the file's units, triangles as vertex
/// indices), cleaned as a file's mesh is: scaled to metres, non-finite positions and
/// indices out of range refused (naming the vertex or triangle), bit-identical
/// vertices welded, degenerate triangles removed. `name` names it in errors.
///
/// ```
/// use graspforge::mesh::{LoadOptions, load::from_arrays};
/// let v = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
/// let f = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
/// let (mesh, _) = from_arrays("tetrahedron", &v, &f, &LoadOptions::default()).unwrap();
/// assert_eq!((mesh.positions.len(), mesh.triangles.len()), (4, 4));
/// assert!(from_arrays("bad", &v, &[[0, 1, 7]], &LoadOptions::default()).is_err());
/// ```
pub fn from_arrays(
    name: &str,
    positions: &[[f64; 3]],
    triangles: &[[i64; 3]],
    options: &LoadOptions,
) -> Result<(Mesh, LoadReport), MeshError> {
    let err = |kind| MeshError::new(Path::new(name), kind);
    let start = Instant::now();
    let factor = options.factor();
    if !(factor.is_finite() && factor > 0.0) {
        return Err(err(MeshErrorKind::BadScale(options.scale)));
    }
    let mut raw = raw::RawMesh::default();
    for (vertex, p) in positions.iter().enumerate() {
        // Non-finite, or beyond what f32 holds: refused as a file's would be.
        if let Some(&value) = p.iter().find(|v| !v.is_finite() || v.abs() > f32::MAX as f64) {
            return Err(err(MeshErrorKind::NonFinite {
                vertex,
                value: value as f32,
            }));
        }
        raw.positions.push(glam::DVec3::from_array(*p).as_vec3());
    }
    for (triangle, t) in triangles.iter().enumerate() {
        if let Some(&index) = t.iter().find(|&&i| i < 0) {
            return Err(err(MeshErrorKind::IndexOutOfRange {
                triangle,
                index: index as u64,
                vertices: positions.len(),
            }));
        }
        raw.triangles.push(t.map(|i| i as u64));
    }
    report(raw, options, "arrays", start).map_err(err)
}

/// Parses mesh `bytes` whose format is chosen from `path`'s extension; `path` also
/// names the mesh in errors and locates .mtl files and external glTF buffers.
pub fn load_bytes(path: &Path, bytes: &[u8], options: &LoadOptions) -> Result<(Mesh, LoadReport), MeshError> {
    let err = |kind| MeshError::new(path, kind);
    let start = Instant::now();
    let factor = options.factor();
    if !(factor.is_finite() && factor > 0.0) {
        return Err(err(MeshErrorKind::BadScale(options.scale)));
    }
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
        .unwrap_or_default();
    let Some(format) = format_of(path) else {
        return Err(err(MeshErrorKind::UnknownFormat(ext)));
    };
    if bytes.iter().all(|b| b.is_ascii_whitespace()) {
        return Err(err(MeshErrorKind::Empty));
    }
    let raw = match format {
        "OBJ" => obj::parse(path, bytes),
        "PLY" => ply::parse(bytes),
        "STL" => stl::parse(bytes),
        _ => gltf::parse(path, bytes),
    }
    .map_err(err)?;
    report(raw, options, format, start).map_err(err)
}

/// A parsed mesh cleaned ([`clean::finish`], in the unit `options` resolve to for it)
/// and what loading it reported: the parser's warnings and the unit's, since `start`.
fn report(
    raw: raw::RawMesh,
    options: &LoadOptions,
    format: &'static str,
    start: Instant,
) -> Result<(Mesh, LoadReport), MeshErrorKind> {
    let input_triangles = raw.triangles.len();
    let mut warnings = raw.warnings.clone();
    let (options, note) = clean::resolve(&raw, options);
    let finished = clean::finish(raw, options.factor())?;
    warnings.extend(clean::unit_warnings(&finished.mesh, &options));
    Ok((
        finished.mesh,
        LoadReport {
            format,
            units: options.units,
            input_triangles,
            degenerate_removed: finished.degenerate_removed,
            duplicate_vertices_merged: finished.duplicates_merged,
            warnings,
            units_note: note,
            load_seconds: start.elapsed().as_secs_f64(),
        },
    ))
}
