//! The dynamic iteration matrix `S = c_M M + K` of square sheets (deformed state, c_M of a 0.1 ms
//! generalized-α step): numeric Cholesky factorization, one solve (both triangular sweeps), and
//! the mass product `M w` that every Newton residual needs.
//! Run: `cargo bench -p ancf-benchmarks --bench linear`.
use ancf_assembly::Output;
use ancf_benchmarks::sheet_system;
use solver::iteration_solver::{FactorizationMethod, IterationSolver};
use solver::linear::FactorizationKind;
use solver::Pattern;

fn main() {
    divan::main();
}

/// 6 × 6 elements ≈ the main job's 375 DOF; 16 × 16 and 40 × 40 for the trend.
const SIDES: [usize; 3] = [6, 16, 40];

/// `c_M = c₀/((1 − α_f) β h²)` of generalized-α ρ∞ = 0.8 at h = 0.1 ms, in 1/s².
const MASS_COEFFICIENT: f64 = 3.9e8;

fn factorized(side: usize) -> (IterationSolver, Vec<f64>, usize) {
    let (system, q, v) = sheet_system(side);
    let mut ws = system.workspace();
    let mut f = vec![0.0; q.len()];
    let mut k = vec![0.0; system.row_idx().len()];
    let out = Output { force: &mut f, stiffness: Some(&mut k), damping: None };
    system.evaluate(&mut ws, &q, &v, 0.0, out).expect("evaluates");
    let s: Vec<f64> = k.iter().zip(system.mass()).map(|(k, m)| k + MASS_COEFFICIENT * m).collect();
    let pattern = Pattern { col_ptr: system.col_ptr(), row_idx: system.row_idx() };
    let mut solver = IterationSolver::new(q.len(), pattern, FactorizationMethod::Cholesky, FactorizationKind::Auto)
        .expect("symbolic analysis");
    solver.factorize(&s).expect("positive definite");
    (solver, s, q.len())
}

#[divan::bench(args = SIDES, sample_count = 20)]
fn factorize(bencher: divan::Bencher, side: usize) {
    let (mut solver, s, _) = factorized(side);
    bencher.bench_local(|| solver.factorize(&s).expect("positive definite"));
}

#[divan::bench(args = SIDES, sample_count = 20)]
fn solve(bencher: divan::Bencher, side: usize) {
    let (mut solver, _, n) = factorized(side);
    let rhs: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
    let mut x = rhs.clone();
    bencher.bench_local(|| {
        x.copy_from_slice(&rhs);
        solver.solve_in_place(&mut x).expect("solves");
    });
}
