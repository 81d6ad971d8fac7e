//! The page's quality check of a generated sequence: the same gates and step outcomes as the
//! CLI's summary line. The worker measures it; the page publishes it on `<body>`.

use interdreamer_core::body::BodyModel;
use interdreamer_core::object::ObjectModel;
use interdreamer_core::pipeline;
use interdreamer_core::plan::Plan;

use super::dom;

/// The outcome of the check, as the worker sends it.
pub struct Assessment {
    /// `ok`, `fail` or `unavailable`.
    pub verdict: String,
    /// The failures as a JSON array, as `interdreamer generate` prints them.
    pub failures: String,
    /// The status phrase.
    pub phrase: String,
}

/// The quality gates and step outcomes of a generated sequence.
pub fn assess(
    body: &BodyModel,
    object: Option<&ObjectModel>,
    plan: &Plan,
    generated: &pipeline::Generated,
) -> Assessment {
    let metrics = match pipeline::score(body, object, generated) {
        Ok(m) => m,
        Err(e) => {
            return Assessment {
                verdict: "unavailable".into(),
                failures: "[]".into(),
                phrase: format!("quality not measured: {e}"),
            };
        }
    };
    let quality = pipeline::quality(body, object, plan, generated, &metrics);
    Assessment {
        verdict: if quality.ok { "ok" } else { "fail" }.into(),
        failures: serde_json::to_string(&quality.failures()).unwrap_or_else(|_| "[]".into()),
        phrase: crate::quality_view::status_phrase(&quality),
    }
}

/// Sets `data-quality` (`ok`, `fail` or `unavailable`) and, when measured,
/// `data-quality-failures`.
pub fn publish(verdict: &str, failures: &str) {
    dom::set_body_data("quality", verdict);
    if verdict != "unavailable" {
        dom::set_body_data("qualityFailures", failures);
    }
}
