//! A verb's parameters: numbers (digits and words), directions, angles, durations, repeats, and
//! the body parts the text names for it.

use super::lexicon::{ADJ_SKIP, BODY_NOUNS, POSSESSIVES};
use super::text::{Toks, is_negation};
use super::types::{Direction, Side};

pub(crate) const NUMBER_WORDS: &[(&str, f32)] = &[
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

pub(crate) fn number_word(w: &str) -> Option<f32> {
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
            "slowly" | "leisurely" | "gently" | "carefully" | "lazily" | "unhurriedly" => {
                p.pace = Some(crate::plan::Pace::Slow)
            }
            "quickly" | "briskly" | "fast" | "rapidly" | "hurriedly" | "swiftly" | "speedily" => {
                p.pace = Some(crate::plan::Pace::Brisk)
            }
            "place" if t.wb(i, 1) == "in" => p.in_place = true,
            "spot" if t.wb(i, 1) == "the" && t.wb(i, 2) == "on" => p.in_place = true,
            _ => {}
        }
        i += 1;
    }
    p
}

pub(crate) fn round_count(v: f32) -> u32 {
    let r = libm::roundf(v);
    if r.is_finite() && r >= 1.0 {
        if r > 200.0 { 200 } else { r as u32 }
    } else {
        1
    }
}

/// Whether the side word at `i` is a direction ("to the left", "turns right") rather than a
/// body side ("the left hand", "with his left"). Returns the side when it is a direction.
pub(crate) fn direction_side(t: &Toks, i: usize) -> Option<Side> {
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

pub(crate) fn side_of(w: &str) -> Option<Side> {
    match w {
        "left" => Some(Side::Left),
        "right" => Some(Side::Right),
        _ => None,
    }
}

/// Which limb(s) the words before a body noun at `i` name: a side, both, one, or nothing said.
pub(crate) fn limb_spec(t: &Toks, i: usize) -> Option<HandSpec> {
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
    // "with the left hand, then with both hands": after a word of sequence the hands named are a
    // later grip; the first contact is the first named.
    let mut later = false;
    for i in from..to {
        let w = t.w(i);
        if is_negation(t, i) {
            neg = true;
            continue;
        }
        if matches!(
            w,
            "then" | "later" | "afterwards" | "switch" | "change" | "next"
        ) {
            later = s.hands.is_some();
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
                } else if !later {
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

pub(crate) fn merge(old: Option<HandSpec>, new: HandSpec) -> HandSpec {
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
    /// "slowly", "briskly": how fast a walk goes.
    pub pace: Option<crate::plan::Pace>,
    /// "in place", "on the spot": the movement does not travel.
    pub in_place: bool,
}
