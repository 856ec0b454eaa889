//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use glam::Vec3;
use graspforge::mesh::Mesh;

/// A file of the shared data set: `../shared` beside the repository, or the folder
/// named by `GRASPFORGE_SHARED`.
pub fn shared(rel: &str) -> PathBuf {
    let root = std::env::var_os("GRASPFORGE_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared"));
    assert!(
        root.join("README.md").is_file(),
        "the tests read the shared data set, expected at {} (set GRASPFORGE_SHARED to its folder)",
        root.display()
    );
    root.join(rel)
}

/// An axis-aligned box centred on the origin, faces outward.
pub fn cuboid(h: Vec3) -> Mesh {
    let positions = (0..8)
        .map(|i| {
            Vec3::new(
                if i & 1 == 0 { -h.x } else { h.x },
                if i & 2 == 0 { -h.y } else { h.y },
                if i & 4 == 0 { -h.z } else { h.z },
            )
        })
        .collect();
    let q = |a, b, c, d| [[a, b, c], [a, c, d]];
    let triangles = [
        q(0, 2, 3, 1),
        q(4, 5, 7, 6),
        q(0, 1, 5, 4),
        q(2, 6, 7, 3),
        q(0, 4, 6, 2),
        q(1, 3, 7, 5),
    ]
    .concat();
    Mesh { positions, triangles }
}
