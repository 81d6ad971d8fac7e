//! Loading the committed assets (`static/assets/`): the body and the catalogue's object meshes.

use std::path::{Path, PathBuf};

use anyhow::Context;
use interdreamer_core::body::BodyModel;
use interdreamer_core::object::ObjectModel;

/// The asset folder of this checkout (`<workspace>/static/assets`), found from the crate's
/// manifest directory at build time. The binary takes `--assets` to override it.
pub fn default_assets_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join("static")
        .join("assets")
}

/// Reads `DIR/body.bin`.
pub fn load_body(dir: &Path) -> anyhow::Result<BodyModel> {
    let path = dir.join("body.bin");
    let bytes = std::fs::read(&path).with_context(|| format!("reading {}", path.display()))?;
    BodyModel::from_bytes(&bytes).with_context(|| format!("decoding {}", path.display()))
}

/// Reads `DIR/objects/<id>.idob`.
pub fn load_object(dir: &Path, id: &str) -> anyhow::Result<ObjectModel> {
    let path = dir.join("objects").join(format!("{id}.idob"));
    let bytes = std::fs::read(&path).with_context(|| format!("reading {}", path.display()))?;
    ObjectModel::builtin(id, &bytes).with_context(|| format!("decoding {}", path.display()))
}
