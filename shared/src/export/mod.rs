//! Exports of a sequence for other tools: GLB (the skinned, animated human and the animated
//! object, [`glb`]), BVH (the human, [`bvh`]) and an SMPL-style `.npz` (poses, translation and
//! the object's path, [`npz`]).

pub mod bvh;
pub mod glb;
pub mod npz;

pub use bvh::sequence_to_bvh;
pub use glb::{ExportError, sequence_to_glb};
pub use npz::sequence_to_npz;
