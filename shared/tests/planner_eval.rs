//! The built-in planner's Q1/Q2 scores on the development set and on our own extra set.

use interdreamer_core::plan::{EvalReport, evaluate_jsonl, plan_builtin};

fn report(path: &str) -> EvalReport {
    let full = format!("{}/{path}", env!("CARGO_MANIFEST_DIR"));
    let data = std::fs::read_to_string(&full).unwrap_or_else(|e| panic!("{full}: {e}"));
    let r = evaluate_jsonl(&data, plan_builtin).expect("eval data parses");
    for l in r.lines.iter().filter(|l| !(l.q1_ok && l.q2_ok)) {
        eprintln!(
            "MISS q1={} q2={} amb={} {:?} -> {:?} {:?} {:?}",
            l.q1_ok, l.q2_ok, l.ambiguous, l.text, l.predicted_object, l.predicted_parts, l.error
        );
    }
    eprintln!("{path}: {:?}", r.scores);
    r
}

#[test]
fn dev_set_meets_the_papers_gpt4_figures() {
    let r = report("../../shared/eval/planner_dev.jsonl");
    let s = r.scores;
    assert!(s.n >= 40, "{s:?}");
    assert!(s.q1_acc_star >= 0.997, "{s:?}");
    assert!(s.q2_acc_star >= 0.964, "{s:?}");
    assert!(s.q1_acc >= 0.95, "{s:?}");
    assert!(s.q2_acc >= 0.90, "{s:?}");
}

#[test]
fn extra_set_with_other_wording_scores_well() {
    let r = report("tests/data/planner_extra.jsonl");
    let s = r.scores;
    assert!(s.n >= 80, "{s:?}");
    assert!(s.q1_acc >= 0.95, "{s:?}");
    assert!(s.q2_acc >= 0.90, "{s:?}");
    assert!(s.q1_acc_star >= 0.95, "{s:?}");
    assert!(s.q2_acc_star >= 0.90, "{s:?}");
}
