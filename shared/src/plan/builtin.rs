//! The built-in planner: deterministic, no network, pure Rust.
//!
//! Text → tokens → object mentions and motion verbs → clauses in time order → events with their
//! parameters → the plan's object (the first one touched), the first-contact body parts, the action
//! script, a plain-motion rewrite and a short chain of reasoning.

use super::PlanError;
use super::lexicon::{Generic, Target, V};
use super::parse::{self, Event, HandSpec, Link, Mention, PartSpec, Toks};
use super::text::tokenize;
use super::types::{
    Action, BodyPart, Direction, Hands, MAX_ACTIONS, MAX_TEXT_CHARS, PLAN_VERSION, Plan,
    PlannerInfo, Side,
};
use crate::object::catalogue::{self, Category, ObjectClass};

/// Checks the length rules of an input text and returns it trimmed.
pub fn check_text(text: &str) -> Result<&str, PlanError> {
    let trimmed = text.trim();
    if trimmed.is_empty() {
        return Err(PlanError::Empty);
    }
    let chars = trimmed.chars().count();
    if chars > MAX_TEXT_CHARS {
        return Err(PlanError::TooLong {
            chars,
            max: MAX_TEXT_CHARS,
        });
    }
    Ok(trimmed)
}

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
}

impl K {
    /// Touches the object (as opposed to walking, turning or waiting).
    fn contacts(self) -> bool {
        !matches!(self, K::Walk | K::Approach | K::Turn | K::Circle | K::Idle)
    }
}

/// The built-in planner's answer for `text`.
pub fn plan_builtin(text: &str) -> Result<Plan, PlanError> {
    let text = check_text(text)?;
    let toks = tokenize(text);
    let t = Toks(&toks);
    let mentions = parse::find_mentions(&t);
    let verbs = parse::verb_flags(&t, &mentions);
    let clauses = parse::split_clauses(&t, &verbs);
    let events = parse::find_events(&t, &verbs, &clauses, &mentions);
    let order = parse::clause_order(&clauses);

    // Resolve every event's kind and put the events in time order.
    let mut timeline: Vec<(Event, K)> = Vec::new();
    for &ci in &order {
        let mut in_clause: Vec<(Event, K)> = events
            .iter()
            .filter(|e| e.clause == ci)
            .filter_map(|e| resolve_kind(&t, e, &mentions).map(|k| (e.clone(), k)))
            .collect();
        // "walks forward holding the box": the holding starts first.
        let mut j = 1;
        while j < in_clause.len() {
            let state = in_clause
                .get(j)
                .is_some_and(|(e, k)| e.participle && matches!(k, K::Hold | K::Carry | K::Hug));
            if state {
                let mut item = in_clause.remove(j);
                item.1 = held_state(&item);
                in_clause.insert(0, item);
            }
            j += 1;
        }
        // "A while B" where B holds or carries: B starts first.
        let while_state = clauses.get(ci).is_some_and(|c| c.link == Link::While)
            && in_clause
                .first()
                .is_some_and(|(_, k)| matches!(k, K::Hold | K::Carry | K::Hug | K::Sit));
        if while_state {
            let prev_start = timeline
                .iter()
                .rposition(|(e, _)| {
                    clauses.get(e.clause).is_some_and(|c| {
                        c.sentence == clauses.get(ci).map_or(usize::MAX, |x| x.sentence)
                    })
                })
                .map(|last| {
                    let pc = timeline.get(last).map_or(0, |(e, _)| e.clause);
                    timeline
                        .iter()
                        .position(|(e, _)| e.clause == pc)
                        .unwrap_or(last)
                });
            if let Some(pos) = prev_start {
                if let Some(first) = in_clause.first_mut() {
                    first.1 = held_state(first);
                }
                for (n, item) in in_clause.into_iter().enumerate() {
                    timeline.insert(pos + n, item);
                }
                continue;
            }
        }
        timeline.extend(in_clause);
    }

    let active: Vec<&(Event, K)> = timeline.iter().filter(|(e, _)| !e.negated).collect();
    if active.is_empty() {
        let why = if timeline.is_empty() {
            "no action verb was found (describe a person interacting with an object, in English)"
        } else {
            "every action in it is negated"
        };
        return Err(PlanError::NotADescription(why.to_string()));
    }
    let question = toks.last().is_some_and(|x| x.punct == Some('?'))
        && matches!(
            t.w(0),
            "what"
                | "how"
                | "why"
                | "where"
                | "who"
                | "when"
                | "which"
                | "do"
                | "can"
                | "could"
                | "will"
                | "would"
                | "should"
                | "be"
        );
    if question && mentions.is_empty() {
        return Err(PlanError::NotADescription(
            "it is a question, not a description of a person acting".to_string(),
        ));
    }

    let mut reasoning: Vec<String> = Vec::new();

    // Q1: the object is the target of the first event that touches something.
    let antecedent = |e: &Event| -> Option<usize> {
        mentions
            .iter()
            .enumerate()
            .rfind(|(_, m)| m.start < e.verb_idx)
            .map(|(i, _)| i)
            .or_else(|| mentions.iter().position(|m| !m.excluded))
    };
    let target_of = |e: &Event| -> Option<usize> {
        e.target
            .or_else(|| if e.pronoun { antecedent(e) } else { None })
    };
    // A participle ("sits on the chair holding a box") yields to its clause's main verb.
    let first_contact_target = active
        .iter()
        .filter(|(e, k)| k.contacts() && !e.participle)
        .find_map(|(e, _)| target_of(e))
        .or_else(|| {
            active
                .iter()
                .filter(|(_, k)| k.contacts())
                .find_map(|(e, _)| target_of(e))
        });
    let chosen_mention: Option<usize> = first_contact_target
        .or_else(|| active.iter().find_map(|(e, _)| target_of(e)))
        .or_else(|| mentions.iter().position(|m| !m.excluded))
        .or(if mentions.is_empty() { None } else { Some(0) });
    let first_contact_kind = active.iter().find(|(_, k)| k.contacts()).map(|(_, k)| *k);

    let (object, object_note) = match chosen_mention.and_then(|i| mentions.get(i)) {
        Some(m) => {
            let ctx = active
                .iter()
                .find(|(e, _)| target_of(e) == chosen_mention)
                .map(|(_, k)| *k)
                .or(first_contact_kind);
            let id = contextual_id(m, ctx);
            (id, describe_mention(m, id))
        }
        None => {
            let (id, why) = nearest_by_verb(first_contact_kind, &active);
            (id, why)
        }
    };
    let cat: &'static Category = catalogue::by_id(object)
        .or_else(|| catalogue::CATEGORIES.first())
        .ok_or_else(|| PlanError::UnknownCategory(object.to_string()))?;
    reasoning.push(object_note);

    // Which events act on the plan's object; events on another named object are left out.
    let mut skipped_other: Vec<String> = Vec::new();
    let on_object = |e: &Event| -> bool {
        match target_of(e) {
            None => true,
            Some(mi) => match mentions.get(mi) {
                Some(m) => {
                    contextual_id(m, None) == object || Some(mi) == chosen_mention || m.id == object
                }
                None => true,
            },
        }
    };

    // Q2: the first-contact body parts.
    let first_contact = active
        .iter()
        .find(|(e, k)| k.contacts() && on_object(e) && !e.participle)
        .or_else(|| active.iter().find(|(e, k)| k.contacts() && on_object(e)));
    let (body_parts, parts_note) = match first_contact {
        Some((e, k)) => {
            let spec = borrow_hand_spec(e, *k, &active);
            contact_parts(*k, &spec, cat, &e.lemma)
        }
        None => {
            let parts = class_default_parts(cat);
            let why = format!(
                "no step touches the {}; the parts are the usual ones for a {} object",
                cat.display_name.to_lowercase(),
                class_name(cat.class)
            );
            (parts, why)
        }
    };
    reasoning.push(format!(
        "First contact: {} ({parts_note}).",
        body_parts
            .iter()
            .map(|p| p.id())
            .collect::<Vec<_>>()
            .join(" + ")
    ));

    // The action script.
    let mut b = ScriptBuilder::new(cat);
    let negated: Vec<String> = timeline
        .iter()
        .filter(|(e, _)| e.negated)
        .map(|(e, _)| e.lemma.clone())
        .collect();
    for (e, k) in &active {
        if k.contacts() && !on_object(e) {
            if let Some(m) = target_of(e).and_then(|i| mentions.get(i)) {
                skipped_other.push(format!("{} ({})", e.lemma, m.id));
            }
            continue;
        }
        let landmark = target_of(e).is_some() && !on_object(e);
        let spec = borrow_hand_spec(e, *k, &active);
        b.add(e, *k, &spec, landmark);
    }
    let mut actions = b.finish();
    if actions.is_empty() {
        actions.push(Action::Idle { duration_s: 2.0 });
    }
    if actions.len() > MAX_ACTIONS {
        actions.truncate(MAX_ACTIONS);
        reasoning.push(format!("The script was cut to {MAX_ACTIONS} steps."));
    }
    let mut steps_line = format!(
        "Steps in time order: {}.",
        actions
            .iter()
            .map(Action::kind)
            .collect::<Vec<_>>()
            .join(", ")
    );
    if clauses
        .iter()
        .any(|c| matches!(c.link, Link::After | Link::Before))
    {
        steps_line
            .push_str(" Clauses joined by \"after\"/\"before\" were put in the order they happen.");
    }
    reasoning.push(steps_line);
    if !negated.is_empty() {
        reasoning.push(format!("Negated, so left out: {}.", negated.join(", ")));
    }
    if !skipped_other.is_empty() {
        reasoning.push(format!(
            "The plan holds one object; steps on another object were left out: {}.",
            skipped_other.join(", ")
        ));
    }

    let rewritten = rewrite(&actions);
    let plan = Plan {
        version: PLAN_VERSION,
        object: cat.id.to_string(),
        body_parts,
        rewritten,
        actions,
        reasoning,
        planner: PlannerInfo::Builtin {
            fallback_reason: None,
        },
    };
    plan.validate()?;
    Ok(plan)
}

// ---------------------------------------------------------------------------------------------
// Kinds

/// A carry that only accompanies another step ("walks left carrying the box") is a hold: the
/// other step does the walking.
fn held_state(item: &(Event, K)) -> K {
    let p = &item.0.params;
    if item.1 == K::Carry && p.direction.is_none() && p.distance_m.is_none() && p.steps.is_none() {
        K::Hold
    } else {
        item.1
    }
}

fn has_particle(e: &Event, p: &str) -> bool {
    e.particles.iter().any(|x| x == p)
}

fn span_has(t: &Toks, e: &Event, w: &str) -> bool {
    (e.verb_idx + 1..e.span.1).any(|i| t.w(i) == w)
}

fn target_class(e: &Event, mentions: &[Mention]) -> Option<ObjectClass> {
    e.target
        .and_then(|i| mentions.get(i))
        .and_then(|m| catalogue::by_id(m.id))
        .map(|c| c.class)
}

fn resolve_kind(t: &Toks, e: &Event, mentions: &[Mention]) -> Option<K> {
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
            if e.lemma == "stretch" && e.target.is_none() {
                return None;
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
        V::Sweep => K::Sweep,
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

/// "puts his hands on the table": the verb's direct object is a body part.
fn direct_part_object(t: &Toks, e: &Event) -> bool {
    let w1 = t.w(e.verb_idx + 1);
    let w2 = t.w(e.verb_idx + 2);
    matches!(w1, "his" | "her" | "their" | "both" | "one" | "a")
        && matches!(
            w2,
            "hand" | "foot" | "arm" | "palm" | "left" | "right" | "hands"
        )
}

// ---------------------------------------------------------------------------------------------
// Objects

fn contextual_id(m: &Mention, ctx: Option<K>) -> &'static str {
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

fn class_name(c: ObjectClass) -> &'static str {
    match c {
        ObjectClass::HandHeld => "hand-held",
        ObjectClass::TwoHanded => "two-handed",
        ObjectClass::Sittable => "sittable",
        ObjectClass::Kickable => "kickable",
        ObjectClass::Pushable => "pushable",
        ObjectClass::Wearable => "wearable",
    }
}

fn describe_mention(m: &Mention, id: &str) -> String {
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
fn nearest_by_verb(kind: Option<K>, active: &[&(Event, K)]) -> (&'static str, String) {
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

// ---------------------------------------------------------------------------------------------
// Body parts

/// If the first contact names no hands, a later holding step of the same sentence may
/// ("picks up the box and carries it with both hands").
fn borrow_hand_spec(e: &Event, k: K, active: &[&(Event, K)]) -> PartSpec {
    let mut spec = e.parts.clone();
    if spec.hands.is_none() && hand_kind(k) {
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

fn hand_kind(k: K) -> bool {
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

fn is_handle_object(id: &str) -> bool {
    matches!(
        id,
        "suitcase" | "vacuum" | "floorlamp" | "tripod" | "toolbox" | "mop" | "backpack"
    )
}

/// The usual hands for a step on this object when the text names none.
fn default_hands(k: K, cat: &Category) -> Hands {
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

fn foot_for(spec: &PartSpec) -> (Vec<BodyPart>, &'static str) {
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

fn contact_parts(k: K, spec: &PartSpec, cat: &Category, lemma: &str) -> (Vec<BodyPart>, String) {
    let feet_all = spec.hands_excluded == [true, true];
    let (parts, why): (Vec<BodyPart>, String) = match k {
        K::HeadBalance => (vec![BodyPart::Head], "the object goes on the head".into()),
        K::Shoulder => {
            let side = spec.shoulder.unwrap_or(Side::Right);
            let p = if side == Side::Left {
                BodyPart::LeftShoulder
            } else {
                BodyPart::RightShoulder
            };
            (vec![p], "the object is carried on the shoulder".into())
        }
        K::Sit | K::Lie | K::StandUp => (
            vec![BodyPart::Pelvis],
            format!("\"{lemma}\" puts the pelvis on it"),
        ),
        K::Lean if spec.hands.is_none() => {
            (vec![BodyPart::Back], "leaning rests the back on it".into())
        }
        K::Wear => (vec![BodyPart::Back], "worn on the back".into()),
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

fn class_default_parts(cat: &Category) -> Vec<BodyPart> {
    match cat.class {
        ObjectClass::Sittable => vec![BodyPart::Pelvis],
        ObjectClass::Wearable => vec![BodyPart::Back],
        ObjectClass::HandHeld => vec![BodyPart::RightHand],
        _ => vec![BodyPart::LeftHand, BodyPart::RightHand],
    }
}

// ---------------------------------------------------------------------------------------------
// The action script

/// What one event said, read once for its family's script.
#[derive(Clone, Copy)]
pub(crate) struct Said<'e> {
    pub e: &'e Event,
    pub k: K,
    pub spec: &'e PartSpec,
    /// The event's target is a landmark, not the object.
    pub landmark: bool,
    pub hands: Hands,
    pub dur: Option<f32>,
    pub dist: Option<f32>,
    pub steps: Option<u32>,
    pub repeat: u32,
}

/// The action script under construction, with the state its steps leave behind.
pub(crate) struct ScriptBuilder<'c> {
    pub(crate) cat: &'c Category,
    pub(crate) out: Vec<Action>,
    pub(crate) held: bool,
    pub(crate) hands: Hands,
    pub(crate) seated: bool,
    pub(crate) worn: bool,
    pub(crate) approached: bool,
}

pub(crate) fn clamp_dist(d: Option<f32>) -> Option<f32> {
    d.filter(|v| v.is_finite() && *v > 0.0)
        .map(|v| v.clamp(0.01, 100.0))
}

pub(crate) fn clamp_dur(d: Option<f32>) -> Option<f32> {
    d.filter(|v| v.is_finite() && *v > 0.0)
        .map(|v| v.clamp(0.01, 600.0))
}

impl<'c> ScriptBuilder<'c> {
    pub(crate) fn new(cat: &'c Category) -> Self {
        Self {
            cat,
            out: Vec::new(),
            held: false,
            hands: Hands::Both,
            seated: false,
            worn: false,
            approached: false,
        }
    }

    pub(crate) fn approach(&mut self) {
        if !self.approached && !self.held && !self.worn {
            if self.seated {
                self.out.push(Action::StandUp { duration_s: None });
                self.seated = false;
            }
            self.out.push(Action::Approach { duration_s: None });
            self.approached = true;
        }
    }

    pub(crate) fn ensure_held(&mut self, hands: Hands) {
        if !self.held {
            self.approach();
            self.out.push(Action::PickUp {
                hands,
                duration_s: None,
            });
            self.held = true;
            self.hands = hands;
        }
    }

    pub(crate) fn stand_if_seated(&mut self) {
        if self.seated {
            self.out.push(Action::StandUp { duration_s: None });
            self.seated = false;
        }
    }

    /// Appends the steps of one event: its family in the action table writes them.
    pub(crate) fn add(&mut self, e: &Event, k: K, spec: &PartSpec, landmark: bool) {
        let p = &e.params;
        let (hands, _) = hands_for(k, spec, self.cat);
        let dist = clamp_dist(p.distance_m);
        let said = Said {
            e,
            k,
            spec,
            landmark,
            hands,
            dur: clamp_dur(p.duration_s),
            dist,
            steps: p.steps.filter(|_| dist.is_none()),
            repeat: p.repeat.unwrap_or(1).clamp(1, 10),
        };
        if let Some(family) = crate::actions::family_planning(k) {
            (family.script)(self, &said);
        }
    }

    /// "lifts the box and ... to the left": a lift with a direction also carries it.
    pub(crate) fn after_lift_move(&mut self, e: &Event) {
        let p = &e.params;
        if let Some(direction) = p.direction {
            self.out.push(Action::Carry {
                hands: self.hands,
                direction,
                distance_m: clamp_dist(p.distance_m),
                steps: p.steps.filter(|_| p.distance_m.is_none()),
                duration_s: None,
            });
        }
    }

    pub(crate) fn finish(self) -> Vec<Action> {
        self.out
    }
}

pub(crate) fn turn_angle(e: &Event) -> (f32, bool) {
    let p = &e.params;
    let cw_from_dir = match p.direction {
        Some(Direction::Left) => Some(false),
        Some(Direction::Right) => Some(true),
        _ => None,
    };
    let clockwise = p.clockwise.or(cw_from_dir).unwrap_or(true);
    let angle = p
        .angle_deg
        .unwrap_or(if p.around || p.direction == Some(Direction::Backward) {
            if e.v == V::Spin { 360.0 } else { 180.0 }
        } else if e.v == V::Spin {
            360.0
        } else {
            90.0
        });
    (angle.clamp(0.0, 3600.0), clockwise)
}

// ---------------------------------------------------------------------------------------------
// The plain-motion rewrite

fn hands_words(h: Hands) -> &'static str {
    match h {
        Hands::Left => "with the left hand",
        Hands::Right => "with the right hand",
        Hands::Both => "with both hands",
    }
}

fn dir_words(d: Direction) -> &'static str {
    match d {
        Direction::Forward => "forward",
        Direction::Backward => "backward",
        Direction::Left => "to the left",
        Direction::Right => "to the right",
    }
}

fn side_word(s: Side) -> &'static str {
    match s {
        Side::Left => "left",
        Side::Right => "right",
    }
}

fn fmt_num(v: f32) -> String {
    let r = libm::roundf(v * 100.0) / 100.0;
    if (r - libm::roundf(r)).abs() < 1e-6 {
        format!("{}", libm::roundf(r) as i64)
    } else {
        format!("{r}")
    }
}

fn amount(distance_m: Option<f32>, steps: Option<u32>) -> String {
    match (distance_m, steps) {
        (Some(d), _) => format!(
            " {} {}",
            fmt_num(d),
            if (d - 1.0).abs() < 1e-6 {
                "metre"
            } else {
                "metres"
            }
        ),
        (None, Some(1)) => " one step".to_string(),
        (None, Some(s)) => format!(" {s} steps"),
        _ => String::new(),
    }
}

/// The action script as one sentence of plain motion language (HumanML3D style).
pub(crate) fn rewrite(actions: &[Action]) -> String {
    let mut named = false;
    let mut obj = || {
        if named {
            "it"
        } else {
            named = true;
            "an object"
        }
    };
    let mut parts: Vec<String> = Vec::new();
    for a in actions {
        let s = match a {
            Action::Approach { .. } => format!("walks up to {}", obj()),
            Action::PickUp { hands, .. } => match obj() {
                "it" => format!("picks it up {}", hands_words(*hands)),
                o => format!("picks up {o} {}", hands_words(*hands)),
            },
            Action::PutDown { .. } => format!("puts {} down", obj()),
            Action::Hold { hands, duration_s } => match duration_s {
                Some(d) => format!(
                    "holds {} {} for {} seconds",
                    obj(),
                    hands_words(*hands),
                    fmt_num(*d)
                ),
                None => format!("holds {} {}", obj(), hands_words(*hands)),
            },
            Action::Carry {
                direction,
                distance_m,
                steps,
                ..
            } => {
                format!(
                    "carries {} {}{}",
                    obj(),
                    dir_words(*direction),
                    amount(*distance_m, *steps)
                )
            }
            Action::Walk {
                direction,
                distance_m,
                steps,
                ..
            } => {
                format!(
                    "walks {}{}",
                    dir_words(*direction),
                    amount(*distance_m, *steps)
                )
            }
            Action::Turn {
                angle_deg,
                clockwise,
                ..
            } => format!(
                "turns {} degrees {}",
                fmt_num(*angle_deg),
                if *clockwise {
                    "clockwise"
                } else {
                    "counterclockwise"
                }
            ),
            Action::WalkCircle {
                clockwise, laps, ..
            } => {
                let l = laps
                    .filter(|l| (*l - 1.0).abs() > 1e-6)
                    .map_or(String::new(), |l| format!(" {} times", fmt_num(l)));
                format!(
                    "walks in a {} circle{l}",
                    if *clockwise {
                        "clockwise"
                    } else {
                        "counterclockwise"
                    }
                )
            }
            Action::SitOn { .. } => format!("sits down on {}", obj()),
            Action::StandUp { .. } => "stands up".to_string(),
            Action::LieOn { .. } => format!("lies down on {}", obj()),
            Action::StandOn { .. } => format!("steps up onto {}", obj()),
            Action::LeanOn { .. } => format!("leans against {}", obj()),
            Action::Kick { foot, .. } => {
                format!("kicks {} with the {} foot", obj(), side_word(*foot))
            }
            Action::Push {
                hands,
                direction,
                distance_m,
                ..
            } => {
                format!(
                    "pushes {} {} {}{}",
                    obj(),
                    dir_words(*direction),
                    hands_words(*hands),
                    amount(*distance_m, None)
                )
            }
            Action::Pull {
                hands, distance_m, ..
            } => {
                format!(
                    "pulls {} {}{}",
                    obj(),
                    hands_words(*hands),
                    amount(*distance_m, None)
                )
            }
            Action::Drag {
                hands,
                direction,
                distance_m,
                ..
            } => {
                format!(
                    "drags {} {} {}{}",
                    obj(),
                    dir_words(*direction),
                    hands_words(*hands),
                    amount(*distance_m, None)
                )
            }
            Action::Roll {
                hands,
                foot,
                direction,
                ..
            } => match (hands, foot) {
                (_, Some(f)) => format!(
                    "rolls {} {} with the {} foot",
                    obj(),
                    dir_words(*direction),
                    side_word(*f)
                ),
                (Some(h), None) => format!(
                    "rolls {} {} {}",
                    obj(),
                    dir_words(*direction),
                    hands_words(*h)
                ),
                (None, None) => format!("rolls {} {}", obj(), dir_words(*direction)),
            },
            Action::LiftOverhead { .. } => format!("lifts {} above the head", obj()),
            Action::Throw { direction, .. } => {
                format!("throws {} {}", obj(), dir_words(*direction))
            }
            Action::Catch { hands, .. } => format!("catches {} {}", obj(), hands_words(*hands)),
            Action::HandOver { from, to, .. } => format!(
                "passes {} from the {} hand to the {} hand",
                obj(),
                side_word(*from),
                side_word(*to)
            ),
            Action::Rotate { angle_deg, .. } => {
                format!("rotates {} by {} degrees", obj(), fmt_num(*angle_deg))
            }
            Action::Shake { .. } => format!("shakes {}", obj()),
            Action::Bounce { .. } => format!("bounces {} on the floor", obj()),
            Action::Touch { hands, .. } => format!("touches {} {}", obj(), hands_words(*hands)),
            Action::Wear { .. } => format!("puts {} on the back", obj()),
            Action::TakeOff { .. } => format!("takes {} off the back", obj()),
            Action::PutOnShoulder { side, .. } => {
                format!("lifts {} onto the {} shoulder", obj(), side_word(*side))
            }
            Action::BalanceOnHead { .. } => format!("balances {} on the head", obj()),
            Action::Sweep { .. } => format!("sweeps {} back and forth over the floor", obj()),
            Action::Idle { duration_s } => {
                format!("stands still for {} seconds", fmt_num(*duration_s))
            }
        };
        parts.push(s);
    }
    let body = match parts.len() {
        0 => "stands still".to_string(),
        1 => parts.concat(),
        n => {
            let head = parts.get(..n - 1).unwrap_or_default().join(", ");
            format!(
                "{head} and then {}",
                parts.last().map_or("", String::as_str)
            )
        }
    };
    let mut s = format!("a person {body}.");
    if let Some((cut, _)) = s.char_indices().nth(super::types::MAX_REWRITTEN_CHARS - 1) {
        s.truncate(cut);
    }
    s
}
