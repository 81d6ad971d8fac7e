//! The live sentence encoder for verbs the lexicon lacks: the committed table is its answer for
//! WordNet's verbs (checked on the sample `distil-verbs` writes), the server reads other words
//! too, and `planner: builtin` stays with the table the page uses.

use std::path::PathBuf;
use std::sync::{Arc, OnceLock};

use interdreamer_core::plan::meaning::{self, MIN_SIMILARITY_BARE, VerbMeanings};
use interdreamer_core::plan::{plan_builtin, plan_builtin_with};
use interdreamer_server::meaning::EncoderMeanings;
use interdreamer_server::planning::{Planner, PlannerChoice};

fn encoder_dir() -> PathBuf {
    if let Ok(dir) = std::env::var("INTERDREAMER_ENCODER_DIR") {
        return PathBuf::from(dir);
    }
    let target = std::env::var("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|_| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target"));
    target.join("encoder/all-MiniLM-L6-v2")
}

/// The encoder, loaded once for all tests of this file.
fn meanings() -> Arc<EncoderMeanings> {
    static M: OnceLock<Arc<EncoderMeanings>> = OnceLock::new();
    M.get_or_init(|| {
        let dir = encoder_dir();
        Arc::new(EncoderMeanings::load(&dir).unwrap_or_else(|e| {
            panic!(
                "{e:#}: run `cargo xtask setup`, which fetches the sentence encoder, or set \
                 INTERDREAMER_ENCODER_DIR to the all-MiniLM-L6-v2 folder"
            )
        }))
    })
    .clone()
}

#[test]
fn the_committed_table_is_the_encoders_answer_on_its_sample() {
    // The core crate's folder `shared/` in this repository (not the one beside it).
    let core = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join("shared");
    let sample = std::fs::read_to_string(core.join("tests/data/verb_meanings_sample.tsv")).unwrap();
    let m = meanings();
    let table = meaning::distilled();
    let mut checked = 0;
    for line in sample.lines().filter(|l| !l.starts_with('#')) {
        let f: Vec<&str> = line.split('\t').collect();
        let [verb, gloss, nearest, similarity] = f.as_slice() else {
            panic!("malformed sample line {line:?}");
        };
        let similarity: f32 = similarity.parse().unwrap();
        let entry = table
            .nearest(verb)
            .unwrap_or_else(|| panic!("{verb} not in the table"));
        assert_eq!(
            (entry.verb.as_str(), entry.similarity),
            (*nearest, similarity)
        );
        let gloss = (!gloss.is_empty()).then_some(*gloss);
        let live = m.nearest_to(verb, gloss).unwrap();
        assert_eq!(live.verb, *nearest, "{verb}: {live:?}");
        // Another machine's float kernels may move the third decimal.
        assert!(
            (live.similarity - similarity).abs() <= 0.002,
            "{verb}: {live:?}"
        );
        checked += 1;
    }
    assert!(checked >= 50, "{checked} sample lines");
}

#[test]
fn the_live_encoder_agrees_with_the_table_on_its_verbs_and_reads_other_words() {
    let m = meanings();
    // A WordNet verb: the same plan either way.
    for text in ["a person hurdles the small box", "someone clomps forward"] {
        assert_eq!(
            plan_builtin_with(text, m.as_ref()).unwrap(),
            plan_builtin(text).unwrap()
        );
    }
    // A word outside WordNet: the table does not know it; the encoder compares it with every
    // known verb and says how near the nearest is.
    let text = "a person zorbles the small box";
    let table_plan = plan_builtin(text).unwrap();
    assert!(!table_plan.ignored[0].reason.contains("nearest step"));
    let live_plan = plan_builtin_with(text, m.as_ref()).unwrap();
    let reason = &live_plan.ignored[0].reason;
    assert!(reason.contains("nearest step"), "{reason}");
    let nearest = m.nearest(text.split(' ').nth(2).unwrap()).unwrap();
    assert!(
        nearest.similarity < MIN_SIMILARITY_BARE && !nearest.close,
        "{nearest:?}"
    );
    // A bare word that is a verb's own form is near enough: the encoder sees through it.
    let jump = m.nearest_to("jump", None).unwrap();
    assert_eq!((jump.verb.as_str(), jump.close), ("jump", true));
    assert!(jump.similarity > MIN_SIMILARITY_BARE, "{jump:?}");
}

#[tokio::test]
async fn auto_reads_with_the_encoder_and_builtin_stays_with_the_pages_table() {
    let planner = Planner::builtin_only().with_encoder(meanings());
    assert!(planner.encoder_loaded());
    let text = "a person zorbles the small box";
    let auto = planner.plan(text, PlannerChoice::Auto).await.unwrap();
    assert!(auto.ignored[0].reason.contains("nearest step"), "{auto:?}");
    let builtin = planner.plan(text, PlannerChoice::Builtin).await.unwrap();
    assert_eq!(builtin, plan_builtin(text).unwrap());
}
