//! The catalogue of object categories: BEHAVE's 20 and OMOMO's 13 others.
//!
//! Ids are the datasets' own names, so that BEHAVE/OMOMO users feel at home. Sizes are axis-aligned
//! bounding boxes in metres, `[width (x), height (y), depth (z)]`, upright with y up. OMOMO sizes
//! follow the distributed templates where those are plausible upright sizes; BEHAVE has no published
//! size table, so its sizes are everyday ones.

use serde::{Deserialize, Serialize};

/// How an object is usually handled; the motion synthesiser and the planner use it to pick
/// grasps, poses and default contact parts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObjectClass {
    /// Lifted with one hand (a tiny box, a keyboard, a toolbox by its handle).
    HandHeld,
    /// Lifted with both hands (boxes, a monitor, a bin).
    TwoHanded,
    /// Sat on (chairs, stools).
    Sittable,
    /// Kicked or rolled (balls).
    Kickable,
    /// Pushed or pulled along the floor (tables, a clothes stand, a vacuum).
    Pushable,
    /// Worn or carried on the body (a backpack).
    Wearable,
}

/// Which dataset a category comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Dataset {
    Behave,
    Omomo,
}

/// One category of the catalogue.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Category {
    /// The dataset id, e.g. `boxsmall`.
    pub id: &'static str,
    pub display_name: &'static str,
    pub dataset: Dataset,
    pub class: ObjectClass,
    /// Upright bounding box in metres: `[x width, y height, z depth]`.
    pub size: [f32; 3],
    pub mass_kg: f32,
    /// Coulomb friction coefficient against the floor and the hands.
    pub friction: f32,
    /// The height of the centre of mass as a fraction of the object's height, for objects whose
    /// mass does not spread evenly over their shape ([`BAG_COM_HEIGHT`], [`FLOOR_LAMP_COM_HEIGHT`],
    /// [`SUITCASE_COM_HEIGHT`]); `None` for uniform density. The data's simulator reads it.
    pub com_height: Option<f32>,
    /// Nouns and short phrases that name this category (lower case). The planner adds its own
    /// paraphrase handling on top.
    pub synonyms: &'static [&'static str],
}

#[allow(clippy::too_many_arguments)]
const fn cat(
    id: &'static str,
    display_name: &'static str,
    dataset: Dataset,
    class: ObjectClass,
    size: [f32; 3],
    mass_kg: f32,
    friction: f32,
    synonyms: &'static [&'static str],
) -> Category {
    Category {
        id,
        display_name,
        dataset,
        class,
        size,
        mass_kg,
        friction,
        synonyms,
        com_height: None,
    }
}

impl Category {
    /// This category with its centre of mass at `fraction` of its height ([`Self::com_height`]).
    const fn com_at(self, fraction: f32) -> Self {
        Self {
            com_height: Some(fraction),
            ..self
        }
    }
}

/// A bag's centre of mass, as a fraction of its height: its load settles at the bottom. The
/// backpack's hull has a rounded bottom: with the centre of mass at the shape's centroid (46% of
/// the height), and still at 25%, it fell over on its own within a second of standing on the
/// floor; at 8% it settles tilted by 12° and stays.
pub const BAG_COM_HEIGHT: f32 = 0.08;

/// A floor lamp's centre of mass, as a fraction of its height. A floor lamp stands on a weighted
/// base plate under a cloth shade: with about 60% of its 4 kg in the base, 20% in the pole and
/// 20% in the shade and socket, the centre of mass is at 27% of the 1.72 m height, and the lamp
/// tips over its 16 cm base past 19°. At uniform density the 54 cm shade held most of the
/// volume, the centre of mass was at 80% (1.37 m), and the lamp fell over past 7°: let go after a
/// push or pull (one hand's fixed grip leant it 14 to 30° as it was walked, and it was let go at 4
/// to 9°, in the sequences traced), it fell in 10 of the 59 pushes and pulls of `gen --seed 0`
/// (and in 3 more as the hands reached for it, and 11 of the 28 walks past it).
pub const FLOOR_LAMP_COM_HEIGHT: f32 = 0.27;

/// The suitcase's centre of mass, as a fraction of its height. Its mesh has no feet: the bottom
/// bulges 6 cm from the edges to the middle across its 25 cm depth, a curve of about 17 cm radius,
/// and an object on a rounded bottom stands only if its centre of mass is below that radius. At
/// uniform density it was at 50% (32 cm): left alone, it rocked by up to 11° and fell over in 17
/// of the 20 walks past it of `gen --seed 0`, and in 6 of its 12 put-downs. A packed case stood
/// upright carries its wheels, the handle's frame and its settled load low; at 20% (13 cm) it
/// settles 3° off upright and stays.
pub const SUITCASE_COM_HEIGHT: f32 = 0.2;

use Dataset::{Behave, Omomo};
use ObjectClass::*;

/// Every category, BEHAVE first, in a fixed order (the index is the category's numeric id).
pub static CATEGORIES: [Category; 33] = [
    cat(
        "backpack",
        "Backpack",
        Behave,
        Wearable,
        [0.32, 0.45, 0.18],
        1.5,
        0.6,
        &[
            "backpack",
            "rucksack",
            "knapsack",
            "school bag",
            "daypack",
            "bag",
        ],
    )
    .com_at(BAG_COM_HEIGHT),
    cat(
        "basketball",
        "Basketball",
        Behave,
        Kickable,
        [0.24, 0.24, 0.24],
        0.6,
        0.7,
        &["basketball", "basket ball", "ball"],
    ),
    cat(
        "boxlarge",
        "Large box",
        Behave,
        TwoHanded,
        [0.56, 0.46, 0.46],
        3.0,
        0.5,
        &[
            "large box",
            "big box",
            "large carton",
            "big carton",
            "large cardboard box",
        ],
    ),
    cat(
        "boxlong",
        "Long box",
        Behave,
        TwoHanded,
        [0.78, 0.24, 0.24],
        2.0,
        0.5,
        &["long box", "long carton", "elongated box", "long package"],
    ),
    cat(
        "boxmedium",
        "Medium box",
        Behave,
        TwoHanded,
        [0.40, 0.34, 0.34],
        2.0,
        0.5,
        &["medium box", "medium-sized box", "medium carton"],
    ),
    cat(
        "boxsmall",
        "Small box",
        Behave,
        TwoHanded,
        [0.30, 0.24, 0.24],
        1.0,
        0.5,
        &["small box", "little box", "small carton"],
    ),
    cat(
        "boxtiny",
        "Tiny box",
        Behave,
        HandHeld,
        [0.18, 0.14, 0.14],
        0.4,
        0.5,
        &["tiny box", "very small box", "mini box", "little package"],
    ),
    cat(
        "chairblack",
        "Black office chair",
        Behave,
        Sittable,
        [0.62, 0.98, 0.62],
        9.0,
        0.5,
        &[
            "black chair",
            "office chair",
            "swivel chair",
            "desk chair",
            "computer chair",
        ],
    ),
    cat(
        "chairwood",
        "Wooden chair",
        Behave,
        Sittable,
        [0.46, 0.90, 0.50],
        5.0,
        0.5,
        &[
            "wooden chair",
            "wood chair",
            "kitchen chair",
            "dining chair",
        ],
    ),
    cat(
        "keyboard",
        "Keyboard",
        Behave,
        HandHeld,
        [0.45, 0.03, 0.15],
        0.8,
        0.6,
        &["keyboard", "computer keyboard"],
    ),
    cat(
        "monitor",
        "Monitor",
        Behave,
        TwoHanded,
        [0.56, 0.45, 0.20],
        4.0,
        0.5,
        &[
            "monitor",
            "screen",
            "computer screen",
            "display",
            "tv",
            "television",
        ],
    ),
    cat(
        "plasticcontainer",
        "Plastic container",
        Behave,
        TwoHanded,
        [0.55, 0.30, 0.40],
        1.5,
        0.4,
        &[
            "plastic container",
            "storage container",
            "container",
            "plastic crate",
            "storage bin",
        ],
    ),
    cat(
        "stool",
        "Stool",
        Behave,
        Sittable,
        [0.36, 0.46, 0.36],
        2.5,
        0.5,
        &["stool", "footstool", "seat"],
    ),
    cat(
        "suitcase",
        "Suitcase",
        Behave,
        HandHeld,
        [0.45, 0.65, 0.25],
        4.0,
        0.4,
        &[
            "suitcase",
            "luggage",
            "trolley",
            "trolley luggage",
            "roller bag",
            "travel case",
        ],
    )
    .com_at(SUITCASE_COM_HEIGHT),
    cat(
        "tablesmall",
        "Small table",
        Behave,
        Pushable,
        [0.60, 0.50, 0.45],
        6.0,
        0.5,
        &["small table", "side table", "coffee table", "little table"],
    ),
    cat(
        "tablesquare",
        "Square table",
        Behave,
        Pushable,
        [0.70, 0.74, 0.70],
        10.0,
        0.5,
        &["square table", "table", "dining table"],
    ),
    cat(
        "toolbox",
        "Toolbox",
        Behave,
        HandHeld,
        [0.45, 0.22, 0.20],
        3.0,
        0.5,
        &["toolbox", "tool box", "tool case", "tool kit"],
    ),
    cat(
        "trashbin",
        "Trash bin",
        Behave,
        TwoHanded,
        [0.30, 0.45, 0.30],
        1.5,
        0.5,
        &[
            "trash bin",
            "bin",
            "rubbish bin",
            "waste bin",
            "garbage bin",
            "dustbin",
            "wastebasket",
        ],
    ),
    cat(
        "yogaball",
        "Yoga ball",
        Behave,
        Kickable,
        [0.65, 0.65, 0.65],
        1.2,
        0.7,
        &[
            "yoga ball",
            "gym ball",
            "exercise ball",
            "swiss ball",
            "fitness ball",
            "stability ball",
        ],
    ),
    cat(
        "yogamat",
        "Yoga mat",
        Behave,
        TwoHanded,
        [0.62, 0.14, 0.14],
        1.0,
        0.8,
        &["yoga mat", "exercise mat", "gym mat", "mat"],
    ),
    cat(
        "clothesstand",
        "Clothes stand",
        Omomo,
        Pushable,
        [1.23, 1.50, 0.53],
        6.0,
        0.5,
        &[
            "clothes stand",
            "clothes rack",
            "coat rack",
            "garment rack",
            "clothes rail",
        ],
    ),
    cat(
        "floorlamp",
        "Floor lamp",
        Omomo,
        Pushable,
        [0.54, 1.72, 0.54],
        4.0,
        0.5,
        &["floor lamp", "lamp", "standing lamp", "standard lamp"],
    )
    .com_at(FLOOR_LAMP_COM_HEIGHT),
    cat(
        "largebox",
        "Large box (OMOMO)",
        Omomo,
        TwoHanded,
        [0.47, 0.41, 0.46],
        3.0,
        0.5,
        &["large box", "big box"],
    ),
    cat(
        "largetable",
        "Large table (OMOMO)",
        Omomo,
        Pushable,
        [0.56, 0.56, 0.46],
        9.0,
        0.5,
        &["large table", "big table"],
    ),
    cat(
        "mop",
        "Mop",
        Omomo,
        HandHeld,
        [0.35, 1.25, 0.12],
        1.2,
        0.6,
        &["mop", "floor mop"],
    ),
    cat(
        "plasticbox",
        "Plastic box",
        Omomo,
        TwoHanded,
        [0.56, 0.28, 0.39],
        1.2,
        0.4,
        &["plastic box", "plastic tub", "storage box"],
    ),
    cat(
        "smallbox",
        "Small box (OMOMO)",
        Omomo,
        TwoHanded,
        [0.30, 0.22, 0.26],
        1.0,
        0.5,
        &["small box", "little box"],
    ),
    cat(
        "smalltable",
        "Small table (OMOMO)",
        Omomo,
        Pushable,
        [0.35, 0.37, 0.35],
        4.0,
        0.5,
        &["small table", "little table"],
    ),
    cat(
        "trashcan",
        "Trash can",
        Omomo,
        TwoHanded,
        [0.33, 0.37, 0.31],
        1.5,
        0.5,
        &["trash can", "garbage can", "waste can", "bin"],
    ),
    cat(
        "tripod",
        "Tripod",
        Omomo,
        HandHeld,
        [0.60, 1.30, 0.60],
        2.0,
        0.6,
        &["tripod", "camera tripod", "camera stand"],
    ),
    cat(
        "vacuum",
        "Vacuum cleaner",
        Omomo,
        Pushable,
        [0.35, 1.06, 0.30],
        3.5,
        0.4,
        &["vacuum", "vacuum cleaner", "hoover"],
    ),
    cat(
        "whitechair",
        "White chair",
        Omomo,
        Sittable,
        [0.56, 0.92, 0.60],
        4.0,
        0.5,
        &["white chair", "plastic chair"],
    ),
    cat(
        "woodchair",
        "Wooden chair (OMOMO)",
        Omomo,
        Sittable,
        [0.62, 0.88, 0.64],
        5.0,
        0.5,
        &["wooden chair", "wood chair"],
    ),
];

/// The category with this id, if any.
pub fn by_id(id: &str) -> Option<&'static Category> {
    CATEGORIES.iter().find(|c| c.id == id)
}

/// The numeric index of a category id (its position in [`CATEGORIES`]).
pub fn index_of(id: &str) -> Option<usize> {
    CATEGORIES.iter().position(|c| c.id == id)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_are_unique_and_complete() {
        let mut ids: Vec<&str> = CATEGORIES.iter().map(|c| c.id).collect();
        ids.sort_unstable();
        ids.dedup();
        assert_eq!(ids.len(), 33);
        for id in [
            "boxtiny",
            "yogamat",
            "woodchair",
            "vacuum",
            "monitor",
            "suitcase",
        ] {
            assert!(by_id(id).is_some(), "{id}");
        }
        assert_eq!(
            CATEGORIES
                .iter()
                .filter(|c| c.dataset == Dataset::Behave)
                .count(),
            20
        );
        assert_eq!(index_of("backpack"), Some(0));
        assert!(by_id("spaceship").is_none());
    }

    #[test]
    fn sizes_masses_and_synonyms_are_sane() {
        for c in &CATEGORIES {
            assert!(c.size.iter().all(|&s| s > 0.01 && s < 2.0), "{}", c.id);
            assert!(c.mass_kg > 0.1 && c.mass_kg < 20.0, "{}", c.id);
            assert!(c.friction > 0.1 && c.friction < 1.5, "{}", c.id);
            assert!(!c.synonyms.is_empty(), "{}", c.id);
            assert!(
                c.synonyms.iter().all(|s| s.to_lowercase() == *s),
                "{}",
                c.id
            );
        }
    }
}
