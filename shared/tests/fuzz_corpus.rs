//! Replays the fuzz corpora (`fuzz/corpus/<target>/`, kept from the libFuzzer runs of
//! `docs/reliability.md`) and the inputs that once crashed a parser (`tests/data/fuzz/`) through
//! the fuzz targets' own checks (`fuzz/checks.rs`), on stable Rust, in the regular suite: what
//! the fuzzer found stays fixed.

use std::path::{Path, PathBuf};

use interdreamer_core::object::import_mesh;

#[path = "../../fuzz/checks.rs"]
mod checks;

fn inputs(target: &str) -> Vec<(PathBuf, Vec<u8>)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../fuzz/corpus")
        .join(target);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no corpus for {target}");
    files
        .into_iter()
        .map(|p| {
            let bytes = std::fs::read(&p).unwrap();
            (p, bytes)
        })
        .collect()
}

/// Runs `check` on every input of `target`'s corpus (and `extra`), naming the input that
/// breaks it; returns how many were accepted.
fn replay(target: &str, extra: Vec<(PathBuf, Vec<u8>)>, check: fn(&[u8]) -> bool) -> usize {
    let mut accepted = 0;
    for (path, bytes) in inputs(target).into_iter().chain(extra) {
        match std::panic::catch_unwind(|| check(&bytes)) {
            Ok(ok) => accepted += usize::from(ok),
            Err(_) => panic!("{target}: {} breaks the check", path.display()),
        }
    }
    accepted
}

#[test]
fn sequence_json_corpus() {
    replay("sequence_json", Vec::new(), checks::sequence_json);
}

#[test]
fn llm_response_corpus() {
    let accepted = replay("llm_response", Vec::new(), checks::llm_response);
    // The seeds are good answers: at least those parse.
    assert!(accepted >= 2, "{accepted}");
}

#[test]
fn mesh_import_corpus_and_the_crashes_it_found() {
    // The fuzzer's finds, each a panic in the `gltf` crate and now a clear error: a primitive
    // that names an accessor the file does not have (its validation indexed it), and indices
    // of a float type (its index reader hit `unreachable!`).
    let mut found = Vec::new();
    for (name, says) in [
        ("mesh_missing_accessor.gltf", "accessor"),
        ("mesh_float_indices.gltf", "indices"),
    ] {
        let crash = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data/fuzz")
            .join(name);
        let crash_bytes = std::fs::read(&crash).unwrap();
        let error = import_mesh(&crash_bytes).unwrap_err().to_string();
        assert!(error.contains(says), "{name}: {error}");
        found.push((crash, crash_bytes));
    }
    replay("mesh_import", found, checks::mesh_import);
}

#[test]
fn bvh_import_corpus() {
    replay("bvh_import", Vec::new(), checks::bvh_import);
}

#[test]
fn npz_import_corpus() {
    replay("npz_import", Vec::new(), checks::npz_import);
}

#[test]
fn body_asset_corpus() {
    let decoded = replay("body_asset", Vec::new(), checks::body_asset);
    assert!(
        decoded >= 1,
        "the committed body.bin seed no longer decodes"
    );
}

#[test]
fn contact_maps_corpus() {
    replay("contact_maps", Vec::new(), checks::contact_maps);
}
