//! Weight files (burn's burnpack record) and the ONNX export of a trained world model.
//!
//! The ONNX graph has batch fixed to 1 and a symbolic vertex count `n`: inputs `object [1, G]` and
//! `vertices [1, n, D]`, output `future [1, 9F]` (opset 18, weights embedded).

use std::collections::HashSet;
use std::path::Path;

use burn::module::Module;
use burn::tensor::{Device, Tensor, TensorData};
use burn_onnx::export::{AxisSpec, InputSpec, OnnxExporter};
use onnx_ir::{Message, ModelProto};

use super::network::{WorldModelDims, WorldModelNet};
use super::{WorldModelError, cpu_device};

/// Name of the exported graph's object input `[1, G]`.
pub const INPUT_OBJECT: &str = "object";
/// Name of the exported graph's vertex input `[1, n, D]` (`n` symbolic).
pub const INPUT_VERTICES: &str = "vertices";
/// Name of the exported graph's output `[1, 9F]`.
pub const OUTPUT_FUTURE: &str = "future";

/// Writes the model's weights to `path` (burnpack format).
pub fn save_weights(model: &WorldModelNet, path: &Path) -> Result<(), WorldModelError> {
    model
        .valid()
        .save_file(path)
        .map_err(|e| WorldModelError::Weights(format!("{}: {e}", path.display())))
}

/// Reads weights written by [`save_weights`] into a network of `history`/`future`, in
/// inference form on the CPU device. A file of other sizes is an error.
pub fn load_weights(
    path: &Path,
    history: usize,
    future: usize,
) -> Result<WorldModelNet, WorldModelError> {
    let dims = WorldModelDims::new(history, future)?;
    WorldModelNet::new(dims, &cpu_device(), 0)
        .try_load_file(path)
        .map(|model| model.valid())
        .map_err(|e| WorldModelError::Weights(format!("{}: {e}", path.display())))
}

/// A deterministic sample input pair for tracing: `object [1, G]`, `vertices [1, n, D]`.
fn sample_inputs(dims: WorldModelDims, n: usize, device: &Device) -> (Tensor<2>, Tensor<3>) {
    let g = dims.object_width();
    let d = dims.vertex_width();
    let object = (0..g)
        .map(|i| (i as f32 * 0.37).sin())
        .collect::<Vec<f32>>();
    let vertices = (0..n * d)
        .map(|i| (i as f32 * 0.11).cos())
        .collect::<Vec<f32>>();
    (
        Tensor::from_data(TensorData::new(object, [1, g]), device),
        Tensor::from_data(TensorData::new(vertices, [1, n, d]), device),
    )
}

/// Exports `model` (sizes `history`/`future`, checked against its weights) to ONNX bytes:
/// inputs `object [1, 9H+7]` and `vertices [1, n, 3(H+F)+9]` with `n` symbolic (0 allowed),
/// output `future [1, 9F]`.
pub fn export_onnx(
    model: &WorldModelNet,
    history: usize,
    future: usize,
) -> Result<Vec<u8>, WorldModelError> {
    let dims = WorldModelDims::new(history, future)?;
    if model.dims() != dims {
        return Err(WorldModelError::Shape(format!(
            "model has {:?}, export asked for {dims:?}",
            model.dims()
        )));
    }
    let model = model.valid();
    let device = model.device();
    let specs = [
        InputSpec::new([AxisSpec::Static, AxisSpec::Static]),
        InputSpec::new([AxisSpec::Static, AxisSpec::dynamic("n"), AxisSpec::Static]),
    ];
    let onnx = OnnxExporter::new()
        .export_dynamic(
            &model,
            // 5 and 10 vertices (6 and 11 set entries with the null token): no value that equals
            // a static size (1, 4 heads, 16, 64, G, D, 9F), which would make the axis ambiguous.
            sample_inputs(dims, 5, &device),
            sample_inputs(dims, 10, &device),
            &specs,
            WorldModelNet::forward_export,
        )
        .map_err(|e| WorldModelError::Export(format!("{e:?}")))?;
    rename_boundaries(onnx.as_bytes())
}

/// Renames the graph's two runtime inputs to [`INPUT_OBJECT`], [`INPUT_VERTICES`] and its output
/// to [`OUTPUT_FUTURE`] (burn-onnx names them after tensor ids), everywhere they are referenced.
fn rename_boundaries(bytes: &[u8]) -> Result<Vec<u8>, WorldModelError> {
    let mut model = ModelProto::parse_from_bytes(bytes)
        .map_err(|e| WorldModelError::Export(format!("re-reading the exported model: {e}")))?;
    let graph = model
        .graph
        .as_mut()
        .ok_or_else(|| WorldModelError::Export("exported model has no graph".into()))?;
    let initializers: HashSet<String> = graph.initializer.iter().map(|t| t.name.clone()).collect();
    let inputs: Vec<String> = graph
        .input
        .iter()
        .map(|v| v.name.clone())
        .filter(|name| !initializers.contains(name))
        .collect();
    let outputs: Vec<String> = graph.output.iter().map(|v| v.name.clone()).collect();
    let ([object, vertices], [future]) = (inputs.as_slice(), outputs.as_slice()) else {
        return Err(WorldModelError::Export(format!(
            "expected 2 runtime inputs and 1 output, got inputs {inputs:?} and outputs {outputs:?}"
        )));
    };
    let renames = [
        (object.clone(), INPUT_OBJECT),
        (vertices.clone(), INPUT_VERTICES),
        (future.clone(), OUTPUT_FUTURE),
    ];
    let rename = |name: &mut String| {
        if let Some((_, new)) = renames.iter().find(|(old, _)| old == name) {
            *name = (*new).to_string();
        }
    };
    for value in graph.input.iter_mut().chain(graph.output.iter_mut()) {
        rename(&mut value.name);
    }
    for value in graph.value_info.iter_mut() {
        rename(&mut value.name);
    }
    for node in graph.node.iter_mut() {
        node.input.iter_mut().for_each(rename);
        node.output.iter_mut().for_each(rename);
    }
    model
        .write_to_bytes()
        .map_err(|e| WorldModelError::Export(format!("writing the renamed model: {e}")))
}
