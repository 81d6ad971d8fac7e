//! World-model files: `world_<variant>_h4f12.onnx` (the rollout model) and, where trained,
//! `world_<variant>_h1f15.onnx` (the initial model), loaded into the core's `nn` runtime.

use std::path::Path;

use interdreamer_core::nn::OnnxModel;
use interdreamer_core::pipeline::WorldModels;
use interdreamer_core::world::{ActionVariant, ModelShape, StepPredictor};

use crate::error::{IoError, read};

/// Loads one ONNX world model of `shape`.
pub fn load_model(path: &Path, shape: ModelShape) -> Result<OnnxModel, IoError> {
    OnnxModel::from_bytes(&read(path)?, shape).map_err(|e| IoError::decode(path, e))
}

/// The loaded models of one variant.
pub struct VariantModels {
    pub variant: ActionVariant,
    pub initial: Option<OnnxModel>,
    pub rollout: OnnxModel,
}

impl VariantModels {
    /// Loads the variant's rollout model from `models` (an error if it is missing) and its
    /// initial model if there is one.
    pub fn load(models: &Path, variant: ActionVariant) -> Result<Self, IoError> {
        let path = |shape: ModelShape| models.join(format!("{}.onnx", variant.model_stem(shape)));
        let rollout_path = path(ModelShape::ROLLOUT);
        if !rollout_path.is_file() {
            return Err(IoError::Missing(format!(
                "no rollout model {}.onnx in {}",
                variant.model_stem(ModelShape::ROLLOUT),
                models.display()
            )));
        }
        let initial_path = path(ModelShape::INITIAL);
        Ok(VariantModels {
            variant,
            initial: initial_path
                .is_file()
                .then(|| load_model(&initial_path, ModelShape::INITIAL))
                .transpose()?,
            rollout: load_model(&rollout_path, ModelShape::ROLLOUT)?,
        })
    }

    /// The models as the pipeline takes them.
    pub fn world_models(&self) -> WorldModels<'_> {
        WorldModels {
            variant: self.variant,
            initial: self.initial.as_ref().map(|m| m as &dyn StepPredictor),
            rollout: &self.rollout,
        }
    }
}
