//! Accuracy against cost in `cargo xtask peers --steps`, on the 4×4 meshes: both codes at fixed
//! steps, each against a fine-step reference of its own (time-discretisation error only, not the
//! difference between the elements), and — where `origami` has adaptive steps with an accuracy
//! target (`integrator.accuracy`) — equal accuracy: for each of Exudyn's fixed steps, the cheapest
//! of our adaptive runs (at a ladder of targets) that is at least as accurate. Measured points
//! only: no interpolation between runs.

use super::{cpu, history, scene, Pair, Problem, Study, STEP_MS};
use crate::numerics;
use crate::report::{fmt_pct, fmt_s, Md};
use crate::runner::Run;
use std::path::Path;
use std::process::Command;

/// Fixed steps (ms) of the study (each divides the 0.1 s span), the reference step and the mesh.
pub(super) const STUDY_STEPS_MS: [f64; 7] = [0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0];
pub(super) const REFERENCE_STEP_MS: f64 = 0.025;
pub(super) const STUDY_MESH: usize = 4;
/// Accuracy targets of our adaptive runs (`integrator.accuracy`): down to the errors of Exudyn's
/// finest fixed steps (the plate pendulum's are ~1e-8 of the range at 0.1 ms).
pub(super) const ACCURACY_TARGETS: [f64; 7] = [1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8];

/// One fixed step of one problem: both codes, and their errors against their own references.
pub(super) struct StepRow<'a> {
    pub problem: &'a Problem,
    pub h: f64,
    pub pair: Pair,
    /// Ours, Exudyn's (fraction of the reference's range).
    pub errors: [f64; 2],
}

/// The index of the cheapest of `runs` (error, cost) whose error is at most `error`; `None` when
/// none is that accurate. Runs with a non-finite error or cost are never chosen.
pub(super) fn cheapest_as_accurate(runs: &[(f64, f64)], error: f64) -> Option<usize> {
    runs.iter()
        .enumerate()
        .filter(|(_, &(e, c))| e.is_finite() && c.is_finite() && e <= error)
        .min_by(|a, b| a.1 .1.total_cmp(&b.1 .1))
        .map(|(k, _)| k)
}

/// One adaptive run of ours at an accuracy target.
pub(super) struct AdaptiveRun<'a> {
    pub problem: &'a Problem,
    pub accuracy: f64,
    /// The run and its error against our fine-step reference (fraction of its range), or why it
    /// failed.
    pub result: Result<(Run, f64), String>,
}

impl AdaptiveRun<'_> {
    /// (error, process wall time), NaN for a failed run.
    fn point(&self) -> (f64, f64) {
        self.result.as_ref().map(|(r, e)| (*e, r.wall)).unwrap_or((f64::NAN, f64::NAN))
    }
}

/// The step study's results.
pub(super) struct Steps<'a> {
    pub rows: Vec<StepRow<'a>>,
    pub references: Vec<(&'a Problem, Pair)>,
    /// Our adaptive runs (empty without `integrator.accuracy`).
    pub adaptive: Vec<AdaptiveRun<'a>>,
    /// Whether `origami` knows `integrator.accuracy`.
    pub with_key: bool,
}

/// Largest |Δz| of the probe in `a` against `reference`, as a fraction of the reference's range.
fn z_error(a: &(Vec<f64>, [Vec<f64>; 3]), reference: &(Vec<f64>, [Vec<f64>; 3])) -> f64 {
    numerics::compare(&a.0, &a.1[2], &reference.0, &reference.1[2]).max_pct() / 100.0
}

fn our_history(problem: &Problem, run: &Run) -> Result<(Vec<f64>, [Vec<f64>; 3]), String> {
    history(&run.probes, &format!("{}.", problem.probe))
}

/// Errors of the two codes at one step against their own references (fraction of range).
fn step_errors(problem: &Problem, pair: &Pair, reference: &Pair) -> Result<[f64; 2], String> {
    let ours = z_error(&our_history(problem, &pair.ours)?, &our_history(problem, &reference.ours)?);
    let theirs = z_error(&history(&pair.theirs.probe, "")?, &history(&reference.theirs.probe, "")?);
    Ok([ours, theirs])
}

/// The scene of `problem` on the study mesh with adaptive steps from `STEP_MS` at `accuracy`.
fn adaptive_scene(problem: &Problem, accuracy: f64) -> Result<toml::Table, String> {
    let mut t = scene(problem, STUDY_MESH, STEP_MS)?;
    crate::data::set_key(&mut t, "integrator.adaptive", toml::Value::Boolean(true));
    crate::data::set_key(&mut t, "integrator.accuracy", toml::Value::Float(accuracy));
    Ok(t)
}

/// Whether `bin` accepts `integrator.accuracy` (`origami check`): `Ok(false)` when it names the
/// key as unknown, an error when the check fails otherwise.
fn accuracy_key(bin: &Path, work: &Path) -> Result<bool, String> {
    let table = adaptive_scene(&super::PROBLEMS[0], ACCURACY_TARGETS[0])?;
    std::fs::create_dir_all(work).map_err(|e| format!("cannot create {}: {e}", work.display()))?;
    let path = work.join("accuracy-key.toml");
    let text = toml::to_string(&table).map_err(|e| e.to_string())?;
    std::fs::write(&path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    let out = Command::new(bin).arg("check").arg(&path).output().map_err(|e| format!("cannot run origami: {e}"))?;
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    match (out.status.success(), stderr.contains("unknown key `integrator.accuracy`")) {
        (true, _) => Ok(true),
        (false, true) => Ok(false),
        (false, false) => Err(format!("origami check {}: {}", path.display(), stderr.trim())),
    }
}

/// Our adaptive runs of `problem` down the ladder of targets, until one is at least as accurate
/// as Exudyn's finest fixed step (`finest`, so every Exudyn step has a match) or the error stops
/// falling (it falls by less than half from the previous target: finer targets buy nothing). A
/// failed run is recorded and the ladder goes on.
fn ladder<'a>(
    study: &mut Study,
    problem: &'a Problem,
    reference: &(Vec<f64>, [Vec<f64>; 3]),
    finest: f64,
) -> Vec<AdaptiveRun<'a>> {
    let mut runs = Vec::new();
    let mut previous = f64::INFINITY;
    for &accuracy in &ACCURACY_TARGETS {
        let label = format!("{}-{STUDY_MESH}x{STUDY_MESH}-accuracy-{accuracy:e}", problem.key);
        let result = adaptive_scene(problem, accuracy)
            .and_then(|t| study.ours.run(&label, &t))
            .and_then(|run| Ok((z_error(&our_history(problem, &run)?, reference), run)))
            .map(|(e, run)| (run, e));
        let stop = match &result {
            Ok((_, e)) => *e <= finest || *e > 0.5 * previous,
            Err(e) => {
                eprintln!("  {label}: {e}");
                false
            }
        };
        if let Ok((_, e)) = &result {
            previous = *e;
        }
        runs.push(AdaptiveRun { problem, accuracy, result });
        if stop {
            break;
        }
    }
    runs
}

/// Runs the study: references, fixed steps, and our adaptive runs where the key exists.
pub(super) fn run<'a>(study: &mut Study, problems: &'a [Problem]) -> Result<Steps<'a>, String> {
    let with_key = accuracy_key(&study.ours.bin, &study.work)?;
    if !with_key {
        eprintln!("  equal accuracy left out: origami does not know `integrator.accuracy`");
    }
    let mut steps = Steps { rows: Vec::new(), references: Vec::new(), adaptive: Vec::new(), with_key };
    for problem in problems {
        let reference = study.pair(problem, STUDY_MESH, REFERENCE_STEP_MS)?;
        for &h in &STUDY_STEPS_MS {
            let pair = study.pair(problem, STUDY_MESH, h)?;
            let errors = step_errors(problem, &pair, &reference)?;
            steps.rows.push(StepRow { problem, h, pair, errors });
        }
        if with_key {
            let finest = steps.rows.iter().filter(|r| r.problem.key == problem.key).map(|r| r.errors[1]);
            let finest = finest.fold(f64::INFINITY, f64::min);
            let runs = ladder(study, problem, &our_history(problem, &reference.ours)?, finest);
            steps.adaptive.extend(runs);
        }
        steps.references.push((problem, reference));
    }
    Ok(steps)
}

/// The fixed-step table.
pub(super) fn step_table(md: &mut Md, steps: &Steps) {
    md.line(&format!(
        "Accuracy against cost, {STUDY_MESH}×{STUDY_MESH} meshes, 0.1 s, each code at fixed steps: error = \
         largest |Δz| of the corner against the same code at h = {REFERENCE_STEP_MS} ms, over the \
         reference's range (time-discretisation error only, not the difference between the elements)."
    ));
    md.blank();
    let rows: Vec<Vec<String>> = steps
        .rows
        .iter()
        .map(|r| {
            let (o, t) = (&r.pair.ours, &r.pair.theirs);
            vec![
                r.problem.what.to_string(),
                format!("{} ms", r.h),
                fmt_pct(100.0 * r.errors[0]),
                format!("{} ({} CPU)", fmt_s(o.wall), cpu(o.cpu_s)),
                format!("{} / {}", o.summary.newton_iterations, o.summary.factorizations),
                fmt_pct(100.0 * r.errors[1]),
                format!("{} ({} CPU)", fmt_s(t.get("solve_s")), fmt_s(t.get("solve_cpu_s"))),
                format!("{} / {}", t.get("newton_iterations"), t.get("jacobians")),
                format!("{:.1}×", t.get("solve_s") / o.wall),
            ]
        })
        .collect();
    md.table(
        &[
            "problem",
            "step",
            "our error",
            "ours: process",
            "our Newton its / factorizations",
            "Exudyn error",
            "Exudyn: solve",
            "Exudyn Newton its / Jacobians",
            "ratio (wall)",
        ],
        &rows,
    );
    let references: Vec<String> = steps
        .references
        .iter()
        .map(|(p, r)| {
            format!("{}: ours {}, Exudyn's solve {}", p.what, fmt_s(r.ours.wall), fmt_s(r.theirs.get("solve_s")))
        })
        .collect();
    md.line(&format!("The references at {REFERENCE_STEP_MS} ms took {}.", references.join("; ")));
    md.blank();
}

/// Our adaptive runs of `problem` as (error, process wall time).
fn adaptive_points(steps: &Steps, problem: &Problem) -> Vec<(f64, f64)> {
    steps.adaptive.iter().filter(|a| a.problem.key == problem.key).map(AdaptiveRun::point).collect()
}

/// One of Exudyn's fixed steps with the cheapest of our adaptive runs and of our fixed steps that
/// are at least as accurate (`None`: none is).
struct Match<'s> {
    exudyn: &'s StepRow<'s>,
    adaptive: Option<&'s AdaptiveRun<'s>>,
    fixed: Option<&'s StepRow<'s>>,
}

fn matches<'s>(steps: &'s Steps<'s>) -> Vec<Match<'s>> {
    steps
        .rows
        .iter()
        .map(|x| {
            let ours: Vec<&AdaptiveRun> = steps.adaptive.iter().filter(|a| a.problem.key == x.problem.key).collect();
            let adaptive = cheapest_as_accurate(&adaptive_points(steps, x.problem), x.errors[1]).map(|k| ours[k]);
            let fixed_rows: Vec<&StepRow> = steps.rows.iter().filter(|r| r.problem.key == x.problem.key).collect();
            let fixed_points: Vec<(f64, f64)> = fixed_rows.iter().map(|r| (r.errors[0], r.pair.ours.wall)).collect();
            let fixed = cheapest_as_accurate(&fixed_points, x.errors[1]).map(|k| fixed_rows[k]);
            Match { exudyn: x, adaptive, fixed }
        })
        .collect()
}

fn ratio(m: &Match) -> Option<f64> {
    let (run, _) = m.adaptive?.result.as_ref().ok()?;
    Some(m.exudyn.pair.theirs.get("solve_s") / run.wall)
}

/// The equal-accuracy tables, or why they are missing.
pub(super) fn adaptive_table(md: &mut Md, steps: &Steps) {
    if !steps.with_key {
        md.line(&format!(
            "**Equal accuracy (the issue's ≥ 30× point) is not measured in this run**: it needs our \
             adaptive stepping with an accuracy target (`integrator.accuracy`, issue #11 deliver 4), \
             which this build of `origami` does not have (`origami check` names the key as unknown). \
             With a build that has it, `cargo xtask peers --steps` adds our adaptive runs at the \
             targets {ACCURACY_TARGETS:?} (starting at {STEP_MS} ms) and, for each of Exudyn's fixed \
             steps above, the cheapest of them that is at least as accurate."
        ));
        md.blank();
        return;
    }
    md.line(&format!(
        "Our adaptive runs ({STUDY_MESH}×{STUDY_MESH}, `integrator.adaptive = true` with \
         `integrator.accuracy` as given, starting at {STEP_MS} ms; error against our \
         {REFERENCE_STEP_MS} ms fixed-step reference, as above):"
    ));
    md.blank();
    let rows: Vec<Vec<String>> = steps
        .adaptive
        .iter()
        .map(|a| {
            let head = vec![a.problem.what.to_string(), format!("{:e}", a.accuracy)];
            let tail = match &a.result {
                Ok((run, e)) => {
                    let s = &run.summary;
                    vec![
                        fmt_pct(100.0 * e),
                        format!("{} ({} CPU)", fmt_s(run.wall), cpu(run.cpu_s)),
                        format!("{} ({})", s.accepted_steps, s.rejected_steps),
                        format!("{} / {}", s.newton_iterations, s.factorizations),
                    ]
                }
                Err(e) => vec![
                    format!("failed: {}", e.lines().next().unwrap_or_default()),
                    "–".into(),
                    "–".into(),
                    "–".into(),
                ],
            };
            head.into_iter().chain(tail).collect()
        })
        .collect();
    md.table(
        &[
            "problem",
            "accuracy target",
            "our error",
            "ours: process",
            "steps (rejected)",
            "Newton its / factorizations",
        ],
        &rows,
    );
    md.line(
        "Equal accuracy (the issue's ≥ 30× point: our adaptive step against their fixed step): for each of \
         Exudyn's fixed steps, the cheapest of our adaptive runs whose error is at most Exudyn's there \
         (measured runs only, no interpolation; our fixed steps beside it for comparison). Ratio = \
         Exudyn's solve / our whole process.",
    );
    md.blank();
    let rows: Vec<Vec<String>> = matches(steps).iter().map(match_cells).collect();
    md.table(
        &[
            "problem",
            "Exudyn step",
            "Exudyn error",
            "Exudyn: solve",
            "ours adaptive: target (error)",
            "ours: process",
            "ratio (wall)",
            "ours fixed: step (process)",
        ],
        &rows,
    );
}

fn match_cells(m: &Match) -> Vec<String> {
    let x = m.exudyn;
    let (target, process) = match m.adaptive.map(|a| (a.accuracy, a.result.as_ref())) {
        Some((accuracy, Ok((run, e)))) => {
            (format!("{accuracy:e} ({})", fmt_pct(100.0 * e)), format!("{} ({} CPU)", fmt_s(run.wall), cpu(run.cpu_s)))
        }
        _ => ("none as accurate".into(), "–".into()),
    };
    let fixed = m
        .fixed
        .map(|r| format!("{} ms ({})", r.h, fmt_s(r.pair.ours.wall)))
        .unwrap_or_else(|| "none as accurate".into());
    vec![
        x.problem.what.to_string(),
        format!("{} ms", x.h),
        fmt_pct(100.0 * x.errors[1]),
        fmt_s(x.pair.theirs.get("solve_s")),
        target,
        process,
        ratio(m).map(|r| format!("{r:.1}×")).unwrap_or_else(|| "–".into()),
        fixed,
    ]
}

/// The verdict on the issue's ≥ 30× at equal accuracy, per problem: the range of the ratios over
/// Exudyn's fixed steps that one of our adaptive runs matches; `None` without adaptive runs.
pub(super) fn equal_verdict(steps: &Steps, problems: &[Problem]) -> Option<String> {
    if !steps.with_key {
        return None;
    }
    let all = matches(steps);
    let parts: Vec<String> = problems
        .iter()
        .map(|p| {
            let m: Vec<&Match> = all.iter().filter(|m| m.exudyn.problem.key == p.key).collect();
            let r: Vec<f64> = m.iter().filter_map(|m| ratio(m)).collect();
            let (lo, hi) = (r.iter().copied().fold(f64::INFINITY, f64::min), r.iter().copied().fold(0.0, f64::max));
            let unmatched = m.len() - r.len();
            let range = if r.is_empty() { "no step matched".into() } else { format!("{lo:.1}–{hi:.1}×") };
            let rest = if unmatched > 0 {
                format!(", {unmatched} finer step(s) more accurate than all our runs")
            } else {
                String::new()
            };
            format!("{}: {range} over {} matched steps{rest}", p.what, r.len())
        })
        .collect();
    let worst = all.iter().filter_map(ratio).fold(f64::INFINITY, f64::min);
    Some(format!(
        "At equal accuracy (last table below), Exudyn's solve at each of its fixed steps against the cheapest of \
         our adaptive runs at least as accurate — {} (target ≥ 30× at every step: {}).",
        parts.join("; "),
        if worst >= 30.0 { "holds" } else { "does not hold" }
    ))
}

#[cfg(test)]
#[path = "peers_accuracy_tests.rs"]
mod tests;
