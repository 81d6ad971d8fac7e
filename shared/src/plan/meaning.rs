//! Verbs the lexicon lacks, read by meaning: a sentence encoder (all-MiniLM-L6-v2) compares the
//! verb with every verb the lexicon knows, and the nearest stands in for it when it is close
//! enough. The server runs the encoder live; the page and offline use read a table distilled from
//! it at build time (`verb_meanings.tsv`: every WordNet verb with its nearest known verb).

use std::collections::HashMap;
use std::sync::OnceLock;

use super::lexicon::{AUXILIARIES, DETERMINERS, SUBJECTS, is_known};
use super::text::{Meant, Tok, base_form_candidates};

/// From this cosine similarity on, the nearest known verb stands in for an unknown one read
/// through its dictionary gloss (the table's verbs); below it the verb is not acted out, and the
/// plan says so.
pub const MIN_SIMILARITY: f32 = 0.7;

/// The same for a word the encoder sees alone, with no gloss (words outside the table, on the
/// server): a bare word is compared through its spelling as much as its meaning ("cartwheel" is
/// 0.86 from "wheel"), so only near-synonyms pass.
pub const MIN_SIMILARITY_BARE: f32 = 0.9;

/// The text the encoder embeds for a known verb (a lemma, particles after a space): "to hold".
pub fn verb_phrase(verb: &str) -> String {
    format!("to {verb}")
}

/// The text the encoder embeds for an unknown verb: its dictionary gloss when there is one
/// ("hurdle" is "to jump a hurdle"; the word itself is left out, as its spelling would pull it
/// towards look-alike verbs), else the verb itself.
pub fn query_phrase(verb: &str, gloss: Option<&str>) -> String {
    match gloss {
        Some(g) => verb_phrase(g.strip_prefix("to ").unwrap_or(g)),
        None => verb_phrase(verb),
    }
}

/// The text the encoder embeds for an activity noun ("does a handstand"): its dictionary gloss as
/// something done, "to do a gymnastic feat in which the body is supported on the hands".
pub fn activity_phrase(gloss: &str) -> String {
    format!("to do {gloss}")
}

/// Lexicon verbs that never stand in for another verb: those whose meaning comes from the words
/// around them ("get", "take") and abstract ones that would attract any verb of their domain
/// ("feel", "stay", "return").
const NOT_STAND_INS: &[&str] = &[
    "get",
    "take",
    "set",
    "go",
    "come",
    "put",
    "move",
    "do",
    "make",
    "place",
    "bring",
    "have",
    "adjust",
    "advance",
    "back",
    "celebrate",
    "cheer",
    "close",
    "collect",
    "convey",
    "deliver",
    "deposit",
    "draw",
    "examine",
    "exercise",
    "feel",
    "freeze",
    "gesture",
    "head",
    "hike",
    "keep",
    "open",
    "pause",
    "position",
    "proceed",
    "reach",
    "release",
    "relocate",
    "remain",
    "remove",
    "rest",
    "retreat",
    "return",
    "reverse",
    "settle",
    "shift",
    "stay",
    "steady",
    "stop",
    "switch",
    "transfer",
    "transport",
    "travel",
    "wait",
    "wear",
    "catch",
    "pass",
    "plant",
    "launch",
];

/// Whether the lexicon verb `lemma` may stand in for another verb or an activity noun.
pub(crate) fn is_stand_in(lemma: &str) -> bool {
    !NOT_STAND_INS.contains(&lemma)
}

/// Verbs the lexicon lacks that are never read by meaning themselves: their object names the
/// action ([`super::activity`]), and their own gloss would read "practises yoga" as carrying.
const LIGHT_UNKNOWN: &[&str] = &[
    "practice", "practise", "perform", "play", "execute", "attempt", "try", "complete", "bust",
];

/// The known verbs an unknown verb may be read as, sorted: every lexicon verb but
/// [`NOT_STAND_INS`].
pub fn target_verbs() -> Vec<&'static str> {
    let mut out: Vec<&'static str> = crate::actions::verbs()
        .map(|(lemma, _)| lemma)
        .filter(|l| !NOT_STAND_INS.contains(l))
        .collect();
    out.sort_unstable();
    out.dedup();
    out
}

/// The known verb nearest in meaning to a phrase.
#[derive(Debug, Clone, PartialEq)]
pub struct Nearest {
    /// A lemma of [`target_verbs`].
    pub verb: String,
    /// Cosine similarity of the unknown verb's [`query_phrase`] and the known verb's
    /// [`verb_phrase`].
    pub similarity: f32,
    /// Whether it is close enough to stand in ([`MIN_SIMILARITY`], or [`MIN_SIMILARITY_BARE`]
    /// for a verb seen without a gloss).
    pub close: bool,
}

/// A source of verb meanings: the distilled table, or the live encoder on the server.
pub trait VerbMeanings {
    /// The known verb nearest to `verb` (a lemma, particles after a space), if it reads `verb`.
    fn nearest(&self, verb: &str) -> Option<Nearest>;

    /// The verb lemma `surface` is a form of ("hurdles" → "hurdle"), if it is a verb this source
    /// reads: by default, one of the distilled table's (WordNet's) verbs.
    fn lemma(&self, surface: &str) -> Option<String> {
        table_lemma(distilled(), surface)
    }

    /// Whether `verb` ("hang up") is a phrasal verb this source reads: by default, one of the
    /// distilled table's.
    fn is_phrasal(&self, verb: &str) -> bool {
        distilled().entries.contains_key(verb)
    }
}

/// The lemma of `surface` among `table`'s verbs: the word itself, else its likeliest base form.
fn table_lemma(table: &DistilledVerbs, surface: &str) -> Option<String> {
    if table.entries.contains_key(surface) {
        return Some(surface.to_string());
    }
    base_form_candidates(surface)
        .into_iter()
        .map(|(c, _)| c)
        .find(|c| table.entries.contains_key(c.as_str()))
}

/// The table distilled from the encoder: verb lemma → (nearest known verb, similarity).
#[derive(Debug, Default)]
pub struct DistilledVerbs {
    entries: HashMap<&'static str, (&'static str, f32)>,
}

impl DistilledVerbs {
    /// Reads the table's text: `#` comment lines, then `verb<TAB>nearest<TAB>similarity` lines.
    /// Malformed lines are skipped (the build test checks there are none).
    pub fn parse(text: &'static str) -> Self {
        let entries = text
            .lines()
            .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
            .filter_map(|l| {
                let mut f = l.split('\t');
                let verb = f.next()?;
                let nearest = f.next()?;
                let similarity: f32 = f.next()?.parse().ok()?;
                f.next().is_none().then_some((verb, (nearest, similarity)))
            })
            .collect();
        Self { entries }
    }

    /// How many verbs the table holds.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether the table is empty.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Every entry (verb, nearest, similarity), in no particular order.
    pub fn entries(&self) -> impl Iterator<Item = (&'static str, &'static str, f32)> + '_ {
        self.entries.iter().map(|(v, (n, s))| (*v, *n, *s))
    }
}

impl VerbMeanings for DistilledVerbs {
    fn nearest(&self, verb: &str) -> Option<Nearest> {
        self.entries.get(verb).map(|(n, s)| Nearest {
            verb: (*n).to_string(),
            similarity: *s,
            close: *s >= MIN_SIMILARITY,
        })
    }

    fn lemma(&self, surface: &str) -> Option<String> {
        table_lemma(self, surface)
    }

    fn is_phrasal(&self, verb: &str) -> bool {
        self.entries.contains_key(verb)
    }
}

/// The committed table's text.
pub const DISTILLED_TSV: &str = include_str!("verb_meanings.tsv");

/// The committed table, parsed once.
pub fn distilled() -> &'static DistilledVerbs {
    static TABLE: OnceLock<DistilledVerbs> = OnceLock::new();
    TABLE.get_or_init(|| DistilledVerbs::parse(DISTILLED_TSV))
}

/// The committed table as a source of meanings, parsed only when a sentence first has a word
/// to look up (a map of 11,211 verbs), so sentences the lexicon knows whole never pay for it.
#[derive(Debug, Clone, Copy, Default)]
pub struct Distilled;

impl VerbMeanings for Distilled {
    fn nearest(&self, verb: &str) -> Option<Nearest> {
        distilled().nearest(verb)
    }

    fn lemma(&self, surface: &str) -> Option<String> {
        distilled().lemma(surface)
    }

    fn is_phrasal(&self, verb: &str) -> bool {
        distilled().is_phrasal(verb)
    }
}

/// Particles that make a phrasal verb with the word before them.
const PARTICLES: &[&str] = &[
    "up", "down", "off", "out", "over", "away", "back", "around", "about", "aside", "on", "in",
    "along", "through",
];

/// Words after which a word starts a clause's verb.
const BEFORE_VERB: &[&str] = &[
    "and", "then", "to", "or", "before", "after", "while", "finally", "next", "later", "again",
];

/// Whether the token at `i` sits where a verb would: first, after the subject, punctuation, an
/// auxiliary, an adverb in -ly or a clause word.
pub(crate) fn in_verb_slot(toks: &[Tok], i: usize) -> bool {
    let Some(prev) = i.checked_sub(1).and_then(|j| toks.get(j)) else {
        return true;
    };
    let w = prev.w.as_str();
    prev.punct.is_some()
        || SUBJECTS.contains(&w)
        || AUXILIARIES.contains(&w)
        || BEFORE_VERB.contains(&w)
        || (prev.surface.ends_with("ly") && !DETERMINERS.contains(&w))
}

/// Reads the verbs of `toks` the lexicon does not know: in each verb slot, an unknown word that
/// `meanings` knows as a verb (with a following particle, when that makes a phrasal verb it
/// knows) is marked with its nearest known verb, and stands for that verb when the two are
/// close enough (the particle then goes: "hangs up the coat" reads as "holds
/// the coat").
pub(crate) fn read_unknown_verbs(toks: &mut Vec<Tok>, meanings: &dyn VerbMeanings) {
    let mut i = 0;
    while i < toks.len() {
        let Some(tok) = toks.get(i) else { break };
        let candidate = tok.punct.is_none()
            && tok.num.is_none()
            && tok.surface.chars().count() >= 3
            && tok.surface.chars().all(|c| c.is_ascii_lowercase())
            && !is_known(&tok.w)
            && tok.meant.is_none()
            && in_verb_slot(toks, i);
        if !candidate {
            i += 1;
            continue;
        }
        let Some(lemma) = meanings
            .lemma(&tok.surface)
            .filter(|l| !LIGHT_UNKNOWN.contains(&l.as_str()))
        else {
            i += 1;
            continue;
        };
        let particle = toks
            .get(i + 1)
            .map(|t| t.w.clone())
            .filter(|p| PARTICLES.contains(&p.as_str()));
        let phrasal = particle
            .as_ref()
            .map(|p| format!("{lemma} {p}"))
            .filter(|v| meanings.is_phrasal(v));
        let (verb, words) = match &phrasal {
            Some(v) => (v.clone(), 2),
            None => (lemma, 1),
        };
        let Some(nearest) = meanings.nearest(&verb) else {
            i += 1;
            continue;
        };
        let written: Vec<&str> = toks
            .get(i..i + words)
            .unwrap_or_default()
            .iter()
            .map(|t| t.surface.as_str())
            .collect();
        let written = written.join(" ");
        let accepted = nearest.close;
        if let Some(tok) = toks.get_mut(i) {
            if accepted {
                tok.ing = tok.surface.ends_with("ing");
                tok.plural = false;
                tok.w = nearest.verb.clone();
            }
            tok.meant = Some(Meant {
                written,
                nearest: nearest.verb,
                similarity: nearest.similarity,
                close: accepted,
                exact: false,
                noun: false,
            });
        }
        if accepted && words == 2 {
            toks.remove(i + 1);
        }
        i += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::text::tokenize;

    const TABLE: &str = "zorble\tjump\t0.81\nfrobnicate\tlift\t0.65\nzorble about\tdance\t0.9\nbundle\tcarry\t0.95\n";

    fn read(text: &str) -> Vec<Tok> {
        let table = DistilledVerbs::parse(TABLE);
        let mut toks = tokenize(text);
        read_unknown_verbs(&mut toks, &table);
        toks
    }

    fn lemmas(toks: &[Tok]) -> Vec<&str> {
        toks.iter().map(|t| t.w.as_str()).collect()
    }

    #[test]
    fn a_close_verb_stands_in_in_any_form_and_says_what_it_was() {
        for (text, written) in [
            ("a person zorbles", "zorbles"),
            ("the man zorbled", "zorbled"),
            ("she is zorbling", "zorbling"),
        ] {
            let toks = read(text);
            let verb = toks.last().unwrap();
            assert_eq!(verb.w, "jump", "{text}");
            let meant = verb.meant.as_ref().unwrap();
            assert_eq!(meant.written, written);
            assert!(meant.close && (meant.similarity - 0.81).abs() < 1e-6);
        }
    }

    #[test]
    fn a_far_verb_is_marked_but_keeps_its_word() {
        let toks = read("a person frobnicates the box");
        let verb = toks.iter().find(|t| t.meant.is_some()).unwrap();
        assert_eq!(verb.w, "frobnicates");
        let meant = verb.meant.as_ref().unwrap();
        assert!(!meant.close);
        assert_eq!(meant.nearest, "lift");
    }

    #[test]
    fn a_phrasal_verb_takes_its_particle_and_nouns_are_not_verbs() {
        let toks = read("a person zorbles about and carries the bundle");
        assert_eq!(
            lemmas(&toks),
            ["a", "person", "dance", "and", "carry", "the", "bundle"]
        );
        assert_eq!(toks[2].meant.as_ref().unwrap().written, "zorbles about");
        // "bundle" after a determiner is a noun, however close its verb is.
        assert!(toks[6].meant.is_none());
    }

    #[test]
    fn the_committed_table_parses_whole_and_maps_onto_known_verbs() {
        let table = distilled();
        let lines = DISTILLED_TSV
            .lines()
            .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
            .count();
        assert_eq!(table.len(), lines, "a malformed line was skipped");
        assert!(table.len() > 5000, "{} verbs", table.len());
        let targets = target_verbs();
        for (verb, nearest, similarity) in table.entries() {
            assert!(targets.contains(&nearest), "{verb} -> {nearest}");
            assert!(
                (-1.0..=1.0001).contains(&similarity),
                "{verb}: {similarity}"
            );
        }
    }
}
