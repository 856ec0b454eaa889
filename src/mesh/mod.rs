//! Triangle meshes: loading, validation and exact geometric queries.
//!
//! Everything inside graspforge is in metres, in the file's own frame (the *object
//! frame*). Loaders convert with [`Units`] and an extra scale factor.

pub mod aoi;
pub mod bvh;
pub mod bvh4;
pub mod caught;
pub mod centre;
pub mod closest_point;
pub mod display;
pub mod load;
pub mod proximity;
pub mod proxy;
pub mod sample;
pub mod segment;
pub mod signed_distance;
pub mod surface;
pub mod triangle;
pub mod validate;

use std::path::{Path, PathBuf};

use glam::Vec3;

pub use aoi::AreaOfInterest;
pub use bvh::{Bvh, BvhNode};
pub use closest_point::ClosestPoint;
pub use display::{DisplayMesh, vertex_normals};
pub use load::{DEMO_OBJECT, HAND_LENGTH_M, HAND_SCALE_M, LoadOptions, LoadReport, Units, load, load_bytes, load_demo};
pub use surface::Surface;
pub use triangle::Feature;

/// An indexed triangle mesh in metres.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    pub positions: Vec<Vec3>,
    pub triangles: Vec<[u32; 3]>,
}

impl Mesh {
    /// The three corners of triangle `t`.
    #[inline]
    pub fn corners(&self, t: usize) -> [Vec3; 3] {
        let [a, b, c] = self.triangles[t];
        [
            self.positions[a as usize],
            self.positions[b as usize],
            self.positions[c as usize],
        ]
    }

    /// Axis-aligned bounds `(min, max)`; `None` for a mesh without vertices.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let first = *self.positions.first()?;
        Some(
            self.positions
                .iter()
                .fold((first, first), |(lo, hi), &p| (lo.min(p), hi.max(p))),
        )
    }

    /// A mesh of the given triangles of `positions`, keeping only the vertices they
    /// use, renumbered in order of first use.
    pub fn compact(positions: &[Vec3], triangles: impl IntoIterator<Item = [u32; 3]>) -> Mesh {
        let mut new_id = vec![u32::MAX; positions.len()];
        let mut out = Mesh::default();
        for tri in triangles {
            let tri = tri.map(|v| {
                let id = &mut new_id[v as usize];
                if *id == u32::MAX {
                    *id = out.positions.len() as u32;
                    out.positions.push(positions[v as usize]);
                }
                *id
            });
            out.triangles.push(tri);
        }
        out
    }

    /// Total surface area in square metres (summed in f64).
    pub fn area(&self) -> f64 {
        (0..self.triangles.len())
            .map(|t| {
                let [a, b, c] = self.corners(t).map(|p| p.as_dvec3());
                0.5 * (b - a).cross(c - a).length()
            })
            .sum()
    }
}

/// What went wrong while reading a mesh file; always names the file.
#[derive(Debug, thiserror::Error)]
#[error("cannot load mesh '{}': {kind}", path.display())]
pub struct MeshError {
    pub path: PathBuf,
    pub kind: MeshErrorKind,
}

impl MeshError {
    pub fn new(path: &Path, kind: MeshErrorKind) -> Self {
        Self {
            path: path.to_path_buf(),
            kind,
        }
    }
}

/// The problem itself, without the file name.
#[derive(Debug, thiserror::Error)]
pub enum MeshErrorKind {
    #[error("{0}")]
    Io(#[from] std::io::Error),
    #[error("the file is empty")]
    Empty,
    #[error("unknown mesh format '{0}' (expected .obj, .ply, .stl, .gltf or .glb)")]
    UnknownFormat(String),
    #[error("malformed {format} file: {detail}")]
    Malformed { format: &'static str, detail: String },
    #[error("vertex {vertex} has a non-finite coordinate ({value})")]
    NonFinite { vertex: usize, value: f32 },
    #[error("triangle {triangle} refers to vertex {index}, but the file has only {vertices} vertices")]
    IndexOutOfRange {
        triangle: usize,
        index: u64,
        vertices: usize,
    },
    #[error("the file holds no triangles")]
    NoTriangles,
    #[error("all {0} triangles have zero area")]
    AllDegenerate(usize),
    #[error("invalid scale {0}: it must be a positive finite number")]
    BadScale(f64),
}

pub(crate) fn malformed(format: &'static str, detail: impl Into<String>) -> MeshErrorKind {
    MeshErrorKind::Malformed {
        format,
        detail: detail.into(),
    }
}
