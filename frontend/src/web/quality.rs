//! The page's quality check of a generated sequence: the same gates and step outcomes as the
//! CLI's summary line, published on `<body>` and worded for the status line.

use interdreamer_core::body::BodyModel;
use interdreamer_core::object::ObjectModel;
use interdreamer_core::pipeline;
use interdreamer_core::plan::Plan;

use super::dom;

/// The quality gates and step outcomes of a generated sequence, as the CLI's summary line has
/// them: sets `data-quality` (`ok` or `fail`) and `data-quality-failures` (a JSON array of the
/// failures, as `interdreamer generate` prints them) and returns the status phrase.
pub fn check(
    body: &BodyModel,
    object: Option<&ObjectModel>,
    plan: &Plan,
    generated: &pipeline::Generated,
) -> String {
    let metrics = match pipeline::score(body, object, generated) {
        Ok(m) => m,
        Err(e) => {
            dom::set_body_data("quality", "unavailable");
            return format!("quality not measured: {e}");
        }
    };
    let quality = pipeline::quality(body, object, plan, generated, &metrics);
    dom::set_body_data("quality", if quality.ok { "ok" } else { "fail" });
    let failures = serde_json::to_string(&quality.failures()).unwrap_or_else(|_| "[]".into());
    dom::set_body_data("qualityFailures", &failures);
    crate::quality_view::status_phrase(&quality)
}
