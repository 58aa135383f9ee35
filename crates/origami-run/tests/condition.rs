//! The condition estimate describes the matrix the integrator factorizes: its coefficients are
//! the integrator's own (`Integrator::iteration_coefficients`), also for the energy-decaying
//! mean-value form (`energy_dissipation > 0`), whose coefficients are not Newmark's `1/(βh²)`.

use origami_run::{integrator_for, load_scene, run, RunOptions, RunStatus, RunSummary, Timed};
use std::sync::Arc;

const SCENE: &str = r#"
title = "plate under gravity, energy-decaying Newmark"
[sheet]
youngs_modulus = "7.09 GPa"
poisson_ratio = 0.187
thickness = "0.127 mm"
density = "1384 kg/m^3"
[pattern]
kind = "plate"
size = ["40 mm", "20 mm"]
elements = [2, 1]
[[supports]]
nodes = "edge-x0"
kind = "clamped"
[effects]
gravity = true
[integrator]
kind = "newmark"
energy_conserving = true
energy_dissipation = 0.2
time_step = "0.5 ms"
duration = "2 ms"
[[probes]]
name = "tip"
nodes = "edge-x1"
[output]
vtk = false
"#;

#[test]
fn condition_coefficients_are_the_integrators_for_energy_dissipation() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("origami-run-condition");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("scene.toml");
    std::fs::write(&path, SCENE).unwrap();
    let built = Arc::new(load_scene(&path, &[]).unwrap());
    let settings = built.settings.integrator;
    let h = settings.time_step;
    let integrator = integrator_for(&Timed::new(&built.system), &settings).unwrap();
    let expected = integrator.iteration_coefficients(h).expect("an implicit scheme");

    let options = RunOptions::new("scene.toml", dir.join("out"));
    let summary = run(&built, &options, &mut ()).unwrap();
    assert_eq!(summary.status, RunStatus::Completed, "{:?}", summary.failure);
    let c = summary.condition_coefficients.expect("coefficients in the summary");
    assert_eq!((c.mass, c.damping, c.stiffness), (expected.mass, expected.damping, expected.stiffness));
    // The mean-value form with α = 0.2: c_M = 2/(h²(½+α)), not Newmark's 1/(βh²) = 4/h².
    assert!((c.mass - 2.0 / (h * h * 0.7)).abs() <= 1e-12 * c.mass, "{c:?}");
    assert!((c.mass - 4.0 / (h * h)).abs() > 0.1 * c.mass, "differs from 1/(βh²)");
    assert!(
        summary.condition_matrix.contains(&format!("c_M = {:e} 1/s^2", expected.mass)),
        "{}",
        summary.condition_matrix
    );
    assert!(summary.condition_estimate.is_some_and(|k| k > 1.0), "{:?}", summary.condition_estimate_error);
    // The factor of that matrix: a small scene compares AMD only, and L holds at least the
    // matrix's lower triangle.
    let factor = summary.cholesky.as_ref().expect("the Cholesky factor in the summary");
    assert_eq!(factor.orderings.len(), 1, "{factor:?}");
    assert_eq!(factor.orderings[0].ordering, "amd");
    assert!(factor.orderings[0].factor_nnz >= factor.matrix_lower_nnz && factor.orderings[0].flops > 0.0);
    // Written and read back unchanged.
    summary.write(&options.out).unwrap();
    assert_eq!(RunSummary::read(&options.out.join("summary.json")).unwrap(), summary);
}
