//! What can go wrong reading a hand.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum HandError {
    #[error("cannot read hand file {path}: {source}")]
    Read { path: PathBuf, source: std::io::Error },
    #[error("hand file {path} is not a valid hand: {message}")]
    Invalid { path: PathBuf, message: String },
    #[error(
        "unknown hand \"{0}\": use default-right, default-left, or the path of a hand file (.json) or a glTF hand (.glb, .gltf)"
    )]
    Unknown(String),
}
