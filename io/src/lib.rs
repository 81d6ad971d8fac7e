//! Native file IO shared by the `interdreamer` CLI and `interdreamer-train`: reading the
//! committed assets (body, objects, contact maps), world-model files and dataset folders, so
//! that each is read one way. The core stays free of IO; this crate never builds for wasm.

pub mod assets;
pub mod dataset;
mod error;
#[cfg(feature = "nn")]
pub mod models;

pub use error::IoError;
