//! What graspforge writes and reads: grasp records, one JSON object per line.

pub mod bulk;
pub mod gltf_export;
pub mod npy;
pub mod object;
pub mod record;

pub use record::{GraspRecord, RecordError, read_records};
