//! Dataset folders: one folder per sequence in the `interdreamer-hoi-v1` format (its types and
//! byte encoding live in the core, [`interdreamer_core::dataset::hoi`]), and the listing of a
//! split.

use std::path::{Path, PathBuf};

pub use interdreamer_core::dataset::hoi::{
    FORMAT, HoiError, HoiFiles, HoiSequence, SequenceInfo, Source, axis_angle, from_axis_angle,
};

use crate::error::{IoError, read};

/// Folder IO for [`HoiSequence`].
pub trait SequenceDir: Sized {
    /// Writes the sequence into folder `dir` (created if missing).
    fn write_dir(&self, dir: &Path) -> Result<(), IoError>;
    /// Reads a sequence folder written by [`Self::write_dir`].
    fn read_dir(dir: &Path) -> Result<Self, IoError>;
}

impl SequenceDir for HoiSequence {
    fn write_dir(&self, dir: &Path) -> Result<(), IoError> {
        std::fs::create_dir_all(dir).map_err(|e| IoError::access("write", dir, e))?;
        let files = self.to_files().map_err(|e| IoError::decode(dir, e))?;
        for (name, bytes) in files.named() {
            let path = dir.join(name);
            std::fs::write(&path, bytes).map_err(|e| IoError::access("write", &path, e))?;
        }
        Ok(())
    }

    fn read_dir(dir: &Path) -> Result<Self, IoError> {
        let read = |name: &str| read(&dir.join(name));
        let files = HoiFiles {
            info: read(HoiFiles::NAMES[0])?,
            smpl: read(HoiFiles::NAMES[1])?,
            object: read(HoiFiles::NAMES[2])?,
            contacts: read(HoiFiles::NAMES[3])?,
        };
        HoiSequence::from_files(&files).map_err(|e| IoError::decode(dir, e))
    }
}

/// The sequence folders of `data` whose `info.json` names split `split` (`train`, `val`,
/// `test`), in name order. Entries without an `info.json` are not sequences and are skipped.
pub fn sequence_dirs(data: &Path, split: &str) -> Result<Vec<PathBuf>, IoError> {
    let mut out = Vec::new();
    let entries = std::fs::read_dir(data).map_err(|e| IoError::access("list", data, e))?;
    for entry in entries {
        let path = entry.map_err(|e| IoError::access("list", data, e))?.path();
        let info = path.join("info.json");
        if !info.is_file() {
            continue;
        }
        let value: serde_json::Value =
            serde_json::from_slice(&read(&info)?).map_err(|e| IoError::decode(&info, e))?;
        if value.get("split").and_then(|s| s.as_str()) == Some(split) {
            out.push(path);
        }
    }
    out.sort();
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_split_lists_its_folders_in_name_order_and_skips_the_rest() {
        let data = tempfile::tempdir().expect("temp dir");
        for (name, split) in [("b", "test"), ("a", "test"), ("c", "train")] {
            let dir = data.path().join(name);
            std::fs::create_dir_all(&dir).expect("mkdir");
            std::fs::write(dir.join("info.json"), format!(r#"{{"split":"{split}"}}"#))
                .expect("write");
        }
        std::fs::create_dir_all(data.path().join("notes")).expect("mkdir");
        let names: Vec<String> = sequence_dirs(data.path(), "test")
            .expect("listing")
            .iter()
            .filter_map(|p| Some(p.file_name()?.to_str()?.to_string()))
            .collect();
        assert_eq!(names, ["a", "b"]);
        assert!(sequence_dirs(&data.path().join("missing"), "test").is_err());
        std::fs::write(data.path().join("c").join("info.json"), b"{").expect("write");
        let Err(err) = sequence_dirs(data.path(), "test") else {
            panic!("bad info.json: no error");
        };
        assert!(err.to_string().contains("info.json"), "{err}");
    }

    #[test]
    fn a_folder_without_its_files_is_an_error_naming_the_file() {
        let dir = tempfile::tempdir().expect("temp dir");
        let Err(err) = HoiSequence::read_dir(dir.path()) else {
            panic!("empty folder: no error");
        };
        assert!(err.to_string().contains(HoiFiles::NAMES[0]), "{err}");
    }
}
