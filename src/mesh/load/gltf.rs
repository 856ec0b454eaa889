//! glTF 2.0 (`.gltf` with its buffers, or binary `.glb`): every triangle primitive of
//! every mesh node in the default scene (or the first scene), node transforms applied.
//! Images are not decoded: geometry is all that is needed.

use std::path::Path;

use glam::{Mat4, Vec3};

use super::raw::RawMesh;
use crate::mesh::{MeshErrorKind, malformed};

pub(super) fn parse(path: &Path, bytes: &[u8]) -> Result<RawMesh, MeshErrorKind> {
    // The gltf crate validates references but panics on some hostile files (an
    // attribute's accessor that does not exist, an accessor range past its buffer):
    // such a panic is caught, silently, and reported as the file's error.
    crate::mesh::caught::caught(|| {
        let gltf = gltf::Gltf::from_slice(bytes).map_err(|e| malformed("glTF", e.to_string()))?;
        let base = path.parent().unwrap_or(Path::new("."));
        let buffers = gltf::import_buffers(&gltf.document, Some(base), gltf.blob.clone())
            .map_err(|e| malformed("glTF", format!("buffers: {e}")))?;
        collect(&gltf.document, &buffers)
    })
    .unwrap_or_else(|| {
        Err(malformed(
            "glTF",
            "a reference or accessor range that does not fit the file (the glTF reader gave up on it)",
        ))
    })
}

fn collect(document: &gltf::Document, buffers: &[gltf::buffer::Data]) -> Result<RawMesh, MeshErrorKind> {
    let scene = document
        .default_scene()
        .or_else(|| document.scenes().next())
        .ok_or_else(|| malformed("glTF", "the file has no scene"))?;
    let mut raw = RawMesh::default();
    let mut walk = Walk {
        skipped_modes: 0,
        visited: vec![false; document.nodes().len()],
    };
    for node in scene.nodes() {
        visit(&node, Mat4::IDENTITY, buffers, &mut raw, &mut walk, 0)?;
    }
    let skipped_modes = walk.skipped_modes;
    if skipped_modes > 0 {
        raw.warnings
            .push(format!("{skipped_modes} primitive(s) of points or lines were ignored"));
    }
    Ok(raw)
}

/// Checks that a primitive's attributes and indices have the component types and
/// shapes glTF 2.0 allows (POSITION and NORMAL: float VEC3; JOINTS_0: unsigned byte or
/// short VEC4; WEIGHTS_0: float or normalized unsigned byte or short VEC4; indices:
/// unsigned scalars), so that reading them cannot reach the gltf crate's
/// `unreachable!` on a type it does not expect.
pub fn check_primitive(primitive: &gltf::Primitive) -> Result<(), String> {
    use gltf::accessor::{DataType as T, Dimensions as D};
    use gltf::mesh::Semantic;
    for (semantic, accessor) in primitive.attributes() {
        let (ty, dims) = (accessor.data_type(), accessor.dimensions());
        let ok = match &semantic {
            Semantic::Positions | Semantic::Normals => ty == T::F32 && dims == D::Vec3,
            Semantic::Joints(_) => matches!(ty, T::U8 | T::U16) && dims == D::Vec4,
            Semantic::Weights(_) => matches!(ty, T::F32 | T::U8 | T::U16) && dims == D::Vec4,
            Semantic::Tangents => ty == T::F32 && dims == D::Vec4,
            Semantic::Colors(_) => matches!(ty, T::F32 | T::U8 | T::U16) && matches!(dims, D::Vec3 | D::Vec4),
            Semantic::TexCoords(_) => matches!(ty, T::F32 | T::U8 | T::U16) && dims == D::Vec2,
        };
        if !ok {
            return Err(format!(
                "attribute {semantic:?} of accessor {} is {ty:?} {dims:?}, which glTF does not allow",
                accessor.index()
            ));
        }
    }
    if let Some(a) = primitive.indices()
        && !(matches!(a.data_type(), T::U8 | T::U16 | T::U32) && a.dimensions() == D::Scalar)
    {
        return Err(format!(
            "the indices (accessor {}) are {:?} {:?}, not unsigned scalars",
            a.index(),
            a.data_type(),
            a.dimensions()
        ));
    }
    Ok(())
}

/// The most vertices (and triangles) a glTF file may give: a node tree may place one
/// mesh many times, so the output is bounded here, not by the file's size.
pub const MAX_VERTICES: usize = 20_000_000;

struct Walk {
    skipped_modes: usize,
    /// Nodes already placed: in glTF each node has at most one parent, so a node
    /// reached twice (a DAG, which would multiply the work without end) is an error.
    visited: Vec<bool>,
}

fn visit(
    node: &gltf::Node,
    parent: Mat4,
    buffers: &[gltf::buffer::Data],
    raw: &mut RawMesh,
    walk: &mut Walk,
    depth: usize,
) -> Result<(), MeshErrorKind> {
    if depth > 64 {
        return Err(malformed(
            "glTF",
            "the node hierarchy is deeper than 64 levels (a cycle?)",
        ));
    }
    match walk.visited.get_mut(node.index()) {
        Some(seen) if !*seen => *seen = true,
        _ => {
            return Err(malformed(
                "glTF",
                format!(
                    "node {} is reached twice: a glTF node has at most one parent and a scene lists each root once",
                    node.index()
                ),
            ));
        }
    }
    let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
    if let Some(mesh) = node.mesh() {
        for primitive in mesh.primitives() {
            use gltf::mesh::Mode;
            let mode = primitive.mode();
            if !matches!(mode, Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan) {
                walk.skipped_modes += 1;
                continue;
            }
            check_primitive(&primitive).map_err(|e| malformed("glTF", e))?;
            let reader = primitive.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
            let Some(positions) = reader.read_positions() else {
                return Err(malformed(
                    "glTF",
                    format!("a primitive of mesh {} has no POSITION", mesh.index()),
                ));
            };
            let base = raw.positions.len() as u64;
            if raw.positions.len() + positions.len() > MAX_VERTICES {
                return Err(malformed(
                    "glTF",
                    format!("the scene places more than {MAX_VERTICES} vertices"),
                ));
            }
            raw.positions
                .extend(positions.map(|p| world.transform_point3(Vec3::from_array(p))));
            let count = raw.positions.len() as u64 - base;
            // The index count the accessor claims, checked before anything is read.
            let claimed = primitive.indices().map_or(count as usize, |a| a.count());
            if raw.triangles.len().saturating_add(claimed) > MAX_VERTICES {
                return Err(malformed(
                    "glTF",
                    format!("the scene places more than {MAX_VERTICES} triangles"),
                ));
            }
            let indices: Vec<u64> = match reader.read_indices() {
                Some(ix) => ix.into_u32().map(|i| i as u64).collect(),
                None => (0..count).collect(),
            };
            let tris: Vec<[u64; 3]> = match mode {
                Mode::Triangles => indices.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect(),
                Mode::TriangleStrip => (2..indices.len())
                    .map(|i| {
                        if i % 2 == 0 {
                            [indices[i - 2], indices[i - 1], indices[i]]
                        } else {
                            [indices[i - 1], indices[i - 2], indices[i]]
                        }
                    })
                    .collect(),
                _ => (2..indices.len())
                    .map(|i| [indices[0], indices[i - 1], indices[i]])
                    .collect(),
            };
            if let Some(&bad) = indices.iter().find(|&&i| i >= count) {
                return Err(malformed(
                    "glTF",
                    format!(
                        "mesh {} has index {bad} but its primitive has only {count} vertices",
                        mesh.index()
                    ),
                ));
            }
            // Indices are local to their primitive; a mirroring transform flips the
            // winding, so swap two corners to keep faces outward.
            let mirrored = world.determinant() < 0.0;
            raw.triangles.extend(tris.into_iter().map(|[a, b, c]| {
                if mirrored {
                    [base + a, base + c, base + b]
                } else {
                    [base + a, base + b, base + c]
                }
            }));
        }
    }
    for child in node.children() {
        visit(&child, world, buffers, raw, walk, depth + 1)?;
    }
    Ok(())
}
