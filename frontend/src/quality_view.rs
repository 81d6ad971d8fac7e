//! How the page words a generated sequence's quality gates and step outcomes
//! ([`interdreamer_core::metrics::Quality`]): one phrase for the status line.

use interdreamer_core::metrics::Quality;

/// "every quality check passed", or how many failed and what.
pub fn status_phrase(quality: &Quality) -> String {
    let failures = quality.failures();
    match failures.len() {
        0 => "every quality check passed".to_string(),
        1 => format!("1 quality check failed: {}", failures[0]),
        n => format!("{n} quality checks failed: {}", failures.join("; ")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use interdreamer_core::metrics::InteractionMetrics;

    #[test]
    fn the_phrase_names_what_failed() {
        let clean = Quality::new(&InteractionMetrics::default(), Vec::new());
        assert_eq!(status_phrase(&clean), "every quality check passed");
        let floating = InteractionMetrics {
            floating_frames: 2,
            max_body_in_object_m: 0.031,
            ..InteractionMetrics::default()
        };
        let phrase = status_phrase(&Quality::new(&floating, Vec::new()));
        assert_eq!(
            phrase,
            "2 quality checks failed: body_in_object_mm 31.00 > 20.00; floating_frames 2.00 > 0.00"
        );
    }
}
