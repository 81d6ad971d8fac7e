//! Per-step checks: did each step of the motion do what its action says? Each check measures the
//! motion itself (joint positions and the object's intended path), not what the synthesiser
//! reports about itself.

use glam::Vec3;
use serde::Serialize;

use crate::body::JointTransforms;
use crate::motion::targets::{forward, left};
use crate::motion::{HumanMotion, ObjectSpec, Rig};
use crate::plan::{Action, Direction, Hands, Plan};

/// The result of checking one step.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StepCheck {
    /// Index of the step in the plan.
    pub action_index: usize,
    /// The step's type.
    pub kind: &'static str,
    /// Whether the step did what it says.
    pub passed: bool,
    /// What was measured against what was expected, for people.
    pub detail: String,
}

pub(crate) const PELVIS: usize = 0;
pub(crate) const HEAD: usize = 15;
pub(crate) const TOE: [usize; 2] = [10, 11];
pub(crate) const WRIST: [usize; 2] = [20, 21];
pub(crate) const SHOULDER: [usize; 2] = [16, 17];

pub(crate) struct Ctx<'a> {
    pub(crate) joints: Vec<JointTransforms>,
    pub(crate) motion: &'a HumanMotion,
    pub(crate) object: &'a ObjectSpec,
}

impl Ctx<'_> {
    pub(crate) fn joint(&self, f: usize, j: usize) -> Vec3 {
        let f = f.min(self.joints.len().saturating_sub(1));
        self.joints
            .get(f)
            .map_or(Vec3::ZERO, |t| t.world_positions[j])
    }
    /// Upright on the floor: both toes down and the pelvis at standing height.
    pub(crate) fn standing(&self, f: usize, stand: f32) -> bool {
        TOE.iter().all(|&t| self.joint(f, t).y < 0.05) && self.joint(f, PELVIS).y >= 0.93 * stand
    }
    pub(crate) fn ground(&self, f: usize) -> Vec3 {
        let p = self.joint(f, PELVIS);
        Vec3::new(p.x, 0.0, p.z)
    }
    /// Facing at frame `f`: the pelvis's forward axis projected on the ground.
    pub(crate) fn heading(&self, f: usize) -> f32 {
        let f = f.min(self.joints.len().saturating_sub(1));
        let fwd = self
            .joints
            .get(f)
            .map_or(Vec3::Z, |t| t.world_rotations[PELVIS] * Vec3::Z);
        libm::atan2f(fwd.x, fwd.z)
    }
    pub(crate) fn object_bottom(&self, f: usize) -> Vec3 {
        let f = f.min(
            self.motion
                .intended_world_from_object
                .len()
                .saturating_sub(1),
        );
        let c = 0.5 * (self.object.min_in_object + self.object.max_in_object);
        let bottom = Vec3::new(c.x, self.object.min_in_object.y, c.z);
        self.motion
            .intended_world_from_object
            .get(f)
            .map_or(bottom, |w| w.transform_point(bottom))
    }
    /// Lowest point of the object's bounding box at frame `f`.
    pub(crate) fn object_lowest(&self, f: usize) -> f32 {
        let f = f.min(
            self.motion
                .intended_world_from_object
                .len()
                .saturating_sub(1),
        );
        let (lo, hi) = (self.object.min_in_object, self.object.max_in_object);
        let Some(w) = self.motion.intended_world_from_object.get(f) else {
            return 0.0;
        };
        let mut m = f32::INFINITY;
        for i in 0..8 {
            let p = Vec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            );
            m = m.min(w.transform_point(p).y);
        }
        m
    }
    /// Distance from a world point to the object's bounding box at frame `f`.
    pub(crate) fn distance_to_object(&self, f: usize, p: Vec3) -> f32 {
        let f = f.min(
            self.motion
                .intended_world_from_object
                .len()
                .saturating_sub(1),
        );
        let Some(w) = self.motion.intended_world_from_object.get(f) else {
            return f32::INFINITY;
        };
        let local = w.inverse().transform_point(p);
        let clamped = local.clamp(self.object.min_in_object, self.object.max_in_object);
        (local - clamped).length()
    }
}

/// The world direction of `d` for a person facing `h` (radians about +Y).
pub(crate) fn dir_vec(d: Direction, h: f32) -> Vec3 {
    match d {
        Direction::Forward => forward(h),
        Direction::Backward => -forward(h),
        Direction::Left => left(h),
        Direction::Right => -left(h),
    }
}

/// Checks every step of `motion` against `plan`'s actions.
pub fn check_steps(
    rig: &Rig,
    plan: &Plan,
    object: &ObjectSpec,
    motion: &HumanMotion,
) -> Vec<StepCheck> {
    let ctx = Ctx {
        joints: motion
            .poses
            .iter()
            .map(|p| rig.skeleton.forward_kinematics(p))
            .collect(),
        motion,
        object,
    };
    let stand = rig.skeleton.rest_joints[PELVIS].y;
    let mut out = Vec::new();
    for span in &motion.steps {
        let Some(action) = plan.actions.get(span.action_index) else {
            continue;
        };
        let (a, b) = (
            span.start_frame,
            span.end_frame.saturating_sub(1).max(span.start_frame),
        );
        let frames = a..=b;
        let (passed, detail) = check_one(&ctx, action, a, b, frames, stand);
        out.push(StepCheck {
            action_index: span.action_index,
            kind: action.kind(),
            passed,
            detail,
        });
    }
    out
}

pub(crate) fn walk_check(
    ctx: &Ctx,
    a: usize,
    b: usize,
    dir: Direction,
    dist: Option<f32>,
    steps: Option<u32>,
) -> (bool, String) {
    let h = ctx.heading(a);
    let d = ctx.ground(b) - ctx.ground(a);
    let along = d.dot(dir_vec(dir, h));
    let across = (d - dir_vec(dir, h) * along).length();
    let (lo, hi) = match (dist, steps) {
        (Some(x), _) => (x - (0.1 * x).max(0.1), x + (0.1 * x).max(0.1)),
        (None, Some(n)) => (0.25 * n as f32, 0.85 * n as f32),
        (None, None) => (0.3, 4.0),
    };
    let ok = along >= lo && along <= hi && across <= 0.15 + 0.1 * along.abs();
    (
        ok,
        format!("moved {along:.2} m {dir:?} (expected {lo:.2}..{hi:.2}), {across:.2} m off-line"),
    )
}

pub(crate) fn hands_of(h: Hands) -> Vec<usize> {
    match h {
        Hands::Left => vec![0],
        Hands::Right => vec![1],
        Hands::Both => vec![0, 1],
    }
}

/// The frames of one step, for its family's check.
#[derive(Clone)]
pub(crate) struct StepFrames<'a> {
    pub ctx: &'a Ctx<'a>,
    /// The step's first and last frame.
    pub a: usize,
    pub b: usize,
    pub frames: core::ops::RangeInclusive<usize>,
    /// The pelvis height of standing.
    pub stand: f32,
}

impl StepFrames<'_> {
    /// The least of `f` over the step's frames.
    pub(crate) fn min_over(&self, f: &dyn Fn(usize) -> f32) -> f32 {
        self.frames.clone().map(f).fold(f32::INFINITY, f32::min)
    }
    /// The greatest of `f` over the step's frames.
    pub(crate) fn max_over(&self, f: &dyn Fn(usize) -> f32) -> f32 {
        self.frames.clone().map(f).fold(f32::NEG_INFINITY, f32::max)
    }
}

/// Each hand of `hands` comes within 12 cm of the object (wrist) at some frame of the step.
pub(crate) fn hands_reach(s: &StepFrames, hands: Hands) -> (bool, String) {
    let ctx = s.ctx;
    let near = hands_of(hands)
        .iter()
        .map(|&h| s.min_over(&|f| ctx.distance_to_object(f, ctx.joint(f, WRIST[h]))))
        .fold(0.0, f32::max);
    (
        near <= 0.12,
        format!("each hand came within {near:.3} m of the object (wrist)"),
    )
}

fn check_one(
    ctx: &Ctx,
    action: &Action,
    a: usize,
    b: usize,
    frames: core::ops::RangeInclusive<usize>,
    stand: f32,
) -> (bool, String) {
    let s = StepFrames {
        ctx,
        a,
        b,
        frames,
        stand,
    };
    crate::actions::family_of(action)
        .and_then(|family| (family.check)(&s, action))
        .unwrap_or_else(|| (false, format!("no check for a {} step", action.kind())))
}
