//! The Plan type: JSON round trip, schema shape, validation and the scoring function.

use interdreamer_core::plan::{
    Action, BodyPart, Direction, EvalLine, Hands, PLAN_VERSION, Plan, PlanError, PlannerInfo,
    evaluate, evaluate_jsonl, judge, parse_eval_jsonl, plan_builtin,
};

#[test]
fn json_round_trip_keeps_the_plan() {
    for text in [
        "A person picks up the small box with both hands, walks 2 metres to the left and puts it down.",
        "Someone kicks the yoga ball with the left foot three times.",
        "A person sits on the office chair for 4 seconds, stands up and turns 90 degrees counterclockwise.",
        "The man rolls the exercise ball forward with his right foot.",
    ] {
        let p = plan_builtin(text).expect(text);
        let json = p.to_json(false);
        assert_eq!(Plan::from_json(&json), Ok(p.clone()), "{json}");
        assert_eq!(Plan::from_json(&p.to_json(true)), Ok(p));
    }
}

#[test]
fn json_shape_is_versioned_and_tagged() {
    let p = plan_builtin(
        "A person picks up the small box with the right hand and walks forward 2 metres.",
    )
    .expect("plan");
    let v: serde_json::Value = serde_json::from_str(&p.to_json(false)).expect("json");
    assert_eq!(v["version"], PLAN_VERSION);
    assert_eq!(v["object"], "boxsmall");
    assert_eq!(v["body_parts"], serde_json::json!(["right_hand"]));
    assert_eq!(v["planner"], serde_json::json!({"kind": "builtin"}));
    let walk = v["actions"]
        .as_array()
        .and_then(|a| a.last())
        .expect("steps");
    assert_eq!(
        walk,
        &serde_json::json!({"type": "walk", "direction": "forward", "distance_m": 2.0})
    );
    assert!(v["reasoning"].as_array().is_some_and(|r| !r.is_empty()));
    assert!(
        v["rewritten"]
            .as_str()
            .is_some_and(|s| s.starts_with("a person"))
    );
}

#[test]
fn fallback_reason_is_reported() {
    let p = plan_builtin("A person sits on the stool.")
        .expect("plan")
        .with_fallback_reason("LLM timed out after 10 s");
    let v: serde_json::Value = serde_json::from_str(&p.to_json(false)).expect("json");
    assert_eq!(
        v["planner"],
        serde_json::json!({"kind": "builtin", "fallback_reason": "LLM timed out after 10 s"})
    );
    let llm = PlannerInfo::Llm {
        model: "gpt-4o".to_string(),
    };
    assert_eq!(
        serde_json::to_value(&llm).expect("json"),
        serde_json::json!({"kind": "llm", "model": "gpt-4o"})
    );
}

#[test]
fn validate_catches_bad_plans() {
    let good = plan_builtin("A person lifts the monitor with both hands.").expect("plan");
    assert!(good.validate().is_ok());
    let mut p = good.clone();
    p.object = Some("spaceship".into());
    assert_eq!(
        p.validate(),
        Err(PlanError::UnknownCategory("spaceship".into()))
    );
    let mut p = good.clone();
    p.version = PLAN_VERSION + 1;
    assert!(matches!(p.validate(), Err(PlanError::InvalidPlan(_))));
    let mut p = good.clone();
    p.body_parts = vec![BodyPart::Head, BodyPart::Head];
    assert!(matches!(p.validate(), Err(PlanError::InvalidPlan(_))));
    let mut p = good.clone();
    p.actions = vec![];
    assert!(matches!(p.validate(), Err(PlanError::InvalidPlan(_))));
    let mut p = good.clone();
    p.actions.push(Action::Walk {
        direction: Direction::Left,
        pace: None,
        distance_m: Some(f32::NAN),
        steps: None,
        duration_s: None,
    });
    assert!(matches!(p.validate(), Err(PlanError::InvalidAction { .. })));
    let mut p = good;
    p.actions.push(Action::Walk {
        direction: Direction::Left,
        pace: None,
        distance_m: Some(1.0),
        steps: Some(2),
        duration_s: None,
    });
    assert!(matches!(p.validate(), Err(PlanError::InvalidAction { .. })));
    // Unknown fields in stored JSON are rejected too.
    let json = plan_builtin("A person sits on the stool.")
        .expect("plan")
        .to_json(false);
    let bad = json.replacen('{', "{\"extra\":1,", 1);
    assert!(Plan::from_json(&bad).is_err());
}

#[test]
fn action_kinds_match_their_json_tag() {
    let a = Action::PickUp {
        hands: Hands::Left,
        duration_s: Some(1.5),
    };
    let v = serde_json::to_value(&a).expect("json");
    assert_eq!(v["type"], a.kind());
    assert_eq!(a.duration_s(), Some(1.5));
}

#[test]
fn scoring_counts_ambiguous_lines_apart() {
    let data = r#"{"text": "A person sits on the stool.", "object": ["stool"], "parts": [["pelvis"]], "ambiguous": false}
{"text": "hello", "object": ["stool"], "parts": [["pelvis"]], "ambiguous": false}

{"text": "Someone kicks the ball.", "object": ["basketball","yogaball"], "parts": [["left_foot"],["right_foot"]], "ambiguous": true}
{"text": "A person carries a box.", "object": ["boxtiny"], "parts": [["left_hand"]], "ambiguous": true}"#;
    let r = evaluate_jsonl(data, plan_builtin).expect("parses");
    let s = r.scores;
    assert_eq!((s.n, s.n_unambiguous), (4, 2));
    assert_eq!(s.q1_acc, 0.5);
    assert_eq!(s.q1_acc_star, 0.5);
    assert_eq!(s.q2_acc, 0.5);
    assert_eq!(s.q2_acc_star, 0.5);
    assert!(r.lines[1].error.is_some());
    // Part sets compare as sets.
    let line: EvalLine = parse_eval_jsonl(
        r#"{"text":"x","object":["boxsmall"],"parts":[["left_hand","right_hand"]],"ambiguous":false}"#,
    )
    .expect("line")
    .remove(0);
    assert_eq!(
        judge(
            &line,
            Some("boxsmall"),
            &[BodyPart::RightHand, BodyPart::LeftHand]
        ),
        (true, true)
    );
    assert_eq!(
        judge(&line, Some("boxtiny"), &[BodyPart::RightHand]),
        (false, false)
    );
    // A planner that always fails scores zero.
    let zero = evaluate(&[line], |_| Err(PlanError::Empty)).scores;
    assert_eq!((zero.q1_acc, zero.q2_acc), (0.0, 0.0));
}

#[test]
fn bad_eval_lines_are_errors() {
    assert!(matches!(
        parse_eval_jsonl("{\"text\": \"x\"}"),
        Err(PlanError::EvalData { line: 1, .. })
    ));
    assert!(matches!(
        parse_eval_jsonl(
            "\n{\"text\":\"x\",\"object\":[],\"parts\":[[\"head\"]],\"ambiguous\":false}"
        ),
        Err(PlanError::EvalData { line: 2, .. })
    ));
    assert!(
        parse_eval_jsonl(r#"{"text":"x","object":["a"],"parts":[["tail"]],"ambiguous":false}"#)
            .is_err()
    );
}
