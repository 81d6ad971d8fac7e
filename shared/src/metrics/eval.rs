//! The motion evaluation suite: action scripts run through the synthesiser and scored with
//! [`super::motion_metrics`] and [`super::check_steps`]. `interdreamer eval motion` prints it and
//! the core's tests hold it to the thresholds.

use serde::{Deserialize, Serialize};

use super::{MotionMetrics, StepCheck, check_steps, motion_metrics};
use crate::body::BodyModel;
use crate::motion::{MotionError, ObjectSpec, Rig, synthesize};
use crate::object::by_id;
use crate::plan::{Action, Plan};

/// The built-in suite: one JSON object a line with `name`, `object` and `actions`.
pub const MOTION_SUITE_JSONL: &str = include_str!("motion_eval.jsonl");

/// One scripted case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionCase {
    pub name: String,
    /// Catalogue id of the object.
    pub object: String,
    pub actions: Vec<Action>,
}

impl MotionCase {
    /// The case as a plan (as a planner would hand it to the synthesiser).
    pub fn plan(&self) -> Plan {
        let mut plan = Plan::scripted(&self.object, self.actions.clone());
        plan.rewritten = self.name.clone();
        plan
    }
}

/// Parses a suite in the JSONL format of [`MOTION_SUITE_JSONL`].
pub fn parse_suite(jsonl: &str) -> Result<Vec<MotionCase>, MotionError> {
    jsonl
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| {
            serde_json::from_str(l)
                .map_err(|e| MotionError::Plan(format!("suite line {}: {e}", i + 1)))
        })
        .collect()
}

/// The built-in suite.
pub fn motion_suite() -> Result<Vec<MotionCase>, MotionError> {
    parse_suite(MOTION_SUITE_JSONL)
}

/// Scores for one case.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CaseReport {
    pub name: String,
    pub object: String,
    pub steps: usize,
    pub metrics: MotionMetrics,
    pub checks: Vec<StepCheck>,
}

/// Totals over the suite.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SuiteSummary {
    pub cases: usize,
    pub multi_step_cases: usize,
    pub frames: usize,
    /// Skating over all foot-frame pairs of all cases.
    pub foot_skating_ratio: f32,
    /// The worst case's skating ratio.
    pub worst_case_skating_ratio: f32,
    pub max_foot_penetration_m: f32,
    pub frames_foot_below_1cm: usize,
    pub joint_limit_violations: usize,
    pub mean_jerk: f32,
    /// The fastest joint turn of any case (rad/s).
    pub max_joint_turn_rad_per_s: f32,
    pub step_checks: usize,
    pub step_checks_passed: usize,
}

/// The whole evaluation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MotionEvalReport {
    pub seed: u64,
    pub summary: SuiteSummary,
    pub cases: Vec<CaseReport>,
}

/// Runs every case with `seed` and scores it.
pub fn evaluate_motion(
    rig: &Rig,
    body: Option<&BodyModel>,
    cases: &[MotionCase],
    seed: u64,
) -> Result<MotionEvalReport, MotionError> {
    let mut reports = Vec::with_capacity(cases.len());
    let (mut skate_weighted, mut pairs) = (0.0f64, 0usize);
    let mut jerk_weighted = 0.0f64;
    for case in cases {
        let category = by_id(&case.object).ok_or_else(|| {
            MotionError::Plan(format!("{}: unknown object {:?}", case.name, case.object))
        })?;
        let object = ObjectSpec::from_category(category);
        let plan = case.plan();
        let motion = synthesize(&plan, rig, &object, seed)?;
        let metrics = motion_metrics(rig, body, &motion);
        let checks = check_steps(rig, &plan, &object, &motion);
        let n = metrics.frames.saturating_sub(1) * 2;
        skate_weighted += f64::from(metrics.foot_skating_ratio) * n as f64;
        pairs += n;
        jerk_weighted += f64::from(metrics.mean_jerk) * metrics.frames as f64;
        reports.push(CaseReport {
            name: case.name.clone(),
            object: case.object.clone(),
            steps: case.actions.len(),
            metrics,
            checks,
        });
    }
    let frames: usize = reports.iter().map(|r| r.metrics.frames).sum();
    let summary = SuiteSummary {
        cases: reports.len(),
        multi_step_cases: reports.iter().filter(|r| r.steps > 1).count(),
        frames,
        foot_skating_ratio: if pairs == 0 {
            0.0
        } else {
            (skate_weighted / pairs as f64) as f32
        },
        worst_case_skating_ratio: reports
            .iter()
            .map(|r| r.metrics.foot_skating_ratio)
            .fold(0.0, f32::max),
        max_foot_penetration_m: reports
            .iter()
            .map(|r| r.metrics.max_foot_penetration_m)
            .fold(0.0, f32::max),
        frames_foot_below_1cm: reports
            .iter()
            .map(|r| r.metrics.frames_foot_below_1cm)
            .sum(),
        joint_limit_violations: reports
            .iter()
            .map(|r| r.metrics.joint_limit_violations)
            .sum(),
        mean_jerk: if frames == 0 {
            0.0
        } else {
            (jerk_weighted / frames as f64) as f32
        },
        max_joint_turn_rad_per_s: reports
            .iter()
            .map(|r| r.metrics.max_joint_turn_rad_per_s)
            .fold(0.0, f32::max),
        step_checks: reports.iter().map(|r| r.checks.len()).sum(),
        step_checks_passed: reports
            .iter()
            .map(|r| r.checks.iter().filter(|c| c.passed).count())
            .sum(),
    };
    Ok(MotionEvalReport {
        seed,
        summary,
        cases: reports,
    })
}
