//! The paper's "interaction prediction" evaluation: given the true past of the object and the
//! true human motion, roll the object forward and score it against the recorded (physics) truth.
//! Metrics follow InterDiff's code (see the module docs of [`crate::metrics`]):
//! - translation error: mean L2 distance of the object's centroid, millimetres. InterDiff
//!   measures the object's translation on BEHAVE, whose templates are centred on their centroid;
//!   our object frame has its origin at the bottom (see [`crate::object`]), and the distance of
//!   that origin also counts a rotation error times the object's height (a rolling yoga ball's
//!   origin swings 0.65 m up and down around the ball);
//! - rotation error: mean L1 norm of the quaternion difference, the smaller of `q − q_gt` and
//!   `q + q_gt`;
//! - penetration: the percentage of object surface samples with a negative signed distance to the
//!   posed human mesh, averaged over frames.

use glam::Quat;

use super::points::ActionPoints;
use super::rollout::{RolloutError, StepPredictor, rollout};
use super::{
    ActionVariant, ModelShape, StepInput, TRANSLATION_SCALE, WorldError, encode_target, rotation6d,
};
use crate::body::{BodyModel, BodySdf};
use crate::dataset::HoiSequence;
use crate::geometry::RigidTransform;
use crate::object::ObjectModel;

/// A model under evaluation.
pub struct EvalModel<'a> {
    /// Its action representation.
    pub variant: ActionVariant,
    /// The rollout network (its H true past poses start each window).
    pub model: &'a dyn StepPredictor,
}

/// A reference predictor for the evaluation table, learned from nothing: what a world model must
/// beat to be worth running.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reference {
    /// The object stays at its last known pose.
    Still,
    /// The object keeps the linear and angular velocity of its last two known poses.
    ConstantVelocity,
    /// The object follows the kinematic prior of the contact vertices ([`super::prior`]): a
    /// world model whose network always outputs "no correction".
    ContactPrior,
}

impl Reference {
    /// All references, in table order.
    pub const ALL: [Reference; 3] = [
        Reference::Still,
        Reference::ConstantVelocity,
        Reference::ContactPrior,
    ];

    /// The id used in tables and JSON.
    pub fn id(self) -> &'static str {
        match self {
            Reference::Still => "still",
            Reference::ConstantVelocity => "constant_velocity",
            Reference::ContactPrior => "contact_prior",
        }
    }

    /// The action points its step inputs must be built from.
    pub fn variant(self) -> ActionVariant {
        match self {
            Reference::Still | Reference::ConstantVelocity => ActionVariant::NoAction,
            Reference::ContactPrior => ActionVariant::ContactVertices,
        }
    }
}

/// A [`Reference`] as a [`StepPredictor`] for windows of `shape` (it reads only the object's past
/// poses and the prior from the step input; pair it with [`Reference::variant`]'s points).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferencePredictor {
    /// Which reference.
    pub reference: Reference,
    /// The window.
    pub shape: ModelShape,
}

impl StepPredictor for ReferencePredictor {
    fn shape(&self) -> ModelShape {
        self.shape
    }

    fn predict(&self, input: &StepInput) -> Result<Vec<f32>, RolloutError> {
        if self.reference == Reference::ContactPrior {
            let none = [rotation6d::encode(Quat::IDENTITY).to_vec(), vec![0.0; 3]].concat();
            return Ok(none.repeat(self.shape.future));
        }
        let h = self.shape.history;
        // The last known pose is the canonical frame; the one before it, if any, is
        // `canonical_from_previous`, stored as 6D rotation then scaled translation.
        let previous = (self.reference == Reference::ConstantVelocity && h >= 2)
            .then(|| input.object.get((h - 2) * 9..(h - 1) * 9))
            .flatten();
        let (step_rotation, step_translation) = match previous {
            Some(p) => {
                let mut six = [0.0; 6];
                six.copy_from_slice(&p[..6]);
                let rotation =
                    rotation6d::decode(&six).ok_or(WorldError::NotFinite { frame: 0 })?;
                // canonical_from_last = step ∘ canonical_from_previous, with the last at identity.
                (
                    rotation.inverse(),
                    -glam::Vec3::new(p[6], p[7], p[8]) / TRANSLATION_SCALE,
                )
            }
            None => (Quat::IDENTITY, glam::Vec3::ZERO),
        };
        let (axis, angle) = step_rotation.to_axis_angle();
        let future: Vec<RigidTransform> = (1..=self.shape.future)
            .map(|f| {
                let k = f as f32;
                let rotation = if angle.abs() > 1e-7 {
                    Quat::from_axis_angle(axis, angle * k)
                } else {
                    Quat::IDENTITY
                };
                input
                    .world_from_canonical
                    .mul(&RigidTransform::new(rotation, step_translation * k))
            })
            .collect();
        Ok(encode_target(self.shape, &input.world_from_prior, &future)?)
    }
}

/// Scores of one rollout window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindowScore {
    /// Mean translation error, millimetres.
    pub trans_err_mm: f32,
    /// Mean quaternion L1 difference.
    pub rot_err: f32,
    /// Mean percentage of object surface samples inside the body.
    pub pene_pct: f32,
}

/// The quaternion L1 difference, the smaller of `a − b` and `a + b`.
pub fn rotation_error(a: Quat, b: Quat) -> f32 {
    let d = (a - b).to_array().iter().map(|x| x.abs()).sum::<f32>();
    let s = (a + b).to_array().iter().map(|x| x.abs()).sum::<f32>();
    d.min(s)
}

/// The centroid of an object's surface (the mean of its area-weighted surface samples), object
/// frame: the point whose motion the translation error measures.
pub fn centroid_in_object(object: &ObjectModel) -> glam::Vec3 {
    let samples = &object.surface_samples;
    if samples.is_empty() {
        return glam::Vec3::ZERO;
    }
    samples.iter().map(|s| s.point).sum::<glam::Vec3>() / samples.len() as f32
}

/// The distance (metres) between `centroid_in_object` placed by `predicted` and by `truth`.
pub fn translation_error(
    predicted: &RigidTransform,
    truth: &RigidTransform,
    centroid_in_object: glam::Vec3,
) -> f32 {
    predicted
        .transform_point(centroid_in_object)
        .distance(truth.transform_point(centroid_in_object))
}

/// Percentage of `points_in_object` that lie inside `body` with the object at `world_from_object`.
pub fn penetration_pct(
    body: &BodySdf,
    world_from_object: &RigidTransform,
    points_in_object: &[glam::Vec3],
) -> f32 {
    if points_in_object.is_empty() {
        return 0.0;
    }
    let inside = points_in_object
        .iter()
        .filter(|p| body.contains(world_from_object.transform_point(**p)))
        .count();
    100.0 * inside as f32 / points_in_object.len() as f32
}

/// Start frames of the evaluation windows of a sequence: every `window` frames from `history - 1`,
/// keeping windows in which the object moves or is touched (static, untouched windows are
/// trivial for every model).
pub fn window_starts(seq: &HoiSequence, history: usize, window: usize) -> Vec<usize> {
    let frames = seq.poses.len().min(seq.world_from_object.len());
    let mut out = Vec::new();
    if history == 0 || window == 0 {
        return out;
    }
    let mut t = history - 1;
    while t + window < frames {
        let a = t + 1 - history;
        let window_poses = seq.world_from_object.get(a..=t + window).unwrap_or(&[]);
        let active = window_poses.first().is_some_and(|first| {
            window_poses.iter().enumerate().any(|(k, w)| {
                let moved = w.translation.distance(first.translation) > 0.01
                    || w.rotation.angle_between(first.rotation) > 0.05;
                moved || seq.human_contacts.get(a + k).is_some_and(|c| !c.is_empty())
            })
        });
        if active {
            out.push(t);
        }
        t += window;
    }
    out
}

/// Evaluates every model on every window of `seq` (`window` frames after `history` true past
/// poses). Returns, per model, one score per window; all models share the windows.
pub fn evaluate_sequence(
    seq: &HoiSequence,
    body: &BodyModel,
    object: &ObjectModel,
    models: &[EvalModel<'_>],
    window: usize,
) -> Result<Vec<Vec<WindowScore>>, RolloutError> {
    evaluate_sequence_with_truth(seq, body, object, models, window).map(|(scores, _)| scores)
}

/// [`evaluate_sequence`], plus the same scores for the true object poses of each window (its
/// Trans. Err and Rot. Err are 0; its Pene. is the data's own, what a perfect prediction scores:
/// the simulated hands close into what they grip).
pub fn evaluate_sequence_with_truth(
    seq: &HoiSequence,
    body: &BodyModel,
    object: &ObjectModel,
    models: &[EvalModel<'_>],
    window: usize,
) -> Result<(Vec<Vec<WindowScore>>, Vec<WindowScore>), RolloutError> {
    let history = models
        .iter()
        .map(|m| m.model.shape().history)
        .max()
        .unwrap_or(1);
    let starts = window_starts(seq, history, window);
    let mut scores = vec![Vec::with_capacity(starts.len()); models.len()];
    let mut truth_scores = Vec::with_capacity(starts.len());
    if starts.is_empty() {
        return Ok((scores, truth_scores));
    }
    let mut points = Vec::with_capacity(models.len());
    for m in models {
        points.push(ActionPoints::new(m.variant, body, &seq.poses)?);
    }
    let samples = object.sample_points();
    let centroid = centroid_in_object(object);
    let mut bodies: Vec<Option<BodySdf>> = vec![None; seq.poses.len()];
    // The first posed body, re-posed for the others (its topology is built once).
    let mut template: Option<BodySdf> = None;
    let mut skinned = vec![glam::Vec3::ZERO; body.contact.vertex_count()];
    for t0 in starts {
        for (slot, pose) in bodies.iter_mut().zip(&seq.poses).skip(t0 + 1).take(window) {
            if slot.is_none() {
                let joints = body.forward_kinematics(pose);
                let body_error = |e: crate::body::BodyError| WorldError::Body(e.to_string());
                body.contact
                    .skin_positions_into(&joints, &mut skinned)
                    .map_err(body_error)?;
                let sdf = match &template {
                    Some(t) => {
                        let mut sdf = t.clone();
                        sdf.update(&skinned).map_err(body_error)?;
                        sdf
                    }
                    None => template
                        .insert(
                            BodySdf::new(skinned.clone(), body.contact.indices())
                                .map_err(body_error)?,
                        )
                        .clone(),
                };
                *slot = Some(sdf);
            }
        }
        let mut truth_pene = 0.0;
        let mut truth_frames = 0usize;
        for f in t0 + 1..=t0 + window {
            if let (Some(truth), Some(Some(b))) = (seq.world_from_object.get(f), bodies.get(f)) {
                truth_pene += penetration_pct(b, truth, &samples);
                truth_frames += 1;
            }
        }
        truth_scores.push(WindowScore {
            trans_err_mm: 0.0,
            rot_err: 0.0,
            pene_pct: truth_pene / truth_frames.max(1) as f32,
        });
        for ((m, p), out) in models.iter().zip(&points).zip(scores.iter_mut()) {
            let h = m.model.shape().history;
            let known = seq
                .world_from_object
                .get(t0 + 1 - h..=t0)
                .ok_or_else(|| WorldError::Window(format!("no {h} past poses at frame {t0}")))?;
            let predicted = rollout(None, m.model, object, p, known, t0, window)?;
            let mut trans = 0.0;
            let mut rot = 0.0;
            let mut pene = 0.0;
            for (k, pose) in predicted.iter().enumerate() {
                let f = t0 + 1 + k;
                let Some(truth) = seq.world_from_object.get(f) else {
                    break;
                };
                trans += translation_error(pose, truth, centroid);
                rot += rotation_error(pose.rotation, truth.rotation);
                if let Some(Some(b)) = bodies.get(f) {
                    pene += penetration_pct(b, pose, &samples);
                }
            }
            let n = predicted.len().max(1) as f32;
            out.push(WindowScore {
                trans_err_mm: 1000.0 * trans / n,
                rot_err: rot / n,
                pene_pct: pene / n,
            });
        }
    }
    Ok((scores, truth_scores))
}
