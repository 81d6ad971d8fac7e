//! Object mentions: the longest lexicon phrase at each position, with size and colour modifiers
//! deciding generic nouns, and phrase-level negation ("not the chair").

use super::lexicon::{self, DETERMINERS, Generic, MODIFIERS, PHRASES, Target};
use super::text::{self, Toks, is_negation};

use std::sync::OnceLock;

use crate::object::catalogue::CATEGORIES;

/// Finds object mentions by longest phrase match, then applies modifiers to generic nouns.
pub(crate) fn find_mentions(t: &Toks) -> Vec<Mention> {
    let mut out: Vec<Mention> = Vec::new();
    let mut i = 0;
    while i < t.len() {
        let mut best: Option<(usize, usize, Target)> = None; // (len, rank, target)
        for p in phrases_starting_with(t.w(i)) {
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

pub(crate) fn resolve_target(
    t: &Toks,
    start: usize,
    end: usize,
    target: Target,
) -> (&'static str, bool) {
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

pub(crate) fn modifier(g: Generic, w: &str) -> Option<&'static str> {
    MODIFIERS
        .iter()
        .find(|(mg, m, _)| *mg == g && *m == w)
        .map(|(_, _, id)| *id)
}

/// "not the chair", "instead of the box", "rather than the ball", "except the stool".
pub(crate) fn phrase_negated(t: &Toks, start: usize) -> bool {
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

/// A phrase of the lexicon, split into lemmas.
pub(crate) struct Phrase {
    pub words: Vec<String>,
    pub target: Target,
    /// Index into the paraphrase table (lower wins at equal length) or `usize::MAX` for catalogue.
    pub rank: usize,
}

/// Every object phrase (paraphrases and catalogue synonyms), lemmatised once.
pub(crate) fn phrases() -> &'static [Phrase] {
    static P: OnceLock<Vec<Phrase>> = OnceLock::new();
    P.get_or_init(|| {
        let mut out = Vec::new();
        let split = |s: &str| -> Vec<String> {
            text::tokenize(s)
                .into_iter()
                .filter(|t| t.punct.is_none())
                .map(|t| t.w)
                .collect()
        };
        for (i, (p, t)) in PHRASES.iter().enumerate() {
            out.push(Phrase {
                words: split(p),
                target: *t,
                rank: i,
            });
        }
        for c in CATEGORIES.iter() {
            for s in c.synonyms {
                out.push(Phrase {
                    words: split(s),
                    target: Target::Id(c.id),
                    rank: usize::MAX,
                });
            }
        }
        out.retain(|p| !p.words.is_empty());
        // Sorted by first word so that a token's candidates are one binary-searched run.
        out.sort_by(|a, b| a.words.first().cmp(&b.words.first()));
        out
    })
}

/// The phrases whose first word is `w`.
pub(crate) fn phrases_starting_with(w: &str) -> &'static [Phrase] {
    let all = phrases();
    let lo = all.partition_point(|p| p.words.first().map_or("", String::as_str) < w);
    let hi = all.partition_point(|p| p.words.first().map_or("", String::as_str) <= w);
    all.get(lo..hi).unwrap_or_default()
}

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
