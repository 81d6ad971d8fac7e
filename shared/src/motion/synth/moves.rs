//! Building blocks the action families compose into key-posed steps with planted feet: crouching,
//! reaching and gripping, releasing, moving the held object, and the object's own flight.

use glam::{Quat, Vec3};

use super::super::grasp::{self, GraspStyle, Grip};
use super::super::rig::joint;
use super::super::solve::{self, smooth};
use super::super::targets::{FrameTargets, HandTarget, forward, left};
use super::{Anchor, Builder, Hold, body_frame, hand_part, lerp, which};
use crate::body::BodyPart;
use crate::geometry::RigidTransform;
use crate::motion::ContactKind;
use crate::object::ObjectClass;
use crate::plan::{Direction, Hands};

pub(crate) const GRAVITY: f32 = 9.81;

/// How low and how bent the body goes to reach something.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Crouch {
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
pub(crate) enum Flight {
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

/// The speed (m/s) in the last frame of an ease-in `x²` over `frames` frames along `path_m`
/// metres, `path·(2k − 1)/k²` per frame; an ease-out `1 − (1 − x)²` moves as fast in its first.
pub(crate) fn eased_end_speed(path_m: f32, frames: usize) -> f32 {
    let k = frames as f32;
    path_m * 30.0 * (2.0 * k - 1.0) / (k * k)
}

/// The frame count of `range` with the smallest `miss` (the first of equals).
pub(crate) fn frames_minimising(
    range: std::ops::RangeInclusive<usize>,
    miss: impl Fn(usize) -> f32,
) -> usize {
    let start = *range.start();
    range
        .min_by(|&a, &b| miss(a).total_cmp(&miss(b)))
        .unwrap_or(start)
}

/// The number of frames (of `range`) whose eased motion over `path_m` metres ends at the speed
/// nearest `speed` (m/s), [`eased_end_speed`].
pub(crate) fn frames_for_end_speed(
    path_m: f32,
    speed: f32,
    range: std::ops::RangeInclusive<usize>,
) -> usize {
    frames_minimising(range, |k| (eased_end_speed(path_m, k) - speed).abs())
}

/// Seconds until an object launched with upward speed `vy` (m/s) from `bottom` metres above the
/// floor (its lowest point) lands.
pub(crate) fn landing_time_s(vy: f32, bottom: f32) -> f32 {
    (vy + libm::sqrtf(vy * vy + 2.0 * GRAVITY * bottom.max(0.0))) / GRAVITY
}

/// The deepest pelvis drop (metres) of a posture the person walks in: pushing or pulling a low
/// object, the back bends further instead.
pub(crate) const MAX_WALKING_DROP_M: f32 = 0.3;

/// How far (metres) from the object's near side a pull is reached from.
pub(crate) const PULL_STANDOFF_M: f32 = 0.4;

/// [`PULL_STANDOFF_M`] for a ball, gripped at its equator, which curves away from a hand that
/// falls short of it. From 0.4 m the squatting hands stopped 7 to 12 cm short of a basketball's
/// sides and 5 to 8 cm short of the yoga ball's: every basketball pull of `gen --seed 0` (34) was
/// `no_grasp`, the ball never touched, and one hand missed the yoga ball. (A box's side face runs
/// the whole depth the hand falls short by, so its grip holds; from 0.3 m the knees went 6 to 8 cm
/// into the boxes.)
pub(crate) const BALL_PULL_STANDOFF_M: f32 = 0.3;

/// Grip points lower than this (metres above the floor) are on the floor: [`Builder::crouch_for`]
/// tilts the pelvis to reach them.
pub(crate) const FLOOR_GRIP_M: f32 = 0.1;

/// Height above the object's bottom (metres) at which the hands press on the near face to push
/// an object `height` metres tall and `half_depth` metres deep from its centre to that face.
///
/// Near the top of objects taller than 1.3 m (capped at chest height). On objects under 1 m the
/// hands go lower, at 60% of the height and no higher than the half depth (but at least 12 cm
/// up), where the press tips the object least; whether it still tips is [`press_slides`]'s call,
/// on the object's footprint. Between 1 and 1.3 m it blends from one to the other.
pub(crate) fn press_height(height: f32, half_depth: f32) -> f32 {
    let tall = (0.8 * height).min(1.05);
    let low = (0.6 * height).min(half_depth.max(0.12));
    lerp(low, tall, smooth((height - 1.0) / 0.3))
}

/// How far (metres, horizontally) the person stands from the pole of an object held by a pole.
pub(crate) const POLE_STANDOFF_M: f32 = 0.58;
/// How far (metres) the person steps back from a pole-held object after walking it along.
pub(crate) const POLE_STEP_BACK_M: f32 = 0.3;

/// The floor friction coefficient up to which a push must slide the object rather than tip it
/// (the data's simulated floor and objects combine to 0.65).
pub(crate) const PUSH_FLOOR_FRICTION: f32 = 0.7;

/// The share of the footprint's lever that the push's tipping moment may use: the press is not a
/// point, and the walk's steps jolt it.
pub(crate) const PUSH_TIP_MARGIN: f32 = 0.8;

/// Whether a push at `press_m` above the floor slides an object rather than tips it over the far
/// edge of its footprint, `support_m` from its centre along the push, on floors up to
/// [`PUSH_FLOOR_FRICTION`]: the friction force times the press height must not outweigh the
/// weight times the lever to that edge ([`PUSH_TIP_MARGIN`] of it).
pub(crate) fn press_slides(press_m: f32, support_m: f32) -> bool {
    PUSH_FLOOR_FRICTION * press_m <= PUSH_TIP_MARGIN * support_m
}

pub(crate) fn ease_in_out(x: f32) -> f32 {
    smooth(x)
}

/// Interpolates two rigid transforms.
pub(crate) fn lerp_pose(a: &RigidTransform, b: &RigidTransform, t: f32) -> RigidTransform {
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
    /// the top of a low object held by its top (a 22 cm toolbox's lid is below a squatting
    /// hand's reach).
    pub(crate) fn crouch_for(&self, targets: &[(usize, Vec3)]) -> Crouch {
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
    pub(crate) fn crouch_within(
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
    pub(crate) fn crouched(&self, start: &FrameTargets, c: &Crouch, e: f32) -> FrameTargets {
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
    pub(crate) fn upright(&self, start: &FrameTargets, e: f32, back: f32) -> FrameTargets {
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
    pub(crate) fn hands_to(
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
                    spin: g.spin,
                };
            }
        }
    }

    /// Lets go with the hands that have weight, easing them back to hanging.
    pub(crate) fn release_hands(&mut self, n: usize, parts: &[BodyPart], rise_back: bool) {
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
    pub(crate) fn gripping(&self, hands: Hands) -> [bool; 2] {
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

    pub(crate) fn grip_parts(grips: &[Option<Grip>; 2]) -> Vec<BodyPart> {
        (0..2)
            .filter(|&s| grips[s].is_some())
            .map(hand_part)
            .collect()
    }

    /// The body-frame pose of the held object now.
    pub(crate) fn held_rel(&self) -> RigidTransform {
        body_frame(&self.cur)
            .inverse()
            .mul(&self.cur.world_from_object)
    }

    /// Moves the held object to `target` (body frame) over `n` frames, hands following.
    pub(crate) fn move_held(&mut self, n: usize, target: RigidTransform, ease: fn(f32) -> f32) {
        let from = self.held_rel();
        self.animate(n, |b, x, s| {
            let rel = lerp_pose(&from, &target, ease(x));
            if let Some(h) = &mut b.hold {
                h.anchor = Anchor::Body(rel);
            }
            *s
        });
    }

    // ---- sitting, lying, standing on --------------------------------------------------

    // ---- kicking ------------------------------------------------------------------------

    // ---- pushing, pulling, rolling ------------------------------------------------------

    /// The world direction of `d` relative to the current heading.
    pub(crate) fn world_dir(&self, d: Direction) -> Vec3 {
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
    pub(crate) fn stand_for(&mut self, object_dir: Vec3, standoff: f32, place_if_needed: bool) {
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
    pub(crate) fn press_grips(&self, hands: [bool; 2]) -> [Option<Grip>; 2] {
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
                spin: true,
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
    pub(crate) fn reach_to(&mut self, grips: [Option<Grip>; 2], kind: ContactKind) -> Crouch {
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

    // ---- held-object manipulation ------------------------------------------------------

    pub(crate) fn ensure_held(&mut self, hands: Hands) {
        if self.hold.is_none() {
            self.pick_up(hands, None);
        }
    }

    /// The grip height offset of the held object's grips above its bottom (for poses).
    pub(crate) fn grip_height(&self) -> f32 {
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
    pub(crate) fn clear_ahead(&self, ahead: f32) -> f32 {
        let rotation = RigidTransform::new(self.held_rel().rotation, Vec3::ZERO);
        ahead.max(0.17 + grasp::half_extent(self.object, &rotation, Vec3::Z))
    }

    /// A body-frame pose for the held object with its grips at `grip_y`, `ahead` metres in front,
    /// keeping its current rotation relative to the body.
    pub(crate) fn rel_at(&self, lateral: f32, grip_y: f32, ahead: f32) -> RigidTransform {
        let rel = self.held_rel();
        let bottom_in_object = grasp::bottom_centre(self.object);
        let bottom = Vec3::new(lateral, grip_y - self.grip_height(), ahead);
        RigidTransform::new(rel.rotation, bottom - rel.rotation * bottom_in_object)
    }
}
