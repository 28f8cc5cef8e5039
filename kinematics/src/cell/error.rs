//! What can go wrong with a cell file.

use std::path::PathBuf;

/// What can go wrong with a cell file.
#[derive(Debug, thiserror::Error)]
pub enum CellError {
    /// The file could not be read or written.
    #[error("cell file {file}: {reason}")]
    Io {
        /// The file.
        file: PathBuf,
        /// What the file system said.
        reason: String,
    },
    /// The file is not TOML.
    #[error("cell file {file}, line {line}: {reason}")]
    Syntax {
        /// The file.
        file: PathBuf,
        /// The line at fault (1-based).
        line: usize,
        /// What the TOML parser said.
        reason: String,
    },
    /// A key is missing, unknown, of the wrong type or of a value that makes no sense.
    #[error("cell file {file}: {key}: {reason}{}", line.map(|l| format!(" (line {l})")).unwrap_or_default())]
    Key {
        /// The file.
        file: PathBuf,
        /// The key at fault, dotted (`camera.mount.quaternion`).
        key: String,
        /// The line it is on, when known.
        line: Option<usize>,
        /// What is wrong.
        reason: String,
    },
}
