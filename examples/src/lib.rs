//! # ancf-origami-examples — what a researcher copies
//!
//! The examples live in `examples/` (run one with `cargo run -p ancf-origami-examples --release
//! --example NAME`); each is also run by a test in `tests/` with a short duration, so they stay
//! correct as the crates move:
//!
//! * `simple_fold`: a simple fold described in Rust with the scene crate's types (no TOML), built,
//!   simulated and written to probes.csv, energy.csv and VTU frames through `origami-run`;
//! * `custom_crease_law`: a stiffening crease spring `M = kψ + k₃ψ³ + cθ̇` written against
//!   `tsda::MomentLaw`, placed at every crease node of a hand-built model and run through
//!   `origami-run`;
//! * `bar_network`: a linear bar element written against `ancf_element::Element`, a two-bar truss
//!   solved statically and a bar tying a plate's corner, next to the ANCF plates.
//!
//! This library holds the few lines the examples share: the scene defaults of a generalized-α
//! run, running a built scene into a folder, and the command line of an example.

use origami_run::{RunOptions, RunSummary};
use origami_scene::{BuiltScene, IntegratorKind, IntegratorSettings, NewtonKind, DEFAULT_TOLERANCE};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Generalized-α (ρ∞ = 0.8) with a fixed `time_step` over `duration` (s) and the scene file's
/// defaults for everything else (modified Newton with corotated factorizations, tolerance 1e-6, 25 iterations, 8 halvings).
pub fn generalized_alpha(time_step: f64, duration: f64) -> IntegratorSettings {
    IntegratorSettings {
        kind: IntegratorKind::GeneralizedAlpha { rho_inf: 0.8 },
        time_step,
        duration,
        adaptive: false,
        accuracy: origami_scene::DEFAULT_ACCURACY,
        newton: NewtonKind::Modified,
        tolerance: DEFAULT_TOLERANCE,
        max_iterations: 25,
        max_step_halvings: 8,
        max_backtracks: None,
        corotate: true,
    }
}

/// Run `built` into `out` as `origami run` would (probes.csv, energy.csv, frames, series.pvd) and
/// write its `summary.json` there.
pub fn run_into(built: BuiltScene, name: &str, out: &Path) -> anyhow::Result<RunSummary> {
    let options = RunOptions::new(name, out);
    let summary = origami_run::run(&Arc::new(built), &options, &mut ())?;
    summary.write(out)?;
    Ok(summary)
}

/// An example's command line: `[OUT [DURATION_S]]`, with defaults.
pub fn out_and_duration(default_out: &str, default_duration: f64) -> anyhow::Result<(PathBuf, f64)> {
    let mut args = std::env::args().skip(1);
    let out = args.next().unwrap_or_else(|| default_out.into());
    let duration = args.next().map_or(Ok(default_duration), |d| d.parse())?;
    Ok((out.into(), duration))
}

/// One line on how a run ended.
pub fn report(summary: &RunSummary, out: &Path) {
    let (status, t, steps, frames) = (summary.status, summary.final_time, summary.accepted_steps, summary.frames);
    println!("{status:?} at t = {t} s: {steps} steps, {frames} frames in {}", out.display());
}
