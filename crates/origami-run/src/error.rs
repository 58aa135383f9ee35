//! The error type of the crate.

use std::path::PathBuf;

/// What can stop a run before or outside the integration (a failed step is not an error: it is
/// reported in [`RunSummary::status`](crate::RunSummary) with its reason).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RunError {
    /// The scene file could not be read.
    #[error("cannot read scene file {}: {source}", path.display())]
    ReadScene {
        /// Scene file.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// The scene is invalid.
    #[error("invalid scene {}: {}", .0.path.display(), .0.error)]
    Scene(Box<InvalidScene>),
    /// A result file or folder could not be created or written.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// File or folder.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// A file could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Read {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// A CSV table could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Csv {
        /// File.
        path: PathBuf,
        /// Cause.
        source: csv::Error,
    },
    /// The energies of a recorded state could not be evaluated.
    #[error("energy evaluation failed: {0}")]
    Energy(#[from] ancf_assembly::AssemblyError),
    /// A linear-algebra step outside the integration (the condition estimate) failed.
    #[error("{0}")]
    Solver(#[from] solver::SolverError),
    /// The system could not be evaluated for the condition estimate.
    #[error("evaluating the system failed: {0}")]
    Evaluation(ancf_assembly::AssemblyError),
    /// The output thread could not be started, or stopped unexpectedly.
    #[error("the output thread {0}")]
    OutputThread(&'static str),
    /// summary.json could not be encoded or decoded.
    #[error("summary.json: {0}")]
    Summary(#[from] serde_json::Error),
}

/// An invalid scene, with what a report needs to show the offending place.
#[derive(Debug)]
pub struct InvalidScene {
    /// Scene file.
    pub path: PathBuf,
    /// The scene file's text (the error's line is a line of it).
    pub text: String,
    /// What is wrong.
    pub error: origami_scene::SceneError,
    /// The `--set` override (key, value) whose value is wrong, if it is one.
    pub set: Option<(String, String)>,
}

impl RunError {
    pub(crate) fn io(path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> RunError {
        let path = path.into();
        move |source| RunError::Io { path, source }
    }
}

/// Result of this crate.
pub type Result<T, E = RunError> = std::result::Result<T, E>;
