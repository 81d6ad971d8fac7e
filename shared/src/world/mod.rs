//! The world model (paper section 3.3): how the object moves next, predicted from its own past
//! states and from the human points that act on it.
//!
//! This module is the network's contract and everything around it that is not the network:
//! - [`ModelShape`]: how many past (H) and future (F) frames a model sees and predicts, and so the
//!   sizes of its inputs and output;
//! - [`points`]: the human "action points" of each [`ActionVariant`] (contact-mesh vertices,
//!   surface markers, joints) in the world frame for every frame of a motion;
//! - [`features`]: the canonical frame (the object's last known pose), contact-vertex
//!   selection and the encoding of one step's inputs and targets;
//! - [`prior`]: the kinematic prior, where the object would go if it kept moving with the
//!   points attached to it; the network predicts the object relative to it;
//! - [`rotation6d`]: the continuous 6D rotation representation the network outputs;
//! - [`rollout`]: autoregressive prediction of an object trajectory with any [`StepPredictor`]
//!   (the ONNX models through [`crate::nn`], or a trained network in the `train` crate).
//!
//! Tensor layout of one step (batch 1):
//! - `object`: `[1, 9H + 7 + 9F]`: for each past frame (oldest first) `canonical_from_object` as
//!   6D rotation then translation × [`TRANSLATION_SCALE`]; then the object's bounding-box size
//!   (metres); then the world up axis in the canonical frame and the canonical origin's height
//!   above the floor (metres); then for each future frame the prior's `canonical_from_prior`
//!   ([`prior`]), encoded like the past poses.
//! - `vertices`: `[1, N, 3(H + F) + 9]`: per action point, its canonical-frame positions over
//!   the H past and F future frames (× [`TRANSLATION_SCALE`], the unit of the output
//!   translations, so that following a vertex is an identity map); its rest (T-pose) coordinates
//!   (metres); the vector from it to the closest object surface point at the last known frame
//!   (× [`TRANSLATION_SCALE`]); and its velocity relative to that object point (m/s ×
//!   [`VELOCITY_SCALE`]). `N = 0` is valid.
//! - `future`: `[1, 9F]`: for each future frame `prior_from_object` (the object relative to the
//!   step's prior pose for that frame, [`prior`]) as 6D rotation then translation ×
//!   [`TRANSLATION_SCALE`]. With nothing attached the prior is the canonical frame.

pub mod bench;
pub mod eval;
pub mod features;
pub mod points;
pub mod prior;
pub mod rollout;
pub mod rotation6d;

pub use features::{StepInput, decode_future, encode_step, encode_target};
pub use points::ActionPoints;
pub use rollout::{RolloutError, StepPredictor, rollout};

use serde::{Deserialize, Serialize};

/// Output translations (and past object translations and action-point positions) are in
/// decimetres, so that one
/// centimetre of error weighs about as much as 0.1 of a 6D rotation entry.
pub const TRANSLATION_SCALE: f32 = 10.0;
/// Velocities enter the features in units of 10 m/s.
pub const VELOCITY_SCALE: f32 = 0.1;
/// A human vertex is a contact-vertex candidate within this distance of the object (metres,
/// |SDF| in any of the past frames, the paper's δ1, or to the last known pose in a future frame
/// of the known human motion: [`CONTACT_SELECTION`]). Wider than the 2 cm at which the prior
/// attaches a vertex ([`prior::ATTACH_RADIUS`]), so that a rollout that puts the object a few
/// centimetres off still shows the hands that hold it: at 5 cm the shown set emptied as the
/// rollout drifted, and the object was dropped (docs/world-model.md, "Where contact vertices lose").
pub const CONTACT_RADIUS: f32 = 0.10;
/// Selected contact vertices are at least this far apart (metres): the paper's δ2.
pub const CONTACT_SPACING: f32 = 0.025;
/// At most this many contact vertices per step.
pub const MAX_CONTACT_VERTICES: usize = 64;
/// What a network's outputs are relative to, as written in model cards: `prior`, each future
/// frame's kinematic prior pose ([`prior`]). (Models before the prior output `canonical` poses,
/// relative to the last known pose, and are not compatible.)
pub const OUTPUT_FRAME: &str = "prior";
/// Which contact vertices a step shows the network, as written in model cards:
/// `past_or_arriving`, the paper's (near the object in a past frame) and the arriving ones (near
/// its last known pose in a future frame), one nearest-first order ([`features`]). (Models
/// trained on the paper's alone, before, see different rows and are not compatible.)
pub const CONTACT_SELECTION: &str = "past_or_arriving";
/// Predicted frames used from each step (the paper's m).
pub const STEP_FRAMES: usize = 4;

/// Past and future window of a world model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ModelShape {
    /// Past object states seen (H), the last one being the canonical frame.
    pub history: usize,
    /// Future frames predicted (F).
    pub future: usize,
}

impl ModelShape {
    /// The initial-step model: from the object's state at first contact.
    pub const INITIAL: ModelShape = ModelShape {
        history: 1,
        future: 15,
    };
    /// The rollout model.
    pub const ROLLOUT: ModelShape = ModelShape {
        history: 4,
        future: 12,
    };

    /// Width of the `object` input: `9H + 7 + 9F`.
    pub fn object_features(&self) -> usize {
        9 * self.history + 7 + 9 * self.future
    }

    /// Width of one row of the `vertices` input: `3(H + F) + 9`.
    pub fn vertex_features(&self) -> usize {
        3 * (self.history + self.future) + 9
    }

    /// Width of the `future` output: `9F`.
    pub fn outputs(&self) -> usize {
        9 * self.future
    }
}

/// What the model is told about the human (the paper's Table 1 ablation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActionVariant {
    /// (i) Nothing: only the object's past (N = 0 always).
    NoAction,
    /// (ii) A fixed set of body-surface markers (InterDiff's action representation).
    Markers,
    /// (iii) The raw human motion: the 24 joint positions.
    RawMotion,
    /// (iv) Ours: the contact-mesh vertices near the object, kept apart.
    ContactVertices,
}

impl ActionVariant {
    /// All variants, in the paper's table order.
    pub const ALL: [ActionVariant; 4] = [
        ActionVariant::NoAction,
        ActionVariant::Markers,
        ActionVariant::RawMotion,
        ActionVariant::ContactVertices,
    ];

    /// The id used in file names, CLI flags and JSON (`no_action`, `markers`, `raw_motion`,
    /// `contact_vertices`).
    pub fn id(self) -> &'static str {
        match self {
            ActionVariant::NoAction => "no_action",
            ActionVariant::Markers => "markers",
            ActionVariant::RawMotion => "raw_motion",
            ActionVariant::ContactVertices => "contact_vertices",
        }
    }

    /// The file stem of this variant's model of `shape`, `world_<id>_h<H>f<F>` (the product's
    /// file; a further seed appends `_seed<S>`): what the trainer writes and every loader reads.
    pub fn model_stem(self, shape: ModelShape) -> String {
        format!("world_{}_h{}f{}", self.id(), shape.history, shape.future)
    }

    /// The variant with this [`Self::id`].
    pub fn from_id(id: &str) -> Option<ActionVariant> {
        Self::ALL.into_iter().find(|v| v.id() == id)
    }
}

/// Errors from encoding or decoding world-model tensors.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum WorldError {
    /// A frame index or window is outside the data given.
    #[error("world model: {0}")]
    Window(String),
    /// A tensor has the wrong length.
    #[error("world model: {what} holds {actual} values, expected {expected}")]
    Shape {
        /// Which tensor.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        actual: usize,
    },
    /// The network gave NaN, infinity or a degenerate rotation.
    #[error("world model: the prediction is not finite or not a rotation (frame {frame})")]
    NotFinite {
        /// Future frame index within the step.
        frame: usize,
    },
    /// Body skinning failed.
    #[error("world model: {0}")]
    Body(String),
}
