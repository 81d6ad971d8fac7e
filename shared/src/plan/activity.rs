//! Actions named by a noun after a light verb: "does a cartwheel", "takes a bow", "goes for a
//! jog", "is doing squats". The noun names the action, so the whole phrase is read as one verb:
//! the noun itself when the lexicon knows it as a verb, else the known verb nearest to it in
//! meaning (the distilled activity table, from the nouns' glosses, and the verb table, from the
//! same word's verb sense), and the plan lists what it was read as.

use std::collections::HashMap;
use std::sync::OnceLock;

use super::lexicon::{ADJ_SKIP, DETERMINERS, PREPOSITIONS, object_words};
use super::meaning::{MIN_SIMILARITY, VerbMeanings, in_verb_slot, is_stand_in};
use super::params::number_word;
use super::text::{Meant, Tok, base_form_candidates};

/// Verbs whose object names the action ("does a jig", "takes a walk", "practises yoga").
const LIGHT_VERBS: &[&str] = &[
    "do", "make", "take", "give", "perform", "practice", "practise", "play", "have", "go", "break",
    "execute", "attempt", "try", "complete", "bust",
];

/// Light verbs that name an action only through a noun phrase with a determiner or a number
/// ("takes a bow", "has a rest"): right before a verb they are something else ("having lifted
/// it", "tries lifting").
const NEED_DETERMINER: &[&str] = &["make", "take", "give", "have", "attempt", "try", "complete"];

/// Words between a light verb and its noun besides determiners, numbers and the lexicon's
/// describing words ([`ADJ_SKIP`]): "goes for a jog", "breaks into a dance", "does a couple of
/// squats", "does a sort of cartwheel".
const BETWEEN: &[&str] = &[
    "for", "into", "couple", "of", "sort", "kind", "several", "series", "set", "round", "bit",
    "lot", "good", "nice", "gentle", "happy", "funny", "silly", "deep", "proper",
];

/// Nouns the parser reads together with their light verb ("takes three steps back" is a walk of
/// three steps), left to it.
const PARSER_NOUNS: &[&str] = &["step"];

/// At most this many words between the light verb and its noun.
const MAX_BETWEEN: usize = 4;

/// The committed activity table's text: `noun<TAB>nearest known verb<TAB>similarity`, the nouns
/// of acts whose gloss the encoder finds close to a known verb.
pub const ACTIVITY_TSV: &str = include_str!("activity_meanings.tsv");

/// The activity table, parsed once: noun (hyphens removed, as the tokeniser writes it) →
/// (nearest known verb, similarity).
fn activities() -> &'static HashMap<String, (&'static str, f32)> {
    static TABLE: OnceLock<HashMap<String, (&'static str, f32)>> = OnceLock::new();
    TABLE.get_or_init(|| parse_activities(ACTIVITY_TSV))
}

/// Reads the table's text (malformed lines are skipped; a test checks there are none).
fn parse_activities(text: &'static str) -> HashMap<String, (&'static str, f32)> {
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .filter_map(|l| {
            let mut f = l.split('\t');
            let noun = f.next()?.replace('-', "");
            let verb = f.next()?;
            let similarity: f32 = f.next()?.parse().ok()?;
            f.next().is_none().then_some((noun, (verb, similarity)))
        })
        .collect()
}

/// The verb the noun `lemma` (`surface` as written) names: itself when the lexicon knows it as
/// a verb that can stand in, else the nearest known verb by meaning, with its similarity.
/// `None` for an object noun or a word neither table holds.
fn action_named_by(lemma: &str, surface: &str, meanings: &dyn VerbMeanings) -> Option<Meant> {
    if object_words().binary_search(&lemma).is_ok() || PARSER_NOUNS.contains(&lemma) {
        return None;
    }
    if super::lexicon::verb(lemma).is_some() {
        return is_stand_in(lemma).then(|| Meant {
            written: String::new(),
            nearest: lemma.to_string(),
            similarity: 1.0,
            close: true,
            exact: true,
            noun: true,
        });
    }
    let from_nouns = [lemma, surface]
        .into_iter()
        .find_map(|w| activities().get(w))
        .map(|(verb, s)| ((*verb).to_string(), *s));
    let from_verbs = meanings
        .lemma(lemma)
        .and_then(|l| meanings.nearest(&l))
        .map(|n| (n.verb, n.similarity));
    let (nearest, similarity) = match (from_nouns, from_verbs) {
        (Some(a), Some(b)) => {
            if b.1 > a.1 {
                b
            } else {
                a
            }
        }
        (a, b) => a.or(b)?,
    };
    Some(Meant {
        written: String::new(),
        close: similarity >= MIN_SIMILARITY,
        nearest,
        similarity,
        exact: false,
        noun: true,
    })
}

/// Reads every light verb followed by an activity noun as the action the noun names: a close
/// reading replaces the phrase with that verb ("does a cartwheel" → one token); a far one marks
/// the noun with its nearest verb, so that the plan can say what it was not close enough to.
pub(crate) fn read_activity_nouns(toks: &mut Vec<Tok>, meanings: &dyn VerbMeanings) {
    let mut i = 0;
    while i < toks.len() {
        let light = toks.get(i).is_some_and(|t| {
            t.punct.is_none() && light_lemma(t).is_some() && in_verb_slot(toks, i)
        });
        if !light {
            i += 1;
            continue;
        }
        let Some(head) = noun_after(toks, i) else {
            i += 1;
            continue;
        };
        let needs_determiner = toks
            .get(i)
            .is_some_and(|t| light_lemma(t).is_some_and(|l| NEED_DETERMINER.contains(&l)));
        let head_tok = toks.get(head);
        // A participle is never the noun ("has lifted"); an -ing form before another word is
        // part of a name the parser reads on ("does jumping jacks").
        let participle = head_tok.is_some_and(|t| t.surface.ends_with("ed"));
        let ing_compound = head_tok.is_some_and(|t| t.surface.ends_with("ing"))
            && toks.get(head + 1).is_some_and(|n| {
                n.punct.is_none()
                    && n.num.is_none()
                    && !PREPOSITIONS.contains(&n.w.as_str())
                    && !matches!(n.w.as_str(), "and" | "then")
            });
        if participle || (needs_determiner && head == i + 1) {
            i += 1;
            continue;
        }
        // A two-word name first ("jumping jack", "tai chi").
        let pair = toks
            .get(head + 1)
            .filter(|t| t.punct.is_none())
            .and_then(|next| {
                let (lemma, surface) = toks.get(head).map(|t| (&t.w, &t.surface))?;
                let read = action_named_by(
                    &format!("{lemma} {}", next.w),
                    &format!("{surface} {}", next.surface),
                    meanings,
                )?;
                Some((read, head + 1))
            });
        let single = || {
            let t = toks.get(head)?;
            Some((action_named_by(&t.w, &t.surface, meanings)?, head))
        };
        let Some((mut read, last)) = pair.or_else(single) else {
            i += 1;
            continue;
        };
        // The name the parser reads on stays whole in the phrase shown ("does jumping jacks").
        let shown_last = if read.exact && ing_compound {
            last + 1
        } else {
            last
        };
        read.written = toks
            .get(i..=shown_last)
            .unwrap_or_default()
            .iter()
            .map(|t| t.surface.as_str())
            .collect::<Vec<_>>()
            .join(" ");
        if read.close && read.exact {
            // The noun is a verb the parser knows: it stays, in the light verb's place, so that
            // what follows it reads as it would after that verb ("does jumping jacks").
            let ing = toks.get(i).is_some_and(|t| t.surface.ends_with("ing"));
            if let Some(t) = toks.get_mut(head) {
                t.meant = Some(read);
                t.ing |= ing;
                t.plural = false;
            }
            toks.drain(i..head);
        } else if read.close {
            let ing = toks.get(i).is_some_and(|t| t.surface.ends_with("ing"));
            let verb = Tok {
                w: read.nearest.clone(),
                surface: read.nearest.clone(),
                plural: false,
                ing,
                num: None,
                punct: None,
                meant: Some(read),
            };
            toks.splice(i..=last, [verb]);
        } else if let Some(t) = toks.get_mut(head) {
            t.meant = Some(read);
        }
        i += 1;
    }
}

/// The light verb `t` is a form of ("breaks": the lexicon lemmatises only its own words).
fn light_lemma(t: &Tok) -> Option<&'static str> {
    LIGHT_VERBS.iter().copied().find(|l| *l == t.w).or_else(|| {
        base_form_candidates(&t.surface)
            .iter()
            .find_map(|(c, _)| LIGHT_VERBS.iter().copied().find(|l| l == c))
    })
}

/// The first word after the light verb at `i` that could be its noun: past determiners,
/// numbers and a few quantifying or describing words.
fn noun_after(toks: &[Tok], i: usize) -> Option<usize> {
    let mut j = i + 1;
    let mut skipped = 0;
    while let Some(t) = toks.get(j) {
        if t.punct.is_some() {
            return None;
        }
        let w = t.w.as_str();
        let skip = t.num.is_some()
            || number_word(w).is_some()
            || DETERMINERS.contains(&w)
            || BETWEEN.contains(&w)
            || ADJ_SKIP.contains(&w);
        if !skip {
            // "goes to the box": a preposition ends the phrase; nothing there names an action.
            return (!PREPOSITIONS.contains(&w)).then_some(j);
        }
        skipped += 1;
        if skipped > MAX_BETWEEN {
            return None;
        }
        j += 1;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::meaning::DistilledVerbs;
    use crate::plan::text::tokenize;

    const VERBS: &str = "waltz\tdance\t0.771\ncartwheel\twheel\t0.444\n";

    fn read(text: &str) -> Vec<Tok> {
        let table = DistilledVerbs::parse(VERBS);
        let mut toks = tokenize(text);
        read_activity_nouns(&mut toks, &table);
        toks
    }

    fn lemmas(toks: &[Tok]) -> Vec<&str> {
        toks.iter().map(|t| t.w.as_str()).collect()
    }

    #[test]
    fn a_noun_the_lexicon_knows_as_a_verb_is_that_verb() {
        for (text, verb, written) in [
            ("a person takes a bow", "bow", "takes a bow"),
            (
                "she is doing a little dance",
                "dance",
                "doing a little dance",
            ),
            ("he goes for a walk", "walk", "goes for a walk"),
            ("someone does ten squats", "squat", "does ten squats"),
            ("she breaks into a dance", "dance", "breaks into a dance"),
        ] {
            let toks = read(text);
            let last = toks.last().unwrap();
            assert_eq!(last.w, verb, "{text}: {:?}", lemmas(&toks));
            let meant = last.meant.as_ref().unwrap();
            assert!(meant.close && meant.exact, "{text}");
            assert_eq!(meant.written, written);
        }
    }

    #[test]
    fn other_nouns_are_read_by_meaning_and_a_far_one_is_only_marked() {
        let toks = read("a person does a waltz");
        assert_eq!(lemmas(&toks), ["a", "person", "dance"]);
        let meant = toks[2].meant.as_ref().unwrap();
        assert!(meant.close && !meant.exact && (meant.similarity - 0.771).abs() < 1e-6);

        let toks = read("a person does a cartwheel");
        assert_eq!(lemmas(&toks), ["a", "person", "do", "a", "cartwheel"]);
        let meant = toks[4].meant.as_ref().unwrap();
        assert!(!meant.close);
        assert_eq!(meant.nearest, "wheel");
    }

    #[test]
    fn objects_and_unknown_words_are_left_alone() {
        for text in [
            "a person takes the box",
            "a person gives the chair a shove and walks",
            "a person does it",
            "a person practises zorbling",
        ] {
            let before = lemmas(&tokenize(text))
                .into_iter()
                .map(str::to_string)
                .collect::<Vec<_>>();
            let toks = read(text);
            assert_eq!(lemmas(&toks), before, "{text}");
        }
    }

    #[test]
    fn the_committed_table_parses_whole_and_maps_onto_known_verbs() {
        let lines = ACTIVITY_TSV
            .lines()
            .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
            .count();
        assert_eq!(activities().len(), lines, "a malformed line was skipped");
        assert!(lines > 50, "{lines} nouns");
        let targets = crate::plan::meaning::target_verbs();
        for (noun, (verb, similarity)) in activities() {
            assert!(targets.contains(verb), "{noun} -> {verb}");
            assert!(*similarity >= MIN_SIMILARITY, "{noun}: {similarity}");
        }
    }
}
