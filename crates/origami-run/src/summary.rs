//! [`RunSummary`]: what a run did, as one serde type (written as summary.json, read back by the
//! studies and the tests).

use crate::energy::EnergyBalance;
use crate::error::Result;
use crate::rejections::Rejection;
use origami_scene::{IntegratorKind, IntegratorSettings, NewtonKind};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RunStatus {
    /// It reached the end time (or the full load).
    Completed,
    /// A step failed for good, or a result file could not be written (see `failure`).
    Failed,
    /// A stop was requested (Ctrl-C, SIGTERM); it ended after the step in progress.
    Interrupted,
}

impl std::fmt::Display for RunStatus {
    /// The name summary.json uses (`completed`, `failed`, `interrupted`).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            RunStatus::Completed => "completed",
            RunStatus::Failed => "failed",
            RunStatus::Interrupted => "interrupted",
        })
    }
}

/// The summary of one run (summary.json).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunSummary {
    /// Scene title.
    pub title: String,
    /// Scene file as given.
    pub scene: String,
    /// How the run ended.
    pub status: RunStatus,
    /// Why it failed (`null` otherwise).
    pub failure: Option<String>,
    /// Effects switched on in the scene.
    pub effects: Vec<String>,
    /// Force contributions the assembled system holds.
    pub assembled: Vec<String>,
    /// Notes of the scene builder.
    pub notes: Vec<String>,
    /// Warnings about the input that did not stop the build (e.g. the FOLD reader's), one line
    /// each naming its key.
    #[serde(default)]
    pub warnings: Vec<String>,
    /// All DOF.
    pub dof_total: usize,
    /// Free DOF.
    pub dof_free: usize,
    /// Plate elements.
    pub plate_elements: usize,
    /// Crease TSDAs the scene built.
    pub crease_tsdas: usize,
    /// The integrator settings.
    pub integrator: IntegratorSummary,
    /// Time reached (load factor for a static run).
    pub final_time: f64,
    /// Whether `final_time` and the `time` columns are a load factor.
    pub time_is_load_factor: bool,
    /// Accepted steps (load levels).
    pub accepted_steps: usize,
    /// Rejected attempts (every one, also beyond the log).
    pub rejected_steps: usize,
    /// The first rejected attempts ([`crate::REJECTION_LOG_LIMIT`]).
    pub rejections: Vec<Rejection>,
    /// Newton iterations.
    pub newton_iterations: usize,
    /// System evaluations.
    pub evaluations: usize,
    /// Numeric factorizations.
    pub factorizations: usize,
    /// Factorizations redone as Bunch–Kaufman LBLᵀ (the symmetric part of the iteration matrix
    /// was not positive definite).
    #[serde(default)]
    pub lblt_fallbacks: usize,
    /// Factorizations redone as LU (the iteration matrix was far from symmetric, or its LBLᵀ met
    /// a zero pivot; before `lblt_fallbacks` existed: every matrix that was not positive
    /// definite).
    #[serde(default)]
    pub lu_fallbacks: usize,
    /// Step attempts on which modified Newton stalled and full Newton took over.
    #[serde(default)]
    pub full_newton_fallbacks: usize,
    /// Where the wall time went.
    pub wall_time_s: WallTimes,
    /// κ₁ estimate of the iteration matrix at the reference state.
    pub condition_estimate: Option<f64>,
    /// Why there is no estimate.
    pub condition_estimate_error: Option<String>,
    /// Which matrix the estimate is of, in words.
    pub condition_matrix: String,
    /// The coefficients of that matrix, as the integrator reports them.
    #[serde(default)]
    pub condition_coefficients: Option<Coefficients>,
    /// The sparse Cholesky factor of that matrix (the integrator's analysis of the same pattern):
    /// `None` when none was set up.
    #[serde(default)]
    pub cholesky: Option<CholeskySummary>,
    /// The energy balance.
    pub energy_balance: EnergyBalance,
    /// Data rows of probes.csv.
    pub probe_rows: usize,
    /// Data rows of energy.csv.
    pub energy_rows: usize,
    /// VTU frames written.
    pub frames: usize,
    /// The result files.
    pub files: Files,
}

/// Coefficients of the iteration matrix `S = c_M M + c_C C + c_K K`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Coefficients {
    /// c_M (1/s²).
    pub mass: f64,
    /// c_C (1/s).
    pub damping: f64,
    /// c_K.
    pub stiffness: f64,
}

/// Wall times (s).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct WallTimes {
    /// System evaluations.
    pub assembly: f64,
    /// Numeric factorizations.
    pub factorization: Option<f64>,
    /// Linear solves.
    pub solve: Option<f64>,
    /// The integration's share of output (copying states, waiting for the writer).
    pub output: f64,
    /// The writer thread's busy time (0 in summaries written before the writer thread existed).
    #[serde(default)]
    pub output_thread: f64,
    /// The files' part of it (0 in summaries written before it was recorded).
    #[serde(default)]
    pub output_files: f64,
    /// The whole run.
    pub total: f64,
}

/// Fill and work of the iteration matrix's sparse Cholesky factor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CholeskySummary {
    /// Entries of the matrix's lower triangle (diagonal included).
    pub matrix_lower_nnz: usize,
    /// The orderings compared, the one used first: `amd` or `nested-dissection`, the factor's
    /// stored entries and one numeric factorization's flops.
    pub orderings: Vec<OrderingSummary>,
}

/// One ordering's factor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OrderingSummary {
    /// `amd` or `nested-dissection`.
    pub ordering: String,
    /// Stored entries of L.
    pub factor_nnz: usize,
    /// Floating-point operations of one numeric factorization.
    pub flops: f64,
}

/// The result files, relative to the output folder.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Files {
    /// Probe table.
    pub probes: String,
    /// Energy table.
    pub energy: String,
    /// VTU series index (`null` without frames).
    pub series: Option<String>,
}

/// The integrator settings of a run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct IntegratorSummary {
    /// The scheme and its parameters.
    #[serde(flatten)]
    pub scheme: Scheme,
    /// Time stepping (dynamic runs).
    #[serde(flatten)]
    pub stepping: Option<Stepping>,
    /// `full` or `modified`.
    pub newton: String,
    /// Newton tolerance.
    pub tolerance: f64,
    /// Newton iteration limit.
    pub max_iterations: usize,
    /// Step halvings before giving up.
    pub max_step_halvings: usize,
    /// Line-search backtracks.
    pub max_backtracks: usize,
    /// Held factorizations corotated to each iterate (`integrator.corotate`; absent in
    /// summaries written before it existed, which had no corotation).
    #[serde(default)]
    pub corotate: bool,
}

/// The scheme of a run (`kind`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind")]
pub enum Scheme {
    /// Generalized-α.
    #[serde(rename = "generalized-alpha")]
    GeneralizedAlpha {
        /// Spectral radius at infinite frequency.
        rho_inf: f64,
    },
    /// Newmark and its mean-value forms.
    #[serde(rename = "newmark")]
    Newmark {
        /// β.
        beta: f64,
        /// γ.
        gamma: f64,
        /// The mean-value form.
        energy_conserving: bool,
        /// α of the mean-value form.
        energy_dissipation: f64,
    },
    /// Static load stepping.
    #[serde(rename = "static")]
    Static {
        /// Load levels.
        load_steps: usize,
    },
}

/// Time stepping of a dynamic run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stepping {
    /// Nominal step (s).
    pub time_step: f64,
    /// End time (s).
    pub duration: f64,
    /// Adaptive step control.
    pub adaptive: bool,
}

impl IntegratorSummary {
    /// The summary of the scene's settings; `max_backtracks` is the value in force.
    pub fn new(s: &IntegratorSettings, max_backtracks: usize) -> Self {
        let (scheme, stepping) = match s.kind {
            IntegratorKind::GeneralizedAlpha { rho_inf } => (Scheme::GeneralizedAlpha { rho_inf }, true),
            IntegratorKind::Newmark { beta, gamma, energy_conserving, energy_dissipation } => {
                (Scheme::Newmark { beta, gamma, energy_conserving, energy_dissipation }, true)
            }
            IntegratorKind::Static { load_steps } => (Scheme::Static { load_steps }, false),
        };
        let stepping =
            stepping.then_some(Stepping { time_step: s.time_step, duration: s.duration, adaptive: s.adaptive });
        let newton = match s.newton {
            NewtonKind::Full => "full",
            NewtonKind::Modified => "modified",
        };
        IntegratorSummary {
            scheme,
            stepping,
            newton: newton.to_string(),
            tolerance: s.tolerance,
            max_iterations: s.max_iterations,
            max_step_halvings: s.max_step_halvings,
            max_backtracks,
            corotate: s.corotate,
        }
    }
}

impl RunSummary {
    /// Pretty JSON (what summary.json holds).
    pub fn to_json(&self) -> Result<String> {
        Ok(serde_json::to_string_pretty(self)? + "\n")
    }

    /// Read a summary.json text.
    pub fn from_json(text: &str) -> Result<Self> {
        Ok(serde_json::from_str(text)?)
    }

    /// Read `path` (a summary.json).
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .map_err(|source| crate::RunError::Read { path: path.to_path_buf(), source })?;
        Self::from_json(&text)
    }

    /// Write `dir/summary.json` atomically.
    pub fn write(&self, dir: &Path) -> Result<()> {
        crate::files::write_atomic(&dir.join("summary.json"), self.to_json()?.as_bytes())
    }
}
