//! The floor of the README's main job (issue #11): the two pieces no Newton scheme can skip —
//! one residual evaluation `Q(q, q̇, t)` of the whole scene (elements, crease TSDAs, masses,
//! gravity) and one solve with the factorized iteration matrix — on the main job's own scene
//! file, at its reference state. A step needs at least two residuals (one to correct, one to
//! confirm) and two solves; `docs/performance.md` multiplies by the steps a 1 % answer needs.
//! Run: `cargo bench -p ancf-benchmarks --bench floor`.
use ancf_assembly::Output;
use ancf_benchmarks::factorized_iteration_matrix;

fn main() {
    divan::main();
}

fn main_job() -> origami_scene::BuiltScene {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../validation/scenes/simple-fold.toml");
    let scene = origami_scene::Scene::from_file(path).expect("the main job's scene parses");
    origami_scene::build(&scene).expect("the main job's scene builds")
}

/// The main job built, with its reference state and zero velocity (the state every bench uses).
fn main_job_at_rest() -> (origami_scene::BuiltScene, Vec<f64>, Vec<f64>) {
    let built = main_job();
    let (q, v) = (built.system.reference_free(), vec![0.0; built.system.dof_free()]);
    (built, q, v)
}

#[divan::bench(sample_count = 50)]
fn residual(bencher: divan::Bencher) {
    let (built, q, v) = main_job_at_rest();
    let system = &built.system;
    let mut ws = system.workspace();
    let mut f = vec![0.0; q.len()];
    bencher.bench_local(|| {
        let out = Output { force: &mut f, stiffness: None, damping: None };
        system.evaluate(&mut ws, &q, &v, 0.0, out).expect("evaluates");
    });
}

#[divan::bench(sample_count = 50)]
fn solve(bencher: divan::Bencher) {
    let (built, q, v) = main_job_at_rest();
    let system = &built.system;
    let (mut solver, _) = factorized_iteration_matrix(system, &q, &v);
    let rhs: Vec<f64> = (0..q.len()).map(|i| (i as f64 * 0.37).sin()).collect();
    let mut x = rhs.clone();
    bencher.bench_local(|| {
        x.copy_from_slice(&rhs);
        solver.solve_in_place(&mut x).expect("solves");
    });
}

/// A tangent refresh's first half: the residual with `K` and `C` on the pattern.
#[divan::bench(sample_count = 50)]
fn residual_and_tangent(bencher: divan::Bencher) {
    let (built, q, v) = main_job_at_rest();
    let system = &built.system;
    let mut ws = system.workspace();
    let nnz = system.row_idx().len();
    let (mut f, mut k, mut c) = (vec![0.0; q.len()], vec![0.0; nnz], vec![0.0; nnz]);
    bencher.bench_local(|| {
        let out = Output { force: &mut f, stiffness: Some(&mut k), damping: Some(&mut c) };
        system.evaluate(&mut ws, &q, &v, 0.0, out).expect("evaluates");
    });
}

/// A tangent refresh's second half: the numeric factorization of `S` (symbolic analysis reused).
#[divan::bench(sample_count = 50)]
fn factorize(bencher: divan::Bencher) {
    let (built, q, v) = main_job_at_rest();
    let system = &built.system;
    let (mut solver, s) = factorized_iteration_matrix(system, &q, &v);
    bencher.bench_local(|| solver.factorize(&s).expect("positive definite"));
}
