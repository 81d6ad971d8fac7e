//! Timing of the pipeline stages run in the page, for the progress line and `data-stage-times`.

/// Each stage run for one generation, in order, with its time in milliseconds.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StageTimes {
    stages: Vec<(String, f64)>,
}

/// A stage's name as the progress line shows it.
fn label(stage: &str) -> &str {
    match stage {
        "plan" => "planning",
        "object" => "object",
        "models" => "world models",
        "motion" => "motion synthesis",
        "retrieval" => "contact retrieval",
        "interaction" => "world model and refinement",
        other => other,
    }
}

impl StageTimes {
    /// No stages yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Records that `stage` (a short key: `plan`, `object`, `models`, `motion`, `interaction`,
    /// `sequence`) took `ms` milliseconds.
    /// A negative or non-finite time (a clock that went wrong) is recorded as 0.
    pub fn record(&mut self, stage: &str, ms: f64) {
        let ms = if ms.is_finite() { ms.max(0.0) } else { 0.0 };
        self.stages.push((stage.to_string(), ms));
    }

    /// The stages and times, in the order they ran.
    pub fn stages(&self) -> &[(String, f64)] {
        &self.stages
    }

    /// The page's `data-stage-times`: `key:ms` with one decimal, comma separated
    /// (`plan:1.2,motion:8.5`).
    pub fn signal(&self) -> String {
        self.stages
            .iter()
            .map(|(stage, ms)| format!("{stage}:{ms:.1}"))
            .collect::<Vec<_>>()
            .join(",")
    }

    /// The progress line: each finished stage with its time, then `running` (the stage under
    /// way, if any) with an ellipsis.
    pub fn line(&self, running: Option<&str>) -> String {
        let mut parts: Vec<String> = self
            .stages
            .iter()
            .map(|(stage, ms)| format!("{} {ms:.1} ms", label(stage)))
            .collect();
        if let Some(stage) = running {
            parts.push(format!("{}…", label(stage)));
        }
        parts.join(" · ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stages_are_listed_in_order_with_their_times() {
        let mut t = StageTimes::new();
        assert_eq!(t.signal(), "");
        assert_eq!(t.line(Some("plan")), "planning…");
        t.record("plan", 1.234);
        assert_eq!(t.line(Some("object")), "planning 1.2 ms · object…");
        t.record("object", 30.06);
        t.record("motion", 8.5);
        assert_eq!(t.signal(), "plan:1.2,object:30.1,motion:8.5");
        assert_eq!(
            t.line(None),
            "planning 1.2 ms · object 30.1 ms · motion synthesis 8.5 ms"
        );
        assert_eq!(t.stages().len(), 3);
    }

    #[test]
    fn a_broken_clock_records_zero() {
        let mut t = StageTimes::new();
        t.record("plan", f64::NAN);
        t.record("motion", -3.0);
        assert_eq!(t.signal(), "plan:0.0,motion:0.0");
    }
}
