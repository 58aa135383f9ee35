//! `run_on_pool` runs the pipeline on a rayon worker and gives bitwise the states of `run` on the
//! calling thread: the simple fold at its scene mesh (32 plates, so the assembly's parallel path
//! is taken), 10 ms.

use origami_run::{load_scene_text, run, run_on_pool, Observer, RunOptions, RunStatus};
use std::path::Path;
use std::sync::Arc;

/// Every accepted state, and the rayon worker index of the thread each one was observed on.
#[derive(Default)]
struct States {
    q: Vec<Vec<f64>>,
    v: Vec<Vec<f64>>,
    workers: Vec<Option<usize>>,
    /// Threads of the pool each state was observed in.
    threads: Vec<usize>,
}

impl Observer for States {
    fn state(&mut self, _time: f64, q: &[f64], v: &[f64]) {
        self.q.push(q.to_vec());
        self.v.push(v.to_vec());
        self.workers.push(rayon::current_thread_index());
        self.threads.push(rayon::current_num_threads());
    }
}

fn fold(name: &str, on_pool: bool) -> States {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../validation/scenes/simple-fold.toml");
    let text = std::fs::read_to_string(path).unwrap();
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let set: Vec<(String, String)> = [("integrator.duration", "10 ms"), ("output.vtk", "false")]
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    let built = Arc::new(load_scene_text(&text, Path::new("scene.toml"), &dir, &set).unwrap());
    assert_eq!(built.system.model().elements().len(), 32, "the scene mesh takes the parallel path");
    let options = RunOptions::new("scene.toml", dir.join("out"));
    let mut states = States::default();
    let summary = if on_pool { run_on_pool(&built, &options, &mut states) } else { run(&built, &options, &mut states) };
    let summary = summary.unwrap();
    assert_eq!(summary.status, RunStatus::Completed, "{:?}", summary.failure);
    assert_eq!(summary.accepted_steps, 100);
    states
}

#[test]
fn on_a_worker_already_it_runs_there_without_a_pool_of_its_own() {
    let outer = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let (states, pool_threads) = outer.install(|| (fold("run-on-outer-pool", true), rayon::current_num_threads()));
    assert_eq!(pool_threads, 1);
    // A pool of its own would observe on its worker 0 or 1 of `available_parallelism` threads; on
    // the outer pool's single worker every state is observed on worker 0 of a 1-thread pool.
    assert!(states.workers.iter().all(|w| *w == Some(0)));
    assert!(states.threads.iter().all(|n| *n == 1), "observed on the outer 1-thread pool");
}

#[test]
fn the_run_on_a_pool_worker_gives_the_same_states_bitwise() {
    let caller = fold("run-on-caller", false);
    let pooled = fold("run-on-pool", true);
    assert!(caller.workers.iter().all(Option::is_none), "run observes on the calling thread");
    assert!(pooled.workers.iter().all(Option::is_some), "run_on_pool observes on a rayon worker");
    assert_eq!(caller.q.len(), pooled.q.len());
    for (k, (a, b)) in caller.q.iter().zip(&pooled.q).enumerate() {
        let same = a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits());
        assert!(same, "positions differ at state {k}");
    }
    for (k, (a, b)) in caller.v.iter().zip(&pooled.v).enumerate() {
        let same = a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits());
        assert!(same, "velocities differ at state {k}");
    }
}
