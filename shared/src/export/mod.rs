//! Exports of a sequence for other tools: GLB (the skinned, animated human and the animated
//! object, [`glb`]).

pub mod glb;

pub use glb::{ExportError, sequence_to_glb};
