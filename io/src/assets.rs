//! The committed assets (`static/assets/`): the body, the catalogue's objects and the
//! contact-map database of the interaction retrieval.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use interdreamer_core::body::BodyModel;
use interdreamer_core::object::ObjectModel;
use interdreamer_core::retrieval::ContactMapDb;

use crate::error::{IoError, read};

/// The asset folder of this checkout (`<workspace>/static/assets`), found from this crate's
/// manifest folder at build time; binaries take a flag to override it.
pub fn default_assets_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join("static")
        .join("assets")
}

/// Reads `ASSETS/body.bin`.
pub fn load_body(assets: &Path) -> Result<BodyModel, IoError> {
    let path = assets.join("body.bin");
    BodyModel::from_bytes(&read(&path)?).map_err(|e| IoError::decode(&path, e))
}

/// Reads the catalogue object `id` from `OBJECTS/<id>.idob`.
pub fn load_object(objects: &Path, id: &str) -> Result<ObjectModel, IoError> {
    let path = objects.join(format!("{id}.idob"));
    ObjectModel::builtin(id, &read(&path)?).map_err(|e| IoError::decode(&path, e))
}

/// Reads a contact-map database (`contact_maps.idcm`).
pub fn load_contact_maps(path: &Path) -> Result<ContactMapDb, IoError> {
    let bytes = read(path).map_err(|e| match e {
        IoError::Access { source, .. } if source.kind() == std::io::ErrorKind::NotFound => {
            IoError::Missing(format!(
                "no contact maps at {} (build them with `interdreamer-train retrieval-db`)",
                path.display()
            ))
        }
        other => other,
    })?;
    ContactMapDb::decode(&bytes).map_err(|e| IoError::decode(path, e))
}

/// Catalogue objects of one folder, each read once, on first use.
pub struct ObjectCache {
    dir: PathBuf,
    objects: BTreeMap<String, ObjectModel>,
}

impl ObjectCache {
    /// A cache over the object folder `dir` (`<id>.idob` files).
    pub fn new(dir: &Path) -> Self {
        ObjectCache {
            dir: dir.to_path_buf(),
            objects: BTreeMap::new(),
        }
    }

    /// The object `id`, read on first use.
    pub fn get(&mut self, id: &str) -> Result<&ObjectModel, IoError> {
        if !self.objects.contains_key(id) {
            let object = load_object(&self.dir, id)?;
            self.objects.insert(id.to_string(), object);
        }
        self.objects
            .get(id)
            .ok_or_else(|| IoError::Missing(format!("object {id}")))
    }

    /// The object `id`, `None` for none (a plan without an object).
    pub fn get_opt(&mut self, id: Option<&str>) -> Result<Option<&ObjectModel>, IoError> {
        id.map(|id| self.get(id)).transpose()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_committed_assets_load_and_a_missing_one_names_its_file() {
        let assets = default_assets_dir();
        let body = load_body(&assets).expect("the committed body");
        assert!(body.contact.vertex_count() > 1000);
        let mut cache = ObjectCache::new(&assets.join("objects"));
        assert_eq!(cache.get("boxsmall").expect("boxsmall").id, "boxsmall");
        assert!(cache.get_opt(None).expect("no object").is_none());
        let Err(err) = cache.get("no_such_object") else {
            panic!("missing object: no error");
        };
        assert!(err.to_string().contains("no_such_object.idob"), "{err}");
        let Err(err) = load_contact_maps(&assets.join("nowhere.idcm")) else {
            panic!("missing maps: no error");
        };
        assert!(err.to_string().contains("retrieval-db"), "{err}");
    }

    #[test]
    fn corrupt_bytes_are_a_decode_error_naming_the_file() {
        let dir = tempfile::tempdir().expect("temp dir");
        std::fs::write(dir.path().join("body.bin"), b"not a body").expect("write");
        let Err(err) = load_body(dir.path()) else {
            panic!("corrupt body: no error");
        };
        assert!(matches!(err, IoError::Decode { .. }), "{err}");
        assert!(err.to_string().contains("body.bin"), "{err}");
    }
}
