//! The action script: the steps each event adds, with the state they leave (held, seated, worn),
//! and the object-free rewrite of the finished script.

use super::action::Action;
use super::choice::hands_for;
use super::kind::K;
use super::lexicon::V;
use super::params::PartSpec;
use super::parse::Event;
use super::types::{Direction, Hands, Movement, Pace, Side};

use crate::object::catalogue::Category;

/// What one event said, read once for its family's script.
#[derive(Clone, Copy)]
pub(crate) struct Said<'e> {
    pub e: &'e Event,
    pub k: K,
    pub spec: &'e PartSpec,
    /// The event's target is a landmark, not the object.
    pub landmark: bool,
    pub hands: Hands,
    pub dur: Option<f32>,
    pub dist: Option<f32>,
    pub steps: Option<u32>,
    pub repeat: u32,
}

/// The action script under construction, with the state its steps leave behind.
pub(crate) struct ScriptBuilder<'c> {
    pub(crate) cat: &'c Category,
    pub(crate) out: Vec<Action>,
    pub(crate) held: bool,
    pub(crate) hands: Hands,
    pub(crate) seated: bool,
    pub(crate) worn: bool,
    pub(crate) approached: bool,
}

pub(crate) fn clamp_dist(d: Option<f32>) -> Option<f32> {
    d.filter(|v| v.is_finite() && *v > 0.0)
        .map(|v| v.clamp(0.01, 100.0))
}

pub(crate) fn clamp_dur(d: Option<f32>) -> Option<f32> {
    d.filter(|v| v.is_finite() && *v > 0.0)
        .map(|v| v.clamp(0.01, 600.0))
}

impl<'c> ScriptBuilder<'c> {
    pub(crate) fn new(cat: &'c Category) -> Self {
        Self {
            cat,
            out: Vec::new(),
            held: false,
            hands: Hands::Both,
            seated: false,
            worn: false,
            approached: false,
        }
    }

    pub(crate) fn approach(&mut self) {
        if !self.approached && !self.held && !self.worn {
            if self.seated {
                self.out.push(Action::StandUp { duration_s: None });
                self.seated = false;
            }
            self.out.push(Action::Approach { duration_s: None });
            self.approached = true;
        }
    }

    pub(crate) fn ensure_held(&mut self, hands: Hands) {
        if !self.held {
            self.approach();
            self.out.push(Action::PickUp {
                hands,
                duration_s: None,
            });
            self.held = true;
            self.hands = hands;
        }
    }

    pub(crate) fn stand_if_seated(&mut self) {
        if self.seated {
            self.out.push(Action::StandUp { duration_s: None });
            self.seated = false;
        }
    }

    /// Appends the steps of one event: its family in the action table writes them.
    pub(crate) fn add(&mut self, e: &Event, k: K, spec: &PartSpec, landmark: bool) {
        let p = &e.params;
        let (hands, _) = hands_for(k, spec, self.cat);
        let dist = clamp_dist(p.distance_m);
        let said = Said {
            e,
            k,
            spec,
            landmark,
            hands,
            dur: clamp_dur(p.duration_s),
            dist,
            steps: p.steps.filter(|_| dist.is_none()),
            repeat: p.repeat.unwrap_or(1).clamp(1, 10),
        };
        if let Some(family) = crate::actions::family_planning(k) {
            (family.script)(self, &said);
        }
    }

    /// "lifts the box and ... to the left": a lift with a direction also carries it.
    pub(crate) fn after_lift_move(&mut self, e: &Event) {
        let p = &e.params;
        // A walk that takes the object along ("walks with the box on her head") goes forward.
        let walks = e.v == V::Walk;
        if let Some(direction) = p.direction.or(walks.then_some(Direction::Forward)) {
            self.out.push(Action::Carry {
                hands: self.hands,
                direction,
                distance_m: clamp_dist(p.distance_m),
                steps: p.steps.filter(|_| p.distance_m.is_none()),
                duration_s: None,
            });
        }
    }

    pub(crate) fn finish(self) -> Vec<Action> {
        self.out
    }
}

pub(crate) fn turn_angle(e: &Event) -> (f32, bool) {
    let p = &e.params;
    let cw_from_dir = match p.direction {
        Some(Direction::Left) => Some(false),
        Some(Direction::Right) => Some(true),
        _ => None,
    };
    let clockwise = p.clockwise.or(cw_from_dir).unwrap_or(true);
    let angle = p
        .angle_deg
        .unwrap_or(if p.around || p.direction == Some(Direction::Backward) {
            if e.v == V::Spin { 360.0 } else { 180.0 }
        } else if e.v == V::Spin {
            360.0
        } else {
            90.0
        });
    (angle.clamp(0.0, 3600.0), clockwise)
}

/// A `move` step in plain motion language: "waves with the left hand three times".
pub(crate) fn movement_words(
    m: Movement,
    side: Option<Side>,
    direction: Option<Direction>,
    count: Option<u32>,
) -> String {
    let with = |limb: &str| {
        side.map_or(String::new(), |s| {
            format!(" with the {} {limb}", side_word(s))
        })
    };
    let (hand, foot) = (with("hand"), with("foot"));
    let mut s = match m {
        Movement::Dance => "dances".to_string(),
        Movement::Jump => "jumps".to_string(),
        Movement::Hop => format!(
            "hops on {} foot",
            side.map_or("one".to_string(), |s| format!("the {}", side_word(s)))
        ),
        Movement::JumpingJacks => "does jumping jacks".to_string(),
        Movement::Wave => format!("waves{hand}"),
        Movement::Clap => "claps".to_string(),
        Movement::Point => format!("points forward{hand}"),
        Movement::Salute => format!("salutes{hand}"),
        Movement::Stretch => "stretches the arms overhead".to_string(),
        Movement::Bow => "bows".to_string(),
        Movement::Squat => "squats down and stands up".to_string(),
        Movement::JogInPlace => "jogs in place".to_string(),
        Movement::LookAround => "looks around".to_string(),
        Movement::Punch => format!("punches the air{hand}"),
        Movement::Kick => format!("kicks the air{foot}"),
        Movement::Shrug => "shrugs".to_string(),
        Movement::SitOnFloor => "sits down on the floor".to_string(),
        Movement::LieOnFloor => "lies down on the floor".to_string(),
        Movement::Crouch => "crouches down".to_string(),
        Movement::Kneel => "kneels down".to_string(),
    };
    if let Some(d) = direction {
        s.push(' ');
        s.push_str(dir_words(d));
    }
    match count {
        Some(2) => s.push_str(" twice"),
        Some(c) if c > 2 => s.push_str(&format!(" {c} times")),
        _ => {}
    }
    s
}

pub(crate) fn hands_words(h: Hands) -> &'static str {
    match h {
        Hands::Left => "with the left hand",
        Hands::Right => "with the right hand",
        Hands::Both => "with both hands",
    }
}

pub(crate) fn dir_words(d: Direction) -> &'static str {
    match d {
        Direction::Forward => "forward",
        Direction::Backward => "backward",
        Direction::Left => "to the left",
        Direction::Right => "to the right",
    }
}

pub(crate) fn side_word(s: Side) -> &'static str {
    match s {
        Side::Left => "left",
        Side::Right => "right",
    }
}

pub(crate) fn fmt_num(v: f32) -> String {
    let r = libm::roundf(v * 100.0) / 100.0;
    if (r - libm::roundf(r)).abs() < 1e-6 {
        format!("{}", libm::roundf(r) as i64)
    } else {
        format!("{r}")
    }
}

pub(crate) fn amount(distance_m: Option<f32>, steps: Option<u32>) -> String {
    match (distance_m, steps) {
        (Some(d), _) => format!(
            " {} {}",
            fmt_num(d),
            if (d - 1.0).abs() < 1e-6 {
                "metre"
            } else {
                "metres"
            }
        ),
        (None, Some(1)) => " one step".to_string(),
        (None, Some(s)) => format!(" {s} steps"),
        _ => String::new(),
    }
}

/// The action script as one sentence of plain motion language (HumanML3D style).
pub(crate) fn rewrite(actions: &[Action]) -> String {
    let mut named = false;
    let mut obj = || {
        if named {
            "it"
        } else {
            named = true;
            "an object"
        }
    };
    let mut parts: Vec<String> = Vec::new();
    for a in actions {
        let s = match a {
            Action::Approach { .. } => format!("walks up to {}", obj()),
            Action::PickUp { hands, .. } => match obj() {
                "it" => format!("picks it up {}", hands_words(*hands)),
                o => format!("picks up {o} {}", hands_words(*hands)),
            },
            Action::PutDown { .. } => format!("puts {} down", obj()),
            Action::Hold { hands, duration_s } => match duration_s {
                Some(d) => format!(
                    "holds {} {} for {} seconds",
                    obj(),
                    hands_words(*hands),
                    fmt_num(*d)
                ),
                None => format!("holds {} {}", obj(), hands_words(*hands)),
            },
            Action::Carry {
                direction,
                distance_m,
                steps,
                ..
            } => {
                format!(
                    "carries {} {}{}",
                    obj(),
                    dir_words(*direction),
                    amount(*distance_m, *steps)
                )
            }
            Action::Walk {
                direction,
                pace,
                distance_m,
                steps,
                ..
            } => {
                let verb = match pace {
                    None => "walks",
                    Some(Pace::Slow) => "walks slowly",
                    Some(Pace::Brisk) => "walks briskly",
                    Some(Pace::Jog) => "jogs",
                    Some(Pace::Run) => "runs",
                };
                format!(
                    "{verb} {}{}",
                    dir_words(*direction),
                    amount(*distance_m, *steps)
                )
            }
            Action::Move {
                movement,
                side,
                direction,
                count,
                ..
            } => movement_words(*movement, *side, *direction, *count),
            Action::Turn {
                angle_deg,
                clockwise,
                ..
            } => format!(
                "turns {} degrees {}",
                fmt_num(*angle_deg),
                if *clockwise {
                    "clockwise"
                } else {
                    "counterclockwise"
                }
            ),
            Action::WalkCircle {
                clockwise, laps, ..
            } => {
                let l = laps
                    .filter(|l| (*l - 1.0).abs() > 1e-6)
                    .map_or(String::new(), |l| format!(" {} times", fmt_num(l)));
                format!(
                    "walks in a {} circle{l}",
                    if *clockwise {
                        "clockwise"
                    } else {
                        "counterclockwise"
                    }
                )
            }
            Action::SitOn { .. } => format!("sits down on {}", obj()),
            Action::StandUp { .. } => "stands up".to_string(),
            Action::LieOn { .. } => format!("lies down on {}", obj()),
            Action::StandOn { .. } => format!("steps up onto {}", obj()),
            Action::LeanOn { .. } => format!("leans against {}", obj()),
            Action::JumpOver { .. } => format!("jumps over {}", obj()),
            Action::Kick { foot, .. } => {
                format!("kicks {} with the {} foot", obj(), side_word(*foot))
            }
            Action::Push {
                hands,
                direction,
                distance_m,
                ..
            } => {
                format!(
                    "pushes {} {} {}{}",
                    obj(),
                    dir_words(*direction),
                    hands_words(*hands),
                    amount(*distance_m, None)
                )
            }
            Action::Pull {
                hands, distance_m, ..
            } => {
                format!(
                    "pulls {} {}{}",
                    obj(),
                    hands_words(*hands),
                    amount(*distance_m, None)
                )
            }
            Action::Drag {
                hands,
                direction,
                distance_m,
                ..
            } => {
                format!(
                    "drags {} {} {}{}",
                    obj(),
                    dir_words(*direction),
                    hands_words(*hands),
                    amount(*distance_m, None)
                )
            }
            Action::Roll {
                hands,
                foot,
                direction,
                ..
            } => match (hands, foot) {
                (_, Some(f)) => format!(
                    "rolls {} {} with the {} foot",
                    obj(),
                    dir_words(*direction),
                    side_word(*f)
                ),
                (Some(h), None) => format!(
                    "rolls {} {} {}",
                    obj(),
                    dir_words(*direction),
                    hands_words(*h)
                ),
                (None, None) => format!("rolls {} {}", obj(), dir_words(*direction)),
            },
            Action::LiftOverhead { .. } => format!("lifts {} above the head", obj()),
            Action::Throw { direction, .. } => {
                format!("throws {} {}", obj(), dir_words(*direction))
            }
            Action::Catch { hands, .. } => format!("catches {} {}", obj(), hands_words(*hands)),
            Action::HandOver { from, to, .. } => format!(
                "passes {} from the {} hand to the {} hand",
                obj(),
                side_word(*from),
                side_word(*to)
            ),
            Action::Rotate { angle_deg, .. } => {
                format!("rotates {} by {} degrees", obj(), fmt_num(*angle_deg))
            }
            Action::Shake { .. } => format!("shakes {}", obj()),
            Action::Bounce { .. } => format!("bounces {} on the floor", obj()),
            Action::Touch { hands, .. } => format!("touches {} {}", obj(), hands_words(*hands)),
            Action::Wear { .. } => format!("puts {} on the back", obj()),
            Action::TakeOff { .. } => format!("takes {} off the back", obj()),
            Action::PutOnShoulder { side, .. } => {
                format!("lifts {} onto the {} shoulder", obj(), side_word(*side))
            }
            Action::BalanceOnHead { .. } => format!("balances {} on the head", obj()),
            Action::Sweep { .. } => format!("sweeps {} back and forth over the floor", obj()),
            Action::Idle { duration_s } => {
                format!("stands still for {} seconds", fmt_num(*duration_s))
            }
        };
        parts.push(s);
    }
    let body = match parts.len() {
        0 => "stands still".to_string(),
        1 => parts.concat(),
        n => {
            let head = parts.get(..n - 1).unwrap_or_default().join(", ");
            format!(
                "{head} and then {}",
                parts.last().map_or("", String::as_str)
            )
        }
    };
    let mut s = format!("a person {body}.");
    if let Some((cut, _)) = s.char_indices().nth(super::types::MAX_REWRITTEN_CHARS - 1) {
        s.truncate(cut);
    }
    s
}
