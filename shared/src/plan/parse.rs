//! Reading a tokenised description: object mentions, motion verbs, clauses in time order, and each
//! verb's parameters (direction, distance, angle, duration, repeats) and named body parts.

use super::lexicon::{
    self, ADJ_SKIP, DETERMINERS, HOMOGRAPHS, PARTICLES, PREPOSITIONS, SUBJECTS, V,
};
use super::mentions::Mention;
use super::params::{Params, PartSpec, read_params, read_parts};
use super::text::{Toks, is_negation};

/// How a clause attaches to the one before it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Link {
    Seq,
    While,
    /// Begins with "after", "once", "when", "having": it happens before the clause it attaches to.
    After,
    /// Begins with "before": it happens after the clause it attaches to.
    Before,
}

/// A clause: a token range with at least one verb (verbless ones are merged into a neighbour).
#[derive(Debug, Clone)]
pub(crate) struct Clause {
    pub start: usize,
    pub end: usize,
    pub link: Link,
    pub sentence: usize,
}

/// A verb occurrence with what the text says around it.
#[derive(Debug, Clone)]
pub(crate) struct Event {
    pub v: V,
    pub lemma: String,
    pub verb_idx: usize,
    pub span: (usize, usize),
    pub clause: usize,
    pub negated: bool,
    /// An -ing participle following another verb in its clause ("walks forward holding the box").
    pub participle: bool,
    pub particles: Vec<String>,
    /// The mention this verb acts on, and the preposition that joins them (None: direct object).
    pub target: Option<usize>,
    pub target_prep: Option<String>,
    /// The verb's object is a pronoun ("it", "them").
    pub pronoun: bool,
    pub params: Params,
    pub parts: PartSpec,
}

// ---------------------------------------------------------------------------------------------
// Verbs

/// Marks which tokens are motion verbs (a lemma in the verb table used as a verb here).
pub(crate) fn verb_flags(t: &Toks, mentions: &[Mention]) -> Vec<bool> {
    let mut in_mention = vec![false; t.len()];
    for m in mentions {
        for k in m.start..m.end {
            if let Some(f) = in_mention.get_mut(k) {
                *f = true;
            }
        }
    }
    let mut flags = vec![false; t.len()];
    for (i, flag) in flags.iter_mut().enumerate() {
        let w = t.w(i);
        let Some(v) = lexicon::verb(w) else { continue };
        let prev = t.wb(i, 1);
        let next = t.w(i + 1);
        let after_subject_or_start = i == 0
            || t.is_punct(i - 1)
            || SUBJECTS.contains(&prev)
            || matches!(
                prev,
                "and"
                    | "then"
                    | "to"
                    | "also"
                    | "first"
                    | "while"
                    | "after"
                    | "be"
                    | "do"
                    | "not"
                    | "can"
                    | "will"
                    | "would"
                    | "should"
                    | "could"
                    | "must"
                    | "may"
                    | "might"
                    | "never"
                    | "before"
                    | "again"
                    | "just"
                    | "now"
                    | "himself"
                    | "herself"
                    | "themselves"
                    | "who"
                    | "that"
                    | "by"
                    | "without"
                    | "when"
                    | "once"
            )
            || prev.ends_with("ly");
        if HOMOGRAPHS.contains(&w) && !after_subject_or_start {
            continue;
        }
        if in_mention.get(i).copied().unwrap_or(false) {
            // Homographs: "mops the floor", "vacuums", "hoovers", "seats himself".
            let single = mentions.iter().any(|m| m.start == i && m.end == i + 1);
            if !single || !after_subject_or_start {
                continue;
            }
        }
        // "gives the ball a kick / a push / a shake": the noun is the action.
        let given = matches!(prev, "a" | "an" | "another")
            && (2..=6).any(|b| t.wb(i, b) == "give")
            && matches!(
                v,
                V::Kick | V::Push | V::Pull | V::Shake | V::Throw | V::Spin | V::Touch
            );
        if !given && DETERMINERS.contains(&prev)
            || ADJ_SKIP.contains(&prev) && !matches!(prev, "first" | "next" | "final" | "last")
            || t.num(i.wrapping_sub(1)).is_some() && i > 0
            || (PREPOSITIONS.contains(&prev) && prev != "to" && prev != "up" && prev != "down")
            || matches!(prev, "one" | "two" | "three" | "four" | "five" | "six")
        {
            continue;
        }
        if w == "hand" && !matches!(next, "it" | "them" | "over" | "the" | "a" | "this") {
            continue;
        }
        if matches!(w, "close" | "near") && next == "to" {
            continue;
        }
        if v == V::Back
            && !(matches!(next, "up" | "away" | "off" | "out") || SUBJECTS.contains(&prev))
        {
            continue;
        }
        if w == "shoulder" && !after_subject_or_start {
            continue;
        }
        if w == "seat" && !(after_subject_or_start || t.get(i).is_some_and(|x| x.surface != "seat"))
        {
            continue;
        }
        if w == "head" && !matches!(next, "to" | "toward" | "over" | "back" | "forward" | "for") {
            continue;
        }
        if w == "rest" && prev == "the" {
            continue;
        }
        *flag = true;
    }
    // "goes to pick up", "turns to walk": the first verb only introduces the second.
    let introducers: Vec<usize> = (0..t.len())
        .filter(|&i| {
            flags.get(i).copied().unwrap_or(false)
                && t.w(i + 1) == "to"
                && flags.get(i + 2).copied().unwrap_or(false)
                && matches!(
                    lexicon::verb(t.w(i)),
                    Some(V::Go | V::Walk | V::Move | V::Turn)
                )
        })
        .collect();
    for i in introducers {
        if let Some(f) = flags.get_mut(i) {
            *f = false;
        }
    }
    flags
}

// ---------------------------------------------------------------------------------------------
// Clauses

/// Splits the text into clauses, each with at least one verb.
pub(crate) fn split_clauses(t: &Toks, verbs: &[bool]) -> Vec<Clause> {
    let is_verb = |i: usize| verbs.get(i).copied().unwrap_or(false);
    let mut raw: Vec<Clause> = Vec::new();
    let mut start = 0;
    let mut link = Link::Seq;
    let mut sentence = 0;
    let mut i = 0;
    let close = |raw: &mut Vec<Clause>, start: usize, end: usize, link: Link, sentence: usize| {
        if end > start {
            raw.push(Clause {
                start,
                end,
                link,
                sentence,
            });
        }
    };
    while i < t.len() {
        let w = t.w(i);
        if let Some(p) = t.get(i).and_then(|x| x.punct) {
            close(&mut raw, start, i, link, sentence);
            start = i + 1;
            link = Link::Seq;
            if matches!(p, '.' | '!' | '?' | ';') {
                sentence += 1;
            }
            i += 1;
            continue;
        }
        let next_link = match w {
            "then" | "afterward" | "afterwards" | "next" | "finally" | "subsequently" | "later"
            | "thereafter" | "eventually" | "lastly" | "but" | "until" | "till" => Some(Link::Seq),
            "and" => {
                // Only before a verb (skipping adverbs, "then", subject pronouns).
                let mut k = i + 1;
                let mut found = false;
                while k < t.len() && k <= i + 4 {
                    if is_verb(k) {
                        found = true;
                        break;
                    }
                    let x = t.w(k);
                    if !(x.ends_with("ly")
                        || matches!(
                            x,
                            "then"
                                | "he"
                                | "she"
                                | "they"
                                | "it"
                                | "also"
                                | "again"
                                | "immediately"
                                | "after"
                                | "that"
                                | "this"
                        )
                        || x == "not"
                        || x == "do"
                        || x == "be")
                    {
                        break;
                    }
                    k += 1;
                }
                found.then_some(Link::Seq)
            }
            "while" | "meanwhile" | "simultaneously" => Some(Link::While),
            "as" if is_verb(i + 1) || matches!(t.w(i + 1), "he" | "she" | "they") => {
                Some(Link::While)
            }
            "after" => match t.w(i + 1) {
                "that" | "this" | "which" | "it" | "afterward" => Some(Link::Seq),
                _ => Some(Link::After),
            },
            "once" if i == start => Some(Link::After),
            "when" | "having" => Some(Link::After),
            "before" => Some(Link::Before),
            _ => None,
        };
        if let Some(l) = next_link {
            close(&mut raw, start, i, link, sentence);
            start = i;
            // "and then": keep the stronger link of the two words.
            link = if raw.last().is_some_and(|c| c.end == i) && w == "then" && link != Link::Seq {
                link
            } else {
                l
            };
        }
        i += 1;
    }
    close(&mut raw, start, t.len(), link, sentence);

    // Merge verbless clauses into a neighbour in the same sentence.
    let has_verb = |c: &Clause| (c.start..c.end).any(is_verb);
    let mut out: Vec<Clause> = Vec::new();
    let mut pending: Option<Clause> = None;
    for c in raw {
        if has_verb(&c) {
            let mut c = c;
            if let Some(p) = pending.take() {
                if p.sentence == c.sentence {
                    c.start = p.start;
                    if p.link != Link::Seq {
                        c.link = p.link;
                    }
                } else if let Some(last) = out.last_mut().filter(|l| l.sentence == p.sentence) {
                    last.end = p.end;
                }
            }
            out.push(c);
        } else if let Some(last) = out.last_mut().filter(|l| l.sentence == c.sentence) {
            last.end = c.end;
        } else if let Some(p) = pending.as_mut().filter(|p| p.sentence == c.sentence) {
            p.end = c.end;
        } else {
            pending = Some(c);
        }
    }
    out
}

/// Clause indices in time order: "Y after X" → X, Y; "before X, Y" → Y, X.
pub(crate) fn clause_order(clauses: &[Clause]) -> Vec<usize> {
    let mut order: Vec<usize> = Vec::with_capacity(clauses.len());
    let mut sentence_start = 0;
    let mut deferred: Vec<usize> = Vec::new();
    let mut last_main: Option<usize> = None; // position in `order`
    for (k, c) in clauses.iter().enumerate() {
        let first_in_sentence =
            k == 0 || clauses.get(k - 1).is_some_and(|p| p.sentence != c.sentence);
        if first_in_sentence {
            order.append(&mut deferred);
            sentence_start = order.len();
            last_main = None;
        }
        match c.link {
            Link::After if !first_in_sentence => {
                let pos = last_main.unwrap_or(sentence_start);
                order.insert(pos, k);
                last_main = Some(pos + 1);
            }
            Link::Before if first_in_sentence => deferred.push(k),
            _ => {
                last_main = Some(order.len());
                order.push(k);
            }
        }
    }
    order.append(&mut deferred);
    order
}

// ---------------------------------------------------------------------------------------------
// Events

/// Verbs that take their object through a preposition ("sits on the chair").
pub(crate) fn posture(v: V) -> bool {
    matches!(
        v,
        V::Sit
            | V::Lie
            | V::Lean
            | V::Rest
            | V::Climb
            | V::Stand
            | V::Balance
            | V::Step
            | V::Get
            | V::Lay
            | V::Bounce
    )
}

/// Past participles not spelt in -ed that describe how a thing is held ("with the bag slung
/// over her shoulder").
const PAST_PARTICIPLES: &[&str] = &["held", "slung", "hung", "kept", "stuck"];

/// Builds the events of every clause.
pub(crate) fn find_events(
    t: &Toks,
    verbs: &[bool],
    clauses: &[Clause],
    mentions: &[Mention],
) -> Vec<Event> {
    let mut events = Vec::new();
    for (ci, c) in clauses.iter().enumerate() {
        let vs: Vec<usize> = (c.start..c.end)
            .filter(|&i| verbs.get(i).copied().unwrap_or(false))
            .collect();
        for (k, &vi) in vs.iter().enumerate() {
            let lemma = t.w(vi).to_string();
            let Some(v) = lexicon::verb(&lemma) else {
                continue;
            };
            let span_start = if k == 0 { c.start } else { vi };
            let span_end = vs.get(k + 1).copied().unwrap_or(c.end);
            let negated = verb_negated(t, vi, span_start.min(vi), verbs);
            // "walks with the box balanced on her head": a past participle right after the
            // object of "with" is a state the walk keeps, as an -ing participle is.
            let kept_state = t.get(vi).is_some_and(|x| {
                x.surface.ends_with("ed") || PAST_PARTICIPLES.contains(&x.surface.as_str())
            }) && mentions.iter().any(|m| {
                let before = if lexicon::DETERMINERS.contains(&t.wb(m.start, 1)) {
                    t.wb(m.start, 2)
                } else {
                    t.wb(m.start, 1)
                };
                m.end == vi && before == "with"
            });
            let participle = k > 0 && (t.get(vi).is_some_and(|x| x.ing) || kept_state);
            let (target, target_prep, pronoun) =
                find_target(t, v, vi, span_start, span_end, mentions);
            let particles = particles_after(
                t,
                vi,
                span_end,
                target.and_then(|m| mentions.get(m)),
                pronoun,
            );
            let params = read_params(t, vi + 1, span_end);
            let parts_end = parts_end(
                t,
                vi,
                span_end,
                target.and_then(|m| mentions.get(m)),
                mentions,
            );
            let parts = read_parts(t, span_start, parts_end, vi);
            events.push(Event {
                v,
                lemma,
                verb_idx: vi,
                span: (span_start, span_end),
                clause: ci,
                negated,
                participle,
                particles,
                target,
                target_prep,
                pronoun,
                params,
                parts,
            });
        }
    }
    events
}

/// Where the body parts of a verb stop being about its object: at "and the <other object>"
/// ("holds the box in the left hand and the toolbox in the right hand").
pub(crate) fn parts_end(
    t: &Toks,
    vi: usize,
    span_end: usize,
    target: Option<&Mention>,
    mentions: &[Mention],
) -> usize {
    let after = target.map_or(vi, |m| m.end);
    for m in mentions {
        if m.start <= after || m.start >= span_end {
            continue;
        }
        let k = if DETERMINERS.contains(&t.wb(m.start, 1)) {
            m.start.saturating_sub(1)
        } else {
            m.start
        };
        if t.wb(k, 1) == "and" {
            return k.saturating_sub(1);
        }
    }
    span_end
}

pub(crate) fn verb_negated(t: &Toks, vi: usize, floor: usize, verbs: &[bool]) -> bool {
    let mut k = vi;
    let mut steps = 0;
    while k > floor.saturating_sub(2) && k > 0 && steps < 4 {
        k -= 1;
        steps += 1;
        if verbs.get(k).copied().unwrap_or(false) || t.is_punct(k) {
            return false;
        }
        if is_negation(t, k) {
            return true;
        }
    }
    false
}

pub(crate) fn find_target(
    t: &Toks,
    v: V,
    vi: usize,
    span_start: usize,
    span_end: usize,
    mentions: &[Mention],
) -> (Option<usize>, Option<String>, bool) {
    let prep_pronoun = (PARTICLES.contains(&t.w(vi + 1))
        || matches!(
            t.w(vi + 1),
            "onto" | "upon" | "into" | "in" | "against" | "atop"
        ))
        && matches!(t.w(vi + 2), "it" | "them");
    let pronoun = matches!(t.w(vi + 1), "it" | "them") || prep_pronoun;
    // "sits on it", "stands on it": the pronoun comes through a preposition.
    let pronoun_prep = (prep_pronoun && posture(v)).then(|| t.w(vi + 1).to_string());
    for (mi, m) in mentions.iter().enumerate() {
        if m.start <= vi || m.start >= span_end || m.excluded {
            continue;
        }
        // The word joining the verb to the mention, skipping determiners and adjectives.
        let mut k = m.start;
        let mut prep: Option<String> = None;
        while k > vi + 1 {
            k -= 1;
            let w = t.w(k);
            if DETERMINERS.contains(&w)
                || ADJ_SKIP.contains(&w)
                || w.ends_with("ly")
                || PARTICLES.contains(&w) && k == vi + 1 && !posture(v)
            {
                continue;
            }
            if PREPOSITIONS.contains(&w) {
                prep = Some(w.to_string());
                // "up to", "over to", "next to", "in front of": keep the last real preposition.
                break;
            }
            if t.get(k).is_some_and(|x| x.num.is_some()) || lexicon::is_known(w) || !w.is_empty() {
                continue;
            }
        }
        let ok = match prep.as_deref() {
            None => !pronoun,
            Some("of") => true,
            Some(p) if posture(v) => matches!(
                p,
                "on" | "onto"
                    | "upon"
                    | "in"
                    | "into"
                    | "against"
                    | "at"
                    | "atop"
                    | "over"
                    | "down"
                    | "up"
            ),
            Some(p)
                if matches!(
                    v,
                    V::Approach | V::Walk | V::Go | V::Step | V::Move | V::Circle
                ) =>
            {
                matches!(p, "to" | "toward" | "up" | "over" | "around")
            }
            Some(p)
                if matches!(
                    v,
                    V::Push
                        | V::Pull
                        | V::Kick
                        | V::Touch
                        | V::Hold
                        | V::Lean
                        | V::PickUp
                        | V::Throw
                        | V::Roll
                ) =>
            {
                matches!(p, "on" | "against" | "at" | "up")
            }
            Some(p) if matches!(v, V::Take | V::Put) => matches!(p, "on" | "off") && !pronoun,
            Some(_) => false,
        };
        if ok {
            return (Some(mi), prep, pronoun);
        }
        // Only the first mention after the verb can be its object when it comes through a
        // preposition the verb does not take; later mentions are landmarks.
        if prep.is_none() {
            break;
        }
    }
    if !pronoun {
        // Passive or fronted object: "the box is lifted", "the chair, he pushes".
        if let Some((mi, _)) = mentions
            .iter()
            .enumerate()
            .rfind(|(_, m)| m.end <= vi && m.start >= span_start && !m.excluded)
            .filter(|(_, m)| {
                !PREPOSITIONS.contains(&t.wb(m.start, 1))
                    && !PREPOSITIONS.contains(&t.wb(m.start, 2))
            })
        {
            return (Some(mi), None, false);
        }
    }
    (None, pronoun_prep, pronoun)
}

pub(crate) fn particles_after(
    t: &Toks,
    vi: usize,
    span_end: usize,
    target: Option<&Mention>,
    pronoun: bool,
) -> Vec<String> {
    let mut out = Vec::new();
    let mut push = |k: usize| {
        let w = t.w(k);
        if PARTICLES.contains(&w) && k < span_end {
            out.push(w.to_string());
        }
    };
    push(vi + 1);
    if pronoun {
        push(vi + 2);
        push(vi + 3);
    }
    if let Some(m) = target {
        push(m.end);
    }
    out
}
