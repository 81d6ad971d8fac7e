//! The built-in planner's lexicon: motion verbs, object phrases (catalogue synonyms plus a paraphrase
//! lexicon), size/colour modifiers for generic nouns, and the nearest category for nouns that are
//! not in the catalogue.

use std::sync::OnceLock;

use crate::object::catalogue::CATEGORIES;

/// What a motion verb (lemma) means before its particles and context are read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum V {
    PickUp,
    Hug,
    Raise,
    Hold,
    Carry,
    PutDown,
    Put,
    Lay,
    Walk,
    Step,
    Go,
    Back,
    Approach,
    Turn,
    Spin,
    Circle,
    Sit,
    Stand,
    Rise,
    Lie,
    Lean,
    Rest,
    Climb,
    Kick,
    Push,
    Pull,
    Drag,
    Roll,
    Throw,
    Catch,
    Pass,
    Rotate,
    Flip,
    Shake,
    Bounce,
    Touch,
    Wear,
    Remove,
    Balance,
    Sweep,
    Idle,
    Move,
    Take,
    Get,
    Set,
    Drop,
}

/// The meaning of a verb lemma, if it is a motion verb (each action family lists its verbs).
pub(crate) fn verb(w: &str) -> Option<V> {
    crate::actions::verbs()
        .find(|(l, _)| *l == w)
        .map(|(_, v)| v)
}

/// Groups of generic nouns whose category is decided by modifiers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Generic {
    Box,
    Chair,
    Table,
    Ball,
    Bin,
}

/// What an object phrase names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Target {
    /// A catalogue category.
    Id(&'static str),
    /// A thing not in the catalogue; the nearest category by class.
    Near(&'static str),
    /// A generic noun; modifiers and the verb decide.
    Generic(Generic),
}

/// The paraphrase lexicon (lemmatised word sequences, space separated). Catalogue synonyms are
/// matched as well; where both match, the longer phrase wins, and at equal length this table wins.
pub(crate) const PHRASES: &[(&str, Target)] = &[
    // Boxes and the like.
    ("box", Target::Generic(Generic::Box)),
    ("carton", Target::Generic(Generic::Box)),
    ("cardboard box", Target::Generic(Generic::Box)),
    ("cardboard", Target::Generic(Generic::Box)),
    ("package", Target::Generic(Generic::Box)),
    ("parcel", Target::Generic(Generic::Box)),
    ("packet", Target::Near("boxtiny")),
    ("moving box", Target::Id("boxlarge")),
    ("shipping box", Target::Generic(Generic::Box)),
    ("delivery box", Target::Generic(Generic::Box)),
    ("gift box", Target::Id("boxsmall")),
    ("shoe box", Target::Near("boxsmall")),
    ("shoebox", Target::Near("boxsmall")),
    ("chest", Target::Near("boxlarge")),
    ("crate", Target::Near("plasticcontainer")),
    ("plastic crate", Target::Id("plasticcontainer")),
    ("storage crate", Target::Id("plasticcontainer")),
    ("plastic container", Target::Id("plasticcontainer")),
    ("plastic storage container", Target::Id("plasticcontainer")),
    ("plastic storage box", Target::Id("plasticbox")),
    ("storage tub", Target::Id("plasticbox")),
    ("tub", Target::Id("plasticbox")),
    ("tote box", Target::Id("plasticbox")),
    ("tupperware", Target::Near("plasticbox")),
    ("plastic bin", Target::Id("plasticcontainer")),
    ("storage bin", Target::Id("plasticcontainer")),
    ("basket", Target::Near("plasticcontainer")),
    ("laundry basket", Target::Near("plasticcontainer")),
    ("cooler", Target::Near("plasticcontainer")),
    ("bucket", Target::Near("trashcan")),
    ("pail", Target::Near("trashcan")),
    // Seats.
    ("chair", Target::Generic(Generic::Chair)),
    ("armchair", Target::Near("chairblack")),
    ("sofa", Target::Near("chairblack")),
    ("couch", Target::Near("chairblack")),
    ("recliner", Target::Near("chairblack")),
    ("gaming chair", Target::Id("chairblack")),
    ("rolling chair", Target::Id("chairblack")),
    ("task chair", Target::Id("chairblack")),
    ("leather chair", Target::Id("chairblack")),
    ("executive chair", Target::Id("chairblack")),
    ("garden chair", Target::Id("whitechair")),
    ("patio chair", Target::Id("whitechair")),
    ("lawn chair", Target::Id("whitechair")),
    ("folding chair", Target::Id("whitechair")),
    ("bench", Target::Near("stool")),
    ("ottoman", Target::Near("stool")),
    ("pouf", Target::Near("stool")),
    ("pouffe", Target::Near("stool")),
    ("bar stool", Target::Id("stool")),
    ("step stool", Target::Id("stool")),
    ("barstool", Target::Id("stool")),
    ("stepstool", Target::Id("stool")),
    ("beanbag", Target::Near("yogaball")),
    ("bean bag", Target::Near("yogaball")),
    // Tables.
    ("table", Target::Generic(Generic::Table)),
    ("desk", Target::Near("tablesquare")),
    ("workbench", Target::Near("largetable")),
    ("nightstand", Target::Near("tablesmall")),
    ("end table", Target::Id("tablesmall")),
    ("bedside table", Target::Id("tablesmall")),
    ("night table", Target::Id("tablesmall")),
    ("kitchen table", Target::Id("tablesquare")),
    ("conference table", Target::Id("largetable")),
    ("picnic table", Target::Id("largetable")),
    ("long table", Target::Id("largetable")),
    // Balls.
    ("ball", Target::Generic(Generic::Ball)),
    ("basketball", Target::Id("basketball")),
    ("football", Target::Near("basketball")),
    ("soccer ball", Target::Near("basketball")),
    ("soccerball", Target::Near("basketball")),
    ("volleyball", Target::Near("basketball")),
    ("netball", Target::Near("basketball")),
    ("handball", Target::Near("basketball")),
    ("rugby ball", Target::Near("basketball")),
    ("beach ball", Target::Near("yogaball")),
    ("medicine ball", Target::Near("basketball")),
    ("bowling ball", Target::Near("basketball")),
    ("balloon", Target::Near("yogaball")),
    ("pilates ball", Target::Id("yogaball")),
    ("balance ball", Target::Id("yogaball")),
    ("birthing ball", Target::Id("yogaball")),
    ("physio ball", Target::Id("yogaball")),
    ("therapy ball", Target::Id("yogaball")),
    ("yoga ball", Target::Id("yogaball")),
    ("exercise ball", Target::Id("yogaball")),
    ("gym ball", Target::Id("yogaball")),
    ("swiss ball", Target::Id("yogaball")),
    ("fitness ball", Target::Id("yogaball")),
    ("stability ball", Target::Id("yogaball")),
    ("yogaball", Target::Id("yogaball")),
    // Bins.
    ("bin", Target::Generic(Generic::Bin)),
    ("trash can", Target::Id("trashcan")),
    ("garbage can", Target::Id("trashcan")),
    ("rubbish can", Target::Id("trashcan")),
    ("waste can", Target::Id("trashcan")),
    ("trashcan", Target::Id("trashcan")),
    ("garbage bin", Target::Id("trashbin")),
    ("trash bin", Target::Id("trashbin")),
    ("trashbin", Target::Id("trashbin")),
    ("waste basket", Target::Id("trashbin")),
    ("wastebasket", Target::Id("trashbin")),
    ("wastepaper basket", Target::Id("trashbin")),
    ("waste paper basket", Target::Id("trashbin")),
    ("paper basket", Target::Id("trashbin")),
    ("litter bin", Target::Id("trashbin")),
    ("recycling bin", Target::Id("trashbin")),
    ("dustbin", Target::Id("trashbin")),
    ("trash", Target::Id("trashbin")),
    ("garbage", Target::Id("trashbin")),
    // Mats.
    ("mat", Target::Id("yogamat")),
    ("yoga mat", Target::Id("yogamat")),
    ("yogamat", Target::Id("yogamat")),
    ("exercise mat", Target::Id("yogamat")),
    ("rug", Target::Near("yogamat")),
    ("carpet", Target::Near("yogamat")),
    ("towel", Target::Near("yogamat")),
    ("blanket", Target::Near("yogamat")),
    ("mattress", Target::Near("yogamat")),
    // Bags and cases.
    ("backpack", Target::Id("backpack")),
    ("rucksack", Target::Id("backpack")),
    ("knapsack", Target::Id("backpack")),
    ("bag", Target::Id("backpack")),
    ("schoolbag", Target::Id("backpack")),
    ("satchel", Target::Near("backpack")),
    ("duffel bag", Target::Near("backpack")),
    ("duffle bag", Target::Near("backpack")),
    ("gym bag", Target::Near("backpack")),
    ("handbag", Target::Near("backpack")),
    ("purse", Target::Near("backpack")),
    ("tote bag", Target::Near("backpack")),
    ("suitcase", Target::Id("suitcase")),
    ("luggage", Target::Id("suitcase")),
    ("trolley", Target::Id("suitcase")),
    ("trolley bag", Target::Id("suitcase")),
    ("trolley case", Target::Id("suitcase")),
    ("travel bag", Target::Id("suitcase")),
    ("rolling bag", Target::Id("suitcase")),
    ("wheeled bag", Target::Id("suitcase")),
    ("wheelie bag", Target::Id("suitcase")),
    ("carry on", Target::Id("suitcase")),
    ("valise", Target::Id("suitcase")),
    ("briefcase", Target::Near("suitcase")),
    ("trunk", Target::Near("suitcase")),
    ("toolbox", Target::Id("toolbox")),
    ("tool chest", Target::Id("toolbox")),
    ("tackle box", Target::Near("toolbox")),
    ("first aid kit", Target::Near("toolbox")),
    ("lunchbox", Target::Near("toolbox")),
    ("lunch box", Target::Near("toolbox")),
    ("tool bag", Target::Near("toolbox")),
    // Electronics.
    ("monitor", Target::Id("monitor")),
    ("screen", Target::Id("monitor")),
    ("computer monitor", Target::Id("monitor")),
    ("flat screen", Target::Id("monitor")),
    ("computer", Target::Near("monitor")),
    ("picture frame", Target::Near("monitor")),
    ("painting", Target::Near("monitor")),
    ("mirror", Target::Near("monitor")),
    ("keyboard", Target::Id("keyboard")),
    ("keypad", Target::Near("keyboard")),
    ("laptop", Target::Near("keyboard")),
    // Floor things with handles.
    ("vacuum", Target::Id("vacuum")),
    ("vacuum cleaner", Target::Id("vacuum")),
    ("hoover", Target::Id("vacuum")),
    ("vac", Target::Id("vacuum")),
    ("mop", Target::Id("mop")),
    ("broom", Target::Near("mop")),
    ("broomstick", Target::Near("mop")),
    ("squeegee", Target::Near("mop")),
    ("swiffer", Target::Near("mop")),
    ("rake", Target::Near("mop")),
    ("shovel", Target::Near("mop")),
    ("lamp", Target::Id("floorlamp")),
    ("desk lamp", Target::Near("floorlamp")),
    ("table lamp", Target::Near("floorlamp")),
    ("reading lamp", Target::Near("floorlamp")),
    ("lamp post", Target::Near("floorlamp")),
    ("floor lamp", Target::Id("floorlamp")),
    ("floor light", Target::Id("floorlamp")),
    ("standing light", Target::Id("floorlamp")),
    ("lamp stand", Target::Id("floorlamp")),
    ("floorlamp", Target::Id("floorlamp")),
    ("tripod", Target::Id("tripod")),
    ("easel", Target::Near("tripod")),
    ("light stand", Target::Near("tripod")),
    ("microphone stand", Target::Near("tripod")),
    ("mic stand", Target::Near("tripod")),
    ("music stand", Target::Near("tripod")),
    ("clothes stand", Target::Id("clothesstand")),
    ("clothes rack", Target::Id("clothesstand")),
    ("coat stand", Target::Id("clothesstand")),
    ("coat rack", Target::Id("clothesstand")),
    ("coat tree", Target::Id("clothesstand")),
    ("hat stand", Target::Id("clothesstand")),
    ("hat rack", Target::Id("clothesstand")),
    ("clothing rack", Target::Id("clothesstand")),
    ("clothes hanger", Target::Id("clothesstand")),
    ("garment stand", Target::Id("clothesstand")),
    ("towel rack", Target::Near("clothesstand")),
    ("rack", Target::Id("clothesstand")),
    ("hanger", Target::Near("clothesstand")),
    ("clothesstand", Target::Id("clothesstand")),
    // Small hand-held things, nearest is the tiny box.
    ("book", Target::Near("boxtiny")),
    ("phone", Target::Near("boxtiny")),
    ("cup", Target::Near("boxtiny")),
    ("mug", Target::Near("boxtiny")),
    ("bottle", Target::Near("boxtiny")),
    ("brick", Target::Near("boxtiny")),
    ("jar", Target::Near("boxtiny")),
    ("remote", Target::Near("boxtiny")),
    ("tissue box", Target::Near("boxtiny")),
    ("dumbbell", Target::Near("boxtiny")),
    ("kettlebell", Target::Near("boxtiny")),
];

/// Modifier words for generic nouns, by group: (modifier lemma, category).
pub(crate) const MODIFIERS: &[(Generic, &str, &str)] = &[
    (Generic::Box, "tiny", "boxtiny"),
    (Generic::Box, "mini", "boxtiny"),
    (Generic::Box, "miniature", "boxtiny"),
    (Generic::Box, "teeny", "boxtiny"),
    (Generic::Box, "smallest", "boxtiny"),
    (Generic::Box, "palm", "boxtiny"),
    (Generic::Box, "small", "boxsmall"),
    (Generic::Box, "little", "boxsmall"),
    (Generic::Box, "compact", "boxsmall"),
    (Generic::Box, "smaller", "boxsmall"),
    (Generic::Box, "shoe", "boxsmall"),
    (Generic::Box, "medium", "boxmedium"),
    (Generic::Box, "mid", "boxmedium"),
    (Generic::Box, "midsize", "boxmedium"),
    (Generic::Box, "middle", "boxmedium"),
    (Generic::Box, "moderate", "boxmedium"),
    (Generic::Box, "average", "boxmedium"),
    (Generic::Box, "large", "boxlarge"),
    (Generic::Box, "big", "boxlarge"),
    (Generic::Box, "huge", "boxlarge"),
    (Generic::Box, "giant", "boxlarge"),
    (Generic::Box, "bulky", "boxlarge"),
    (Generic::Box, "larger", "boxlarge"),
    (Generic::Box, "bigger", "boxlarge"),
    (Generic::Box, "largest", "boxlarge"),
    (Generic::Box, "biggest", "boxlarge"),
    (Generic::Box, "oversized", "boxlarge"),
    (Generic::Box, "massive", "boxlarge"),
    (Generic::Box, "enormous", "boxlarge"),
    (Generic::Box, "long", "boxlong"),
    (Generic::Box, "longer", "boxlong"),
    (Generic::Box, "longest", "boxlong"),
    (Generic::Box, "elongated", "boxlong"),
    (Generic::Box, "narrow", "boxlong"),
    (Generic::Box, "slender", "boxlong"),
    (Generic::Box, "skinny", "boxlong"),
    (Generic::Box, "thin", "boxlong"),
    (Generic::Box, "rectangular", "boxlong"),
    (Generic::Box, "plastic", "plasticbox"),
    (Generic::Box, "storage", "plasticbox"),
    (Generic::Box, "tool", "toolbox"),
    (Generic::Chair, "black", "chairblack"),
    (Generic::Chair, "office", "chairblack"),
    (Generic::Chair, "swivel", "chairblack"),
    (Generic::Chair, "desk", "chairblack"),
    (Generic::Chair, "computer", "chairblack"),
    (Generic::Chair, "rolling", "chairblack"),
    (Generic::Chair, "roll", "chairblack"),
    (Generic::Chair, "wheeled", "chairblack"),
    (Generic::Chair, "leather", "chairblack"),
    (Generic::Chair, "gaming", "chairblack"),
    (Generic::Chair, "executive", "chairblack"),
    (Generic::Chair, "ergonomic", "chairblack"),
    (Generic::Chair, "padded", "chairblack"),
    (Generic::Chair, "dark", "chairblack"),
    (Generic::Chair, "wood", "chairwood"),
    (Generic::Chair, "wooden", "chairwood"),
    (Generic::Chair, "kitchen", "chairwood"),
    (Generic::Chair, "dining", "chairwood"),
    (Generic::Chair, "oak", "chairwood"),
    (Generic::Chair, "pine", "chairwood"),
    (Generic::Chair, "brown", "chairwood"),
    (Generic::Chair, "timber", "chairwood"),
    (Generic::Chair, "white", "whitechair"),
    (Generic::Chair, "plastic", "whitechair"),
    (Generic::Chair, "garden", "whitechair"),
    (Generic::Chair, "patio", "whitechair"),
    (Generic::Chair, "folding", "whitechair"),
    (Generic::Chair, "stackable", "whitechair"),
    (Generic::Chair, "outdoor", "whitechair"),
    (Generic::Table, "small", "tablesmall"),
    (Generic::Table, "little", "tablesmall"),
    (Generic::Table, "tiny", "tablesmall"),
    (Generic::Table, "side", "tablesmall"),
    (Generic::Table, "coffee", "tablesmall"),
    (Generic::Table, "bedside", "tablesmall"),
    (Generic::Table, "end", "tablesmall"),
    (Generic::Table, "low", "tablesmall"),
    (Generic::Table, "night", "tablesmall"),
    (Generic::Table, "short", "tablesmall"),
    (Generic::Table, "mini", "tablesmall"),
    (Generic::Table, "smaller", "tablesmall"),
    (Generic::Table, "square", "tablesquare"),
    (Generic::Table, "dining", "tablesquare"),
    (Generic::Table, "kitchen", "tablesquare"),
    (Generic::Table, "large", "largetable"),
    (Generic::Table, "big", "largetable"),
    (Generic::Table, "huge", "largetable"),
    (Generic::Table, "long", "largetable"),
    (Generic::Table, "larger", "largetable"),
    (Generic::Table, "bigger", "largetable"),
    (Generic::Table, "rectangular", "largetable"),
    (Generic::Table, "conference", "largetable"),
    (Generic::Table, "wide", "largetable"),
    (Generic::Ball, "yoga", "yogaball"),
    (Generic::Ball, "exercise", "yogaball"),
    (Generic::Ball, "gym", "yogaball"),
    (Generic::Ball, "swiss", "yogaball"),
    (Generic::Ball, "fitness", "yogaball"),
    (Generic::Ball, "stability", "yogaball"),
    (Generic::Ball, "pilates", "yogaball"),
    (Generic::Ball, "big", "yogaball"),
    (Generic::Ball, "large", "yogaball"),
    (Generic::Ball, "huge", "yogaball"),
    (Generic::Ball, "giant", "yogaball"),
    (Generic::Ball, "inflatable", "yogaball"),
    (Generic::Ball, "bouncy", "yogaball"),
    (Generic::Ball, "small", "basketball"),
    (Generic::Ball, "little", "basketball"),
    (Generic::Ball, "orange", "basketball"),
    (Generic::Ball, "sport", "basketball"),
    (Generic::Ball, "rubber", "basketball"),
    (Generic::Ball, "leather", "basketball"),
    (Generic::Bin, "storage", "plasticcontainer"),
    (Generic::Bin, "plastic", "plasticcontainer"),
];

/// The default category of a generic noun with no deciding modifier.
pub(crate) fn generic_default(g: Generic) -> &'static str {
    match g {
        Generic::Box => "boxmedium",
        Generic::Chair => "chairwood",
        Generic::Table => "tablesquare",
        Generic::Ball => "basketball",
        Generic::Bin => "trashbin",
    }
}

/// Other words the lemmatiser must recognise as lemmas.
const WORDS: &[&str] = &[
    "hand",
    "foot",
    "leg",
    "arm",
    "shoulder",
    "head",
    "back",
    "palm",
    "finger",
    "fist",
    "hip",
    "bottom",
    "butt",
    "knee",
    "elbow",
    "chest",
    "step",
    "stride",
    "degree",
    "metre",
    "centimetre",
    "yard",
    "second",
    "minute",
    "time",
    "lap",
    "circle",
    "round",
    "turn",
    "it",
    "them",
    "left",
    "right",
    "both",
    "forward",
    "backward",
    "clockwise",
    "anticlockwise",
    "sideways",
    "toward",
    "after",
    "before",
    "then",
    "while",
    "and",
    "not",
    "without",
    "handed",
    "side",
    "floor",
    "ground",
    "room",
    "wall",
    "door",
    "use",
    "using",
    "lid",
    "handle",
    "top",
    "front",
    "rear",
    "other",
    "half",
    "quarter",
    "full",
    "twice",
    "thrice",
    "up",
    "down",
    "over",
    "away",
    "around",
    "off",
    "onto",
    "into",
    "upside",
    "overhead",
    "above",
    "body",
    "waist",
    "lap",
    "strap",
    "wheel",
    "do",
    "be",
    "have",
    "one",
    "two",
    "three",
    "four",
    "five",
    "six",
    "seven",
    "eight",
    "nine",
    "ten",
    "few",
    "couple",
    "several",
    "dozen",
    "clothes",
    "glasses",
    "own",
    "paper",
    "metal",
    "wood",
    "cloth",
    "its",
    "his",
    "her",
    "their",
    "position",
    "seat",
    "heavy",
    "light",
    "slowly",
    "quickly",
    "carefully",
    "gently",
    "again",
    "start",
    "begin",
    "try",
    "attempt",
    "continue",
    "finish",
    "pair",
    "give",
    "fingertip",
    "thumb",
    "sole",
    "instep",
    "toe",
];

fn vocab() -> &'static [&'static str] {
    static VOCAB: OnceLock<Vec<&'static str>> = OnceLock::new();
    VOCAB.get_or_init(|| {
        let mut v: Vec<&'static str> = Vec::with_capacity(2048);
        v.extend(crate::actions::verbs().map(|(w, _)| w));
        v.extend(WORDS.iter().copied());
        v.extend(super::parse::SUBJECTS.iter().copied());
        for (p, _) in PHRASES {
            v.extend(p.split(' '));
        }
        for (_, m, _) in MODIFIERS {
            v.push(m);
        }
        for c in CATEGORIES.iter() {
            v.push(c.id);
            for s in c.synonyms {
                v.extend(s.split([' ', '-']));
            }
        }
        v.sort_unstable();
        v.dedup();
        v
    })
}

/// The word is a lemma the lexicon knows.
pub(crate) fn is_known(w: &str) -> bool {
    vocab().binary_search(&w).is_ok()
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
            super::text::tokenize(s)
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
