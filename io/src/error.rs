//! The one error type of this crate: which file, and what went wrong with it.

use std::path::Path;

/// A file that could not be read, written or decoded.
#[derive(Debug, thiserror::Error)]
pub enum IoError {
    /// The file system refused.
    #[error("cannot {action} {path}: {source}")]
    Access {
        /// `read`, `write` or `list`.
        action: &'static str,
        /// The file or folder.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// The bytes are not what the file should hold.
    #[error("decoding {path}: {message}")]
    Decode {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// A file that must exist is not there.
    #[error("{0}")]
    Missing(String),
}

impl IoError {
    pub(crate) fn access(action: &'static str, path: &Path, source: std::io::Error) -> Self {
        IoError::Access {
            action,
            path: path.display().to_string(),
            source,
        }
    }

    pub(crate) fn decode(path: &Path, message: impl std::fmt::Display) -> Self {
        IoError::Decode {
            path: path.display().to_string(),
            message: message.to_string(),
        }
    }
}

/// Reads a whole file.
pub(crate) fn read(path: &Path) -> Result<Vec<u8>, IoError> {
    std::fs::read(path).map_err(|e| IoError::access("read", path, e))
}
