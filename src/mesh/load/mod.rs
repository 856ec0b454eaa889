//! Mesh file loaders: OBJ, PLY, STL and glTF 2.0 / GLB, all into metres.

mod gltf;
mod obj;
mod ply;
mod stl;

use std::path::Path;
use std::time::Instant;

use glam::Vec3;

use super::validate;
use super::{Mesh, MeshError, MeshErrorKind};

/// The length unit a mesh file is written in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Units {
    Mm,
    Cm,
    #[default]
    M,
    In,
}

impl Units {
    /// Metres per file unit.
    pub fn metres(self) -> f64 {
        match self {
            Units::Mm => 1e-3,
            Units::Cm => 1e-2,
            Units::M => 1.0,
            Units::In => 0.0254,
        }
    }
}

/// How to read a mesh: the file's unit and an extra uniform scale.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoadOptions {
    pub units: Units,
    pub scale: f64,
}

impl Default for LoadOptions {
    fn default() -> Self {
        Self {
            units: Units::M,
            scale: 1.0,
        }
    }
}

impl LoadOptions {
    /// The factor that takes file coordinates to metres.
    pub fn factor(&self) -> f64 {
        self.units.metres() * self.scale
    }
}

/// What loading found besides the mesh itself.
#[derive(Clone, Debug, serde::Serialize)]
pub struct LoadReport {
    pub format: &'static str,
    /// Triangles after polygons were triangulated, before degenerate ones were dropped.
    pub input_triangles: usize,
    /// Zero-area triangles (repeated corners or collinear ones) that were dropped.
    pub degenerate_removed: usize,
    /// Vertices at bit-identical positions that were merged (STL and glTF split them per face or seam).
    pub duplicate_vertices_merged: usize,
    /// Things the user should know that did not stop loading (a missing .mtl, suspicious units).
    pub warnings: Vec<String>,
    pub load_seconds: f64,
}

/// A mesh as a loader hands it over: polygons already triangulated, indices unchecked.
#[derive(Default)]
pub(crate) struct RawMesh {
    pub positions: Vec<Vec3>,
    pub triangles: Vec<[u64; 3]>,
    pub warnings: Vec<String>,
}

impl RawMesh {
    /// Fan-triangulates one polygon; polygons with fewer than three corners are ignored.
    pub fn push_polygon(&mut self, corners: &[u64]) {
        for i in 1..corners.len().saturating_sub(1) {
            self.triangles.push([corners[0], corners[i], corners[i + 1]]);
        }
    }
}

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
    let input_triangles = raw.triangles.len();
    let mut warnings = raw.warnings.clone();
    let finished = validate::finish(raw, factor).map_err(err)?;
    warnings.extend(validate::unit_warnings(&finished.mesh, options));
    Ok((
        finished.mesh,
        LoadReport {
            format,
            input_triangles,
            degenerate_removed: finished.degenerate_removed,
            duplicate_vertices_merged: finished.duplicates_merged,
            warnings,
            load_seconds: start.elapsed().as_secs_f64(),
        },
    ))
}
