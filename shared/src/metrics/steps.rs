//! Per-step checks: did each step of the motion do what its action says? Each check measures the
//! motion itself (joint positions and the object's intended path), not what the synthesiser
//! reports about itself.

use glam::Vec3;
use serde::Serialize;

use crate::body::JointTransforms;
use crate::motion::targets::{forward, left, wrap_angle as wrap};
use crate::motion::{FPS, HumanMotion, ObjectSpec, Rig};
use crate::plan::{Action, Direction, Hands, Plan, Side};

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

const PELVIS: usize = 0;
const HEAD: usize = 15;
const TOE: [usize; 2] = [10, 11];
const WRIST: [usize; 2] = [20, 21];
const SHOULDER: [usize; 2] = [16, 17];

struct Ctx<'a> {
    joints: Vec<JointTransforms>,
    motion: &'a HumanMotion,
    object: &'a ObjectSpec,
}

impl Ctx<'_> {
    fn joint(&self, f: usize, j: usize) -> Vec3 {
        let f = f.min(self.joints.len().saturating_sub(1));
        self.joints
            .get(f)
            .map_or(Vec3::ZERO, |t| t.world_positions[j])
    }
    /// Upright on the floor: both toes down and the pelvis at standing height.
    fn standing(&self, f: usize, stand: f32) -> bool {
        TOE.iter().all(|&t| self.joint(f, t).y < 0.05) && self.joint(f, PELVIS).y >= 0.93 * stand
    }
    fn ground(&self, f: usize) -> Vec3 {
        let p = self.joint(f, PELVIS);
        Vec3::new(p.x, 0.0, p.z)
    }
    /// Facing at frame `f`: the pelvis's forward axis projected on the ground.
    fn heading(&self, f: usize) -> f32 {
        let f = f.min(self.joints.len().saturating_sub(1));
        let fwd = self
            .joints
            .get(f)
            .map_or(Vec3::Z, |t| t.world_rotations[PELVIS] * Vec3::Z);
        libm::atan2f(fwd.x, fwd.z)
    }
    fn object_bottom(&self, f: usize) -> Vec3 {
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
    fn object_lowest(&self, f: usize) -> f32 {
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
    fn distance_to_object(&self, f: usize, p: Vec3) -> f32 {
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
pub(super) fn dir_vec(d: Direction, h: f32) -> Vec3 {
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

fn walk_check(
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

fn hands_of(h: Hands) -> Vec<usize> {
    match h {
        Hands::Left => vec![0],
        Hands::Right => vec![1],
        Hands::Both => vec![0, 1],
    }
}

fn check_one(
    ctx: &Ctx,
    action: &Action,
    a: usize,
    b: usize,
    frames: core::ops::RangeInclusive<usize>,
    stand: f32,
) -> (bool, String) {
    let fps = FPS as f32;
    let min_over = |f: &dyn Fn(usize) -> f32| frames.clone().map(f).fold(f32::INFINITY, f32::min);
    let max_over =
        |f: &dyn Fn(usize) -> f32| frames.clone().map(f).fold(f32::NEG_INFINITY, f32::max);
    match *action {
        Action::Walk {
            direction,
            distance_m,
            steps,
            ..
        } => {
            // Measured from when the person stands on the floor (a walk after sitting or
            // standing on something first gets up).
            let start = frames
                .clone()
                .find(|&f| ctx.standing(f, stand))
                .unwrap_or(a);
            walk_check(ctx, start, b, direction, distance_m, steps)
        }
        Action::Carry {
            direction,
            distance_m,
            steps,
            ..
        } => {
            // The walking part starts once the object is off the floor.
            let held = ctx.object_lowest(b);
            let start = frames
                .clone()
                .find(|&f| ctx.object_lowest(f) >= 0.9 * held && ctx.standing(f, stand))
                .unwrap_or(a);
            let (ok, d) = walk_check(ctx, start, b, direction, distance_m, steps);
            let lifted = ctx.object_lowest(b) > 0.03;
            (
                ok && lifted,
                format!(
                    "{d}; object held {:.2} m up at the end",
                    ctx.object_lowest(b)
                ),
            )
        }
        Action::Turn {
            angle_deg,
            clockwise,
            ..
        } => {
            let want = if clockwise { -angle_deg } else { angle_deg };
            let got = wrap(ctx.heading(b) - ctx.heading(a)).to_degrees();
            let want_w = wrap(want.to_radians()).to_degrees();
            let err = wrap((got - want_w).to_radians()).to_degrees().abs();
            (
                err <= 10.0,
                format!("turned {got:.1}° (expected {want:.1}°)"),
            )
        }
        Action::WalkCircle {
            clockwise,
            radius_m,
            laps,
            ..
        } => {
            let laps = laps.unwrap_or(1.0);
            let r = radius_m.unwrap_or(1.0);
            // Total heading change, unwrapped frame by frame.
            let mut total = 0.0;
            for f in a..b {
                total += wrap(ctx.heading(f + 1) - ctx.heading(f));
            }
            let want = if clockwise { -1.0 } else { 1.0 } * laps * core::f32::consts::TAU;
            let start = ctx.ground(a);
            let far = max_over(&|f| (ctx.ground(f) - start).length());
            let want_far = if laps >= 0.5 {
                2.0 * r
            } else {
                2.0 * r * libm::sinf(laps * core::f32::consts::PI)
            };
            let ok =
                (total - want).abs() <= 0.35 && (far - want_far).abs() <= 0.25 * want_far + 0.1;
            (
                ok,
                format!(
                    "heading changed {:.0}° (expected {:.0}°), farthest {far:.2} m from start (expected {want_far:.2})",
                    total.to_degrees(),
                    want.to_degrees()
                ),
            )
        }
        Action::SitOn { .. } => {
            let seat = ctx.object_bottom(b).y + ctx.object.seat_height();
            let pelvis = ctx.joint(b, PELVIS).y;
            let above = pelvis - seat;
            (
                (0.0..=0.2).contains(&above),
                format!("pelvis {above:.2} m above the seat at the end (expected 0..0.2)"),
            )
        }
        Action::StandUp { .. } => {
            let p = ctx.joint(b, PELVIS).y;
            (
                p >= 0.9 * stand,
                format!("pelvis at {p:.2} m at the end (standing {stand:.2})"),
            )
        }
        Action::LieOn { .. } => {
            let up = ctx
                .joints
                .get(b)
                .map_or(Vec3::Y, |t| t.world_rotations[PELVIS] * Vec3::Y);
            let tilt = libm::acosf(up.y.clamp(-1.0, 1.0)).to_degrees();
            (
                tilt >= 45.0,
                format!("pelvis tilted {tilt:.0}° from upright (expected ≥ 45°)"),
            )
        }
        Action::StandOn { .. } => {
            let top = ctx.object_bottom(b).y + ctx.object.size().y;
            let feet = TOE
                .iter()
                .map(|&t| ctx.joint(b, t).y)
                .fold(f32::INFINITY, f32::min);
            (
                (feet - top) >= -0.03,
                format!("lower toe {feet:.2} m, object top {top:.2} m"),
            )
        }
        Action::LeanOn { .. } => {
            // The chest goes behind the pelvis (it is slightly in front when standing).
            let back = max_over(&|f| {
                -(ctx.joint(f, 9) - ctx.joint(f, PELVIS)).dot(forward(ctx.heading(f)))
            });
            (
                back >= 0.03,
                format!("chest at most {back:.2} m behind the pelvis (expected ≥ 0.03)"),
            )
        }
        Action::PickUp { .. } => {
            let low = min_over(&|f| ctx.joint(f, WRIST[0]).y.min(ctx.joint(f, WRIST[1]).y));
            let end = ctx.joint(b, WRIST[0]).y.max(ctx.joint(b, WRIST[1]).y);
            let lifted = ctx.object_lowest(b) - ctx.object_lowest(a);
            let ok = end - low >= 0.1 && lifted >= 0.03;
            (
                ok,
                format!(
                    "hands rose {:.2} m from their lowest, object rose {lifted:.2} m",
                    end - low
                ),
            )
        }
        Action::PutDown { .. } => {
            let bottom = ctx.object_lowest(b);
            (
                bottom.abs() <= 0.03,
                format!("object's lowest point at {bottom:.3} m at the end"),
            )
        }
        Action::Kick { foot, .. } => {
            let t = TOE[match foot {
                Side::Left => 0,
                Side::Right => 1,
            }];
            let peak = (a..b)
                .map(|f| (ctx.joint(f + 1, t) - ctx.joint(f, t)).length() * fps)
                .fold(0.0, f32::max);
            (
                peak >= 3.0,
                format!("peak foot speed {peak:.1} m/s (expected ≥ 3)"),
            )
        }
        Action::Push {
            direction,
            distance_m,
            ..
        }
        | Action::Pull {
            direction,
            distance_m,
            ..
        }
        | Action::Drag {
            direction,
            distance_m,
            ..
        }
        | Action::Roll {
            direction,
            distance_m,
            ..
        } => {
            let h = ctx.heading(a);
            let want_dir = dir_vec(direction, h);
            let moved = (ctx.object_bottom(b) - ctx.object_bottom(a)).dot(want_dir);
            let want = distance_m.unwrap_or(match action {
                Action::Push { .. } => 1.5,
                Action::Roll { .. } => 1.5,
                _ => 1.0,
            });
            (
                moved >= 0.6 * want,
                format!("object moved {moved:.2} m {direction:?} (expected about {want:.2})"),
            )
        }
        Action::LiftOverhead { .. } => {
            let best = max_over(&|f| {
                ctx.joint(f, WRIST[0])
                    .y
                    .min(ctx.joint(f, WRIST[1]).y)
                    .max(ctx.joint(f, WRIST[0]).y.max(ctx.joint(f, WRIST[1]).y))
                    - ctx.joint(f, HEAD).y
            });
            (
                best >= 0.0,
                format!("hands {best:.2} m above the head at best"),
            )
        }
        Action::Throw { distance_m, .. } => {
            let last = ctx
                .motion
                .intended_world_from_object
                .len()
                .saturating_sub(1);
            let from = ctx.object_bottom(a);
            let to = ctx.object_bottom(last);
            let flat = Vec3::new(to.x - from.x, 0.0, to.z - from.z).length();
            let want = distance_m.unwrap_or(2.5);
            let landed = ctx.object_lowest(last).abs() < 0.05;
            (
                flat >= 0.6 * want && landed,
                format!("object landed {flat:.2} m away (expected about {want:.2})"),
            )
        }
        Action::Catch { .. } => {
            let v = (a..b.min(a + 10))
                .map(|f| (ctx.object_bottom(f + 1) - ctx.object_bottom(f)).length() * fps)
                .fold(0.0, f32::max);
            let near = ctx
                .distance_to_object(b, ctx.joint(b, WRIST[0]))
                .min(ctx.distance_to_object(b, ctx.joint(b, WRIST[1])));
            (
                v > 1.0 && near < 0.08 && ctx.object_lowest(b) > 0.3,
                format!("object came in at {v:.1} m/s; nearest hand {near:.3} m from it"),
            )
        }
        Action::Hold { hands, .. } | Action::Touch { hands, .. } => {
            let near = hands_of(hands)
                .iter()
                .map(|&s| min_over(&|f| ctx.distance_to_object(f, ctx.joint(f, WRIST[s]))))
                .fold(0.0, f32::max);
            (
                near <= 0.12,
                format!("each hand came within {near:.3} m of the object (wrist)"),
            )
        }
        Action::Rotate { angle_deg, .. } => {
            let rel = |f: usize| {
                let w = ctx
                    .motion
                    .intended_world_from_object
                    .get(f)
                    .map(|t| t.rotation)
                    .unwrap_or_default();
                let body = ctx
                    .joints
                    .get(f)
                    .map(|t| t.world_rotations[PELVIS])
                    .unwrap_or_default();
                body.conjugate() * w
            };
            let d = rel(b) * rel(a).conjugate();
            let got = 2.0 * libm::acosf(d.w.abs().min(1.0)).to_degrees();
            let want = angle_deg.rem_euclid(360.0);
            let want = want.min(360.0 - want);
            (
                (got - want).abs() <= 15.0,
                format!("object turned {got:.0}° relative to the body (expected {want:.0}°)"),
            )
        }
        Action::Shake { .. } => {
            let base = ctx.object_bottom(a) - ctx.ground(a);
            let spread = max_over(&|f| ((ctx.object_bottom(f) - ctx.ground(f)) - base).length());
            (
                spread >= 0.03,
                format!("object moved up to {spread:.3} m relative to the body"),
            )
        }
        Action::Bounce { .. } => {
            let low = min_over(&|f| ctx.object_lowest(f));
            let high = max_over(&|f| ctx.object_lowest(f));
            (
                low <= 0.03 && high >= 0.3,
                format!("ball between {low:.2} and {high:.2} m"),
            )
        }
        Action::Wear { .. } => {
            let h = ctx.heading(b);
            let rel = ctx.object_bottom(b) - ctx.joint(b, PELVIS);
            let behind = -rel.dot(forward(h));
            (
                behind > 0.1 && ctx.object_lowest(b) > 0.6,
                format!(
                    "object {behind:.2} m behind the pelvis at {:.2} m",
                    ctx.object_lowest(b)
                ),
            )
        }
        Action::TakeOff { .. } => {
            let bottom = ctx.object_lowest(b);
            (
                bottom.abs() <= 0.03,
                format!("object's lowest point at {bottom:.3} m at the end"),
            )
        }
        Action::PutOnShoulder { side, .. } => {
            let s = match side {
                Side::Left => 0,
                Side::Right => 1,
            };
            let shoulder = ctx.joint(b, SHOULDER[s]).y;
            let low = ctx.object_lowest(b);
            (
                low >= shoulder - 0.05,
                format!("object's lowest point {low:.2} m, shoulder {shoulder:.2} m"),
            )
        }
        Action::BalanceOnHead { .. } => {
            let head = ctx.joint(b, HEAD).y;
            let low = ctx.object_lowest(b);
            (
                low >= head,
                format!("object's lowest point {low:.2} m, head joint {head:.2} m"),
            )
        }
        Action::Sweep { .. } => {
            let on_floor = frames
                .clone()
                .filter(|&f| ctx.object_lowest(f) < 0.03)
                .count() as f32
                / (b - a + 1) as f32;
            let h = ctx.heading(a);
            let zs: Vec<f32> = frames
                .clone()
                .map(|f| (ctx.object_bottom(f) - ctx.ground(f)).dot(forward(h)))
                .collect();
            let range = zs.iter().copied().fold(f32::NEG_INFINITY, f32::max)
                - zs.iter().copied().fold(f32::INFINITY, f32::min);
            (
                on_floor >= 0.5 && range >= 0.2,
                format!(
                    "object on the floor {:.0}% of the time, swept over {range:.2} m",
                    on_floor * 100.0
                ),
            )
        }
        Action::HandOver { to, .. } => {
            let s = match to {
                Side::Left => 0,
                Side::Right => 1,
            };
            let near = ctx.distance_to_object(b, ctx.joint(b, WRIST[s]));
            (
                near <= 0.1,
                format!("receiving hand {near:.3} m from the object at the end"),
            )
        }
        Action::Approach { .. } => {
            let d = ctx.distance_to_object(b, ctx.ground(b) + Vec3::Y * 0.3);
            let to = ctx.object_bottom(b) - ctx.ground(b);
            let facing = Vec3::new(to.x, 0.0, to.z)
                .normalize_or(Vec3::Z)
                .dot(forward(ctx.heading(b)));
            (
                d <= 0.8 && facing >= 0.9,
                format!("ended {d:.2} m from the object, facing it by {facing:.2}"),
            )
        }
        Action::Idle { duration_s } => {
            let moved = max_over(&|f| (ctx.ground(f) - ctx.ground(a)).length());
            let len = (b - a + 1) as f32 / fps;
            (
                moved < 0.05 && (len - duration_s).abs() < 0.1,
                format!("drifted {moved:.3} m over {len:.2} s"),
            )
        }
    }
}
