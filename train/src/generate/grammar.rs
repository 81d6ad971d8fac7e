//! The prompt/plan grammar: action families crossed with the catalogue's categories.

use interdreamer_core::object::{CATEGORIES, Category, ObjectClass};
use interdreamer_core::plan::{Action, Axis, Direction, Hands, Side};
use interdreamer_core::rng::Rng;

/// An action family of the grammar.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ActionKind {
    Carry,
    Lift,
    Push,
    Pull,
    Kick,
    Sit,
    PutDown,
    Throw,
    HandOver,
    Rotate,
    NoContact,
}

impl ActionKind {
    /// Every family.
    pub const ALL: [ActionKind; 11] = [
        ActionKind::Carry,
        ActionKind::Lift,
        ActionKind::Push,
        ActionKind::Pull,
        ActionKind::Kick,
        ActionKind::Sit,
        ActionKind::PutDown,
        ActionKind::Throw,
        ActionKind::HandOver,
        ActionKind::Rotate,
        ActionKind::NoContact,
    ];

    /// Its id (`carry`, `put_down`, ...).
    pub fn id(self) -> &'static str {
        match self {
            ActionKind::Carry => "carry",
            ActionKind::Lift => "lift",
            ActionKind::Push => "push",
            ActionKind::Pull => "pull",
            ActionKind::Kick => "kick",
            ActionKind::Sit => "sit",
            ActionKind::PutDown => "put_down",
            ActionKind::Throw => "throw",
            ActionKind::HandOver => "hand_over",
            ActionKind::Rotate => "rotate",
            ActionKind::NoContact => "no_contact",
        }
    }

    /// Whether the family makes sense for a category (by class and size).
    pub fn fits(self, c: &Category) -> bool {
        use ObjectClass::*;
        let liftable = matches!(c.class, HandHeld | TwoHanded | Kickable | Wearable)
            || (c.class == Sittable && c.mass_kg <= 8.0);
        let small = c.size.iter().all(|s| *s <= 0.5) && c.mass_kg <= 5.0;
        match self {
            ActionKind::Carry | ActionKind::Lift | ActionKind::PutDown => liftable,
            ActionKind::Push | ActionKind::Pull => {
                matches!(c.class, Pushable | Sittable | TwoHanded | Kickable)
            }
            ActionKind::Kick => c.class == Kickable || (c.class == TwoHanded && small),
            ActionKind::Sit => c.class == Sittable,
            ActionKind::Throw => small && liftable,
            ActionKind::HandOver => c.class == HandHeld,
            ActionKind::Rotate => matches!(c.class, HandHeld | TwoHanded | Kickable),
            ActionKind::NoContact => true,
        }
    }
}

/// All (category index, family) pairs the grammar can produce, in a fixed order.
pub fn combos() -> Vec<(usize, ActionKind)> {
    let mut out = Vec::new();
    for (i, c) in CATEGORIES.iter().enumerate() {
        for k in ActionKind::ALL {
            if k.fits(c) {
                out.push((i, k));
            }
        }
    }
    out
}

const DIRECTIONS: [(Direction, &str); 4] = [
    (Direction::Forward, "forward"),
    (Direction::Backward, "backward"),
    (Direction::Left, "to the left"),
    (Direction::Right, "to the right"),
];

fn pick<'a, T>(rng: &mut Rng, items: &'a [T]) -> &'a T {
    // `below` is < len for a non-empty slice; fall back to the first item otherwise.
    let i = rng.below(items.len());
    &items[i.min(items.len().saturating_sub(1))]
}

fn hands_for(c: &Category, rng: &mut Rng) -> (Hands, &'static str) {
    match c.class {
        ObjectClass::HandHeld => *pick(
            rng,
            &[
                (Hands::Right, "with the right hand"),
                (Hands::Left, "with the left hand"),
                (Hands::Both, "with both hands"),
            ],
        ),
        _ => (Hands::Both, "with both hands"),
    }
}

fn round1(x: f32) -> f32 {
    (x * 10.0).round() / 10.0
}

/// A prompt and its action script for `kind` on category `c`, drawn from `rng`.
pub fn make(kind: ActionKind, c: &Category, rng: &mut Rng) -> (String, Vec<Action>) {
    let name = c.display_name.to_lowercase();
    let (hands, hands_text) = hands_for(c, rng);
    let (dir, dir_text) = *pick(rng, &DIRECTIONS);
    let dist = round1(rng.range_f32(0.8, 2.0));
    match kind {
        ActionKind::Carry => (
            format!("a person picks up the {name} {hands_text} and carries it {dist} m {dir_text}"),
            vec![
                Action::PickUp {
                    hands,
                    duration_s: None,
                },
                Action::Carry {
                    hands,
                    direction: dir,
                    distance_m: Some(dist),
                    steps: None,
                    duration_s: None,
                },
            ],
        ),
        ActionKind::Lift => {
            let hold = round1(rng.range_f32(0.5, 1.5));
            (
                format!("a person lifts the {name} {hands_text} and holds it for {hold} s"),
                vec![
                    Action::PickUp {
                        hands,
                        duration_s: None,
                    },
                    Action::Hold {
                        hands,
                        duration_s: Some(hold),
                    },
                ],
            )
        }
        ActionKind::PutDown => (
            format!("a person picks up the {name}, walks {dist} m {dir_text} and puts it down"),
            vec![
                Action::PickUp {
                    hands,
                    duration_s: None,
                },
                Action::Walk {
                    direction: dir,
                    pace: None,
                    distance_m: Some(dist),
                    steps: None,
                    duration_s: None,
                },
                Action::PutDown { duration_s: None },
            ],
        ),
        ActionKind::Push | ActionKind::Pull => {
            let d = round1(rng.range_f32(0.5, 1.5));
            let (verb, action) = if kind == ActionKind::Push {
                (
                    "pushes",
                    Action::Push {
                        hands: Hands::Both,
                        direction: Direction::Forward,
                        distance_m: Some(d),
                        duration_s: None,
                    },
                )
            } else {
                (
                    "pulls",
                    Action::Pull {
                        hands: Hands::Both,
                        direction: Direction::Backward,
                        distance_m: Some(d),
                        duration_s: None,
                    },
                )
            };
            (
                format!("a person walks to the {name} and {verb} it {d} m with both hands"),
                vec![Action::Approach { duration_s: None }, action],
            )
        }
        ActionKind::Kick => {
            let (foot, text) = *pick(rng, &[(Side::Right, "right"), (Side::Left, "left")]);
            (
                format!("a person walks up to the {name} and kicks it with the {text} foot"),
                vec![
                    Action::Approach { duration_s: None },
                    Action::Kick {
                        foot,
                        duration_s: None,
                    },
                    Action::Idle { duration_s: 1.0 },
                ],
            )
        }
        ActionKind::Sit => {
            let stay = round1(rng.range_f32(1.0, 2.5));
            (
                format!("a person sits on the {name} for {stay} s and stands up"),
                vec![
                    Action::Approach { duration_s: None },
                    Action::SitOn { duration_s: None },
                    Action::Idle { duration_s: stay },
                    Action::StandUp { duration_s: None },
                ],
            )
        }
        ActionKind::Throw => (
            format!("a person picks up the {name} {hands_text} and throws it {dir_text}"),
            vec![
                Action::PickUp {
                    hands,
                    duration_s: None,
                },
                Action::Throw {
                    hands,
                    direction: dir,
                    distance_m: Some(round1(rng.range_f32(1.0, 3.0))),
                    duration_s: None,
                },
                Action::Idle { duration_s: 1.0 },
            ],
        ),
        ActionKind::HandOver => {
            let (from, to, text) = *pick(
                rng,
                &[
                    (Side::Right, Side::Left, "from the right hand to the left"),
                    (Side::Left, Side::Right, "from the left hand to the right"),
                ],
            );
            let h = Hands::from_side(from);
            (
                format!("a person picks up the {name} and passes it {text}"),
                vec![
                    Action::PickUp {
                        hands: h,
                        duration_s: None,
                    },
                    Action::HandOver {
                        from,
                        to,
                        duration_s: None,
                    },
                    Action::PutDown { duration_s: None },
                ],
            )
        }
        ActionKind::Rotate => {
            let angle = (rng.range_f32(45.0, 180.0) / 15.0).round() * 15.0;
            let (axis, text) = *pick(
                rng,
                &[
                    (Axis::Vertical, "about the vertical"),
                    (Axis::Forward, "about the forward axis"),
                    (Axis::Sideways, "about the sideways axis"),
                ],
            );
            (
                format!("a person lifts the {name} and turns it {angle} degrees {text}"),
                vec![
                    Action::PickUp {
                        hands: Hands::Both,
                        duration_s: None,
                    },
                    Action::Rotate {
                        angle_deg: angle,
                        axis,
                        clockwise: rng.below(2) == 1,
                        duration_s: None,
                    },
                    Action::PutDown { duration_s: None },
                ],
            )
        }
        ActionKind::NoContact => {
            let d = round1(rng.range_f32(1.5, 3.5));
            (
                format!("a person walks {d} m {dir_text} past the {name} without touching it"),
                vec![Action::Walk {
                    direction: dir,
                    pace: None,
                    distance_m: Some(d),
                    steps: None,
                    duration_s: None,
                }],
            )
        }
    }
}
