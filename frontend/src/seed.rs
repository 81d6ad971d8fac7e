//! The motion seed the page shows in its seed field: parsing what the user typed, and the
//! "new seed" button's next seed, drawn from the core's seeded generator.

use interdreamer_core::rng::Rng;

/// Seeds the "new seed" button draws are below this, so that they stay exact in a JavaScript
/// number and short enough to read and type.
pub const NEW_SEED_BOUND: u64 = 1_000_000_000;

/// The seed in the seed field's text: a whole number `0..=u64::MAX`, spaces around allowed.
pub fn parse_seed(text: &str) -> Result<u64, String> {
    let text = text.trim();
    if text.is_empty() {
        return Err("enter a seed (a whole number, 0 or more)".to_string());
    }
    text.parse::<u64>()
        .map_err(|_| format!("the seed `{text}` is not a whole number of 0 or more"))
}

/// The seed after `previous`: a draw in `0..NEW_SEED_BOUND` from a generator seeded with
/// `previous`, so that the sequence of "new seed" presses is reproducible. Never `previous`.
pub fn next_seed(previous: u64) -> u64 {
    let mut rng = Rng::new(previous).fork("new seed");
    let bound = usize::try_from(NEW_SEED_BOUND).unwrap_or(usize::MAX);
    let next = rng.below(bound) as u64;
    if next == previous {
        (next + 1) % NEW_SEED_BOUND
    } else {
        next
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_parse_from_whole_numbers_only() {
        assert_eq!(parse_seed("7"), Ok(7));
        assert_eq!(parse_seed("  42 "), Ok(42));
        assert_eq!(parse_seed("18446744073709551615"), Ok(u64::MAX));
        for bad in ["", "  ", "-1", "1.5", "abc", "18446744073709551616", "1e3"] {
            assert!(parse_seed(bad).is_err(), "{bad:?}");
        }
    }

    #[test]
    fn new_seeds_are_reproducible_distinct_and_bounded() {
        assert_eq!(next_seed(1), next_seed(1));
        let mut seen = std::collections::HashSet::new();
        let mut seed = 1;
        for _ in 0..200 {
            let next = next_seed(seed);
            assert_ne!(next, seed);
            assert!(next < NEW_SEED_BOUND);
            seen.insert(next);
            seed = next;
        }
        // A chain of draws does not fall into a short cycle.
        assert_eq!(seen.len(), 200);
        assert!(next_seed(u64::MAX) < NEW_SEED_BOUND);
    }
}
