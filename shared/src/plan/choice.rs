//! The planner's choices once the events are known: which catalogue object the text means, and
//! which body parts touch it first.

use super::kind::K;
use super::lexicon::{Generic, Target};
use super::mentions::Mention;
use super::params::{HandSpec, PartSpec};
use super::parse::Event;
use super::types::{Hands, Side};

use crate::body::BodyPart;

use crate::object::catalogue::{self, Category, ObjectClass};

pub(crate) fn contextual_id(m: &Mention, ctx: Option<K>) -> &'static str {
    if m.decided {
        return m.id;
    }
    match (m.target, ctx) {
        (
            Target::Generic(Generic::Ball),
            Some(K::Sit | K::Lie | K::StandOn | K::Lean | K::Roll),
        ) => "yogaball",
        (Target::Generic(Generic::Box), Some(K::Sit | K::StandOn | K::StepOn)) => "boxlarge",
        (Target::Generic(Generic::Table), Some(K::Sit)) => "tablesmall",
        _ => m.id,
    }
}

pub(crate) fn class_name(c: ObjectClass) -> &'static str {
    match c {
        ObjectClass::HandHeld => "hand-held",
        ObjectClass::TwoHanded => "two-handed",
        ObjectClass::Sittable => "sittable",
        ObjectClass::Kickable => "kickable",
        ObjectClass::Pushable => "pushable",
        ObjectClass::Wearable => "wearable",
    }
}

pub(crate) fn describe_mention(m: &Mention, id: &str) -> String {
    let class = catalogue::by_id(id).map_or("", |c| class_name(c.class));
    match m.target {
        Target::Near(_) => format!(
            "Object: \"{}\" is not in the catalogue; the nearest category by class is {id} ({class}).",
            m.phrase
        ),
        Target::Generic(_) if !m.decided => format!(
            "Object: \"{}\" does not say which one; {id} is the default ({class}), others of the kind fit too.",
            m.phrase
        ),
        _ => format!(
            "Object: \"{}\" names the category {id} ({class}).",
            m.phrase
        ),
    }
}

/// No object was named: the nearest category by the class the first contact verb implies.
pub(crate) fn nearest_by_verb(kind: Option<K>, active: &[&(Event, K)]) -> (&'static str, String) {
    let lemma = active
        .iter()
        .find(|(_, k)| Some(*k) == kind)
        .map_or("", |(e, _)| e.lemma.as_str());
    let id = match kind {
        Some(K::Sit | K::StandUp) => "chairwood",
        Some(K::Lie) => "yogamat",
        Some(K::StandOn | K::StepOn) => "stool",
        Some(K::Lean) => "tablesquare",
        Some(K::Kick | K::Throw | K::Catch | K::Bounce) => "basketball",
        Some(K::Roll) => "yogaball",
        Some(K::Push) => "tablesquare",
        Some(K::Pull | K::Drag) => "suitcase",
        Some(K::Wear | K::TakeOff) => "backpack",
        Some(K::Sweep) => {
            if matches!(lemma, "vacuum" | "hoover") {
                "vacuum"
            } else {
                "mop"
            }
        }
        Some(K::Touch) => {
            if lemma == "type" {
                "keyboard"
            } else {
                "boxsmall"
            }
        }
        Some(K::HeadBalance | K::Rotate | K::Shake | K::HandOver) => "boxsmall",
        Some(_) => "boxmedium",
        None => "boxmedium",
    };
    let class = catalogue::by_id(id).map_or("", |c| class_name(c.class));
    let why = if kind.is_some() {
        format!(
            "Object: no known object is named; \"{lemma}\" needs a {class} object, so the nearest category by class is {id}."
        )
    } else {
        format!("Object: no object is named or touched; {id} is a placeholder ({class}).")
    };
    (id, why)
}

/// If the first contact names no hands, a later holding step of the same sentence may
/// ("picks up the box and carries it with both hands").
pub(crate) fn borrow_hand_spec(e: &Event, k: K, active: &[&(Event, K)]) -> PartSpec {
    let mut spec = e.parts.clone();
    // A part the event names itself (a shoulder, the hip, a foot) is its own first contact.
    let own_part = spec.shoulder.is_some() || spec.pelvis || spec.feet.is_some();
    if spec.hands.is_none() && hand_kind(k) && !own_part {
        let later = active
            .iter()
            .filter(|(o, _)| o.verb_idx > e.verb_idx)
            .take_while(|(_, ok)| hand_kind(*ok) || !ok.contacts())
            .find(|(o, ok)| {
                hand_kind(*ok) && o.parts.hands.is_some() && !matches!(ok, K::HandOver)
            });
        if let Some((o, _)) = later {
            spec.hands = o.parts.hands;
        }
    }
    spec
}

pub(crate) fn hand_kind(k: K) -> bool {
    matches!(
        k,
        K::PickUp
            | K::Hug
            | K::Hold
            | K::Carry
            | K::PutDown
            | K::Push
            | K::Pull
            | K::Drag
            | K::Throw
            | K::Catch
            | K::Rotate
            | K::Shake
            | K::LiftOverhead
            | K::Move
            | K::Touch
            | K::Bounce
    )
}

pub(crate) fn is_handle_object(id: &str) -> bool {
    matches!(
        id,
        "suitcase" | "vacuum" | "floorlamp" | "tripod" | "toolbox" | "mop" | "backpack"
    )
}

/// The usual hands for a step on this object when the text names none.
pub(crate) fn default_hands(k: K, cat: &Category) -> Hands {
    match k {
        K::Bounce | K::Touch => Hands::Right,
        K::Sweep | K::Hug | K::LiftOverhead => Hands::Both,
        K::Push | K::Pull | K::Drag | K::Move if is_handle_object(cat.id) => Hands::Right,
        K::Push | K::Pull | K::Drag => Hands::Both,
        K::Roll => {
            if cat.id == "yogaball" || cat.class == ObjectClass::TwoHanded {
                Hands::Both
            } else {
                Hands::Right
            }
        }
        _ => match cat.class {
            ObjectClass::HandHeld if matches!(cat.id, "keyboard" | "mop") => Hands::Both,
            ObjectClass::HandHeld | ObjectClass::Wearable => Hands::Right,
            ObjectClass::Pushable if is_handle_object(cat.id) => Hands::Right,
            _ => Hands::Both,
        },
    }
}

/// The hands a step uses: what the text says, else the usual ones.
pub(crate) fn hands_for(k: K, spec: &PartSpec, cat: &Category) -> (Hands, &'static str) {
    let excl = spec.hands_excluded;
    let pick_free = |preferred: Hands| -> Hands {
        match (excl, preferred) {
            ([true, false], _) => Hands::Right,
            ([false, true], _) => Hands::Left,
            _ => preferred,
        }
    };
    match spec.hands.or(spec.bare_side.map(|s| {
        if s == Side::Left {
            HandSpec::Left
        } else {
            HandSpec::Right
        }
    })) {
        Some(HandSpec::Left) => (Hands::Left, "named in the text"),
        Some(HandSpec::Right) => (Hands::Right, "named in the text"),
        Some(HandSpec::Both) => (Hands::Both, "named in the text"),
        Some(HandSpec::One) => (
            pick_free(Hands::Right),
            "one hand is named; the right hand is the default",
        ),
        None if excl != [false, false] => (pick_free(Hands::Both), "the other hand is ruled out"),
        None => (default_hands(k, cat), "the usual grasp for this object"),
    }
}

pub(crate) fn foot_for(spec: &PartSpec) -> (Vec<BodyPart>, &'static str) {
    match spec.feet.or(spec.bare_side.map(|s| {
        if s == Side::Left {
            HandSpec::Left
        } else {
            HandSpec::Right
        }
    })) {
        Some(HandSpec::Left) => (vec![BodyPart::LeftFoot], "the left foot is named"),
        Some(HandSpec::Right) => (vec![BodyPart::RightFoot], "the right foot is named"),
        Some(HandSpec::Both) => (
            vec![BodyPart::LeftFoot, BodyPart::RightFoot],
            "both feet are named",
        ),
        Some(HandSpec::One) | None => (
            vec![BodyPart::RightFoot],
            "a foot; the right foot is the default",
        ),
    }
}

pub(crate) fn contact_parts(
    k: K,
    spec: &PartSpec,
    cat: &Category,
    lemma: &str,
) -> (Vec<BodyPart>, String) {
    let feet_all = spec.hands_excluded == [true, true];
    let (parts, why): (Vec<BodyPart>, String) = match k {
        K::JumpOver => (
            Vec::new(),
            "nothing touches it: the person jumps over it".into(),
        ),
        // Where the object ends up (the head, a shoulder, the back) is not what grabs it first:
        // the hands lift it there.
        K::HeadBalance | K::Shoulder | K::Wear => {
            let h = match spec.hands {
                Some(HandSpec::Left) => Hands::Left,
                Some(HandSpec::Right) => Hands::Right,
                _ => Hands::Both,
            };
            let place = match k {
                K::HeadBalance => "onto the head",
                K::Shoulder => "onto the shoulder",
                _ => "onto the back",
            };
            (h.parts(), format!("the hands lift it {place}"))
        }
        K::Touch | K::Push if lemma == "headbutt" => (
            vec![BodyPart::Head],
            "a headbutt touches it with the head".into(),
        ),
        K::Touch | K::Push if spec.hands.is_none() && spec.shoulder.is_some() => {
            let p = if spec.shoulder == Some(Side::Left) {
                BodyPart::LeftShoulder
            } else {
                BodyPart::RightShoulder
            };
            (vec![p], "the shoulder named touches it".into())
        }
        K::Touch | K::Push if spec.hands.is_none() && spec.pelvis => {
            (vec![BodyPart::Pelvis], "the hip named touches it".into())
        }
        K::Sit | K::Lie | K::StandUp => (
            vec![BodyPart::Pelvis],
            format!("\"{lemma}\" puts the pelvis on it"),
        ),
        K::Lean if spec.hands.is_none() => {
            (vec![BodyPart::Back], "leaning rests the back on it".into())
        }
        K::StandOn => match spec.feet {
            Some(_) => {
                let (p, w) = foot_for(spec);
                (p, w.into())
            }
            None => (
                vec![BodyPart::LeftFoot, BodyPart::RightFoot],
                "standing on it puts both feet on it".into(),
            ),
        },
        K::StepOn | K::Kick => {
            let (p, w) = foot_for(spec);
            (p, w.into())
        }
        _ if spec.feet.is_some() && spec.hands.is_none()
            || feet_all && matches!(k, K::Push | K::Roll | K::Move | K::Touch) =>
        {
            let (p, w) = foot_for(spec);
            (p, w.into())
        }
        _ if spec.back && matches!(k, K::Carry | K::Hold | K::PickUp) => {
            (vec![BodyPart::Back], "carried on the back".into())
        }
        _ => {
            let (h, w) = hands_for(k, spec, cat);
            (h.parts(), w.into())
        }
    };
    (parts, why)
}

pub(crate) fn class_default_parts(cat: &Category) -> Vec<BodyPart> {
    match cat.class {
        ObjectClass::Sittable => vec![BodyPart::Pelvis],
        ObjectClass::Wearable => vec![BodyPart::Back],
        ObjectClass::HandHeld => vec![BodyPart::RightHand],
        _ => vec![BodyPart::LeftHand, BodyPart::RightHand],
    }
}
