//! Reading a tokenised description: object mentions, motion verbs, clauses in time order, and each
//! verb's parameters (direction, distance, angle, duration, repeats) and named body parts.

use super::lexicon::{self, Generic, MODIFIERS, Target, V};
use super::text::Tok;
use super::types::{Direction, Side};

pub(crate) const DETERMINERS: &[&str] = &[
    "the", "a", "an", "this", "that", "these", "those", "his", "her", "their", "its", "my", "your",
    "our", "some", "another", "each", "every", "any", "which", "whose",
];
const POSSESSIVES: &[&str] = &["his", "her", "their", "its", "my", "your", "our", "person"];
const PREPOSITIONS: &[&str] = &[
    "on", "onto", "upon", "in", "into", "at", "of", "for", "with", "from", "by", "to", "toward",
    "next", "near", "beside", "under", "beneath", "behind", "over", "across", "around", "past",
    "off", "inside", "atop", "through", "along", "front", "between", "against", "away", "up",
    "down", "using",
];
const NEGATIONS: &[&str] = &[
    "not", "never", "without", "no", "instead", "rather", "except", "nor",
];
/// Words that name the person acting (also lemmas the lemmatiser must keep).
pub(super) const SUBJECTS: &[&str] = &[
    "person",
    "man",
    "woman",
    "someone",
    "somebody",
    "he",
    "she",
    "they",
    "i",
    "we",
    "you",
    "guy",
    "girl",
    "boy",
    "lady",
    "child",
    "kid",
    "human",
    "individual",
    "figure",
    "player",
    "athlete",
    "worker",
    "student",
    "adult",
    "character",
    "people",
];
const ADJ_SKIP: &[&str] = &[
    "small", "big", "large", "quick", "short", "long", "little", "tiny", "slow", "few", "brief",
    "single", "full", "half", "quarter", "first", "next", "final", "last", "heavy", "light",
    "other", "same", "more", "further",
];
const BODY_NOUNS: &[&str] = &[
    "hand", "arm", "palm", "fist", "finger", "foot", "leg", "toe", "heel", "shoulder", "knee",
    "side", "one", "elbow", "shin",
];
/// Verbs that are more often nouns or adjectives: only verbs right after a subject, a
/// conjunction, an auxiliary or an adverb.
const HOMOGRAPHS: &[&str] = &[
    "strap", "wheel", "shoulder", "back", "head", "seat", "rest", "set", "hang", "type", "pitch",
    "boot", "trap", "stamp", "wave", "draw", "position", "return", "circle", "pace", "trail",
    "tip", "lower", "release", "press", "tap", "pat", "close", "open", "switch", "shift", "stop",
    "pass", "mop", "vacuum", "hoover", "clean", "dribble", "shoot", "launch", "reach", "near",
    "hit", "punch", "fold", "steady", "head", "sling", "don", "settle", "trail", "march", "run",
    "hand", "stretch",
];
const PARTICLES: &[&str] = &[
    "up", "down", "over", "around", "on", "off", "back", "away", "out", "aside", "round",
];

/// An object mention in the text.
#[derive(Debug, Clone)]
pub(crate) struct Mention {
    pub start: usize,
    pub end: usize,
    pub target: Target,
    /// The category chosen from the phrase and its modifiers.
    pub id: &'static str,
    /// A modifier decided the category (so verb context must not change it).
    pub decided: bool,
    /// The phrase as written (lemmas), for the reasoning.
    pub phrase: String,
    /// Negated at the phrase level ("not the chair", "instead of the box").
    pub excluded: bool,
}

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

/// Which hands a span names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum HandSpec {
    Left,
    Right,
    Both,
    /// "one hand", "with his hand": a single hand, side unsaid.
    One,
}

/// Body parts named in a span of text.
#[derive(Debug, Clone, Default)]
pub(crate) struct PartSpec {
    pub hands: Option<HandSpec>,
    /// Hands ruled out ("without using the left hand"): [left, right].
    pub hands_excluded: [bool; 2],
    pub feet: Option<HandSpec>,
    pub shoulder: Option<Side>,
    /// The object goes on the head ("on his head").
    pub head: bool,
    /// The object goes on / touches the back ("on her back", "with his back").
    pub back: bool,
    /// Above the head ("overhead", "above his head").
    pub overhead: bool,
    pub pelvis: bool,
    /// A bare side word for the verb's default limb ("kicks with his left").
    pub bare_side: Option<Side>,
}

/// Numbers and directions found after a verb.
#[derive(Debug, Clone, Default)]
pub(crate) struct Params {
    pub direction: Option<Direction>,
    pub distance_m: Option<f32>,
    pub steps: Option<u32>,
    pub angle_deg: Option<f32>,
    pub clockwise: Option<bool>,
    pub duration_s: Option<f32>,
    pub repeat: Option<u32>,
    pub radius_m: Option<f32>,
    pub around: bool,
    pub circle: bool,
    pub upside_down: bool,
    /// "from the left hand to the right hand": (from, to).
    pub from_side: Option<Side>,
    pub to_side: Option<Side>,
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

/// Token access that never panics.
pub(crate) struct Toks<'a>(pub &'a [Tok]);

impl Toks<'_> {
    pub fn w(&self, i: usize) -> &str {
        self.0.get(i).map_or("", |t| t.w.as_str())
    }
    pub fn wb(&self, i: usize, back: usize) -> &str {
        i.checked_sub(back).map_or("", |j| self.w(j))
    }
    pub fn get(&self, i: usize) -> Option<&Tok> {
        self.0.get(i)
    }
    pub fn len(&self) -> usize {
        self.0.len()
    }
    pub fn is_punct(&self, i: usize) -> bool {
        self.0.get(i).is_some_and(|t| t.punct.is_some())
    }
    pub fn num(&self, i: usize) -> Option<f32> {
        self.0.get(i).and_then(|t| t.num)
    }
}

// ---------------------------------------------------------------------------------------------
// Mentions

/// Finds object mentions by longest phrase match, then applies modifiers to generic nouns.
pub(crate) fn find_mentions(t: &Toks) -> Vec<Mention> {
    let mut out: Vec<Mention> = Vec::new();
    let mut i = 0;
    while i < t.len() {
        let mut best: Option<(usize, usize, Target)> = None; // (len, rank, target)
        for p in lexicon::phrases_starting_with(t.w(i)) {
            let n = p.words.len();
            if n == 0 || i + n > t.len() {
                continue;
            }
            let matches = p.words.iter().enumerate().all(|(k, w)| t.w(i + k) == w);
            if !matches {
                continue;
            }
            let better = match best {
                None => true,
                Some((bn, br, _)) => n > bn || (n == bn && p.rank < br),
            };
            if better {
                best = Some((n, p.rank, p.target));
            }
        }
        if let Some((n, _, target)) = best {
            // "can" alone is a verb, never a mention; "trash can" is matched as a phrase above.
            let phrase: Vec<&str> = (i..i + n).map(|k| t.w(k)).collect();
            let (id, decided) = resolve_target(t, i, i + n, target);
            // "takes a seat on the chair": "a seat" is the sitting, not a stool.
            let idiom = phrase == ["seat"]
                && t.wb(i, 1) == "a"
                && matches!(t.wb(i, 2), "take" | "have" | "find" | "get");
            if idiom {
                i += n;
                continue;
            }
            let excluded = phrase_negated(t, i);
            out.push(Mention {
                start: i,
                end: i + n,
                target,
                id,
                decided,
                phrase: phrase.join(" "),
                excluded,
            });
            i += n;
        } else {
            i += 1;
        }
    }
    out
}

fn resolve_target(t: &Toks, start: usize, end: usize, target: Target) -> (&'static str, bool) {
    match target {
        Target::Id(id) | Target::Near(id) => (id, true),
        Target::Generic(g) => {
            // Look back over adjectives, nearest first, and at "of <adj> size" after the noun.
            let mut k = start;
            let mut steps = 0;
            while k > 0 && steps < 4 {
                k -= 1;
                steps += 1;
                let w = t.w(k);
                if t.is_punct(k) || DETERMINERS.contains(&w) || lexicon::verb(w).is_some() {
                    break;
                }
                if let Some(id) = modifier(g, w) {
                    let very = matches!(t.wb(k, 1), "very" | "really" | "super" | "extra");
                    if g == Generic::Box && id == "boxsmall" && very {
                        return ("boxtiny", true);
                    }
                    return (id, true);
                }
            }
            if t.w(end) == "of" {
                for k in end + 1..(end + 4).min(t.len()) {
                    if let Some(id) = modifier(g, t.w(k)) {
                        return (id, true);
                    }
                }
            }
            if g == Generic::Bin && t.w(start) == "can" {
                return ("trashcan", false);
            }
            (lexicon::generic_default(g), false)
        }
    }
}

fn modifier(g: Generic, w: &str) -> Option<&'static str> {
    MODIFIERS
        .iter()
        .find(|(mg, m, _)| *mg == g && *m == w)
        .map(|(_, _, id)| *id)
}

/// "not the chair", "instead of the box", "rather than the ball", "except the stool".
fn phrase_negated(t: &Toks, start: usize) -> bool {
    let mut k = start;
    let mut steps = 0;
    while k > 0 && steps < 5 {
        k -= 1;
        steps += 1;
        let w = t.w(k);
        if lexicon::verb(w).is_some() || t.is_punct(k) && steps > 1 {
            return false;
        }
        if matches!(w, "not" | "except" | "nor")
            || (matches!(w, "instead" | "rather") && is_negation(t, k))
        {
            return true;
        }
    }
    false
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
fn posture(v: V) -> bool {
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
            let participle = k > 0 && t.get(vi).is_some_and(|x| x.ing);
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
fn parts_end(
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

fn verb_negated(t: &Toks, vi: usize, floor: usize, verbs: &[bool]) -> bool {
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

/// A negation word at `k`; "instead" and "rather" only as "instead of" / "rather than".
pub(crate) fn is_negation(t: &Toks, k: usize) -> bool {
    match t.w(k) {
        "instead" => t.w(k + 1) == "of",
        "rather" => t.w(k + 1) == "than",
        w => NEGATIONS.contains(&w),
    }
}

fn find_target(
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

fn particles_after(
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

// ---------------------------------------------------------------------------------------------
// Numbers and parameters

const NUMBER_WORDS: &[(&str, f32)] = &[
    ("zero", 0.0),
    ("one", 1.0),
    ("two", 2.0),
    ("three", 3.0),
    ("four", 4.0),
    ("five", 5.0),
    ("six", 6.0),
    ("seven", 7.0),
    ("eight", 8.0),
    ("nine", 9.0),
    ("ten", 10.0),
    ("eleven", 11.0),
    ("twelve", 12.0),
    ("thirteen", 13.0),
    ("fourteen", 14.0),
    ("fifteen", 15.0),
    ("sixteen", 16.0),
    ("seventeen", 17.0),
    ("eighteen", 18.0),
    ("nineteen", 19.0),
    ("twenty", 20.0),
    ("thirty", 30.0),
    ("forty", 40.0),
    ("fifty", 50.0),
    ("sixty", 60.0),
    ("seventy", 70.0),
    ("eighty", 80.0),
    ("ninety", 90.0),
    ("hundred", 100.0),
    ("dozen", 12.0),
    ("couple", 2.0),
    ("few", 3.0),
    ("several", 3.0),
    ("single", 1.0),
];

fn number_word(w: &str) -> Option<f32> {
    NUMBER_WORDS.iter().find(|(n, _)| *n == w).map(|(_, v)| *v)
}

/// A number starting at `i`: digits, words ("twenty five", "one and a half", "half a", "a couple
/// of", "a"), returning the value and the index after it.
pub(crate) fn number_at(t: &Toks, i: usize) -> Option<(f32, usize)> {
    let w = t.w(i);
    let (mut v, mut j) = if let Some(n) = t.num(i) {
        (n, i + 1)
    } else if w == "half" {
        let j = if matches!(t.w(i + 1), "a" | "an") {
            i + 2
        } else {
            i + 1
        };
        return Some((0.5, j));
    } else if w == "quarter" {
        let j = if t.w(i + 1) == "of" && matches!(t.w(i + 2), "a" | "an") {
            i + 3
        } else {
            i + 1
        };
        return Some((0.25, j));
    } else if matches!(w, "a" | "an") {
        match t.w(i + 1) {
            "couple" | "few" | "dozen" => {
                let v = number_word(t.w(i + 1)).unwrap_or(1.0);
                let j = if t.w(i + 2) == "of" { i + 3 } else { i + 2 };
                return Some((v, j));
            }
            "half" => return Some((0.5, i + 2)),
            "quarter" => {
                let j = if t.w(i + 2) == "of" && matches!(t.w(i + 3), "a" | "an") {
                    i + 4
                } else {
                    i + 2
                };
                return Some((0.25, j));
            }
            _ => (1.0, i + 1),
        }
    } else if let Some(n) = number_word(w) {
        let mut v = n;
        let mut j = i + 1;
        if (20.0..100.0).contains(&n)
            && let Some(u) = number_word(t.w(j)).filter(|u| *u < 10.0)
        {
            v += u;
            j += 1;
        }
        if t.w(j) == "hundred" {
            v *= 100.0;
            j += 1;
        }
        if t.w(j) == "of" && matches!(w, "couple" | "few" | "several" | "dozen") {
            j += 1;
        }
        (v, j)
    } else {
        return None;
    };
    // "one and a half", "2 and a half".
    if t.w(j) == "and" && matches!(t.w(j + 1), "a" | "an") && t.w(j + 2) == "half" {
        v += 0.5;
        j += 3;
    }
    Some((v, j))
}

/// Reads directions, distances, steps, angles, durations and repeats in `[from, to)`.
pub(crate) fn read_params(t: &Toks, from: usize, to: usize) -> Params {
    let mut p = Params::default();
    let mut i = from;
    while i < to {
        let w = t.w(i);
        if let Some((v, mut j)) = number_at(t, i) {
            // Skip one adjective: "three small steps", "two full circles".
            if ADJ_SKIP.contains(&t.w(j)) || t.w(j).ends_with("ly") {
                j += 1;
            }
            let unit = t.w(j);
            let unit_plural = t.get(j).is_some_and(|x| x.plural);
            let mut used = true;
            match unit {
                "metre" => p.distance_m = Some(v),
                "centimetre" => p.distance_m = Some(v / 100.0),
                "foot" if unit_plural || v == 1.0 => p.distance_m = Some(v * 0.3048),
                "yard" => p.distance_m = Some(v * 0.9144),
                "kilometre" => p.distance_m = Some(v * 1000.0),
                "step" | "pace" | "stride" => p.steps = Some(round_count(v)),
                "degree" => p.angle_deg = Some(v),
                "second" => p.duration_s = Some(v),
                "minute" => p.duration_s = Some(v * 60.0),
                "time" => p.repeat = Some(round_count(v)),
                "lap" | "circle" | "round" | "loop" => {
                    p.circle = true;
                    p.repeat = Some(round_count(v));
                }
                "turn" | "rotation" | "revolution" => {
                    p.angle_deg = Some(v * 360.0);
                }
                _ => used = false,
            }
            if used {
                // "a metre and a half".
                if t.w(j + 1) == "and" && matches!(t.w(j + 2), "a" | "an") && t.w(j + 3) == "half" {
                    if let Some(d) = p.distance_m.as_mut().filter(|_| unit == "metre") {
                        *d += 0.5;
                    }
                    j += 3;
                }
                if matches!(t.w(j + 1), "radius" | "wide")
                    || t.wb(i, 1) == "radius"
                    || t.wb(i, 2) == "radius"
                {
                    p.radius_m = p.distance_m.take();
                } else if t.w(j + 1) == "diameter"
                    || t.wb(i, 2) == "diameter"
                    || t.wb(i, 1) == "diameter"
                {
                    p.radius_m = p.distance_m.take().map(|d| d / 2.0);
                }
                i = j + 1;
                continue;
            }
        }
        match w {
            "forward" | "straight" => p.direction = Some(Direction::Forward),
            "backward" => p.direction = Some(Direction::Backward),
            "back"
                if !POSSESSIVES.contains(&t.wb(i, 1))
                    && t.wb(i, 1) != "the"
                    && t.w(i + 1) != "of" =>
            {
                p.direction = Some(Direction::Backward)
            }
            "sideways" => p.direction = Some(Direction::Right),
            "left" | "right" => {
                let side = if w == "left" { Side::Left } else { Side::Right };
                if let Some(s) = direction_side(t, i) {
                    p.direction = Some(if s == Side::Left {
                        Direction::Left
                    } else {
                        Direction::Right
                    });
                    if t.wb(i, 1) == "from" || t.wb(i, 2) == "from" {
                        p.from_side = Some(side);
                    } else if matches!(t.wb(i, 1), "to" | "into")
                        || matches!(t.wb(i, 2), "to" | "into")
                    {
                        p.to_side = Some(side);
                    }
                } else if BODY_NOUNS.contains(&t.w(i + 1)) && t.w(i + 1) != "side" {
                    if t.wb(i, 1) == "from" || t.wb(i, 2) == "from" {
                        p.from_side = Some(side);
                    } else if matches!(t.wb(i, 1), "to" | "into")
                        || matches!(t.wb(i, 2), "to" | "into")
                    {
                        p.to_side = Some(side);
                    }
                }
            }
            "clockwise" => p.clockwise = Some(true),
            "anticlockwise" => p.clockwise = Some(false),
            "around" | "round" => p.around = true,
            "circle" | "loop" => p.circle = true,
            "twice" => p.repeat = Some(2),
            "thrice" => p.repeat = Some(3),
            "once" if i > from => p.repeat = Some(1),
            "repeatedly" => p.repeat = Some(3),
            "upside" => p.upside_down = true,
            "half" if matches!(t.w(i + 1), "turn" | "circle" | "rotation") => {
                p.angle_deg = Some(180.0)
            }
            "quarter" if matches!(t.w(i + 1), "turn" | "circle" | "rotation") => {
                p.angle_deg = Some(90.0)
            }
            "full" | "complete" | "whole"
                if matches!(t.w(i + 1), "turn" | "circle" | "rotation" | "spin") =>
            {
                p.angle_deg = Some(360.0)
            }
            "angle" if t.wb(i, 1) == "right" => p.angle_deg = Some(90.0),
            "moment" | "while" if t.wb(i, 2) == "for" => {
                p.duration_s = Some(if w == "moment" { 1.0 } else { 3.0 })
            }
            "briefly" => p.duration_s = Some(1.0),
            _ => {}
        }
        i += 1;
    }
    p
}

fn round_count(v: f32) -> u32 {
    let r = libm::roundf(v);
    if r.is_finite() && r >= 1.0 {
        if r > 200.0 { 200 } else { r as u32 }
    } else {
        1
    }
}

/// Whether the side word at `i` is a direction ("to the left", "turns right") rather than a
/// body side ("the left hand", "with his left"). Returns the side when it is a direction.
fn direction_side(t: &Toks, i: usize) -> Option<Side> {
    let w = t.w(i);
    let side = if w == "left" { Side::Left } else { Side::Right };
    let next = t.w(i + 1);
    if BODY_NOUNS.contains(&next) && next != "side" {
        return None;
    }
    let prev = t.wb(i, 1);
    let prev2 = t.wb(i, 2);
    if matches!(prev, "and" | "or") && BODY_NOUNS.contains(&t.w(i + 1)) {
        return None;
    }
    if POSSESSIVES.contains(&prev) || prev == "the" {
        // "to the left", "to his left", "on her right": direction; "with his left": side.
        return if matches!(prev2, "to" | "toward" | "on" | "the" | "towards" | "its") {
            Some(side)
        } else {
            None
        };
    }
    if matches!(prev, "with" | "using" | "from") {
        return None;
    }
    // "left and right hands": a side list.
    if matches!(next, "and" | "or") && BODY_NOUNS.contains(&t.w(i + 3)) {
        return None;
    }
    Some(side)
}

// ---------------------------------------------------------------------------------------------
// Body parts

fn side_of(w: &str) -> Option<Side> {
    match w {
        "left" => Some(Side::Left),
        "right" => Some(Side::Right),
        _ => None,
    }
}

/// Which limb(s) the words before a body noun at `i` name: a side, both, one, or nothing said.
fn limb_spec(t: &Toks, i: usize) -> Option<HandSpec> {
    // Plural hands or feet are both of them; plural toes or fingers are one limb's.
    let plural = t.get(i).is_some_and(|x| x.plural)
        && matches!(t.w(i), "hand" | "arm" | "foot" | "leg" | "palm" | "fist");
    let mut sides = [false; 2];
    let mut both = false;
    let mut one = false;
    for back in 1..=4 {
        let w = t.wb(i, back);
        match w {
            "left" => sides[0] = true,
            "right" => sides[1] = true,
            "both" | "two" | "each" => both = true,
            "one" | "single" | "a" | "an" => one = true,
            "and" | "or" | "his" | "her" | "their" | "the" | "of" | "own" | "my" | "your" => {}
            _ => break,
        }
    }
    if both || (sides[0] && sides[1]) {
        Some(HandSpec::Both)
    } else if sides[0] {
        Some(HandSpec::Left)
    } else if sides[1] {
        Some(HandSpec::Right)
    } else if plural {
        Some(HandSpec::Both)
    } else if one {
        Some(HandSpec::One)
    } else {
        None
    }
}

/// Reads the body parts named in `[from, to)`; `vi` is the verb.
pub(crate) fn read_parts(t: &Toks, from: usize, to: usize, vi: usize) -> PartSpec {
    let mut s = PartSpec::default();
    let mut neg = false;
    for i in from..to {
        let w = t.w(i);
        if is_negation(t, i) {
            neg = true;
            continue;
        }
        if w == "but" || w == "only" || t.is_punct(i) {
            neg = false;
            continue;
        }
        let prep = |back: usize| -> &str {
            // The preposition before "<possessive> <side>? noun".
            let mut k = i;
            let mut n = 0;
            while k > 0 && n < back {
                k -= 1;
                n += 1;
                let x = t.w(k);
                if POSSESSIVES.contains(&x) || matches!(x, "the" | "left" | "right" | "own") {
                    continue;
                }
                return t.w(k);
            }
            ""
        };
        match w {
            "hand" | "arm" | "palm" | "fist" | "finger" | "fingertip" | "thumb" if i != vi => {
                let plural_limb = t.get(i).is_some_and(|x| x.plural) && matches!(w, "hand" | "arm");
                let spec = limb_spec(t, i).unwrap_or(if plural_limb {
                    HandSpec::Both
                } else {
                    HandSpec::One
                });
                // "from the left hand to the right hand" is a hand-over, not the first contact.
                let p = prep(3);
                if matches!(p, "from" | "to" | "into") && i > vi {
                    continue;
                }
                if neg {
                    match spec {
                        HandSpec::Left => s.hands_excluded[0] = true,
                        HandSpec::Right => s.hands_excluded[1] = true,
                        HandSpec::Both | HandSpec::One => s.hands_excluded = [true, true],
                    }
                } else {
                    s.hands = Some(merge(s.hands, spec));
                }
            }
            "handed" => {
                let spec = match t.wb(i, 1) {
                    "one" | "single" => Some(HandSpec::One),
                    "two" | "both" | "double" => Some(HandSpec::Both),
                    "left" => Some(HandSpec::Left),
                    "right" => Some(HandSpec::Right),
                    _ => None,
                };
                if let Some(spec) = spec.filter(|_| !neg) {
                    s.hands = Some(merge(s.hands, spec));
                }
            }
            "foot" | "leg" | "toe" | "heel" | "shin" | "sole" | "instep" => {
                if t.num(i.wrapping_sub(1)).is_some() && i > 0
                    || number_word(t.wb(i, 1)).is_some_and(|v| v > 1.0)
                        && w == "foot"
                        && !t.wb(i, 1).eq("two")
                {
                    continue; // a length in feet
                }
                let spec = limb_spec(t, i).unwrap_or(HandSpec::One);
                if !neg {
                    s.feet = Some(merge(s.feet, spec));
                }
            }
            "shoulder" if !neg && i != vi => {
                s.shoulder = Some(side_of(t.wb(i, 1)).unwrap_or(Side::Right));
            }
            "head" => {
                let p = prep(3);
                if !neg && i != vi {
                    if matches!(p, "above" | "over") || p == "overhead" {
                        s.overhead = true;
                    } else if matches!(p, "on" | "onto" | "upon" | "with" | "atop") {
                        s.head = true;
                    }
                }
            }
            "overhead" if !neg => s.overhead = true,
            "back" => {
                let prev = t.wb(i, 1);
                if !neg && (POSSESSIVES.contains(&prev) || prev == "own") && t.w(i + 1) != "of" {
                    s.back = true;
                }
            }
            "hip" | "bottom" | "butt" | "bum" | "buttock" | "pelvis" | "backside"
                if !neg && POSSESSIVES.contains(&t.wb(i, 1)) =>
            {
                s.pelvis = true;
            }
            "left" | "right" => {
                // "with his left", "using her right": a bare side.
                let prev = t.wb(i, 1);
                let next = t.w(i + 1);
                let bare = (POSSESSIVES.contains(&prev) || prev == "the")
                    && matches!(t.wb(i, 2), "with" | "using" | "of")
                    && !BODY_NOUNS.contains(&next)
                    || matches!(prev, "with" | "using") && !BODY_NOUNS.contains(&next);
                if let Some(side) = side_of(w).filter(|_| bare) {
                    if neg {
                        s.hands_excluded[if side == Side::Left { 0 } else { 1 }] = true;
                    } else {
                        s.bare_side = Some(side);
                    }
                }
            }
            _ => {}
        }
    }
    s
}

fn merge(old: Option<HandSpec>, new: HandSpec) -> HandSpec {
    match (old, new) {
        (None, n) => n,
        (Some(HandSpec::One), n) => n,
        (Some(o), HandSpec::One) => o,
        (Some(HandSpec::Left), HandSpec::Right) | (Some(HandSpec::Right), HandSpec::Left) => {
            HandSpec::Both
        }
        (Some(HandSpec::Both), _) => HandSpec::Both,
        (Some(_), n) => n,
    }
}
