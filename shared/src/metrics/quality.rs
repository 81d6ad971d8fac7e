//! Per-sequence quality gates: the worst of each interaction measure in one sequence against a
//! limit, and every step's outcome, so that one bad sequence fails where an average over many
//! would hide it.

use serde::Serialize;

use super::interaction::InteractionMetrics;
use super::outcomes::Outcome;

/// Hold contact distance, 95th percentile over the hold frames (mm).
pub const HOLD_P95_LIMIT_MM: f32 = 30.0;
/// The worst [`super::interaction::HOLD_WINDOW_FRAMES`]-frame window of hold contact (mm).
pub const HOLD_WINDOW_LIMIT_MM: f32 = 50.0;
/// Pene. of the sequence (percent of object samples inside the body, mean over frames).
pub const PENE_LIMIT_PCT: f32 = 1.0;
/// The deepest body vertex inside the object (mm).
pub const BODY_IN_OBJECT_LIMIT_MM: f32 = 20.0;
/// How far a grip may slide over the object during a hold (mm).
pub const GRIP_SLIDE_LIMIT_MM: f32 = 50.0;

/// One measure of a sequence against its limit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Gate {
    /// What is measured (a stable id: `hold_p95_mm`, `floating_frames`, ...).
    pub name: &'static str,
    pub value: f32,
    /// The largest value that passes.
    pub limit: f32,
    pub ok: bool,
    /// Where the value was measured, for people ("left_wrist, frame 120"), when it is one place.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub at: Option<String>,
}

/// Whether a sequence holds and does what its text says.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Quality {
    pub gates: Vec<Gate>,
    pub outcomes: Vec<Outcome>,
    /// Every gate and every outcome passed.
    pub ok: bool,
}

impl Quality {
    /// The quality of a sequence without an object: no interaction gates, only the `outcomes`
    /// of its steps on the body.
    pub fn body_only(outcomes: Vec<Outcome>) -> Self {
        let ok = outcomes.iter().all(|o| o.ok);
        Self {
            gates: Vec::new(),
            outcomes,
            ok,
        }
    }

    /// The gates of `metrics` and the `outcomes` of the steps.
    pub fn new(metrics: &InteractionMetrics, outcomes: Vec<Outcome>) -> Self {
        let gate = |name, value: f32, limit: f32| Gate {
            name,
            value,
            limit,
            ok: value <= limit,
            at: None,
        };
        let gates = vec![
            gate(
                "hold_p95_mm",
                metrics.hold_gap_p95_m * 1e3,
                HOLD_P95_LIMIT_MM,
            ),
            gate(
                "hold_window_mm",
                metrics.worst_hold_window_m * 1e3,
                HOLD_WINDOW_LIMIT_MM,
            ),
            gate("pene_pct", metrics.penetration_pct, PENE_LIMIT_PCT),
            Gate {
                at: body_in_object_at(metrics),
                ..gate(
                    "body_in_object_mm",
                    metrics.max_body_in_object_m * 1e3,
                    BODY_IN_OBJECT_LIMIT_MM,
                )
            },
            gate(
                "grip_slide_mm",
                metrics.max_grip_slide_m * 1e3,
                GRIP_SLIDE_LIMIT_MM,
            ),
            gate("floating_frames", metrics.floating_frames as f32, 0.0),
        ];
        let ok = gates.iter().all(|g| g.ok) && outcomes.iter().all(|o| o.ok);
        Quality {
            gates,
            outcomes,
            ok,
        }
    }

    /// One line per failed gate or outcome, for people (empty when everything passed).
    pub fn failures(&self) -> Vec<String> {
        let gates = self.gates.iter().filter(|g| !g.ok).map(|g| match &g.at {
            Some(at) => format!("{} {:.2} > {:.2} ({at})", g.name, g.value, g.limit),
            None => format!("{} {:.2} > {:.2}", g.name, g.value, g.limit),
        });
        let outcomes = self.outcomes.iter().filter(|o| !o.ok).map(|o| {
            format!(
                "step {} {}: {} (expected: {})",
                o.step, o.kind, o.measured, o.expected
            )
        });
        gates.chain(outcomes).collect()
    }
}

/// The part and frame of the deepest body vertex inside the object.
fn body_in_object_at(metrics: &InteractionMetrics) -> Option<String> {
    let part = metrics.body_in_object_part?;
    let name = crate::body::JOINT_NAMES.get(part)?;
    let frame = metrics.body_in_object_frame?;
    Some(format!("{name}, frame {frame}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sequence_fails_on_any_gate_or_outcome() {
        let clean = InteractionMetrics::default();
        assert!(Quality::new(&clean, Vec::new()).ok);
        let slipping = InteractionMetrics {
            worst_hold_window_m: 0.062,
            ..InteractionMetrics::default()
        };
        let q = Quality::new(&slipping, Vec::new());
        assert!(!q.ok);
        assert_eq!(q.failures(), ["hold_window_mm 62.00 > 50.00"]);
        let floating = InteractionMetrics {
            floating_frames: 1,
            ..InteractionMetrics::default()
        };
        assert!(!Quality::new(&floating, Vec::new()).ok);
        let hand_inside = InteractionMetrics {
            max_body_in_object_m: 0.031,
            body_in_object_part: Some(20),
            body_in_object_frame: Some(120),
            ..InteractionMetrics::default()
        };
        assert_eq!(
            Quality::new(&hand_inside, Vec::new()).failures(),
            ["body_in_object_mm 31.00 > 20.00 (left_wrist, frame 120)"]
        );
        let kick = Outcome {
            step: 1,
            kind: "kick",
            expected: "rolls at least 1.00 m ahead".into(),
            measured: "0.14 m ahead by frame 90".into(),
            ok: false,
        };
        let q = Quality::new(&clean, vec![kick]);
        assert!(!q.ok);
        assert_eq!(q.failures().len(), 1);
        assert!(
            q.failures()[0].starts_with("step 1 kick: 0.14 m"),
            "{:?}",
            q.failures()
        );
    }
}
