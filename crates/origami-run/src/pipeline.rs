//! One run: the integrator the scene asks for, driven over the assembled system, each accepted
//! state handed to the recorder and to an [`Observer`], ending in a [`RunSummary`].

use crate::adapter::Timed;
use crate::error::{Result, RunError};
use crate::recorder::Recorder;
use crate::rejections::{Counting, Rejection, RejectionLog};
use crate::summary::{
    CholeskySummary, Coefficients, Files, IntegratorSummary, OrderingSummary, RunStatus, RunSummary, WallTimes,
};
use ancf_assembly::{Output, System};
use origami_scene::{BuiltScene, IntegratorKind, IntegratorSettings, NewtonKind};
use solver::cholesky::Ordering;
use solver::integrator::{
    simulate, AdaptiveStep, DriverOptions, ErrorModel, GeneralizedAlpha, GeneralizedAlphaForm, Integrator, Newmark,
    NewtonOptions, NewtonStrategy,
};
use solver::iteration_solver::{FactorizationMethod, IterationSolver};
use solver::linear::{iteration_matrix, FactorizationKind, IterationCoefficients};
use solver::statics::{LineSearch, StaticOptions, StaticSolver};
use solver::{Evaluation, Pattern, SolverError};
use std::cell::RefCell;
use std::ops::ControlFlow;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// One accepted step (or load level), as an [`Observer`] sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepEvent {
    /// Time reached (load factor for a static run).
    pub time: f64,
    /// Fraction of the run done, in [0, 1].
    pub fraction: f64,
    /// Size of this step (s; load increment for a static run).
    pub step_size: f64,
    /// Newton iterations of this step.
    pub newton_iterations: usize,
    /// Accepted steps so far.
    pub accepted: usize,
    /// Rejected attempts so far.
    pub rejected: usize,
    /// Whether `time` is a load factor.
    pub static_run: bool,
}

/// What watches a run: progress, rejections, and whether to stop.
pub trait Observer {
    /// After every accepted step (load level).
    fn step(&mut self, event: &StepEvent) {
        let _ = event;
    }
    /// Every accepted state (free positions `q` and velocities `v` at `time`, as recorded), before
    /// [`Observer::step`]; e.g. to keep the last one.
    fn state(&mut self, time: f64, q: &[f64], v: &[f64]) {
        let _ = (time, q, v);
    }
    /// After every rejected attempt.
    fn rejection(&mut self, rejection: &Rejection) {
        let _ = rejection;
    }
    /// Asked after every accepted step: `true` ends the run there, with every file flushed and
    /// the summary's status [`RunStatus::Interrupted`].
    fn stop_requested(&mut self) -> bool {
        false
    }
}

/// An observer that watches nothing.
impl Observer for () {}

/// Where a run writes and what it calls its scene.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// The scene as named in the summary (`scene`).
    pub scene: String,
    /// Output folder (created if missing).
    pub out: PathBuf,
    /// When the run started (the summary's total wall time counts from here; e.g. before the
    /// scene was read).
    pub started: Instant,
}

impl RunOptions {
    /// Options for a run of `scene` into `out`, started now.
    pub fn new(scene: impl Into<String>, out: impl Into<PathBuf>) -> Self {
        RunOptions { scene: scene.into(), out: out.into(), started: Instant::now() }
    }
}

/// Totals of a run, for the summary.
#[derive(Default)]
struct Totals {
    accepted: usize,
    rejected: usize,
    newton_iterations: usize,
    factorizations: usize,
    lblt_fallbacks: usize,
    lu_fallbacks: usize,
    full_newton_fallbacks: usize,
    factorize: Option<Duration>,
    solve: Option<Duration>,
    final_time: f64,
    rejections: Vec<Rejection>,
    interrupted: bool,
}

/// What the stepping loops share.
struct Stepper<'o> {
    rec: Recorder,
    observer: &'o mut dyn Observer,
    totals: Totals,
    /// Why the run stopped early (a failed step, a result file).
    failure: Option<String>,
}

impl Stepper<'_> {
    /// Record an accepted state and tell the observer; `Break` to stop the run.
    fn accepted(&mut self, t: f64, q: &[f64], v: &[f64], event: StepEvent) -> ControlFlow<()> {
        let stop = self.observer.stop_requested();
        if let Err(e) = self.rec.record(t, q, v, stop) {
            self.failure = Some(format!("writing results failed: {e}"));
            return ControlFlow::Break(());
        }
        self.observer.state(t, q, v);
        self.observer.step(&event);
        if stop {
            self.totals.interrupted = true;
            return ControlFlow::Break(());
        }
        ControlFlow::Continue(())
    }
}

/// [`run`] on a worker thread of a rayon pool of its own (as many threads as rayon's default: the
/// available cores, or `RAYON_NUM_THREADS`), the calling thread waiting for it.
///
/// The assembly evaluates the plates in parallel with rayon. Called from outside a pool, as
/// [`run`] is by a program's main thread, every parallel evaluation is handed to the pool's
/// threads while the caller sleeps until they finish, which costs thread wake-ups on each of the
/// run's thousands of residuals. From a worker, the evaluation is a fork–join with the other
/// workers, and the worker does its own share. The results are bitwise the same (the scatter is
/// serial and in element order either way); docs/performance.md ("The run on a rayon worker")
/// has the measured gain.
///
/// The observer is called on the worker, so it must be [`Send`]. Use [`run`] when it has to run
/// on the calling thread (an interpreter's signal checks). Called on a rayon worker already (a
/// sweep's pool), this is [`run`] there, without a pool of its own that would add threads to the
/// sweep's; so it is when the pool cannot be created (no threads available).
pub fn run_on_pool(
    built: &Arc<BuiltScene>,
    options: &RunOptions,
    observer: &mut (dyn Observer + Send),
) -> Result<RunSummary> {
    if rayon::current_thread_index().is_some() {
        return run(built, options, observer);
    }
    match rayon::ThreadPoolBuilder::new().build() {
        Ok(pool) => pool.install(|| run(built, options, observer)),
        Err(_) => run(built, options, observer),
    }
}

/// Run a built scene: integrate it, stream probes.csv, energy.csv and frames into `options.out`,
/// and return the summary (not yet written: [`RunSummary::write`]). A failed step is no error but
/// a summary with [`RunStatus::Failed`]; errors are what keeps the run from starting (the output
/// folder, the result files).
pub fn run(built: &Arc<BuiltScene>, options: &RunOptions, observer: &mut dyn Observer) -> Result<RunSummary> {
    let dir = &options.out;
    std::fs::create_dir_all(dir).map_err(RunError::io(dir))?;
    let system = &built.system;
    let settings = built.settings.integrator;
    let static_run = matches!(settings.kind, IntegratorKind::Static { .. });
    let rec = Recorder::new(built, dir, static_run)?;
    let mut sys = Timed::new(system);
    let q0 = system.reference_free();
    let v0 = vec![0.0; q0.len()];
    let mut st = Stepper { rec, observer, totals: Totals::default(), failure: None };
    if let Err(e) = st.rec.record(0.0, &q0, &v0, false) {
        st.failure = Some(format!("writing results failed: {e}"));
    }
    let coefficients = match st.failure {
        Some(_) => None,
        None if static_run => {
            run_static(&mut st, &mut sys, &settings, &q0);
            Some(IterationCoefficients { mass: 0.0, damping: 0.0, stiffness: 1.0 })
        }
        None => run_dynamic(&mut st, &mut sys, &settings, &q0, &v0),
    };
    let finished = st.rec.finish();
    if let (Err(e), None) = (finished, &st.failure) {
        st.failure = Some(format!("writing results failed: {e}"));
    }
    let (evaluations, evaluate) = (sys.evaluations, sys.evaluate_time);
    let condition = coefficients.map(|c| condition_estimate(system, &q0, &v0, 0.0, c));
    let mut summary = summarize(built, options, st, static_run, evaluations, evaluate);
    summary.cholesky = condition.as_ref().and_then(|c| c.1.clone());
    set_condition(&mut summary, static_run, coefficients, condition.map(|c| c.0));
    Ok(summary)
}

fn run_static(st: &mut Stepper<'_>, sys: &mut Timed<'_>, settings: &IntegratorSettings, q0: &[f64]) {
    let IntegratorKind::Static { load_steps } = settings.kind else { return };
    let options = StaticOptions {
        load_steps,
        max_halvings: settings.max_step_halvings.min(u32::MAX as usize) as u32,
        max_iterations: settings.max_iterations,
        increment_tolerance: settings.tolerance,
        residual_tolerance: settings.tolerance,
        ..StaticOptions::default()
    };
    let options = match settings.max_backtracks {
        Some(max_backtracks) => {
            StaticOptions { line_search: LineSearch { max_backtracks, ..options.line_search }, ..options }
        }
        None => options,
    };
    let v0 = vec![0.0; q0.len()];
    let r = StaticSolver::new(&*sys, options).and_then(|mut solver| {
        let mut q = q0.to_vec();
        let mut last = 0.0;
        let r = solver.solve(sys, &mut q, |rep| {
            st.totals.accepted += 1;
            st.totals.final_time = rep.load_factor;
            let event = StepEvent {
                time: rep.load_factor,
                fraction: rep.load_factor.clamp(0.0, 1.0),
                step_size: rep.load_factor - last,
                newton_iterations: rep.iterations,
                accepted: st.totals.accepted,
                rejected: 0,
                static_run: true,
            };
            last = rep.load_factor;
            st.accepted(rep.load_factor, rep.q, &v0, event)
        });
        st.totals.factorizations = solver.linear_solver().factorizations();
        st.totals.lu_fallbacks = solver.linear_solver().counts().lu_fallbacks;
        st.totals.lblt_fallbacks = solver.linear_solver().counts().lblt_fallbacks;
        r
    });
    match r {
        Ok(stats) => {
            let t = &mut st.totals;
            t.accepted = stats.load_levels;
            t.rejected = stats.rejected_levels;
            t.newton_iterations = stats.newton_iterations;
            t.factorizations = stats.factorizations;
            t.factorize = Some(stats.timing.factorize);
            t.solve = Some(stats.timing.solve);
            t.final_time = stats.load_factor;
        }
        Err(e) => {
            st.failure.get_or_insert(e.to_string());
        }
    }
}

/// The Newton options of the scene.
fn newton_options(settings: &IntegratorSettings) -> NewtonOptions {
    let newton = NewtonOptions {
        strategy: match settings.newton {
            NewtonKind::Full => NewtonStrategy::Full,
            NewtonKind::Modified => NewtonStrategy::MODIFIED,
        },
        max_iterations: settings.max_iterations,
        increment_tolerance: settings.tolerance,
        residual_tolerance: settings.tolerance,
        corotate: settings.corotate,
        ..NewtonOptions::default()
    };
    match settings.max_backtracks {
        Some(max_backtracks) => NewtonOptions { max_backtracks, ..newton },
        None => newton,
    }
}

/// The time integrator the scene asks for.
pub fn integrator_for(
    system: &dyn solver::SecondOrderSystem,
    settings: &IntegratorSettings,
) -> std::result::Result<Box<dyn Integrator>, SolverError> {
    let newton = newton_options(settings);
    let boxed = |i: Box<dyn Integrator>| i;
    match settings.kind {
        IntegratorKind::GeneralizedAlpha { rho_inf } => {
            GeneralizedAlpha::new(system, rho_inf, GeneralizedAlphaForm::ArnoldBruls, newton)
                .map(|i| boxed(Box::new(i)))
        }
        IntegratorKind::Newmark { energy_conserving: true, energy_dissipation, .. } => {
            Newmark::energy_decaying(system, energy_dissipation, newton).map(|i| boxed(Box::new(i)))
        }
        IntegratorKind::Newmark { beta, gamma, energy_conserving: false, .. } => {
            Newmark::new(system, beta, gamma, newton).map(|i| boxed(Box::new(i)))
        }
        IntegratorKind::Static { .. } => Err(SolverError::InvalidParameter {
            name: "kind",
            value: f64::NAN,
            reason: "static is not a time integrator",
        }),
    }
}

/// The driver options of the scene. An adaptive run aims at `integrator.accuracy` with the
/// scheme's error model (docs/solver.md, "Adaptive steps"); it starts from `time_step`, may halve
/// it `max_step_halvings` times and grow it to 100 steps (at most the duration).
fn driver_options(settings: &IntegratorSettings) -> std::result::Result<DriverOptions, SolverError> {
    let h = settings.time_step;
    let mut driver = DriverOptions::new(settings.duration, h);
    driver.max_halvings = settings.max_step_halvings.min(u32::MAX as usize) as u32;
    if settings.adaptive {
        let model = match settings.kind {
            IntegratorKind::GeneralizedAlpha { rho_inf } => ErrorModel::generalized_alpha(rho_inf)?,
            // The mean-value forms keep average acceleration's kinematics (β = ¼, γ = ½).
            IntegratorKind::Newmark { energy_conserving: true, .. } => ErrorModel::newmark(0.25, 0.5),
            IntegratorKind::Newmark { beta, gamma, .. } => ErrorModel::newmark(beta, gamma),
            IntegratorKind::Static { .. } => return Ok(driver),
        };
        let min_step = h * 0.5f64.powi(settings.max_step_halvings.min(60) as i32);
        let max_step = (100.0 * h).min(settings.duration);
        driver.adaptive = Some(AdaptiveStep::new(settings.accuracy, model, min_step, max_step));
    }
    Ok(driver)
}

/// Integrate; returns the iteration-matrix coefficients of the nominal step.
fn run_dynamic(
    st: &mut Stepper<'_>,
    sys: &mut Timed<'_>,
    settings: &IntegratorSettings,
    q0: &[f64],
    v0: &[f64],
) -> Option<IterationCoefficients> {
    let mut inner = match integrator_for(&*sys, settings) {
        Ok(i) => i,
        Err(e) => {
            st.failure = Some(format!("cannot set up the integrator: {e}"));
            return None;
        }
    };
    let log = RefCell::new(RejectionLog::default());
    let mut integ = Counting::new(inner.as_mut(), &log);
    let coefficients = integ.iteration_coefficients(settings.time_step);
    let driver = match driver_options(settings) {
        Ok(d) => d,
        Err(e) => {
            st.failure = Some(format!("cannot set up the integrator: {e}"));
            return None;
        }
    };
    let duration = settings.duration;
    let r = integ.initialize(sys, 0.0, q0, v0).and_then(|_| {
        let observe = |rep: &solver::integrator::StepReport<'_>| {
            let (fresh, rejected) = {
                let mut log = log.borrow_mut();
                (log.take_new(), log.rejected())
            };
            fresh.iter().for_each(|r| st.observer.rejection(r));
            st.totals.accepted += 1;
            st.totals.final_time = rep.t;
            let event = StepEvent {
                time: rep.t,
                fraction: if duration > 0.0 { (rep.t / duration).clamp(0.0, 1.0) } else { 1.0 },
                step_size: rep.stats.step_size,
                newton_iterations: rep.stats.newton_iterations,
                accepted: st.totals.accepted,
                rejected,
                static_run: false,
            };
            st.accepted(rep.t, rep.q, rep.v, event)
        };
        simulate(&mut integ, sys, &driver, observe, |_| {})
    });
    let c = integ.counters();
    log.borrow_mut().take_new().iter().for_each(|r| st.observer.rejection(r));
    let log = log.into_inner();
    let t = &mut st.totals;
    t.rejected = log.rejected();
    t.rejections = log.log;
    t.newton_iterations = c.newton_iterations;
    t.factorizations = c.factorizations;
    t.lu_fallbacks = c.lu_fallbacks;
    t.lblt_fallbacks = c.lblt_fallbacks;
    t.full_newton_fallbacks = c.full_newton_fallbacks;
    t.factorize = Some(c.timing.factorize);
    t.solve = Some(c.timing.solve);
    if let Err(e) = r {
        st.failure.get_or_insert(e.to_string());
    }
    coefficients
}

/// The summary of a finished run (without the condition estimate).
fn summarize(
    built: &BuiltScene,
    options: &RunOptions,
    st: Stepper<'_>,
    static_run: bool,
    evaluations: usize,
    evaluate: Duration,
) -> RunSummary {
    let system = &built.system;
    let settings = &built.settings.integrator;
    let Stepper { rec, totals, failure, .. } = st;
    let recorded = &rec.recorded;
    let status = match (&failure, totals.interrupted) {
        (Some(_), _) => RunStatus::Failed,
        (None, true) => RunStatus::Interrupted,
        (None, false) => RunStatus::Completed,
    };
    let max_backtracks = settings.max_backtracks.unwrap_or(if static_run {
        LineSearch::default().max_backtracks
    } else {
        NewtonOptions::default().max_backtracks
    });
    let secs = |d: Duration| d.as_secs_f64();
    RunSummary {
        title: built.title.clone(),
        scene: options.scene.clone(),
        status,
        failure,
        effects: built.effects.clone(),
        assembled: system.effects().to_vec(),
        notes: built.notes.clone(),
        warnings: built.warnings.clone(),
        dof_total: system.dof_total(),
        dof_free: system.dof_free(),
        plate_elements: system.model().elements().len() - built.bodies.len(),
        crease_tsdas: built.crease_connectors.len(),
        integrator: IntegratorSummary::new(settings, max_backtracks),
        final_time: totals.final_time,
        time_is_load_factor: static_run,
        accepted_steps: totals.accepted,
        rejected_steps: totals.rejected,
        rejections: totals.rejections,
        newton_iterations: totals.newton_iterations,
        evaluations,
        factorizations: totals.factorizations,
        lblt_fallbacks: totals.lblt_fallbacks,
        lu_fallbacks: totals.lu_fallbacks,
        full_newton_fallbacks: totals.full_newton_fallbacks,
        wall_time_s: WallTimes {
            assembly: secs(evaluate),
            factorization: totals.factorize.map(secs),
            solve: totals.solve.map(secs),
            output: secs(rec.output_time),
            output_thread: secs(recorded.busy),
            output_files: secs(recorded.files),
            total: secs(options.started.elapsed()),
        },
        condition_estimate: None,
        condition_estimate_error: None,
        condition_matrix: String::new(),
        condition_coefficients: None,
        cholesky: None,
        energy_balance: recorded.balance.report(!static_run),
        probe_rows: recorded.probe_rows,
        energy_rows: recorded.energy_rows,
        frames: recorded.frames,
        files: Files {
            probes: "probes.csv".into(),
            energy: "energy.csv".into(),
            series: built.settings.output.vtk.then(|| "series.pvd".to_string()),
        },
    }
}

/// The condition fields of the summary: the estimate of the matrix whose coefficients the
/// integrator reported (`None`: it reported none, or the run never got to set it up).
fn set_condition(
    summary: &mut RunSummary,
    static_run: bool,
    coefficients: Option<IterationCoefficients>,
    estimate: Option<Result<f64>>,
) {
    match estimate {
        Some(Ok(k)) => summary.condition_estimate = Some(k),
        Some(Err(e)) => summary.condition_estimate_error = Some(e.to_string()),
        None => summary.condition_estimate_error = Some("no iteration coefficients".to_string()),
    }
    summary.condition_matrix = match (static_run, coefficients) {
        (true, _) => "K at the reference state (static tangent)".to_string(),
        (false, Some(c)) => {
            format!("S = c_M M + c_C C + K at the reference state, c_M = {:e} 1/s^2, c_C = {:e} 1/s", c.mass, c.damping)
        }
        (false, None) => String::new(),
    };
    summary.condition_coefficients =
        coefficients.map(|c| Coefficients { mass: c.mass, damping: c.damping, stiffness: c.stiffness });
}

/// κ₁ estimate of `S = c_M M + c_C C + c_K K` at the state (q, v, t), factorized as the
/// integrator factorizes it: Cholesky of the symmetric part, LU where that is not positive
/// definite — not a separate COLAMD LU of the whole `S`, which on large sheets cost more time
/// and memory before the first step than the steps themselves (docs/performance.md).
fn condition_estimate(
    system: &System,
    q: &[f64],
    v: &[f64],
    t: f64,
    c: IterationCoefficients,
) -> (Result<f64>, Option<CholeskySummary>) {
    let n = system.dof_free();
    let nnz = system.row_idx().len();
    let mut ws = system.workspace();
    let mut ev = Evaluation::new(n, nnz);
    let Evaluation { force, stiffness, damping } = &mut ev;
    if let Err(e) =
        system.evaluate(&mut ws, q, v, t, Output { force, stiffness: Some(stiffness), damping: Some(damping) })
    {
        return (Err(RunError::Evaluation(e)), None);
    }
    let mut s = vec![0.0; nnz];
    let pattern = Pattern { col_ptr: system.col_ptr(), row_idx: system.row_idx() };
    let mut solver = match iteration_matrix(c, system.mass(), &ev.damping, &ev.stiffness, &mut s)
        .and_then(|_| IterationSolver::new(n, pattern, FactorizationMethod::Cholesky, FactorizationKind::Auto))
    {
        Ok(solver) => solver,
        Err(e) => return (Err(RunError::Solver(e)), None),
    };
    let factor = solver.cholesky().map(|ch| CholeskySummary {
        matrix_lower_nnz: ch.lower_nnz(),
        orderings: ch
            .ordering_costs()
            .iter()
            .map(|o| OrderingSummary {
                ordering: match o.ordering {
                    Ordering::Amd => "amd".into(),
                    Ordering::NestedDissection => "nested-dissection".into(),
                },
                factor_nnz: o.factor_nnz,
                flops: o.flops,
            })
            .collect(),
    });
    let estimate = solver.factorize(&s).and_then(|_| solver.condition_estimate());
    (estimate.map_err(RunError::Solver), factor)
}
