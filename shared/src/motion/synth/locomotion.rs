//! Locomotion steps: walk, turn, circle, approach, and the posture changes they need first.

use glam::Vec3;

use super::super::gait::{self, GaitParams, Pattern, RootPath};
use super::super::grasp;
use super::super::solve::smooth;
use super::super::targets::{forward, left, wrap_angle as wrap};
use super::moves::Crouch;
use super::{Builder, Posture, Style, lerp};
use crate::object::ObjectClass;
use crate::plan::{Direction, Pace};

/// The kind of stepping, which sets its shape.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Gait {
    Forward,
    Backward,
    Sideways,
    TurnOnSpot,
}

/// How far a jog or a run forward goes when the text gives no distance, metres (a walk's own
/// default is about 2 m, by the style's tempo).
pub(crate) fn paced_distance_m(pace: Option<Pace>) -> Option<f32> {
    match pace {
        Some(Pace::Jog) => Some(4.0),
        Some(Pace::Run) => Some(5.0),
        _ => None,
    }
}

/// How close (metres) the pelvis passes to an object's footprint before a walk goes around it:
/// half the body's width, with the swinging hands.
const BODY_CLEARANCE_M: f32 = 0.3;

/// How much farther out than [`BODY_CLEARANCE_M`] a detour's waypoint lies (metres).
const DETOUR_MARGIN_M: f32 = 0.15;

/// How many points round the object a detour chooses its waypoint from.
const DETOUR_RING_POINTS: usize = 16;

/// Objects lower than this (metres, a mat) are walked over, not round.
const STEP_OVER_M: f32 = 0.05;

impl Builder<'_> {
    /// Ground position of the pelvis now.
    pub(crate) fn ground(&self) -> Vec3 {
        Vec3::new(self.cur.pelvis.x, 0.0, self.cur.pelvis.z)
    }

    /// Makes sure the person is standing on the floor (standing up, getting up, stepping down).
    pub(crate) fn stand(&mut self) {
        match self.posture {
            Posture::Standing => {}
            Posture::Sitting { .. } | Posture::Lying { .. } => self.stand_up(None),
            Posture::OnTop { .. } => self.step_down(),
            Posture::Floor { .. } => self.get_up(),
        }
    }

    pub(crate) fn gait_params(
        &self,
        gait: Gait,
        divisions: usize,
        frames_per_step: Option<usize>,
    ) -> GaitParams {
        let st = &self.style;
        let heavy = self.hold.is_some() && self.object.mass_kg > 2.5;
        let base = st.step_frames + usize::from(heavy) * 2;
        let (base, clear_gain) = match self.pace {
            None => (base, 1.0),
            Some(Pace::Slow) => (base + base * 2 / 5, 0.85),
            Some(Pace::Brisk) => (base * 5 / 6, 1.1),
            Some(Pace::Jog) => (11, 1.6),
            Some(Pace::Run) => (10, 2.0),
        };
        let st = &Style {
            clearance: st.clearance * clear_gain,
            ..*st
        };
        let (step_frames, swing_fraction, clearance, toe_off, strike) = match gait {
            Gait::Forward => (base, 0.78, st.clearance, 0.35, -0.22),
            Gait::Backward => (base + 3, 0.72, 0.8 * st.clearance, 0.12, 0.18),
            Gait::Sideways => (base + 2, 0.68, st.clearance.max(0.09), 0.1, 0.0),
            Gait::TurnOnSpot => (base, 0.66, st.clearance.max(0.085), 0.1, 0.0),
        };
        GaitParams {
            divisions,
            step_frames: frames_per_step.unwrap_or(step_frames).clamp(10, 40),
            swing_fraction,
            clearance,
            toe_off_pitch: toe_off,
            strike_pitch: strike,
            half_width: self.rig.stance_half_width,
            toe_out: st.toe_out,
            sway: st.sway,
        }
    }

    /// Walks along `path` with the given stepping, upright.
    pub(crate) fn walk_along(&mut self, path: &RootPath, pattern: Pattern, params: &GaitParams) {
        self.walk_along_stooped(path, pattern, params, None);
    }

    /// [`Self::walk_along`], keeping the crouch `stoop` (pelvis lowered and shifted back, spine
    /// bent) instead of walking upright: the hands stay low on an object pushed or pulled.
    pub(crate) fn walk_along_stooped(
        &mut self,
        path: &RootPath,
        pattern: Pattern,
        params: &GaitParams,
        stoop: Option<Crouch>,
    ) {
        let frames = gait::walk(path, self.cur.feet, pattern, params);
        let start = self.cur;
        let upright = Crouch {
            drop: 0.0,
            back: 0.0,
            bend: if self.hold.is_some() { 0.02 } else { 0.06 },
            tilt: 0.0,
        };
        let posture = stoop.unwrap_or(upright);
        let look_down = if stoop.is_some() { 0.35 } else { 0.12 };
        let stand = self.stand_height - posture.drop;
        let bend = posture.bend;
        // Blend from the starting posture into the walking one over the first steps, so the
        // walk joins whatever came before without a pop.
        let blend_frames = (params.step_frames as f32 * 0.8).max(6.0);
        for (k, g) in frames.into_iter().enumerate() {
            let w = smooth((k + 1) as f32 / blend_frames);
            let mut f = start;
            f.feet = g.feet;
            f.heading = g.heading;
            let ground = g.pelvis_ground - forward(g.heading) * posture.back;
            let walking = Vec3::new(ground.x, stand + 0.018 * g.bob, ground.z);
            f.pelvis = start.pelvis.lerp(walking, w);
            f.bend = lerp(start.bend, bend, w);
            f.look_down = lerp(start.look_down, look_down, w);
            f.pelvis_tilt.x = lerp(start.pelvis_tilt.x, posture.tilt, w);
            f.pelvis_tilt.z = lerp(start.pelvis_tilt.z, 0.0, w);
            self.push(f);
        }
    }

    /// The root the feet stand around: their midpoint, shifted to where the pelvis sits over it.
    pub(crate) fn stance_root(&self) -> Vec3 {
        let mid = 0.5 * (self.cur.feet[0].ground + self.cur.feet[1].ground);
        let fwd = forward(self.cur.heading);
        let back = self.rig.rest_foot_ground[0].z - self.rig.rest(super::joint::PELVIS).z;
        Vec3::new(mid.x, 0.0, mid.z) - fwd * back
    }

    /// Walks `distance` metres in `direction` (relative to the current heading), upright.
    pub(crate) fn walk_distance(
        &mut self,
        direction: Direction,
        distance: f32,
        duration_s: Option<f32>,
    ) {
        self.walk_distance_stooped(direction, distance, duration_s, None);
    }

    /// [`Self::walk_distance`] in the crouch `stoop` when given (see
    /// [`Self::walk_along_stooped`]).
    pub(crate) fn walk_distance_stooped(
        &mut self,
        direction: Direction,
        distance: f32,
        duration_s: Option<f32>,
        stoop: Option<Crouch>,
    ) {
        if distance <= 1e-3 {
            return;
        }
        let h = self.cur.heading;
        let (dir, gait) = match direction {
            Direction::Forward => (forward(h), Gait::Forward),
            Direction::Backward => (-forward(h), Gait::Backward),
            Direction::Left => (left(h), Gait::Sideways),
            Direction::Right => (-left(h), Gait::Sideways),
        };
        let carry_scale = if self.hold.is_some() { 0.85 } else { 1.0 };
        let pace_scale = match self.pace {
            None => 1.0,
            Some(Pace::Slow) => 0.8,
            Some(Pace::Brisk) => 1.1,
            Some(Pace::Jog) => 1.3,
            Some(Pace::Run) => 1.6,
        };
        let step = match gait {
            Gait::Forward => self.style.step_length * carry_scale * pace_scale,
            Gait::Backward => 0.42 * carry_scale,
            _ => 0.32,
        };
        let divisions = ((distance / step).ceil() as usize).max(1);
        let pattern = match (gait, direction) {
            (Gait::Sideways, Direction::Left) => Pattern::StepTogether { lead: 0 },
            (Gait::Sideways, _) => Pattern::StepTogether { lead: 1 },
            _ => Pattern::Alternate {
                first: (self.style.first_foot + self.frames.len() / 7) % 2,
            },
        };
        let steps_taken = match pattern {
            Pattern::Alternate { .. } => divisions + 1,
            Pattern::StepTogether { .. } => 2 * divisions,
        };
        let per_step = duration_s.map(|d| ((d * 30.0) / steps_taken as f32).round() as usize);
        let params = self.gait_params(gait, divisions, per_step);
        let p0 = self.stance_root();
        let path = RootPath::new(vec![(p0, h), (p0 + dir * distance, h)]);
        self.walk_along_stooped(&path, pattern, &params, stoop);
    }

    /// The `walk` and `carry` step.
    pub(crate) fn walk(
        &mut self,
        direction: Direction,
        distance_m: Option<f32>,
        steps: Option<u32>,
        duration_s: Option<f32>,
    ) {
        self.stand();
        let per_step = match direction {
            Direction::Forward => self.style.step_length,
            Direction::Backward => 0.42,
            _ => 0.32,
        };
        let distance = match (distance_m, steps) {
            (Some(d), _) => d,
            (None, Some(n)) => n as f32 * per_step,
            (None, None) => match (direction, paced_distance_m(self.pace)) {
                (Direction::Forward, Some(d)) => d,
                (Direction::Forward, None) => 2.0 * self.style.tempo.recip().clamp(0.8, 1.2),
                _ => 1.0,
            },
        };
        // Walking on past the object (put down ahead, kicked ahead) goes round it.
        if direction == Direction::Forward && duration_s.is_none() {
            let heading = self.cur.heading;
            let target = self.ground() + forward(heading) * distance;
            if let Some(waypoints) = self.detour(target) {
                self.walk_via(&waypoints, target, heading);
                return;
            }
        }
        self.walk_distance(direction, distance, duration_s);
    }

    /// Turns on the spot by `angle` radians (positive = left, counter-clockwise from above).
    pub(crate) fn turn_by(&mut self, angle: f32, duration_s: Option<f32>) {
        if angle.abs() < 0.02 {
            return;
        }
        let p = self.stance_root();
        let h = self.cur.heading;
        let divisions = ((angle.abs() / 0.8).ceil() as usize).max(1);
        let lead = if angle > 0.0 { 0 } else { 1 };
        let per_step = duration_s.map(|d| ((d * 30.0) / (2 * divisions) as f32).round() as usize);
        let params = self.gait_params(Gait::TurnOnSpot, divisions, per_step);
        let path = RootPath::new(vec![(p, h), (p, h + angle)]);
        self.walk_along(&path, Pattern::StepTogether { lead }, &params);
    }

    /// Turns to face `heading`.
    pub(crate) fn turn_to(&mut self, heading: f32) {
        let d = wrap(heading - self.cur.heading);
        if d.abs() > 0.1 {
            self.turn_by(d, None);
        }
    }

    /// Walks so the pelvis ends over `target` (ground point), then faces `final_heading`.
    pub(crate) fn walk_to(&mut self, target: Vec3, final_heading: f32) {
        self.stand();
        // Around the object, not through it, when it stands in the way.
        let waypoints = self.detour(target).unwrap_or_default();
        self.walk_via(&waypoints, target, final_heading);
    }

    /// Walks straight through each of `waypoints`, then to `target`, and turns to
    /// `final_heading`.
    fn walk_via(&mut self, waypoints: &[Vec3], target: Vec3, final_heading: f32) {
        for &waypoint in waypoints {
            let d = waypoint - self.ground();
            self.walk_straight_to(waypoint, libm::atan2f(d.x, d.z));
        }
        self.walk_straight_to(target, final_heading);
    }

    /// The points beside the object to walk through first when the straight way from here to
    /// `target` passes through its footprint (grown by [`BODY_CLEARANCE_M`]): one or two points on
    /// a ring round it, whose straight legs are all clear and shortest together; `None` when the
    /// way is clear, no such points clear it, or the object is held, flat on the floor or not in
    /// the scene.
    pub(crate) fn detour(&self, target: Vec3) -> Option<Vec<Vec3>> {
        if !self.placed || self.hold.is_some() || self.object.size().y < STEP_OVER_M {
            return None;
        }
        let here = self.ground();
        let w = &self.cur.world_from_object;
        let centre = grasp::world_bottom_centre(self.object, w);
        let centre = Vec3::new(centre.x, 0.0, centre.z);
        let half = 0.5 * self.object.size();
        let (low, high) = (self.object.min_in_object, self.object.max_in_object);
        let object_from_world = w.inverse();
        // How far a ground point is outside the footprint (negative inside), metres.
        let outside = |p: Vec3| {
            let q = object_from_world.transform_point(Vec3::new(p.x, w.translation.y, p.z));
            let d = glam::Vec2::new(
                (low.x - q.x).max(q.x - high.x),
                (low.z - q.z).max(q.z - high.z),
            );
            if d.x > 0.0 || d.y > 0.0 {
                d.max(glam::Vec2::ZERO).length()
            } else {
                d.x.max(d.y)
            }
        };
        // Whether the straight way from `a` to `b` comes closer to the footprint than the
        // clearance, and 5 cm closer than either end (a walk may start or end beside the object).
        let blocked = |a: Vec3, b: Vec3| {
            let samples = (a.distance(b) / 0.05).ceil() as usize;
            let ends = outside(a).min(outside(b));
            (1..samples).any(|k| {
                let d = outside(a.lerp(b, k as f32 / samples as f32));
                d < BODY_CLEARANCE_M && d < ends - 0.05
            })
        };
        if here.distance(target) < 0.3 || !blocked(here, target) {
            return None;
        }
        let radius = glam::Vec2::new(half.x, half.z).length() + BODY_CLEARANCE_M + DETOUR_MARGIN_M;
        let ring: Vec<Vec3> = (0..DETOUR_RING_POINTS)
            .map(|k| {
                let a = core::f32::consts::TAU * k as f32 / DETOUR_RING_POINTS as f32;
                centre + Vec3::new(libm::cosf(a), 0.0, libm::sinf(a)) * radius
            })
            .collect();
        let shortest = |ways: Vec<Vec<Vec3>>| {
            ways.into_iter()
                .map(|w| {
                    let mut length = 0.0;
                    let mut from = here;
                    for &p in w.iter().chain(core::iter::once(&target)) {
                        length += from.distance(p);
                        from = p;
                    }
                    (length, w)
                })
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .map(|(_, w)| w)
        };
        // One waypoint when one clears both legs, else two (from in front of the object to
        // beyond it).
        let one: Vec<Vec<Vec3>> = ring
            .iter()
            .filter(|&&p| !blocked(here, p) && !blocked(p, target))
            .map(|&p| vec![p])
            .collect();
        if !one.is_empty() {
            return shortest(one);
        }
        let first: Vec<Vec3> = ring
            .iter()
            .copied()
            .filter(|&p| !blocked(here, p))
            .collect();
        let last: Vec<Vec3> = ring
            .iter()
            .copied()
            .filter(|&p| !blocked(p, target))
            .collect();
        let two: Vec<Vec<Vec3>> = first
            .iter()
            .flat_map(|&p| last.iter().map(move |&q| (p, q)))
            .filter(|&(p, q)| !blocked(p, q))
            .map(|(p, q)| vec![p, q])
            .collect();
        shortest(two)
    }

    /// Walks straight to `target` and turns to `final_heading` (see [`Self::walk_to`]).
    fn walk_straight_to(&mut self, target: Vec3, final_heading: f32) {
        let here = self.ground();
        let delta = Vec3::new(target.x - here.x, 0.0, target.z - here.z);
        let dist = delta.length();
        if dist > 0.05 {
            let fwd = forward(self.cur.heading);
            let lft = left(self.cur.heading);
            let ahead = delta.dot(fwd);
            let side = delta.dot(lft);
            if dist < 0.6 && ahead.abs() < 0.5 {
                // A small adjustment: step there without turning.
                if ahead.abs() > 0.03 {
                    let dir = if ahead > 0.0 {
                        Direction::Forward
                    } else {
                        Direction::Backward
                    };
                    self.walk_distance(dir, ahead.abs(), None);
                }
                if side.abs() > 0.03 {
                    let dir = if side > 0.0 {
                        Direction::Left
                    } else {
                        Direction::Right
                    };
                    self.walk_distance(dir, side.abs(), None);
                }
            } else {
                let heading = libm::atan2f(delta.x, delta.z);
                self.turn_to(heading);
                self.walk_distance(Direction::Forward, dist, None);
            }
        }
        self.turn_to(final_heading);
    }

    /// Walks around a circle.
    pub(crate) fn walk_circle(
        &mut self,
        clockwise: bool,
        radius_m: Option<f32>,
        laps: Option<f32>,
        duration_s: Option<f32>,
    ) {
        self.stand();
        let r = radius_m.unwrap_or(1.0).max(0.3);
        let laps = laps.unwrap_or(1.0).max(0.05);
        let p0 = self.stance_root();
        let h0 = self.cur.heading;
        let sign = if clockwise { -1.0 } else { 1.0 };
        // Walking forward and turning left puts the centre on the left.
        let centre = p0 + left(h0) * (sign * r);
        let total = sign * laps * core::f32::consts::TAU;
        let samples = ((laps * 96.0).ceil() as usize).max(8);
        let path: Vec<(Vec3, f32)> = (0..=samples)
            .map(|i| {
                let a = total * i as f32 / samples as f32;
                let rel = p0 - centre;
                let (s, c) = (libm::sinf(a), libm::cosf(a));
                let rot = Vec3::new(c * rel.x + s * rel.z, 0.0, -s * rel.x + c * rel.z);
                (centre + rot, h0 + a)
            })
            .collect();
        let path = RootPath::new(path);
        let length = path.length();
        let by_length = (length / (0.9 * self.style.step_length)).ceil() as usize;
        let by_turn = (total.abs() / 0.45).ceil() as usize;
        let divisions = by_length.max(by_turn).max(2);
        let per_step = duration_s.map(|d| ((d * 30.0) / (divisions + 1) as f32).round() as usize);
        let params = self.gait_params(Gait::Forward, divisions, per_step);
        let first = if clockwise { 1 } else { 0 };
        self.walk_along(&path, Pattern::Alternate { first }, &params);
    }

    /// Places the object (if not yet placed) and walks up to it, facing it, `gap` metres from its
    /// near side.
    pub(crate) fn approach(&mut self, _duration_s: Option<f32>, gap: f32) {
        self.stand();
        let h = self.cur.heading;
        if !self.placed {
            let dist = self.style.approach_distance;
            let object_yaw = if self.object.class == ObjectClass::Sittable {
                h + core::f32::consts::PI
            } else {
                h
            };
            let probe = grasp::placed(self.object, Vec3::ZERO, object_yaw);
            let half = grasp::half_extent(self.object, &probe, forward(h));
            let at = self.ground() + forward(h) * (dist + 0.3 + half);
            self.place_object(grasp::placed(self.object, at, object_yaw));
        }
        self.go_near_object(0.3 + gap);
    }

    /// Walks so the pelvis is `standoff` metres from the object's near side, facing its centre.
    pub(crate) fn go_near_object(&mut self, standoff: f32) {
        let centre = grasp::world_bottom_centre(self.object, &self.cur.world_from_object);
        let here = self.ground();
        let mut dir = Vec3::new(centre.x - here.x, 0.0, centre.z - here.z);
        if dir.length() < 1e-3 {
            dir = forward(self.cur.heading);
        }
        let dir = dir.normalize();
        let half = grasp::half_extent(self.object, &self.cur.world_from_object, dir);
        let target = centre - dir * (half + standoff);
        let heading = libm::atan2f(dir.x, dir.z);
        self.walk_to(target, heading);
    }

    /// Makes sure the object is placed (in front at `standoff` from its near side if not yet) and
    /// that the person stands `standoff` from it, facing it.
    pub(crate) fn face_object(&mut self, standoff: f32) {
        self.stand();
        if !self.placed {
            let h = self.cur.heading;
            let probe = grasp::placed(self.object, Vec3::ZERO, h);
            let half = grasp::half_extent(self.object, &probe, forward(h));
            let at = self.ground() + forward(h) * (standoff + half);
            self.place_object(grasp::placed(self.object, at, h));
            return;
        }
        let centre = grasp::world_bottom_centre(self.object, &self.cur.world_from_object);
        let here = self.ground();
        let to = Vec3::new(centre.x - here.x, 0.0, centre.z - here.z);
        let half = match to.try_normalize() {
            Some(d) => grasp::half_extent(self.object, &self.cur.world_from_object, d),
            None => 0.0,
        };
        let facing = to
            .try_normalize()
            .map_or(1.0, |d| d.dot(forward(self.cur.heading)));
        if (to.length() - half - standoff).abs() > 0.06 || facing < 0.97 {
            self.go_near_object(standoff);
        }
    }
}
