//! Compiles the fingerprint of the committed assets into `MODEL_VERSION`
//! (`INTERDREAMER_ASSETS_FINGERPRINT`, see `src/pipeline/assets_fingerprint.rs`).

#[path = "src/pipeline/assets_fingerprint.rs"]
#[allow(dead_code)]
mod assets_fingerprint;

use std::path::PathBuf;

fn main() {
    // The manifest folder of this run, not the one this script was compiled in: cargo reuses a
    // compiled build script when the workspace moves (another checkout sharing the target
    // folder), and the compile-time path would then name assets that are not there.
    let manifest = std::env::var_os("CARGO_MANIFEST_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")));
    let assets = manifest.join("../static/assets");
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
            if bytes.is_none() {
                println!(
                    "cargo:warning=asset {} is missing: MODEL_VERSION fingerprints it as missing",
                    path.display()
                );
            }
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
