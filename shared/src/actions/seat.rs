//! Seating and lying: sit on, stand up, lie on, stand on, lean on.
//!
//! What the planner recognises ([`VERBS`], [`script`]), how the motion is synthesised
//! ([`synthesize`]) and how each step is checked ([`check`], [`outcome`]).

use glam::Vec3;

use crate::actions::{Family, OutcomeText};
use crate::body::BodyPart;
use crate::metrics::outcomes::{OutcomeFrames, stays_put};
use crate::metrics::steps::{PELVIS, StepFrames, TOE};
use crate::motion::ContactKind;
use crate::motion::gait::swing_foot;
use crate::motion::grasp::{self};
use crate::motion::rig::joint;
use crate::motion::solve::smooth;
use crate::motion::synth::{Builder, Posture, lerp};
use crate::motion::targets::{FootTarget, FrameTargets, forward, left};
use crate::object::ObjectClass;
use crate::plan::kind::K;
use crate::plan::lexicon::V;
use crate::plan::script::{Said, ScriptBuilder};
use crate::plan::{Action, Direction};

/// Verb lemmas whose meaning belongs to this family.
pub(crate) const VERBS: &[(&str, V)] = &[
    ("sit", V::Sit),
    ("seat", V::Sit),
    ("perch", V::Sit),
    ("straddle", V::Sit),
    ("stand", V::Stand),
    ("rise", V::Rise),
    ("lie", V::Lie),
    ("recline", V::Lie),
    ("sprawl", V::Lie),
    ("stretch", V::Lie),
    ("lean", V::Lean),
    ("rest", V::Rest),
    ("climb", V::Climb),
    ("mount", V::Climb),
    ("jump", V::Climb),
    ("hop", V::Climb),
    ("kneel", V::Climb),
    ("straddle", V::Sit),
    ("plop", V::Sit),
    ("plonk", V::Sit),
    ("flop", V::Sit),
    ("slump", V::Sit),
    ("settle", V::Sit),
];

/// Appends the steps of one event of this family to the planner's script.
pub(crate) fn script(sb: &mut ScriptBuilder, said: &Said) {
    let Said { dur, .. } = *said;
    match said.k {
        K::Sit => {
            if sb.seated {
                return;
            }
            sb.approach();
            sb.out.push(Action::SitOn { duration_s: dur });
            sb.seated = true;
        }
        K::Lie => {
            sb.approach();
            sb.out.push(Action::LieOn { duration_s: dur });
            sb.seated = true;
        }
        K::StandUp => {
            if !sb.seated {
                sb.approach();
                sb.out.push(Action::SitOn { duration_s: None });
            }
            sb.out.push(Action::StandUp { duration_s: dur });
            sb.seated = false;
        }
        K::StandOn | K::StepOn => {
            sb.approach();
            sb.out.push(Action::StandOn { duration_s: dur });
        }
        K::Lean => {
            sb.approach();
            sb.out.push(Action::LeanOn { duration_s: dur });
        }
        _ => {}
    }
}

/// Synthesises one step of this family.
pub(crate) fn synthesize(builder: &mut Builder, action: &Action) {
    match *action {
        Action::SitOn { duration_s } => builder.sit_on(duration_s),
        Action::StandUp { duration_s } => builder.stand_up(duration_s),
        Action::LieOn { duration_s } => builder.lie_on(duration_s),
        Action::StandOn { duration_s } => builder.stand_on(duration_s),
        Action::LeanOn { duration_s } => builder.lean_on(duration_s),
        _ => {}
    }
}

/// The least distance (metres) from a seat's centre to the spot the person sits down from.
const MIN_FEET_AHEAD_M: f32 = 0.40;
/// Room (metres) between a seat's front edge and the pelvis of a person who turns round there to
/// sit: the knees and hips sweep this far as the body turns.
const TURN_CLEARANCE_M: f32 = 0.42;

/// How far ahead of the seat's centre (metres) the pelvis sits at least.
const SEATED_PERCH_M: f32 = 0.03;
/// The least distance (metres) between the seated pelvis and the seat's front edge.
const SEATED_EDGE_MARGIN_M: f32 = 0.04;
/// How far below the hip-knee line the back of the thigh reaches (metres).
const THIGH_UNDERSIDE_M: f32 = 0.075;
/// How far the back of the thigh may press into a seat's edge (metres; flesh gives).
const THIGH_SINK_M: f32 = 0.01;

/// The least room (metres) between a seat's front edge and the feet of a person sitting on it.
const SEATED_FEET_CLEARANCE_M: f32 = 0.12;
/// Height (metres) of the pelvis joint above the seat when seated: the thighs' and buttocks' flesh
/// under the hip joints.
const SEATED_PELVIS_M: f32 = 0.13;

/// How far in front of a seat's centre the person stands to sit down, for a seat reaching
/// `front_half_m` metres forward from its centre.
fn feet_ahead(front_half_m: f32) -> f32 {
    (front_half_m + TURN_CLEARANCE_M).max(MIN_FEET_AHEAD_M)
}

impl Builder<'_> {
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

    /// How far ahead of the seat's centre (metres) the pelvis sits on a seat `seat_y` high whose
    /// front edge is `front_half_m` ahead of its centre: far enough forward that the thighs,
    /// sloping down to knees at their standing height, clear the front edge (a seat above the
    /// knees is sat on near its edge); at least [`SEATED_PERCH_M`], and never past
    /// [`SEATED_EDGE_MARGIN_M`] from the edge.
    fn seated_perch(&self, seat_y: f32, front_half_m: f32) -> f32 {
        let rig = self.rig;
        let hip_below_pelvis = rig.rest(joint::PELVIS).y - rig.rest(joint::HIP[0]).y;
        let hip_y = seat_y + SEATED_PELVIS_M - hip_below_pelvis;
        let knee_y = rig.rest(joint::KNEE[0]).y;
        let thigh = rig.leg_lengths[0].0;
        let drop = (hip_y - knee_y).clamp(0.0, 0.9 * thigh);
        let slope = drop / libm::sqrtf(thigh * thigh - drop * drop);
        // How far ahead of the hip the thigh's underside stays above the seat.
        let clear = if slope > 1e-3 {
            (hip_y - THIGH_UNDERSIDE_M - seat_y + THIGH_SINK_M).max(0.0) / slope
        } else {
            f32::INFINITY
        };
        (front_half_m - clear)
            .max(SEATED_PERCH_M)
            .min((front_half_m - SEATED_EDGE_MARGIN_M).max(SEATED_PERCH_M))
    }

    pub(crate) fn sit_on(&mut self, duration_s: Option<f32>) {
        if matches!(
            self.posture,
            Posture::Sitting { .. } | Posture::Lying { .. }
        ) {
            self.hold_still(10);
            return;
        }
        self.stand();
        if !self.placed {
            // The seat is right behind, facing forward, its edge room to turn behind the feet.
            let h = self.cur.heading;
            let probe = grasp::placed(self.object, Vec3::ZERO, h);
            let ahead = feet_ahead(grasp::half_extent(self.object, &probe, forward(h)));
            let at = self.ground() - forward(h) * ahead;
            let chair_yaw = h;
            self.place_object(grasp::placed(self.object, at, chair_yaw));
        } else {
            let (top, front) = self.seat();
            let half = grasp::half_extent(self.object, &self.cur.world_from_object, front);
            let spot = Vec3::new(top.x, 0.0, top.z) + front * feet_ahead(half);
            self.walk_to(spot, libm::atan2f(front.x, front.z));
        }
        // Turned round clear of the seat, step back to where the feet stay while sitting: a
        // thigh's length in front of where the pelvis sits.
        let (top, front) = self.seat();
        let half = grasp::half_extent(self.object, &self.cur.world_from_object, front);
        let perch = self.seated_perch(top.y, half);
        let seated_ahead = (perch + self.rig.leg_lengths[0].0).max(half + SEATED_FEET_CLEARANCE_M);
        let ahead = (self.ground() - Vec3::new(top.x, 0.0, top.z)).dot(front);
        if ahead - seated_ahead > 0.03 {
            self.walk_distance(Direction::Backward, ahead - seated_ahead, None);
        }
        let (top, _) = self.seat();
        let n = self.frames_for(duration_s, 1.7, 0.8);
        let stand_pelvis = self.cur.pelvis;
        let seat_pelvis =
            Vec3::new(top.x, top.y + SEATED_PELVIS_M, top.z) + forward(self.cur.heading) * perch;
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

    pub(crate) fn stand_up(&mut self, duration_s: Option<f32>) {
        match self.posture {
            Posture::Standing => self.hold_still(10),
            Posture::OnTop { .. } => self.step_down(),
            Posture::Floor { .. } => self.get_up(),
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

    pub(crate) fn lie_on(&mut self, duration_s: Option<f32>) {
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

    pub(crate) fn stand_on(&mut self, duration_s: Option<f32>) {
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

    pub(crate) fn step_down(&mut self) {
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

    pub(crate) fn lean_on(&mut self, duration_s: Option<f32>) {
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
}

/// Checks one step of this family on the motion.
pub(crate) fn check(s: &StepFrames, action: &Action) -> Option<(bool, String)> {
    let StepFrames { ctx, b, stand, .. } = *s;
    Some(match *action {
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
            let back = s.max_over(&|f| {
                -(ctx.joint(f, 9) - ctx.joint(f, PELVIS)).dot(forward(ctx.heading(f)))
            });
            (
                back >= 0.03,
                format!("chest at most {back:.2} m behind the pelvis (expected ≥ 0.03)"),
            )
        }
        _ => return None,
    })
}

/// What one step of this family did to the object, when it acts on it.
pub(crate) fn outcome(o: &OutcomeFrames, action: &Action) -> Option<OutcomeText> {
    let OutcomeFrames { path, a, b, .. } = *o;
    Some(match *action {
        Action::SitOn { .. }
        | Action::LieOn { .. }
        | Action::StandOn { .. }
        | Action::LeanOn { .. } => stays_put(path, a, b),
        _ => return None,
    })
}

/// This family in the action table.
pub(crate) const FAMILY: Family = Family {
    kinds: &["sit_on", "stand_up", "lie_on", "stand_on", "lean_on"],
    plans: &[K::Sit, K::Lie, K::StandUp, K::StandOn, K::StepOn, K::Lean],
    verbs: VERBS,
    script,
    synthesize,
    check,
    outcome,
};
