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

/// The furthest a hanging arm swings forward or back while walking (radians).
const MAX_ARM_SWING_RAD: f32 = 0.55;
/// The chest's counter-turn per metre that one foot leads the other (radians per metre).
const STRIDE_TWIST_PER_M: f32 = 0.6;

/// Seeded personal style: gait, tempo and preferences.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Style {
    pub(crate) step_length: f32,
    pub(crate) step_frames: usize,
    pub(crate) clearance: f32,
    pub(crate) arm_gain: f32,
    pub(crate) squat_preference: f32,
    pub(crate) tempo: f32,
    pub(crate) toe_out: f32,
    pub(crate) sway: f32,
    pub(crate) first_foot: usize,
    pub(crate) approach_distance: f32,
    pub(crate) handed: usize,
}

impl Style {
    pub(crate) fn new(rng: &mut Rng) -> Self {
        Self {
            step_length: rng.range_f32(0.60, 0.74),
            step_frames: 15 + rng.below(4),
            clearance: rng.range_f32(0.085, 0.11),
            arm_gain: rng.range_f32(0.7, 1.0),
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
pub(crate) enum Posture {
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
    /// Down on the floor or low over it after a `move` step (crouching, kneeling, sitting,
    /// lying); `stand_pelvis` and `feet` are where the person stood before getting down.
    Floor {
        movement: crate::plan::Movement,
        stand_pelvis: Vec3,
        feet: [FootTarget; 2],
    },
}

/// Where a held object is attached.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Anchor {
    /// Rigidly to the body frame (pelvis on the ground, facing the heading).
    Body(RigidTransform),
    /// The action moves it itself (`cur.world_from_object`).
    Free,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Hold {
    pub(crate) grips: [Option<Grip>; 2],
    pub(crate) anchor: Anchor,
}

pub(crate) struct Builder<'a> {
    pub(crate) rig: &'a Rig,
    pub(crate) object: &'a ObjectSpec,
    pub(crate) rng: Rng,
    pub(crate) style: Style,
    pub(crate) frames: Vec<FrameTargets>,
    pub(crate) cur: FrameTargets,
    pub(crate) posture: Posture,
    pub(crate) placed: bool,
    pub(crate) rest_pose: RigidTransform,
    pub(crate) hold: Option<Hold>,
    /// The object moves on its own (rolling after a kick, flying after a throw).
    pub(crate) flight: Option<moves::Flight>,
    /// The object is worn on the back.
    pub(crate) worn: bool,
    pub(crate) contacts: Vec<ContactInterval>,
    pub(crate) open: Vec<(BodyPart, usize, ContactKind)>,
    pub(crate) stand_height: f32,
    /// The pace of the walk being synthesised (an ordinary walk when `None`).
    pub(crate) pace: Option<crate::plan::Pace>,
}

/// The body frame: pelvis projected on the ground, facing the heading.
pub(crate) fn body_frame(t: &FrameTargets) -> RigidTransform {
    RigidTransform::new(yaw(t.heading), Vec3::new(t.pelvis.x, 0.0, t.pelvis.z))
}

pub(crate) fn lerp(a: f32, b: f32, t: f32) -> f32 {
    a + (b - a) * t
}

pub(crate) fn side_index(side: Side) -> usize {
    match side {
        Side::Left => 0,
        Side::Right => 1,
    }
}

pub(crate) fn which(hands: Hands) -> [bool; 2] {
    match hands {
        Hands::Left => [true, false],
        Hands::Right => [false, true],
        Hands::Both => [true, true],
    }
}

pub(crate) fn hand_part(s: usize) -> BodyPart {
    if s == 0 {
        BodyPart::LeftHand
    } else {
        BodyPart::RightHand
    }
}

impl<'a> Builder<'a> {
    pub(crate) fn new(rig: &'a Rig, object: &'a ObjectSpec, seed: u64) -> Self {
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
            stride_twist: 0.0,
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
            pace: None,
        }
    }

    /// Frames for a duration: the plan's when given, else `default_s` scaled by the tempo.
    pub(crate) fn frames_for(&self, plan_s: Option<f32>, default_s: f32, min_s: f32) -> usize {
        let s = plan_s.unwrap_or(default_s * self.style.tempo).max(min_s);
        ((s * FPS as f32).round() as usize).max(2)
    }

    // ---- frame output -------------------------------------------------------------------

    /// Appends a frame, applying the held object's attachment and the arm swing.
    pub(crate) fn push(&mut self, mut f: FrameTargets) {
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
                        spin: w.spin,
                    };
                }
            }
        }
        // Arms swing against the legs: an arm goes forward with the opposite foot.
        let fwd = forward(f.heading);
        let lead = (f.feet[1].ground - f.feet[0].ground).dot(fwd);
        let gain = self.style.arm_gain;
        f.arm_swing = [
            (gain * lead).clamp(-MAX_ARM_SWING_RAD, MAX_ARM_SWING_RAD),
            (-gain * lead).clamp(-MAX_ARM_SWING_RAD, MAX_ARM_SWING_RAD),
        ];
        // The pelvis turns with the leading leg, the chest counter-turns (less when the hands
        // hold something).
        f.pelvis_tilt.y = (-0.25 * lead).clamp(-0.12, 0.12);
        let free = 1.0
            - f.hands
                .iter()
                .map(|h| h.weight)
                .fold(0.0, f32::max)
                .clamp(0.0, 1.0);
        f.stride_twist = free * (STRIDE_TWIST_PER_M * lead).clamp(-0.2, 0.2);
        self.cur = f;
        self.frames.push(f);
    }

    /// Appends `n` frames; `make(x, start)` gives the frame at eased progress `x` in `(0, 1]`
    /// (linear time, callers ease as they need).
    pub(crate) fn animate(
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
    pub(crate) fn hold_still(&mut self, n: usize) {
        let phase = self.rng.range_f32(0.0, core::f32::consts::TAU);
        self.animate(n, move |_, x, s| {
            let mut f = *s;
            let t = x * n as f32 / FPS as f32;
            f.bend = s.bend + 0.01 * libm::sinf(phase + t * 1.6);
            f
        });
    }

    pub(crate) fn begin_contact(&mut self, parts: &[BodyPart], kind: ContactKind) {
        let now = self.frames.len();
        for &p in parts {
            if !self.open.iter().any(|(q, _, _)| *q == p) {
                self.open.push((p, now, kind));
            }
        }
    }

    pub(crate) fn end_contact(&mut self, parts: &[BodyPart]) {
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

    pub(crate) fn close_all_contacts(&mut self) {
        let parts: Vec<BodyPart> = self.open.iter().map(|(p, _, _)| *p).collect();
        self.end_contact(&parts);
        self.contacts.sort_by_key(|c| (c.start_frame, c.end_frame));
    }

    /// Puts the object at `world_from_object`; before first placement this is its rest pose, and
    /// every earlier frame shows it there.
    pub(crate) fn place_object(&mut self, world_from_object: RigidTransform) {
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

    /// Appends the frames of one step: its family in the action table synthesises it.
    fn action(&mut self, action: &Action) {
        if let Some(family) = crate::actions::family_of(action) {
            (family.synthesize)(self, action);
        }
    }
}

pub(crate) mod locomotion;
pub(crate) mod moves;

pub use crate::actions::strike::kick_speed_mps;

impl Builder<'_> {
    /// The pelvis-height pass, the solve, and the output.
    pub(crate) fn finish(
        mut self,
        seed: u64,
        steps: Vec<StepSpan>,
    ) -> Result<HumanMotion, MotionError> {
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
