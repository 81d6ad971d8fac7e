//! Scoring planners on evaluation lines (the paper's Table 2 columns: Q1/Q2 accuracy, and the
//! same over unambiguous lines, marked *).
//!
//! Line format (JSON Lines): `{"text": "...", "object": ["boxsmall","smallbox"],
//! "parts": [["right_hand"]], "ambiguous": false}`; `object` lists the category ids that count as
//! correct and `parts` the first-contact part sets that count (each compared as a set). A line
//! about the body alone, touching nothing, has `"object": [null]` and `"parts": [[]]`.

use serde::{Deserialize, Serialize};

use super::PlanError;
use super::types::{BodyPart, Plan};

/// One evaluation line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EvalLine {
    pub text: String,
    /// Category ids that count as correct; `null` is "no object".
    pub object: Vec<Option<String>>,
    /// Part sets that count as correct.
    pub parts: Vec<Vec<BodyPart>>,
    /// The text itself leaves the answer open.
    pub ambiguous: bool,
}

/// Reads JSON Lines; blank lines and lines starting with `#` or `//` are skipped.
pub fn parse_eval_jsonl(data: &str) -> Result<Vec<EvalLine>, PlanError> {
    let mut out = Vec::new();
    for (n, line) in data.lines().enumerate() {
        let l = line.trim();
        if l.is_empty() || l.starts_with('#') || l.starts_with("//") {
            continue;
        }
        let e: EvalLine = serde_json::from_str(l).map_err(|err| PlanError::EvalData {
            line: n + 1,
            reason: err.to_string(),
        })?;
        if e.object.is_empty() || e.parts.is_empty() {
            return Err(PlanError::EvalData {
                line: n + 1,
                reason: "object and parts must list at least one answer".to_string(),
            });
        }
        // Without an object nothing is touched; an object may be untouched too (jumped over).
        let no_object = e.object.iter().any(Option::is_none);
        let no_parts = e.parts.iter().any(Vec::is_empty);
        if no_object && !no_parts {
            return Err(PlanError::EvalData {
                line: n + 1,
                reason: "the object null goes with an empty part set".to_string(),
            });
        }
        out.push(e);
    }
    Ok(out)
}

/// The four scores (fractions in [0, 1]). Starred scores are 0 when no line is unambiguous.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EvalScores {
    pub n: usize,
    pub n_unambiguous: usize,
    pub q1_acc: f64,
    pub q1_acc_star: f64,
    pub q2_acc: f64,
    pub q2_acc_star: f64,
    /// Lines the planner answered with an error instead of a plan.
    #[serde(default)]
    pub hard_errors: usize,
}

/// How one line was answered.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LineResult {
    pub text: String,
    pub predicted_object: Option<String>,
    pub predicted_parts: Vec<BodyPart>,
    pub q1_ok: bool,
    pub q2_ok: bool,
    pub ambiguous: bool,
    /// The planner's error, when it gave no plan (counted as wrong).
    pub error: Option<String>,
}

/// Scores and per-line results.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvalReport {
    pub scores: EvalScores,
    pub lines: Vec<LineResult>,
}

fn same_set(a: &[BodyPart], b: &[BodyPart]) -> bool {
    a.iter().all(|p| b.contains(p)) && b.iter().all(|p| a.contains(p))
}

/// Whether a predicted object and part set answer `line` correctly: (Q1, Q2).
/// Whether a plan's object (`None`: no object) and first-contact parts are right for `line`.
pub fn judge(line: &EvalLine, object: Option<&str>, parts: &[BodyPart]) -> (bool, bool) {
    let q1 = line.object.iter().any(|o| o.as_deref() == object);
    let q2 = line.parts.iter().any(|set| same_set(set, parts));
    (q1, q2)
}

/// Runs `planner` on every line and scores it. A planner error counts as wrong on both questions.
pub fn evaluate<F>(lines: &[EvalLine], mut planner: F) -> EvalReport
where
    F: FnMut(&str) -> Result<Plan, PlanError>,
{
    let mut results = Vec::with_capacity(lines.len());
    for line in lines {
        let r = match planner(&line.text) {
            Ok(plan) => {
                let (q1, q2) = judge(line, plan.object.as_deref(), &plan.body_parts);
                LineResult {
                    text: line.text.clone(),
                    predicted_object: plan.object,
                    predicted_parts: plan.body_parts,
                    q1_ok: q1,
                    q2_ok: q2,
                    ambiguous: line.ambiguous,
                    error: None,
                }
            }
            Err(e) => LineResult {
                text: line.text.clone(),
                predicted_object: None,
                predicted_parts: Vec::new(),
                q1_ok: false,
                q2_ok: false,
                ambiguous: line.ambiguous,
                error: Some(e.to_string()),
            },
        };
        results.push(r);
    }
    EvalReport {
        scores: scores_of(&results),
        lines: results,
    }
}

/// The four scores of a set of judged lines.
pub fn scores_of(results: &[LineResult]) -> EvalScores {
    let frac = |num: usize, den: usize| {
        if den == 0 {
            0.0
        } else {
            num as f64 / den as f64
        }
    };
    let n = results.len();
    let unamb: Vec<&LineResult> = results.iter().filter(|r| !r.ambiguous).collect();
    EvalScores {
        n,
        n_unambiguous: unamb.len(),
        q1_acc: frac(results.iter().filter(|r| r.q1_ok).count(), n),
        q1_acc_star: frac(unamb.iter().filter(|r| r.q1_ok).count(), unamb.len()),
        q2_acc: frac(results.iter().filter(|r| r.q2_ok).count(), n),
        q2_acc_star: frac(unamb.iter().filter(|r| r.q2_ok).count(), unamb.len()),
        hard_errors: results.iter().filter(|r| r.error.is_some()).count(),
    }
}

/// Parses `data` (JSON Lines) and scores `planner` on it.
pub fn evaluate_jsonl<F>(data: &str, planner: F) -> Result<EvalReport, PlanError>
where
    F: FnMut(&str) -> Result<Plan, PlanError>,
{
    Ok(evaluate(&parse_eval_jsonl(data)?, planner))
}
