//! What the plan card shows: a plan turned into plain display strings (never HTML).

use interdreamer_core::object;
use interdreamer_core::plan::{Action, Plan, PlannerInfo};

/// The plan card's content.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanView {
    /// "Small box (boxsmall)".
    pub object: String,
    /// "left hand, right hand".
    pub contact_parts: String,
    pub rewritten: String,
    /// One line a step: "1. walk — direction: left, distance_m: 2".
    pub steps: Vec<String>,
    pub reasoning: Vec<String>,
    /// "built-in planner", "LLM (model)", or "built-in planner (LLM failed: reason)".
    pub planner: String,
    /// What the planner read differently from the words: "\"hoists\" → pick up".
    pub interpretations: Vec<String>,
    /// What the plan leaves out: "\"on the toolbox\": placing relative to another object".
    pub ignored: Vec<String>,
}

/// A plan parameter as a person would write it: at most two decimals, no trailing zeros. The
/// plan's numbers are `f32`, and serde widens them, so 0.6 came out as 0.6000000238418579.
fn short_number(x: f64) -> String {
    let s = format!("{x:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

fn describe_step(index: usize, action: &Action) -> String {
    let mut fields = Vec::new();
    if let Ok(serde_json::Value::Object(map)) = serde_json::to_value(action) {
        for (key, value) in map {
            if key == "type" {
                continue;
            }
            let shown = match value {
                serde_json::Value::String(s) => s,
                serde_json::Value::Number(n) => match n.as_f64() {
                    Some(x) if n.is_f64() => short_number(x),
                    _ => n.to_string(),
                },
                other => other.to_string(),
            };
            fields.push(format!("{key}: {shown}"));
        }
    }
    let kind = action.kind().replace('_', " ");
    if fields.is_empty() {
        format!("{}. {kind}", index + 1)
    } else {
        format!("{}. {kind} — {}", index + 1, fields.join(", "))
    }
}

impl PlanView {
    pub fn new(plan: &Plan) -> Self {
        let object = match plan.object.as_deref() {
            None => "none (the body moves alone)".to_string(),
            Some(id) => match object::by_id(id) {
                Some(category) => format!("{} ({})", category.display_name, category.id),
                None => id.to_string(),
            },
        };
        let interpretations = plan
            .interpretations
            .iter()
            .map(|i| {
                let meaning = i.meaning.replace('_', " ");
                match i.similarity {
                    Some(s) => format!("\"{}\" → {meaning} (similarity {s:.2})", i.phrase),
                    None => format!("\"{}\" → {meaning}", i.phrase),
                }
            })
            .collect();
        let ignored = plan
            .ignored
            .iter()
            .map(|i| format!("\"{}\": {}", i.phrase, i.reason))
            .collect();
        let contact_parts = plan
            .body_parts
            .iter()
            .map(|p| p.id().replace('_', " "))
            .collect::<Vec<_>>()
            .join(", ");
        let planner = match &plan.planner {
            PlannerInfo::Builtin {
                fallback_reason: None,
            } => "built-in planner".to_string(),
            PlannerInfo::Builtin {
                fallback_reason: Some(reason),
            } => format!("built-in planner (the LLM failed: {reason})"),
            PlannerInfo::Llm { model } => format!("LLM ({model})"),
        };
        Self {
            object,
            contact_parts,
            rewritten: plan.rewritten.clone(),
            steps: plan
                .actions
                .iter()
                .enumerate()
                .map(|(i, a)| describe_step(i, a))
                .collect(),
            reasoning: plan.reasoning.clone(),
            planner,
            interpretations,
            ignored,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use interdreamer_core::plan::plan_builtin;

    #[test]
    fn a_multi_step_plan_reads_in_order_with_parameters() {
        let plan = plan_builtin(
            "a person picks up the small box with both hands, then walks 2 metres to the left",
        )
        .unwrap();
        let view = PlanView::new(&plan);
        assert!(
            view.object.contains("boxsmall") || view.object.contains("smallbox"),
            "{view:?}"
        );
        assert_eq!(view.contact_parts, "left hand, right hand");
        assert_eq!(view.planner, "built-in planner");
        assert!(view.steps.len() >= 2, "{view:?}");
        let pick = view
            .steps
            .iter()
            .position(|s| s.contains("pick up"))
            .unwrap();
        let walk = view
            .steps
            .iter()
            .position(|s| (s.contains("walk") || s.contains("carry")) && s.contains("left"))
            .unwrap();
        assert!(pick < walk, "{view:?}");
        assert!(view.steps[walk].contains('2'), "{view:?}");
        assert!(view.steps[0].starts_with("1. "));
    }

    #[test]
    fn plan_numbers_read_as_written_not_as_widened_f32() {
        let plan = plan_builtin("a person walks to the large box and pushes it 0.6 m").unwrap();
        let view = PlanView::new(&plan);
        let push = view
            .steps
            .iter()
            .find(|s| s.contains("push"))
            .unwrap_or_else(|| panic!("{view:?}"));
        assert!(
            push.contains("distance_m: 0.6,") || push.ends_with("distance_m: 0.6"),
            "{push}"
        );
        assert_eq!(short_number(1.399_999_976_158_142), "1.4");
        assert_eq!(short_number(2.0), "2");
        assert_eq!(short_number(165.0), "165");
        assert_eq!(short_number(-0.001), "0");
    }

    #[test]
    fn fallback_reason_is_shown() {
        let plan = plan_builtin("someone kicks the ball with the left foot")
            .unwrap()
            .with_fallback_reason("timeout after 20.0 s");
        let view = PlanView::new(&plan);
        assert!(view.planner.contains("timeout after 20.0 s"));
        assert_eq!(view.contact_parts, "left foot");
    }
}
