//! Step outcomes: what each step did to the object in the result (the world model's and the
//! optimiser's object path, not the script's). A kicked ball rolls, a pushed box moves the stated
//! way, a thrown object lands ahead, a put-down object rests, a carried one arrives with the
//! person, a picked-up one leaves its support, a touched or sat-on one stays where it was. Steps that do nothing to the object
//! (walks, turns, idles) have no outcome.

use glam::Vec3;
use serde::Serialize;

use crate::body::{Pose, Skeleton};
use crate::geometry::RigidTransform;
use crate::motion::{ContactKind, HumanMotion, ObjectSpec, StepSpan};
use crate::plan::{Action, Direction, Plan};

/// How far a kicked ball must roll (metres).
pub const KICKED_BALL_ROLL_M: f32 = 1.0;
/// How far any other kicked object must move (metres).
pub const KICKED_OBJECT_MOVE_M: f32 = 0.05;
/// A push, pull, drag or roll must move the object this share of its distance, either way.
pub const MOVE_TOLERANCE: f32 = 0.2;
/// What an object that should stay put may move (metres).
pub const STAYS_PUT_M: f32 = 0.05;
/// What a carried object's travel may differ from the person's (metres).
pub const CARRY_TOLERANCE_M: f32 = 0.25;
/// A picked-up object's lowest point rises at least this (metres).
pub const LIFTED_M: f32 = 0.03;
/// The object counts as resting on the floor when its lowest point is within this (metres).
pub(crate) const ON_FLOOR_M: f32 = 0.03;
/// Resting: the object's centre moves less than this over the last frames of the step (m/s).
pub(crate) const AT_REST_MPS: f32 = 0.1;
/// The distance of a push or roll with none stated, and of a pull or drag (metres).
pub(crate) const DEFAULT_PUSH_M: f32 = 1.5;
pub(crate) const DEFAULT_PULL_M: f32 = 1.0;
/// A throw with no distance stated must land at least this far (metres).
pub(crate) const DEFAULT_THROW_M: f32 = 2.5;
pub(crate) const PELVIS: usize = 0;

/// What one step did to the object.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Outcome {
    /// Index of the step in the plan.
    pub step: usize,
    /// The step's type.
    pub kind: &'static str,
    /// What the step's text asks of the object, for people.
    pub expected: String,
    /// What happened to it.
    pub measured: String,
    pub ok: bool,
}

pub(crate) struct Path<'a> {
    pub(crate) skeleton: &'a Skeleton,
    pub(crate) poses: &'a [Pose],
    pub(crate) world_from_object: &'a [RigidTransform],
    pub(crate) object: &'a ObjectSpec,
}

impl Path<'_> {
    pub(crate) fn clamp(&self, f: usize) -> usize {
        f.min(self.world_from_object.len().saturating_sub(1))
    }
    /// The centre of the object's bounding box at frame `f` (world).
    pub(crate) fn centre(&self, f: usize) -> Vec3 {
        let c = 0.5 * (self.object.min_in_object + self.object.max_in_object);
        self.world_from_object
            .get(self.clamp(f))
            .map_or(c, |w| w.transform_point(c))
    }
    /// The lowest corner of the object's bounding box at frame `f`.
    pub(crate) fn lowest(&self, f: usize) -> f32 {
        let Some(w) = self.world_from_object.get(self.clamp(f)) else {
            return 0.0;
        };
        let (lo, hi) = (self.object.min_in_object, self.object.max_in_object);
        (0..8)
            .map(|i| {
                let corner = Vec3::new(
                    if i & 1 == 0 { lo.x } else { hi.x },
                    if i & 2 == 0 { lo.y } else { hi.y },
                    if i & 4 == 0 { lo.z } else { hi.z },
                );
                w.transform_point(corner).y
            })
            .fold(f32::INFINITY, f32::min)
    }
    pub(crate) fn pelvis(&self, f: usize) -> Vec3 {
        let f = f.min(self.poses.len().saturating_sub(1));
        self.poses.get(f).map_or(Vec3::ZERO, |p| {
            self.skeleton.forward_kinematics(p).world_positions[PELVIS]
        })
    }
    /// The person's heading at frame `f` (radians about +Y, 0 facing +Z).
    pub(crate) fn heading(&self, f: usize) -> f32 {
        let f = f.min(self.poses.len().saturating_sub(1));
        let ahead = self.poses.get(f).map_or(Vec3::Z, |p| {
            self.skeleton.forward_kinematics(p).world_rotations[PELVIS] * Vec3::Z
        });
        libm::atan2f(ahead.x, ahead.z)
    }
}

pub(crate) fn flat(v: Vec3) -> Vec3 {
    Vec3::new(v.x, 0.0, v.z)
}

pub(crate) fn name(d: Direction) -> &'static str {
    match d {
        Direction::Forward => "forward",
        Direction::Backward => "backward",
        Direction::Left => "left",
        Direction::Right => "right",
    }
}

/// The last frame of a step's effect: the frame before the next contact with the object after
/// the step ends (a kicked ball rolls on until something touches it again), or the last frame.
pub(crate) fn effect_end(motion: &HumanMotion, span: &StepSpan, frames: usize) -> usize {
    let end = span.end_frame.max(span.start_frame + 1);
    motion
        .contacts
        .iter()
        .map(|c| c.start_frame)
        .filter(|&s| s >= end)
        .min()
        .map_or(frames.saturating_sub(1), |s| s.saturating_sub(1))
}

/// Whether a hold interval covers the whole of frames `a..=b`.
pub(crate) fn held_throughout(motion: &HumanMotion, a: usize, b: usize) -> bool {
    motion
        .contacts
        .iter()
        .any(|c| c.kind == ContactKind::Hold && c.start_frame <= a && b < c.end_frame)
}

/// The outcome of every step of `motion` (its spans name `plan`'s actions) that acts on the
/// object, measured on the result: `poses` and `world_from_object`, one per frame.
pub fn check_outcomes(
    skeleton: &Skeleton,
    plan: &Plan,
    object: &ObjectSpec,
    motion: &HumanMotion,
    poses: &[Pose],
    world_from_object: &[RigidTransform],
) -> Vec<Outcome> {
    let frames = poses.len().min(world_from_object.len());
    if frames == 0 {
        return Vec::new();
    }
    let path = Path {
        skeleton,
        poses,
        world_from_object,
        object,
    };
    let mut out = Vec::new();
    for span in &motion.steps {
        let Some(action) = plan.actions.get(span.action_index) else {
            continue;
        };
        let a = span.start_frame.min(frames - 1);
        let b = span.end_frame.saturating_sub(1).clamp(a, frames - 1);
        let Some((expected, measured, ok)) = outcome(&path, motion, span, action, a, b, frames)
        else {
            continue;
        };
        out.push(Outcome {
            step: span.action_index,
            kind: action.kind(),
            expected,
            measured,
            ok,
        });
    }
    out
}

/// The frames of one step, for its family's outcome.
#[derive(Clone, Copy)]
pub(crate) struct OutcomeFrames<'a> {
    pub path: &'a Path<'a>,
    pub motion: &'a HumanMotion,
    pub span: &'a StepSpan,
    /// The step's first and last frame, and the number of frames in all.
    pub a: usize,
    pub b: usize,
    pub frames: usize,
}

/// A carried object arrives with the person.
pub(crate) fn carried(path: &Path, a: usize, b: usize) -> (String, String, bool) {
    let person = flat(path.pelvis(b) - path.pelvis(a));
    let object = flat(path.centre(b) - path.centre(a));
    let off = (object - person).length();
    let tolerance = CARRY_TOLERANCE_M + 0.1 * person.length();
    (
        format!(
            "arrives with the person ({:.2} m, within {tolerance:.2})",
            person.length()
        ),
        format!(
            "travelled {:.2} m, {off:.2} m from the person's travel",
            object.length()
        ),
        off <= tolerance,
    )
}

/// An object the step only touches or rests on stays where it was.
pub(crate) fn stays_put(path: &Path, a: usize, b: usize) -> (String, String, bool) {
    let moved = flat(path.centre(b) - path.centre(a)).length();
    (
        format!("stays where it was (within {STAYS_PUT_M:.2} m)"),
        format!("moved {moved:.3} m"),
        moved <= STAYS_PUT_M,
    )
}

fn outcome(
    path: &Path,
    motion: &HumanMotion,
    span: &StepSpan,
    action: &Action,
    a: usize,
    b: usize,
    frames: usize,
) -> Option<(String, String, bool)> {
    let o = OutcomeFrames {
        path,
        motion,
        span,
        a,
        b,
        frames,
    };
    crate::actions::family_of(action).and_then(|family| (family.outcome)(&o, action))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::steps::dir_vec;

    #[test]
    fn direction_vectors_turn_with_the_heading() {
        let h = core::f32::consts::FRAC_PI_2;
        assert!(dir_vec(Direction::Forward, 0.0).distance(Vec3::Z) < 1e-6);
        assert!(dir_vec(Direction::Forward, h).distance(Vec3::X) < 1e-6);
        assert!(dir_vec(Direction::Left, 0.0).dot(dir_vec(Direction::Right, 0.0)) < -0.99);
    }
}
