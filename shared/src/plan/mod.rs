//! High-level planning (the paper, Section 3.1): text to object, contact parts, rewrite and action script.
//!
//! - [`plan_builtin`]: the built-in planner (deterministic, no network, runs in the browser too).
//! - [`build_llm_prompt`] / [`parse_llm_response`]: the pure halves of the LLM path; the server does
//!   the HTTP call and falls back to the built-in planner ([`Plan::with_fallback_reason`]).
//! - [`evaluate`] and friends: Q1/Q2 accuracy on evaluation lines.
//!
//! The built-in planner in layers, each using only those above it: `lexicon` (words and their
//! meanings; verbs come from the action families), `text` (tokens and lemmas), `meaning` (verbs the lexicon lacks, by meaning), `mentions` (object
//! phrases), `params` (numbers, directions, named body parts), `parse` (verbs, clauses, events),
//! `kind` (what each event does), `choice` (the object and first-contact parts), `script` (the
//! steps, written by each event's action family), and `builtin`, which runs them in order.

mod action;
pub(crate) mod activity;
pub(crate) mod builtin;
pub(crate) mod choice;
mod error;
pub(crate) mod kind;
pub(crate) mod lexicon;
pub mod llm;
pub mod meaning;
pub(crate) mod mentions;
pub(crate) mod params;
pub(crate) mod parse;
pub mod score;
pub(crate) mod script;
mod text;
mod types;

pub use builtin::{check_text, plan_builtin, plan_builtin_with};
pub use meaning::{Nearest, VerbMeanings};

/// One step in plain motion language ("waves with the left hand", "walks forward 2 metres").
pub fn describe_step(action: &Action) -> String {
    script::rewrite(std::slice::from_ref(action))
}
pub use action::{Action, JUMP_OVER_MAX_HEIGHT_M};
pub use error::PlanError;
pub use llm::{ChatMessage, MAX_RESPONSE_BYTES, Role, build_llm_prompt, parse_llm_response};
pub use score::{
    EvalLine, EvalReport, EvalScores, LineResult, evaluate, evaluate_jsonl, judge,
    parse_eval_jsonl, scores_of,
};
pub use types::{
    Axis, BodyPart, Direction, Hands, Ignored, Interpretation, MAX_ACTIONS, MAX_NOTES,
    MAX_REASONING_LINE_CHARS, MAX_REASONING_LINES, MAX_REWRITTEN_CHARS, MAX_TEXT_CHARS, Movement,
    OLDEST_PLAN_VERSION, PLAN_VERSION, Pace, Plan, PlannerInfo, Side,
};
