//! The error type of the crate.

/// Everything that can be wrong with a scene. Every variant about the scene text names the key
/// (dotted path, array entries 0-based: `supports[1].nodes`) and its 1-based line.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum SceneError {
    /// The text is not valid TOML, or a value has the wrong TOML type.
    #[error("line {line}: {message}")]
    Syntax {
        /// Line.
        line: usize,
        /// What the TOML reader said.
        message: String,
    },
    /// A key the scene format does not know (or one that does not belong to the chosen `kind`).
    #[error("line {line}: unknown key `{key}`{hint}")]
    UnknownKey {
        /// Key.
        key: String,
        /// Line.
        line: usize,
        /// What is allowed there (may be empty).
        hint: String,
    },
    /// A required value is missing. The line is that of the table that should hold it.
    #[error("line {line}: missing value `{key}`: {reason}")]
    Missing {
        /// Key.
        key: String,
        /// Line.
        line: usize,
        /// What is wanted.
        reason: String,
    },
    /// A quantity has units of the wrong dimension, or units that cannot be read.
    #[error("line {line}: `{key}` has wrong units: {reason}")]
    WrongUnits {
        /// Key.
        key: String,
        /// Line.
        line: usize,
        /// Details.
        reason: String,
    },
    /// A value is out of range, of the wrong kind, NaN, or inconsistent with another.
    #[error("line {line}: invalid `{key}`: {reason}")]
    Invalid {
        /// Key.
        key: String,
        /// Line.
        line: usize,
        /// Details.
        reason: String,
    },
    /// The scene file could not be read.
    #[error("cannot read scene file {path}: {message}")]
    Io {
        /// Path.
        path: String,
        /// Cause.
        message: String,
    },
    /// A validated scene could not be turned into a model (a pattern or assembly error).
    #[error("building the model failed: {0}")]
    Build(String),
}

impl SceneError {
    /// The key this error is about, if any.
    pub fn key(&self) -> Option<&str> {
        match self {
            SceneError::UnknownKey { key, .. }
            | SceneError::Missing { key, .. }
            | SceneError::WrongUnits { key, .. }
            | SceneError::Invalid { key, .. } => Some(key),
            _ => None,
        }
    }

    /// The 1-based line this error is about, if any.
    pub fn line(&self) -> Option<usize> {
        match self {
            SceneError::Syntax { line, .. }
            | SceneError::UnknownKey { line, .. }
            | SceneError::Missing { line, .. }
            | SceneError::WrongUnits { line, .. }
            | SceneError::Invalid { line, .. } => Some(*line),
            _ => None,
        }
    }
}

/// Result of this crate.
pub type Result<T, E = SceneError> = std::result::Result<T, E>;
