//! Key-posed steps with planted feet: reach, pick up, put down, sit, kick, push, throw, ...

use glam::{Quat, Vec3};

use super::super::gait::swing_foot;
use super::super::grasp::{self, GraspStyle, Grip};
use super::super::rig::joint;
use super::super::solve::{self, smooth};
use super::super::targets::{FootTarget, FrameTargets, HandTarget, forward, left};
use super::{Anchor, Builder, Hold, Posture, body_frame, hand_part, lerp, which};
use crate::body::BodyPart;
use crate::geometry::RigidTransform;
use crate::motion::ContactKind;
use crate::object::ObjectClass;
use crate::plan::{Axis, Direction, Hands};

const GRAVITY: f32 = 9.81;

/// How low and how bent the body goes to reach something.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Crouch {
    /// Pelvis drop from standing, metres.
    pub drop: f32,
    /// Pelvis shift backwards, metres.
    pub back: f32,
    /// Spine bend, radians.
    pub bend: f32,
    /// Forward tilt of the pelvis (flexion at the hips), radians: with the spine's bend, how the
    /// hands get down to the floor.
    pub tilt: f32,
}

/// Something the object does on its own after a kick or a throw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Flight {
    /// Rolls along the floor from `start` in `dir`, slowing down.
    Roll {
        start: RigidTransform,
        dir: Vec3,
        speed: f32,
        decel: f32,
        radius: f32,
        frame: usize,
    },
    /// Flies ballistically from `start` with velocity `v` until its bottom reaches the floor.
    Ballistic {
        start: RigidTransform,
        v: Vec3,
        frame: usize,
        bottom: f32,
    },
}

impl Flight {
    /// The object's pose `frames_later` frames after this flight began, and whether it has come
    /// to rest.
    pub fn at(&self, frame_now: usize) -> RigidTransform {
        match *self {
            Flight::Roll {
                start,
                dir,
                speed,
                decel,
                radius,
                frame,
            } => {
                let t = frame_now.saturating_sub(frame) as f32 / 30.0;
                let t_stop = speed / decel.max(1e-3);
                let t = t.min(t_stop);
                let d = speed * t - 0.5 * decel * t * t;
                let axis = Vec3::Y.cross(dir).normalize_or(Vec3::X);
                let spin = Quat::from_axis_angle(axis, d / radius.max(0.02));
                RigidTransform::new(spin * start.rotation, start.translation + dir * d)
            }
            Flight::Ballistic {
                start,
                v,
                frame,
                bottom,
            } => {
                let t_land = landing_time_s(v.y, bottom);
                let t = (frame_now.saturating_sub(frame) as f32 / 30.0).min(t_land);
                let p = start.translation + v * t - Vec3::Y * (0.5 * GRAVITY * t * t);
                RigidTransform::new(start.rotation, p)
            }
        }
    }
}

/// The effective mass (kg) of the kicking foot and shank, [`kick_speed_mps`].
const KICK_LEG_MASS_KG: f32 = 3.5;
/// The foot's speed (m/s) of a casual kick, [`kick_speed_mps`].
const KICK_FOOT_SPEED_MPS: f32 = 2.5;
/// The restitution of a foot striking an object, [`kick_speed_mps`].
const KICK_RESTITUTION: f32 = 0.5;

/// The speed (m/s) at which a kick launches an object of `mass_kg`: a casual kick, the foot and
/// shank ([`KICK_LEG_MASS_KG`]) meeting the object at [`KICK_FOOT_SPEED_MPS`] with restitution
/// [`KICK_RESTITUTION`], so `(1 + e)·m_leg·v_foot / (m_leg + m)`. About 3.2 m/s for a basketball,
/// 2.8 for a yoga ball and 2 for a 3 kg box. The synthesised foot meets the object at this speed
/// (a physics simulation drives the object with the foot as an unyielding body), and the
/// synthesised roll starts at it.
pub fn kick_speed_mps(mass_kg: f32) -> f32 {
    (1.0 + KICK_RESTITUTION) * KICK_LEG_MASS_KG * KICK_FOOT_SPEED_MPS
        / (KICK_LEG_MASS_KG + mass_kg.max(0.0))
}

/// The speed (m/s) in the last frame of an ease-in `x²` over `frames` frames along `path_m`
/// metres, `path·(2k − 1)/k²` per frame; an ease-out `1 − (1 − x)²` moves as fast in its first.
fn eased_end_speed(path_m: f32, frames: usize) -> f32 {
    let k = frames as f32;
    path_m * 30.0 * (2.0 * k - 1.0) / (k * k)
}

/// The frame count of `range` with the smallest `miss` (the first of equals).
fn frames_minimising(range: std::ops::RangeInclusive<usize>, miss: impl Fn(usize) -> f32) -> usize {
    let start = *range.start();
    range
        .min_by(|&a, &b| miss(a).total_cmp(&miss(b)))
        .unwrap_or(start)
}

/// The number of frames (of `range`) whose eased motion over `path_m` metres ends at the speed
/// nearest `speed` (m/s), [`eased_end_speed`].
fn frames_for_end_speed(path_m: f32, speed: f32, range: std::ops::RangeInclusive<usize>) -> usize {
    frames_minimising(range, |k| (eased_end_speed(path_m, k) - speed).abs())
}

/// Seconds until an object launched with upward speed `vy` (m/s) from `bottom` metres above the
/// floor (its lowest point) lands.
fn landing_time_s(vy: f32, bottom: f32) -> f32 {
    (vy + libm::sqrtf(vy * vy + 2.0 * GRAVITY * bottom.max(0.0))) / GRAVITY
}

/// The deepest pelvis drop (metres) of a posture the person walks in: pushing or pulling a low
/// object, the back bends further instead.
const MAX_WALKING_DROP_M: f32 = 0.3;

/// How far (metres) from the object's near side a pull is reached from.
const PULL_STANDOFF_M: f32 = 0.4;

/// [`PULL_STANDOFF_M`] for a ball, gripped at its equator, which curves away from a hand that
/// falls short of it. From 0.4 m the squatting hands stopped 7 to 12 cm short of a basketball's
/// sides and 5 to 8 cm short of the yoga ball's: every basketball pull of `gen --seed 0` (34) was
/// `no_grasp`, the ball never touched, and one hand missed the yoga ball. (A box's side face runs
/// the whole depth the hand falls short by, so its grip holds; from 0.3 m the knees went 6 to 8 cm
/// into the boxes.)
const BALL_PULL_STANDOFF_M: f32 = 0.3;

/// Grip points lower than this (metres above the floor) are on the floor: [`Builder::crouch_for`]
/// tilts the pelvis to reach them.
const FLOOR_GRIP_M: f32 = 0.1;

/// Height above the object's bottom (metres) at which the hands press on the near face to push
/// an object `height` metres tall and `half_depth` metres deep from its centre to that face.
///
/// Near the top of objects taller than 1.3 m (capped at chest height). On objects under 1 m the
/// hands go lower, at 60% of the height and no higher than the half depth (but at least 12 cm
/// up), where the press tips the object least; whether it still tips is [`press_slides`]'s call,
/// on the object's footprint. Between 1 and 1.3 m it blends from one to the other.
fn press_height(height: f32, half_depth: f32) -> f32 {
    let tall = (0.8 * height).min(1.05);
    let low = (0.6 * height).min(half_depth.max(0.12));
    lerp(low, tall, smooth((height - 1.0) / 0.3))
}

/// How far (metres, horizontally) the person stands from the pole of an object held by a pole.
const POLE_STANDOFF_M: f32 = 0.58;
/// How far (metres) the person steps back from a pole-held object after walking it along.
const POLE_STEP_BACK_M: f32 = 0.3;

/// The floor friction coefficient up to which a push must slide the object rather than tip it
/// (the data's simulated floor and objects combine to 0.65).
const PUSH_FLOOR_FRICTION: f32 = 0.7;

/// The share of the footprint's lever that the push's tipping moment may use: the press is not a
/// point, and the walk's steps jolt it.
const PUSH_TIP_MARGIN: f32 = 0.8;

/// Whether a push at `press_m` above the floor slides an object rather than tips it over the far
/// edge of its footprint, `support_m` from its centre along the push, on floors up to
/// [`PUSH_FLOOR_FRICTION`]: the friction force times the press height must not outweigh the
/// weight times the lever to that edge ([`PUSH_TIP_MARGIN`] of it).
fn press_slides(press_m: f32, support_m: f32) -> bool {
    PUSH_FLOOR_FRICTION * press_m <= PUSH_TIP_MARGIN * support_m
}

fn ease_in_out(x: f32) -> f32 {
    smooth(x)
}

/// Interpolates two rigid transforms.
fn lerp_pose(a: &RigidTransform, b: &RigidTransform, t: f32) -> RigidTransform {
    RigidTransform::new(
        a.rotation.slerp(b.rotation, t),
        a.translation.lerp(b.translation, t),
    )
}

impl Builder<'_> {
    /// Searches the crouch that lets the shoulders reach `targets` (world grip points) with the
    /// least effort, in this person's style.
    ///
    /// The pelvis tilts forward (with a shallower squat) only for grips that squatting and
    /// bending cannot reach on the floor, below [`FLOOR_GRIP_M`] (a keyboard, a yoga mat), or on
    /// the top of a low object held by its top (a 22 cm toolbox, whose lid the squatting hand
    /// stopped 6.5 cm above: it was gripped in none of 121 generated sequences).
    pub(super) fn crouch_for(&self, targets: &[(usize, Vec3)]) -> Crouch {
        let (squat, short_m) = self.crouch_within(targets, 0.5, 0);
        let on_floor = targets.iter().any(|(_, t)| t.y < FLOOR_GRIP_M);
        let on_top = grasp::style(self.object) == GraspStyle::TopHandle;
        if short_m <= 0.01 || !(on_floor || on_top) {
            return squat;
        }
        let (tilted, tilted_short_m) = self.crouch_within(targets, MAX_WALKING_DROP_M, 4);
        if on_floor || tilted_short_m < short_m {
            tilted
        } else {
            squat
        }
    }

    /// [`Self::crouch_for`] dropping the pelvis at most `max_drop` metres and tilting it forward
    /// in up to `tilt_steps` steps of 0.2 rad (walking postures, which cannot squat as deep),
    /// with how far (metres, summed over the targets) the shoulders stay out of reach in it.
    pub(super) fn crouch_within(
        &self,
        targets: &[(usize, Vec3)],
        max_drop: f32,
        tilt_steps: usize,
    ) -> (Crouch, f32) {
        let mut best = (
            f32::INFINITY,
            Crouch {
                drop: 0.0,
                back: 0.0,
                bend: 0.04,
                tilt: 0.0,
            },
            0.0,
        );
        let fwd = forward(self.cur.heading);
        let squat = self.style.squat_preference;
        for di in 0..=10 {
            let drop = di as f32 * 0.05;
            if drop > max_drop + 1e-6 {
                break;
            }
            for ti in 0..=tilt_steps {
                let tilt = ti as f32 * 0.2;
                for bi in 0..=13 {
                    let bend = 0.04 + bi as f32 * 0.1;
                    let back = 0.35 * drop + 0.08 * bend + 0.12 * tilt;
                    let mut f = self.cur;
                    f.pelvis = Vec3::new(
                        self.cur.pelvis.x,
                        self.stand_height - drop,
                        self.cur.pelvis.z,
                    ) - fwd * back;
                    f.bend = bend;
                    f.pelvis_tilt.x = tilt;
                    f.hands = [HandTarget::FREE; 2];
                    let pose = solve::solve(self.rig, &f);
                    let fk = self.rig.skeleton.forward_kinematics(&pose);
                    let mut deficit = 0.0;
                    for &(s, target) in targets {
                        let (a, b) = self.rig.arm_lengths[s];
                        let reach = 0.94 * (a + b) + 0.06;
                        let d = (fk.world_positions[joint::SHOULDER[s]] - target).length();
                        deficit += (d - reach).max(0.0);
                    }
                    let cost = 40.0 * deficit
                        + drop * (1.6 - squat)
                        + (bend + 1.5 * tilt) * 0.35 * (0.4 + squat);
                    if cost < best.0 {
                        best = (
                            cost,
                            Crouch {
                                drop,
                                back,
                                bend,
                                tilt,
                            },
                            deficit,
                        );
                    }
                }
            }
        }
        (best.1, best.2)
    }

    /// A frame of `start` crouched by `c` at weight `e` (0 = as `start`, 1 = fully crouched).
    fn crouched(&self, start: &FrameTargets, c: &Crouch, e: f32) -> FrameTargets {
        let fwd = forward(start.heading);
        let mut f = *start;
        let standing = Vec3::new(start.pelvis.x, self.stand_height, start.pelvis.z);
        let target = standing - Vec3::Y * c.drop - fwd * c.back;
        f.pelvis = start.pelvis.lerp(target, e);
        f.bend = lerp(start.bend, c.bend, e);
        f.pelvis_tilt.x = lerp(start.pelvis_tilt.x, c.tilt, e);
        f.look_down = lerp(start.look_down, 0.35, e);
        f
    }

    /// A frame of `start` returned to standing upright at weight `e`, keeping the feet.
    fn upright(&self, start: &FrameTargets, e: f32, back: f32) -> FrameTargets {
        let fwd = forward(start.heading);
        let mut f = *start;
        let centre = 0.5 * (start.feet[0].ground + start.feet[1].ground);
        let feet_centre = Vec3::new(centre.x, self.stand_height, centre.z)
            - fwd * (self.rig.rest_foot_ground[0].z - self.rig.rest(joint::PELVIS).z);
        let target = feet_centre + fwd * back;
        f.pelvis = start.pelvis.lerp(target, e);
        f.bend = lerp(start.bend, 0.04, e);
        f.look_down = lerp(start.look_down, 0.1, e);
        f.pelvis_tilt.x = lerp(start.pelvis_tilt.x, 0.0, e);
        f
    }

    /// Moves the hands `which` from wherever they are to `grips` (world), easing the weight in,
    /// approaching each grip from `approach` metres outside it.
    fn hands_to(
        f: &mut FrameTargets,
        start: &FrameTargets,
        grips: &[Option<Grip>; 2],
        x: f32,
        approach: f32,
    ) {
        for s in 0..2 {
            if let Some(g) = grips[s] {
                let w0 = start.hands[s].weight;
                let w = lerp(w0, 1.0, smooth(x / 0.7));
                let settle = smooth((x - 0.55) / 0.45);
                let out = -g.palm * approach * (1.0 - settle) + Vec3::Y * (0.04 * (1.0 - settle));
                let from = if w0 > 0.0 {
                    start.hands[s].grip
                } else {
                    g.point + out
                };
                let point = from
                    .lerp(g.point + out, smooth(x / 0.6))
                    .lerp(g.point, settle);
                f.hands[s] = HandTarget {
                    weight: w,
                    grip: point,
                    fingers: g.fingers,
                    palm: g.palm,
                };
            }
        }
    }

    /// Lets go with the hands that have weight, easing them back to hanging.
    fn release_hands(&mut self, n: usize, parts: &[BodyPart], rise_back: bool) {
        self.end_contact(parts);
        self.animate(n, move |b, x, s| {
            let e = smooth(x);
            let mut f = if rise_back { b.upright(s, e, 0.0) } else { *s };
            for h in &mut f.hands {
                if h.weight > 0.0 {
                    h.weight = s.hands[0].weight.max(s.hands[1].weight) * (1.0 - smooth(x / 0.8));
                    h.grip += Vec3::Y * (0.05 * e);
                }
            }
            f
        });
        for h in &mut self.cur.hands {
            *h = HandTarget::FREE;
        }
    }

    /// Which hands grip, resolving one-handed objects with the person's handedness.
    fn gripping(&self, hands: Hands) -> [bool; 2] {
        match (grasp::style(self.object), hands) {
            (GraspStyle::TopHandle, Hands::Both) => {
                if self.style.handed == 0 {
                    [true, false]
                } else {
                    [false, true]
                }
            }
            _ => which(hands),
        }
    }

    fn grip_parts(grips: &[Option<Grip>; 2]) -> Vec<BodyPart> {
        (0..2)
            .filter(|&s| grips[s].is_some())
            .map(hand_part)
            .collect()
    }

    /// Reaches down to the object, grips it, and (when `lift`) lifts it into the carry pose.
    pub(super) fn pick_up(&mut self, hands: Hands, duration_s: Option<f32>) {
        if self.hold.is_some() {
            self.hold_still(8);
            return;
        }
        self.face_object(0.3);
        let heavy = (self.object.mass_kg / 3.0).clamp(0.0, 1.0);
        let n = self.frames_for(duration_s, 2.0 + 0.6 * heavy, 0.8);
        let grips_world = grasp::grips(
            self.object,
            &self.cur.world_from_object,
            self.cur.heading,
            self.gripping(hands),
        );
        let targets: Vec<(usize, Vec3)> = (0..2)
            .filter_map(|s| {
                grips_world[s].map(|g| (s, g.in_world(&self.cur.world_from_object).point))
            })
            .collect();
        let grips_in_world: [Option<Grip>; 2] =
            grips_world.map(|g| g.map(|g| g.in_world(&self.cur.world_from_object)));
        let c = self.crouch_for(&targets);
        let reach_n = (n as f32 * 0.45) as usize;
        self.animate(reach_n, |b, x, s| {
            let mut f = b.crouched(s, &c, ease_in_out(x));
            Self::hands_to(&mut f, s, &grips_in_world, x, 0.06);
            f
        });
        let parts = Self::grip_parts(&grips_world);
        self.begin_contact(&parts, ContactKind::Hold);
        self.hold = Some(Hold {
            grips: grips_world,
            anchor: Anchor::Free,
        });
        // Lift: the object rises first, then comes in to the body, as the body stands up.
        let start_obj = self.cur.world_from_object;
        let mut end_frame = self.cur;
        end_frame = self.upright(&end_frame, 1.0, 0.0);
        let world_from_body_end = body_frame(&end_frame);
        let grip_hand = if grips_world[1].is_some() { 1 } else { 0 };
        let body_from_object =
            grasp::carry_pose(self.object, &start_obj, &world_from_body_end, grip_hand);
        let end_obj = world_from_body_end.mul(&body_from_object);
        let lift_n = n.saturating_sub(reach_n).max(4);
        // In the final body frame: up first, then out to the side (a handle carry), then in.
        let body_from_start = world_from_body_end.inverse().mul(&start_obj);
        self.animate(lift_n, |b, x, s| {
            let e = ease_in_out(x);
            let mut f = b.upright(s, e, 0.0);
            let (a, z) = (body_from_start.translation, body_from_object.translation);
            let rel = Vec3::new(
                lerp(a.x, z.x, smooth(x * 1.6)),
                lerp(a.y, z.y, smooth(x * 1.4)),
                lerp(a.z, z.z, smooth(x * 1.2 - 0.2)),
            );
            let p = world_from_body_end.transform_point(rel);
            f.world_from_object =
                RigidTransform::new(start_obj.rotation.slerp(end_obj.rotation, e), p);
            f
        });
        self.hold = Some(Hold {
            grips: grips_world,
            anchor: Anchor::Body(body_from_object),
        });
    }

    /// The body-frame pose of the held object now.
    fn held_rel(&self) -> RigidTransform {
        body_frame(&self.cur)
            .inverse()
            .mul(&self.cur.world_from_object)
    }

    /// Moves the held object to `target` (body frame) over `n` frames, hands following.
    fn move_held(&mut self, n: usize, target: RigidTransform, ease: fn(f32) -> f32) {
        let from = self.held_rel();
        self.animate(n, |b, x, s| {
            let rel = lerp_pose(&from, &target, ease(x));
            if let Some(h) = &mut b.hold {
                h.anchor = Anchor::Body(rel);
            }
            *s
        });
    }

    /// Puts the held object down on the floor in front and lets go.
    pub(super) fn put_down(&mut self, duration_s: Option<f32>) {
        let Some(hold) = self.hold else {
            self.hold_still(10);
            return;
        };
        self.stand();
        self.worn = false;
        let n = self.frames_for(duration_s, 1.8, 0.8);
        let h = self.cur.heading;
        let fwd = forward(h);
        let obj_yaw = {
            let v = self.cur.world_from_object.rotation * Vec3::Z;
            libm::atan2f(v.x, v.z)
        };
        let probe = grasp::placed(self.object, Vec3::ZERO, obj_yaw);
        let half = grasp::half_extent(self.object, &probe, fwd);
        let floor = grasp::placed(self.object, self.ground() + fwd * (0.32 + half), obj_yaw);
        let targets: Vec<(usize, Vec3)> = (0..2)
            .filter_map(|s| hold.grips[s].map(|g| (s, g.in_world(&floor).point)))
            .collect();
        let c = self.crouch_for(&targets);
        let start_obj = self.cur.world_from_object;
        self.hold = Some(Hold {
            grips: hold.grips,
            anchor: Anchor::Free,
        });
        let down_n = (n as f32 * 0.6) as usize;
        self.animate(down_n, |b, x, s| {
            let e = ease_in_out(x);
            let mut f = b.crouched(s, &c, e);
            let mut p = start_obj.translation.lerp(floor.translation, e);
            p.y = lerp(
                start_obj.translation.y,
                floor.translation.y,
                smooth(x * 1.2 - 0.2),
            );
            f.world_from_object =
                RigidTransform::new(start_obj.rotation.slerp(floor.rotation, e), p);
            f
        });
        self.cur.world_from_object = floor;
        self.hold = None;
        let parts = Self::grip_parts(&hold.grips);
        self.release_hands(n.saturating_sub(down_n).max(4), &parts, true);
    }

    /// Grips the object (if not held) and keeps still.
    pub(super) fn hold_step(&mut self, hands: Hands, duration_s: Option<f32>) {
        let n = self.frames_for(duration_s, 1.5, 0.3);
        if self.hold.is_some() {
            self.hold_still(n);
            return;
        }
        self.face_object(0.3);
        let grips = grasp::grips(
            self.object,
            &self.cur.world_from_object,
            self.cur.heading,
            self.gripping(hands),
        );
        let in_world = grips.map(|g| g.map(|g| g.in_world(&self.cur.world_from_object)));
        let targets: Vec<(usize, Vec3)> = (0..2)
            .filter_map(|s| in_world[s].map(|g| (s, g.point)))
            .collect();
        let c = self.crouch_for(&targets);
        self.animate(18, |b, x, s| {
            let mut f = b.crouched(s, &c, ease_in_out(x));
            Self::hands_to(&mut f, s, &in_world, x, 0.05);
            f
        });
        let parts = Self::grip_parts(&grips);
        self.begin_contact(&parts, ContactKind::Hold);
        self.hold_still(n);
        self.release_hands(14, &parts, true);
    }

    // ---- sitting, lying, standing on --------------------------------------------------

    /// The world point at the centre of the seat surface, and the seat's front direction.
    fn seat(&self) -> (Vec3, Vec3) {
        let w = &self.cur.world_from_object;
        let bottom = grasp::world_bottom_centre(self.object, w);
        let top = bottom + Vec3::Y * self.object.seat_height();
        let front = if self.object.class == ObjectClass::Sittable && self.object.size().y > 0.7 {
            w.transform_vector(Vec3::Z)
        } else {
            let d = self.ground() - bottom;
            Vec3::new(d.x, 0.0, d.z).normalize_or(-forward(self.cur.heading))
        };
        (top, Vec3::new(front.x, 0.0, front.z).normalize_or(Vec3::Z))
    }

    pub(super) fn sit_on(&mut self, duration_s: Option<f32>) {
        if matches!(
            self.posture,
            Posture::Sitting { .. } | Posture::Lying { .. }
        ) {
            self.hold_still(10);
            return;
        }
        self.stand();
        const FEET_AHEAD: f32 = 0.40;
        if !self.placed {
            // The seat is right behind: its centre FEET_AHEAD behind the feet, facing forward.
            let h = self.cur.heading;
            let at = self.ground() - forward(h) * FEET_AHEAD;
            let chair_yaw = h;
            self.place_object(grasp::placed(self.object, at, chair_yaw));
        } else {
            let (top, front) = self.seat();
            let spot = Vec3::new(top.x, 0.0, top.z) + front * FEET_AHEAD;
            self.walk_to(spot, libm::atan2f(front.x, front.z));
        }
        let (top, _) = self.seat();
        let n = self.frames_for(duration_s, 1.7, 0.8);
        let stand_pelvis = self.cur.pelvis;
        let seat_pelvis = Vec3::new(top.x, top.y + 0.10, top.z) + forward(self.cur.heading) * 0.03;
        let touch = (n as f32 * 0.8) as usize;
        let down = move |x: f32, s: &FrameTargets| -> FrameTargets {
            let mut f = *s;
            let xz = smooth(x);
            let y = smooth((x * 1.15 - 0.1).clamp(0.0, 1.0));
            let mut p = stand_pelvis.lerp(seat_pelvis, xz);
            p.y = lerp(stand_pelvis.y, seat_pelvis.y, y);
            f.pelvis = p;
            f.bend = lerp(s.bend, 0.1, x) + 0.5 * libm::sinf(core::f32::consts::PI * x);
            f.look_down = 0.2;
            f
        };
        let start = self.cur;
        for k in 1..=n {
            let x = k as f32 / n as f32;
            let f = down(x, &start);
            self.push(f);
            if k == touch {
                self.begin_contact(&[BodyPart::Pelvis], ContactKind::Support);
            }
        }
        self.posture = Posture::Sitting { stand_pelvis };
    }

    pub(super) fn stand_up(&mut self, duration_s: Option<f32>) {
        match self.posture {
            Posture::Standing => self.hold_still(10),
            Posture::OnTop { .. } => self.step_down(),
            Posture::Lying { sit, stand_pelvis } => {
                let n = self.frames_for(None, 1.4, 0.6);
                self.end_contact(&[BodyPart::Back]);
                self.animate(n, move |_, x, s| {
                    let e = smooth(x);
                    let mut f = *s;
                    f.pelvis = s.pelvis.lerp(sit, e);
                    f.pelvis_tilt.x = lerp(s.pelvis_tilt.x, 0.0, e);
                    f.bend = lerp(s.bend, 0.15, e);
                    f
                });
                self.posture = Posture::Sitting { stand_pelvis };
                self.stand_up(duration_s);
            }
            Posture::Sitting { stand_pelvis } => {
                let n = self.frames_for(duration_s, 1.6, 0.8);
                let seat_pelvis = self.cur.pelvis;
                let lift_off = (n as f32 * 0.3) as usize;
                let start = self.cur;
                for k in 1..=n {
                    let x = k as f32 / n as f32;
                    let mut f = start;
                    // Lean forward over the feet first; then rise and come forward together, so
                    // the seat is not dragged.
                    let rise = ((x - 0.3) / 0.7).clamp(0.0, 1.0);
                    let y = smooth(rise);
                    let mut p = seat_pelvis.lerp(stand_pelvis, smooth(rise.max(0.0)));
                    p.y = lerp(seat_pelvis.y, stand_pelvis.y, y);
                    f.pelvis = p;
                    f.bend =
                        lerp(start.bend, 0.04, x) + 0.55 * libm::sinf(core::f32::consts::PI * x);
                    f.pelvis_tilt.x = lerp(start.pelvis_tilt.x, 0.0, smooth(x));
                    self.push(f);
                    if k == lift_off {
                        self.end_contact(&[BodyPart::Pelvis]);
                    }
                }
                self.posture = Posture::Standing;
            }
        }
    }

    pub(super) fn lie_on(&mut self, duration_s: Option<f32>) {
        if !matches!(self.posture, Posture::Sitting { .. }) {
            self.sit_on(None);
        }
        let Posture::Sitting { stand_pelvis } = self.posture else {
            return;
        };
        let n = self.frames_for(duration_s, 2.0, 0.8);
        let sit = self.cur.pelvis;
        let back = -forward(self.cur.heading);
        let (top, _) = self.seat();
        let lie = Vec3::new(sit.x, top.y + 0.08, sit.z) + back * 0.12;
        let touch = (n as f32 * 0.85) as usize;
        let start = self.cur;
        for k in 1..=n {
            let x = k as f32 / n as f32;
            let e = smooth(x);
            let mut f = start;
            f.pelvis = sit.lerp(lie, e);
            f.pelvis_tilt.x = lerp(0.0, -1.15, e);
            f.bend = lerp(start.bend, -0.25, e);
            f.look_down = lerp(start.look_down, 0.5, e);
            self.push(f);
            if k == touch {
                self.begin_contact(&[BodyPart::Back], ContactKind::Support);
            }
        }
        self.posture = Posture::Lying { sit, stand_pelvis };
    }

    pub(super) fn stand_on(&mut self, duration_s: Option<f32>) {
        if matches!(self.posture, Posture::OnTop { .. }) {
            self.hold_still(10);
            return;
        }
        self.face_object(0.22);
        let n = self.frames_for(duration_s, 2.2, 1.0);
        let w = self.cur.world_from_object;
        let top = grasp::world_bottom_centre(self.object, &w).y + self.object.size().y;
        let centre = grasp::world_bottom_centre(self.object, &w);
        let h = self.cur.heading;
        let (fwd, lft) = (forward(h), left(h));
        let floor_feet = self.cur.feet;
        let lead = self.style.first_foot;
        let plant = |s: usize| FootTarget {
            ground: Vec3::new(centre.x, top, centre.z)
                + lft * (if s == 0 { 1.0 } else { -1.0 } * self.rig.stance_half_width * 0.85)
                - fwd * 0.06,
            yaw: h,
            pitch: 0.0,
        };
        let targets = [plant(0), plant(1)];
        let stand_top = Vec3::new(centre.x, top + self.stand_height, centre.z);
        let start_pelvis = self.cur.pelvis;
        let clearance = 0.12;
        let part = |s: usize| {
            if s == 0 {
                BodyPart::LeftFoot
            } else {
                BodyPart::RightFoot
            }
        };
        // Lead foot up (35%), body up over it (30%), trail foot up (35%).
        let n1 = (n as f32 * 0.35) as usize;
        let n2 = (n as f32 * 0.30) as usize;
        let n3 = n.saturating_sub(n1 + n2).max(4);
        let from_lead = floor_feet[lead];
        self.animate(n1, |_, x, s| {
            let mut f = *s;
            f.feet[lead] = swing_foot(&from_lead, &targets[lead], x, clearance, 0.1, 0.0);
            f.bend = lerp(s.bend, 0.25, smooth(x));
            f
        });
        self.begin_contact(&[part(lead)], ContactKind::Support);
        let mid = start_pelvis.lerp(stand_top, 0.5);
        self.animate(n2, |_, x, s| {
            let mut f = *s;
            let e = smooth(x);
            f.pelvis = start_pelvis.lerp(mid + Vec3::Y * 0.1, e);
            f
        });
        let trail = 1 - lead;
        let from_trail = floor_feet[trail];
        let p_mid = self.cur.pelvis;
        self.animate(n3, |_, x, s| {
            let mut f = *s;
            f.feet[trail] = swing_foot(&from_trail, &targets[trail], x, clearance, 0.2, 0.0);
            f.pelvis = p_mid.lerp(stand_top, smooth(x));
            f.bend = lerp(s.bend, 0.05, smooth(x));
            f
        });
        self.begin_contact(&[part(trail)], ContactKind::Support);
        self.posture = Posture::OnTop { floor_feet };
    }

    pub(super) fn step_down(&mut self) {
        let Posture::OnTop { floor_feet } = self.posture else {
            return;
        };
        let n = self.frames_for(None, 2.0, 1.0);
        let lead = self.style.first_foot;
        let trail = 1 - lead;
        let top_feet = self.cur.feet;
        let start_pelvis = self.cur.pelvis;
        let centre = 0.5 * (floor_feet[0].ground + floor_feet[1].ground);
        let fwd = forward(self.cur.heading);
        let floor_pelvis = Vec3::new(centre.x, self.stand_height, centre.z)
            - fwd * (self.rig.rest_foot_ground[0].z - self.rig.rest(joint::PELVIS).z);
        let part = |s: usize| {
            if s == 0 {
                BodyPart::LeftFoot
            } else {
                BodyPart::RightFoot
            }
        };
        let n1 = n / 2;
        self.end_contact(&[part(trail)]);
        self.animate(n1, |_, x, s| {
            let mut f = *s;
            f.feet[trail] = swing_foot(&top_feet[trail], &floor_feet[trail], x, 0.08, 0.1, 0.0);
            f.pelvis = start_pelvis.lerp(floor_pelvis.lerp(start_pelvis, 0.4), smooth(x));
            f
        });
        self.end_contact(&[part(lead)]);
        let p1 = self.cur.pelvis;
        self.animate(n.saturating_sub(n1).max(4), |_, x, s| {
            let mut f = *s;
            f.feet[lead] = swing_foot(&top_feet[lead], &floor_feet[lead], x, 0.08, 0.1, 0.0);
            f.pelvis = p1.lerp(floor_pelvis, smooth(x));
            f.bend = lerp(s.bend, 0.04, smooth(x));
            f
        });
        self.posture = Posture::Standing;
    }

    pub(super) fn lean_on(&mut self, duration_s: Option<f32>) {
        self.stand();
        let h = self.cur.heading;
        if !self.placed {
            let probe = grasp::placed(self.object, Vec3::ZERO, h);
            let half = grasp::half_extent(self.object, &probe, forward(h));
            let at = self.ground() - forward(h) * (0.2 + half);
            self.place_object(grasp::placed(self.object, at, h));
        } else {
            let centre = grasp::world_bottom_centre(self.object, &self.cur.world_from_object);
            let away = (self.ground() - centre).normalize_or(-forward(h));
            let half = grasp::half_extent(self.object, &self.cur.world_from_object, away);
            self.walk_to(centre + away * (half + 0.2), libm::atan2f(away.x, away.z));
        }
        let n = self.frames_for(duration_s, 2.5, 1.0);
        let n1 = n * 35 / 100;
        let n3 = n1;
        let n2 = n.saturating_sub(n1 + n3).max(2);
        let back = -forward(self.cur.heading);
        let p0 = self.cur.pelvis;
        self.animate(n1, |_, x, s| {
            let mut f = *s;
            let e = smooth(x);
            f.pelvis = p0 + back * (0.06 * e) - Vec3::Y * (0.03 * e);
            f.pelvis_tilt.x = -0.12 * e;
            f.bend = lerp(s.bend, -0.1, e);
            f
        });
        self.begin_contact(&[BodyPart::Back], ContactKind::Press);
        self.hold_still(n2);
        self.end_contact(&[BodyPart::Back]);
        self.animate(n3, |b, x, s| b.upright(s, smooth(x), 0.0));
    }

    // ---- kicking ------------------------------------------------------------------------

    pub(super) fn kick(&mut self, s: usize, duration_s: Option<f32>) {
        self.stand();
        let r = 0.5 * self.object.size().x.max(self.object.size().z);
        let side = if s == 0 { 1.0 } else { -1.0 };
        const BALL_AHEAD: f32 = 0.30;
        if !self.placed {
            let h = self.cur.heading;
            let at = self.cur.feet[s].ground + forward(h) * (BALL_AHEAD + r);
            self.place_object(grasp::placed(self.object, Vec3::new(at.x, 0.0, at.z), h));
        } else {
            let centre = grasp::world_bottom_centre(self.object, &self.cur.world_from_object);
            let here = self.ground();
            let dir = Vec3::new(centre.x - here.x, 0.0, centre.z - here.z)
                .normalize_or(forward(self.cur.heading));
            let heading = libm::atan2f(dir.x, dir.z);
            let spot = centre
                - dir * (BALL_AHEAD + r)
                - left(heading) * (side * self.rig.stance_half_width);
            self.walk_to(spot, heading);
        }
        let n = self.frames_for(duration_s, 1.4, 0.8);
        let h = self.cur.heading;
        let (fwd, lft) = (forward(h), left(h));
        let plant = self.cur.feet[s];
        let centre = grasp::world_bottom_centre(self.object, &self.cur.world_from_object);
        let windup = FootTarget {
            ground: plant.ground - fwd * 0.30 + Vec3::Y * 0.22,
            yaw: plant.yaw,
            pitch: 0.8,
        };
        let strike = FootTarget {
            ground: Vec3::new(centre.x, 0.08, centre.z) - fwd * (r + 0.17),
            yaw: h,
            pitch: 0.6,
        };
        // A short follow-through: the object leaves at the foot's speed, and a longer, rising one
        // swung the shin up into it again (it lifted a kicked box 0.45 m and sped a yoga ball up
        // to 7.8 m/s).
        let follow = FootTarget {
            ground: strike.ground + fwd * 0.2 + Vec3::Y * 0.1,
            yaw: h,
            pitch: 0.5,
        };
        // The foot accelerates into the object and meets it at the kick's launch speed, then
        // follows through slower than the object, which leaves it. (A strike timed by the plan's
        // duration alone met the object at about 10 m/s: simulated boxes of 3 kg slid 8 m.)
        let speed = kick_speed_mps(self.object.mass_kg);
        let hit = frames_for_end_speed(windup.ground.distance(strike.ground), speed, 2..=30);
        let n_follow =
            frames_for_end_speed(strike.ground.distance(follow.ground), 0.8 * speed, 3..=30);
        let n_shift = n * 22 / 100;
        let n_wind = n * 24 / 100;
        let n_strike = hit + n_follow;
        let n_back = n.saturating_sub(n_shift + n_wind + n_strike).max(6);
        let p0 = self.cur.pelvis;
        let shift = -lft * (side * 0.06);
        self.animate(n_shift, |_, x, st| {
            let mut f = *st;
            f.pelvis = p0 + shift * smooth(x);
            f.pelvis_tilt.z = side * 0.04 * smooth(x);
            f
        });
        self.animate(n_wind, |_, x, st| {
            let mut f = *st;
            f.feet[s] = swing_foot(&plant, &windup, x, 0.09, 0.0, windup.pitch);
            f.bend = lerp(st.bend, 0.12, smooth(x));
            f
        });
        let start = self.cur;
        for k in 1..=n_strike {
            let x = k as f32 / n_strike as f32;
            let mut f = start;
            f.feet[s] = if k <= hit.max(1) {
                let u = k as f32 / hit.max(1) as f32;
                let u = u * u;
                FootTarget {
                    ground: windup.ground.lerp(strike.ground, u),
                    yaw: lerp(windup.yaw, strike.yaw, u),
                    pitch: lerp(windup.pitch, strike.pitch, u),
                }
            } else {
                let u = (k - hit) as f32 / (n_strike - hit).max(1) as f32;
                let u = 1.0 - (1.0 - u) * (1.0 - u);
                FootTarget {
                    ground: strike.ground.lerp(follow.ground, u),
                    yaw: strike.yaw,
                    pitch: lerp(strike.pitch, follow.pitch, u),
                }
            };
            f.bend = lerp(start.bend, -0.05, x);
            self.push(f);
            if k == hit.max(1) {
                let part = if s == 0 {
                    BodyPart::LeftFoot
                } else {
                    BodyPart::RightFoot
                };
                self.begin_contact(&[part], ContactKind::Strike);
                self.flight = Some(Flight::Roll {
                    start: self.cur.world_from_object,
                    dir: fwd,
                    speed,
                    decel: crate::motion::ROLL_DECEL_MPS2,
                    radius: r,
                    frame: self.frames.len(),
                });
            }
            if k == hit.max(1) + 2 {
                let part = if s == 0 {
                    BodyPart::LeftFoot
                } else {
                    BodyPart::RightFoot
                };
                self.end_contact(&[part]);
            }
        }
        let last = self.cur.feet[s];
        let home = plant;
        let mut end = self.cur;
        end.feet[s] = home;
        let settled = self.upright(&end, 1.0, 0.0).pelvis;
        self.animate(n_back, |_, x, st| {
            let mut f = *st;
            f.feet[s] = swing_foot(&last, &home, x, 0.09, last.pitch, 0.0);
            f.pelvis = st.pelvis.lerp(settled, smooth(x));
            f.pelvis_tilt.z = lerp(st.pelvis_tilt.z, 0.0, smooth(x));
            f.bend = lerp(st.bend, 0.04, smooth(x));
            f
        });
    }

    // ---- pushing, pulling, rolling ------------------------------------------------------

    /// The world direction of `d` relative to the current heading.
    fn world_dir(&self, d: Direction) -> Vec3 {
        let h = self.cur.heading;
        match d {
            Direction::Forward => forward(h),
            Direction::Backward => -forward(h),
            Direction::Left => left(h),
            Direction::Right => -left(h),
        }
    }

    /// Stands `standoff` from the object's side opposite `dir`, facing `facing` (world).
    ///
    /// Objects held by a pole or a rail at their centre line (a floor lamp, a clothes rack) are
    /// stood at from that line, [`POLE_STANDOFF_M`] away: from the side of the lamp's 54 cm
    /// shade, 69 cm from its pole, the hands fell 7 to 13 cm short of the pole and gripped
    /// nothing; nearer, the bending head goes into the shade (11 cm at 45 cm). Rising there after
    /// letting go did too, so the person steps back first ([`Self::let_go_after_walking`]).
    fn stand_for(&mut self, object_dir: Vec3, standoff: f32, place_if_needed: bool) {
        let to_side = |b: &Self, half: f32| {
            if grasp::style(b.object) == GraspStyle::Pole {
                (POLE_STANDOFF_M - half).max(0.1)
            } else {
                standoff
            }
        };
        if !self.placed && place_if_needed {
            let heading = libm::atan2f(object_dir.x, object_dir.z);
            self.turn_to(heading);
            let probe = grasp::placed(self.object, Vec3::ZERO, heading);
            let half = grasp::half_extent(self.object, &probe, object_dir);
            let at = self.ground() + object_dir * (to_side(self, half) + half);
            self.place_object(grasp::placed(self.object, at, heading));
            return;
        }
        let centre = grasp::world_bottom_centre(self.object, &self.cur.world_from_object);
        let half = grasp::half_extent(self.object, &self.cur.world_from_object, object_dir);
        self.walk_to(
            centre - object_dir * (half + to_side(self, half)),
            libm::atan2f(object_dir.x, object_dir.z),
        );
    }

    /// Grips for pressing on the near face (push) of the object.
    fn press_grips(&self, hands: [bool; 2]) -> [Option<Grip>; 2] {
        let w = &self.cur.world_from_object;
        let h = self.cur.heading;
        let (fwd, lft) = (forward(h), left(h));
        if grasp::style(self.object) == GraspStyle::Pole {
            return grasp::grips(self.object, w, h, hands);
        }
        let bottom = grasp::world_bottom_centre(self.object, w);
        let size = self.object.size();
        let depth = grasp::half_extent(self.object, w, fwd);
        let width = grasp::half_extent(self.object, w, lft);
        let mut out = [None, None];
        for s in 0..2 {
            if !hands[s] {
                continue;
            }
            let side = if s == 0 { 1.0 } else { -1.0 };
            let point = if self.object.class == ObjectClass::Kickable {
                let r = 0.5 * size.y;
                bottom
                    + Vec3::Y * r
                    + (-fwd * 0.6 + Vec3::Y * 0.7 + lft * (side * 0.35)).normalize() * r
            } else {
                bottom + Vec3::Y * press_height(size.y, depth) - fwd * depth
                    + lft * (side * (width - 0.04).clamp(0.0, 0.2))
            };
            let g = Grip {
                point,
                fingers: (Vec3::Y + lft * side * 0.3).normalize(),
                palm: fwd,
            };
            out[s] = Some(Grip::from_world(&g, w));
        }
        out
    }

    /// Reaches to `grips` (object frame) and attaches the object to the body. Returns the crouch
    /// reached in, for the walk that pushes or pulls the object.
    ///
    /// A press (a push) is reached in a crouch the person can walk forward in, squatting at most
    /// [`MAX_WALKING_DROP_M`] and bending over with the pelvis tilted. A grip (a pull) is reached
    /// as a pick-up reaches ([`Self::crouch_for`]): in the tilted crouch the hand went 6 cm into
    /// the end of a long box it pulled.
    fn reach_to(&mut self, grips: [Option<Grip>; 2], kind: ContactKind) -> Crouch {
        let w = self.cur.world_from_object;
        let in_world = grips.map(|g| g.map(|g| g.in_world(&w)));
        let targets: Vec<(usize, Vec3)> = (0..2)
            .filter_map(|s| in_world[s].map(|g| (s, g.point)))
            .collect();
        let c = if kind == ContactKind::Press {
            self.crouch_within(&targets, MAX_WALKING_DROP_M, 4).0
        } else {
            self.crouch_for(&targets)
        };
        let n = self.frames_for(None, 0.8, 0.4);
        self.animate(n, |b, x, s| {
            let mut f = b.crouched(s, &c, ease_in_out(x));
            Self::hands_to(&mut f, s, &in_world, x, 0.05);
            f
        });
        self.begin_contact(&Self::grip_parts(&grips), kind);
        let rel = body_frame(&self.cur)
            .inverse()
            .mul(&self.cur.world_from_object);
        self.hold = Some(Hold {
            grips,
            anchor: Anchor::Body(rel),
        });
        c
    }

    /// Whether a push grips the object and walks it forward, as a person pushes a table by its
    /// edges, instead of pressing on its near face ([`press_height`]): objects that a press
    /// cannot slide.
    /// - Furniture on legs (tables, chairs over 0.7 m): at that height the hands meet the gap
    ///   between the legs, or a leg, and lifting them into the top edge's underside flipped the
    ///   table over.
    /// - Tall objects held by a pole or handle (a floor lamp, a vacuum cleaner).
    /// - Objects that the press would tip over the far edge of their footprint
    ///   ([`press_slides`]): a monitor on its stand, a tapered bin, a rolled mat, a stool on
    ///   splayed legs.
    ///
    /// Balls are always pressed: they roll.
    fn push_grips_object(&self) -> bool {
        let size = self.object.size();
        let furniture = match self.object.class {
            ObjectClass::Pushable => true,
            ObjectClass::Sittable => size.y > 0.7,
            ObjectClass::Kickable => return false,
            _ => false,
        };
        if furniture || grasp::style(self.object) == GraspStyle::Pole {
            return true;
        }
        let w = &self.cur.world_from_object;
        let fwd = forward(self.cur.heading);
        let depth = grasp::half_extent(self.object, w, fwd);
        let support = grasp::support_extent(self.object, w, fwd);
        !press_slides(press_height(size.y, depth), support)
    }

    pub(super) fn push_object(
        &mut self,
        hands: Hands,
        direction: Direction,
        distance_m: Option<f32>,
        duration_s: Option<f32>,
        rolling: bool,
    ) {
        self.stand();
        if self.hold.is_some() {
            self.put_down(None);
        }
        let dir = self.world_dir(direction);
        self.stand_for(dir, 0.42, true);
        let (grips, kind) = if !rolling && self.push_grips_object() {
            let w = &self.cur.world_from_object;
            let grips = grasp::grips(self.object, w, self.cur.heading, self.gripping(hands));
            (grips, ContactKind::Hold)
        } else {
            (self.press_grips(which(hands)), ContactKind::Press)
        };
        let stoop = self.reach_to(grips, kind);
        let start = self.frames.len();
        let origin = self.ground();
        let spin_start = self.cur.world_from_object;
        self.walk_distance_stooped(
            Direction::Forward,
            distance_m.unwrap_or(1.5),
            duration_s,
            Some(stoop),
        );
        if rolling {
            self.spin_rolled(start, origin, dir, spin_start);
        }
        self.hold = None;
        self.let_go_after_walking(&grips, stoop);
    }

    /// Lets go of what a push or pull walked along in the crouch `stoop`, and stands up. From an
    /// object held by a pole the person first steps back [`POLE_STEP_BACK_M`], still stooped:
    /// rising at the pole brought the head up into the floor lamp's shade (6 to 9 cm).
    fn let_go_after_walking(&mut self, grips: &[Option<Grip>; 2], stoop: Crouch) {
        let parts = Self::grip_parts(grips);
        if grasp::style(self.object) == GraspStyle::Pole {
            self.release_hands(14, &parts, false);
            self.walk_distance_stooped(Direction::Backward, POLE_STEP_BACK_M, None, Some(stoop));
            self.animate(12, |b, x, s| b.upright(s, smooth(x), 0.0));
        } else {
            self.release_hands(14, &parts, true);
        }
    }

    /// Rolls the object (as a ball) over frames `start..` by the distance the body moved.
    fn spin_rolled(&mut self, start: usize, origin: Vec3, dir: Vec3, at_start: RigidTransform) {
        let r = (0.5 * self.object.size().y).max(0.03);
        let axis = Vec3::Y.cross(dir).normalize_or(Vec3::X);
        let centre_in_object = grasp::bottom_centre(self.object) + Vec3::Y * r;
        for f in self.frames.iter_mut().skip(start) {
            let moved = (Vec3::new(f.pelvis.x, 0.0, f.pelvis.z) - origin).dot(dir);
            let spin = Quat::from_axis_angle(axis, moved / r);
            let centre = f.world_from_object.transform_point(centre_in_object);
            let rot = spin * at_start.rotation;
            f.world_from_object = RigidTransform::new(rot, centre - rot * centre_in_object);
        }
        if let Some(f) = self.frames.last() {
            self.cur.world_from_object = f.world_from_object;
        }
    }

    pub(super) fn pull_object(
        &mut self,
        hands: Hands,
        direction: Direction,
        distance_m: Option<f32>,
        duration_s: Option<f32>,
    ) {
        self.stand();
        if self.hold.is_some() {
            self.put_down(None);
        }
        // Face the object with the pull direction behind.
        let pull = self.world_dir(direction);
        let standoff = if self.object.class == ObjectClass::Kickable {
            BALL_PULL_STANDOFF_M
        } else {
            PULL_STANDOFF_M
        };
        self.stand_for(-pull, standoff, true);
        let grips = grasp::grips(
            self.object,
            &self.cur.world_from_object,
            self.cur.heading,
            self.gripping(hands),
        );
        let stoop = self.reach_to(grips, ContactKind::Hold);
        self.walk_distance_stooped(
            Direction::Backward,
            distance_m.unwrap_or(1.0),
            duration_s,
            Some(stoop),
        );
        self.hold = None;
        self.let_go_after_walking(&grips, stoop);
    }

    pub(super) fn roll_with_foot(
        &mut self,
        s: usize,
        direction: Direction,
        distance_m: Option<f32>,
        duration_s: Option<f32>,
    ) {
        self.stand();
        if self.hold.is_some() {
            self.put_down(None);
        }
        let dir = self.world_dir(direction);
        self.stand_for(dir, 0.3, true);
        let part = if s == 0 {
            BodyPart::LeftFoot
        } else {
            BodyPart::RightFoot
        };
        self.begin_contact(&[part], ContactKind::Press);
        let rel = body_frame(&self.cur)
            .inverse()
            .mul(&self.cur.world_from_object);
        self.hold = Some(Hold {
            grips: [None, None],
            anchor: Anchor::Body(rel),
        });
        let start = self.frames.len();
        let origin = self.ground();
        let at_start = self.cur.world_from_object;
        self.walk_distance(Direction::Forward, distance_m.unwrap_or(2.0), duration_s);
        self.spin_rolled(start, origin, dir, at_start);
        self.hold = None;
        self.end_contact(&[part]);
    }

    // ---- held-object manipulation ------------------------------------------------------

    fn ensure_held(&mut self, hands: Hands) {
        if self.hold.is_none() {
            self.pick_up(hands, None);
        }
    }

    /// The grip height offset of the held object's grips above its bottom (for poses).
    fn grip_height(&self) -> f32 {
        match grasp::style(self.object) {
            GraspStyle::Sides => grasp::side_grip_height(self.object),
            GraspStyle::TopHandle => self.object.size().y,
            GraspStyle::Pole => grasp::pole_grip_heights(self.object.size().y)[0],
        }
    }

    /// How far in front of the body (metres) the held object's bottom centre goes so that its near
    /// side keeps clear of the body: `ahead`, or more for an object deep along the body's forward
    /// direction as it is held now, 17 cm (the torso's front, as in [`grasp::carry_pose`]) plus
    /// half its depth. Passed from hand to hand in front of the body 32 cm ahead, a suitcase
    /// carried with its long side forward went through the thighs and the belly.
    fn clear_ahead(&self, ahead: f32) -> f32 {
        let rotation = RigidTransform::new(self.held_rel().rotation, Vec3::ZERO);
        ahead.max(0.17 + grasp::half_extent(self.object, &rotation, Vec3::Z))
    }

    /// A body-frame pose for the held object with its grips at `grip_y`, `ahead` metres in front,
    /// keeping its current rotation relative to the body.
    fn rel_at(&self, lateral: f32, grip_y: f32, ahead: f32) -> RigidTransform {
        let rel = self.held_rel();
        let bottom_in_object = grasp::bottom_centre(self.object);
        let bottom = Vec3::new(lateral, grip_y - self.grip_height(), ahead);
        RigidTransform::new(rel.rotation, bottom - rel.rotation * bottom_in_object)
    }

    pub(super) fn lift_overhead(&mut self, hands: Hands, duration_s: Option<f32>) {
        self.ensure_held(hands);
        let n = self.frames_for(duration_s, 3.0, 1.2);
        let carry = self.held_rel();
        let depth = 0.5 * self.object.size().z;
        let gh = self.grip_height();
        let head_top = self.rig.rest(joint::HEAD).y + 0.17;
        let grip_y = 1.86f32;
        let ahead = if grip_y - gh < head_top + 0.02 {
            0.12 + depth
        } else {
            0.1
        };
        let up = self.rel_at(0.0, grip_y, ahead);
        let (n1, n3) = (n * 35 / 100, n * 35 / 100);
        self.move_held(n1, up, smooth);
        self.animate(n.saturating_sub(n1 + n3).max(2), |_, _, s| {
            let mut f = *s;
            f.shrug = [1.0, 1.0];
            f
        });
        self.move_held(n3, carry, smooth);
    }

    pub(super) fn throw(
        &mut self,
        hands: Hands,
        direction: Direction,
        distance_m: Option<f32>,
        duration_s: Option<f32>,
    ) {
        self.ensure_held(hands);
        let turn = match direction {
            Direction::Forward => 0.0,
            Direction::Backward => core::f32::consts::PI,
            Direction::Left => core::f32::consts::FRAC_PI_2,
            Direction::Right => -core::f32::consts::FRAC_PI_2,
        };
        if turn != 0.0 {
            self.turn_by(turn, None);
        }
        let n = self.frames_for(duration_s, 1.6, 0.8);
        let one_hand = self
            .hold
            .is_some_and(|h| h.grips.iter().filter(|g| g.is_some()).count() == 1);
        let side = self.hold.map_or(1.0, |h| {
            if h.grips[0].is_some() && h.grips[1].is_none() {
                1.0
            } else {
                -1.0
            }
        });
        // The wind-up goes round the shoulders rather than through them: one-handed the object
        // swings out to the side before going back. On a straight path the hands passed a few
        // centimetres from the shoulder, where the arm's IK has no stable solution and the upper
        // arm flipped. Two-handed it is a chest pass: drawn in to the chest, then pushed out
        // forward and up. (An overhead wind-up took the wrists past their limits: the two hands
        // turned up to 120 degrees against each other, which no rigid object held in both can
        // follow, and the simulated grip tore.)
        let (via, wind, release) = if one_hand {
            (
                Some(self.rel_at(side * 0.46, 1.30, 0.14)),
                self.rel_at(side * 0.36, 1.62, -0.26),
                self.rel_at(side * 0.2, 1.45, 0.45),
            )
        } else {
            // The release is short of the arms' full reach, where the IK would slow the hands
            // (and the object with them) just before they let go.
            let depth = 0.5 * self.object.size().z;
            (
                Some(self.rel_at(0.0, 1.20, (0.26 + depth).min(0.5))),
                self.rel_at(0.0, 1.26, (0.10 + depth).min(0.34)),
                self.rel_at(0.0, 1.38, (0.34 + depth).min(0.55)),
            )
        };
        let n_wind = n * 40 / 100;
        if let Some(via) = via {
            let n_via = n_wind / 2;
            self.move_held(n_via, via, smooth);
            self.move_held(n_wind - n_via, wind, smooth);
        } else {
            self.move_held(n_wind, wind, smooth);
        }
        // The throw accelerates the object along the wind-up-to-release path (eased in, x²), and
        // it leaves the hands at the speed of that path's last frame: the launch velocity. The
        // throw takes as many frames as make that launch land about `distance` from the body.
        let dist = distance_m.unwrap_or(2.5).max(0.3);
        let body = body_frame(&self.cur);
        let path_in_world = body.rotation * (release.translation - wind.translation);
        let path_len = path_in_world.length();
        let dir = path_in_world.normalize_or(forward(self.cur.heading));
        let release_bottom = {
            let at_release = body.mul(&release);
            grasp::world_bottom_centre(self.object, &at_release).y
        };
        let launch_speed = |frames: usize| eased_end_speed(path_len, frames);
        let range = |speed: f32| {
            let v = dir * speed;
            let t = landing_time_s(v.y, release_bottom);
            libm::sqrtf(v.x * v.x + v.z * v.z) * t
        };
        let wanted = (dist - 0.45).max(0.2);
        let max_throw = (n * 30 / 100).max(3);
        let n_throw = frames_minimising(3..=max_throw, |k| (range(launch_speed(k)) - wanted).abs());
        self.move_held(n_throw, release, |x| x * x);
        let start = self.cur.world_from_object;
        let bottom = grasp::world_bottom_centre(self.object, &start).y;
        self.flight = Some(Flight::Ballistic {
            start,
            v: dir * launch_speed(n_throw),
            frame: self.frames.len(),
            bottom,
        });
        let parts = self
            .hold
            .map(|h| Self::grip_parts(&h.grips))
            .unwrap_or_default();
        self.hold = None;
        self.release_hands(n.saturating_sub(n_wind + n_throw).max(6), &parts, true);
    }

    pub(super) fn catch(&mut self, hands: Hands, duration_s: Option<f32>) {
        if self.hold.is_some() {
            self.hold_still(10);
            return;
        }
        self.stand();
        let n = self.frames_for(duration_s, 1.6, 0.8);
        let h = self.cur.heading;
        let fwd = forward(h);
        let body = body_frame(&self.cur);
        // The catch pose: held in front at the carry height.
        let probe = grasp::placed(self.object, Vec3::ZERO, h);
        let carry_rel = grasp::carry_pose(self.object, &probe, &body, 1);
        let carry_rel = if grasp::style(self.object) == GraspStyle::TopHandle {
            let gh = self.object.size().y;
            let bottom = Vec3::new(0.0, 1.05 - 0.5 * gh, 0.3);
            RigidTransform::new(Quat::IDENTITY, bottom - grasp::bottom_centre(self.object))
        } else {
            carry_rel
        };
        let arrive = body.mul(&carry_rel);
        let launch = RigidTransform::new(
            arrive.rotation,
            arrive.translation + fwd * 3.0 + Vec3::Y * 0.1,
        );
        if !self.placed {
            self.place_object(launch);
        }
        let flight_n = (n as f32 * 0.55) as usize;
        let from = self.cur.world_from_object;
        let grips = grasp::grips(self.object, &arrive, h, self.gripping(hands));
        let in_world = grips.map(|g| g.map(|g| g.in_world(&arrive)));
        self.animate(flight_n.max(2), |_, x, s| {
            let mut f = *s;
            let mut p = from.translation.lerp(arrive.translation, x);
            p.y += 0.6 * 4.0 * x * (1.0 - x);
            f.world_from_object = RigidTransform::new(from.rotation.slerp(arrive.rotation, x), p);
            Self::hands_to(&mut f, s, &in_world, (x * 1.3).min(1.0), 0.12);
            f
        });
        self.begin_contact(&Self::grip_parts(&grips), ContactKind::Hold);
        self.hold = Some(Hold {
            grips,
            anchor: Anchor::Body(carry_rel),
        });
        let absorb = self.rel_at(
            carry_rel.translation.x,
            1.0,
            0.17 + 0.5 * self.object.size().z,
        );
        self.move_held(n.saturating_sub(flight_n).max(4), absorb, smooth);
    }

    pub(super) fn hand_over(&mut self, from: usize, to: usize, duration_s: Option<f32>) {
        if from == to {
            self.hold_still(10);
            return;
        }
        self.ensure_held(if from == 0 { Hands::Left } else { Hands::Right });
        let n = self.frames_for(duration_s, 2.0, 0.8);
        let ahead = self.clear_ahead(0.32);
        let centre = self.rel_at(0.0, 1.05, ahead);
        let n1 = n * 30 / 100;
        let bottom_now = self
            .held_rel()
            .transform_point(grasp::bottom_centre(self.object));
        if bottom_now.z < ahead - 0.05 {
            // Out in front first, then across: straight across from where it hung at the side,
            // a suitcase went 12 cm through the thigh.
            self.move_held(n1 / 2, self.rel_at(bottom_now.x, 1.05, ahead), smooth);
            self.move_held(n1 - n1 / 2, centre, smooth);
        } else {
            self.move_held(n1, centre, smooth);
        }
        // The receiving hand grips its side.
        let h = self.cur.heading;
        let new = grasp::grips(
            self.object,
            &self.cur.world_from_object,
            h,
            [to == 0, to == 1],
        );
        let new_world = new.map(|g| g.map(|g| g.in_world(&self.cur.world_from_object)));
        self.animate(n * 25 / 100, |_, x, s| {
            let mut f = *s;
            Self::hands_to(&mut f, s, &new_world, x, 0.06);
            f
        });
        self.begin_contact(&[hand_part(to)], ContactKind::Hold);
        if let Some(hold) = &mut self.hold {
            hold.grips[to] = new[to];
            hold.grips[from] = None;
        }
        // The giving hand lets go while the object moves to the other side.
        self.end_contact(&[hand_part(from)]);
        let side = if to == 0 { 1.0 } else { -1.0 };
        let target = self.rel_at(side * 0.15, 1.0, self.clear_ahead(0.3));
        let from_rel = self.held_rel();
        let from_hand = self.cur.hands[from];
        self.animate(n.saturating_sub(n1 + n * 25 / 100).max(4), |b, x, s| {
            let mut f = *s;
            if let Some(hh) = &mut b.hold {
                hh.anchor = Anchor::Body(lerp_pose(&from_rel, &target, smooth(x)));
            }
            f.hands[from] = HandTarget {
                weight: 1.0 - smooth(x / 0.7),
                grip: from_hand.grip - Vec3::Y * (0.1 * x),
                ..from_hand
            };
            f
        });
        self.cur.hands[from] = HandTarget::FREE;
    }

    pub(super) fn rotate_held(
        &mut self,
        angle_deg: f32,
        axis: Axis,
        clockwise: bool,
        duration_s: Option<f32>,
    ) {
        self.ensure_held(Hands::Both);
        let n = self.frames_for(duration_s, 2.0, 0.6);
        let sign = if clockwise { -1.0 } else { 1.0 };
        let axis_body = match axis {
            Axis::Vertical => Vec3::Y,
            Axis::Forward => Vec3::Z,
            Axis::Sideways => Vec3::X,
        };
        let angle = sign * angle_deg.to_radians();
        let rel0 = self.held_rel();
        let centre_in_object = 0.5 * (self.object.min_in_object + self.object.max_in_object);
        let centre_body = rel0.transform_point(centre_in_object);
        // The hands stay put relative to the body while the object turns between them.
        let world_from_body = body_frame(&self.cur);
        let hands_body = self.cur.hands.map(|h| HandTarget {
            grip: world_from_body.inverse().transform_point(h.grip),
            fingers: world_from_body.inverse().transform_vector(h.fingers),
            palm: world_from_body.inverse().transform_vector(h.palm),
            ..h
        });
        let grips_before = self.hold.map(|h| h.grips).unwrap_or([None, None]);
        if let Some(h) = &mut self.hold {
            h.grips = [None, None];
        }
        self.animate(n, |b, x, s| {
            let q = Quat::from_axis_angle(axis_body, angle * smooth(x));
            let rot = q * rel0.rotation;
            let rel = RigidTransform::new(rot, centre_body - rot * centre_in_object);
            if let Some(h) = &mut b.hold {
                h.anchor = Anchor::Body(rel);
            }
            let mut f = *s;
            let wb = body_frame(s);
            for k in 0..2 {
                if grips_before[k].is_some() {
                    f.hands[k] = HandTarget {
                        grip: wb.transform_point(hands_body[k].grip),
                        fingers: wb.transform_vector(hands_body[k].fingers),
                        palm: wb.transform_vector(hands_body[k].palm),
                        ..hands_body[k]
                    };
                }
            }
            f
        });
        // Re-grip where the hands are now.
        let w = self.cur.world_from_object;
        let regrip = [0, 1].map(|k| {
            grips_before[k].map(|_| {
                let h = self.cur.hands[k];
                Grip::from_world(
                    &Grip {
                        point: h.grip,
                        fingers: h.fingers,
                        palm: h.palm,
                    },
                    &w,
                )
            })
        });
        if let Some(h) = &mut self.hold {
            h.grips = regrip;
        }
    }

    pub(super) fn shake(&mut self, hands: Hands, duration_s: Option<f32>) {
        self.ensure_held(hands);
        let n = self.frames_for(duration_s, 1.6, 0.5);
        let rel0 = self.held_rel();
        let hz = self.rng.range_f32(2.2, 3.0);
        self.animate(n, |b, x, s| {
            let t = x * n as f32 / 30.0;
            let env = libm::sinf(core::f32::consts::PI * x).min(0.8) / 0.8;
            let w = core::f32::consts::TAU * hz * t;
            let offset = Vec3::new(0.07 * libm::sinf(w), 0.025 * libm::sinf(2.0 * w), 0.0) * env;
            if let Some(h) = &mut b.hold {
                h.anchor = Anchor::Body(RigidTransform::new(
                    rel0.rotation,
                    rel0.translation + offset,
                ));
            }
            *s
        });
    }

    pub(super) fn bounce(&mut self, hands: Hands, duration_s: Option<f32>) {
        let one = match hands {
            Hands::Left => 0,
            Hands::Right => 1,
            Hands::Both => self.style.handed,
        };
        self.ensure_held(hands);
        let n = self.frames_for(duration_s, 3.0, 1.0);
        let side = if one == 0 { 1.0 } else { -1.0 };
        let size = self.object.size();
        // Dribble pose: the ball at the side in front, the hand on top.
        let top_y = 0.95f32;
        let bottom_in_object = grasp::bottom_centre(self.object);
        let rel_top = RigidTransform::new(
            self.held_rel().rotation,
            Vec3::new(side * 0.22, top_y - size.y, 0.38)
                - self.held_rel().rotation * bottom_in_object,
        );
        self.move_held(12, rel_top, smooth);
        let parts = self
            .hold
            .map(|h| Self::grip_parts(&h.grips))
            .unwrap_or_default();
        self.end_contact(&parts);
        let top_grip = Grip {
            point: bottom_in_object + Vec3::Y * size.y,
            fingers: Vec3::Z,
            palm: Vec3::NEG_Y,
        };
        let rel = self.held_rel();
        let other = 1 - one;
        let other_hand = self.cur.hands[other];
        self.hold = Some(Hold {
            grips: [None, None],
            anchor: Anchor::Body(rel),
        });
        let period = 18usize;
        let cycles = (n / period).max(1);
        for c in 0..cycles {
            let start_rel = rel;
            self.begin_contact(&[hand_part(one)], ContactKind::Strike);
            for k in 1..=period {
                if k == 3 {
                    self.end_contact(&[hand_part(one)]);
                }
                let x = k as f32 / period as f32;
                // Ball height above its top position: down to the floor and back (a bounce).
                let drop = (top_y - size.y).max(0.0);
                let arc = 2.0 * x - 1.0;
                let y = -drop * (1.0 - arc * arc);
                let r =
                    RigidTransform::new(start_rel.rotation, start_rel.translation + Vec3::Y * y);
                if let Some(h) = &mut self.hold {
                    h.anchor = Anchor::Body(r);
                }
                let mut f = self.cur;
                let hand_dip = 0.08 * libm::sinf(core::f32::consts::PI * (x / 0.3).min(1.0));
                let world_from_body = body_frame(&f);
                let top_world = world_from_body
                    .mul(&start_rel)
                    .transform_point(top_grip.point);
                f.hands[one] = HandTarget {
                    weight: 1.0,
                    grip: top_world - Vec3::Y * hand_dip,
                    fingers: world_from_body.transform_vector(Vec3::Z),
                    palm: Vec3::NEG_Y,
                };
                if c == 0 {
                    f.hands[other] = HandTarget {
                        weight: other_hand.weight * (1.0 - smooth(x)),
                        ..other_hand
                    };
                }
                self.push(f);
            }
        }
        // Catch it again with the dribbling hand.
        self.begin_contact(&[hand_part(one)], ContactKind::Hold);
        let w = self.cur.world_from_object;
        let g = Grip::from_world(&top_grip.in_world(&w), &w);
        let mut grips = [None, None];
        grips[one] = Some(g);
        self.hold = Some(Hold {
            grips,
            anchor: Anchor::Body(self.held_rel()),
        });
        self.cur.hands[other] = HandTarget::FREE;
        self.hold_still(6);
    }

    pub(super) fn touch(&mut self, hands: Hands, duration_s: Option<f32>) {
        if self.hold.is_some() {
            self.hold_still(10);
            return;
        }
        self.face_object(0.3);
        let n = self.frames_for(duration_s, 1.2, 0.3);
        let w = self.cur.world_from_object;
        let h = self.cur.heading;
        let (fwd, lft) = (forward(h), left(h));
        let bottom = grasp::world_bottom_centre(self.object, &w);
        let size = self.object.size();
        let depth = grasp::half_extent(self.object, &w, fwd);
        let mut grips = [None, None];
        for s in 0..2 {
            if !which(hands)[s] {
                continue;
            }
            let side = if s == 0 { 1.0 } else { -1.0 };
            grips[s] = Some(if size.y < 1.2 {
                Grip {
                    point: bottom + Vec3::Y * (size.y + 0.01) - fwd * (0.5 * depth)
                        + lft * (side * 0.09),
                    fingers: fwd,
                    palm: Vec3::NEG_Y,
                }
            } else {
                Grip {
                    point: bottom + Vec3::Y * 1.0 - fwd * (depth + 0.01) + lft * (side * 0.09),
                    fingers: Vec3::Y,
                    palm: fwd,
                }
            });
        }
        let targets: Vec<(usize, Vec3)> = (0..2)
            .filter_map(|s| grips[s].map(|g: Grip| (s, g.point)))
            .collect();
        let c = self.crouch_for(&targets);
        self.animate(18, |b, x, s| {
            let mut f = b.crouched(s, &c, ease_in_out(x));
            Self::hands_to(&mut f, s, &grips, x, 0.05);
            f
        });
        let parts: Vec<BodyPart> = (0..2)
            .filter(|&s| grips[s].is_some())
            .map(hand_part)
            .collect();
        self.begin_contact(&parts, ContactKind::Press);
        self.hold_still(n);
        self.release_hands(14, &parts, true);
    }

    pub(super) fn wear(&mut self, duration_s: Option<f32>) {
        if self.worn {
            self.hold_still(10);
            return;
        }
        self.ensure_held(Hands::Both);
        let n = self.frames_for(duration_s, 2.2, 1.0);
        let side = self
            .hold
            .map_or(-1.0, |h| if h.grips[1].is_some() { -1.0 } else { 1.0 });
        let depth = 0.5 * self.object.size().z;
        let over = self.rel_at(side * 0.22, 1.5, 0.02);
        let n1 = n * 40 / 100;
        self.move_held(n1, over, smooth);
        let back_rot = Quat::from_rotation_y(core::f32::consts::PI);
        let bottom_in_object = grasp::bottom_centre(self.object);
        let back = RigidTransform::new(
            back_rot,
            Vec3::new(0.0, 0.93, -0.13 - depth) - back_rot * bottom_in_object,
        );
        let from_rel = self.held_rel();
        let n2 = n * 30 / 100;
        self.animate(n2, |b, x, s| {
            if let Some(h) = &mut b.hold {
                h.anchor = Anchor::Body(lerp_pose(&from_rel, &back, smooth(x)));
            }
            *s
        });
        self.begin_contact(&[BodyPart::Back], ContactKind::Support);
        let parts = self
            .hold
            .map(|h| Self::grip_parts(&h.grips))
            .unwrap_or_default();
        self.hold = Some(Hold {
            grips: [None, None],
            anchor: Anchor::Body(back),
        });
        self.release_hands(n.saturating_sub(n1 + n2).max(6), &parts, false);
        self.worn = true;
    }

    pub(super) fn take_off(&mut self, duration_s: Option<f32>) {
        if !self.worn {
            if self.hold.is_some() {
                self.put_down(duration_s);
            } else {
                self.hold_still(10);
            }
            return;
        }
        let n = self.frames_for(duration_s, 1.6, 0.8);
        // The right hand takes the top handle over the shoulder, then brings it round to the front.
        let s = self.style.handed;
        let w = self.cur.world_from_object;
        let top = grasp::bottom_centre(self.object) + Vec3::Y * self.object.size().y;
        let g = Grip {
            point: w.transform_point(top),
            fingers: w.transform_vector(Vec3::Z),
            palm: Vec3::NEG_Y,
        };
        let mut gw = [None, None];
        gw[s] = Some(g);
        self.animate(n / 3, |_, x, st| {
            let mut f = *st;
            Self::hands_to(&mut f, st, &gw, x, 0.05);
            f
        });
        self.end_contact(&[BodyPart::Back]);
        self.begin_contact(&[hand_part(s)], ContactKind::Hold);
        let mut grips = [None, None];
        grips[s] = Some(Grip::from_world(&g, &w));
        self.hold = Some(Hold {
            grips,
            anchor: Anchor::Body(self.held_rel()),
        });
        self.worn = false;
        let side = if s == 0 { 1.0 } else { -1.0 };
        let front = self.rel_at(side * 0.25, 1.1, 0.25);
        let front = RigidTransform::new(
            Quat::IDENTITY,
            front.translation + front.rotation * grasp::bottom_centre(self.object)
                - grasp::bottom_centre(self.object),
        );
        self.move_held(n / 3, front, smooth);
        self.put_down(None);
    }

    pub(super) fn put_on_shoulder(&mut self, s: usize, duration_s: Option<f32>) {
        self.ensure_held(Hands::Both);
        let n = self.frames_for(duration_s, 2.0, 0.8);
        let side = if s == 0 { 1.0 } else { -1.0 };
        let q = Quat::from_rotation_y(core::f32::consts::FRAC_PI_2);
        let tmp = RigidTransform::new(q, Vec3::ZERO);
        let thick = grasp::half_extent(self.object, &tmp, Vec3::X);
        let bottom_in_object = grasp::bottom_centre(self.object);
        let shoulder_top = self.rig.rest(joint::SHOULDER[s]).y + 0.09;
        let on = RigidTransform::new(
            q,
            Vec3::new(side * (0.1 + thick), shoulder_top, 0.0) - q * bottom_in_object,
        );
        let n1 = n * 60 / 100;
        let up = RigidTransform::new(q, on.translation + Vec3::Y * 0.12);
        let from = self.held_rel();
        self.animate(n1, |b, x, st| {
            let e = smooth(x);
            let mid = lerp_pose(&from, &up, e);
            let rel = lerp_pose(&mid, &on, smooth((x - 0.6) / 0.4));
            if let Some(h) = &mut b.hold {
                h.anchor = Anchor::Body(rel);
            }
            *st
        });
        let shoulder = if s == 0 {
            BodyPart::LeftShoulder
        } else {
            BodyPart::RightShoulder
        };
        self.begin_contact(&[shoulder], ContactKind::Support);
        // The other hand lets go; the shoulder-side hand keeps the object steady.
        let other = 1 - s;
        let had_other = self.hold.is_some_and(|h| h.grips[other].is_some());
        if had_other {
            self.end_contact(&[hand_part(other)]);
            if let Some(h) = &mut self.hold {
                h.grips[other] = None;
            }
            let hand = self.cur.hands[other];
            self.animate(n.saturating_sub(n1).max(4), |_, x, st| {
                let mut f = *st;
                f.hands[other] = HandTarget {
                    weight: 1.0 - smooth(x),
                    ..hand
                };
                f
            });
            self.cur.hands[other] = HandTarget::FREE;
        } else {
            self.hold_still(n.saturating_sub(n1).max(4));
        }
    }

    pub(super) fn balance_on_head(&mut self, duration_s: Option<f32>) {
        self.ensure_held(Hands::Both);
        let n = self.frames_for(duration_s, 3.0, 1.0);
        let head_top = self.rig.rest(joint::HEAD).y + 0.16;
        let bottom_in_object = grasp::bottom_centre(self.object);
        let rot = self.held_rel().rotation;
        let on = RigidTransform::new(
            rot,
            Vec3::new(0.0, head_top, -0.01) - rot * bottom_in_object,
        );
        let n1 = n * 40 / 100;
        let up = RigidTransform::new(rot, on.translation + Vec3::Y * 0.1 + Vec3::Z * 0.1);
        let from = self.held_rel();
        self.animate(n1, |b, x, st| {
            let rel = lerp_pose(
                &lerp_pose(&from, &up, smooth(x)),
                &on,
                smooth((x - 0.6) / 0.4),
            );
            if let Some(h) = &mut b.hold {
                h.anchor = Anchor::Body(rel);
            }
            *st
        });
        self.begin_contact(&[BodyPart::Head], ContactKind::Support);
        let parts = self
            .hold
            .map(|h| Self::grip_parts(&h.grips))
            .unwrap_or_default();
        self.hold = Some(Hold {
            grips: [None, None],
            anchor: Anchor::Body(on),
        });
        self.release_hands(n.saturating_sub(n1).max(6), &parts, false);
    }

    pub(super) fn sweep(&mut self, hands: Hands, duration_s: Option<f32>) {
        self.ensure_held(hands);
        let n = self.frames_for(duration_s, 3.0, 1.0);
        let rel0 = self.held_rel();
        let bottom_in_object = grasp::bottom_centre(self.object);
        let tilt = Quat::from_rotation_x(-0.35);
        let base = Vec3::new(0.0, 0.0, 0.62);
        let period = self.rng.range_f32(1.0, 1.4);
        let rel_at = move |t: f32, env: f32| {
            let rot = tilt * rel0.rotation;
            let slide = 0.22 * libm::sinf(core::f32::consts::TAU * t / period) * env;
            RigidTransform::new(rot, base + Vec3::Z * slide - rot * bottom_in_object)
        };
        let start = rel_at(0.0, 0.0);
        self.move_held(12, start, smooth);
        self.animate(n, |b, x, s| {
            let t = x * n as f32 / 30.0;
            let env = (libm::sinf(core::f32::consts::PI * x) * 1.5).min(1.0);
            if let Some(h) = &mut b.hold {
                h.anchor = Anchor::Body(rel_at(t, env));
            }
            let mut f = *s;
            f.bend = lerp(s.bend, 0.25, smooth(x * 4.0));
            f
        });
        self.move_held(12, rel0, smooth);
    }
}
