//! A whole scene with `integrator.adaptive = true` meets its `integrator.accuracy`: the seed's
//! simple fold, coarse and short, against a constant-step run at a quarter of the initial step.

use origami_run::{load_scene_text, run, Observer, RunOptions, RunStatus, StepEvent};
use std::path::Path;
use std::sync::Arc;

#[derive(Default)]
struct History {
    t: Vec<f64>,
    q: Vec<Vec<f64>>,
}

impl Observer for History {
    fn state(&mut self, time: f64, q: &[f64], _v: &[f64]) {
        self.t.push(time);
        self.q.push(q.to_vec());
    }
    fn step(&mut self, _event: &StepEvent) {}
}

/// Runs the simple fold (1×1 elements per facet, 30 ms) with `set` on top; returns the history
/// and the accepted and rejected steps.
fn fold(name: &str, set: &[(&str, &str)]) -> (History, usize, usize) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../validation/scenes/simple-fold.toml");
    let text = std::fs::read_to_string(path).unwrap();
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let mut all =
        vec![("pattern.elements_per_facet", "[1, 1]"), ("integrator.duration", "30 ms"), ("output.vtk", "false")];
    all.extend_from_slice(set);
    let set: Vec<(String, String)> = all.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
    let built = Arc::new(load_scene_text(&text, Path::new("scene.toml"), &dir, &set).unwrap());
    let mut h = History::default();
    let summary = run(&built, &RunOptions::new("scene.toml", dir.join("out")), &mut h).unwrap();
    assert_eq!(summary.status, RunStatus::Completed, "{:?}", summary.failure);
    (h, summary.accepted_steps, summary.rejected_steps)
}

/// Max over the run's times of the error of the DOF whose reference history has the largest
/// range, in units of that range (reference interpolated linearly).
fn relative_error(run: &History, reference: &History) -> f64 {
    let range = |i: usize| {
        let (lo, hi) =
            reference.q.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), q| (a.min(q[i]), b.max(q[i])));
        hi - lo
    };
    let dof = (0..reference.q[0].len()).max_by(|&a, &b| range(a).total_cmp(&range(b))).unwrap();
    let r = range(dof);
    assert!(r > 1e-3, "the fold moves: range {r}");
    let mut worst = 0.0f64;
    for (t, q) in run.t.iter().zip(&run.q) {
        let k = reference.t.partition_point(|s| s < t).clamp(1, reference.t.len() - 1);
        let (t0, t1) = (reference.t[k - 1], reference.t[k]);
        let y = reference.q[k - 1][dof] + (reference.q[k][dof] - reference.q[k - 1][dof]) * (t - t0) / (t1 - t0);
        worst = worst.max((q[dof] - y).abs() / r);
    }
    worst
}

#[test]
fn an_adaptive_scene_meets_its_accuracy() {
    let (reference, ref_steps, _) = fold("origami-run-adaptive-ref", &[("integrator.time_step", "0.025 ms")]);
    for (accuracy, text) in [(0.1, "0.1"), (0.03, "0.03")] {
        let set = [("integrator.adaptive", "true"), ("integrator.accuracy", text)];
        let (h, steps, rejected) = fold(&format!("origami-run-adaptive-{text}"), &set);
        let e = relative_error(&h, &reference);
        println!("accuracy {accuracy}: {steps} steps ({rejected} rejected) against {ref_steps}, error {e:.2e}");
        assert!(e <= accuracy, "accuracy {accuracy}: error {e} of the range");
        assert!(steps < ref_steps, "{steps} steps");
    }
}
