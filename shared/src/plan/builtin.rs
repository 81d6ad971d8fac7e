//! The built-in planner: deterministic, no network, pure Rust.
//!
//! Text → tokens → object mentions and motion verbs → clauses in time order → events with their
//! parameters → the plan's object (the first one touched), the first-contact body parts, the action
//! script, a plain-motion rewrite and a short chain of reasoning.

use super::PlanError;
use super::choice::{
    borrow_hand_spec, class_default_parts, class_name, contact_parts, contextual_id,
    describe_mention, nearest_by_verb,
};
use super::kind::{K, held_state, resolve_kind};
use super::mentions::{self};
use super::parse::{self, Event, Link};
use super::script::{ScriptBuilder, rewrite};
use super::text::{Toks, tokenize};
use super::types::{Action, MAX_ACTIONS, MAX_TEXT_CHARS, PLAN_VERSION, Plan, PlannerInfo};

use crate::object::catalogue::{self, Category};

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

/// The built-in planner's answer for `text`.
pub fn plan_builtin(text: &str) -> Result<Plan, PlanError> {
    let text = check_text(text)?;
    let toks = tokenize(text);
    let t = Toks(&toks);
    let mentions = mentions::find_mentions(&t);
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
