//! Objects the person clears without touching them: jumping over a low object ("jumps over the
//! small box", "hurdles the stool"). The object is placed in the person's way and stays where it
//! is; the jump lifts the feet over its top along the whole stretch where they pass above it.
//!
//! What the planner recognises (`plan::kind` reads a jump with a low object as [`K::JumpOver`]),
//! the script it writes, the synthesis, and the step's check and outcome.

use glam::Vec3;

use crate::actions::body::{flight_frames, jump_phase};
use crate::actions::{Family, OutcomeText};
use crate::metrics::outcomes::{OutcomeFrames, stays_put};
use crate::metrics::steps::{StepFrames, TOE};
use crate::motion::grasp;
use crate::motion::synth::Builder;
use crate::motion::targets::forward;
use crate::plan::Action;
use crate::plan::kind::K;
use crate::plan::script::{Said, ScriptBuilder};

/// Where the person takes off: the middle of the feet this far from the object's near side,
/// metres (the toes well clear of it while crouching).
const TAKE_OFF_M: f32 = 0.45;
/// Where the feet land: this far past the object's far side, metres.
const LANDING_M: f32 = 0.45;
/// How far the foot reaches ahead of and behind its ground point, metres: the stretch over
/// which it must be above the object.
const FOOT_AHEAD_M: f32 = 0.2;
const FOOT_BEHIND_M: f32 = 0.1;
/// How far the soles stay above the object's top while over it, metres.
const CLEARANCE_M: f32 = 0.08;
/// How much higher the feet rise than the pelvis (the knees tuck), at most, metres.
const TUCK_M: f32 = 0.2;
/// Frames of the crouch before take-off and of the landing.
const DIP_FRAMES: usize = 9;

/// Appends the steps of one event of this family to the planner's script.
pub(crate) fn script(sb: &mut ScriptBuilder, said: &Said) {
    if said.k != K::JumpOver || sb.held || sb.worn {
        return;
    }
    sb.stand_if_seated();
    sb.out.push(Action::JumpOver {
        duration_s: said.dur,
    });
}

/// Synthesises one step of this family.
pub(crate) fn synthesize(builder: &mut Builder, action: &Action) {
    if let Action::JumpOver { .. } = *action {
        builder.jump_over();
    }
}

impl Builder<'_> {
    /// Walks up to the object and faces it from [`TAKE_OFF_M`] (placing it a run-up ahead first
    /// if it is not yet placed), then jumps over it from both feet, landing [`LANDING_M`] past its far side.
    pub(crate) fn jump_over(&mut self) {
        self.stand();
        if !self.placed {
            // A few steps of run-up, as for walking up to an object.
            let h = self.cur.heading;
            let probe = grasp::placed(self.object, Vec3::ZERO, h);
            let half = grasp::half_extent(self.object, &probe, forward(h));
            let at =
                self.ground() + forward(h) * (self.style.approach_distance + TAKE_OFF_M + half);
            self.place_object(grasp::placed(self.object, at, h));
        }
        self.face_object(TAKE_OFF_M);
        let start = self.cur;
        let fwd = forward(start.heading);
        let pose = start.world_from_object;
        let centre = grasp::world_bottom_centre(self.object, &pose);
        let half = grasp::half_extent(self.object, &pose, fwd);
        let top = self.object.size().y;
        let mid = 0.5 * (start.feet[0].ground + start.feet[1].ground);
        // Distances along the jump from where the feet start.
        let near = (centre - mid).dot(fwd) - half;
        let far = near + 2.0 * half;
        let travel = (far + LANDING_M).max(0.3);
        let feet_rise = clearing_rise(near, far, travel, top + CLEARANCE_M);
        let pelvis_rise = (feet_rise - TUCK_M.min(0.4 * feet_rise)).max(0.1);
        let flight = flight_frames(pelvis_rise);
        let total = 2 * DIP_FRAMES + flight;
        let shift = fwd * travel;
        for k in 1..=total {
            let mut f = start;
            let (crouch, air, along) = jump_phase(k, DIP_FRAMES, flight);
            for s in 0..2 {
                let ground = start.feet[s].ground + shift * along;
                f.feet[s].ground = Vec3::new(ground.x, feet_rise * air, ground.z);
                f.feet[s].pitch = 0.3 * air;
            }
            f.pelvis = start.pelvis + shift * along + Vec3::Y * (pelvis_rise * air - 0.18 * crouch);
            f.bend = start.bend + 0.3 * crouch + 0.2 * air;
            f.pelvis_tilt.x = start.pelvis_tilt.x + 0.2 * crouch;
            self.push(f);
        }
    }
}

/// The rise of the feet (at the top of a parabolic flight whose travel eases in and out as
/// [`jump_phase`]'s) that keeps them `height` above the floor wherever a foot, from
/// [`FOOT_BEHIND_M`] behind to [`FOOT_AHEAD_M`] ahead of its ground point, is between `near`
/// and `far` along a jump of `travel`.
fn clearing_rise(near: f32, far: f32, travel: f32, height: f32) -> f32 {
    const SAMPLES: usize = 200;
    let mut rise: f32 = 0.2;
    for i in 1..SAMPLES {
        let t = i as f32 / SAMPLES as f32;
        let at = travel * crate::motion::solve::smooth(t);
        // Widened by more than the travel between two samples, so that no point between them
        // is missed.
        let over = at + FOOT_AHEAD_M + 0.02 >= near && at - FOOT_BEHIND_M - 0.02 <= far;
        let air = 4.0 * t * (1.0 - t);
        if over && air > 0.2 {
            rise = rise.max(height / air);
        }
    }
    // A take-off or landing so close that the feet would be over the object near the floor is
    // avoided by the distances above; the rise stays a human one.
    rise.min(1.2)
}

/// Checks one step of this family: the feet pass above the object's top and the person ends on
/// its far side.
pub(crate) fn check(s: &StepFrames, action: &Action) -> Option<(bool, String)> {
    let Action::JumpOver { .. } = *action else {
        return None;
    };
    let ctx = s.ctx;
    let pose = ctx.motion.intended_world_from_object.get(s.a).copied()?;
    let centre = grasp::world_bottom_centre(ctx.object, &pose);
    let fwd = forward(ctx.heading(s.a));
    let side = |f: usize| (ctx.ground(f) - centre).dot(fwd);
    let feet = s.max_over(&|f| ctx.joint(f, TOE[0]).y.min(ctx.joint(f, TOE[1]).y));
    let top = ctx.object.size().y;
    let (before, after) = (side(s.a), side(s.b));
    Some((
        before < 0.0 && after > 0.0 && feet >= top,
        format!(
            "started {:.2} m before and ended {after:.2} m past the object's centre; both feet rose {feet:.2} m (its top {top:.2} m)",
            -before
        ),
    ))
}

/// A jump over leaves the object where it was.
pub(crate) fn outcome(o: &OutcomeFrames, action: &Action) -> Option<OutcomeText> {
    match action {
        Action::JumpOver { .. } => Some(stays_put(o.path, o.a, o.b)),
        _ => None,
    }
}

/// This family in the action table.
pub(crate) const FAMILY: Family = Family {
    kinds: &["jump_over"],
    plans: &[K::JumpOver],
    verbs: &[],
    script,
    synthesize,
    check,
    outcome,
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rise_clears_the_top_wherever_a_foot_is_over_the_object() {
        for (near, depth, height) in [(0.45, 0.24, 0.32), (0.45, 0.46, 0.54), (0.3, 0.1, 0.2)] {
            let far = near + depth;
            let travel = far + LANDING_M;
            let rise = clearing_rise(near, far, travel, height);
            for i in 1..1000 {
                let t = i as f32 / 1000.0;
                let at = travel * crate::motion::solve::smooth(t);
                if at + FOOT_AHEAD_M >= near && at - FOOT_BEHIND_M <= far {
                    let y = rise * 4.0 * t * (1.0 - t);
                    assert!(y >= height - 1e-3, "{near} {depth}: {y} at t = {t}");
                }
            }
            assert!(rise < 1.0, "{rise}");
        }
    }
}
