//! The learned world model of InterDreamer (NeurIPS 2024, section 3.3): a network that predicts
//! the object's next `F` poses from its last `H` poses, its size, the floor plane and the set of
//! human vertices near it ([`network`]), its training loop over plain `f32` buffers ([`fit`]),
//! weight files and the ONNX export that the core runs with tract ([`export`]).
//!
//! # Tensor contract (batch 1 at inference, all values already normalised by the caller)
//! - `object`: `[1, G]` with `G = 9*H + 7` (object past states, object size, floor plane);
//! - `vertices`: `[1, N, D]` with `D = 3*(H+F) + 9`, `N >= 0` (per-vertex features);
//! - `future`: `[1, 9*F]` (per future frame: 6D rotation then translation, flat).
//!
//! Burn (CPU backend `NdArray`) stays in this crate: never in the core, the server or the wasm build.

pub mod export;
pub mod fit;
pub mod network;

pub use export::{export_onnx, load_weights, save_weights};
pub use fit::{
    EpochLog, FitConfig, FitHooks, FitResult, LrSchedule, Redraw, Selection, StopReason,
    WorldSample, cosine_learning_rate, fit, fit_with, predict,
};
pub use network::{HEADS, LATENT, WorldModelDims, WorldModelNet};

/// The burn CPU device used for training and inference (burn's `NdArray` backend, deprecated
/// in burn 0.22 in favour of `Flex` but the one measured here).
#[allow(deprecated)]
pub fn cpu_device() -> burn::tensor::Device {
    burn::tensor::Device::ndarray()
}

/// Errors of the world model: bad shapes or configuration, weight files, export and readback.
#[derive(Debug, thiserror::Error)]
pub enum WorldModelError {
    /// A buffer or configuration does not match the tensor contract.
    #[error("world model shape: {0}")]
    Shape(String),
    /// A training configuration value is out of range.
    #[error("world model config: {0}")]
    Config(String),
    /// Rolling a sequence out with the network failed (features, inference or data).
    #[error("world model rollout: {0}")]
    Rollout(String),
    /// `fit` was given no training samples.
    #[error("world model: no training samples")]
    NoTrainingData,
    /// The loss became NaN or infinite.
    #[error("world model: training diverged at epoch {epoch} (loss {loss})")]
    Diverged {
        /// The epoch (0-based) in which the loss stopped being finite.
        epoch: usize,
        /// The non-finite loss value.
        loss: f32,
    },
    /// Reading a tensor back from the backend failed.
    #[error("world model tensor readback: {0}")]
    Readback(String),
    /// Saving or loading a weights file failed.
    #[error("world model weights file: {0}")]
    Weights(String),
    /// burn-onnx could not export the graph, or the exported protobuf could not be rewritten.
    #[error("world model ONNX export: {0}")]
    Export(String),
}
