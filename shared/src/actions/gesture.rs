//! Gestures at the object: touch, press, open, type, hit.
//!
//! What the planner recognises ([`VERBS`], [`script`]), how the motion is synthesised
//! ([`synthesize`]) and how each step is checked ([`check`], [`outcome`]).

use glam::Vec3;

use crate::actions::{Family, OutcomeText};
use crate::body::BodyPart;
use crate::metrics::outcomes::{OutcomeFrames, stays_put};
use crate::metrics::steps::{StepFrames, hands_reach};
use crate::motion::ContactKind;
use crate::motion::grasp::{self, Grip};
use crate::motion::synth::moves::ease_in_out;
use crate::motion::synth::{Builder, hand_part, which};
use crate::motion::targets::{forward, left};
use crate::plan::kind::K;
use crate::plan::lexicon::V;
use crate::plan::script::{Said, ScriptBuilder};
use crate::plan::{Action, Hands};

/// Verb lemmas whose meaning belongs to this family.
pub(crate) const VERBS: &[(&str, V)] = &[
    ("press", V::Touch),
    ("touch", V::Touch),
    ("tap", V::Touch),
    ("pat", V::Touch),
    ("hit", V::Touch),
    ("punch", V::Touch),
    ("slap", V::Touch),
    ("poke", V::Touch),
    ("open", V::Touch),
    ("close", V::Touch),
    ("type", V::Touch),
    ("adjust", V::Touch),
    ("unzip", V::Touch),
    ("zip", V::Touch),
    ("hang", V::Touch),
    ("unfold", V::Touch),
    ("fold", V::Touch),
    ("steady", V::Touch),
    ("prod", V::Touch),
    ("flick", V::Touch),
    ("bump", V::Touch),
    ("jostle", V::Touch),
    ("rub", V::Touch),
    ("polish", V::Touch),
    ("dust", V::Touch),
    ("brush", V::Touch),
    ("bang", V::Touch),
    ("headbutt", V::Touch),
    ("stroke", V::Touch),
    ("feel", V::Touch),
    ("inspect", V::Touch),
    ("examine", V::Touch),
];

/// Appends the steps of one event of this family to the planner's script.
pub(crate) fn script(sb: &mut ScriptBuilder, said: &Said) {
    let Said {
        hands, dur, repeat, ..
    } = *said;
    if said.k != K::Touch {
        return;
    }
    if !sb.held {
        sb.approach();
    }
    for _ in 0..repeat {
        sb.out.push(Action::Touch {
            hands,
            duration_s: dur,
        });
    }
}

/// Synthesises one step of this family.
pub(crate) fn synthesize(builder: &mut Builder, action: &Action) {
    if let Action::Touch { hands, duration_s } = *action {
        builder.touch(hands, duration_s);
    }
}

impl Builder<'_> {
    pub(crate) fn touch(&mut self, hands: Hands, duration_s: Option<f32>) {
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
                    spin: false,
                }
            } else {
                Grip {
                    point: bottom + Vec3::Y * 1.0 - fwd * (depth + 0.01) + lft * (side * 0.09),
                    fingers: Vec3::Y,
                    palm: fwd,
                    spin: false,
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
}

/// Checks one step of this family on the motion.
pub(crate) fn check(s: &StepFrames, action: &Action) -> Option<(bool, String)> {
    Some(match *action {
        Action::Touch { hands, .. } => hands_reach(s, hands),
        _ => return None,
    })
}

/// What one step of this family did to the object, when it acts on it.
pub(crate) fn outcome(o: &OutcomeFrames, action: &Action) -> Option<OutcomeText> {
    let OutcomeFrames { path, a, b, .. } = *o;
    Some(match *action {
        Action::Touch { .. } => stays_put(path, a, b),
        _ => return None,
    })
}

/// This family in the action table.
pub(crate) const FAMILY: Family = Family {
    kinds: &["touch"],
    plans: &[K::Touch],
    verbs: VERBS,
    script,
    synthesize,
    check,
    outcome,
};
