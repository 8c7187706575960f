//! A solved state (`icada static -o STATE`, read by `icada run --initial STATE`): the model's
//! name, its system coordinates q and the constraint multipliers λ, as JSON. A run starts
//! from it at rest.

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The `format` tag of a state file.
pub const STATE_FORMAT: &str = "icada-state-1";

/// A model's coordinates at one configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StateFile {
    pub format: String,
    pub model: String,
    /// What produced it (`static`).
    pub source: String,
    /// System coordinates q (ANCF coordinates, then each body's).
    pub q: Vec<f64>,
    /// The constraint multipliers λ that hold it (empty when unknown).
    #[serde(default)]
    pub lambda: Vec<f64>,
}

/// Why a state file cannot be read or used.
#[derive(Debug, thiserror::Error)]
pub enum StateError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: not an icada state file: {message}")]
    Parse { path: PathBuf, message: String },
    #[error("{path}: format `{found}`, expected `{STATE_FORMAT}`")]
    Format { path: PathBuf, found: String },
    #[error("{path}: value {index} (coordinates, then multipliers) is not finite")]
    NotFinite { path: PathBuf, index: usize },
    #[error("{path}: the state is of model `{found}` with {count} coordinates; this model is `{expected}` with {expected_count}")]
    Mismatch {
        path: PathBuf,
        found: String,
        count: usize,
        expected: String,
        expected_count: usize,
    },
}

impl StateFile {
    pub fn new(model: &str, source: &str, q: Vec<f64>, lambda: Vec<f64>) -> Self {
        StateFile {
            format: STATE_FORMAT.to_string(),
            model: model.to_string(),
            source: source.to_string(),
            q,
            lambda,
        }
    }

    pub fn write(&self, path: &Path) -> Result<(), StateError> {
        let text = serde_json::to_string(self).expect("plain data serializes");
        std::fs::write(path, text).map_err(|source| StateError::Io {
            path: path.to_path_buf(),
            source,
        })
    }

    /// Reads a state file and checks it against a model's name and coordinate count.
    pub fn read(path: &Path, model: &str, coordinates: usize) -> Result<Self, StateError> {
        let text = std::fs::read_to_string(path).map_err(|source| StateError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let state: StateFile = serde_json::from_str(&text).map_err(|e| StateError::Parse {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        if state.format != STATE_FORMAT {
            return Err(StateError::Format {
                path: path.to_path_buf(),
                found: state.format,
            });
        }
        if state.model != model || state.q.len() != coordinates {
            return Err(StateError::Mismatch {
                path: path.to_path_buf(),
                found: state.model,
                count: state.q.len(),
                expected: model.to_string(),
                expected_count: coordinates,
            });
        }
        if let Some(index) = state
            .q
            .iter()
            .chain(&state.lambda)
            .position(|x| !x.is_finite())
        {
            return Err(StateError::NotFinite {
                path: path.to_path_buf(),
                index,
            });
        }
        Ok(state)
    }
}
