//! What graspforge writes and reads besides meshes and models: grasp records (JSON
//! Lines), NumPy arrays, glTF scenes, BVH motions, MANO parameters, and files written
//! atomically.

pub mod atomic;
pub mod bvh;
pub mod export;
pub mod gltf;
pub mod hand_glb;
pub mod mano;
pub mod npy;
pub mod records;
pub mod rig;

pub use atomic::{write_atomically, write_records_atomically};
pub use records::{GraspRecord, RecordError, read_records};
