//! Helpers shared by the scene test files.
#![allow(dead_code)] // each test file uses a part of these

use ancf_assembly::Assembled;
use origami_scene::{build, parse_in, SceneError};
use solver::integrator::{
    simulate, DriverOptions, GeneralizedAlpha, GeneralizedAlphaForm, Integrator, Newmark, NewtonOptions, RunStats,
};
use solver::statics::{StaticOptions, StaticSolver};
use std::ops::ControlFlow;
use std::path::Path;

/// A state of a run: time, positions and velocities of the free DOF.
pub type State = (f64, Vec<f64>, Vec<f64>);

/// `steps` generalized-α steps (ρ∞ = 0.8, the solver's default Newton) of `h` from rest at the
/// reference: every state, the initial one first. The run must take exactly those steps, none
/// rejected.
pub fn integrate(sys: &mut Assembled, h: f64, steps: usize) -> Vec<State> {
    let q0 = sys.system.reference_free();
    let v0 = vec![0.0; q0.len()];
    let newton = NewtonOptions::default();
    let mut integrator = GeneralizedAlpha::new(sys, 0.8, GeneralizedAlphaForm::ArnoldBruls, newton).unwrap();
    integrator.initialize(sys, 0.0, &q0, &v0).unwrap();
    let mut states = vec![(0.0, q0, v0)];
    let record = |r: &solver::integrator::StepReport<'_>| {
        states.push((r.t, r.q.to_vec(), r.v.to_vec()));
        ControlFlow::Continue(())
    };
    let stats = simulate(&mut integrator, sys, &DriverOptions::new(steps as f64 * h, h), record, |_| {}).unwrap();
    let times: Vec<f64> = states.iter().map(|s| s.0).collect();
    assert_eq!((stats.accepted_steps, stats.rejected_steps), (steps, 0), "times {times:?}");
    states
}

/// The energy-decaying mean-value scheme (α = 0.1, default Newton) at constant step `h` from rest
/// at the reference to `t_end`: every accepted state, the initial one first, and the statistics.
pub fn integrate_decaying(sys: &mut Assembled, h: f64, t_end: f64) -> (Vec<State>, RunStats) {
    let q0 = sys.system.reference_free();
    let v0 = vec![0.0; q0.len()];
    let mut int = Newmark::energy_decaying(sys, 0.1, NewtonOptions::default()).unwrap();
    int.initialize(sys, 0.0, &q0, &v0).unwrap();
    let mut states = vec![(0.0, q0, v0)];
    let record = |r: &solver::integrator::StepReport<'_>| {
        states.push((r.t, r.q.to_vec(), r.v.to_vec()));
        ControlFlow::Continue(())
    };
    let stats = simulate(&mut int, sys, &DriverOptions::new(t_end, h), record, |_| {}).unwrap();
    (states, stats)
}

/// Whether the total energy (kinetic + elastic + connector + gravity) of `states` never grows from
/// one to the next by more than 1e-9 of its largest magnitude.
pub fn energy_never_grows(system: &ancf_assembly::System, states: &[State]) -> bool {
    let mut ws = system.workspace();
    let energy: Vec<f64> = states
        .iter()
        .map(|(t, q, v)| {
            let e = system.energy(&mut ws, q, v, *t).unwrap();
            e.kinetic + e.membrane + e.bending + e.connector_potential + e.gravity_potential
        })
        .collect();
    let scale = energy.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    energy.windows(2).all(|w| w[1] <= w[0] + 1e-9 * scale)
}

/// The seed's PET sheet as a `[sheet]` table (with a blank line after it).
pub const PET_SHEET: &str = r#"[sheet]
youngs_modulus = "7.09 GPa"
poisson_ratio = 0.187
thickness = "0.127 mm"
density = "1384 kg/m^3"
"#;

/// 1-based line of the first occurrence of `needle` in `src`.
pub fn line_of(src: &str, needle: &str) -> usize {
    let pos = src.find(needle).unwrap_or_else(|| panic!("`{needle}` not in the scene"));
    src[..pos].matches('\n').count() + 1
}

/// Parse (relative files from `base`) and build; the error must name `key` and `line` (in the
/// message, too).
pub fn expect_error_in(src: &str, base: &Path, key: &str, line: usize) -> SceneError {
    let err = match parse_in(src, base) {
        Err(e) => e,
        Ok(scene) => match build(&scene) {
            Err(e) => e,
            Ok(_) => panic!("scene accepted, expected an error about `{key}` at line {line}"),
        },
    };
    let msg = err.to_string();
    assert_eq!(err.key(), Some(key), "{msg}");
    assert_eq!(err.line(), Some(line), "{msg}");
    assert!(msg.contains(key) && msg.contains(&format!("line {line}")), "{msg}");
    err
}

/// A FOLD square 10 × 10 mm (file unit mm) with one diagonal valley of `angle` degrees.
pub fn square_fold(angle: f64) -> String {
    format!(
        r#"{{"file_spec": 1.2, "frame_unit": "mm",
  "vertices_coords": [[0, 0], [10, 0], [10, 10], [0, 10]],
  "edges_vertices": [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]],
  "edges_assignment": ["B", "B", "B", "B", "V"],
  "edges_foldAngle": [null, null, null, null, {angle}],
  "faces_vertices": [[0, 1, 2], [0, 2, 3]]}}"#
    )
}

/// A scene on `square.fold` (see [`square_fold`]; 5 mm elements, vertex 1 clamped) with the given
/// `[creases]`, `[effects]` and `[integrator]` table bodies.
pub fn square_scene(creases: &str, effects: &str, integrator: &str) -> String {
    format!(
        r#"{PET_SHEET}
[pattern]
kind = "fold"
file = "square.fold"
element_size = "5 mm"

[creases]
{creases}

[[supports]]
nodes = "vertex-1"
kind = "clamped"

[effects]
{effects}

[integrator]
{integrator}
"#
    )
}

/// A static solve from the reference over `load_steps` levels: `(λ, q)` at each converged level.
pub fn static_states(sys: &mut Assembled, load_steps: usize) -> Vec<(f64, Vec<f64>)> {
    let mut q = sys.system.reference_free();
    let options = StaticOptions { load_steps, ..StaticOptions::default() };
    let mut solver = StaticSolver::new(sys, options).unwrap();
    let mut levels = Vec::new();
    solver
        .solve(sys, &mut q, |rep| {
            levels.push((rep.load_factor, rep.q.to_vec()));
            ControlFlow::Continue(())
        })
        .unwrap();
    levels
}
