//! Replays the fuzz corpora (`fuzz/corpus/<target>/`, kept from the libFuzzer runs of
//! `docs/reliability.md`) and the inputs that once crashed a parser (`tests/data/fuzz/`) through
//! the same parsers and checks as the fuzz targets, on stable Rust, in the regular suite: what
//! the fuzzer found stays fixed.

use std::path::{Path, PathBuf};

use interdreamer_core::body::BodyModel;
use interdreamer_core::dataset::npz::Npz;
use interdreamer_core::motion::import::bvh;
use interdreamer_core::object::import_mesh;
use interdreamer_core::plan::parse_llm_response;
use interdreamer_core::retrieval::ContactMapDb;
use interdreamer_core::sequence::Sequence;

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

fn text(bytes: &[u8]) -> Option<&str> {
    std::str::from_utf8(bytes).ok()
}

#[test]
fn sequence_json_corpus() {
    for (path, bytes) in inputs("sequence_json") {
        if let Some(Ok(sequence)) = text(&bytes).map(Sequence::from_json) {
            let again = Sequence::from_json(&sequence.to_json())
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert_eq!(
                again.fingerprint(),
                sequence.fingerprint(),
                "{}",
                path.display()
            );
        }
    }
}

#[test]
fn llm_response_corpus() {
    let mut accepted = 0;
    for (path, bytes) in inputs("llm_response") {
        if let Some(Ok(plan)) = text(&bytes).map(parse_llm_response) {
            plan.validate()
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            accepted += 1;
        }
    }
    // The seeds are good answers: at least those parse.
    assert!(accepted >= 2, "{accepted}");
}

#[test]
fn mesh_import_corpus_and_the_crashes_it_found() {
    let mut found = inputs("mesh_import");
    // The fuzzer's finds, each a panic in the `gltf` crate and now a clear error: a primitive
    // that names an accessor the file does not have (its validation indexed it), and indices
    // of a float type (its index reader hit `unreachable!`).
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
    for (path, bytes) in found {
        if let Ok((mesh, _)) = import_mesh(&bytes) {
            let n = mesh.positions().len();
            assert!(
                mesh.positions().iter().all(|v| v.is_finite()),
                "{}",
                path.display()
            );
            assert!(
                mesh.triangles().iter().flatten().all(|&i| (i as usize) < n),
                "{}",
                path.display()
            );
        }
    }
}

#[test]
fn bvh_import_corpus() {
    for (_, bytes) in inputs("bvh_import") {
        if let Some(text) = text(&bytes) {
            let _ = bvh::parse(text);
        }
    }
}

#[test]
fn npz_import_corpus() {
    for (path, bytes) in inputs("npz_import") {
        let Ok(mut npz) = Npz::new(&bytes) else {
            continue;
        };
        for key in [
            "poses",
            "trans",
            "obj_angles",
            "obj_trans",
            "v_template",
            "weights",
            "f",
        ] {
            if let Ok(array) = npz.array(key) {
                let len: usize = array.shape.iter().product();
                assert_eq!(array.data.len(), len, "{} {key}", path.display());
            }
        }
    }
}

#[test]
fn body_asset_corpus() {
    let mut decoded = 0;
    for (_, bytes) in inputs("body_asset") {
        decoded += usize::from(BodyModel::from_bytes(&bytes).is_ok());
    }
    assert!(
        decoded >= 1,
        "the committed body.bin seed no longer decodes"
    );
}

#[test]
fn contact_maps_corpus() {
    for (path, bytes) in inputs("contact_maps") {
        if let Ok(db) = ContactMapDb::decode(&bytes) {
            let again = ContactMapDb::decode(&db.encode().unwrap())
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert_eq!(again.fingerprint().ok(), db.fingerprint().ok());
        }
    }
}
