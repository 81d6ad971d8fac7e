//! Compiles the fingerprint of the committed assets into `MODEL_VERSION`
//! (`INTERDREAMER_ASSETS_FINGERPRINT`, see `src/pipeline/assets_fingerprint.rs`).

#[path = "src/pipeline/assets_fingerprint.rs"]
#[allow(dead_code)]
mod assets_fingerprint;

use std::path::Path;

fn main() {
    let assets = Path::new(env!("CARGO_MANIFEST_DIR")).join("../static/assets");
    let objects = assets.join(assets_fingerprint::OBJECTS_DIR);
    println!("cargo:rerun-if-changed={}", objects.display());
    let object_files = std::fs::read_dir(&objects)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned());
    let names = assets_fingerprint::versioned_names(object_files);
    let files: Vec<(String, Option<Vec<u8>>)> = names
        .into_iter()
        .map(|name| {
            let path = assets.join(&name);
            println!("cargo:rerun-if-changed={}", path.display());
            let bytes = std::fs::read(&path).ok();
            (name, bytes)
        })
        .collect();
    let fingerprint = assets_fingerprint::fingerprint(
        files
            .iter()
            .map(|(name, bytes)| (name.as_str(), bytes.as_deref())),
    );
    println!("cargo:rustc-env=INTERDREAMER_ASSETS_FINGERPRINT={fingerprint:016x}");
    println!("cargo:rerun-if-changed=src/pipeline/assets_fingerprint.rs");
}
