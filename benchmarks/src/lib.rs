//! Shared fixtures for the benchmarks: deterministic deformed element states.
use ancf_element::{GaussOrder, PlateSection, PlateSettings, PlateTerms, ThinPlate, Vec3};

/// A 10 mm × 5 mm PET element on a 60° parallelogram reference and a large deformed state
/// (rotation plus a few percent strain), in N-mm-s-t units.
pub fn deformed_plate(order: GaussOrder) -> (ThinPlate, [Vec3; 12]) {
    let section = PlateSection::new(7090.0, 0.187, 0.127, 1.384e-9).expect("valid section");
    let g = 60f64.to_radians();
    let reference = ThinPlate::affine_reference(10.0, 5.0, Vec3::zeros(), Vec3::x(), Vec3::new(g.cos(), g.sin(), 0.0));
    let settings = PlateSettings { terms: PlateTerms::default(), quadrature: order };
    let plate = ThinPlate::new(10.0, 5.0, &reference, section, settings).expect("valid element");
    let rot = nalgebra::Rotation3::from_euler_angles(0.4, -0.7, 1.1);
    let mut e = reference;
    for (k, v) in e.iter_mut().enumerate() {
        let bump = Vec3::new((k as f64 * 0.37).sin(), (k as f64 * 0.91).cos(), (k as f64 * 0.13).sin());
        let scale = if k % 3 == 0 { 0.3 } else { 0.03 };
        *v = rot * (*v + scale * bump);
    }
    (plate, e)
}

/// A square PET sheet of `n × n` plate elements (10 mm each) with its assembled system, a deformed
/// free state and output buffers.
pub fn sheet_system(n: usize) -> (ancf_assembly::System, Vec<f64>, Vec<f64>) {
    let section = PlateSection::new(7090.0, 0.187, 0.127, 1.384e-9).expect("valid section");
    let size = 10.0 * n as f64;
    let pm = origami_patterns::plate([size, size], [n, n], 90.0).expect("valid plate").mesh().expect("meshes");
    let model = ancf_assembly::Model::from_sheet(pm.mesh, section, PlateSettings::default()).expect("model");
    let system = ancf_assembly::System::new(model).expect("system");
    let mut q = system.reference_free();
    for (i, x) in q.iter_mut().enumerate() {
        *x += 1e-3 * ((i as f64) * 0.618).sin();
    }
    let v = vec![0.0; q.len()];
    (system, q, v)
}

/// `c_M = c₀/((1 − α_f) β h²)` of generalized-α ρ∞ = 0.8 at h = 0.1 ms (the main job's step), in 1/s².
pub const MASS_COEFFICIENT: f64 = 3.9e8;

/// The dynamic iteration matrix `S = c_M M + K` of `system` at `(q, v)`, its values and the
/// solver holding its Cholesky factorization (as the integrators factorize it).
pub fn factorized_iteration_matrix(
    system: &ancf_assembly::System,
    q: &[f64],
    v: &[f64],
) -> (solver::iteration_solver::IterationSolver, Vec<f64>) {
    use solver::iteration_solver::{FactorizationMethod, IterationSolver};
    let mut ws = system.workspace();
    let (mut f, mut k) = (vec![0.0; q.len()], vec![0.0; system.row_idx().len()]);
    let out = ancf_assembly::Output { force: &mut f, stiffness: Some(&mut k), damping: None };
    system.evaluate(&mut ws, q, v, 0.0, out).expect("evaluates");
    let s: Vec<f64> = k.iter().zip(system.mass()).map(|(k, m)| k + MASS_COEFFICIENT * m).collect();
    let pattern = solver::Pattern { col_ptr: system.col_ptr(), row_idx: system.row_idx() };
    let method = FactorizationMethod::Cholesky;
    let mut solver = IterationSolver::new(q.len(), pattern, method, solver::linear::FactorizationKind::Auto)
        .expect("symbolic analysis");
    solver.factorize(&s).expect("positive definite");
    (solver, s)
}
