//! The built-in planner: deterministic, no network, pure Rust.
//!
//! Text → tokens → object mentions and motion verbs → clauses in time order → events with their
//! parameters → the plan's object (the first one touched), the first-contact body parts, the action
//! script, a plain-motion rewrite and a short chain of reasoning.

use super::PlanError;
use super::action::Action;
use super::choice::{
    borrow_hand_spec, class_default_parts, class_name, contact_parts, contextual_id,
    describe_mention, nearest_by_verb,
};
use super::kind::{K, held_state, resolve_kind};
use super::lexicon::{AUXILIARIES, DETERMINERS, NEGATIONS, PREPOSITIONS, SUBJECTS, V, is_known};
use super::meaning::{self, VerbMeanings};
use super::mentions::{self, Mention};
use super::parse::{self, Event, Link};
use super::script::{ScriptBuilder, rewrite};
use super::text::{Toks, tokenize};
use super::types::{
    Ignored, Interpretation, MAX_ACTIONS, MAX_NOTES, MAX_REASONING_LINE_CHARS, MAX_REASONING_LINES,
    MAX_TEXT_CHARS, PLAN_VERSION, Plan, PlannerInfo, Side,
};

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

/// The built-in planner's answer for `text`, reading verbs the lexicon lacks through the
/// distilled table ([`meaning::Distilled`]).
pub fn plan_builtin(text: &str) -> Result<Plan, PlanError> {
    plan_builtin_with(text, &meaning::Distilled)
}

/// [`plan_builtin`] with another source of verb meanings (the server's live encoder).
pub fn plan_builtin_with(text: &str, meanings: &dyn VerbMeanings) -> Result<Plan, PlanError> {
    let text = check_text(text)?;
    let mut toks = tokenize(text);
    super::activity::read_activity_nouns(&mut toks, meanings);
    meaning::read_unknown_verbs(&mut toks, meanings);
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
            let state = in_clause.get(j).is_some_and(|(e, k)| {
                e.participle
                    && matches!(
                        k,
                        K::Hold | K::Carry | K::Hug | K::HeadBalance | K::Shoulder
                    )
            });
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
        if timeline.is_empty()
            && let Some(plan) = unknown_verb_plan(&t, &mentions)
        {
            return Ok(plan);
        }
        let why = if timeline.is_empty() {
            "no action verb was found (describe what a person does, in English: \"a person picks up the box\", \"someone dances\")"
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
    let mut ignored: Vec<Ignored> = Vec::new();

    // Nothing is touched and nothing approached: a plan of the body alone, without an object.
    // "walks to the bin without touching it": going up to an object is not touching it.
    let touch_negated = timeline.iter().any(|(e, k)| e.negated && k.contacts());
    let touches = active.iter().any(|(e, k)| {
        let named = e.target.is_some() || e.pronoun;
        match k {
            K::Approach => named && !touch_negated,
            K::StandUp => named,
            k => k.contacts(),
        }
    });
    if !touches {
        return body_only_plan(&t, &active, &mentions, &timeline);
    }

    // Q1: the object is the target of the first event that touches something.
    let antecedent = |e: &Event| -> Option<usize> {
        mentions
            .iter()
            .enumerate()
            .rfind(|(_, m)| m.start < e.verb_idx)
            .map(|(i, _)| i)
            .or_else(|| mentions.iter().position(|m| !m.excluded))
    };
    // "hoovers the rug with the hoover": the tool is acted on, the surface is not.
    let tool = mentions
        .iter()
        .position(|m| !m.excluded && super::kind::is_floor_tool(m.id));
    let target_of = |e: &Event| -> Option<usize> {
        if e.v == V::Sweep && tool.is_some() {
            return tool;
        }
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
        Some((e, K::HandOver)) if e.params.from_side.is_some() => {
            let from = e.params.from_side.unwrap_or(Side::Right);
            (
                super::types::Hands::from_side(from).parts(),
                "the giving hand holds it first".to_string(),
            )
        }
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
    let parts_named = if body_parts.is_empty() {
        "none".to_string()
    } else {
        body_parts
            .iter()
            .map(|p| p.id())
            .collect::<Vec<_>>()
            .join(" + ")
    };
    reasoning.push(format!("First contact: {parts_named} ({parts_note})."));

    // The action script.
    let mut b = ScriptBuilder::new(cat);
    // Each event with the name of the last step it wrote, for the interpretations.
    let mut acted: Vec<(&Event, Option<&'static str>)> = Vec::new();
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
        let before = b.out.len();
        b.add(e, *k, &spec, landmark);
        acted.push((
            e,
            b.out.last().filter(|_| b.out.len() > before).map(step_name),
        ));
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
    for (e, k) in &active {
        if k.contacts() && !on_object(e) {
            let phrase = event_phrase(&t, e);
            ignored.push(Ignored {
                phrase,
                reason: "a step on a second object (the plan acts on one object)".to_string(),
            });
        }
    }
    for (i, m) in mentions.iter().enumerate() {
        let acted_on = active.iter().any(|(e, _)| target_of(e) == Some(i));
        if !m.excluded && Some(i) != chosen_mention && !acted_on && m.id != cat.id {
            ignored.push(Ignored {
                phrase: mention_text(&t, m),
                reason: placement_reason(&t, m),
            });
        }
    }

    let rewritten = rewrite(&actions);
    let interpretations = interpretations_of(&t, &acted);
    let plan = Plan {
        version: PLAN_VERSION,
        object: Some(cat.id.to_string()),
        body_parts,
        rewritten,
        actions,
        reasoning: fit_reasoning(reasoning),
        planner: PlannerInfo::Builtin {
            fallback_reason: None,
        },
        interpretations,
        ignored: cap(ignored),
    };
    plan.validate()?;
    Ok(plan)
}

/// At most [`MAX_NOTES`] notes.
fn cap<T>(mut notes: Vec<T>) -> Vec<T> {
    notes.truncate(MAX_NOTES);
    notes
}

/// The reasoning within the plan's limits: each line cut to [`MAX_REASONING_LINE_CHARS`] (ending
/// "…"), and lines past [`MAX_REASONING_LINES`] left out, the last line kept saying so. A long
/// prompt's own plan is never refused ("Steps in time order" of 60 steps is a long line).
fn fit_reasoning(lines: Vec<String>) -> Vec<String> {
    let mut out: Vec<String> = lines
        .into_iter()
        .map(|mut l| {
            if let Some((cut, _)) = l.char_indices().nth(MAX_REASONING_LINE_CHARS - 1) {
                l.truncate(cut);
                l.push('…');
            }
            l
        })
        .collect();
    if out.len() > MAX_REASONING_LINES {
        let left = out.len() - (MAX_REASONING_LINES - 1);
        out.truncate(MAX_REASONING_LINES - 1);
        out.push(format!("({left} more lines of reasoning left out.)"));
    }
    out
}

/// The words of a mention as written.
fn mention_text(t: &Toks, m: &Mention) -> String {
    let start = if m.start > 0 && DETERMINERS.contains(&t.w(m.start - 1)) {
        m.start - 1
    } else {
        m.start
    };
    surface(t, start, m.end)
}

/// The surface words of tokens `from..to`, joined by spaces.
fn surface(t: &Toks, from: usize, to: usize) -> String {
    (from..to)
        .filter_map(|i| t.0.get(i))
        .filter(|x| x.punct.is_none())
        .map(|x| x.surface.as_str())
        .collect::<Vec<_>>()
        .join(" ")
}

/// The verb and what follows it in its event's span ("stacks it on the toolbox").
fn event_phrase(t: &Toks, e: &Event) -> String {
    let mut s = surface(t, e.verb_idx, e.span.1.min(e.verb_idx + 8));
    if let Some((cut, _)) = s.char_indices().nth(MAX_REASONING_LINE_CHARS) {
        s.truncate(cut);
    }
    s
}

/// Why a mentioned object the steps do not act on is left out.
fn placement_reason(t: &Toks, m: &Mention) -> String {
    let before = if m.start > 0 && DETERMINERS.contains(&t.w(m.start - 1)) {
        t.wb(m.start - 1, 1)
    } else {
        t.wb(m.start, 1)
    };
    match before {
        "on" | "onto" | "upon" | "atop" | "in" | "into" | "inside" | "under" | "beside"
        | "next" | "near" | "behind" | "against" => {
            "placing relative to another object (one object per plan; scenes are not supported yet)"
                .to_string()
        }
        _ => NOT_TOUCHED.to_string(),
    }
}

/// Why a named object the person never touches is not in the scene.
const NOT_TOUCHED: &str =
    "not touched: objects the person only passes, faces or points at are not placed";

/// The verbs acted out under the name of another step: "hoists" as pick_up, "boogies" as dance.
/// `acted` holds each event with the name of the last step it wrote (none when it wrote none).
fn interpretations_of(t: &Toks, acted: &[(&Event, Option<&'static str>)]) -> Vec<Interpretation> {
    let mut out: Vec<Interpretation> = Vec::new();
    for (e, meaning) in acted {
        let Some(meaning) = *meaning else {
            continue;
        };
        let lemma = e.lemma.as_str();
        // A verb read by meaning is always listed, with its similarity.
        if let Some(m) = t.get(e.verb_idx).and_then(|x| x.meant.as_ref())
            && m.close
        {
            if !out.iter().any(|i| i.phrase == m.written) {
                out.push(Interpretation {
                    phrase: m.written.clone(),
                    meaning: meaning.to_string(),
                    similarity: (!m.exact).then(|| (m.similarity * 100.0).round() / 100.0),
                });
            }
            continue;
        }
        // Walking, turning and waiting verbs all name the step they write.
        let locomotion = matches!(
            meaning,
            "walk" | "approach" | "turn" | "walk_circle" | "idle"
        );
        let named = meaning.split('_').any(|w| w == lemma) || lemma == meaning;
        if locomotion || named || STEP_WORDS.contains(&lemma) {
            continue;
        }
        let phrase = t.0.get(e.verb_idx).map_or(lemma, |x| x.surface.as_str());
        if out.iter().any(|i| i.phrase == phrase) {
            continue;
        }
        out.push(Interpretation {
            phrase: phrase.to_string(),
            meaning: meaning.to_string(),
            similarity: None,
        });
    }
    cap(out)
}

/// Verbs that are the plain words of their steps, never listed as interpretations.
const STEP_WORDS: &[&str] = &[
    "walk", "go", "come", "step", "move", "take", "get", "put", "set", "stand", "sit", "lie",
    "turn", "hold", "carry", "pick", "lift", "push", "pull", "drag", "kick", "throw", "catch",
    "roll", "shake", "touch", "wear", "wait", "approach", "rotate", "bounce", "sweep", "lean",
    "pass", "hand", "place", "grab", "drop", "raise", "remove", "balance", "climb", "back",
];

/// The plan of a description in which the person touches nothing: its steps move the body alone,
/// walk or turn, and every object it names is listed as ignored.
fn body_only_plan(
    t: &Toks,
    active: &[&(Event, K)],
    mentions: &[Mention],
    timeline: &[(Event, K)],
) -> Result<Plan, PlanError> {
    let mut reasoning = vec!["No object is touched: the body moves alone.".to_string()];
    // The script builder needs a category for hand defaults, which no step here uses.
    let cat = catalogue::CATEGORIES
        .first()
        .ok_or_else(|| PlanError::UnknownCategory(String::new()))?;
    let mut b = ScriptBuilder::new(cat);
    let mut acted: Vec<(&Event, Option<&'static str>)> = Vec::new();
    for (e, k) in active {
        let spec = borrow_hand_spec(e, *k, active);
        // A named object here is a landmark: walk towards it, never up to it.
        let before = b.out.len();
        b.add(e, *k, &spec, e.target.is_some());
        acted.push((
            e,
            b.out.last().filter(|_| b.out.len() > before).map(step_name),
        ));
    }
    let mut actions: Vec<Action> = b
        .finish()
        .into_iter()
        .filter(|a| !a.needs_object())
        .collect();
    if actions.is_empty() {
        actions.push(Action::Idle { duration_s: 2.0 });
    }
    actions.truncate(MAX_ACTIONS);
    reasoning.push(format!(
        "Steps in time order: {}.",
        actions.iter().map(step_name).collect::<Vec<_>>().join(", ")
    ));
    let negated: Vec<String> = timeline
        .iter()
        .filter(|(e, _)| e.negated)
        .map(|(e, _)| e.lemma.clone())
        .collect();
    if !negated.is_empty() {
        reasoning.push(format!("Negated, so left out: {}.", negated.join(", ")));
    }
    let ignored: Vec<Ignored> = mentions
        .iter()
        .enumerate()
        .filter(|(_, m)| !m.excluded)
        .map(|(i, m)| {
            // "jumps over the chair": too tall to clear, so the person jumps in place.
            let too_tall = active
                .iter()
                .filter(|(e, _)| e.target == Some(i) && super::kind::is_jump_over(e))
                .find_map(|(e, _)| super::kind::jumped_object(e, mentions));
            let reason = match too_tall {
                Some(c) => format!(
                    "too tall to jump over: the {} is {:.2} m high and a jump clears at most {:.2} m",
                    c.display_name.to_lowercase(),
                    c.size[1],
                    super::JUMP_OVER_MAX_HEIGHT_M
                ),
                None => NOT_TOUCHED.to_string(),
            };
            Ignored {
                phrase: mention_text(t, m),
                reason,
            }
        })
        .collect();
    let plan = Plan {
        version: PLAN_VERSION,
        object: None,
        body_parts: Vec::new(),
        rewritten: rewrite(&actions),
        actions,
        reasoning: fit_reasoning(reasoning),
        planner: PlannerInfo::Builtin {
            fallback_reason: None,
        },
        interpretations: interpretations_of(t, &acted),
        ignored: cap(ignored),
    };
    plan.validate()?;
    Ok(plan)
}

/// A word of English the planner knows: a lexicon lemma or a function word.
fn is_english(w: &str) -> bool {
    is_known(w)
        || DETERMINERS.contains(&w)
        || PREPOSITIONS.contains(&w)
        || NEGATIONS.contains(&w)
        || AUXILIARIES.contains(&w)
        || matches!(
            w,
            "and"
                | "it"
                | "them"
                | "him"
                | "her"
                | "while"
                | "after"
                | "before"
                | "again"
                | "as"
                | "if"
                | "like"
                | "so"
                | "very"
                | "too"
                | "own"
                | "or"
                | "but"
        )
}

/// A step's name in the reasoning: its type, or its movement for a `move`.
fn step_name(a: &Action) -> &'static str {
    match a {
        Action::Move { movement, .. } => movement.id(),
        a => a.kind(),
    }
}

/// The plan of a description whose verb the planner does not know ("a person hurdles the box"):
/// the person goes up to the object it names, or stands still without one, and the plan says the
/// verb was not acted out. `None` when the text names no person acting (gibberish, another
/// language).
fn unknown_verb_plan(t: &Toks, mentions: &[Mention]) -> Option<Plan> {
    // At least a third English words: another language naming a "person" is not a description
    // here.
    let words: Vec<&str> = (0..t.len())
        .filter(|&i| {
            t.0.get(i)
                .is_some_and(|x| x.punct.is_none() && x.num.is_none())
        })
        .map(|i| t.w(i))
        .collect();
    let english = words.iter().filter(|w| is_english(w)).count();
    if 3 * english < words.len() {
        return None;
    }
    let subject = (0..t.len()).find(|&i| SUBJECTS.contains(&t.w(i)))?;
    let verb = (subject + 1..t.len()).find(|&i| {
        let x = t.0.get(i);
        x.is_some_and(|x| x.punct.is_none() && x.num.is_none()) && !AUXILIARIES.contains(&t.w(i))
    })?;
    // "the person does not move": a negated action is no action to stand in for.
    if NEGATIONS.contains(&t.w(verb)) {
        return None;
    }
    let word = t.0.get(verb).map_or("", |x| x.surface.as_str()).to_string();
    if word.is_empty()
        || !word
            .chars()
            .all(|c| c.is_alphabetic() || c == '-' || c == '\'')
    {
        return None;
    }
    // "does a cartwheel": the action is the noun after "does a"; "stands on one leg": a known
    // verb that has no step here.
    // "does push-ups": the action is a noun after "do".
    let done = matches!(t.wb(verb, 1), "do" | "does" | "did");
    // An activity noun read by meaning but not close enough ("does a cartwheel").
    let far = (verb..(verb + 6).min(t.len())).find_map(|k| {
        t.get(k)
            .and_then(|x| x.meant.as_ref())
            .filter(|m| m.noun && !m.close)
    });
    let (phrase, reason) = if let Some(m) = far {
        (
            m.written.clone(),
            format!(
                "an action with no step: the nearest step, {} (similarity {:.2}), is not close enough, so it is not acted out",
                m.nearest, m.similarity
            ),
        )
    } else if done && !DETERMINERS.contains(&t.w(verb)) && super::lexicon::verb(t.w(verb)).is_none()
    {
        (
            surface(t, verb - 1, verb + 1),
            "an action with no step: it is not acted out".to_string(),
        )
    } else if DETERMINERS.contains(&t.w(verb)) {
        let from = if verb > subject + 1 { verb - 1 } else { verb };
        (
            surface(t, from, (verb + 2).min(t.len())),
            "an action with no step: it is not acted out".to_string(),
        )
    } else if super::lexicon::verb(t.w(verb)).is_some() {
        (
            word.clone(),
            "a verb with no step here: it is not acted out".to_string(),
        )
    } else if let Some(m) = t.get(verb).and_then(|x| x.meant.as_ref()) {
        (
            m.written.clone(),
            format!(
                "an unknown verb: the nearest step, {} (similarity {:.2}), is not close enough, so it is not acted out",
                m.nearest, m.similarity
            ),
        )
    } else {
        (
            word.clone(),
            "an unknown verb: it is not acted out".to_string(),
        )
    };
    let ignored = vec![Ignored {
        phrase: phrase.clone(),
        reason,
    }];
    let target = mentions.iter().find(|m| !m.excluded);
    let (object, body_parts, actions, note) = match target.and_then(|m| catalogue::by_id(m.id)) {
        Some(cat) => (
            Some(cat.id.to_string()),
            class_default_parts(cat),
            vec![
                Action::Approach { duration_s: None },
                Action::Idle { duration_s: 1.5 },
            ],
            format!(
                "\"{phrase}\" is not an action the planner can act out; the person walks up to the {} and waits.",
                cat.display_name.to_lowercase()
            ),
        ),
        None => (
            None,
            Vec::new(),
            vec![Action::Idle { duration_s: 2.0 }],
            format!(
                "\"{phrase}\" is not an action the planner can act out; the person stands still."
            ),
        ),
    };
    let plan = Plan {
        version: PLAN_VERSION,
        object,
        body_parts,
        rewritten: rewrite(&actions),
        actions,
        reasoning: fit_reasoning(vec![note]),
        planner: PlannerInfo::Builtin {
            fallback_reason: None,
        },
        interpretations: Vec::new(),
        ignored,
    };
    plan.validate().ok()?;
    Some(plan)
}
