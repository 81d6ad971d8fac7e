//! Autoregressive rollout: predict F frames, keep the first [`STEP_FRAMES`], append them to the
//! object's history and predict again.

use super::features::{decode_future, encode_step};
use super::points::ActionPoints;
use super::{ModelShape, STEP_FRAMES, StepInput, WorldError};
use crate::geometry::RigidTransform;
use crate::object::ObjectModel;

/// Errors from a rollout.
#[derive(Debug, thiserror::Error)]
pub enum RolloutError {
    /// Encoding or decoding failed.
    #[error(transparent)]
    World(#[from] WorldError),
    /// The network failed to run.
    #[error("world model inference: {0}")]
    Inference(String),
    /// Not enough known past for any model given.
    #[error("rollout needs at least {needed} known object poses, got {got}")]
    History {
        /// The smallest history among the models.
        needed: usize,
        /// Poses given.
        got: usize,
    },
}

/// Anything that maps a step's inputs to its `[9F]` output: the ONNX models, or a network in
/// training.
pub trait StepPredictor {
    /// The window this predictor was trained for.
    fn shape(&self) -> ModelShape;
    /// Runs one step (batch 1).
    fn predict(&self, input: &StepInput) -> Result<Vec<f32>, RolloutError>;
}

/// Rolls the object forward from frame `start` for `frames` frames. `known` holds the object's
/// poses at frames `start + 1 - known.len() ..= start` (oldest first). While fewer than the
/// rollout model's H poses are known, `initial` (the H = 1 model) predicts. Returns the poses of
/// frames `start + 1 ..= start + frames`.
pub fn rollout(
    initial: Option<&dyn StepPredictor>,
    model: &dyn StepPredictor,
    object: &ObjectModel,
    points: &ActionPoints,
    known: &[RigidTransform],
    start: usize,
    frames: usize,
) -> Result<Vec<RigidTransform>, RolloutError> {
    let mut history: Vec<RigidTransform> = known.to_vec();
    let mut predicted = Vec::with_capacity(frames);
    let mut t = start;
    while predicted.len() < frames {
        let step: &dyn StepPredictor = if history.len() >= model.shape().history {
            model
        } else {
            match initial {
                Some(i) if history.len() >= i.shape().history => i,
                _ => {
                    return Err(RolloutError::History {
                        needed: initial
                            .map(|i| i.shape().history)
                            .unwrap_or(model.shape().history),
                        got: history.len(),
                    });
                }
            }
        };
        let shape = step.shape();
        let past = &history[history.len() - shape.history..];
        let input = encode_step(shape, object, points, past, t)?;
        let output = step.predict(&input)?;
        let future = decode_future(shape, &input.world_from_prior, &output)?;
        let keep = STEP_FRAMES.min(frames - predicted.len()).min(future.len());
        if keep == 0 {
            break;
        }
        for pose in future.into_iter().take(keep) {
            history.push(pose);
            predicted.push(pose);
        }
        t += keep;
    }
    Ok(predicted)
}
