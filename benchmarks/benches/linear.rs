//! The dynamic iteration matrix `S = c_M M + K` of square sheets (deformed state, c_M of a 0.1 ms
//! generalized-α step): numeric Cholesky factorization, one solve (both triangular sweeps), and
//! the mass product `M w` that every Newton residual needs.
//! Run: `cargo bench -p ancf-benchmarks --bench linear`.
use ancf_benchmarks::{factorized_iteration_matrix, sheet_system};
use solver::iteration_solver::IterationSolver;

fn main() {
    divan::main();
}

/// 6 × 6 elements ≈ the main job's 375 DOF; 16 × 16 and 40 × 40 for the trend.
const SIDES: [usize; 3] = [6, 16, 40];

fn factorized(side: usize) -> (IterationSolver, Vec<f64>, usize) {
    let (system, q, v) = sheet_system(side);
    let (solver, s) = factorized_iteration_matrix(&system, &q, &v);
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
