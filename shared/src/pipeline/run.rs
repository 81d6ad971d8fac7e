//! [`GenerationRun`]: the pipeline after planning as one steppable driver. It owns the stage order,
//! the stage names ([`Stage`]) and each stage's result, so every host (the CLI, the server, the
//! page) runs the same sequence of stages: the CLI to the end in one call, the page a slice at a
//! time between frames.

use std::borrow::Cow;

use super::{
    Generated, InteractionRun, PipelineError, Prepared, Stage, WorldModels, assemble,
    retrieve_initial_pose, synthesize_motion,
};
use crate::body::{BodyModel, Pose};
use crate::geometry::RigidTransform;
use crate::motion::HumanMotion;
use crate::object::ObjectModel;
use crate::optim::OptimConfig;
use crate::plan::Plan;
use crate::retrieval::{ContactMapDb, Retrieved};

/// How far a [`GenerationRun`] has got.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Progress {
    /// The stage the next step works on; `None` once the sequence is made.
    pub stage: Option<Stage>,
    /// Frames whose human and object are final, and the motion's frames (both 0 before the motion
    /// exists).
    pub settled_frames: usize,
    pub frames: usize,
}

/// The motion of a [`GenerationRun`] as it stands: every frame's current pose and object pose, of
/// which the first [`Progress::settled_frames`] are final (the rest are the synthesised motion's).
#[derive(Debug, Clone, Copy)]
pub struct FramesSoFar<'r> {
    /// The motion the stages work on (its steps and contact intervals).
    pub motion: &'r HumanMotion,
    pub poses: &'r [Pose],
    /// One per frame; empty for a motion without an object.
    pub world_from_object: &'r [RigidTransform],
}

/// What the next step does, with what the earlier stages made.
enum Next<'a> {
    Motion,
    Retrieval(HumanMotion),
    Interaction {
        run: Box<InteractionRun<'a>>,
        synthesis_fingerprint: String,
        retrieval: Option<Retrieved>,
    },
    /// The interaction has its contact labels; the sequence is next.
    Sequence(Box<(Prepared, super::Interaction)>),
    Done(Box<Generated>),
    /// A step failed; the run stays failed.
    Failed,
}

/// Text-to-interaction after planning, one step at a time: the motion, the retrieval of the
/// object's pose at first contact, the world-model rollout with the refinement (one world-model
/// step per call), and the sequence. The same inputs give the same [`Generated`] however the steps
/// are spread over time.
pub struct GenerationRun<'a> {
    prompt: &'a str,
    seed: u64,
    plan: &'a Plan,
    body: &'a BodyModel,
    /// The plan's object; `None` for a plan without one.
    object: Option<&'a ObjectModel>,
    maps: Option<&'a ContactMapDb>,
    models: WorldModels<'a>,
    config: OptimConfig,
    next: Next<'a>,
}

impl<'a> GenerationRun<'a> {
    /// A run that has done nothing yet. `object` is the plan's object, `None` when the plan has
    /// none: then the motion goes straight to the sequence, with no retrieval, world model or
    /// refinement.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        prompt: &'a str,
        seed: u64,
        plan: &'a Plan,
        body: &'a BodyModel,
        object: Option<&'a ObjectModel>,
        maps: Option<&'a ContactMapDb>,
        models: WorldModels<'a>,
        config: OptimConfig,
    ) -> Self {
        Self {
            prompt,
            seed,
            plan,
            body,
            object,
            maps,
            models,
            config,
            next: Next::Motion,
        }
    }

    /// The stage the next [`Self::step`] works on; `None` when the run is over (done or failed).
    pub fn stage(&self) -> Option<Stage> {
        match &self.next {
            Next::Motion => Some(Stage::Motion),
            Next::Retrieval(_) => Some(Stage::Retrieval),
            Next::Interaction { .. } => Some(Stage::Interaction),
            Next::Sequence(_) => Some(Stage::Sequence),
            Next::Done(_) | Next::Failed => None,
        }
    }

    /// The stage now running and how many frames are final.
    pub fn progress(&self) -> Progress {
        let (settled_frames, frames) = match &self.next {
            Next::Motion => (0, 0),
            Next::Retrieval(motion) => (0, motion.frame_count()),
            Next::Interaction { run, .. } => run.progress(),
            Next::Sequence(s) => (s.0.motion.frame_count(), s.0.motion.frame_count()),
            Next::Done(g) => (g.motion.frame_count(), g.motion.frame_count()),
            Next::Failed => (0, 0),
        };
        Progress {
            stage: self.stage(),
            settled_frames,
            frames,
        }
    }

    /// The retrieval's outcome once that stage has run: `Some(None)` when the object's pose at
    /// first contact is the motion's placement.
    pub fn retrieval(&self) -> Option<Option<&Retrieved>> {
        match &self.next {
            Next::Interaction { retrieval, .. } => Some(retrieval.as_ref()),
            Next::Sequence(s) => Some(s.0.retrieval.as_ref()),
            Next::Done(g) => Some(g.retrieval.as_ref()),
            _ => None,
        }
    }

    /// The frames as they stand, for a host that shows them while the run goes on; `None` before
    /// the motion exists and after a failure.
    pub fn frames_so_far(&self) -> Option<FramesSoFar<'_>> {
        let (motion, poses, world_from_object) = match &self.next {
            Next::Motion | Next::Failed => return None,
            Next::Retrieval(motion) => (motion, &motion.poses, &motion.intended_world_from_object),
            Next::Interaction { run, .. } => {
                let (poses, world_from_object) = run.frames_so_far();
                (run.motion(), poses, world_from_object)
            }
            Next::Sequence(s) => (&s.0.motion, &s.1.poses, &s.1.world_from_object),
            Next::Done(g) => (
                &g.motion,
                &g.motion.poses,
                &g.motion.intended_world_from_object,
            ),
        };
        Some(FramesSoFar {
            motion,
            poses: poses.as_slice(),
            world_from_object: world_from_object.as_slice(),
        })
    }

    /// Does the next piece of work: a whole stage, or one world-model step of the interaction
    /// stage (the stage ends with one more call, which labels the contacts). Returns whether the
    /// stage [`Self::stage`] named before the call has ended.
    pub fn step(&mut self) -> Result<bool, PipelineError> {
        let next = std::mem::replace(&mut self.next, Next::Failed);
        let (next, ended) = self.advance(next)?;
        self.next = next;
        Ok(ended)
    }

    fn advance(&self, next: Next<'a>) -> Result<(Next<'a>, bool), PipelineError> {
        Ok(match next {
            Next::Motion => {
                if self.object.is_some() != self.plan.object.is_some() {
                    return Err(PipelineError::Motion(
                        "the object given and the plan's object disagree (one is missing)".into(),
                    ));
                }
                let motion = synthesize_motion(self.plan, self.body, self.object, self.seed)?;
                (Next::Retrieval(motion), true)
            }
            Next::Retrieval(motion) => {
                let Some(object) = self.object else {
                    let prepared = Prepared {
                        synthesis_fingerprint: motion.fingerprint(),
                        retrieval: None,
                        motion,
                    };
                    let interaction = super::Interaction::body_only(&prepared.motion);
                    return Ok((Next::Sequence(Box::new((prepared, interaction))), true));
                };
                let prepared =
                    retrieve_initial_pose(self.body, object, self.maps, motion, self.seed)?;
                let run = InteractionRun::with_motion(
                    self.body,
                    object,
                    Cow::Owned(prepared.motion),
                    self.models,
                    self.config,
                )?;
                let next = Next::Interaction {
                    run: Box::new(run),
                    synthesis_fingerprint: prepared.synthesis_fingerprint,
                    retrieval: prepared.retrieval,
                };
                (next, true)
            }
            Next::Interaction {
                mut run,
                synthesis_fingerprint,
                retrieval,
            } if !run.is_done() => {
                run.step()?;
                let next = Next::Interaction {
                    run,
                    synthesis_fingerprint,
                    retrieval,
                };
                (next, false)
            }
            // The contact labels of every frame end the interaction stage.
            Next::Interaction {
                run,
                synthesis_fingerprint,
                retrieval,
            } => {
                let (interaction, motion) = run.finish_with_motion();
                let prepared = Prepared {
                    motion,
                    synthesis_fingerprint,
                    retrieval,
                };
                (Next::Sequence(Box::new((prepared, interaction))), true)
            }
            Next::Sequence(s) => {
                let (prepared, interaction) = *s;
                let generated = assemble(
                    self.prompt,
                    self.seed,
                    self.plan,
                    self.body,
                    prepared,
                    interaction,
                    &self.models,
                )?;
                (Next::Done(Box::new(generated)), true)
            }
            done @ Next::Done(_) => (done, false),
            Next::Failed => return Err(PipelineError::Motion("the run failed earlier".into())),
        })
    }

    /// The result, once [`Self::stage`] is `None`.
    pub fn finish(self) -> Result<Generated, PipelineError> {
        match self.next {
            Next::Done(generated) => Ok(*generated),
            Next::Failed => Err(PipelineError::Motion("the run failed".into())),
            _ => Err(PipelineError::Motion(
                "the run has not finished: call step until stage() is None".into(),
            )),
        }
    }
}
