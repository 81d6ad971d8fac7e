//! Holding and carrying: pick up, put down, hold, carry, lift overhead, rotate, shake, pass between hands.
//!
//! What the planner recognises ([`VERBS`], [`script`]), how the motion is synthesised
//! ([`synthesize`]) and how each step is checked ([`check`], [`outcome`]).

use glam::{Quat, Vec3};

use crate::actions::{Family, OutcomeText};
use crate::geometry::RigidTransform;
use crate::metrics::outcomes::{
    AT_REST_MPS, LIFTED_M, ON_FLOOR_M, OutcomeFrames, carried, held_throughout,
};
use crate::metrics::steps::{HEAD, PELVIS, StepFrames, WRIST, hands_reach, walk_check};
use crate::motion::ContactKind;
use crate::motion::grasp::{self, Grip};
use crate::motion::rig::joint;
use crate::motion::solve::smooth;
use crate::motion::synth::moves::{ease_in_out, lerp_pose};
use crate::motion::synth::{Anchor, Builder, Hold, body_frame, hand_part, lerp, side_index};
use crate::motion::targets::{HandTarget, forward};
use crate::object::ObjectClass;
use crate::plan::kind::K;
use crate::plan::lexicon::V;
use crate::plan::script::{Said, ScriptBuilder};
use crate::plan::{Action, Axis, Direction, Hands, Side};

/// Verb lemmas whose meaning belongs to this family.
pub(crate) const VERBS: &[(&str, V)] = &[
    ("pick", V::PickUp),
    ("lift", V::Raise),
    ("raise", V::Raise),
    ("hoist", V::Raise),
    ("heave", V::Raise),
    ("elevate", V::Raise),
    ("grab", V::PickUp),
    ("grasp", V::PickUp),
    ("grip", V::PickUp),
    ("seize", V::PickUp),
    ("snatch", V::PickUp),
    ("clutch", V::PickUp),
    ("collect", V::PickUp),
    ("fetch", V::PickUp),
    ("retrieve", V::PickUp),
    ("scoop", V::PickUp),
    ("clasp", V::PickUp),
    ("hug", V::Hug),
    ("embrace", V::Hug),
    ("cradle", V::Hug),
    ("hold", V::Hold),
    ("keep", V::Hold),
    ("carry", V::Carry),
    ("bring", V::Carry),
    ("transport", V::Carry),
    ("haul", V::Carry),
    ("lug", V::Carry),
    ("tote", V::Carry),
    ("convey", V::Carry),
    ("deliver", V::Carry),
    ("relocate", V::Carry),
    ("put", V::Put),
    ("slip", V::Put),
    ("place", V::PutDown),
    ("set", V::Set),
    ("lay", V::Lay),
    ("deposit", V::PutDown),
    ("position", V::PutDown),
    ("lower", V::PutDown),
    ("drop", V::Drop),
    ("release", V::Drop),
    ("return", V::PutDown),
    ("pass", V::Pass),
    ("transfer", V::Pass),
    ("hand", V::Pass),
    ("switch", V::Pass),
    ("swap", V::Pass),
    ("rotate", V::Rotate),
    ("twist", V::Rotate),
    ("swivel", V::Rotate),
    ("revolve", V::Rotate),
    ("tilt", V::Rotate),
    ("flip", V::Flip),
    ("invert", V::Flip),
    ("shake", V::Shake),
    ("jiggle", V::Shake),
    ("wiggle", V::Shake),
    ("rattle", V::Shake),
    ("wave", V::Shake),
    ("swing", V::Shake),
    ("move", V::Move),
    ("shift", V::Move),
    ("take", V::Take),
    ("get", V::Get),
    ("heft", V::Raise),
    ("pluck", V::PickUp),
    ("tuck", V::Hold),
    ("wield", V::Hold),
    ("cling", V::Hold),
    ("brandish", V::Shake),
    ("rock", V::Shake),
    ("lug", V::Carry),
    ("stack", V::PutDown),
    ("stow", V::PutDown),
    ("unload", V::PutDown),
    ("plant", V::PutDown),
];

/// Appends the steps of one event of this family to the planner's script.
pub(crate) fn script(sb: &mut ScriptBuilder, said: &Said) {
    let Said {
        e,
        hands,
        dur,
        dist,
        steps,
        repeat,
        ..
    } = *said;
    let p = &said.e.params;
    let dir = |default: Direction| p.direction.unwrap_or(default);
    match said.k {
        K::PickUp | K::Hug => {
            if sb.held {
                return;
            }
            sb.approach();
            sb.out.push(Action::PickUp {
                hands,
                duration_s: dur,
            });
            sb.held = true;
            sb.hands = hands;
            sb.after_lift_move(e);
        }
        K::Hold => {
            let was_held = sb.held;
            sb.ensure_held(hands);
            if dur.is_some() || was_held && p.duration_s.is_some() {
                sb.out.push(Action::Hold {
                    hands: sb.hands,
                    duration_s: dur,
                });
            }
            sb.after_lift_move(e);
        }
        K::Carry => {
            sb.ensure_held(hands);
            for _ in 0..repeat {
                sb.out.push(Action::Carry {
                    hands: sb.hands,
                    direction: dir(Direction::Forward),
                    distance_m: dist,
                    steps,
                    duration_s: dur,
                });
            }
        }
        K::Move => {
            let floor = matches!(
                sb.cat.class,
                ObjectClass::Pushable | ObjectClass::Sittable | ObjectClass::Kickable
            );
            if floor && !sb.held {
                sb.approach();
                sb.out.push(Action::Push {
                    hands,
                    direction: dir(Direction::Forward),
                    distance_m: dist,
                    duration_s: dur,
                });
            } else {
                sb.ensure_held(hands);
                sb.out.push(Action::Carry {
                    hands: sb.hands,
                    direction: dir(Direction::Forward),
                    distance_m: dist,
                    steps,
                    duration_s: dur,
                });
            }
        }
        K::PutDown => {
            if !sb.held {
                if sb.worn {
                    sb.out.push(Action::TakeOff { duration_s: None });
                    sb.worn = false;
                    return;
                }
                sb.ensure_held(hands);
            }
            sb.out.push(Action::PutDown { duration_s: dur });
            sb.held = false;
        }
        K::HandOver => {
            let from = p
                .from_side
                .or_else(|| p.to_side.map(Side::other))
                .unwrap_or(match sb.hands {
                    Hands::Left => Side::Left,
                    _ => Side::Right,
                });
            let to = p.to_side.unwrap_or(from.other());
            let to = if to == from { from.other() } else { to };
            sb.ensure_held(Hands::from_side(from));
            sb.out.push(Action::HandOver {
                from,
                to,
                duration_s: dur,
            });
            sb.hands = Hands::from_side(to);
        }
        K::Rotate => {
            let floor = matches!(sb.cat.class, ObjectClass::Pushable | ObjectClass::Sittable);
            if floor && !sb.held {
                sb.approach();
            } else {
                sb.ensure_held(hands);
            }
            let (angle, axis) = if e.v == V::Flip || p.upside_down {
                (p.angle_deg.unwrap_or(180.0), Axis::Sideways)
            } else if e.v == V::Spin {
                (p.angle_deg.unwrap_or(360.0), Axis::Vertical)
            } else {
                let default = if p.around { 180.0 } else { 90.0 };
                (p.angle_deg.unwrap_or(default), Axis::Vertical)
            };
            let clockwise = p
                .clockwise
                .unwrap_or(p.direction == Some(Direction::Right) || p.direction.is_none());
            for _ in 0..repeat {
                sb.out.push(Action::Rotate {
                    angle_deg: angle.clamp(0.0, 3600.0),
                    axis,
                    clockwise,
                    duration_s: dur,
                });
            }
        }
        K::LiftOverhead => {
            sb.ensure_held(hands);
            sb.out.push(Action::LiftOverhead {
                hands: sb.hands,
                duration_s: dur,
            });
        }
        K::Shake => {
            sb.ensure_held(hands);
            for _ in 0..repeat {
                sb.out.push(Action::Shake {
                    hands: sb.hands,
                    duration_s: dur,
                });
            }
        }
        _ => {}
    }
}

/// Synthesises one step of this family.
pub(crate) fn synthesize(builder: &mut Builder, action: &Action) {
    match *action {
        Action::Carry {
            hands,
            direction,
            distance_m,
            steps,
            duration_s,
        } => {
            if builder.hold.is_none() {
                builder.pick_up(hands, None);
            }
            builder.walk(direction, distance_m, steps, duration_s);
        }
        Action::PickUp { hands, duration_s } => builder.pick_up(hands, duration_s),
        Action::PutDown { duration_s } => builder.put_down(duration_s),
        Action::Hold { hands, duration_s } => builder.hold_step(hands, duration_s),
        Action::LiftOverhead { hands, duration_s } => builder.lift_overhead(hands, duration_s),
        Action::HandOver {
            from,
            to,
            duration_s,
        } => builder.hand_over(side_index(from), side_index(to), duration_s),
        Action::Rotate {
            angle_deg,
            axis,
            clockwise,
            duration_s,
        } => builder.rotate_held(angle_deg, axis, clockwise, duration_s),
        Action::Shake { hands, duration_s } => builder.shake(hands, duration_s),
        _ => {}
    }
}

/// How far in front of the body's centre line (metres) an object's back passes the face.
const FACE_CLEARANCE_M: f32 = 0.16;

impl Builder<'_> {
    /// Reaches down to the object, grips it, and (when `lift`) lifts it into the carry pose.
    pub(crate) fn pick_up(&mut self, hands: Hands, duration_s: Option<f32>) {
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

    /// Puts the held object down on the floor in front and lets go.
    pub(crate) fn put_down(&mut self, duration_s: Option<f32>) {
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
    pub(crate) fn hold_step(&mut self, hands: Hands, duration_s: Option<f32>) {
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

    pub(crate) fn lift_overhead(&mut self, hands: Hands, duration_s: Option<f32>) {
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
        // An object that ends above the head passes it in front of the face, its bottom just
        // over the top of the head, and comes down the same way: lifted straight from the chest,
        // the small box went 11 cm through the head.
        let past_face = (grip_y - gh >= head_top + 0.02)
            .then(|| self.rel_at(0.0, head_top + 0.02 + gh, FACE_CLEARANCE_M + depth));
        match past_face {
            Some(front) => {
                self.move_held(n1 / 2, front, smooth);
                self.move_held(n1 - n1 / 2, up, smooth);
            }
            None => self.move_held(n1, up, smooth),
        }
        self.animate(n.saturating_sub(n1 + n3).max(2), |_, _, s| {
            let mut f = *s;
            f.shrug = [1.0, 1.0];
            f
        });
        match past_face {
            Some(front) => {
                self.move_held(n3 / 2, front, smooth);
                self.move_held(n3 - n3 / 2, carry, smooth);
            }
            None => self.move_held(n3, carry, smooth),
        }
    }

    pub(crate) fn hand_over(&mut self, from: usize, to: usize, duration_s: Option<f32>) {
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

    pub(crate) fn rotate_held(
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
                        spin: false,
                    },
                    &w,
                )
            })
        });
        if let Some(h) = &mut self.hold {
            h.grips = regrip;
        }
    }

    pub(crate) fn shake(&mut self, hands: Hands, duration_s: Option<f32>) {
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
}

/// Checks one step of this family on the motion.
pub(crate) fn check(s: &StepFrames, action: &Action) -> Option<(bool, String)> {
    let StepFrames {
        ctx, a, b, stand, ..
    } = *s;
    Some(match *action {
        Action::Carry {
            direction,
            distance_m,
            steps,
            ..
        } => {
            // The walking part starts once the object is off the floor.
            let held = ctx.object_lowest(b);
            let start = s
                .frames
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
        Action::PickUp { .. } => {
            let low = s.min_over(&|f| ctx.joint(f, WRIST[0]).y.min(ctx.joint(f, WRIST[1]).y));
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
        Action::LiftOverhead { .. } => {
            let best = s.max_over(&|f| {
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
            let spread = s.max_over(&|f| ((ctx.object_bottom(f) - ctx.ground(f)) - base).length());
            (
                spread >= 0.03,
                format!("object moved up to {spread:.3} m relative to the body"),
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
        Action::Hold { hands, .. } => hands_reach(s, hands),
        _ => return None,
    })
}

/// What one step of this family did to the object, when it acts on it.
pub(crate) fn outcome(o: &OutcomeFrames, action: &Action) -> Option<OutcomeText> {
    let OutcomeFrames {
        path, motion, a, b, ..
    } = *o;
    Some(match *action {
        Action::PickUp { .. } => {
            let rose = path.lowest(b) - path.lowest(a);
            (
                format!("lifted at least {LIFTED_M:.2} m off its support"),
                format!("its lowest point rose {rose:.3} m"),
                rose >= LIFTED_M,
            )
        }
        Action::PutDown { .. } => {
            let lowest = path.lowest(b);
            let tail = b.saturating_sub(5).max(a);
            let speed = (path.centre(b) - path.centre(tail)).length() * crate::motion::FPS as f32
                / (b - tail).max(1) as f32;
            (
                "rests on the floor".to_string(),
                format!("lowest point {lowest:.3} m, moving {speed:.2} m/s at the step's end"),
                lowest.abs() <= ON_FLOOR_M && speed <= AT_REST_MPS,
            )
        }
        Action::Carry { .. } if held_throughout(motion, a, b) => carried(path, a, b),
        _ => return None,
    })
}

/// This family in the action table.
pub(crate) const FAMILY: Family = Family {
    kinds: &[
        "pick_up",
        "put_down",
        "hold",
        "carry",
        "lift_overhead",
        "rotate",
        "shake",
        "hand_over",
    ],
    plans: &[
        K::PickUp,
        K::Hug,
        K::Hold,
        K::Carry,
        K::Move,
        K::PutDown,
        K::Rotate,
        K::HandOver,
        K::LiftOverhead,
        K::Shake,
    ],
    verbs: VERBS,
    script,
    synthesize,
    check,
    outcome,
};
