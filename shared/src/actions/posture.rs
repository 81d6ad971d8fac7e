//! Posture and locomotion: approach, walk, turn, walk a circle, idle.
//!
//! What the planner recognises ([`VERBS`], [`script`]), how the motion is synthesised
//! ([`synthesize`]) and how each step is checked ([`check`], [`outcome`]).

use glam::Vec3;

use crate::actions::{Family, OutcomeText};
use crate::metrics::outcomes::{OutcomeFrames, carried, held_throughout};
use crate::metrics::steps::{StepFrames, walk_check};
use crate::motion::FPS;
use crate::motion::synth::Builder;
use crate::motion::synth::locomotion::paced_distance_m;
use crate::motion::targets::{forward, wrap_angle as wrap};
use crate::plan::kind::K;
use crate::plan::lexicon::V;
use crate::plan::script::{Said, ScriptBuilder, turn_angle};
use crate::plan::{Action, Direction, Movement, Pace};

/// Verb lemmas whose meaning belongs to this family.
pub(crate) const VERBS: &[(&str, V)] = &[
    ("walk", V::Walk),
    ("stroll", V::Walk),
    ("stride", V::Walk),
    ("march", V::Walk),
    ("jog", V::Walk),
    ("run", V::Walk),
    ("pace", V::Walk),
    ("wander", V::Walk),
    ("shuffle", V::Walk),
    ("proceed", V::Walk),
    ("advance", V::Walk),
    ("travel", V::Walk),
    ("sidestep", V::Walk),
    ("sprint", V::Walk),
    ("dash", V::Walk),
    ("race", V::Walk),
    ("rush", V::Walk),
    ("hurry", V::Walk),
    ("amble", V::Walk),
    ("saunter", V::Walk),
    ("tiptoe", V::Walk),
    ("creep", V::Walk),
    ("sneak", V::Walk),
    ("trudge", V::Walk),
    ("strut", V::Walk),
    ("limp", V::Walk),
    ("hike", V::Walk),
    ("retreat", V::Back),
    ("backpedal", V::Back),
    ("reverse", V::Back),
    ("step", V::Step),
    ("go", V::Go),
    ("come", V::Go),
    ("head", V::Go),
    ("back", V::Back),
    ("approach", V::Approach),
    ("reach", V::Approach),
    ("turn", V::Turn),
    ("pivot", V::Turn),
    ("spin", V::Spin),
    ("twirl", V::Spin),
    ("circle", V::Circle),
    ("wait", V::Idle),
    ("pause", V::Idle),
    ("stay", V::Idle),
    ("remain", V::Idle),
    ("stop", V::Idle),
    ("idle", V::Idle),
    ("freeze", V::Idle),
];

/// The pace a walking verb says by itself ("jogs", "strolls"), if any.
fn pace_of(lemma: &str) -> Option<Pace> {
    Some(match lemma {
        "jog" => Pace::Jog,
        "run" | "sprint" | "dash" | "race" => Pace::Run,
        "stroll" | "amble" | "saunter" | "tiptoe" | "creep" | "sneak" | "shuffle" | "wander"
        | "trudge" | "limp" => Pace::Slow,
        "march" | "stride" | "hurry" | "rush" | "stomp" | "strut" | "hike" => Pace::Brisk,
        _ => return None,
    })
}

/// Appends the steps of one event of this family to the planner's script.
pub(crate) fn script(sb: &mut ScriptBuilder, said: &Said) {
    let Said {
        e,
        landmark,
        dur,
        dist,
        steps,
        repeat,
        ..
    } = *said;
    let p = &said.e.params;
    let dir = |default: Direction| p.direction.unwrap_or(default);
    match said.k {
        K::Walk => {
            sb.stand_if_seated();
            let steps =
                if steps.is_none() && dist.is_none() && e.lemma == "step" && p.direction.is_some()
                    || steps.is_none() && dist.is_none() && e.v == V::Take
                {
                    Some(1)
                } else {
                    steps
                };
            let pace = pace_of(&e.lemma).or(p.pace);
            if p.in_place && dist.is_none() && p.direction.is_none() {
                // "jogs in place", "marches on the spot": the feet move, the body stays.
                sb.out.push(Action::Move {
                    movement: Movement::JogInPlace,
                    side: None,
                    direction: None,
                    count: steps,
                    duration_s: dur,
                });
                return;
            }
            for _ in 0..repeat {
                sb.out.push(Action::Walk {
                    direction: dir(Direction::Forward),
                    pace,
                    distance_m: dist,
                    steps,
                    duration_s: dur,
                });
            }
        }
        K::Approach => {
            if landmark {
                sb.stand_if_seated();
                sb.out.push(Action::Walk {
                    direction: Direction::Forward,
                    pace: pace_of(&e.lemma).or(p.pace),
                    distance_m: dist,
                    steps,
                    duration_s: dur,
                });
            } else if !sb.approached && !sb.held {
                sb.stand_if_seated();
                sb.out.push(Action::Approach { duration_s: dur });
                sb.approached = true;
            }
        }
        K::Turn => {
            let (angle, cw) = turn_angle(e);
            for _ in 0..repeat {
                sb.out.push(Action::Turn {
                    angle_deg: angle,
                    clockwise: cw,
                    duration_s: dur,
                });
            }
        }
        K::Circle => {
            sb.stand_if_seated();
            let laps = p.repeat.map(|r| r.clamp(1, 20) as f32);
            sb.out.push(Action::WalkCircle {
                clockwise: p.clockwise.unwrap_or(true),
                radius_m: p
                    .radius_m
                    .filter(|r| r.is_finite() && (0.1..=50.0).contains(r)),
                laps,
                duration_s: dur,
            });
        }
        K::Idle => {
            sb.out.push(Action::Idle {
                duration_s: dur.unwrap_or(2.0),
            });
        }
        _ => {}
    }
}

/// Synthesises one step of this family.
pub(crate) fn synthesize(builder: &mut Builder, action: &Action) {
    match *action {
        Action::Approach { duration_s } => builder.approach(duration_s, 0.0),
        Action::Walk {
            direction,
            pace,
            distance_m,
            steps,
            duration_s,
        } => {
            builder.pace = pace;
            builder.walk(direction, distance_m, steps, duration_s);
            builder.pace = None;
        }
        Action::Turn {
            angle_deg,
            clockwise,
            duration_s,
        } => {
            builder.stand();
            let sign = if clockwise { -1.0 } else { 1.0 };
            builder.turn_by(sign * angle_deg.to_radians(), duration_s);
        }
        Action::WalkCircle {
            clockwise,
            radius_m,
            laps,
            duration_s,
        } => builder.walk_circle(clockwise, radius_m, laps, duration_s),
        Action::Idle { duration_s } => {
            let n = builder.frames_for(Some(duration_s), 1.0, 0.1);
            builder.hold_still(n);
        }
        _ => {}
    }
}

/// Checks one step of this family on the motion.
pub(crate) fn check(s: &StepFrames, action: &Action) -> Option<(bool, String)> {
    let StepFrames {
        ctx, a, b, stand, ..
    } = *s;
    let fps = FPS as f32;
    Some(match *action {
        Action::Walk {
            direction,
            pace,
            distance_m,
            steps,
            ..
        } => {
            // Measured from when the person stands on the floor (a walk after sitting or
            // standing on something first gets up).
            let start = s
                .frames
                .clone()
                .find(|&f| ctx.standing(f, stand))
                .unwrap_or(a);
            let paced = match (direction, distance_m, steps) {
                (Direction::Forward, None, None) => paced_distance_m(pace),
                _ => None,
            };
            walk_check(ctx, start, b, direction, distance_m.or(paced), steps)
        }
        Action::Turn {
            angle_deg,
            clockwise,
            ..
        } => {
            let want = if clockwise { -angle_deg } else { angle_deg };
            let got = wrap(ctx.heading(b) - ctx.heading(a)).to_degrees();
            let want_w = wrap(want.to_radians()).to_degrees();
            let err = wrap((got - want_w).to_radians()).to_degrees().abs();
            (
                err <= 10.0,
                format!("turned {got:.1}° (expected {want:.1}°)"),
            )
        }
        Action::WalkCircle {
            clockwise,
            radius_m,
            laps,
            ..
        } => {
            let laps = laps.unwrap_or(1.0);
            let r = radius_m.unwrap_or(1.0);
            // Total heading change, unwrapped frame by frame.
            let mut total = 0.0;
            for f in a..b {
                total += wrap(ctx.heading(f + 1) - ctx.heading(f));
            }
            let want = if clockwise { -1.0 } else { 1.0 } * laps * core::f32::consts::TAU;
            let start = ctx.ground(a);
            let far = s.max_over(&|f| (ctx.ground(f) - start).length());
            let want_far = if laps >= 0.5 {
                2.0 * r
            } else {
                2.0 * r * libm::sinf(laps * core::f32::consts::PI)
            };
            let ok =
                (total - want).abs() <= 0.35 && (far - want_far).abs() <= 0.25 * want_far + 0.1;
            (
                ok,
                format!(
                    "heading changed {:.0}° (expected {:.0}°), farthest {far:.2} m from start (expected {want_far:.2})",
                    total.to_degrees(),
                    want.to_degrees()
                ),
            )
        }
        Action::Approach { .. } => {
            let d = ctx.distance_to_object(b, ctx.ground(b) + Vec3::Y * 0.3);
            let to = ctx.object_bottom(b) - ctx.ground(b);
            let facing = Vec3::new(to.x, 0.0, to.z)
                .normalize_or(Vec3::Z)
                .dot(forward(ctx.heading(b)));
            (
                d <= 0.8 && facing >= 0.9,
                format!("ended {d:.2} m from the object, facing it by {facing:.2}"),
            )
        }
        Action::Idle { duration_s } => {
            let moved = s.max_over(&|f| (ctx.ground(f) - ctx.ground(a)).length());
            let len = (b - a + 1) as f32 / fps;
            (
                moved < 0.05 && (len - duration_s).abs() < 0.1,
                format!("drifted {moved:.3} m over {len:.2} s"),
            )
        }
        _ => return None,
    })
}

/// What one step of this family did to the object, when it acts on it.
pub(crate) fn outcome(o: &OutcomeFrames, action: &Action) -> Option<OutcomeText> {
    let OutcomeFrames {
        path, motion, a, b, ..
    } = *o;
    Some(match *action {
        Action::Walk { .. } if held_throughout(motion, a, b) => carried(path, a, b),
        _ => return None,
    })
}

/// This family in the action table.
pub(crate) const FAMILY: Family = Family {
    kinds: &["approach", "walk", "turn", "walk_circle", "idle"],
    plans: &[K::Walk, K::Approach, K::Turn, K::Circle, K::Idle],
    verbs: VERBS,
    script,
    synthesize,
    check,
    outcome,
};
