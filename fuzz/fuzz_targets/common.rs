//! What every fuzz target shares: the input written to a file of this process (the
//! readers take paths, as the CLI gives them).

use std::path::PathBuf;

/// Writes `data` to a file named `name` in this process's folder and returns its path.
pub fn file(name: &str, data: &[u8]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("graspforge-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temporary folder");
    let path = dir.join(name);
    std::fs::write(&path, data).expect("a temporary file");
    path
}
