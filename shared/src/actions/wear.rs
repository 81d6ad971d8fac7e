//! Wearing and balancing: wear on the back, take off, put on a shoulder, balance on the head.
//!
//! What the planner recognises ([`VERBS`], [`script`]), how the motion is synthesised
//! ([`synthesize`]) and how each step is checked ([`check`], [`outcome`]).

use glam::{Quat, Vec3};

use crate::actions::{Family, OutcomeText};
use crate::body::BodyPart;
use crate::geometry::RigidTransform;
use crate::metrics::outcomes::OutcomeFrames;
use crate::metrics::steps::{HEAD, PELVIS, SHOULDER, StepFrames};
use crate::motion::ContactKind;
use crate::motion::grasp::{self, Grip};
use crate::motion::rig::joint;
use crate::motion::solve::smooth;
use crate::motion::synth::moves::lerp_pose;
use crate::motion::synth::{Anchor, Builder, Hold, hand_part, side_index};
use crate::motion::targets::{HandTarget, forward};
use crate::plan::kind::K;
use crate::plan::lexicon::V;
use crate::plan::script::{Said, ScriptBuilder};
use crate::plan::{Action, Hands, Side};

/// Verb lemmas whose meaning belongs to this family.
pub(crate) const VERBS: &[(&str, V)] = &[
    ("wear", V::Wear),
    ("don", V::Wear),
    ("strap", V::Wear),
    ("sling", V::Wear),
    ("shoulder", V::Wear),
    ("remove", V::Remove),
    ("doff", V::Remove),
    ("unstrap", V::Remove),
    ("balance", V::Balance),
];

/// Appends the steps of one event of this family to the planner's script.
pub(crate) fn script(sb: &mut ScriptBuilder, said: &Said) {
    let Said { e, spec, dur, .. } = *said;
    match said.k {
        K::Wear => {
            if sb.worn {
                return;
            }
            sb.approach();
            sb.out.push(Action::Wear { duration_s: dur });
            sb.worn = true;
            sb.held = false;
        }
        K::TakeOff => {
            if !sb.worn {
                sb.approach();
                sb.out.push(Action::Wear { duration_s: None });
            }
            sb.out.push(Action::TakeOff { duration_s: dur });
            sb.worn = false;
        }
        K::Shoulder => {
            let side = spec.shoulder.unwrap_or(Side::Right);
            sb.approach();
            sb.out.push(Action::PutOnShoulder {
                side,
                duration_s: dur,
            });
            sb.held = true;
            sb.after_lift_move(e);
        }
        K::HeadBalance => {
            sb.approach();
            sb.out.push(Action::BalanceOnHead { duration_s: dur });
            sb.held = true;
            sb.after_lift_move(e);
        }
        _ => {}
    }
}

/// Synthesises one step of this family.
pub(crate) fn synthesize(builder: &mut Builder, action: &Action) {
    match *action {
        Action::Wear { duration_s } => builder.wear(duration_s),
        Action::TakeOff { duration_s } => builder.take_off(duration_s),
        Action::PutOnShoulder { side, duration_s } => {
            builder.put_on_shoulder(side_index(side), duration_s)
        }
        Action::BalanceOnHead { duration_s } => builder.balance_on_head(duration_s),
        _ => {}
    }
}

impl Builder<'_> {
    pub(crate) fn wear(&mut self, duration_s: Option<f32>) {
        if self.worn {
            self.hold_still(10);
            return;
        }
        self.ensure_held(Hands::Both);
        let n = self.frames_for(duration_s, 2.2, 1.0);
        let side = self
            .hold
            .map_or(-1.0, |h| if h.grips[1].is_some() { -1.0 } else { 1.0 });
        let depth = 0.5 * self.object.size().z;
        let over = self.rel_at(side * 0.22, 1.5, 0.02);
        let n1 = n * 40 / 100;
        self.move_held(n1, over, smooth);
        let back_rot = Quat::from_rotation_y(core::f32::consts::PI);
        let bottom_in_object = grasp::bottom_centre(self.object);
        let back = RigidTransform::new(
            back_rot,
            Vec3::new(0.0, 0.93, -0.13 - depth) - back_rot * bottom_in_object,
        );
        let from_rel = self.held_rel();
        let n2 = n * 30 / 100;
        self.animate(n2, |b, x, s| {
            if let Some(h) = &mut b.hold {
                h.anchor = Anchor::Body(lerp_pose(&from_rel, &back, smooth(x)));
            }
            *s
        });
        self.begin_contact(&[BodyPart::Back], ContactKind::Support);
        let parts = self
            .hold
            .map(|h| Self::grip_parts(&h.grips))
            .unwrap_or_default();
        self.hold = Some(Hold {
            grips: [None, None],
            anchor: Anchor::Body(back),
        });
        self.release_hands(n.saturating_sub(n1 + n2).max(6), &parts, false);
        self.worn = true;
    }

    pub(crate) fn take_off(&mut self, duration_s: Option<f32>) {
        if !self.worn {
            if self.hold.is_some() {
                self.put_down(duration_s);
            } else {
                self.hold_still(10);
            }
            return;
        }
        let n = self.frames_for(duration_s, 1.6, 0.8);
        // The right hand takes the top handle over the shoulder, then brings it round to the front.
        let s = self.style.handed;
        let w = self.cur.world_from_object;
        let top = grasp::bottom_centre(self.object) + Vec3::Y * self.object.size().y;
        let g = Grip {
            point: w.transform_point(top),
            fingers: w.transform_vector(Vec3::Z),
            palm: Vec3::NEG_Y,
            spin: false,
        };
        let mut gw = [None, None];
        gw[s] = Some(g);
        self.animate(n / 3, |_, x, st| {
            let mut f = *st;
            Self::hands_to(&mut f, st, &gw, x, 0.05);
            f
        });
        self.end_contact(&[BodyPart::Back]);
        self.begin_contact(&[hand_part(s)], ContactKind::Hold);
        let mut grips = [None, None];
        grips[s] = Some(Grip::from_world(&g, &w));
        self.hold = Some(Hold {
            grips,
            anchor: Anchor::Body(self.held_rel()),
        });
        self.worn = false;
        let side = if s == 0 { 1.0 } else { -1.0 };
        let front = self.rel_at(side * 0.25, 1.1, 0.25);
        let front = RigidTransform::new(
            Quat::IDENTITY,
            front.translation + front.rotation * grasp::bottom_centre(self.object)
                - grasp::bottom_centre(self.object),
        );
        self.move_held(n / 3, front, smooth);
        self.put_down(None);
    }

    pub(crate) fn put_on_shoulder(&mut self, s: usize, duration_s: Option<f32>) {
        self.ensure_held(Hands::Both);
        let n = self.frames_for(duration_s, 2.0, 0.8);
        let side = if s == 0 { 1.0 } else { -1.0 };
        let q = Quat::from_rotation_y(core::f32::consts::FRAC_PI_2);
        let tmp = RigidTransform::new(q, Vec3::ZERO);
        let thick = grasp::half_extent(self.object, &tmp, Vec3::X);
        let bottom_in_object = grasp::bottom_centre(self.object);
        let shoulder_top = self.rig.rest(joint::SHOULDER[s]).y + 0.09;
        let on = RigidTransform::new(
            q,
            Vec3::new(side * (0.1 + thick), shoulder_top, 0.0) - q * bottom_in_object,
        );
        let n1 = n * 60 / 100;
        let up = RigidTransform::new(q, on.translation + Vec3::Y * 0.12);
        let from = self.held_rel();
        self.animate(n1, |b, x, st| {
            let e = smooth(x);
            let mid = lerp_pose(&from, &up, e);
            let rel = lerp_pose(&mid, &on, smooth((x - 0.6) / 0.4));
            if let Some(h) = &mut b.hold {
                h.anchor = Anchor::Body(rel);
            }
            *st
        });
        let shoulder = if s == 0 {
            BodyPart::LeftShoulder
        } else {
            BodyPart::RightShoulder
        };
        self.begin_contact(&[shoulder], ContactKind::Support);
        // The other hand lets go; the shoulder-side hand keeps the object steady.
        let other = 1 - s;
        let had_other = self.hold.is_some_and(|h| h.grips[other].is_some());
        if had_other {
            self.end_contact(&[hand_part(other)]);
            if let Some(h) = &mut self.hold {
                h.grips[other] = None;
            }
            let hand = self.cur.hands[other];
            self.animate(n.saturating_sub(n1).max(4), |_, x, st| {
                let mut f = *st;
                f.hands[other] = HandTarget {
                    weight: 1.0 - smooth(x),
                    ..hand
                };
                f
            });
            self.cur.hands[other] = HandTarget::FREE;
        } else {
            self.hold_still(n.saturating_sub(n1).max(4));
        }
    }

    pub(crate) fn balance_on_head(&mut self, duration_s: Option<f32>) {
        self.ensure_held(Hands::Both);
        let n = self.frames_for(duration_s, 3.0, 1.0);
        let head_top = self.rig.rest(joint::HEAD).y + 0.16;
        let bottom_in_object = grasp::bottom_centre(self.object);
        let rot = self.held_rel().rotation;
        let on = RigidTransform::new(
            rot,
            Vec3::new(0.0, head_top, -0.01) - rot * bottom_in_object,
        );
        let n1 = n * 40 / 100;
        let up = RigidTransform::new(rot, on.translation + Vec3::Y * 0.1 + Vec3::Z * 0.1);
        let from = self.held_rel();
        self.animate(n1, |b, x, st| {
            let rel = lerp_pose(
                &lerp_pose(&from, &up, smooth(x)),
                &on,
                smooth((x - 0.6) / 0.4),
            );
            if let Some(h) = &mut b.hold {
                h.anchor = Anchor::Body(rel);
            }
            *st
        });
        self.begin_contact(&[BodyPart::Head], ContactKind::Support);
        let parts = self
            .hold
            .map(|h| Self::grip_parts(&h.grips))
            .unwrap_or_default();
        self.hold = Some(Hold {
            grips: [None, None],
            anchor: Anchor::Body(on),
        });
        self.release_hands(n.saturating_sub(n1).max(6), &parts, false);
    }
}

/// Checks one step of this family on the motion.
pub(crate) fn check(s: &StepFrames, action: &Action) -> Option<(bool, String)> {
    let StepFrames { ctx, b, .. } = *s;
    Some(match *action {
        Action::Wear { .. } => {
            let h = ctx.heading(b);
            let rel = ctx.object_bottom(b) - ctx.joint(b, PELVIS);
            let behind = -rel.dot(forward(h));
            (
                behind > 0.1 && ctx.object_lowest(b) > 0.6,
                format!(
                    "object {behind:.2} m behind the pelvis at {:.2} m",
                    ctx.object_lowest(b)
                ),
            )
        }
        Action::TakeOff { .. } => {
            let bottom = ctx.object_lowest(b);
            (
                bottom.abs() <= 0.03,
                format!("object's lowest point at {bottom:.3} m at the end"),
            )
        }
        Action::PutOnShoulder { side, .. } => {
            let s = match side {
                Side::Left => 0,
                Side::Right => 1,
            };
            let shoulder = ctx.joint(b, SHOULDER[s]).y;
            let low = ctx.object_lowest(b);
            (
                low >= shoulder - 0.05,
                format!("object's lowest point {low:.2} m, shoulder {shoulder:.2} m"),
            )
        }
        Action::BalanceOnHead { .. } => {
            let head = ctx.joint(b, HEAD).y;
            let low = ctx.object_lowest(b);
            (
                low >= head,
                format!("object's lowest point {low:.2} m, head joint {head:.2} m"),
            )
        }
        _ => return None,
    })
}

/// Wearing and balancing steps have no outcome on the object's path of their own: the step
/// checks measure where it ends up.
pub(crate) fn outcome(_o: &OutcomeFrames, _action: &Action) -> Option<OutcomeText> {
    None
}

/// This family in the action table.
pub(crate) const FAMILY: Family = Family {
    kinds: &["wear", "take_off", "put_on_shoulder", "balance_on_head"],
    plans: &[K::Wear, K::TakeOff, K::Shoulder, K::HeadBalance],
    verbs: VERBS,
    script,
    synthesize,
    check,
    outcome,
};
