//! One step of a plan's action script ([`Action`]): its JSON form, its name and duration, what it
//! needs of the object, and the ranges of its numbers.

use serde::{Deserialize, Serialize};

use super::types::{Axis, Direction, Hands, Movement, Pace, Side};

fn is_false(b: &bool) -> bool {
    !*b
}

/// The tallest object a `jump_over` step clears, metres (the catalogue's boxes, balls, stools and
/// low tables; a chair or a tall table is not jumped over).
pub const JUMP_OVER_MAX_HEIGHT_M: f32 = 0.5;

/// One step of the action script. JSON: an object tagged by `"type"`, e.g.
/// `{"type":"walk","direction":"left","distance_m":2.0}`.
///
/// Every step applies to the plan's single object. Optional `duration_s` fields leave the timing to
/// the motion synthesiser when absent. Once picked up (or caught), the object stays held through
/// `walk`, `turn`, `carry`, `rotate`, ... until `put_down`, `throw` or `take_off`.
/// Lengths are metres, angles degrees, durations seconds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum Action {
    /// Walk up to the object and face it, ready to touch it.
    Approach {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f32>,
    },
    /// Grasp the object and lift it off its support.
    PickUp {
        hands: Hands,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f32>,
    },
    /// Put the held object down on the floor (or the nearest support) and let go.
    PutDown {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f32>,
    },
    /// Keep holding the object in place (grasping it first if not yet held).
    Hold {
        hands: Hands,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f32>,
    },
    /// Walk while holding the object (picked up first if not yet held).
    Carry {
        hands: Hands,
        direction: Direction,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        distance_m: Option<f32>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        steps: Option<u32>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f32>,
    },
    /// Walk (keeping hold of a held object). At most one of `distance_m` and `steps` is set;
    /// `pace` is an ordinary walk when absent.
    Walk {
        direction: Direction,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pace: Option<Pace>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        distance_m: Option<f32>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        steps: Option<u32>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f32>,
    },
    /// Turn the body on the spot by `angle_deg` (clockwise seen from above when `clockwise`).
    Turn {
        angle_deg: f32,
        clockwise: bool,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f32>,
    },
    /// Walk around a circle; `laps` of 1 is a full circle.
    WalkCircle {
        clockwise: bool,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        radius_m: Option<f32>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        laps: Option<f32>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f32>,
    },
    /// Sit down on the object (pelvis first).
    SitOn {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f32>,
    },
    /// Stand up from sitting or lying.
    StandUp {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f32>,
    },
    /// Lie down on the object.
    LieOn {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f32>,
    },
    /// Step up and stand on the object.
    StandOn {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f32>,
    },
    /// Lean the back (or the hands) against the object.
    LeanOn {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f32>,
    },
    /// Jump over the object from both feet without touching it (a low object: a box, a ball, a
    /// stool), landing on its far side.
    JumpOver {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f32>,
    },
    /// Kick the object with one foot.
    Kick {
        foot: Side,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f32>,
    },
    /// Push the object along the floor.
    Push {
        hands: Hands,
        direction: Direction,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        distance_m: Option<f32>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f32>,
    },
    /// Pull the object along the floor towards the person (walking backward unless told otherwise).
    Pull {
        hands: Hands,
        direction: Direction,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        distance_m: Option<f32>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f32>,
    },
    /// Drag the object behind the person while walking in `direction`.
    Drag {
        hands: Hands,
        direction: Direction,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        distance_m: Option<f32>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f32>,
    },
    /// Roll the object along the floor with the hands or a foot (exactly one of `hands`, `foot`).
    Roll {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        hands: Option<Hands>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        foot: Option<Side>,
        direction: Direction,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        distance_m: Option<f32>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f32>,
    },
    /// Raise the held object above the head.
    LiftOverhead {
        hands: Hands,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f32>,
    },
    /// Throw the held object; afterwards it is no longer held.
    Throw {
        hands: Hands,
        direction: Direction,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        distance_m: Option<f32>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f32>,
    },
    /// Catch the object; afterwards it is held.
    Catch {
        hands: Hands,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f32>,
    },
    /// Pass the held object from one hand to the other.
    HandOver {
        from: Side,
        to: Side,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f32>,
    },
    /// Rotate the held object by `angle_deg` about `axis`.
    Rotate {
        angle_deg: f32,
        #[serde(default)]
        axis: Axis,
        #[serde(default, skip_serializing_if = "is_false")]
        clockwise: bool,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f32>,
    },
    /// Shake the held object back and forth.
    Shake {
        hands: Hands,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f32>,
    },
    /// Bounce (dribble) a ball on the floor.
    Bounce {
        hands: Hands,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f32>,
    },
    /// Touch, press or work the object with the hands without lifting it (open, type, hit).
    Touch {
        hands: Hands,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f32>,
    },
    /// Put the object on the back (wear a backpack).
    Wear {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f32>,
    },
    /// Take a worn object off the back.
    TakeOff {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f32>,
    },
    /// Lift the object onto a shoulder and keep it there.
    PutOnShoulder {
        side: Side,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f32>,
    },
    /// Balance the object on the head.
    BalanceOnHead {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f32>,
    },
    /// Sweep the object back and forth over the floor (mopping, vacuuming).
    Sweep {
        hands: Hands,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f32>,
    },
    /// A movement of the body alone, touching no object (dance, jump, wave, sit on the floor).
    /// `side` is the hand or foot that leads (the style's own when absent), `direction` where a
    /// jump or hop goes (on the spot when absent), `count` how many times it is done.
    Move {
        #[serde(rename = "move")]
        movement: Movement,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        side: Option<Side>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        direction: Option<Direction>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        count: Option<u32>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        duration_s: Option<f32>,
    },
    /// Stand (or sit) still for `duration_s`.
    Idle { duration_s: f32 },
}

impl Action {
    /// The `"type"` tag of this step, e.g. `"pick_up"`.
    pub fn kind(&self) -> &'static str {
        match self {
            Action::Approach { .. } => "approach",
            Action::PickUp { .. } => "pick_up",
            Action::PutDown { .. } => "put_down",
            Action::Hold { .. } => "hold",
            Action::Carry { .. } => "carry",
            Action::Walk { .. } => "walk",
            Action::Turn { .. } => "turn",
            Action::WalkCircle { .. } => "walk_circle",
            Action::SitOn { .. } => "sit_on",
            Action::StandUp { .. } => "stand_up",
            Action::LieOn { .. } => "lie_on",
            Action::StandOn { .. } => "stand_on",
            Action::LeanOn { .. } => "lean_on",
            Action::JumpOver { .. } => "jump_over",
            Action::Kick { .. } => "kick",
            Action::Push { .. } => "push",
            Action::Pull { .. } => "pull",
            Action::Drag { .. } => "drag",
            Action::Roll { .. } => "roll",
            Action::LiftOverhead { .. } => "lift_overhead",
            Action::Throw { .. } => "throw",
            Action::Catch { .. } => "catch",
            Action::HandOver { .. } => "hand_over",
            Action::Rotate { .. } => "rotate",
            Action::Shake { .. } => "shake",
            Action::Bounce { .. } => "bounce",
            Action::Touch { .. } => "touch",
            Action::Wear { .. } => "wear",
            Action::TakeOff { .. } => "take_off",
            Action::PutOnShoulder { .. } => "put_on_shoulder",
            Action::BalanceOnHead { .. } => "balance_on_head",
            Action::Sweep { .. } => "sweep",
            Action::Move { .. } => "move",
            Action::Idle { .. } => "idle",
        }
    }

    /// The step's duration in seconds, when it has one.
    pub fn duration_s(&self) -> Option<f32> {
        match self {
            Action::Idle { duration_s } => Some(*duration_s),
            Action::Approach { duration_s }
            | Action::PickUp { duration_s, .. }
            | Action::PutDown { duration_s }
            | Action::Hold { duration_s, .. }
            | Action::Carry { duration_s, .. }
            | Action::Walk { duration_s, .. }
            | Action::Turn { duration_s, .. }
            | Action::WalkCircle { duration_s, .. }
            | Action::SitOn { duration_s }
            | Action::StandUp { duration_s }
            | Action::LieOn { duration_s }
            | Action::StandOn { duration_s }
            | Action::LeanOn { duration_s }
            | Action::JumpOver { duration_s }
            | Action::Kick { duration_s, .. }
            | Action::Push { duration_s, .. }
            | Action::Pull { duration_s, .. }
            | Action::Drag { duration_s, .. }
            | Action::Roll { duration_s, .. }
            | Action::LiftOverhead { duration_s, .. }
            | Action::Throw { duration_s, .. }
            | Action::Catch { duration_s, .. }
            | Action::HandOver { duration_s, .. }
            | Action::Rotate { duration_s, .. }
            | Action::Shake { duration_s, .. }
            | Action::Bounce { duration_s, .. }
            | Action::Touch { duration_s, .. }
            | Action::Wear { duration_s }
            | Action::TakeOff { duration_s }
            | Action::PutOnShoulder { duration_s, .. }
            | Action::BalanceOnHead { duration_s }
            | Action::Sweep { duration_s, .. }
            | Action::Move { duration_s, .. } => *duration_s,
        }
    }

    /// Whether the step acts on the plan's object; the others (walking, turning, waiting, moving
    /// the body alone, getting up) need none.
    pub fn needs_object(&self) -> bool {
        !matches!(
            self,
            Action::Walk { .. }
                | Action::Turn { .. }
                | Action::WalkCircle { .. }
                | Action::StandUp { .. }
                | Action::Move { .. }
                | Action::Idle { .. }
        )
    }

    /// Whether the step touches the plan's object: every step that needs one but walking up to
    /// it and jumping over it.
    pub fn touches_object(&self) -> bool {
        self.needs_object() && !matches!(self, Action::Approach { .. } | Action::JumpOver { .. })
    }

    /// Checks every number of the step against its allowed range.
    pub fn validate(&self) -> Result<(), String> {
        fn range(name: &str, v: f32, lo: f32, hi: f32) -> Result<(), String> {
            if v.is_finite() && v >= lo && v <= hi {
                Ok(())
            } else {
                Err(format!("{name} = {v} is outside [{lo}, {hi}]"))
            }
        }
        fn opt(name: &str, v: Option<f32>, lo: f32, hi: f32) -> Result<(), String> {
            v.map_or(Ok(()), |v| range(name, v, lo, hi))
        }
        fn walk_len(distance_m: Option<f32>, steps: Option<u32>) -> Result<(), String> {
            opt("distance_m", distance_m, 0.01, 100.0)?;
            if let Some(s) = steps
                && !(1..=200).contains(&s)
            {
                return Err(format!("steps = {s} is outside [1, 200]"));
            }
            if distance_m.is_some() && steps.is_some() {
                return Err("set distance_m or steps, not both".to_string());
            }
            Ok(())
        }
        match self {
            Action::Idle { duration_s } => range("duration_s", *duration_s, 0.01, 600.0)?,
            _ => opt("duration_s", self.duration_s(), 0.01, 600.0)?,
        }
        match self {
            Action::Carry {
                distance_m, steps, ..
            }
            | Action::Walk {
                distance_m, steps, ..
            } => walk_len(*distance_m, *steps),
            Action::Turn { angle_deg, .. } => range("angle_deg", *angle_deg, 0.0, 3600.0),
            Action::Rotate { angle_deg, .. } => range("angle_deg", *angle_deg, 0.0, 3600.0),
            Action::WalkCircle { radius_m, laps, .. } => {
                opt("radius_m", *radius_m, 0.1, 50.0)?;
                opt("laps", *laps, 0.05, 20.0)
            }
            Action::Push { distance_m, .. }
            | Action::Pull { distance_m, .. }
            | Action::Drag { distance_m, .. }
            | Action::Throw { distance_m, .. } => opt("distance_m", *distance_m, 0.01, 100.0),
            Action::Roll {
                hands,
                foot,
                distance_m,
                ..
            } => {
                if hands.is_some() == foot.is_some() {
                    return Err("roll needs exactly one of hands and foot".to_string());
                }
                opt("distance_m", *distance_m, 0.01, 100.0)
            }
            Action::Move { count, .. } => match count {
                Some(c) if !(1..=50).contains(c) => Err(format!("count = {c} is outside [1, 50]")),
                _ => Ok(()),
            },
            Action::HandOver { from, to, .. } => {
                if from == to {
                    Err("hand_over needs two different hands".to_string())
                } else {
                    Ok(())
                }
            }
            _ => Ok(()),
        }
    }
}
