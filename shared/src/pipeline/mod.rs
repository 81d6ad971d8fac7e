//! The paper's loop, after planning and text-to-motion: the object rests where the motion
//! intends it until the first contact; from then on the world model predicts the object
//! [`STEP_FRAMES`] frames at a time (the initial-step model first, then the rollout model), and
//! after each step every new frame is refined ([`crate::optim`]) and handed back to the world
//! model as the known past.
//!
//! The refined human replaces the motion's pose frame by frame, and the world model's action
//! points of that frame are recomputed from it, so the next step sees the human as refined.

pub mod assets_fingerprint;
mod run;

pub use run::{FramesSoFar, GenerationRun, Progress};

use std::borrow::Cow;

use glam::Vec3;

use crate::body::{BodyModel, BodyPart, Pose};
use crate::contact::ContactLabeller;
use crate::geometry::RigidTransform;
use crate::metrics::{InteractionMetrics, interaction_metrics};
use crate::motion::{ContactKind, HumanMotion, MotionError, ObjectSpec, Rig, synthesize};
use crate::object::ObjectModel;
use crate::optim::{
    ContactAnchor, FIT_JOINTS, FrameReport, FrameTarget, OptimConfig, OptimError, Refiner,
};
use crate::plan::Plan;
use crate::retrieval::{ContactMapDb, RetrievalError, Retrieved};
use crate::sequence::{FrameContacts, Generator, Sequence, SequenceError};
use crate::world::eval::{Reference, ReferencePredictor};
use crate::world::features::{decode_future, encode_step};
use crate::world::{
    ActionPoints, ActionVariant, ModelShape, RolloutError, STEP_FRAMES, StepPredictor, WorldError,
};

/// Errors of the interaction stage.
#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    /// The world model's inputs could not be built.
    #[error(transparent)]
    World(#[from] WorldError),
    /// The world model failed.
    #[error(transparent)]
    Rollout(#[from] RolloutError),
    /// The refinement of a frame failed.
    #[error("refining frame {frame}: {source}")]
    Optim {
        /// The frame.
        frame: usize,
        /// Why.
        source: OptimError,
    },
    /// The motion and its object path disagree in length, or the motion is empty.
    #[error("invalid motion: {0}")]
    Motion(String),
    /// Text-to-motion failed.
    #[error(transparent)]
    Synthesis(#[from] MotionError),
    /// The result is not a valid sequence.
    #[error(transparent)]
    Sequence(#[from] SequenceError),
    /// The metrics could not be computed.
    #[error("interaction metrics: {0}")]
    Metrics(String),
    /// The retrieval of the object's pose at first contact failed.
    #[error(transparent)]
    Retrieval(#[from] RetrievalError),
}

/// The stages of [`generate`], reported as each one ends so that a host with a clock can time
/// them (the core has none).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// Text-to-motion.
    Motion,
    /// The object's pose at first contact, from the contact maps.
    Retrieval,
    /// World-model rollout with the refinement.
    Interaction,
    /// The sequence document.
    Sequence,
}

impl Stage {
    /// The stage's name in summaries and benchmarks.
    pub fn id(self) -> &'static str {
        match self {
            Stage::Motion => "motion",
            Stage::Retrieval => "retrieval",
            Stage::Interaction => "interaction",
            Stage::Sequence => "sequence",
        }
    }
}

/// Everything [`generate`] made.
#[derive(Debug, Clone)]
pub struct Generated {
    /// The result.
    pub sequence: Sequence,
    /// The motion as generated: the refined poses and the object's path, with the synthesised
    /// motion's steps and contact intervals.
    pub motion: HumanMotion,
    /// The interaction stage's result.
    pub interaction: Interaction,
    /// [`HumanMotion::fingerprint`] of the motion as synthesised, before retrieval and
    /// refinement (what `interdreamer motion` prints).
    pub synthesis_fingerprint: String,
    /// The retrieval's choice; `None` when the object's pose at first contact is the motion's
    /// placement (no contact, no contact maps, or none for this object).
    pub retrieval: Option<Retrieved>,
}

/// The motion ready for the interaction stage: synthesised, with the object resting at the
/// retrieved pose until first contact.
#[derive(Debug, Clone)]
pub struct Prepared {
    pub motion: HumanMotion,
    /// [`HumanMotion::fingerprint`] of the motion as synthesised.
    pub synthesis_fingerprint: String,
    pub retrieval: Option<Retrieved>,
}

/// The model version written into generated sequences and regenerate links: the same prompt,
/// seed and version give the same sequence, byte for byte. The package version and, after a `+`,
/// the fingerprint of the committed body, objects, contact maps and contact-vertex world models
/// ([`assets_fingerprint`]): new weights or contact maps make a new version.
pub const MODEL_VERSION: &str = concat!(
    env!("CARGO_PKG_VERSION"),
    "+assets.",
    env!("INTERDREAMER_ASSETS_FINGERPRINT")
);

/// The name and version written into generated sequences, and where the object's pose at
/// first contact came from.
pub fn generator(models: &WorldModels<'_>, retrieval: Option<&Retrieved>) -> Generator {
    Generator {
        name: "interdreamer".into(),
        version: MODEL_VERSION.into(),
        object_motion: format!("world_model:{}", models.variant.id()),
        initial_object_pose: Some(initial_object_pose_label(retrieval)),
    }
}

/// The generator of a sequence without an object: no object motion, no first-contact pose.
pub fn body_only_generator() -> Generator {
    Generator {
        name: "interdreamer".into(),
        version: MODEL_VERSION.into(),
        object_motion: "none".into(),
        initial_object_pose: None,
    }
}

/// What `generator.initial_object_pose` says for a retrieval's outcome:
/// `retrieval:<record>[ transferred]`, or `intended` without one.
pub fn initial_object_pose_label(retrieval: Option<&Retrieved>) -> String {
    match retrieval {
        Some(r) if r.transferred => format!("retrieval:{} transferred", r.source),
        Some(r) => format!("retrieval:{}", r.source),
        None => "intended".into(),
    }
}

/// Text-to-interaction after planning: the motion of `plan`, the retrieval of the object's pose
/// at first contact from `maps` (skipped without them), the world-model rollout with the
/// refinement, and the sequence. `on_stage` is called as each [`Stage`] ends.
#[allow(clippy::too_many_arguments)]
pub fn generate(
    prompt: &str,
    seed: u64,
    plan: &Plan,
    body: &BodyModel,
    object: Option<&ObjectModel>,
    maps: Option<&ContactMapDb>,
    models: WorldModels<'_>,
    config: OptimConfig,
    on_stage: &mut dyn FnMut(Stage),
) -> Result<Generated, PipelineError> {
    let mut run = GenerationRun::new(prompt, seed, plan, body, object, maps, models, config);
    while let Some(stage) = run.stage() {
        if run.step()? {
            on_stage(stage);
        }
    }
    run.finish()
}

/// The [`Stage::Retrieval`] of [`generate`]: the object's pose at first contact drawn from the
/// contact maps ([`crate::retrieval::retrieve`]), with the object resting there from the first
/// frame. Without maps, or with none for this object, the motion's placement stays.
pub fn retrieve_initial_pose(
    body: &BodyModel,
    object: &ObjectModel,
    maps: Option<&ContactMapDb>,
    motion: HumanMotion,
    seed: u64,
) -> Result<Prepared, PipelineError> {
    let synthesis_fingerprint = motion.fingerprint();
    let mut motion = motion;
    let retrieval = match maps {
        Some(maps) => crate::retrieval::retrieve(body, object, maps, &motion, seed)?,
        None => None,
    };
    if let Some(r) = &retrieval {
        crate::retrieval::apply(&mut motion, r, object);
    }
    Ok(Prepared {
        motion,
        synthesis_fingerprint,
        retrieval,
    })
}

/// The [`Stage::Motion`] of [`generate`]: the built-in synthesiser on `body` with `object`
/// (`None` for a plan without one, whose steps never reach for an object).
pub fn synthesize_motion(
    plan: &Plan,
    body: &BodyModel,
    object: Option<&ObjectModel>,
    seed: u64,
) -> Result<HumanMotion, PipelineError> {
    let rig = Rig::for_body(body)?;
    let spec = match object {
        Some(object) => ObjectSpec::from_model(object),
        None => ObjectSpec::body_only(),
    };
    Ok(synthesize(plan, &rig, &spec, seed)?)
}

/// The [`Stage::Sequence`] of [`generate`]: the refined motion and the sequence document, from
/// the `prepared` motion and its `interaction`.
pub fn assemble(
    prompt: &str,
    seed: u64,
    plan: &Plan,
    body: &BodyModel,
    prepared: Prepared,
    interaction: Interaction,
    models: &WorldModels<'_>,
) -> Result<Generated, PipelineError> {
    let Prepared {
        motion,
        synthesis_fingerprint,
        retrieval,
    } = prepared;
    let mut refined = motion;
    refined.poses.clone_from(&interaction.poses);
    refined
        .intended_world_from_object
        .clone_from(&interaction.world_from_object);
    let mut sequence = Sequence::from_motion(
        prompt,
        seed,
        plan,
        &refined,
        &body.name,
        match plan.object {
            Some(_) => generator(models, retrieval.as_ref()),
            None => body_only_generator(),
        },
    )?;
    sequence.contacts.clone_from(&interaction.contacts);
    sequence.validate()?;
    Ok(Generated {
        sequence,
        motion: refined,
        interaction,
        synthesis_fingerprint,
        retrieval,
    })
}

/// The interaction metrics of a generated sequence, on what is stored (the quantised poses),
/// with the motion's contact intervals saying where holds are intended. Without an object there
/// is no interaction to measure: every metric is zero.
pub fn score(
    body: &BodyModel,
    object: Option<&ObjectModel>,
    generated: &Generated,
) -> Result<InteractionMetrics, PipelineError> {
    let Some(object) = object else {
        return Ok(InteractionMetrics::default());
    };
    let sequence = &generated.sequence;
    interaction_metrics(
        body,
        object,
        &sequence.poses(),
        &sequence.object_path(),
        &generated.motion.contacts,
    )
    .map_err(|e| PipelineError::Metrics(e.to_string()))
}

/// The quality gates of a generated sequence ([`crate::metrics::Quality`]): its interaction
/// `metrics` (from [`score`]) and the outcome of every step on the object, on what is stored.
/// Without an object there are no interaction gates, and each step's outcome is its own check
/// on the body ([`crate::metrics::check_steps`]: the hands met for a clap, the feet left the
/// floor for a jump).
pub fn quality(
    body: &BodyModel,
    object: Option<&ObjectModel>,
    plan: &Plan,
    generated: &Generated,
    metrics: &InteractionMetrics,
) -> crate::metrics::Quality {
    let Some(object) = object else {
        let checks = Rig::for_body(body).map_or_else(
            |_| Vec::new(),
            |rig| {
                crate::metrics::check_steps(&rig, plan, &ObjectSpec::body_only(), &generated.motion)
            },
        );
        let outcomes = checks
            .into_iter()
            .map(|c| crate::metrics::Outcome {
                step: c.action_index,
                kind: c.kind,
                expected: plan
                    .actions
                    .get(c.action_index)
                    .map_or_else(String::new, crate::plan::describe_step),
                measured: c.detail,
                ok: c.passed,
            })
            .collect();
        return crate::metrics::Quality::body_only(outcomes);
    };
    let sequence = &generated.sequence;
    let outcomes = crate::metrics::check_outcomes(
        &body.skeleton,
        plan,
        &ObjectSpec::from_model(object),
        &generated.motion,
        &sequence.poses(),
        &sequence.object_path(),
    );
    crate::metrics::Quality::new(metrics, outcomes)
}

/// The world models of one action variant.
#[derive(Clone, Copy)]
pub struct WorldModels<'a> {
    /// The variant both models were trained on.
    pub variant: ActionVariant,
    /// The initial-step model (H = 1), used while fewer than the rollout model's H poses are
    /// known. Without it the rollout starts from a resting history.
    pub initial: Option<&'a dyn StepPredictor>,
    /// The rollout model.
    pub rollout: &'a dyn StepPredictor,
}

/// The stand-in of [`WorldModels::for_body_only`]: the object stays where it is.
static STILL: ReferencePredictor = ReferencePredictor {
    reference: Reference::Still,
    shape: ModelShape::ROLLOUT,
};

impl WorldModels<'static> {
    /// What to pass for a plan without an object, whose run never steps a world model: the page
    /// then fetches no network.
    pub fn for_body_only() -> Self {
        WorldModels {
            variant: ActionVariant::NoAction,
            initial: None,
            rollout: &STILL,
        }
    }
}

/// What the interaction stage did.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct InteractionReport {
    /// The first frame of contact (the rollout's start), `None` if the motion never touches.
    pub first_contact_frame: Option<usize>,
    /// World-model steps run, and how many of them by the initial-step model.
    pub world_steps: usize,
    pub initial_steps: usize,
    /// Frames in which nothing could touch the object (it fell or rested, no world model).
    pub untouched_frames: usize,
    /// Frames refined, and how many of them needed optimising.
    pub refined_frames: usize,
    pub optimised_frames: usize,
    /// Gauss-Newton iterations over all frames.
    pub iterations: usize,
    /// Largest contact gap and deepest body penetration left after refinement (metres).
    pub max_contact_gap_m: f32,
    pub max_penetration_m: f32,
}

/// The human and object of every frame after the interaction stage.
#[derive(Debug, Clone, PartialEq)]
pub struct Interaction {
    /// The refined human poses.
    pub poses: Vec<Pose>,
    /// The object's pose per frame.
    pub world_from_object: Vec<RigidTransform>,
    /// What touches per frame (contact-mesh vertices, object surface samples within
    /// [`crate::contact::CONTACT_RADIUS_M`], by [`ContactLabeller`]).
    pub contacts: Vec<FrameContacts>,
    /// Per refined frame, what the optimiser did (frame, report).
    pub frame_reports: Vec<(usize, FrameReport)>,
    pub report: InteractionReport,
}

impl Interaction {
    /// The interaction stage of a plan without an object: the motion's own poses, no object
    /// path and no contacts.
    pub fn body_only(motion: &HumanMotion) -> Interaction {
        Interaction {
            poses: motion.poses.clone(),
            world_from_object: Vec::new(),
            contacts: vec![FrameContacts::default(); motion.frame_count()],
            frame_reports: Vec::new(),
            report: InteractionReport::default(),
        }
    }
}

/// The contact-mesh vertices of each [`BodyPart`], in [`BodyPart::ALL`] order.
fn part_vertices(body: &BodyModel) -> Vec<Vec<u32>> {
    BodyPart::ALL
        .iter()
        .map(|&p| body.contact.coarse_part_vertices(p))
        .collect()
}

/// The index of `part` in [`BodyPart::ALL`].
fn part_index(part: BodyPart) -> Option<usize> {
    BodyPart::ALL.iter().position(|&p| p == part)
}

/// The contact-mesh vertices allowed to hold contact per frame: those of the parts of the
/// motion's active hold, press and strike intervals (sitting, lying and standing on are left to
/// the penetration term: the object is not pulled onto the body that rests on it).
pub fn contact_candidates(body: &BodyModel, motion: &HumanMotion) -> Vec<Vec<u32>> {
    let part_vertices = part_vertices(body);
    let mut out = vec![Vec::new(); motion.frame_count()];
    for interval in &motion.contacts {
        if interval.kind == ContactKind::Support {
            continue;
        }
        let end = interval.end_frame.min(out.len());
        for frame in out.iter_mut().take(end).skip(interval.start_frame) {
            for vertices in interval
                .parts
                .iter()
                .filter_map(|&p| part_index(p).and_then(|i| part_vertices.get(i)))
            {
                frame.extend_from_slice(vertices);
            }
        }
    }
    for frame in &mut out {
        frame.sort_unstable();
        frame.dedup();
    }
    out
}

/// The parts that hold the object per frame (their contact-mesh vertices), from the motion's
/// hold intervals.
pub fn holding_parts(body: &BodyModel, motion: &HumanMotion) -> Vec<Vec<Vec<u32>>> {
    let part_vertices = part_vertices(body);
    // Per frame, which parts hold (indices into `part_vertices`), then their vertex lists.
    let mut holding: Vec<Vec<usize>> = vec![Vec::new(); motion.frame_count()];
    for interval in motion
        .contacts
        .iter()
        .filter(|c| c.kind == ContactKind::Hold)
    {
        let end = interval.end_frame.min(holding.len());
        for frame in holding.iter_mut().take(end).skip(interval.start_frame) {
            for i in interval.parts.iter().filter_map(|&p| part_index(p)) {
                if !frame.contains(&i) {
                    frame.push(i);
                }
            }
        }
    }
    holding
        .into_iter()
        .map(|parts| {
            parts
                .into_iter()
                .filter_map(|i| part_vertices.get(i).cloned())
                .collect()
        })
        .collect()
}

/// Per frame of `motion`, whether it follows a strike (a kick) that was the last touch of its
/// step: the strike's contact lasts a frame or two, too short for the refinement to carry the
/// impulse, so the world model's predicted flight stands there. After a hold or a press the
/// object stops where the hands let go, as the step planned (or falls, when let go in the air).
pub fn after_strike(motion: &HumanMotion) -> Vec<bool> {
    let frames = motion.frame_count();
    (0..frames)
        .map(|f| {
            let step_end = motion
                .steps
                .iter()
                .find(|s| s.start_frame <= f && f < s.end_frame)
                .map_or(frames, |s| s.end_frame);
            let touches = || {
                motion
                    .contacts
                    .iter()
                    .filter(|c| c.kind != ContactKind::Support)
            };
            let last_before = touches()
                .filter(|c| c.end_frame <= f)
                .max_by_key(|c| c.end_frame);
            let touched_now = touches().any(|c| c.start_frame <= f && f < c.end_frame);
            let touched_again = touches().any(|c| c.start_frame > f && c.start_frame < step_end);
            !touched_now
                && !touched_again
                && last_before.is_some_and(|c| c.kind == ContactKind::Strike)
        })
        .collect()
}

/// Runs the world model and the refinement over `motion` with `object`, to the end.
pub fn simulate_interaction(
    body: &BodyModel,
    object: &ObjectModel,
    motion: &HumanMotion,
    models: WorldModels<'_>,
    config: OptimConfig,
) -> Result<Interaction, PipelineError> {
    let mut run = InteractionRun::new(body, object, motion, models, config)?;
    while !run.step()? {}
    Ok(run.finish())
}

/// The interaction stage, one world-model step at a time, so that a host (the page) can yield
/// between steps, show progress and cancel. [`simulate_interaction`] runs it to the end.
pub struct InteractionRun<'a> {
    body: &'a BodyModel,
    object: &'a ObjectModel,
    motion: Cow<'a, HumanMotion>,
    models: WorldModels<'a>,
    refiner: Refiner<'a>,
    candidates: Vec<Vec<u32>>,
    /// Per frame, whether the world model's prediction stands without contact ([`after_strike`]).
    after_strike: Vec<bool>,
    holding: Vec<Vec<Vec<u32>>>,
    /// Built at the first step (it skins every frame).
    points: Option<ActionPoints>,
    history: Vec<RigidTransform>,
    rest: RigidTransform,
    kept: Vec<ContactAnchor>,
    previous_offsets: Option<[Vec3; FIT_JOINTS.len()]>,
    /// The last known frame; the next step predicts from it.
    t: usize,
    done: bool,
    poses: Vec<Pose>,
    world_from_object: Vec<RigidTransform>,
    frame_reports: Vec<(usize, FrameReport)>,
    report: InteractionReport,
}

impl<'a> InteractionRun<'a> {
    /// Prepares the stage; nothing is predicted yet.
    pub fn new(
        body: &'a BodyModel,
        object: &'a ObjectModel,
        motion: &'a HumanMotion,
        models: WorldModels<'a>,
        config: OptimConfig,
    ) -> Result<Self, PipelineError> {
        Self::with_motion(body, object, Cow::Borrowed(motion), models, config)
    }

    /// [`Self::new`] on a motion it may own ([`GenerationRun`] hands it its prepared motion).
    pub(crate) fn with_motion(
        body: &'a BodyModel,
        object: &'a ObjectModel,
        motion: Cow<'a, HumanMotion>,
        models: WorldModels<'a>,
        config: OptimConfig,
    ) -> Result<Self, PipelineError> {
        let frames = motion.frame_count();
        if frames == 0 || motion.intended_world_from_object.len() != frames {
            return Err(PipelineError::Motion(format!(
                "{} poses and {} object poses",
                frames,
                motion.intended_world_from_object.len()
            )));
        }
        let first_contact = crate::retrieval::first_contact(&motion).map(|(frame, _)| frame);
        let start = first_contact.unwrap_or(frames);
        // The object rests until first contact: its known past is the intended pose there.
        let rest = motion
            .intended_world_from_object
            .get(start.min(frames - 1))
            .copied()
            .unwrap_or_default();
        let history = if models.initial.is_some() {
            vec![rest]
        } else {
            vec![rest; models.rollout.shape().history]
        };
        let candidates = contact_candidates(body, &motion);
        let after_strike = after_strike(&motion);
        let holding = holding_parts(body, &motion);
        let poses = motion.poses.clone();
        let world_from_object = motion.intended_world_from_object.clone();
        Ok(InteractionRun {
            body,
            object,
            motion,
            models,
            refiner: Refiner::new(body, object, config),
            candidates,
            after_strike,
            holding,
            points: None,
            history,
            rest,
            kept: Vec::new(),
            previous_offsets: None,
            t: start,
            done: first_contact.is_none(),
            poses,
            world_from_object,
            frame_reports: Vec::new(),
            report: InteractionReport {
                first_contact_frame: first_contact,
                ..InteractionReport::default()
            },
        })
    }

    /// Frames settled so far (every frame up to the last known one) and the motion's frames.
    pub fn progress(&self) -> (usize, usize) {
        let frames = self.motion.frame_count();
        if self.done {
            (frames, frames)
        } else {
            ((self.t + 1).min(frames), frames)
        }
    }

    /// Every frame's pose and object pose as they stand (see [`Self::progress`] for how many are
    /// final).
    pub(crate) fn frames_so_far(&self) -> (&Vec<Pose>, &Vec<RigidTransform>) {
        (&self.poses, &self.world_from_object)
    }

    /// The motion the stage runs on.
    pub(crate) fn motion(&self) -> &HumanMotion {
        &self.motion
    }

    /// Whether every frame is settled.
    pub fn is_done(&self) -> bool {
        self.done
    }

    /// Runs one step: at most [`STEP_FRAMES`] new frames. Returns whether the stage is done.
    pub fn step(&mut self) -> Result<bool, PipelineError> {
        let frames = self.motion.frame_count();
        if self.done || self.t + 1 >= frames {
            self.done = true;
            return Ok(true);
        }
        if self.points.is_none() {
            self.points = Some(ActionPoints::new(
                self.models.variant,
                self.body,
                &self.motion.poses,
            )?);
        }
        let models = self.models;
        let history_needed = models.rollout.shape().history;
        let (step, is_initial): (&dyn StepPredictor, bool) =
            match (self.history.len() >= history_needed, models.initial) {
                (true, _) | (false, None) => (models.rollout, false),
                (false, Some(initial)) => (initial, true),
            };
        let shape = step.shape();
        let t = self.t;
        let keep = STEP_FRAMES.min(frames - 1 - t);
        // The model runs only for steps in which something may touch the object (and its
        // prediction is used right after a kick, see `settle`). Steps that nothing may touch
        // are not the model's: there the object falls, rolls on, or rests
        // (`Refiner::untouched_step`).
        let touched =
            (t + 1..=t + keep).any(|f| self.candidates.get(f).is_some_and(|c| !c.is_empty()));
        let future = if touched {
            let past = self
                .history
                .get(self.history.len().saturating_sub(shape.history)..)
                .unwrap_or(&[]);
            if past.len() != shape.history {
                return Err(RolloutError::History {
                    needed: shape.history,
                    got: past.len(),
                }
                .into());
            }
            let points = self
                .points
                .as_ref()
                .ok_or_else(|| PipelineError::Motion("no action points".into()))?;
            let input = encode_step(shape, self.object, points, past, t)?;
            let output = step.predict(&input)?;
            self.report.world_steps += 1;
            if is_initial {
                self.report.initial_steps += 1;
            }
            let future = decode_future(shape, &input.world_from_prior, &output)?;
            if future.len() < keep {
                return Err(PipelineError::Motion(format!(
                    "the world model predicted {} frames, {keep} needed",
                    future.len()
                )));
            }
            future
        } else {
            Vec::new()
        };
        for k in 0..keep {
            self.settle(t + 1 + k, future.get(k).copied())?;
        }
        self.t += keep;
        if self.t + 1 >= frames {
            self.done = true;
        }
        Ok(self.done)
    }

    /// Settles `frame`: refined from the world model's `predicted` pose, or, without contact
    /// (unless right after a kick), left to fall, roll or rest.
    fn settle(
        &mut self,
        frame: usize,
        predicted: Option<RigidTransform>,
    ) -> Result<(), PipelineError> {
        let n = self.history.len();
        let last = self.history.last().copied().unwrap_or(self.rest);
        let before = n
            .checked_sub(2)
            .and_then(|i| self.history.get(i))
            .copied()
            .unwrap_or(last);
        let candidates = self.candidates.get(frame).map(Vec::as_slice).unwrap_or(&[]);
        // Without contact the world model's prediction stands only right after a kick.
        let after_strike = self.after_strike.get(frame).copied().unwrap_or(false);
        let predicted = match predicted {
            Some(p) if !candidates.is_empty() || after_strike => p,
            _ => {
                let pose = self.refiner.untouched_step(last, before);
                self.report.untouched_frames += 1;
                self.kept.clear();
                self.previous_offsets = None;
                self.world_from_object[frame] = pose;
                self.history.push(pose);
                return Ok(());
            }
        };
        let holding_parts: Vec<&[u32]> = self
            .holding
            .get(frame)
            .map(|parts| parts.iter().map(Vec::as_slice).collect())
            .unwrap_or_default();
        let target = FrameTarget {
            preliminary_pose: &self.motion.poses[frame],
            predicted_world_from_object: predicted,
            contact_candidates: candidates,
            kept_contacts: &self.kept,
            holding_parts: &holding_parts,
            previous_world_from_object: [Some(last), (n >= 2).then_some(before)],
            previous_joint_offsets: self.previous_offsets,
        };
        let refined = self
            .refiner
            .refine(&target)
            .map_err(|source| PipelineError::Optim { frame, source })?;
        let report = &mut self.report;
        report.refined_frames += 1;
        report.optimised_frames += usize::from(refined.report.optimised);
        report.iterations += refined.report.iterations;
        report.max_contact_gap_m = report
            .max_contact_gap_m
            .max(refined.report.max_contact_gap_m);
        report.max_penetration_m = report
            .max_penetration_m
            .max(refined.report.max_penetration_m);
        self.frame_reports.push((frame, refined.report));
        self.kept = refined.contacts;
        self.previous_offsets = Some(refined.joint_offsets);
        if refined.pose != self.motion.poses[frame] {
            let again = ActionPoints::new(self.models.variant, self.body, &[refined.pose])?;
            if let (Some(points), Some(new)) =
                (self.points.as_mut(), again.world.into_iter().next())
                && let Some(slot) = points.world.get_mut(frame)
            {
                *slot = new;
            }
        }
        self.poses[frame] = refined.pose;
        self.world_from_object[frame] = refined.world_from_object;
        self.history.push(refined.world_from_object);
        Ok(())
    }

    /// The result, with the contact labels of every frame (call when [`Self::step`] returned
    /// `true`; earlier, the frames not yet settled keep the motion's intended object poses).
    pub fn finish(self) -> Interaction {
        self.finish_with_motion().0
    }

    /// [`Self::finish`], handing back the motion the stage ran on.
    pub(crate) fn finish_with_motion(self) -> (Interaction, HumanMotion) {
        let mut labeller = ContactLabeller::new(self.body, self.object);
        // The contact-vertex variant's points are the contact mesh skinned at each frame's
        // final pose (kept up to date as frames are refined): labelled without skinning again.
        let skinned = self
            .points
            .as_ref()
            .filter(|p| p.variant == ActionVariant::ContactVertices)
            .map(|p| p.world.as_slice())
            .filter(|world| world.len() == self.poses.len());
        let contacts = self
            .poses
            .iter()
            .zip(&self.world_from_object)
            .enumerate()
            .map(
                |(f, (pose, pose_of_object))| match skinned.and_then(|w| w.get(f)) {
                    Some(points) => labeller.label_skinned(points, pose_of_object),
                    None => labeller.label(pose, pose_of_object),
                },
            )
            .collect();
        let interaction = Interaction {
            poses: self.poses,
            world_from_object: self.world_from_object,
            contacts,
            frame_reports: self.frame_reports,
            report: self.report,
        };
        (interaction, self.motion.into_owned())
    }
}
