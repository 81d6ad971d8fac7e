//! Moving an object along the floor: push, pull, drag, roll, sweep.
//!
//! What the planner recognises ([`VERBS`], [`script`]), how the motion is synthesised
//! ([`synthesize`]) and how each step is checked ([`check`], [`outcome`]).

use glam::{Quat, Vec3};

use crate::actions::{Family, OutcomeText};
use crate::body::BodyPart;
use crate::geometry::RigidTransform;
use crate::metrics::outcomes::{
    DEFAULT_PULL_M, DEFAULT_PUSH_M, MOVE_TOLERANCE, OutcomeFrames, flat, name,
};
use crate::metrics::steps::{StepFrames, dir_vec};
use crate::motion::ContactKind;
use crate::motion::grasp::{self, GraspStyle, Grip};
use crate::motion::solve::smooth;
use crate::motion::synth::moves::{
    BALL_PULL_STANDOFF_M, Crouch, POLE_STEP_BACK_M, PULL_STANDOFF_M, press_height, press_slides,
};
use crate::motion::synth::{Anchor, Builder, Hold, body_frame, lerp, side_index, which};
use crate::motion::targets::forward;
use crate::object::ObjectClass;
use crate::plan::kind::K;
use crate::plan::lexicon::V;
use crate::plan::params::HandSpec;
use crate::plan::script::{Said, ScriptBuilder};
use crate::plan::{Action, Direction, Hands, Side};

/// Verb lemmas whose meaning belongs to this family.
pub(crate) const VERBS: &[(&str, V)] = &[
    ("push", V::Push),
    ("shove", V::Push),
    ("slide", V::Push),
    ("nudge", V::Push),
    ("propel", V::Push),
    ("scoot", V::Push),
    ("scooch", V::Push),
    ("pull", V::Pull),
    ("tug", V::Pull),
    ("yank", V::Pull),
    ("draw", V::Pull),
    ("drag", V::Drag),
    ("tow", V::Drag),
    ("wheel", V::Drag),
    ("trail", V::Drag),
    ("roll", V::Roll),
    ("wipe", V::Sweep),
    ("mop", V::Sweep),
    ("sweep", V::Sweep),
    ("vacuum", V::Sweep),
    ("hoover", V::Sweep),
    ("clean", V::Sweep),
    ("scrub", V::Sweep),
    ("trundle", V::Drag),
    ("tip", V::Push),
    ("knock", V::Push),
    ("topple", V::Push),
];

/// Appends the steps of one event of this family to the planner's script.
pub(crate) fn script(sb: &mut ScriptBuilder, said: &Said) {
    let Said {
        k,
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
        K::Push | K::Pull | K::Drag => {
            sb.stand_if_seated();
            if !sb.held {
                sb.approach();
            }
            for _ in 0..repeat {
                let a = match k {
                    K::Push => Action::Push {
                        hands,
                        direction: dir(Direction::Forward),
                        distance_m: dist,
                        duration_s: dur,
                    },
                    K::Pull => Action::Pull {
                        hands,
                        direction: dir(Direction::Backward),
                        distance_m: dist,
                        duration_s: dur,
                    },
                    _ => Action::Drag {
                        hands,
                        direction: dir(Direction::Forward),
                        distance_m: dist,
                        duration_s: dur,
                    },
                };
                sb.out.push(a);
            }
        }
        K::Roll => {
            sb.approach();
            let (h, f) = if spec.feet.is_some() {
                let foot = if spec.feet == Some(HandSpec::Left) {
                    Side::Left
                } else {
                    Side::Right
                };
                (None, Some(foot))
            } else {
                (Some(hands), None)
            };
            sb.out.push(Action::Roll {
                hands: h,
                foot: f,
                direction: dir(Direction::Forward),
                distance_m: dist,
                duration_s: dur,
            });
        }
        K::Sweep => {
            sb.ensure_held(hands);
            for _ in 0..repeat {
                sb.out.push(Action::Sweep {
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
        Action::Push {
            hands,
            direction,
            distance_m,
            duration_s,
        } => builder.push_object(hands, direction, distance_m, duration_s, false),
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
        } => builder.pull_object(hands, direction, distance_m, duration_s),
        Action::Roll {
            hands,
            foot,
            direction,
            distance_m,
            duration_s,
        } => match (hands, foot) {
            (_, Some(foot)) => {
                builder.roll_with_foot(side_index(foot), direction, distance_m, duration_s)
            }
            (hands, None) => builder.push_object(
                hands.unwrap_or(Hands::Both),
                direction,
                distance_m,
                duration_s,
                true,
            ),
        },
        Action::Sweep { hands, duration_s } => builder.sweep(hands, duration_s),
        _ => {}
    }
}

impl Builder<'_> {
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

    pub(crate) fn push_object(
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

    pub(crate) fn pull_object(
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

    pub(crate) fn roll_with_foot(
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

    pub(crate) fn sweep(&mut self, hands: Hands, duration_s: Option<f32>) {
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

/// The way and distance a push, pull, drag or roll moves the object: the stated distance, else
/// the default one ([`DEFAULT_PUSH_M`] for a push or roll, [`DEFAULT_PULL_M`] for a pull or drag).
fn planned_move(action: &Action) -> Option<(Direction, f32)> {
    match *action {
        Action::Push {
            direction,
            distance_m,
            ..
        }
        | Action::Roll {
            direction,
            distance_m,
            ..
        } => Some((direction, distance_m.unwrap_or(DEFAULT_PUSH_M))),
        Action::Pull {
            direction,
            distance_m,
            ..
        }
        | Action::Drag {
            direction,
            distance_m,
            ..
        } => Some((direction, distance_m.unwrap_or(DEFAULT_PULL_M))),
        _ => None,
    }
}

/// Checks one step of this family on the motion.
pub(crate) fn check(s: &StepFrames, action: &Action) -> Option<(bool, String)> {
    let StepFrames { ctx, a, b, .. } = *s;
    Some(match *action {
        Action::Push { .. } | Action::Pull { .. } | Action::Drag { .. } | Action::Roll { .. } => {
            let (direction, want) = planned_move(action)?;
            let h = ctx.heading(a);
            let want_dir = dir_vec(direction, h);
            let moved = (ctx.object_bottom(b) - ctx.object_bottom(a)).dot(want_dir);
            (
                moved >= 0.6 * want,
                format!("object moved {moved:.2} m {direction:?} (expected about {want:.2})"),
            )
        }
        Action::Sweep { .. } => {
            let on_floor = s
                .frames
                .clone()
                .filter(|&f| ctx.object_lowest(f) < 0.03)
                .count() as f32
                / (b - a + 1) as f32;
            let h = ctx.heading(a);
            let zs: Vec<f32> = s
                .frames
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
        _ => return None,
    })
}

/// What one step of this family did to the object, when it acts on it.
pub(crate) fn outcome(o: &OutcomeFrames, action: &Action) -> Option<OutcomeText> {
    let OutcomeFrames { path, a, b, .. } = *o;
    Some(match *action {
        Action::Push { .. } | Action::Pull { .. } | Action::Drag { .. } | Action::Roll { .. } => {
            let (direction, want) = planned_move(action)?;
            let way = dir_vec(direction, path.heading(a));
            let d = flat(path.centre(b) - path.centre(a));
            let along = d.dot(way);
            let across = (d - way * along).length();
            let ok = (along - want).abs() <= MOVE_TOLERANCE * want
                && across <= MOVE_TOLERANCE * want + 0.05;
            (
                format!(
                    "moves {want:.2} m {} (±{:.0}%)",
                    name(direction),
                    100.0 * MOVE_TOLERANCE
                ),
                format!(
                    "{along:.2} m {}, {across:.2} m off the line",
                    name(direction)
                ),
                ok,
            )
        }
        _ => return None,
    })
}

/// This family in the action table.
pub(crate) const FAMILY: Family = Family {
    kinds: &["push", "pull", "drag", "roll", "sweep"],
    plans: &[K::Push, K::Pull, K::Drag, K::Roll, K::Sweep],
    verbs: VERBS,
    script,
    synthesize,
    check,
    outcome,
};
