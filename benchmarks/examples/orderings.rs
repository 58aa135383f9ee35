//! Fill, flops and factorization time of the dynamic iteration matrix `S = c_M M + K` of
//! n×n-cell Miura-ori sheets (1 element per facet) under AMD and nested dissection, sequential
//! and on rayon's threads. Run: `cargo run --release -p ancf-benchmarks --example orderings -- 2 4 8 16`.
use solver::cholesky::{Ordering, SparseCholesky};
use std::time::Instant;

fn miura(n: usize) -> origami_scene::BuiltScene {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../validation/scenes");
    let src = std::fs::read_to_string(format!("{dir}/miura-2x2.toml")).expect("scene file");
    let overrides =
        [("pattern.cells".to_string(), format!("[{n}, {n}]")), ("pattern.elements_per_facet".into(), "[1, 1]".into())];
    let scene = origami_scene::parse_with_overrides(&src, std::path::Path::new(dir), &overrides).expect("parses");
    origami_scene::build(&scene).expect("builds")
}

/// User + system CPU time of this process so far (s), from /proc/self/stat (Linux).
fn cpu_time() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let fields: Vec<&str> = stat.rsplit(')').next().unwrap_or("").split_whitespace().collect();
    let ticks = |i: usize| fields.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(f64::NAN);
    (ticks(11) + ticks(12)) / 100.0
}

/// Best wall time of `reps` calls, and the mean CPU time per call.
fn best_of(reps: usize, mut f: impl FnMut()) -> (f64, f64) {
    let cpu = cpu_time();
    let wall = (0..reps)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min);
    (wall, (cpu_time() - cpu) / reps as f64)
}

fn main() {
    let sizes: Vec<usize> = std::env::args().skip(1).map(|a| a.parse().expect("cell count")).collect();
    println!("cells DOF nnz(S) | ordering factor_nnz Gflop symbolic_s factor_seq_s (cpu) factor_par_s (cpu) solve_s");
    for n in sizes {
        let built = miura(n);
        let system = &built.system;
        let (q, v) = (system.reference_free(), vec![0.0; system.dof_free()]);
        let mut ws = system.workspace();
        let (mut f, mut k) = (vec![0.0; q.len()], vec![0.0; system.row_idx().len()]);
        let out = ancf_assembly::Output { force: &mut f, stiffness: Some(&mut k), damping: None };
        system.evaluate(&mut ws, &q, &v, 0.0, out).expect("evaluates");
        let s: Vec<f64> = k.iter().zip(system.mass()).map(|(k, m)| k + ancf_benchmarks::MASS_COEFFICIENT * m).collect();
        let pattern = solver::Pattern { col_ptr: system.col_ptr(), row_idx: system.row_idx() };
        for ordering in [Ordering::Amd, Ordering::NestedDissection] {
            let t = Instant::now();
            let mut seq =
                SparseCholesky::with_options(q.len(), pattern, Some(false), Some(ordering)).expect("symbolic");
            let symbolic = t.elapsed().as_secs_f64();
            let mut par = SparseCholesky::with_options(q.len(), pattern, Some(true), Some(ordering)).expect("symbolic");
            let reps = if q.len() > 20_000 { 2 } else { 5 };
            let t_seq = best_of(reps, || seq.factorize(&s).expect("positive definite"));
            let t_par = best_of(reps, || par.factorize(&s).expect("positive definite"));
            let mut x = f.clone();
            let (t_solve, _) = best_of(reps, || {
                x.copy_from_slice(&f);
                seq.solve_in_place(&mut x).expect("solves");
            });
            let ((t_seq, c_seq), (t_par, c_par)) = (t_seq, t_par);
            println!(
                "{n}x{n} {} {} | {ordering:?} {} {:.3} {symbolic:.3} {t_seq:.4} ({c_seq:.3}) {t_par:.4} ({c_par:.3}) {t_solve:.5}",
                q.len(),
                s.len(),
                seq.factor_nnz(),
                seq.factor_flops() / 1e9
            );
        }
    }
}
