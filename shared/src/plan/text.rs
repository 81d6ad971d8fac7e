//! Tokenising and normalising the input text for the built-in planner.
//!
//! Lower-cases, splits on punctuation and hyphens, maps British/American spellings and unit
//! abbreviations to one form, and reduces inflected words (plurals, -s/-ed/-ing verb forms,
//! common irregular forms) to a lemma the lexicon knows.

use super::lexicon::{self, NEGATIONS};

/// One token of the normalised text.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Tok {
    /// The lemma (lower case, singular, verb base form), or the punctuation character.
    pub w: String,
    /// The lower-case surface form after spelling normalisation, before lemmatising.
    pub surface: String,
    /// The surface was a plural noun form (`hands`, `feet`, `boxes`).
    pub plural: bool,
    /// The surface was an -ing form (`holding`).
    pub ing: bool,
    /// A number written in digits (`2`, `1.5`).
    pub num: Option<f32>,
    /// A punctuation mark that separates clauses or sentences: one of `, ; : . ! ?`.
    pub punct: Option<char>,
    /// A verb the lexicon lacks, read by meaning (`plan::meaning`).
    pub meant: Option<Meant>,
}

/// An unknown verb and the known verb nearest to it in meaning.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Meant {
    /// The words as written ("hurdles", "hangs up").
    pub written: String,
    /// The nearest known verb; the token's lemma when `close`.
    pub nearest: String,
    pub similarity: f32,
    /// Close enough to stand in.
    pub close: bool,
    /// Read through the lexicon, not by meaning ("takes a bow" is bow): no similarity to show.
    pub exact: bool,
    /// An activity noun after a light verb ("does a cartwheel"), not a verb.
    pub noun: bool,
}

impl Tok {
    fn word(surface: String) -> Tok {
        let (w, plural, ing) = lemma(&surface);
        Tok {
            w,
            surface,
            plural,
            ing,
            num: None,
            punct: None,
            meant: None,
        }
    }
}

/// Spelling variants and abbreviations mapped to the one form the lexicon uses.
const SPELLING: &[(&str, &str)] = &[
    ("metres", "metre"),
    ("meters", "metre"),
    ("meter", "metre"),
    ("m", "metre"),
    ("mtr", "metre"),
    ("mtrs", "metre"),
    ("centimetres", "centimetre"),
    ("centimeters", "centimetre"),
    ("centimeter", "centimetre"),
    ("cm", "centimetre"),
    ("ft", "foot"),
    ("yards", "yard"),
    ("yd", "yard"),
    ("kilometre", "kilometre"),
    ("degrees", "degree"),
    ("deg", "degree"),
    ("secs", "second"),
    ("sec", "second"),
    ("s", "second"),
    ("seconds", "second"),
    ("mins", "minute"),
    ("min", "minute"),
    ("minutes", "minute"),
    ("counterclockwise", "anticlockwise"),
    ("counterclockwisely", "anticlockwise"),
    ("forwards", "forward"),
    ("backwards", "backward"),
    ("towards", "toward"),
    ("afterwards", "afterward"),
    ("leftwards", "left"),
    ("leftward", "left"),
    ("rightwards", "right"),
    ("rightward", "right"),
    ("upwards", "up"),
    ("downwards", "down"),
    ("sidewards", "sideways"),
    ("sideward", "sideways"),
    ("colour", "color"),
    ("coloured", "colored"),
    ("grey", "gray"),
    ("centre", "center"),
    ("whilst", "while"),
    ("amongst", "among"),
    ("onward", "forward"),
    ("onwards", "forward"),
    ("ahead", "forward"),
    ("tv", "tv"),
    ("telly", "tv"),
    ("hoovering", "hoover"),
    ("anti", "anti"),
];

/// Irregular inflections: surface → (lemma, plural).
const IRREGULAR: &[(&str, &str, bool)] = &[
    ("sat", "sit", false),
    ("seated", "seat", false),
    ("held", "hold", false),
    ("took", "take", false),
    ("taken", "take", false),
    ("threw", "throw", false),
    ("thrown", "throw", false),
    ("brought", "bring", false),
    ("caught", "catch", false),
    ("lies", "lie", false),
    ("lying", "lie", false),
    ("lain", "lie", false),
    ("laid", "lay", false),
    ("stood", "stand", false),
    ("rose", "rise", false),
    ("risen", "rise", false),
    ("went", "go", false),
    ("gone", "go", false),
    ("goes", "go", false),
    ("got", "get", false),
    ("gotten", "get", false),
    ("gave", "give", false),
    ("given", "give", false),
    ("kept", "keep", false),
    ("spun", "spin", false),
    ("swung", "swing", false),
    ("ran", "run", false),
    ("shook", "shake", false),
    ("shaken", "shake", false),
    ("wore", "wear", false),
    ("worn", "wear", false),
    ("drew", "draw", false),
    ("drawn", "draw", false),
    ("flung", "fling", false),
    ("hung", "hang", false),
    ("slid", "slide", false),
    ("bent", "bend", false),
    ("leant", "lean", false),
    ("hit", "hit", false),
    ("put", "put", false),
    ("set", "set", false),
    ("feet", "foot", true),
    ("men", "man", true),
    ("women", "woman", true),
    ("people", "person", true),
    ("children", "child", true),
    ("clothes", "clothes", false),
    ("does", "do", false),
    ("did", "do", false),
    ("done", "do", false),
    ("was", "be", false),
    ("were", "be", false),
    ("is", "be", false),
    ("are", "be", false),
    ("been", "be", false),
    ("being", "be", false),
    ("has", "have", false),
    ("had", "have", false),
    ("having", "having", false),
    ("left", "left", false),
    ("this", "this", false),
    ("his", "his", false),
    ("its", "its", false),
    ("as", "as", false),
    ("us", "us", false),
    ("yes", "yes", false),
    ("bus", "bus", false),
    ("once", "once", false),
    ("press", "press", false),
    ("across", "across", false),
    ("always", "always", false),
    ("sideways", "sideways", false),
    ("anticlockwise", "anticlockwise", false),
    ("glasses", "glasses", true),
    ("dumbbells", "dumbbell", true),
];

/// Reduces a lower-case word to a lemma: (lemma, was plural, was -ing).
pub(crate) fn lemma(word: &str) -> (String, bool, bool) {
    if let Some((_, l, p)) = IRREGULAR.iter().find(|(s, _, _)| *s == word) {
        return ((*l).to_string(), *p, word.ends_with("ing"));
    }
    if lexicon::is_known(word) || word.len() <= 3 {
        return (word.to_string(), false, false);
    }
    let ing = word.ends_with("ing");
    let candidates = base_form_candidates(word);
    for (c, plural) in candidates {
        if lexicon::is_known(&c) {
            return (c, plural, ing);
        }
    }
    if let Some(fixed) = nearest_spelling(word) {
        return lemma(fixed);
    }
    (word.to_string(), false, ing)
}

/// The base forms `word` may be an inflection of, most likely first, each with whether the
/// inflection was a plural -s: "hurdles" may be "hurdle" or "hurdl"; "skipped" may be "skip".
pub(crate) fn base_form_candidates(word: &str) -> Vec<(String, bool)> {
    let mut candidates: Vec<(String, bool)> = Vec::with_capacity(8);
    let push = |c: &mut Vec<(String, bool)>, s: String, plural: bool| c.push((s, plural));
    if let Some(stem) = word.strip_suffix("ies") {
        push(&mut candidates, format!("{stem}y"), true);
    }
    if let Some(stem) = word.strip_suffix("es") {
        push(&mut candidates, stem.to_string(), true);
    }
    if let Some(stem) = word.strip_suffix('s')
        && !word.ends_with("ss")
    {
        push(&mut candidates, stem.to_string(), true);
    }
    if let Some(stem) = word.strip_suffix("ied") {
        push(&mut candidates, format!("{stem}y"), false);
    }
    if let Some(stem) = word.strip_suffix("ed") {
        push(&mut candidates, stem.to_string(), false);
        push(&mut candidates, format!("{stem}e"), false);
        if let Some(u) = undouble(stem) {
            push(&mut candidates, u, false);
        }
    }
    if let Some(stem) = word.strip_suffix("ing") {
        push(&mut candidates, stem.to_string(), false);
        push(&mut candidates, format!("{stem}e"), false);
        if let Some(u) = undouble(stem) {
            push(&mut candidates, u, false);
        }
        if let Some(s) = stem.strip_suffix('y') {
            push(&mut candidates, format!("{s}ie"), false);
        }
    }
    candidates
}

/// An object noun one typing slip away from `word` (a letter dropped, added, changed or two
/// swapped, the first letter kept), for unknown words of five letters or more: "sutcase" is
/// "suitcase".
fn nearest_spelling(word: &str) -> Option<&'static str> {
    let w: Vec<char> = word.chars().collect();
    if w.len() < 5 || !w.iter().all(|c| c.is_ascii_lowercase()) {
        return None;
    }
    lexicon::object_words().iter().copied().find(|known| {
        let k: Vec<char> = known.chars().collect();
        k.len() >= 5 && k.first() == w.first() && one_slip(&w, &k)
    })
}

/// Whether `a` and `b` differ by one insertion, deletion, substitution or swap of neighbours.
fn one_slip(a: &[char], b: &[char]) -> bool {
    let (la, lb) = (a.len(), b.len());
    if la.abs_diff(lb) > 1 || a == b {
        return false;
    }
    let prefix = a.iter().zip(b).take_while(|(x, y)| x == y).count();
    let (ra, rb) = (&a[prefix..], &b[prefix..]);
    match la.cmp(&lb) {
        core::cmp::Ordering::Equal => {
            ra.get(1..) == rb.get(1..)
                || (ra.len() >= 2
                    && ra.first() == rb.get(1)
                    && ra.get(1) == rb.first()
                    && ra.get(2..) == rb.get(2..))
        }
        core::cmp::Ordering::Less => ra == &rb[1..],
        core::cmp::Ordering::Greater => &ra[1..] == rb,
    }
}

fn undouble(stem: &str) -> Option<String> {
    let b = stem.as_bytes();
    let n = b.len();
    if n >= 3 && b[n - 1] == b[n - 2] && b[n - 1].is_ascii_alphabetic() {
        stem.get(..n - 1).map(str::to_string)
    } else {
        None
    }
}

fn normalise_spelling(w: &str) -> &str {
    SPELLING.iter().find(|(s, _)| *s == w).map_or(w, |(_, n)| n)
}

/// Splits `text` into tokens. Never fails; unknown symbols (emoji, other scripts' punctuation) are
/// treated as spaces.
pub(crate) fn tokenize(text: &str) -> Vec<Tok> {
    let lower = text.to_lowercase();
    let chars: Vec<char> = lower.chars().collect();
    let mut out: Vec<Tok> = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars.get(i).copied().unwrap_or(' ');
        if c.is_ascii_digit() {
            let start = i;
            while i < chars.len() {
                let d = chars.get(i).copied().unwrap_or(' ');
                let next_digit = chars.get(i + 1).is_some_and(|n| n.is_ascii_digit());
                if d.is_ascii_digit() || (d == '.' && next_digit) || (d == ',' && next_digit) {
                    i += 1;
                } else {
                    break;
                }
            }
            let s: String = chars
                .get(start..i)
                .unwrap_or_default()
                .iter()
                .map(|&d| if d == ',' { '.' } else { d })
                .collect();
            // A fraction like 1/2.
            let mut value = s.parse::<f32>().ok();
            if chars.get(i) == Some(&'/') && chars.get(i + 1).is_some_and(|n| n.is_ascii_digit()) {
                let s2: String = chars
                    .get(i + 1..)
                    .unwrap_or_default()
                    .iter()
                    .take_while(|d| d.is_ascii_digit())
                    .collect();
                i += 1 + s2.len();
                if let (Some(a), Ok(b)) = (value, s2.parse::<f32>())
                    && b > 0.0
                {
                    value = Some(a / b);
                }
            }
            if let Some(v) = value.filter(|v| v.is_finite()) {
                out.push(Tok {
                    w: s.clone(),
                    surface: s,
                    plural: false,
                    ing: false,
                    num: Some(v),
                    punct: None,
                    meant: None,
                });
            }
            // A unit glued to the number: 2m, 90deg, 3s.
            continue;
        }
        if c.is_alphabetic() {
            let start = i;
            while i < chars.len() {
                let d = chars.get(i).copied().unwrap_or(' ');
                let apostrophe_inside =
                    (d == '\'' || d == '’') && chars.get(i + 1).is_some_and(|n| n.is_alphabetic());
                if d.is_alphabetic() || apostrophe_inside {
                    i += 1;
                } else {
                    break;
                }
            }
            let mut raw: String = chars.get(start..i).unwrap_or_default().iter().collect();
            // "push-ups", "sit-ups": an exercise is one noun, not a verb and a particle.
            for tail in ["-ups", "-up"] {
                let n = tail.chars().count();
                let follows = chars
                    .get(i..i + n)
                    .is_some_and(|w| w.iter().copied().eq(tail.chars()));
                let ends = !chars.get(i + n).is_some_and(|c| c.is_alphabetic());
                if follows && ends {
                    raw.push_str(tail.trim_start_matches('-'));
                    i += n;
                    break;
                }
            }
            let raw = raw.replace('’', "'");
            push_word(&mut out, &raw);
            continue;
        }
        match c {
            ',' | ';' | ':' | '.' | '!' | '?' => out.push(Tok {
                w: c.to_string(),
                surface: c.to_string(),
                plural: false,
                ing: false,
                num: None,
                punct: Some(c),
                meant: None,
            }),
            '°' => out.push(Tok::word("degree".to_string())),
            '&' | '+' => out.push(Tok::word("and".to_string())),
            _ => {}
        }
        i += 1;
    }
    merge_compounds(out)
}

fn push_word(out: &mut Vec<Tok>, raw: &str) {
    // Contractions: doesn't → does not, can't → can not, won't → will not, person's → person.
    if let Some(stem) = raw.strip_suffix("n't") {
        let stem = match stem {
            "wo" => "will",
            "ca" => "can",
            s => s,
        };
        if !stem.is_empty() {
            out.push(Tok::word(stem.to_string()));
        }
        out.push(Tok::word("not".to_string()));
        return;
    }
    let base = raw
        .strip_suffix("'s")
        .or_else(|| raw.strip_suffix("'re"))
        .or_else(|| raw.strip_suffix("'ll"))
        .or_else(|| raw.strip_suffix("'ve"))
        .or_else(|| raw.strip_suffix("'d"))
        .or_else(|| raw.strip_suffix('\''))
        .unwrap_or(raw);
    let base = base.replace('\'', "");
    if base.is_empty() {
        return;
    }
    let norm = normalise_spelling(&base).to_string();
    out.push(Tok::word(norm));
}

/// Joins split compounds: "counter clockwise" / "anti clockwise" → anticlockwise, "left handed"
/// stays two tokens, "basket ball" → basketball, "tool box" → toolbox.
fn merge_compounds(toks: Vec<Tok>) -> Vec<Tok> {
    let mut out: Vec<Tok> = Vec::with_capacity(toks.len());
    for t in toks {
        if let Some(prev) = out.last() {
            let joined = match (prev.w.as_str(), t.w.as_str()) {
                ("counter" | "anti", "clockwise") => Some("anticlockwise"),
                ("basket", "ball") => Some("basketball"),
                ("tool", "box") => Some("toolbox"),
                ("back", "pack") => Some("backpack"),
                ("dust", "bin") => Some("dustbin"),
                ("foot", "stool") => Some("footstool"),
                ("key", "board") => Some("keyboard"),
                ("suit", "case") => Some("suitcase"),
                _ => None,
            };
            if let Some(j) = joined {
                let plural = t.plural;
                out.pop();
                let mut nt = Tok::word(j.to_string());
                nt.plural = plural;
                out.push(nt);
                continue;
            }
        }
        out.push(t);
    }
    out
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

/// A negation word at `k`; "instead" and "rather" only as "instead of" / "rather than".
pub(crate) fn is_negation(t: &Toks, k: usize) -> bool {
    match t.w(k) {
        "instead" => t.w(k + 1) == "of",
        "rather" => t.w(k + 1) == "than",
        w => NEGATIONS.contains(&w),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_exercise_with_a_hyphen_is_one_word() {
        let ws: Vec<String> = tokenize("does push-ups, then a warm-up; picks it up-")
            .into_iter()
            .map(|t| t.surface)
            .collect();
        assert_eq!(
            ws,
            [
                "does", "pushups", ",", "then", "a", "warmup", ";", "picks", "it", "up"
            ]
        );
    }

    #[test]
    fn lemmas_of_common_forms() {
        let ws: Vec<String> = tokenize("He's carrying boxes, sitting; placed the hoovers 2.5m")
            .into_iter()
            .map(|t| t.w)
            .collect();
        assert_eq!(
            ws,
            [
                "he", "carry", "box", ",", "sit", ";", "place", "the", "hoover", "2.5", "metre"
            ]
        );
    }

    #[test]
    fn contractions_hyphens_and_emoji() {
        let ws: Vec<String> = tokenize("doesn't use the left-hand 🪑 counter-clockwise")
            .into_iter()
            .map(|t| t.w)
            .collect();
        assert_eq!(
            ws,
            ["do", "not", "use", "the", "left", "hand", "anticlockwise"]
        );
        let t = tokenize("both feet");
        assert!(t[1].plural && t[1].w == "foot");
    }
}
