//! # origami-run — what `origami run` does, as a library
//!
//! This crate owns the run pipeline of ancf-origami, scene → model → integrator → observer events
//! → result files, so that a researcher can do in Rust what the CLI does:
//!
//! * [`load_scene`] ([`load_scene_text`] for a text): read, override (`--set`-style dotted keys) and build a scene file, with a
//!   static scene's loads scaled by the load factor;
//! * [`run`]: the integrator the scene asks for ([`integrator_for`]: generalized-α, Newmark or its
//!   mean-value forms, or static load stepping) driven over the assembled system ([`Timed`], the
//!   adapter to the solver's `SecondOrderSystem`), every rejected attempt logged with its reason,
//!   residual and worst DOF ([`Counting`], [`Rejection`]), every accepted state handed to an
//!   [`Observer`] (progress, stop requests) and to the [`Recorder`]; [`run_on_pool`] does the same
//!   on a worker of a rayon pool, where the parallel assembly costs fewer thread wake-ups (the
//!   CLI's way);
//! * the recorder: probes.csv, energy.csv, binary VTU frames and series.pvd written on a writer
//!   thread ([`files`] holds the formats);
//! * energy accounting: damper and external power integrals ([`PowerIntegrals`]) and the balance
//!   monitor that warns when the integration created energy ([`BalanceMonitor`]);
//! * [`RunSummary`]: the one serde type of summary.json, written by the CLI and read back by the
//!   studies (`xtask`) and the tests; the condition estimate asks the integrator for its
//!   iteration-matrix coefficients ([`solver::integrator::Integrator::iteration_coefficients`]).
//!
//! ```no_run
//! use std::sync::Arc;
//! let built = Arc::new(origami_run::load_scene("validation/scenes/simple-fold.toml".as_ref(), &[])?);
//! let options = origami_run::RunOptions::new("simple-fold", "out/simple-fold");
//! let summary = origami_run::run(&built, &options, &mut ())?;
//! summary.write(&options.out)?;
//! println!("{:?} at t = {} s", summary.status, summary.final_time);
//! # Ok::<(), origami_run::RunError>(())
//! ```
#![warn(missing_docs)]

mod adapter;
mod body_frames;
mod energy;
mod error;
pub mod files;
mod pipeline;
mod recorder;
mod recording;
mod rejections;
mod summary;

pub use adapter::Timed;
pub use energy::{BalanceMonitor, EnergyBalance, PowerIntegrals, ENERGY_GROWTH_WARNING};
pub use error::{InvalidScene, Result, RunError};
pub use pipeline::{integrator_for, run, run_on_pool, Observer, RunOptions, StepEvent};
pub use recorder::Recorder;
pub use recording::{Recorded, Recording, ENERGY_HEADER, SELF_CONTACT_GAP_COLUMN};
pub use rejections::{Counting, NewtonRejection, Rejection, RejectionLog, REJECTION_LOG_LIMIT};
pub use summary::{
    CholeskySummary, Coefficients, Files, IntegratorSummary, OrderingSummary, RunStatus, RunSummary, Scheme, Stepping,
    WallTimes,
};

use origami_scene::{BuiltScene, IntegratorKind};
use std::path::Path;

/// Read the scene file `path`, apply `overrides` (dotted key, TOML value or bare text; see
/// [`origami_scene::apply_overrides`]), validate and build it (a static scene with its loads
/// scaled by the load factor). A relative FOLD file is read from the scene's folder.
pub fn load_scene(path: &Path, overrides: &[(String, String)]) -> Result<BuiltScene> {
    let src =
        std::fs::read_to_string(path).map_err(|source| RunError::ReadScene { path: path.to_path_buf(), source })?;
    load_scene_text(&src, path, path.parent().unwrap_or(Path::new("")), overrides)
}

/// [`load_scene`] of the scene text `src`: `path` names it in errors, a relative FOLD file is
/// read from `base`.
pub fn load_scene_text(src: &str, path: &Path, base: &Path, overrides: &[(String, String)]) -> Result<BuiltScene> {
    let scene_error = |error, set| {
        RunError::Scene(Box::new(InvalidScene { path: path.to_path_buf(), text: src.to_string(), error, set }))
    };
    let edited = origami_scene::apply_overrides(src, overrides).map_err(|e| scene_error(e, None))?;
    let scene = origami_scene::parse_in(&edited.text, base).map_err(|e| {
        let set = edited.set_by(&e).cloned();
        scene_error(edited.locate(e), set)
    })?;
    let options = origami_scene::BuildOptions {
        static_load_factor: matches!(scene.integrator.kind, IntegratorKind::Static { .. }),
    };
    origami_scene::build_with(&scene, options).map_err(|e| scene_error(e, None))
}
