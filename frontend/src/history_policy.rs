//! The rules of the local history of generations, free of the browser: how many entries are
//! kept, which ones a new entry pushes out, how an entry's age reads, and which JavaScript
//! numbers and thumbnails read back from the store are valid.

/// How many generations the local history keeps; adding one more removes the oldest.
pub const KEEP: usize = 50;

/// The largest whole number a JavaScript number holds exactly (`Number.MAX_SAFE_INTEGER`),
/// so the largest seed the history can keep as a number.
pub const MAX_SAFE_INTEGER: u64 = (1 << 53) - 1;

/// The ids to remove so that only the newest `keep` entries stay: the smallest ids beyond the
/// `keep` largest distinct ones, ascending. `ids` may be unsorted and hold duplicates (each
/// id counts once).
pub fn ids_to_prune(ids: &[u32], keep: usize) -> Vec<u32> {
    let mut ids = ids.to_vec();
    ids.sort_unstable();
    ids.dedup();
    let excess = ids.len().saturating_sub(keep);
    ids.truncate(excess);
    ids
}

/// How long ago `created_ms` was at `now_ms` (both milliseconds since the Unix epoch):
/// "just now" under a minute (and for a time in the future or not a number), then whole
/// minutes ("5 min ago"), hours ("3 h ago") and days ("2 d ago"), rounded down.
pub fn describe_age(created_ms: f64, now_ms: f64) -> String {
    const MINUTE_MS: f64 = 60_000.0;
    const HOUR_MS: f64 = 60.0 * MINUTE_MS;
    const DAY_MS: f64 = 24.0 * HOUR_MS;
    let age = now_ms - created_ms;
    if age.is_nan() || age < MINUTE_MS {
        return "just now".to_string();
    }
    // `as` saturates, so an infinite age reads as a very large number of days.
    if age < HOUR_MS {
        format!("{} min ago", (age / MINUTE_MS).floor() as u64)
    } else if age < DAY_MS {
        format!("{} h ago", (age / HOUR_MS).floor() as u64)
    } else {
        format!("{} d ago", (age / DAY_MS).floor() as u64)
    }
}

/// `value` as a whole number in `0..=max`, or `None` when it is fractional, negative, too large
/// or not a number (how a number read back from the store is checked).
pub fn whole_number(value: f64, max: u64) -> Option<u64> {
    let max = max.min(MAX_SAFE_INTEGER);
    // `max` is at most 2^53 - 1, so it converts to f64 exactly.
    if value.is_finite() && value >= 0.0 && value.fract() == 0.0 && value <= max as f64 {
        Some(value as u64)
    } else {
        None
    }
}

/// Whether `url` may be kept and shown as an entry's thumbnail: a base64 JPEG or PNG data URL
/// (what `canvas.toDataURL` gives), never a link to somewhere else.
pub fn is_thumbnail_url(url: &str) -> bool {
    ["data:image/jpeg;base64,", "data:image/png;base64,"]
        .iter()
        .any(|prefix| url.len() > prefix.len() && url.starts_with(prefix))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pruning_removes_the_smallest_ids_beyond_the_kept_ones() {
        let ids: Vec<u32> = (1..=53).collect();
        assert_eq!(ids_to_prune(&ids, KEEP), vec![1, 2, 3]);
        assert_eq!(ids_to_prune(&ids, 52), vec![1]);
        assert_eq!(ids_to_prune(&ids, 0), ids);
    }

    #[test]
    fn pruning_handles_unsorted_and_duplicate_ids() {
        assert_eq!(ids_to_prune(&[9, 2, 7, 4, 11], 3), vec![2, 4]);
        // 5 and 9 appear twice but are one entry each: 4 distinct ids, 2 kept.
        assert_eq!(ids_to_prune(&[5, 9, 5, 1, 9, 3], 2), vec![1, 3]);
        // Gaps (from deleted entries) do not matter, only the order.
        assert_eq!(ids_to_prune(&[100, 3, u32::MAX, 40], 2), vec![3, 40]);
    }

    #[test]
    fn pruning_keeps_everything_when_there_is_room() {
        assert!(ids_to_prune(&[], KEEP).is_empty());
        assert!(ids_to_prune(&[3, 1, 2], 3).is_empty());
        assert!(ids_to_prune(&[3, 1, 2], 10).is_empty());
        assert!(ids_to_prune(&[7, 7, 7, 7], 1).is_empty());
        let fifty: Vec<u32> = (1..=50).rev().collect();
        assert!(ids_to_prune(&fifty, KEEP).is_empty());
    }

    #[test]
    fn ages_read_in_the_largest_whole_unit() {
        let now = 1_700_000_000_000.0;
        let minute = 60_000.0;
        let hour = 60.0 * minute;
        let day = 24.0 * hour;
        let cases = [
            (0.0, "just now"),
            (59_999.0, "just now"),
            (minute, "1 min ago"),
            (5.0 * minute + 30_000.0, "5 min ago"),
            (hour - 1.0, "59 min ago"),
            (hour, "1 h ago"),
            (23.0 * hour + 59.0 * minute, "23 h ago"),
            (day, "1 d ago"),
            (45.0 * day + 3.0 * hour, "45 d ago"),
        ];
        for (age, expected) in cases {
            assert_eq!(describe_age(now - age, now), expected, "age {age} ms");
        }
    }

    #[test]
    fn future_or_invalid_times_read_as_just_now() {
        let now = 1_700_000_000_000.0;
        assert_eq!(describe_age(now + 5.0 * 60_000.0, now), "just now");
        assert_eq!(describe_age(f64::NAN, now), "just now");
        assert_eq!(describe_age(now, f64::NAN), "just now");
        assert_eq!(describe_age(f64::INFINITY, now), "just now");
    }

    #[test]
    fn whole_numbers_are_checked_against_their_range() {
        assert_eq!(whole_number(0.0, 10), Some(0));
        assert_eq!(whole_number(10.0, 10), Some(10));
        assert_eq!(whole_number(11.0, 10), None);
        assert_eq!(whole_number(-1.0, 10), None);
        assert_eq!(whole_number(2.5, 10), None);
        assert_eq!(whole_number(f64::NAN, 10), None);
        assert_eq!(whole_number(f64::INFINITY, u64::MAX), None);
        let largest = MAX_SAFE_INTEGER as f64;
        assert_eq!(whole_number(largest, u64::MAX), Some(MAX_SAFE_INTEGER));
        // 2^53 is past the exact range even though the cap asked for is larger.
        assert_eq!(whole_number(largest + 1.0, u64::MAX), None);
        assert_eq!(
            whole_number(f64::from(u32::MAX), u64::from(u32::MAX)),
            Some(u64::from(u32::MAX))
        );
    }

    #[test]
    fn thumbnails_are_image_data_urls_only() {
        assert!(is_thumbnail_url("data:image/jpeg;base64,/9j/4AAQ"));
        assert!(is_thumbnail_url("data:image/png;base64,iVBORw0KGgo="));
        for bad in [
            "",
            "data:,",
            "data:image/png;base64,",
            "data:image/svg+xml;base64,PHN2Zz4=",
            "data:text/html;base64,PGI+",
            "https://example.com/a.png",
            "javascript:alert(1)",
            " data:image/png;base64,iVBORw0KGgo=",
        ] {
            assert!(!is_thumbnail_url(bad), "{bad:?}");
        }
    }
}
