//! Assembly of one residual, and residual + tangent, for sheets of 100, ~1,000 and 10,000 plate
//! elements, serial vs rayon. Run: `cargo bench -p ancf-benchmarks --bench assembly`.
use ancf_assembly::Output;
use ancf_benchmarks::sheet_system;

fn main() {
    divan::main();
}

const SIDES: [usize; 3] = [10, 32, 100];

fn run(bencher: divan::Bencher, side: usize, parallel: bool, tangent: bool) {
    let (system, q, v) = sheet_system(side);
    let mut ws = system.workspace();
    ws.parallel = parallel;
    let mut f = vec![0.0; q.len()];
    let mut k = vec![0.0; system.row_idx().len()];
    bencher.bench_local(|| {
        let out = Output { force: &mut f, stiffness: if tangent { Some(&mut k) } else { None }, damping: None };
        system.evaluate(&mut ws, &q, &v, 0.0, out).expect("evaluates");
    });
}

#[divan::bench(args = SIDES, sample_count = 10)]
fn residual_serial(bencher: divan::Bencher, side: usize) {
    run(bencher, side, false, false);
}

#[divan::bench(args = SIDES, sample_count = 10)]
fn residual_rayon(bencher: divan::Bencher, side: usize) {
    run(bencher, side, true, false);
}

#[divan::bench(args = SIDES, sample_count = 10)]
fn residual_and_tangent_serial(bencher: divan::Bencher, side: usize) {
    run(bencher, side, false, true);
}

#[divan::bench(args = SIDES, sample_count = 10)]
fn residual_and_tangent_rayon(bencher: divan::Bencher, side: usize) {
    run(bencher, side, true, true);
}
