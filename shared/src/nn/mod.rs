//! The crate's neural networks: the world model's ONNX networks through a small wrapper over
//! tract-onnx (parse and optimise once, then run steps; nothing else in the crate sees tract), and
//! the sentence encoder that reads unknown verbs ([`sentence`], plain matrix products).
//!
//! A world-model network has two inputs, `object` `[1, 9H + 7 + 9F]` and `vertices` `[1, N, 3(H + F) + 9]` with N
//! symbolic (N = 0 allowed), and one output `future` `[1, 9F]` (see [`crate::world`]).

pub mod sentence;
pub mod wordpiece;

use std::sync::Arc;

use tract_onnx::prelude::*;

use crate::world::{ModelShape, RolloutError, StepInput, StepPredictor};

/// The environment variable tract reads (once, at its first use) to edit the instruction sets
/// its kernels may use.
pub const CPU_ISA_VAR: &str = "TRACT_CPU_ISA";

/// The [`CPU_ISA_VAR`] value that keeps tract on its generic (portable Rust) kernels on this
/// architecture, `None` where that is not known to be possible.
///
/// The web build has no SIMD kernels (it is built without `simd128`), so it runs tract's
/// generic kernels; with this setting a native build runs the same code and the world model's
/// outputs, and so whole generated sequences, are bit-identical natively and in the browser.
/// The core reads no environment: binaries set it before they load a model.
pub fn portable_cpu_isa() -> Option<&'static str> {
    if cfg!(target_arch = "x86_64") {
        Some("-avx,-avx2,-fma,-f16c,-avx512f,-avx512vnni,-avx512fp16,-avxvnni,-amx-int8,-amx-bf16")
    } else {
        None
    }
}

/// The largest ONNX file accepted (bytes); the committed models are under 1 MB.
pub const MAX_MODEL_BYTES: usize = 16 << 20;

/// Errors from loading or running a network.
#[derive(Debug, thiserror::Error)]
pub enum NnError {
    /// The file is too large to be one of our models.
    #[error("ONNX model is {0} bytes, over the {MAX_MODEL_BYTES}-byte limit")]
    TooLarge(usize),
    /// The file does not parse as a model (tract could not parse, type or optimise an ONNX
    /// graph; a safetensors file is malformed or lacks a tensor).
    #[error("model does not load: {0}")]
    Load(String),
    /// The model's inputs, outputs or tensors do not have the expected shape.
    #[error("model shape: {0}")]
    Shape(String),
    /// Inference failed.
    #[error("ONNX inference: {0}")]
    Run(String),
}

/// A world-model network, optimised for batch 1 and any number of vertices.
#[derive(Debug, Clone)]
pub struct OnnxModel {
    shape: ModelShape,
    plan: Arc<TypedRunnableModel>,
}

impl OnnxModel {
    /// Parses `bytes` (an ONNX protobuf) as a model of `shape`, and optimises it once.
    pub fn from_bytes(bytes: &[u8], shape: ModelShape) -> Result<OnnxModel, NnError> {
        if bytes.len() > MAX_MODEL_BYTES {
            return Err(NnError::TooLarge(bytes.len()));
        }
        let load = |e: TractError| NnError::Load(format!("{e:#}"));
        let mut reader = bytes;
        let mut model = tract_onnx::onnx()
            .model_for_read(&mut reader)
            .map_err(load)?;
        if model.inputs.len() != 2 || model.outputs.len() != 1 {
            return Err(NnError::Shape(format!(
                "expected 2 inputs and 1 output, found {} and {}",
                model.inputs.len(),
                model.outputs.len()
            )));
        }
        let n = model.symbols.sym("N");
        model
            .set_input_fact(0, f32::fact([1usize, shape.object_features()]).into())
            .map_err(load)?;
        model
            .set_input_fact(
                1,
                f32::fact(&[1.to_dim(), n.into(), shape.vertex_features().to_dim()]).into(),
            )
            .map_err(load)?;
        let plan = model
            .into_optimized()
            .and_then(|m| m.into_runnable())
            .map_err(load)?;
        let model = OnnxModel { shape, plan };
        // One run on N = 0 checks the output width now rather than at the first step.
        let probe = model.run(&vec![0.0; shape.object_features()], &[], 0)?;
        if probe.len() != shape.outputs() {
            return Err(NnError::Shape(format!(
                "output holds {} values, expected {}",
                probe.len(),
                shape.outputs()
            )));
        }
        Ok(model)
    }

    /// The window this model was built for.
    pub fn shape(&self) -> ModelShape {
        self.shape
    }

    /// Runs one step: `object` `[9H + 7 + 9F]`, `vertices` `[n, 3(H + F) + 9]` row-major. Returns
    /// the `[9F]` output.
    pub fn run(&self, object: &[f32], vertices: &[f32], n: usize) -> Result<Vec<f32>, NnError> {
        let g = self.shape.object_features();
        let d = self.shape.vertex_features();
        if object.len() != g || vertices.len() != n * d {
            return Err(NnError::Shape(format!(
                "inputs hold {} and {} values, expected {g} and {}",
                object.len(),
                vertices.len(),
                n * d
            )));
        }
        let run = |e: TractError| NnError::Run(format!("{e:#}"));
        let object = Tensor::from_shape(&[1, g], object).map_err(run)?;
        let vertices = Tensor::from_shape(&[1, n, d], vertices).map_err(run)?;
        let outputs = self
            .plan
            .run(tvec![object.into_tvalue(), vertices.into_tvalue()])
            .map_err(run)?;
        let first = outputs
            .first()
            .ok_or_else(|| NnError::Run("no output".into()))?;
        let view = first.to_plain_array_view::<f32>().map_err(run)?;
        Ok(view.iter().copied().collect())
    }
}

impl StepPredictor for OnnxModel {
    fn shape(&self) -> ModelShape {
        self.shape
    }

    fn predict(&self, input: &StepInput) -> Result<Vec<f32>, RolloutError> {
        self.run(&input.object, &input.vertices, input.n)
            .map_err(|e| RolloutError::Inference(e.to_string()))
    }
}
