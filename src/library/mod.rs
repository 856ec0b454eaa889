//! Grasp libraries: one object's grasps ([`object`]: load, crop, simplify, synthesize,
//! records, scenes and thumbnails) and many objects' ([`bulk`]: folders and manifests,
//! per-object atomic commits, resume, shards, merge).

pub mod bulk;
pub mod object;
