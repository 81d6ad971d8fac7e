//! The planner's error type: bad input text, invalid plans and untrustworthy LLM answers.

use thiserror::Error;

/// Everything that can go wrong while planning, validating a plan or reading an LLM's answer.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PlanError {
    /// The text is empty or only whitespace.
    #[error("the description is empty: describe a person interacting with an object")]
    Empty,
    /// The text is longer than [`super::MAX_TEXT_CHARS`] characters.
    #[error("the description has {chars} characters; at most {max} are allowed")]
    TooLong { chars: usize, max: usize },
    /// The text does not describe a person acting (a greeting, a question, gibberish, another language).
    #[error("the text does not describe a person acting: {0}")]
    NotADescription(String),
    /// An object category id that is not in the catalogue.
    #[error("unknown object category `{0}`")]
    UnknownCategory(String),
    /// A body part id that is not one of the nine the planner can name.
    #[error("unknown body part `{0}`")]
    UnknownBodyPart(String),
    /// A step of the action script is malformed or out of range.
    #[error("action {index}: {reason}")]
    InvalidAction { index: usize, reason: String },
    /// The plan breaks a rule other than the above (version, empty lists, text lengths).
    #[error("invalid plan: {0}")]
    InvalidPlan(String),
    /// The LLM's answer is not one strict JSON object of the expected shape.
    #[error("the LLM response is not a valid plan: {0}")]
    LlmResponse(String),
    /// The LLM's answer is larger than [`super::llm::MAX_RESPONSE_BYTES`].
    #[error("the LLM response has {bytes} bytes; at most {max} are accepted")]
    ResponseTooLarge { bytes: usize, max: usize },
    /// A line of an evaluation file could not be read.
    #[error("evaluation data, line {line}: {reason}")]
    EvalData { line: usize, reason: String },
}
