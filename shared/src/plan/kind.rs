//! What each event does: its verb's meaning read with its particles, its object and its context.

use super::lexicon::V;
use super::mentions::Mention;
use super::parse::Event;
use super::text::Toks;

use crate::object::catalogue::{self, ObjectClass};

/// What an event does, once its verb's particles and context are read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum K {
    PickUp,
    Hug,
    Hold,
    Carry,
    PutDown,
    Walk,
    Approach,
    Turn,
    Circle,
    Sit,
    StandUp,
    Lie,
    StandOn,
    StepOn,
    Lean,
    Kick,
    /// A jump over a low object, touching nothing.
    JumpOver,
    Push,
    Pull,
    Drag,
    Roll,
    Throw,
    Catch,
    HandOver,
    Rotate,
    Shake,
    Bounce,
    Touch,
    Wear,
    TakeOff,
    Shoulder,
    HeadBalance,
    LiftOverhead,
    Sweep,
    Idle,
    Move,
    /// A movement of the body alone, touching nothing.
    Body(crate::plan::Movement),
}

impl K {
    /// Touches the object (as opposed to walking, turning or waiting).
    pub(crate) fn contacts(self) -> bool {
        !matches!(
            self,
            K::Walk | K::Approach | K::Turn | K::Circle | K::Idle | K::Body(_)
        )
    }
}

/// A carry that only accompanies another step ("walks left carrying the box") is a hold: the
/// other step does the walking.
pub(crate) fn held_state(item: &(Event, K)) -> K {
    let p = &item.0.params;
    if item.1 == K::Carry && p.direction.is_none() && p.distance_m.is_none() && p.steps.is_none() {
        K::Hold
    } else {
        item.1
    }
}

pub(crate) fn has_particle(e: &Event, p: &str) -> bool {
    e.particles.iter().any(|x| x == p)
}

pub(crate) fn span_has(t: &Toks, e: &Event, w: &str) -> bool {
    (e.verb_idx + 1..e.span.1).any(|i| t.w(i) == w)
}

pub(crate) fn target_class(e: &Event, mentions: &[Mention]) -> Option<ObjectClass> {
    e.target
        .and_then(|i| mentions.get(i))
        .and_then(|m| catalogue::by_id(m.id))
        .map(|c| c.class)
}

/// The movement of the body alone that an event is when it touches nothing: a verb of the body
/// family, a jump or kneel with nothing to land on, sitting or lying on the floor, punching or
/// kicking the air, waving at someone.
fn body_alone(t: &Toks, e: &Event, mentions: &[Mention]) -> Option<crate::plan::Movement> {
    use crate::plan::Movement;
    let has_obj = e.target.is_some() || e.pronoun;
    let on_floor = span_has(t, e, "floor") || span_has(t, e, "ground");
    let in_air = span_has(t, e, "air");
    let m = crate::actions::body::alone(e.v, &e.lemma)?;
    let alone = match e.v {
        V::Body(_) => true,
        V::Climb => !has_obj || e.target_prep.as_deref() == Some("over") || e.target_prep.is_none(),
        // "sits down" alone still finds a seat; "lies down" alone lies on the floor.
        V::Sit | V::Rest => on_floor && e.target.is_none(),
        V::Lie | V::Lay => (on_floor && e.target.is_none()) || (!has_obj && mentions.is_empty()),
        // "kicks" alone still finds a ball; "kicks the air" does not.
        V::Touch | V::Kick => !has_obj && in_air,
        V::Shake => e.target.is_none() && !e.pronoun || e.target_prep.is_some(),
        _ => false,
    };
    if !alone {
        return None;
    }
    // "does jumping jacks".
    if m == Movement::Jump && t.w(e.verb_idx + 1).starts_with("jack") {
        return Some(Movement::JumpingJacks);
    }
    Some(m)
}

/// The words after the verb name a part of the person's own body before anything else
/// ("raises both hands", "rolls their shoulders", "touches her toes").
fn acts_on_own_body(t: &Toks, e: &Event) -> bool {
    for i in e.verb_idx + 1..e.span.1.min(e.verb_idx + 5) {
        let w = t.w(i);
        if super::lexicon::OWN_BODY.contains(&w) {
            return true;
        }
        let skip = super::lexicon::DETERMINERS.contains(&w)
            || super::lexicon::POSSESSIVES.contains(&w)
            || matches!(w, "both" | "one" | "left" | "right" | "up" | "out" | "own");
        if !skip {
            return false;
        }
    }
    false
}

/// What a verb on the person's own body does: raising the arms is a stretch, touching the toes a
/// bow, rolling the shoulders a shrug; others (swinging the arms while walking) add no step.
fn own_body_movement(lemma: &str) -> Option<crate::plan::Movement> {
    use crate::plan::Movement;
    Some(match lemma {
        "raise" | "lift" | "stretch" | "throw" | "put" | "extend" | "reach" => Movement::Stretch,
        "touch" | "grab" | "tap" => Movement::Bow,
        "roll" | "shrug" | "rotate" | "circle" => Movement::Shrug,
        "wave" | "shake" => Movement::Wave,
        "clap" => Movement::Clap,
        _ => return None,
    })
}

/// "jumps over the box", "leaps the stool", "hurdles the ball": a jump with a named catalogue
/// object low enough to clear ([`crate::plan::JUMP_OVER_MAX_HEIGHT_M`]).
fn jumps_over(e: &Event, mentions: &[Mention]) -> bool {
    let low = jumped_object(e, mentions)
        .is_some_and(|c| c.size[1] <= crate::plan::JUMP_OVER_MAX_HEIGHT_M);
    is_jump_over(e) && low
}

/// A jump or hop with an object after it, or after "over": what it would jump over.
pub(crate) fn is_jump_over(e: &Event) -> bool {
    use crate::plan::Movement;
    let jump = match e.v {
        V::Climb => matches!(e.lemma.as_str(), "jump" | "leap" | "hop"),
        V::Body(m) => matches!(m, Movement::Jump | Movement::Hop),
        _ => false,
    };
    jump && matches!(e.target_prep.as_deref(), None | Some("over"))
}

/// The catalogue object a jump names: its target, or for "it" the last object named before it.
pub(crate) fn jumped_object(
    e: &Event,
    mentions: &[Mention],
) -> Option<&'static catalogue::Category> {
    let mention = match e.target {
        Some(i) => mentions.get(i),
        None if e.pronoun => mentions.iter().rfind(|m| m.start < e.verb_idx),
        None => None,
    };
    mention
        .filter(|m| !m.excluded)
        .and_then(|m| catalogue::by_id(m.id))
}

pub(crate) fn resolve_kind(t: &Toks, e: &Event, mentions: &[Mention]) -> Option<K> {
    if jumps_over(e, mentions) {
        return Some(K::JumpOver);
    }
    if let Some(m) = body_alone(t, e, mentions) {
        return Some(K::Body(m));
    }
    if e.target.is_none() && !e.pronoun && acts_on_own_body(t, e) {
        return own_body_movement(&e.lemma).map(K::Body);
    }
    // "a man wearing a blue shirt": clothing describes the person.
    let target_start = e
        .target
        .and_then(|i| mentions.get(i))
        .map_or(usize::MAX, |m| m.start);
    if matches!(e.v, V::Wear | V::Remove | V::Put)
        && !e.pronoun
        && (e.verb_idx + 1..(e.verb_idx + 5).min(target_start))
            .any(|i| super::lexicon::CLOTHES.contains(&t.w(i)))
    {
        return None;
    }
    let has_obj = e.target.is_some() || e.pronoun;
    let direct = has_obj && e.target_prep.is_none();
    let p = &e.parts;
    let lift_like = |k: K| -> K {
        if p.overhead {
            K::LiftOverhead
        } else if p.head {
            K::HeadBalance
        } else if p.shoulder.is_some() {
            K::Shoulder
        } else if p.back && target_class(e, mentions) == Some(ObjectClass::Wearable) {
            K::Wear
        } else {
            k
        }
    };
    let walkish = |e: &Event| -> K {
        if e.params.circle
            || (e.params.clockwise.is_some() && e.params.angle_deg.is_none())
            || e.params.around
        {
            K::Circle
        } else if e.target.is_some()
            && matches!(
                e.target_prep.as_deref(),
                Some("to" | "toward" | "up" | "over")
            )
        {
            K::Approach
        } else if e.target.is_some() && e.target_prep.as_deref() == Some("around") {
            K::Circle
        } else if walks_with_object(t, e, mentions) {
            // "walks to the door with the backpack in the left hand": it goes along, held; "walks
            // with the box on her head": it goes along there.
            if e.parts.head {
                K::HeadBalance
            } else if e.parts.shoulder.is_some() {
                K::Shoulder
            } else {
                K::Carry
            }
        } else {
            K::Walk
        }
    };
    let k = match e.v {
        V::PickUp | V::Raise => lift_like(K::PickUp),
        V::Hug => K::Hug,
        V::Hold => lift_like(K::Hold),
        V::Carry => lift_like(K::Carry),
        V::PutDown | V::Drop => K::PutDown,
        V::Set => {
            if has_particle(e, "off") {
                K::Walk
            } else {
                K::PutDown
            }
        }
        V::Put => {
            let wearable = target_class(e, mentions) == Some(ObjectClass::Wearable);
            if has_particle(e, "on")
                && (wearable || e.target.is_none() || e.pronoun)
                && !span_has(t, e, "table")
            {
                if p.head {
                    K::HeadBalance
                } else if p.shoulder.is_some() {
                    K::Shoulder
                } else {
                    K::Wear
                }
            } else if p.back && wearable {
                K::Wear
            } else if p.head {
                K::HeadBalance
            } else if p.shoulder.is_some() && !direct_part_object(t, e) {
                K::Shoulder
            } else if direct_part_object(t, e) {
                K::Touch
            } else {
                K::PutDown
            }
        }
        V::Lay => {
            if direct || e.pronoun {
                K::PutDown
            } else {
                K::Lie
            }
        }
        V::Walk | V::Go => {
            if e.v == V::Go
                && !has_obj
                && e.params.direction.is_none()
                && !e.params.around
                && !e.params.circle
            {
                return None;
            }
            walkish(e)
        }
        V::Step => {
            if e.target.is_some()
                && matches!(
                    e.target_prep.as_deref(),
                    Some("on" | "onto" | "upon" | "up")
                )
            {
                K::StepOn
            } else {
                walkish(e)
            }
        }
        V::Back => K::Walk,
        V::Approach => K::Approach,
        V::Turn | V::Spin => {
            if has_particle(e, "on") || has_particle(e, "off") {
                K::Touch
            } else if direct {
                K::Rotate
            } else {
                K::Turn
            }
        }
        V::Circle => K::Circle,
        V::Sit => K::Sit,
        V::Stand => {
            if has_particle(e, "up") {
                K::StandUp
            } else if (e.target.is_some() || e.pronoun) && e.target_prep.is_some() {
                K::StandOn
            } else if span_has(t, e, "still") || e.params.duration_s.is_some() {
                K::Idle
            } else {
                return None;
            }
        }
        V::Rise => K::StandUp,
        V::Lie => {
            // "stretches" with nothing to lie on is the body's own stretch.
            if e.lemma == "stretch" && e.target.is_none() {
                return Some(K::Body(crate::plan::Movement::Stretch));
            }
            K::Lie
        }
        V::Lean => K::Lean,
        V::Rest => {
            if direct || e.pronoun {
                K::PutDown
            } else if e.target.is_some() {
                match target_class(e, mentions) {
                    Some(ObjectClass::Sittable | ObjectClass::Kickable) => K::Sit,
                    _ => K::Lean,
                }
            } else {
                K::Idle
            }
        }
        V::Climb => {
            if e.target.is_some() {
                K::StandOn
            } else {
                return None;
            }
        }
        V::Kick => K::Kick,
        V::Push => K::Push,
        V::Pull => K::Pull,
        V::Drag => K::Drag,
        V::Roll => K::Roll,
        V::Throw => K::Throw,
        V::Catch => K::Catch,
        V::Pass => {
            if span_has(t, e, "hand") || e.params.from_side.is_some() || e.params.to_side.is_some()
            {
                K::HandOver
            } else if has_obj {
                K::Throw
            } else {
                K::Walk
            }
        }
        V::Rotate | V::Flip => K::Rotate,
        V::Shake => K::Shake,
        V::Bounce => {
            if (e.target.is_some() || e.pronoun) && e.target_prep.is_some() {
                K::Sit
            } else if e.parts.feet.is_some() {
                K::Kick
            } else {
                K::Bounce
            }
        }
        V::Touch => {
            if e.lemma == "switch" {
                K::Touch
            } else if e.parts.feet.is_some() && matches!(e.lemma.as_str(), "tap" | "hit") {
                K::Kick
            } else {
                K::Touch
            }
        }
        V::Wear => {
            if e.lemma == "shoulder" || p.shoulder.is_some() {
                K::Shoulder
            } else {
                K::Wear
            }
        }
        V::Remove => {
            if target_class(e, mentions) == Some(ObjectClass::Wearable) || !has_obj {
                K::TakeOff
            } else {
                K::Touch
            }
        }
        V::Balance => {
            if p.head {
                K::HeadBalance
            } else if (e.target.is_some() || e.pronoun) && e.target_prep.is_some() {
                match target_class(e, mentions) {
                    Some(ObjectClass::Kickable | ObjectClass::Sittable) => K::Sit,
                    _ => K::StandOn,
                }
            } else {
                K::Hold
            }
        }
        // "scrubs the table": the hands work on a surface that is not a floor tool.
        V::Sweep => {
            let target = e.target.and_then(|i| mentions.get(i)).map(|m| m.id);
            let tool_named = mentions.iter().any(|m| is_floor_tool(m.id));
            match target {
                Some(id) if direct && !is_floor_tool(id) && !tool_named => K::Touch,
                _ => K::Sweep,
            }
        }
        V::Idle => {
            if e.lemma == "stop" && has_obj {
                return None;
            }
            K::Idle
        }
        V::Move => {
            if has_obj && (direct || e.pronoun) {
                K::Move
            } else if e.params.direction.is_some()
                || e.target.is_some()
                || e.params.distance_m.is_some()
            {
                walkish(e)
            } else {
                return None;
            }
        }
        V::Take => {
            if has_particle(e, "off") {
                K::TakeOff
            } else if span_has(t, e, "seat") {
                K::Sit
            } else if span_has(t, e, "step") || span_has(t, e, "stride") || span_has(t, e, "pace") {
                K::Walk
            } else if has_obj || span_has(t, e, "hold") {
                lift_like(K::PickUp)
            } else {
                return None;
            }
        }
        V::Body(m) => K::Body(m),
        V::Get => {
            if has_particle(e, "up") && !has_obj || has_particle(e, "off") {
                K::StandUp
            } else if (e.target.is_some() || e.pronoun) && e.target_prep.is_some() {
                match target_class(e, mentions) {
                    Some(ObjectClass::Sittable) => K::Sit,
                    _ => K::StandOn,
                }
            } else if direct {
                K::PickUp
            } else {
                return None;
            }
        }
    };
    Some(k)
}

/// "walks forward with the small box": an object named after "with" in a walk's span goes along.
fn walks_with_object(t: &Toks, e: &Event, mentions: &[Mention]) -> bool {
    mentions.iter().any(|m| {
        !m.excluded
            && m.start > e.verb_idx
            && m.start < e.span.1
            && (t.wb(m.start, 1) == "with"
                || (t.wb(m.start, 2) == "with"
                    && super::lexicon::DETERMINERS.contains(&t.wb(m.start, 1))))
    })
}

/// A tool that works on the floor: held and swept, never the surface it works on.
pub(crate) fn is_floor_tool(id: &str) -> bool {
    matches!(id, "mop" | "vacuum")
}

/// "puts his hands on the table": the verb's direct object is a body part.
pub(crate) fn direct_part_object(t: &Toks, e: &Event) -> bool {
    let w1 = t.w(e.verb_idx + 1);
    let w2 = t.w(e.verb_idx + 2);
    matches!(w1, "his" | "her" | "their" | "both" | "one" | "a")
        && matches!(
            w2,
            "hand" | "foot" | "arm" | "palm" | "left" | "right" | "hands"
        )
}
