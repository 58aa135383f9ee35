//! `cargo xtask peers [--quick] [--steps]`: the same plate problems in `origami run` and in Exudyn
//! (`ObjectANCFThinPlate`, the same element family), in one run on one machine state, as a user
//! runs each code: ours the release `origami` binary with our default solver settings, timed as
//! a whole process (outputs included); Exudyn with its default solver settings, `exu.SolveDynamic`
//! timed inside the script and the whole script timed as a process. Both record the same corner
//! at every step; the histories are compared. With `--steps`, also accuracy against cost
//! (`peers_accuracy`: fixed steps, and our adaptive step at equal accuracy where `origami` has
//! `integrator.accuracy`). Writes the "Peers: Exudyn side by side" section of
//! `docs/performance.md` and the raw numbers to `target/peers/peers.csv`. Not run in CI (it
//! installs Exudyn from PyPI into `target/peers-venv`: `peers_exudyn`).

use crate::data::{self, Table};
use crate::numerics;
use crate::peers_exudyn::{self, ExudynRun, EXUDYN_VERSION, NUMPY_VERSION};
use crate::peers_spec::exudyn_spec;
use crate::report::{fmt_pct, fmt_s, Md};
use crate::runner::{self, Run, Runner};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Options of `cargo xtask peers`.
pub struct Options {
    /// 4×4 meshes only.
    pub quick: bool,
    /// Add the step study (accuracy against cost at fixed steps).
    pub steps: bool,
}

/// One compared problem: where its scene is, the probe followed, what it is.
struct Problem {
    key: &'static str,
    scene: &'static str,
    probe: &'static str,
    what: &'static str,
}

const PROBLEMS: [Problem; 2] = [
    Problem {
        key: "plate-pendulum",
        scene: "validation/peers/plate-pendulum.toml",
        probe: "corner",
        what: "Dufva–Shabana plate pendulum (free corner)",
    },
    Problem {
        key: "soft-pendulum",
        scene: "validation/scenes/soft-pendulum.toml",
        probe: "corner",
        what: "seed's soft plate pendulum (free corner x1y0)",
    },
];

/// The compared step and span, and the meshes.
const STEP_MS: f64 = 0.1;
const DURATION: &str = "0.1 s";
const MESHES: [usize; 2] = [4, 8];

const SECTION: &str = "## Peers: Exudyn side by side";

/// The scene of `problem` at `n`×`n` elements and step `step_ms`: the file's physics with the
/// compared step and span, frames every 10 ms (Exudyn's default solution-file period) and a probe
/// `corner` at the free corner (added to the seed's soft pendulum, which probes its edge midpoint).
fn scene(problem: &Problem, n: usize, step_ms: f64) -> Result<toml::Table, String> {
    let path = runner::root().join(problem.scene);
    let text = std::fs::read_to_string(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let mut t: toml::Table = toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let count = toml::Value::Integer(n as i64);
    data::set_key(&mut t, "pattern.elements", toml::Value::Array(vec![count.clone(), count]));
    data::set_key(&mut t, "integrator.time_step", toml::Value::String(format!("{step_ms} ms")));
    data::set_key(&mut t, "integrator.duration", toml::Value::String(DURATION.into()));
    data::set_key(&mut t, "output.frame_interval", toml::Value::String("10 ms".into()));
    let probes = t.entry("probes").or_insert_with(|| toml::Value::Array(Vec::new()));
    let list = probes.as_array_mut().ok_or("`probes` is not an array of tables")?;
    let has = list.iter().any(|p| p.get("name").and_then(|v| v.as_str()) == Some(problem.probe));
    if !has {
        let mut p = toml::Table::new();
        p.insert("name".into(), toml::Value::String(problem.probe.into()));
        p.insert("nodes".into(), toml::Value::String("corner-x1y0".into()));
        list.push(toml::Value::Table(p));
    }
    Ok(t)
}

/// A position history `(t, [x, y, z])` from a table with `time` and the three columns `prefix*`.
fn history(table: &Table, prefix: &str) -> Result<(Vec<f64>, [Vec<f64>; 3]), String> {
    let col =
        |c: &str| table.column(c).map(<[f64]>::to_vec).ok_or_else(|| format!("no column {c:?} in {:?}", table.header));
    Ok((col("time")?, [col(&format!("{prefix}x"))?, col(&format!("{prefix}y"))?, col(&format!("{prefix}z"))?]))
}

/// Agreement of two corner histories: the z difference against the range of `b`'s z, the
/// largest distance between the two points against the same range, and the z drop of each at
/// the end.
struct Agreement {
    z: numerics::Difference,
    distance: f64,
    drop_a: f64,
    drop_b: f64,
}

fn agreement(a: &(Vec<f64>, [Vec<f64>; 3]), b: &(Vec<f64>, [Vec<f64>; 3])) -> Agreement {
    let z = numerics::compare(&a.0, &a.1[2], &b.0, &b.1[2]);
    let (t_end, b_end) = (b.0.last().copied().unwrap_or(0.0), b.0.len().saturating_sub(1));
    let mut distance = 0.0f64;
    for (k, &t) in a.0.iter().enumerate().filter(|&(_, &t)| t <= t_end + 1e-12) {
        let d2: f64 = (0..3).map(|c| (a.1[c][k] - numerics::interp(&b.0, &b.1[c], t)).powi(2)).sum();
        distance = distance.max(d2.sqrt());
    }
    let drop = |h: &(Vec<f64>, [Vec<f64>; 3]), k: usize| h.1[2][0] - h.1[2][k];
    let a_end = a.0.partition_point(|&t| t <= t_end + 1e-12).saturating_sub(1);
    Agreement { z, distance, drop_a: drop(a, a_end), drop_b: drop(b, b_end) }
}

/// Both codes on one case.
struct Pair {
    ours: Run,
    theirs: ExudynRun,
    agreement: Agreement,
}

struct Study {
    python: PathBuf,
    ours: Runner,
    work: PathBuf,
    /// Exudyn runs by label (the step study reuses the compared 4×4 cases).
    theirs: HashMap<String, ExudynRun>,
}

impl Study {
    fn pair(&mut self, problem: &Problem, n: usize, step_ms: f64) -> Result<Pair, String> {
        let label = format!("{}-{n}x{n}-h{step_ms}ms", problem.key);
        let table = scene(problem, n, step_ms)?;
        let ours = self.ours.run(&label, &table)?;
        let spec = exudyn_spec(&table, problem.probe)?;
        let theirs = match self.theirs.get(&label) {
            Some(run) => run.clone(),
            None => {
                let run = peers_exudyn::run(&self.python, &spec, &self.work.join("exudyn").join(&label), &label)?;
                self.theirs.insert(label.clone(), run.clone());
                run
            }
        };
        let a = history(&ours.probes, &format!("{}.", problem.probe))?;
        let b = history(&theirs.probe, "")?;
        Ok(Pair { agreement: agreement(&a, &b), ours, theirs })
    }
}

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "unknown".into())
}

fn cpu(c: Option<f64>) -> String {
    c.map(fmt_s).unwrap_or_else(|| "–".into())
}

/// Runs the comparison; `Ok(true)` once the report is written (there are no pass/fail criteria:
/// the numbers are the report, the acceptance targets are stated beside them).
pub fn main(opts: Options) -> Result<bool, String> {
    let python = peers_exudyn::python()?;
    let bin = runner::build_cli()?;
    let work = runner::target_dir().join("peers");
    let ours = Runner::new(bin, work.join("origami"))?;
    let mut study = Study { python, ours, work: work.clone(), theirs: HashMap::new() };
    let load_start = load_average();
    let meshes: &[usize] = if opts.quick { &MESHES[..1] } else { &MESHES };
    let mut csv = Vec::new();
    let mut compared = Vec::new();
    for problem in &PROBLEMS {
        for &n in meshes {
            let pair = study.pair(problem, n, STEP_MS)?;
            csv.push(csv_row("compare", problem, n, STEP_MS, &pair, None));
            compared.push((problem, n, pair));
        }
    }
    let steps = if opts.steps { Some(accuracy::run(&mut study, &PROBLEMS)?) } else { None };
    if let Some(steps) = &steps {
        for r in &steps.rows {
            csv.push(csv_row("steps", r.problem, accuracy::STUDY_MESH, r.h, &r.pair, Some(r.errors)));
        }
        for (problem, reference) in &steps.references {
            csv.push(csv_row("reference", problem, accuracy::STUDY_MESH, accuracy::REFERENCE_STEP_MS, reference, None));
        }
        csv.extend(steps.adaptive.iter().map(adaptive_csv_row));
    }
    let load_end = load_average();
    let csv_path = work.join("peers.csv");
    let text = data::csv_text(&CSV_HEADER.map(str::to_string), csv);
    std::fs::write(&csv_path, text).map_err(|e| format!("cannot write {}: {e}", csv_path.display()))?;
    eprintln!("wrote {}", csv_path.display());
    let md = section(&opts, &compared, steps.as_ref(), [&load_start, &load_end]);
    write_section(&runner::root().join("docs").join("performance.md"), md.text())?;
    print!("{}", md.text());
    Ok(true)
}

const CSV_HEADER: [&str; 23] = [
    "kind",
    "problem",
    "elements",
    "step_ms",
    "our_dof",
    "our_wall_s",
    "our_cpu_s",
    "our_newton_iterations",
    "our_factorizations",
    "exudyn_ode2_coordinates",
    "exudyn_solve_s",
    "exudyn_solve_cpu_s",
    "exudyn_process_s",
    "exudyn_process_cpu_s",
    "exudyn_newton_iterations",
    "exudyn_jacobians",
    "ratio_exudyn_solve_to_our_wall",
    "ratio_exudyn_solve_cpu_to_our_cpu",
    "corner_z_difference_of_range",
    "corner_distance_of_z_range",
    "our_error_of_range",
    "exudyn_error_of_range",
    "accuracy",
];

fn csv_row(kind: &str, p: &Problem, n: usize, h: f64, pair: &Pair, errors: Option<[f64; 2]>) -> Vec<String> {
    let (o, t, a) = (&pair.ours, &pair.theirs, &pair.agreement);
    let opt = |v: Option<f64>| v.map(|v| format!("{v}")).unwrap_or_default();
    vec![
        kind.into(),
        p.key.into(),
        format!("{n}x{n}"),
        format!("{h}"),
        format!("{}", o.summary.dof_free),
        format!("{}", o.wall),
        opt(o.cpu_s),
        format!("{}", o.summary.newton_iterations),
        format!("{}", o.summary.factorizations),
        format!("{}", t.get("ode2_coordinates")),
        format!("{}", t.get("solve_s")),
        format!("{}", t.get("solve_cpu_s")),
        format!("{}", t.wall),
        opt(t.cpu_s),
        format!("{}", t.get("newton_iterations")),
        format!("{}", t.get("jacobians")),
        format!("{}", t.get("solve_s") / o.wall),
        opt(o.cpu_s.map(|c| t.get("solve_cpu_s") / c)),
        format!("{}", a.z.max_abs / a.z.range),
        format!("{}", a.distance / a.z.range),
        errors.map(|e| format!("{}", e[0])).unwrap_or_default(),
        errors.map(|e| format!("{}", e[1])).unwrap_or_default(),
        String::new(),
    ]
}

/// An adaptive run of ours (kind `adaptive`): our columns, its error and its accuracy target
/// (our columns empty for a failed run).
fn adaptive_csv_row(r: &accuracy::AdaptiveRun) -> Vec<String> {
    let mut row = vec![String::new(); CSV_HEADER.len()];
    row[0] = "adaptive".into();
    row[1] = r.problem.key.into();
    row[2] = format!("{n}x{n}", n = accuracy::STUDY_MESH);
    row[3] = format!("{STEP_MS}");
    row[22] = format!("{}", r.accuracy);
    if let Ok((o, error)) = &r.result {
        let s = &o.summary;
        row[4] = format!("{}", s.dof_free);
        row[5] = format!("{}", o.wall);
        row[6] = o.cpu_s.map(|c| format!("{c}")).unwrap_or_default();
        row[7] = format!("{}", s.newton_iterations);
        row[8] = format!("{}", s.factorizations);
        row[20] = format!("{error}");
    }
    row
}

fn section(
    opts: &Options,
    compared: &[(&Problem, usize, Pair)],
    steps: Option<&accuracy::Steps>,
    load: [&str; 2],
) -> Md {
    let mut md = Md::default();
    md.h2(&SECTION[3..]);
    md.line(&format!(
        "Generated by `cargo xtask peers{}{}` on {} ({}), commit {}, against Exudyn {EXUDYN_VERSION} \
         (PyPI wheel for CPython 3.11, x86_64 Linux, with NumPy {NUMPY_VERSION}, in `target/peers-venv`). \
         **The machine was loaded** by other engineers' builds and tests (load average {} at the start, \
         {} at the end, on 2 cores): both codes ran in the same run, case by case one after the other, \
         once each, so the ratios compare the two under the same load, while the absolute times are \
         inflated. CPU times (user + system, from `/usr/bin/time`; `time.process_time()` for Exudyn's \
         solve) are less sensitive to the load than wall times. Raw numbers: `target/peers/peers.csv`.",
        if opts.quick { " --quick" } else { "" },
        if opts.steps { " --steps" } else { "" },
        runner::today(),
        runner::machine(),
        runner::commit(),
        load[0],
        load[1],
    ));
    md.blank();
    md.line(&format!(
        "The problems, each at {} elements, step {STEP_MS} ms, {DURATION} of motion: the \
         Dufva–Shabana plate pendulum (`validation/peers/plate-pendulum.toml`: 0.3 m square, t = 10 mm, \
         E = 0.1 MPa, ν = 0.3, ρ = 7810 kg/m³, pinned at one corner, released flat under gravity) and \
         the seed's soft plate pendulum (`validation/scenes/soft-pendulum.toml` as it stands, with this \
         step and span, frames every 10 ms and a probe at the free corner x1y0). The Exudyn model \
         (`xtask/peers/exudyn_plate.py`) is built from the same scene table (`xtask/src/peers_spec.rs`): \
         `ObjectANCFThinPlate` elements on `NodePointSlope12` nodes, the plane-stress membrane and \
         bending matrices Eh/(1−ν²)·D and Eh³/(12(1−ν²))·D, gravity as `LoadMassProportional`, pins as \
         coordinate constraints, the soft pendulum's two ground TSDAs as \
         `ObjectConnectorTorsionalSpringDamper` about Y between a ground frame and the node's frame \
         (Exudyn's node frame is the same Gram–Schmidt triad of the slopes as ours).",
        if opts.quick { "4×4 (`--quick`)" } else { "4×4 and 8×8" },
    ));
    md.blank();
    md.line(&format!(
        "Settings, each code's defaults: ours {}, 4×4 Gauss points, the sparse Cholesky of the iteration \
         matrix (Bunch–Kaufman LBLᵀ where it is not positive definite, LU where that meets a zero pivot: {} \
         such factorizations in these runs), probes every \
         step, binary VTU frames every 10 ms; Exudyn's `SimulationSettings()` — generalized-α with spectral radius 0.9, modified Newton \
         (one Jacobian for the run unless it stalls), relative tolerance 1e-8, its dense linear \
         solver, 5×5 Gauss points, ASCII solution file every 10 ms — with the end time, the number \
         of steps and the sensor period (every step) set. One setting is changed for a reason of \
         the model: Exudyn 1.13.6 has no analytic Jacobian for a connector on a `NodePointSlope12`'s \
         frame (`CNodePointSlope12::GetRotationJacobianTTimesVector_q: not implemented!`), so the soft \
         pendulum's connector Jacobian is taken by finite differences \
         (`newton.numericalDifferentiation.forODE2Connectors = True`).",
        our_settings(compared),
        compared.iter().map(|(_, _, p)| p.ours.summary.lblt_fallbacks + p.ours.summary.lu_fallbacks).sum::<usize>(),
    ));
    md.blank();
    md.line(
        "Ratio = Exudyn's solve time / our whole-process time (> 1: we are faster). History \
         difference = largest |Δz| of the corner over 0.1 s, ours against Exudyn's (interpolated), \
         over the range of Exudyn's z; distance = largest 3-D distance between the two corners over \
         the same range.",
    );
    md.blank();
    let rows: Vec<Vec<String>> = compared
        .iter()
        .map(|(p, n, pair)| {
            let (o, t, a) = (&pair.ours, &pair.theirs, &pair.agreement);
            vec![
                p.what.to_string(),
                format!("{n}×{n}"),
                format!("{} / {}", o.summary.dof_free, t.get("ode2_coordinates")),
                format!("{} ({} CPU)", fmt_s(o.wall), cpu(o.cpu_s)),
                format!("{} ({} CPU)", fmt_s(t.get("solve_s")), fmt_s(t.get("solve_cpu_s"))),
                fmt_s(t.wall),
                format!("{:.1}×", t.get("solve_s") / o.wall),
                o.cpu_s.map(|c| format!("{:.1}×", t.get("solve_cpu_s") / c)).unwrap_or_else(|| "–".into()),
                format!("{} / {}", o.summary.newton_iterations, t.get("newton_iterations")),
                format!("{:.2} / {:.2} mm", 1e3 * a.drop_a, 1e3 * a.drop_b),
                fmt_pct(a.z.max_pct()),
                fmt_pct(100.0 * a.distance / a.z.range),
            ]
        })
        .collect();
    md.table(
        &[
            "problem",
            "mesh",
            "free DOF ours / Exudyn ODE2",
            "ours: process",
            "Exudyn: solve",
            "Exudyn: process",
            "ratio (wall)",
            "ratio (CPU)",
            "Newton its ours / Exudyn",
            "corner drop at 0.1 s, ours / Exudyn",
            "history difference (z, of range)",
            "distance (of z range)",
        ],
        &rows,
    );
    time_table(&mut md, compared);
    notes(&mut md, compared, steps);
    if let Some(steps) = steps {
        accuracy::step_table(&mut md, steps);
        accuracy::adaptive_table(&mut md, steps);
    }
    md
}

/// Where our whole-process time goes (summary.json's wall times) beside Exudyn's counts.
fn time_table(md: &mut Md, compared: &[(&Problem, usize, Pair)]) {
    md.line(
        "Where the time goes: ours from `summary.json` (assembly = residuals and tangents, the \
         factorizations and triangular solves, output on the calling thread, and the rest of the \
         process — start-up, scene building, the output thread's join), Exudyn's from its solver's \
         counters.",
    );
    md.blank();
    let rows: Vec<Vec<String>> = compared
        .iter()
        .map(|(p, n, pair)| {
            let (o, t) = (&pair.ours, &pair.theirs);
            let w = &o.summary.wall_time_s;
            let (f, s) = (w.factorization.unwrap_or(0.0), w.solve.unwrap_or(0.0));
            vec![
                p.what.to_string(),
                format!("{n}×{n}"),
                fmt_s(o.wall),
                fmt_s(w.assembly),
                format!("{} ({})", fmt_s(f), o.summary.factorizations),
                fmt_s(s),
                fmt_s(w.output),
                fmt_s(o.wall - w.assembly - f - s - w.output),
                format!("{} / {}", t.get("newton_iterations"), t.get("jacobians")),
                fmt_s(t.get("solve_s") / t.get("newton_iterations")),
            ]
        })
        .collect();
    md.table(
        &[
            "problem",
            "mesh",
            "ours: process",
            "assembly",
            "factorizations (count)",
            "solves",
            "output",
            "rest",
            "Exudyn Newton its / Jacobians",
            "Exudyn solve per Newton it",
        ],
        &rows,
    );
}

/// Our integrator settings as the runs report them (summary.json, defaults filled in).
fn our_settings(compared: &[(&Problem, usize, Pair)]) -> String {
    let Some((_, _, pair)) = compared.first() else { return "–".into() };
    let i = &pair.ours.summary.integrator;
    let scheme = match i.scheme {
        origami_run::Scheme::GeneralizedAlpha { rho_inf } => format!("generalized-α ρ∞ = {rho_inf}"),
        other => format!("{other:?}"),
    };
    format!("{scheme}, {} Newton, tolerance {:e}", i.newton, i.tolerance)
}

fn notes(md: &mut Md, compared: &[(&Problem, usize, Pair)], steps: Option<&accuracy::Steps>) {
    let mut verdicts = Vec::new();
    for &n in &MESHES {
        let at: Vec<&Pair> = compared.iter().filter(|c| c.1 == n).map(|c| &c.2).collect();
        if at.is_empty() {
            continue;
        }
        let ratio = at.iter().map(|p| p.theirs.get("solve_s") / p.ours.wall).fold(f64::INFINITY, f64::min);
        let diff = at.iter().map(|p| p.agreement.z.max_pct()).fold(0.0, f64::max);
        verdicts.push(format!(
            "at {n}×{n} our whole process is at least {ratio:.1}× faster than Exudyn's solve (target ≥ 10×: {}) \
             and the corner histories agree within {} of their range (target 2 %: {})",
            if ratio >= 10.0 { "holds" } else { "does not hold" },
            fmt_pct(diff),
            if diff <= 2.0 { "holds" } else { "does not hold" },
        ));
    }
    md.line(&format!(
        "Against the issue's targets (#11, deliver 8), at the same mesh and step: {}. The two elements \
         differ in their bending measure — Exudyn's thin plate measures curvature per reference length, \
         n̂·r_xx/|r_x|, ours n̂·r_xx in the reference frame — so differences of the order strain × bending \
         are expected where the plate stretches while it bends; both also differ in quadrature (5×5 \
         against 4×4) and in ρ∞ (0.9 against 0.8). Over 0.1 s the Dufva–Shabana plate is still close \
         to free fall (½gt² = 49.05 mm at 0.1 s), so its corner history mostly tests mass, gravity and \
         the pin; the soft pendulum's corner swings about its hinge and tests the elastic response and \
         the ground springs as well.",
        verdicts.join("; "),
    ));
    md.blank();
    match steps {
        None => md.line(&format!(
            "`cargo xtask peers --steps` (not run for this table) adds accuracy against cost for both codes \
             at fixed steps ({:?} ms, {m}×{m} meshes), each against a fine-step reference of its own at \
             {} ms, and equal accuracy: our adaptive step at accuracy targets against Exudyn's fixed steps.",
            accuracy::STUDY_STEPS_MS,
            accuracy::REFERENCE_STEP_MS,
            m = accuracy::STUDY_MESH,
        )),
        Some(steps) => md.line(&accuracy::equal_verdict(steps, &PROBLEMS).unwrap_or_else(|| {
            "The tables below give accuracy against cost at fixed steps; equal accuracy is not measured \
             (see below)."
                .into()
        })),
    }
    md.blank();
}

/// Replaces the section `SECTION` of `path` (from its heading to the next `## ` heading or the end)
/// with `body`, or appends it.
fn write_section(path: &Path, body: &str) -> Result<(), String> {
    let old = std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let new = replace_section(&old, body);
    std::fs::write(path, new).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    eprintln!("wrote the section \"{}\" of {}", &SECTION[3..], path.display());
    Ok(())
}

fn replace_section(old: &str, body: &str) -> String {
    let heading = format!("\n{SECTION}");
    let body = body.trim_end();
    match old.find(&heading) {
        Some(start) => {
            let after = start + heading.len();
            match old[after..].find("\n## ") {
                Some(k) => format!("{}\n{body}\n\n{}", &old[..start], &old[after + k + 1..]),
                None => format!("{}\n{body}\n", &old[..start]),
            }
        }
        None => format!("{}\n\n{body}\n", old.trim_end()),
    }
}

#[path = "peers_accuracy.rs"]
mod accuracy;

#[cfg(test)]
#[path = "peers_tests.rs"]
mod tests;
