//! Striking and flight: kick, throw, catch, bounce.
//!
//! What the planner recognises ([`VERBS`], [`script`]), how the motion is synthesised
//! ([`synthesize`]) and how each step is checked ([`check`], [`outcome`]).

use glam::{Quat, Vec3};

use crate::actions::{Family, OutcomeText};
use crate::body::BodyPart;
use crate::geometry::RigidTransform;
use crate::metrics::outcomes::{
    DEFAULT_THROW_M, KICKED_BALL_ROLL_M, KICKED_OBJECT_MOVE_M, ON_FLOOR_M, OutcomeFrames,
    effect_end, flat, name,
};
use crate::metrics::steps::{StepFrames, TOE, WRIST, dir_vec};
use crate::motion::gait::swing_foot;
use crate::motion::grasp::{self, GraspStyle, Grip};
use crate::motion::solve::smooth;
use crate::motion::synth::moves::{
    Flight, eased_end_speed, frames_for_end_speed, frames_minimising, landing_time_s,
};
use crate::motion::synth::{Anchor, Builder, Hold, body_frame, hand_part, lerp, side_index};
use crate::motion::targets::{FootTarget, HandTarget, forward, left};
use crate::motion::{ContactKind, FPS};
use crate::object::ObjectClass;
use crate::plan::kind::K;
use crate::plan::lexicon::V;
use crate::plan::params::HandSpec;
use crate::plan::script::{Said, ScriptBuilder};
use crate::plan::{Action, Direction, Hands, Side};

/// Verb lemmas whose meaning belongs to this family.
pub(crate) const VERBS: &[(&str, V)] = &[
    ("kick", V::Kick),
    ("punt", V::Kick),
    ("boot", V::Kick),
    ("stomp", V::Kick),
    ("stamp", V::Kick),
    ("trap", V::Kick),
    ("throw", V::Throw),
    ("toss", V::Throw),
    ("hurl", V::Throw),
    ("fling", V::Throw),
    ("lob", V::Throw),
    ("pitch", V::Throw),
    ("chuck", V::Throw),
    ("shoot", V::Throw),
    ("launch", V::Throw),
    ("catch", V::Catch),
    ("bounce", V::Bounce),
    ("dribble", V::Bounce),
    ("juggle", V::Throw),
];

/// Appends the steps of one event of this family to the planner's script.
pub(crate) fn script(sb: &mut ScriptBuilder, said: &Said) {
    let Said {
        spec,
        hands,
        dur,
        dist,
        repeat,
        ..
    } = *said;
    let p = &said.e.params;
    let dir = |default: Direction| p.direction.unwrap_or(default);
    match said.k {
        K::Kick => {
            sb.approach();
            let foot = match spec.feet.or(spec.bare_side.map(|s| {
                if s == Side::Left {
                    HandSpec::Left
                } else {
                    HandSpec::Right
                }
            })) {
                Some(HandSpec::Left) => Side::Left,
                _ => Side::Right,
            };
            for _ in 0..repeat {
                sb.out.push(Action::Kick {
                    foot,
                    duration_s: dur,
                });
            }
        }
        K::Throw => {
            sb.ensure_held(hands);
            sb.out.push(Action::Throw {
                hands: sb.hands,
                direction: dir(Direction::Forward),
                distance_m: dist,
                duration_s: dur,
            });
            sb.held = false;
        }
        K::Catch => {
            sb.out.push(Action::Catch {
                hands,
                duration_s: dur,
            });
            sb.held = true;
            sb.hands = hands;
            sb.approached = true;
        }
        K::Bounce => {
            if sb.seated {
                // Bouncing while sitting on a ball: the sitting step already covers it.
                return;
            }
            if !sb.held {
                sb.approach();
            }
            for _ in 0..repeat {
                sb.out.push(Action::Bounce {
                    hands,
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
        Action::Kick { foot, duration_s } => builder.kick(side_index(foot), duration_s),
        Action::Throw {
            hands,
            direction,
            distance_m,
            duration_s,
        } => builder.throw(hands, direction, distance_m, duration_s),
        Action::Catch { hands, duration_s } => builder.catch(hands, duration_s),
        Action::Bounce { hands, duration_s } => builder.bounce(hands, duration_s),
        _ => {}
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

impl Builder<'_> {
    pub(crate) fn kick(&mut self, s: usize, duration_s: Option<f32>) {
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

    pub(crate) fn throw(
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

    pub(crate) fn catch(&mut self, hands: Hands, duration_s: Option<f32>) {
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

    pub(crate) fn bounce(&mut self, hands: Hands, duration_s: Option<f32>) {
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
            spin: false,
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
                    spin: false,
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
}

/// Checks one step of this family on the motion.
pub(crate) fn check(s: &StepFrames, action: &Action) -> Option<(bool, String)> {
    let StepFrames { ctx, a, b, .. } = *s;
    let fps = FPS as f32;
    Some(match *action {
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
        Action::Throw { distance_m, .. } => {
            let last = ctx
                .motion
                .intended_world_from_object
                .len()
                .saturating_sub(1);
            let from = ctx.object_bottom(a);
            let to = ctx.object_bottom(last);
            let flat = Vec3::new(to.x - from.x, 0.0, to.z - from.z).length();
            let want = distance_m.unwrap_or(DEFAULT_THROW_M);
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
        Action::Bounce { .. } => {
            let low = s.min_over(&|f| ctx.object_lowest(f));
            let high = s.max_over(&|f| ctx.object_lowest(f));
            (
                low <= 0.03 && high >= 0.3,
                format!("ball between {low:.2} and {high:.2} m"),
            )
        }
        _ => return None,
    })
}

/// What one step of this family did to the object, when it acts on it.
pub(crate) fn outcome(o: &OutcomeFrames, action: &Action) -> Option<OutcomeText> {
    let OutcomeFrames {
        path,
        motion,
        span,
        a,
        frames,
        ..
    } = *o;
    Some(match *action {
        Action::Kick { .. } => {
            let end = effect_end(motion, span, frames);
            let ahead = forward(path.heading(a));
            let along = (path.centre(end) - path.centre(a)).dot(ahead);
            let (want, what) = if path.object.class == ObjectClass::Kickable {
                (KICKED_BALL_ROLL_M, "rolls")
            } else {
                (KICKED_OBJECT_MOVE_M, "moves")
            };
            (
                format!("{what} at least {want:.2} m ahead"),
                format!("{along:.2} m ahead by frame {end}"),
                along >= want,
            )
        }
        Action::Throw {
            direction,
            distance_m,
            ..
        } => {
            let end = effect_end(motion, span, frames);
            let want = distance_m.unwrap_or(DEFAULT_THROW_M);
            let way = dir_vec(direction, path.heading(a));
            let along = flat(path.centre(end) - path.centre(a)).dot(way);
            let landed = path.lowest(end) <= ON_FLOOR_M;
            (
                format!(
                    "lands at least {:.2} m {} and rests",
                    0.6 * want,
                    name(direction)
                ),
                format!(
                    "{along:.2} m {} by frame {end}, lowest point {:.3} m",
                    name(direction),
                    path.lowest(end)
                ),
                along >= 0.6 * want && landed,
            )
        }
        _ => return None,
    })
}

/// This family in the action table.
pub(crate) const FAMILY: Family = Family {
    kinds: &["kick", "throw", "catch", "bounce"],
    plans: &[K::Kick, K::Throw, K::Catch, K::Bounce],
    verbs: VERBS,
    script,
    synthesize,
    check,
    outcome,
};
