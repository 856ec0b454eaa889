//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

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
