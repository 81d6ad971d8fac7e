//! The built-in motion synthesiser: executes a plan's action script step by step.
//!
//! A [`Builder`] keeps the body's current targets (feet, pelvis, torso, hands) and the object's
//! state, and each action appends frames that start exactly where the previous one ended, so
//! steps join without pops. Locomotion is footstep-planned ([`super::gait`]); everything else is
//! key-posed with eased interpolation while the feet stay planted. A final pass lowers the pelvis
//! wherever the legs could not reach the feet, and the solver ([`super::solve`]) runs IK per frame.

use glam::Vec3;

use super::grasp::{self, Grip};
use super::rig::joint;
use super::solve::{self, ankle_position, pelvis_rotation};
use super::targets::{FootTarget, FrameTargets, HandTarget, forward, yaw};
use super::{
    ContactInterval, ContactKind, FPS, HumanMotion, MAX_FRAMES, MotionError, MotionSource,
    ObjectSpec, Rig, StepSpan,
};
use crate::body::BodyPart;
use crate::geometry::RigidTransform;
use crate::plan::{Action, Hands, Plan, Side};
use crate::rng::Rng;

/// Synthesises the motion that executes `plan` with an object like `object`, on `rig`'s skeleton.
/// The same plan, object, rig and seed always give the same motion.
pub fn synthesize(
    plan: &Plan,
    rig: &Rig,
    object: &ObjectSpec,
    seed: u64,
) -> Result<HumanMotion, MotionError> {
    if plan.actions.is_empty() {
        return Err(MotionError::Plan("the action script is empty".into()));
    }
    for (i, action) in plan.actions.iter().enumerate() {
        action
            .validate()
            .map_err(|e| MotionError::Plan(format!("step {} ({}): {e}", i + 1, action.kind())))?;
    }
    let size = object.size();
    if !size.is_finite() || size.min_element() < 0.0 || size.max_element() > 5.0 {
        return Err(MotionError::Plan(format!(
            "object size {size:?} m is outside what a person handles"
        )));
    }
    let mut b = Builder::new(rig, object, seed);
    let mut steps = Vec::with_capacity(plan.actions.len());
    for (i, action) in plan.actions.iter().enumerate() {
        let start = b.frames.len();
        b.action(action);
        if b.frames.len() > MAX_FRAMES {
            return Err(MotionError::TooLong {
                frames: b.frames.len(),
            });
        }
        steps.push(StepSpan {
            action_index: i,
            kind: action.kind(),
            start_frame: start,
            end_frame: b.frames.len(),
        });
    }
    // A short settle so the last step ends in a held pose.
    b.hold_still(6);
    b.close_all_contacts();
    if !b.placed {
        // The script never touched the object: leave it on the floor, out of the way.
        let (at, h) = untouched_placement(&b.frames, b.cur.pelvis, b.cur.heading, object);
        b.place_object(grasp::placed(object, at, h));
    }
    b.finish(seed, steps)
}

/// How far the pelvis path keeps from an untouched object's bounding circle, metres: the
/// striding feet and the swinging hands reach about 0.4 m from the pelvis.
const UNTOUCHED_CLEARANCE_M: f32 = 0.6;

/// Where an object the script never touches rests (its bottom centre on the floor) and its yaw.
/// It sits 1.5 m ahead of where the person ends, unless the pelvis passed closer than
/// [`UNTOUCHED_CLEARANCE_M`] to it on the way (walking backwards ends facing the path just
/// walked); then it goes beside the middle of the path instead, on the left of the direction
/// walked.
fn untouched_placement(
    frames: &[FrameTargets],
    end_pelvis: Vec3,
    end_heading: f32,
    object: &ObjectSpec,
) -> (Vec3, f32) {
    let ground = |p: Vec3| Vec3::new(p.x, 0.0, p.z);
    let size = object.size();
    let radius = 0.5 * (size.x * size.x + size.z * size.z).sqrt();
    let keep = UNTOUCHED_CLEARANCE_M + radius;
    let clear_of_path = |at: Vec3| frames.iter().all(|f| ground(f.pelvis).distance(at) >= keep);
    let ahead = ground(end_pelvis) + forward(end_heading) * 1.5;
    if clear_of_path(ahead) {
        return (ahead, end_heading);
    }
    let start = frames.first().map_or(end_pelvis, |f| f.pelvis);
    let travel = ground(end_pelvis) - ground(start);
    let along = if travel.length() > 1e-3 {
        travel.normalize()
    } else {
        forward(end_heading)
    };
    let beside = Vec3::new(along.z, 0.0, -along.x);
    let middle = 0.5 * (ground(start) + ground(end_pelvis));
    // The path is straight or nearly so; step further out if it is not.
    let mut at = middle + beside * keep;
    for _ in 0..8 {
        if clear_of_path(at) {
            break;
        }
        at += beside * 0.25;
    }
    (at, end_heading)
}

/// Seeded personal style: gait, tempo and preferences.
#[derive(Debug, Clone, Copy)]
struct Style {
    step_length: f32,
    step_frames: usize,
    clearance: f32,
    arm_gain: f32,
    squat_preference: f32,
    tempo: f32,
    toe_out: f32,
    sway: f32,
    first_foot: usize,
    approach_distance: f32,
    handed: usize,
}

impl Style {
    fn new(rng: &mut Rng) -> Self {
        Self {
            step_length: rng.range_f32(0.60, 0.74),
            step_frames: 15 + rng.below(4),
            clearance: rng.range_f32(0.085, 0.11),
            arm_gain: rng.range_f32(0.3, 0.5),
            squat_preference: rng.range_f32(0.2, 0.9),
            tempo: rng.range_f32(0.85, 1.2),
            toe_out: rng.range_f32(0.04, 0.12),
            sway: rng.range_f32(0.015, 0.035),
            first_foot: rng.below(2),
            approach_distance: rng.range_f32(1.0, 2.2),
            handed: if rng.next_f32() < 0.75 { 1 } else { 0 },
        }
    }
}

/// How the body is supported.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Posture {
    Standing,
    /// Sitting; `stand_pelvis` is where the pelvis was before sitting down.
    Sitting {
        stand_pelvis: Vec3,
    },
    /// Lying back; `sit` is the sitting pelvis and `stand_pelvis` the standing one.
    Lying {
        sit: Vec3,
        stand_pelvis: Vec3,
    },
    /// Standing on top of the object, `height` above the floor; `floor_feet` is where the feet
    /// stood before stepping up.
    OnTop {
        floor_feet: [FootTarget; 2],
    },
}

/// Where a held object is attached.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Anchor {
    /// Rigidly to the body frame (pelvis on the ground, facing the heading).
    Body(RigidTransform),
    /// The action moves it itself (`cur.world_from_object`).
    Free,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Hold {
    grips: [Option<Grip>; 2],
    anchor: Anchor,
}

struct Builder<'a> {
    rig: &'a Rig,
    object: &'a ObjectSpec,
    rng: Rng,
    style: Style,
    frames: Vec<FrameTargets>,
    cur: FrameTargets,
    posture: Posture,
    placed: bool,
    rest_pose: RigidTransform,
    hold: Option<Hold>,
    /// The object moves on its own (rolling after a kick, flying after a throw).
    flight: Option<actions::Flight>,
    /// The object is worn on the back.
    worn: bool,
    contacts: Vec<ContactInterval>,
    open: Vec<(BodyPart, usize, ContactKind)>,
    stand_height: f32,
}

/// The body frame: pelvis projected on the ground, facing the heading.
fn body_frame(t: &FrameTargets) -> RigidTransform {
    RigidTransform::new(yaw(t.heading), Vec3::new(t.pelvis.x, 0.0, t.pelvis.z))
}

fn lerp(a: f32, b: f32, t: f32) -> f32 {
    a + (b - a) * t
}

fn side_index(side: Side) -> usize {
    match side {
        Side::Left => 0,
        Side::Right => 1,
    }
}

fn which(hands: Hands) -> [bool; 2] {
    match hands {
        Hands::Left => [true, false],
        Hands::Right => [false, true],
        Hands::Both => [true, true],
    }
}

fn hand_part(s: usize) -> BodyPart {
    if s == 0 {
        BodyPart::LeftHand
    } else {
        BodyPart::RightHand
    }
}

impl<'a> Builder<'a> {
    fn new(rig: &'a Rig, object: &'a ObjectSpec, seed: u64) -> Self {
        let mut rng = Rng::new(seed).fork("motion");
        let style = Style::new(&mut rng);
        let stand_height = rig.rest(joint::PELVIS).y - 0.012;
        let feet = [0, 1].map(|s| {
            let side = if s == 0 { 1.0 } else { -1.0 };
            FootTarget {
                ground: Vec3::new(side * rig.stance_half_width, 0.0, rig.rest_foot_ground[s].z),
                yaw: side * style.toe_out,
                pitch: 0.0,
            }
        });
        let cur = FrameTargets {
            pelvis: Vec3::new(0.0, stand_height, 0.0),
            heading: 0.0,
            pelvis_tilt: Vec3::ZERO,
            bend: 0.04,
            twist: 0.0,
            side_bend: 0.0,
            look_down: 0.1,
            feet,
            hands: [HandTarget::FREE; 2],
            arm_swing: [0.0; 2],
            shrug: [0.0; 2],
            world_from_object: RigidTransform::IDENTITY,
        };
        Self {
            rig,
            object,
            rng,
            style,
            frames: Vec::new(),
            cur,
            posture: Posture::Standing,
            placed: false,
            rest_pose: RigidTransform::IDENTITY,
            hold: None,
            flight: None,
            worn: false,
            contacts: Vec::new(),
            open: Vec::new(),
            stand_height,
        }
    }

    /// Frames for a duration: the plan's when given, else `default_s` scaled by the tempo.
    fn frames_for(&self, plan_s: Option<f32>, default_s: f32, min_s: f32) -> usize {
        let s = plan_s.unwrap_or(default_s * self.style.tempo).max(min_s);
        ((s * FPS as f32).round() as usize).max(2)
    }

    // ---- frame output -------------------------------------------------------------------

    /// Appends a frame, applying the held object's attachment and the arm swing.
    fn push(&mut self, mut f: FrameTargets) {
        if self.hold.is_some() {
            self.flight = None;
        } else if let Some(flight) = &self.flight {
            f.world_from_object = flight.at(self.frames.len());
        }
        if let Some(hold) = &self.hold {
            if let Anchor::Body(body_from_object) = hold.anchor {
                f.world_from_object = body_frame(&f).mul(&body_from_object);
            }
            for s in 0..2 {
                if let Some(g) = hold.grips[s] {
                    let w = g.in_world(&f.world_from_object);
                    f.hands[s] = HandTarget {
                        weight: 1.0,
                        grip: w.point,
                        fingers: w.fingers,
                        palm: w.palm,
                    };
                }
            }
        }
        // Arms swing against the legs: an arm goes forward with the opposite foot.
        let fwd = forward(f.heading);
        let lead = (f.feet[1].ground - f.feet[0].ground).dot(fwd);
        let gain = self.style.arm_gain;
        f.arm_swing = [
            (gain * lead).clamp(-0.35, 0.35),
            (-gain * lead).clamp(-0.35, 0.35),
        ];
        // The pelvis turns with the leading leg, the chest counter-turns.
        f.pelvis_tilt.y = (-0.25 * lead).clamp(-0.12, 0.12);
        self.cur = f;
        self.frames.push(f);
    }

    /// Appends `n` frames; `make(x, start)` gives the frame at eased progress `x` in `(0, 1]`
    /// (linear time, callers ease as they need).
    fn animate(
        &mut self,
        n: usize,
        mut make: impl FnMut(&mut Self, f32, &FrameTargets) -> FrameTargets,
    ) {
        let start = self.cur;
        let n = n.max(1);
        for k in 1..=n {
            let x = k as f32 / n as f32;
            let f = make(self, x, &start);
            self.push(f);
        }
    }

    /// Holds the current pose for `n` frames, breathing a little.
    fn hold_still(&mut self, n: usize) {
        let phase = self.rng.range_f32(0.0, core::f32::consts::TAU);
        self.animate(n, move |_, x, s| {
            let mut f = *s;
            let t = x * n as f32 / FPS as f32;
            f.bend = s.bend + 0.01 * libm::sinf(phase + t * 1.6);
            f
        });
    }

    fn begin_contact(&mut self, parts: &[BodyPart], kind: ContactKind) {
        let now = self.frames.len();
        for &p in parts {
            if !self.open.iter().any(|(q, _, _)| *q == p) {
                self.open.push((p, now, kind));
            }
        }
    }

    fn end_contact(&mut self, parts: &[BodyPart]) {
        let now = self.frames.len();
        let mut closed: Vec<(BodyPart, usize, ContactKind)> = Vec::new();
        self.open.retain(|(p, start, kind)| {
            if parts.contains(p) {
                closed.push((*p, *start, *kind));
                false
            } else {
                true
            }
        });
        // Parts that started together and end together form one interval.
        closed.sort_by_key(|(p, s, _)| (*s, BodyPart::ALL.iter().position(|q| q == p)));
        let mut i = 0;
        while i < closed.len() {
            let (p, start, kind) = closed[i];
            let mut parts = vec![p];
            let mut j = i + 1;
            while j < closed.len() && closed[j].1 == start && closed[j].2 == kind {
                parts.push(closed[j].0);
                j += 1;
            }
            if now > start {
                self.contacts.push(ContactInterval {
                    parts,
                    start_frame: start,
                    end_frame: now,
                    kind,
                });
            }
            i = j;
        }
    }

    fn close_all_contacts(&mut self) {
        let parts: Vec<BodyPart> = self.open.iter().map(|(p, _, _)| *p).collect();
        self.end_contact(&parts);
        self.contacts.sort_by_key(|c| (c.start_frame, c.end_frame));
    }

    /// Puts the object at `world_from_object`; before first placement this is its rest pose, and
    /// every earlier frame shows it there.
    fn place_object(&mut self, world_from_object: RigidTransform) {
        if !self.placed {
            self.placed = true;
            self.rest_pose = world_from_object;
            for f in &mut self.frames {
                f.world_from_object = world_from_object;
            }
        }
        self.cur.world_from_object = world_from_object;
    }

    // ---- the script ---------------------------------------------------------------------

    fn action(&mut self, action: &Action) {
        match *action {
            Action::Approach { duration_s } => self.approach(duration_s, 0.0),
            Action::Walk {
                direction,
                distance_m,
                steps,
                duration_s,
            } => self.walk(direction, distance_m, steps, duration_s),
            Action::Carry {
                hands,
                direction,
                distance_m,
                steps,
                duration_s,
            } => {
                if self.hold.is_none() {
                    self.pick_up(hands, None);
                }
                self.walk(direction, distance_m, steps, duration_s);
            }
            Action::Turn {
                angle_deg,
                clockwise,
                duration_s,
            } => {
                self.stand();
                let sign = if clockwise { -1.0 } else { 1.0 };
                self.turn_by(sign * angle_deg.to_radians(), duration_s);
            }
            Action::WalkCircle {
                clockwise,
                radius_m,
                laps,
                duration_s,
            } => self.walk_circle(clockwise, radius_m, laps, duration_s),
            Action::PickUp { hands, duration_s } => self.pick_up(hands, duration_s),
            Action::PutDown { duration_s } => self.put_down(duration_s),
            Action::Hold { hands, duration_s } => self.hold_step(hands, duration_s),
            Action::SitOn { duration_s } => self.sit_on(duration_s),
            Action::StandUp { duration_s } => self.stand_up(duration_s),
            Action::LieOn { duration_s } => self.lie_on(duration_s),
            Action::StandOn { duration_s } => self.stand_on(duration_s),
            Action::LeanOn { duration_s } => self.lean_on(duration_s),
            Action::Kick { foot, duration_s } => self.kick(side_index(foot), duration_s),
            Action::Push {
                hands,
                direction,
                distance_m,
                duration_s,
            } => self.push_object(hands, direction, distance_m, duration_s, false),
            Action::Pull {
                hands,
                direction,
                distance_m,
                duration_s,
            }
            | Action::Drag {
                hands,
                direction,
                distance_m,
                duration_s,
            } => self.pull_object(hands, direction, distance_m, duration_s),
            Action::Roll {
                hands,
                foot,
                direction,
                distance_m,
                duration_s,
            } => match (hands, foot) {
                (_, Some(foot)) => {
                    self.roll_with_foot(side_index(foot), direction, distance_m, duration_s)
                }
                (hands, None) => self.push_object(
                    hands.unwrap_or(Hands::Both),
                    direction,
                    distance_m,
                    duration_s,
                    true,
                ),
            },
            Action::LiftOverhead { hands, duration_s } => self.lift_overhead(hands, duration_s),
            Action::Throw {
                hands,
                direction,
                distance_m,
                duration_s,
            } => self.throw(hands, direction, distance_m, duration_s),
            Action::Catch { hands, duration_s } => self.catch(hands, duration_s),
            Action::HandOver {
                from,
                to,
                duration_s,
            } => self.hand_over(side_index(from), side_index(to), duration_s),
            Action::Rotate {
                angle_deg,
                axis,
                clockwise,
                duration_s,
            } => self.rotate_held(angle_deg, axis, clockwise, duration_s),
            Action::Shake { hands, duration_s } => self.shake(hands, duration_s),
            Action::Bounce { hands, duration_s } => self.bounce(hands, duration_s),
            Action::Touch { hands, duration_s } => self.touch(hands, duration_s),
            Action::Wear { duration_s } => self.wear(duration_s),
            Action::TakeOff { duration_s } => self.take_off(duration_s),
            Action::PutOnShoulder { side, duration_s } => {
                self.put_on_shoulder(side_index(side), duration_s)
            }
            Action::BalanceOnHead { duration_s } => self.balance_on_head(duration_s),
            Action::Sweep { hands, duration_s } => self.sweep(hands, duration_s),
            Action::Idle { duration_s } => {
                let n = self.frames_for(Some(duration_s), 1.0, 0.1);
                self.hold_still(n);
            }
        }
    }
}

mod actions;
mod locomotion;

pub use actions::kick_speed_mps;

impl Builder<'_> {
    /// The pelvis-height pass, the solve, and the output.
    fn finish(mut self, seed: u64, steps: Vec<StepSpan>) -> Result<HumanMotion, MotionError> {
        lower_pelvis_to_reach(self.rig, &mut self.frames);
        let poses = solve::solve_sequence(self.rig, &self.frames);
        let intended = self.frames.iter().map(|f| f.world_from_object).collect();
        Ok(HumanMotion {
            poses,
            steps,
            contacts: self.contacts,
            world_from_object_rest: self.rest_pose,
            intended_world_from_object: intended,
            source: MotionSource::Builtin { seed },
        })
    }
}

/// Lowers the pelvis wherever a leg could not reach its foot, smoothly (an erosion followed by a
/// blur of the same width never exceeds the limit and has no kinks).
fn lower_pelvis_to_reach(rig: &Rig, frames: &mut [FrameTargets]) {
    const WINDOW: usize = 4;
    let limit: Vec<f32> = frames
        .iter()
        .map(|f| {
            let r = pelvis_rotation(f);
            let mut max_y = f.pelvis.y;
            for s in 0..2 {
                let (a, b) = rig.leg_lengths[s];
                let reach = 0.985 * (a + b);
                let hip_offset = r * (rig.rest(joint::HIP[s]) - rig.rest(joint::PELVIS));
                let ankle = ankle_position(rig, s, &f.feet[s]);
                let hip_xz = Vec3::new(f.pelvis.x + hip_offset.x, 0.0, f.pelvis.z + hip_offset.z);
                let d = Vec3::new(ankle.x, 0.0, ankle.z) - hip_xz;
                let horiz2 = d.length_squared();
                let vert = libm::sqrtf((reach * reach - horiz2).max(0.0));
                max_y = max_y.min(ankle.y + vert - hip_offset.y);
            }
            max_y
        })
        .collect();
    let n = limit.len();
    if n == 0 {
        return;
    }
    let eroded: Vec<f32> = (0..n)
        .map(|i| {
            let lo = i.saturating_sub(WINDOW);
            let hi = (i + WINDOW).min(n - 1);
            limit[lo..=hi].iter().copied().fold(f32::INFINITY, f32::min)
        })
        .collect();
    for i in 0..n {
        let lo = i.saturating_sub(WINDOW);
        let hi = (i + WINDOW).min(n - 1);
        let mut sum = 0.0;
        for k in (i as isize - WINDOW as isize)..=(i as isize + WINDOW as isize) {
            let k = k.clamp(lo as isize, hi as isize) as usize;
            sum += eroded[k];
        }
        let y = sum / (2 * WINDOW + 1) as f32;
        if let Some(f) = frames.get_mut(i) {
            f.pelvis.y = f.pelvis.y.min(y);
        }
    }
}
