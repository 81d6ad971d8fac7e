//! The per-sequence dataset format (`interdreamer-hoi-v1`), modelled on BEHAVE's
//! `behave-30fps-params-v1` layout: the types and their byte encoding live in the core
//! ([`interdreamer_core::dataset::hoi`], where the files and arrays are documented); this module
//! reads and writes sequence folders.

use std::path::Path;

pub use interdreamer_core::dataset::hoi::{
    FORMAT, HoiError, HoiFiles, HoiSequence, SequenceInfo, Source, axis_angle, from_axis_angle,
};

/// Errors from reading or writing a sequence folder.
#[derive(Debug, thiserror::Error)]
pub enum SequenceError {
    /// File access failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// A file is malformed.
    #[error("{dir}/{source}")]
    Format {
        /// The sequence folder.
        dir: String,
        /// The cause.
        source: HoiError,
    },
}

/// Folder IO for [`HoiSequence`].
pub trait SequenceDir: Sized {
    /// Writes the sequence into folder `dir` (created if missing).
    fn write_dir(&self, dir: &Path) -> Result<(), SequenceError>;
    /// Reads a sequence folder written by [`Self::write_dir`].
    fn read_dir(dir: &Path) -> Result<Self, SequenceError>;
}

impl SequenceDir for HoiSequence {
    fn write_dir(&self, dir: &Path) -> Result<(), SequenceError> {
        let io = |path: &Path, source| SequenceError::Io {
            path: path.display().to_string(),
            source,
        };
        std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
        let files = self.to_files().map_err(|source| SequenceError::Format {
            dir: dir.display().to_string(),
            source,
        })?;
        for (name, bytes) in files.named() {
            let path = dir.join(name);
            std::fs::write(&path, bytes).map_err(|e| io(&path, e))?;
        }
        Ok(())
    }

    fn read_dir(dir: &Path) -> Result<Self, SequenceError> {
        let read = |name: &str| {
            let path = dir.join(name);
            std::fs::read(&path).map_err(|source| SequenceError::Io {
                path: path.display().to_string(),
                source,
            })
        };
        let files = HoiFiles {
            info: read(HoiFiles::NAMES[0])?,
            smpl: read(HoiFiles::NAMES[1])?,
            object: read(HoiFiles::NAMES[2])?,
            contacts: read(HoiFiles::NAMES[3])?,
        };
        HoiSequence::from_files(&files).map_err(|source| SequenceError::Format {
            dir: dir.display().to_string(),
            source,
        })
    }
}
