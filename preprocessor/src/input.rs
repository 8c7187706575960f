//! Small helpers shared by the input readers.

use std::path::{Path, PathBuf};

/// `rel` relative to the model file's directory.
pub fn relative_to(model_file: &Path, rel: &str) -> PathBuf {
    let joined = model_file
        .parent()
        .unwrap_or_else(|| Path::new("."))
        .join(rel);
    std::fs::canonicalize(&joined).unwrap_or(joined)
}
