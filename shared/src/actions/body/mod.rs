//! Movements of the body alone, touching no object: dance, jump, hop, wave, clap, point, salute,
//! stretch, bow, squat, jog in place, look around, punch, kick the air, shrug, sit or lie on the
//! floor, crouch, kneel.
//!
//! What the planner recognises ([`VERBS`], [`script`]), how the motion is synthesised
//! ([`synthesize`], key poses in `motion`) and how each step is checked ([`check`]). Each movement
//! is key-posed on the same targets as the rest of the synthesiser (pelvis, feet, hands, spine),
//! so it joins the steps before and after it without a pop.

use crate::actions::{Family, OutcomeText};
use crate::metrics::outcomes::OutcomeFrames;
use crate::metrics::steps::{HEAD, PELVIS, SHOULDER, StepFrames, TOE, WRIST};
use crate::motion::rig::joint;
use crate::motion::synth::{Builder, side_index};
use crate::motion::targets::{forward, left};
use crate::plan::kind::K;
use crate::plan::lexicon::V;
use crate::plan::params::HandSpec;
use crate::plan::script::{Said, ScriptBuilder};
use crate::plan::{Action, Movement, Side};

mod motion;

pub(crate) use motion::{flight_frames, jump_phase};

/// Verb lemmas whose meaning belongs to this family.
pub(crate) const VERBS: &[(&str, V)] = &[
    ("dance", V::Body(Movement::Dance)),
    ("boogie", V::Body(Movement::Dance)),
    ("groove", V::Body(Movement::Dance)),
    ("sway", V::Body(Movement::Dance)),
    ("leap", V::Body(Movement::Jump)),
    ("skip", V::Body(Movement::Hop)),
    ("clap", V::Body(Movement::Clap)),
    ("applaud", V::Body(Movement::Clap)),
    ("point", V::Body(Movement::Point)),
    ("gesture", V::Body(Movement::Point)),
    ("salute", V::Body(Movement::Salute)),
    ("bow", V::Body(Movement::Bow)),
    ("curtsy", V::Body(Movement::Bow)),
    ("nod", V::Body(Movement::Bow)),
    ("squat", V::Body(Movement::Squat)),
    ("crouch", V::Body(Movement::Crouch)),
    ("duck", V::Body(Movement::Crouch)),
    ("hunker", V::Body(Movement::Crouch)),
    ("shrug", V::Body(Movement::Shrug)),
    ("look", V::Body(Movement::LookAround)),
    ("glance", V::Body(Movement::LookAround)),
    ("peek", V::Body(Movement::LookAround)),
    ("peer", V::Body(Movement::LookAround)),
    ("gaze", V::Body(Movement::LookAround)),
    ("scan", V::Body(Movement::LookAround)),
    ("spar", V::Body(Movement::Punch)),
    ("jab", V::Body(Movement::Punch)),
    ("exercise", V::Body(Movement::JumpingJacks)),
    ("celebrate", V::Body(Movement::Dance)),
    ("cheer", V::Body(Movement::Stretch)),
    ("yawn", V::Body(Movement::Stretch)),
];

/// The movement an event of another verb becomes when it touches nothing: "punches the air",
/// "kicks into the air", "sits on the floor", "jumps", "waves at the camera".
pub(crate) fn alone(v: V, lemma: &str) -> Option<Movement> {
    Some(match v {
        V::Body(m) => m,
        V::Touch if matches!(lemma, "punch" | "hit" | "slap") => Movement::Punch,
        V::Kick => Movement::Kick,
        V::Sit | V::Rest => Movement::SitOnFloor,
        V::Lie | V::Lay if lemma == "stretch" => Movement::Stretch,
        V::Lie | V::Lay => Movement::LieOnFloor,
        V::Climb if lemma == "kneel" => Movement::Kneel,
        V::Climb if lemma == "hop" => Movement::Hop,
        V::Climb if matches!(lemma, "jump" | "leap") => Movement::Jump,
        V::Shake if lemma == "wave" => Movement::Wave,
        _ => return None,
    })
}

/// The side an event names for its hand or foot.
fn named_side(said: &Said) -> Option<Side> {
    let from = |h: Option<HandSpec>| match h {
        Some(HandSpec::Left) => Some(Side::Left),
        Some(HandSpec::Right) => Some(Side::Right),
        _ => None,
    };
    from(said.spec.hands)
        .or(from(said.spec.feet))
        .or(said.spec.bare_side)
}

/// Appends the steps of one event of this family to the planner's script.
pub(crate) fn script(sb: &mut ScriptBuilder, said: &Said) {
    let K::Body(movement) = said.k else {
        return;
    };
    let p = &said.e.params;
    let travels = matches!(movement, Movement::Jump | Movement::Hop);
    if !movement.ends_down() && !movement.arms_only() {
        sb.stand_if_seated();
    }
    sb.out.push(Action::Move {
        movement,
        side: named_side(said),
        direction: p.direction.filter(|_| travels),
        count: p.repeat.map(|r| r.clamp(1, 50)),
        duration_s: said.dur,
    });
    if movement.ends_down() {
        sb.seated = true;
    }
}

/// Synthesises one step of this family.
pub(crate) fn synthesize(builder: &mut Builder, action: &Action) {
    if let Action::Move {
        movement,
        side,
        direction,
        count,
        duration_s,
    } = *action
    {
        builder.body_move(movement, side, direction, count, duration_s);
    }
}

/// Checks one step of this family on the motion.
pub(crate) fn check(s: &StepFrames, action: &Action) -> Option<(bool, String)> {
    let Action::Move {
        movement,
        side,
        direction,
        ..
    } = *action
    else {
        return None;
    };
    let ctx = s.ctx;
    let j = |f: usize, joint: usize| ctx.joint(f, joint);
    let start_head = j(s.a, HEAD).y;
    let sides: Vec<usize> = match side {
        Some(side) => vec![side_index(side)],
        None => vec![0, 1],
    };
    let any_side = |test: &dyn Fn(usize) -> f32| -> f32 {
        sides
            .iter()
            .map(|&h| test(h))
            .fold(f32::NEG_INFINITY, f32::max)
    };
    let ahead_of_shoulder = |f: usize, h: usize| {
        let fwd = forward(ctx.heading(f));
        (j(f, WRIST[h]) - j(f, SHOULDER[h])).dot(fwd)
    };
    Some(match movement {
        Movement::Wave => {
            let above = any_side(&|h| s.max_over(&|f| j(f, WRIST[h]).y - j(f, SHOULDER[h]).y));
            (
                above >= 0.1,
                format!("a hand rose {above:.2} m above its shoulder"),
            )
        }
        Movement::Clap => {
            let gap = |f: usize| j(f, WRIST[0]).distance(j(f, WRIST[1]));
            let (near, far) = (s.min_over(&gap), s.max_over(&gap));
            (
                near <= 0.14 && far >= 0.2,
                format!("the wrists came {near:.2} m apart and opened to {far:.2} m"),
            )
        }
        Movement::Point | Movement::Punch => {
            let reach = any_side(&|h| s.max_over(&|f| ahead_of_shoulder(f, h)));
            (
                reach >= 0.4,
                format!("a hand reached {reach:.2} m ahead of its shoulder"),
            )
        }
        Movement::Salute => {
            let near = s.min_over(&|f| {
                let h = sides.last().copied().unwrap_or(1);
                j(f, WRIST[h]).distance(j(f, HEAD))
            });
            (
                near <= 0.22,
                format!("the hand came {near:.2} m from the head"),
            )
        }
        Movement::Stretch | Movement::JumpingJacks => {
            let over = s.max_over(&|f| j(f, WRIST[0]).y.min(j(f, WRIST[1]).y) - j(f, HEAD).y);
            let lifted = s.max_over(&|f| j(f, TOE[0]).y.min(j(f, TOE[1]).y));
            let ok = over >= 0.05 && (movement == Movement::Stretch || lifted >= 0.03);
            (
                ok,
                format!(
                    "both hands rose {over:.2} m above the head; both feet left the floor by {lifted:.2} m"
                ),
            )
        }
        Movement::Shrug => {
            let rise = s.max_over(&|f| {
                0.5 * (j(f, SHOULDER[0]).y + j(f, SHOULDER[1]).y
                    - j(s.a, SHOULDER[0]).y
                    - j(s.a, SHOULDER[1]).y)
            });
            (rise >= 0.015, format!("the shoulders rose {rise:.3} m"))
        }
        Movement::Bow => {
            let drop = start_head - s.min_over(&|f| j(f, HEAD).y);
            (drop >= 0.15, format!("the head dipped {drop:.2} m"))
        }
        Movement::Squat | Movement::Crouch | Movement::Kneel => {
            let low = s.stand - s.min_over(&|f| j(f, PELVIS).y);
            (
                low >= 0.25,
                format!("the pelvis went {low:.2} m below standing"),
            )
        }
        Movement::SitOnFloor | Movement::LieOnFloor => {
            let pelvis = j(s.b, PELVIS).y;
            let head = j(s.b, HEAD).y;
            let ok = pelvis <= 0.3 && (movement == Movement::SitOnFloor || head <= 0.45);
            (
                ok,
                format!(
                    "ended with the pelvis {pelvis:.2} m and the head {head:.2} m above the floor"
                ),
            )
        }
        Movement::Jump | Movement::Hop => {
            let both = s.max_over(&|f| j(f, TOE[0]).y.min(j(f, TOE[1]).y));
            let moved = match direction {
                Some(d) => (ctx.ground(s.b) - ctx.ground(s.a))
                    .dot(crate::metrics::steps::dir_vec(d, ctx.heading(s.a))),
                None => 0.0,
            };
            let ok = both >= 0.04 && (direction.is_none() || moved >= 0.2);
            (
                ok,
                format!("both feet left the floor by {both:.2} m; moved {moved:.2} m"),
            )
        }
        Movement::JogInPlace => {
            let lifts = [0, 1].map(|t| s.max_over(&|f| j(f, TOE[t]).y));
            let moved = ctx.ground(s.b).distance(ctx.ground(s.a));
            (
                lifts[0] >= 0.06 && lifts[1] >= 0.06 && moved <= 0.3,
                format!(
                    "the feet rose {:.2} and {:.2} m; the body moved {moved:.2} m",
                    lifts[0], lifts[1]
                ),
            )
        }
        Movement::Kick => {
            let high = any_side(&|h| s.max_over(&|f| j(f, TOE[h]).y));
            (high >= 0.3, format!("a foot rose {high:.2} m"))
        }
        Movement::LookAround => {
            let yaw = |f: usize| {
                let sh = j(f, SHOULDER[0]) - j(f, SHOULDER[1]);
                let hip = j(f, joint::HIP[0]) - j(f, joint::HIP[1]);
                let a = libm::atan2f(sh.x, sh.z) - libm::atan2f(hip.x, hip.z);
                crate::motion::targets::wrap_angle(a)
            };
            let (lo, hi) = (s.min_over(&yaw), s.max_over(&yaw));
            (
                lo <= -0.2 && hi >= 0.2,
                format!("the chest turned {lo:.2} to {hi:.2} rad against the hips"),
            )
        }
        Movement::Dance => {
            let base = ctx.ground(s.a);
            let lft = left(ctx.heading(s.a));
            let sway = |f: usize| (ctx.ground(f) - base).dot(lft);
            let (lo, hi) = (s.min_over(&sway), s.max_over(&sway));
            let moved = [0, 1].map(|t| s.max_over(&|f| j(f, TOE[t]).y));
            (
                hi - lo >= 0.08 && moved[0].max(moved[1]) >= 0.03,
                format!(
                    "the hips swayed {:.2} m side to side; the feet rose {:.2} m",
                    hi - lo,
                    moved[0].max(moved[1])
                ),
            )
        }
    })
}

/// Movements of the body alone do nothing to an object.
pub(crate) fn outcome(_: &OutcomeFrames, _: &Action) -> Option<OutcomeText> {
    None
}

/// This family in the action table.
pub(crate) const FAMILY: Family = Family {
    kinds: &["move"],
    plans: &[K::Body(Movement::Dance)],
    verbs: VERBS,
    script,
    synthesize,
    check,
    outcome,
};
