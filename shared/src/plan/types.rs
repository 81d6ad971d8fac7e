//! The `Plan` (the planner's answer), the names it uses (sides, hands, directions, movements) and
//! its validation; the action script's steps are [`super::Action`].
//!
//! The JSON schema is versioned by [`PLAN_VERSION`]. Directions, turns and sides are in the person's
//! own frame: `forward` is the way the person faces, `left`/`right` are the person's left and right,
//! and `clockwise` is seen from above (looking down the world's −Y axis, Y up).

use serde::{Deserialize, Serialize};

use super::PlanError;
use super::action::{Action, JUMP_OVER_MAX_HEIGHT_M};
use crate::object::catalogue;

/// The version of the `Plan` JSON schema written by this build.
pub const PLAN_VERSION: u32 = 2;

/// The oldest `Plan` version this build still reads (version 1 always names an object).
pub const OLDEST_PLAN_VERSION: u32 = 1;

/// The longest input text the planners accept, in characters (Unicode scalar values).
pub const MAX_TEXT_CHARS: usize = 2000;

/// Most steps an action script may have.
pub const MAX_ACTIONS: usize = 64;

/// Longest `rewritten` text, in characters.
pub const MAX_REWRITTEN_CHARS: usize = 1000;

/// Most reasoning lines, and the longest line in characters.
pub const MAX_REASONING_LINES: usize = 16;
/// See [`MAX_REASONING_LINES`].
pub const MAX_REASONING_LINE_CHARS: usize = 600;

/// The body parts the planner can name; defined with the body model, which maps each to vertices.
pub use crate::body::BodyPart;

/// The person's left or right side (a hand, a foot, a shoulder).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    Left,
    Right,
}

impl Side {
    /// The other side.
    pub fn other(self) -> Side {
        match self {
            Side::Left => Side::Right,
            Side::Right => Side::Left,
        }
    }
}

/// Which hands do something.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Hands {
    Left,
    Right,
    Both,
}

impl Hands {
    /// The body parts these hands are.
    pub fn parts(self) -> Vec<BodyPart> {
        match self {
            Hands::Left => vec![BodyPart::LeftHand],
            Hands::Right => vec![BodyPart::RightHand],
            Hands::Both => vec![BodyPart::LeftHand, BodyPart::RightHand],
        }
    }

    /// One hand.
    pub fn from_side(side: Side) -> Hands {
        match side {
            Side::Left => Hands::Left,
            Side::Right => Hands::Right,
        }
    }
}

/// A walking (or pushing, carrying, throwing) direction in the person's frame at the start of the step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    Forward,
    Backward,
    Left,
    Right,
}

/// A rotation axis for `rotate`, in the person's frame: `vertical` is world Y (spinning the object
/// in place), `forward` is the facing direction (rolling it sideways), `sideways` is the person's
/// left-right axis (tipping it towards or away from the person, e.g. flipping upside down).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Axis {
    #[default]
    Vertical,
    Forward,
    Sideways,
}

/// How fast a walk goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Pace {
    Slow,
    Brisk,
    Jog,
    Run,
}

/// The movements of the body alone that a `move` step performs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Movement {
    Dance,
    Jump,
    Hop,
    JumpingJacks,
    Wave,
    Clap,
    Point,
    Salute,
    Stretch,
    Bow,
    Squat,
    JogInPlace,
    LookAround,
    Punch,
    Kick,
    Shrug,
    SitOnFloor,
    LieOnFloor,
    Crouch,
    Kneel,
}

impl Movement {
    /// Every movement, in schema order.
    pub const ALL: [Movement; 20] = [
        Movement::Dance,
        Movement::Jump,
        Movement::Hop,
        Movement::JumpingJacks,
        Movement::Wave,
        Movement::Clap,
        Movement::Point,
        Movement::Salute,
        Movement::Stretch,
        Movement::Bow,
        Movement::Squat,
        Movement::JogInPlace,
        Movement::LookAround,
        Movement::Punch,
        Movement::Kick,
        Movement::Shrug,
        Movement::SitOnFloor,
        Movement::LieOnFloor,
        Movement::Crouch,
        Movement::Kneel,
    ];

    /// The id in JSON (`jumping_jacks`).
    pub fn id(self) -> &'static str {
        match self {
            Movement::Dance => "dance",
            Movement::Jump => "jump",
            Movement::Hop => "hop",
            Movement::JumpingJacks => "jumping_jacks",
            Movement::Wave => "wave",
            Movement::Clap => "clap",
            Movement::Point => "point",
            Movement::Salute => "salute",
            Movement::Stretch => "stretch",
            Movement::Bow => "bow",
            Movement::Squat => "squat",
            Movement::JogInPlace => "jog_in_place",
            Movement::LookAround => "look_around",
            Movement::Punch => "punch",
            Movement::Kick => "kick",
            Movement::Shrug => "shrug",
            Movement::SitOnFloor => "sit_on_floor",
            Movement::LieOnFloor => "lie_on_floor",
            Movement::Crouch => "crouch",
            Movement::Kneel => "kneel",
        }
    }

    /// Whether only the arms, shoulders or head move, so that it is done sitting or lying as
    /// well as standing (waving from a chair).
    pub fn arms_only(self) -> bool {
        matches!(
            self,
            Movement::Wave
                | Movement::Clap
                | Movement::Point
                | Movement::Salute
                | Movement::Stretch
                | Movement::LookAround
                | Movement::Punch
                | Movement::Shrug
        )
    }

    /// Whether the body ends lower than standing (on the floor, crouched), so that a later step
    /// stands up first.
    pub fn ends_down(self) -> bool {
        matches!(
            self,
            Movement::SitOnFloor | Movement::LieOnFloor | Movement::Crouch | Movement::Kneel
        )
    }
}

/// A phrase the planner did not know word for word, and what it took it to mean.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Interpretation {
    /// The words as written ("hoists").
    pub phrase: String,
    /// What they were taken as: a step type or movement ("pick_up", "wave").
    pub meaning: String,
    /// How close the meaning is, in [0, 1], when the planner measured it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub similarity: Option<f32>,
}

/// A phrase the plan does not act out, and why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ignored {
    /// The words as written ("on the toolbox").
    pub phrase: String,
    /// Why they are not acted out ("placing on another object").
    pub reason: String,
}

/// Most interpretations and ignored phrases a plan lists, and the longest phrase or reason.
pub const MAX_NOTES: usize = 32;

/// Which planner produced a plan.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum PlannerInfo {
    /// The built-in, deterministic planner. `fallback_reason` is set when an LLM was asked first
    /// and failed (timeout, HTTP error, refusal, invalid JSON), e.g. `"timeout after 10 s"`.
    Builtin {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        fallback_reason: Option<String>,
    },
    /// An LLM behind an OpenAI-compatible endpoint; `model` is the model name the server asked.
    Llm { model: String },
}

/// The planner's answer: the paper's three questions plus the action script.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plan {
    /// Schema version; [`PLAN_VERSION`].
    pub version: u32,
    /// Q1: the object category id from the catalogue (e.g. `boxsmall`); `null` when the person
    /// touches no object (dancing, waving, jumping in place).
    pub object: Option<String>,
    /// Q2: the body parts that touch the object FIRST, in canonical order, without repeats;
    /// empty exactly when there is no object.
    pub body_parts: Vec<BodyPart>,
    /// Q3: the text rewritten in plain motion language, e.g. "a person picks up an object with both
    /// hands and walks forward".
    pub rewritten: String,
    /// The action script, in time order.
    pub actions: Vec<Action>,
    /// A short chain of reasoning, one line a step.
    pub reasoning: Vec<String>,
    /// Which planner answered.
    pub planner: PlannerInfo,
    /// Words the planner did not know as written, and what it took them to mean.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub interpretations: Vec<Interpretation>,
    /// Phrases the plan does not act out, and why.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub ignored: Vec<Ignored>,
}

impl Plan {
    /// A plan from an action script alone (no first-contact parts, rewritten text or reasoning),
    /// as the built-in planner's tag: for scripted motion, tests and benchmarks. It is not
    /// [`Self::validate`]d (an empty `body_parts` does not pass).
    pub fn scripted(object: &str, actions: Vec<Action>) -> Plan {
        Plan {
            version: PLAN_VERSION,
            object: Some(object.to_string()),
            body_parts: Vec::new(),
            rewritten: String::new(),
            actions,
            reasoning: Vec::new(),
            planner: PlannerInfo::Builtin {
                fallback_reason: None,
            },
            interpretations: Vec::new(),
            ignored: Vec::new(),
        }
    }

    /// The plan's object id, `""` when it has none.
    pub fn object_id(&self) -> &str {
        self.object.as_deref().unwrap_or("")
    }

    /// Checks the plan against the catalogue, the part list and the action ranges.
    pub fn validate(&self) -> Result<(), PlanError> {
        if !(OLDEST_PLAN_VERSION..=PLAN_VERSION).contains(&self.version) {
            return Err(PlanError::InvalidPlan(format!(
                "version {} is not {OLDEST_PLAN_VERSION} to {PLAN_VERSION}",
                self.version
            )));
        }
        match &self.object {
            Some(object) => {
                let Some(category) = catalogue::by_id(object) else {
                    return Err(PlanError::UnknownCategory(object.clone()));
                };
                if category.size[1] > JUMP_OVER_MAX_HEIGHT_M
                    && let Some(index) = self
                        .actions
                        .iter()
                        .position(|a| matches!(a, Action::JumpOver { .. }))
                {
                    return Err(PlanError::InvalidAction {
                        index,
                        reason: format!(
                            "jump_over needs an object at most {JUMP_OVER_MAX_HEIGHT_M} m high; {object} is {:.2} m",
                            category.size[1]
                        ),
                    });
                }
                // Only a plan whose steps never touch the object ("jumps over the box") has no
                // first contact.
                if self.body_parts.is_empty() && self.actions.iter().any(Action::touches_object) {
                    return Err(PlanError::InvalidPlan("body_parts is empty".to_string()));
                }
            }
            None => {
                if self.version < 2 {
                    return Err(PlanError::InvalidPlan(
                        "a version 1 plan must name an object".to_string(),
                    ));
                }
                if !self.body_parts.is_empty() {
                    return Err(PlanError::InvalidPlan(
                        "a plan without an object has no first-contact body_parts".to_string(),
                    ));
                }
                if let Some((index, a)) = self
                    .actions
                    .iter()
                    .enumerate()
                    .find(|(_, a)| a.needs_object())
                {
                    return Err(PlanError::InvalidAction {
                        index,
                        reason: format!("{} needs an object, and the plan has none", a.kind()),
                    });
                }
            }
        }
        if self.interpretations.len() > MAX_NOTES
            || self.ignored.len() > MAX_NOTES
            || self.interpretations.iter().any(|i| {
                i.phrase.chars().count() > MAX_REASONING_LINE_CHARS
                    || i.meaning.chars().count() > MAX_REASONING_LINE_CHARS
                    || i.similarity.is_some_and(|s| !(0.0..=1.0).contains(&s))
            })
            || self.ignored.iter().any(|i| {
                i.phrase.chars().count() > MAX_REASONING_LINE_CHARS
                    || i.reason.chars().count() > MAX_REASONING_LINE_CHARS
            })
        {
            return Err(PlanError::InvalidPlan(format!(
                "interpretations and ignored allow {MAX_NOTES} entries of \
                 {MAX_REASONING_LINE_CHARS} characters, similarities in [0, 1]"
            )));
        }
        for (i, p) in self.body_parts.iter().enumerate() {
            if self.body_parts[..i].contains(p) {
                return Err(PlanError::InvalidPlan(format!(
                    "body part {} is listed twice",
                    p.id()
                )));
            }
        }
        let chars = self.rewritten.chars().count();
        if self.rewritten.trim().is_empty() || chars > MAX_REWRITTEN_CHARS {
            return Err(PlanError::InvalidPlan(format!(
                "rewritten must have 1 to {MAX_REWRITTEN_CHARS} characters, it has {chars}"
            )));
        }
        if self.actions.is_empty() || self.actions.len() > MAX_ACTIONS {
            return Err(PlanError::InvalidPlan(format!(
                "actions must have 1 to {MAX_ACTIONS} steps, it has {}",
                self.actions.len()
            )));
        }
        for (index, a) in self.actions.iter().enumerate() {
            a.validate()
                .map_err(|reason| PlanError::InvalidAction { index, reason })?;
        }
        if self.reasoning.len() > MAX_REASONING_LINES
            || self
                .reasoning
                .iter()
                .any(|l| l.chars().count() > MAX_REASONING_LINE_CHARS)
        {
            return Err(PlanError::InvalidPlan(format!(
                "reasoning allows {MAX_REASONING_LINES} lines of {MAX_REASONING_LINE_CHARS} characters"
            )));
        }
        match &self.planner {
            PlannerInfo::Llm { model } if model.chars().count() > 200 => Err(
                PlanError::InvalidPlan("the model name is too long".to_string()),
            ),
            PlannerInfo::Builtin {
                fallback_reason: Some(r),
            } if r.chars().count() > MAX_REASONING_LINE_CHARS => Err(PlanError::InvalidPlan(
                "the fallback reason is too long".to_string(),
            )),
            _ => Ok(()),
        }
    }

    /// The same plan, marked as the built-in planner's answer given because the LLM failed.
    pub fn with_fallback_reason(mut self, reason: impl Into<String>) -> Plan {
        let mut reason: String = reason.into();
        if let Some((cut, _)) = reason.char_indices().nth(MAX_REASONING_LINE_CHARS) {
            reason.truncate(cut);
        }
        self.planner = PlannerInfo::Builtin {
            fallback_reason: Some(reason),
        };
        self
    }

    /// The plan as JSON (pretty or compact).
    pub fn to_json(&self, pretty: bool) -> String {
        let r = if pretty {
            serde_json::to_string_pretty(self)
        } else {
            serde_json::to_string(self)
        };
        // Serialising these plain types cannot fail (no maps with non-string keys); fall back to {}.
        r.unwrap_or_else(|_| "{}".to_string())
    }

    /// Reads and validates a plan from JSON.
    pub fn from_json(json: &str) -> Result<Plan, PlanError> {
        let plan: Plan =
            serde_json::from_str(json).map_err(|e| PlanError::InvalidPlan(e.to_string()))?;
        plan.validate()?;
        Ok(plan)
    }
}
