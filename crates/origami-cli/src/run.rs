//! `origami run`: integrate a scene and stream its results to disk.

use crate::output::{self, Csv, Frame, Series};
use crate::CliError;
use ancf_assembly::{Output, System, Workspace};
use ancf_element::ElasticEnergy;
use anyhow::{Context, Result};
use origami_scene::{BuiltScene, IntegratorKind, NewtonKind, ProbeKind, ResolvedProbe};
use serde_json::{json, Value};
use solver::integrator::{
    simulate, AdaptiveStep, Counters, DriverOptions, GeneralizedAlpha, GeneralizedAlphaForm, Integrator, Newmark,
    NewtonOptions, NewtonStrategy, StepStats,
};
use solver::linear::{iteration_matrix, IterationCoefficients, SparseLu};
use solver::statics::{LineSearch, StaticOptions, StaticSolver};
use solver::{Evaluation, Pattern, Request, SecondOrderSystem, SolverError, SystemError};
use std::io::IsTerminal;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Options of `origami run`.
pub struct RunArgs {
    /// Scene file.
    pub scene: PathBuf,
    /// Output folder.
    pub out: PathBuf,
    /// No progress bar.
    pub quiet: bool,
}

// ---------------------------------------------------------------------------------------------
// The assembled system as the solver sees it (a shared borrow, so that the recorder can evaluate
// energies of the same system while the driver holds this one mutably).

struct Sys<'a> {
    system: &'a System,
    ws: Workspace,
    evaluations: usize,
    evaluate_time: Duration,
}

impl SecondOrderSystem for Sys<'_> {
    fn dof(&self) -> usize {
        self.system.dof_free()
    }
    fn pattern(&self) -> Pattern<'_> {
        Pattern { col_ptr: self.system.col_ptr(), row_idx: self.system.row_idx() }
    }
    fn mass(&self) -> &[f64] {
        self.system.mass()
    }
    fn evaluate(
        &mut self,
        q: &[f64],
        v: &[f64],
        t: f64,
        request: Request,
        out: &mut Evaluation,
    ) -> std::result::Result<(), SystemError> {
        let start = Instant::now();
        let Evaluation { force, stiffness, damping } = out;
        let output = if request.tangent {
            Output { force, stiffness: Some(stiffness), damping: Some(damping) }
        } else {
            Output { force, stiffness: None, damping: None }
        };
        let r = self.system.evaluate(&mut self.ws, q, v, t, output);
        self.evaluations += 1;
        self.evaluate_time += start.elapsed();
        r.map_err(|e| Box::new(e) as SystemError)
    }
    fn potential(&mut self, q: &[f64], force: &mut [f64]) -> std::result::Result<Option<f64>, SystemError> {
        let start = Instant::now();
        let r = self.system.potential(&mut self.ws, q, force);
        self.evaluations += 1;
        self.evaluate_time += start.elapsed();
        r.map(Some).map_err(|e| Box::new(e) as SystemError)
    }
    fn dof_scale(&self, dof: usize) -> f64 {
        self.system.dof_scale(dof)
    }
    fn describe_dof(&self, dof: usize) -> String {
        self.system.describe_dof(dof)
    }
}

/// An integrator that also counts failed and reverted attempts (exact rejected-step counts even
/// when the driver gives up).
struct Counting<'a> {
    inner: &'a mut dyn Integrator,
    failed: usize,
    reverted: usize,
    /// The first [`REJECTION_LOG_LIMIT`] rejected attempts, for summary.json `rejections`.
    log: Vec<serde_json::Value>,
}

/// How many rejected attempts summary.json lists one by one (the count is always complete).
const REJECTION_LOG_LIMIT: usize = 100;

impl Counting<'_> {
    fn note(&mut self, entry: impl FnOnce() -> serde_json::Value) {
        if self.log.len() < REJECTION_LOG_LIMIT {
            self.log.push(entry());
        }
    }
}

impl Integrator for Counting<'_> {
    fn initialize(
        &mut self,
        system: &mut dyn SecondOrderSystem,
        t0: f64,
        q0: &[f64],
        v0: &[f64],
    ) -> std::result::Result<StepStats, SolverError> {
        self.inner.initialize(system, t0, q0, v0)
    }
    fn step(&mut self, system: &mut dyn SecondOrderSystem, h: f64) -> std::result::Result<StepStats, SolverError> {
        let t = self.inner.time();
        let r = self.inner.step(system, h);
        if let Err(e) = &r {
            self.failed += 1;
            self.note(|| match e {
                SolverError::StepFailed {
                    reason,
                    iterations,
                    residual,
                    increment,
                    worst_dof,
                    worst_dof_description,
                    ..
                } => json!({
                    "time": t,
                    "step_size": h,
                    "reason": reason.to_string(),
                    "newton_iterations": iterations,
                    "scaled_residual": residual, // NaN is written as null
                    "scaled_increment": increment,
                    "worst_dof": worst_dof,
                    "worst_dof_description": worst_dof_description,
                }),
                other => json!({ "time": t, "step_size": h, "reason": other.to_string() }),
            });
        }
        r
    }
    fn time(&self) -> f64 {
        self.inner.time()
    }
    fn position(&self) -> &[f64] {
        self.inner.position()
    }
    fn velocity(&self) -> &[f64] {
        self.inner.velocity()
    }
    fn acceleration(&self) -> &[f64] {
        self.inner.acceleration()
    }
    fn counters(&self) -> Counters {
        self.inner.counters()
    }
    fn revert(&mut self) -> bool {
        let r = self.inner.revert();
        if r {
            self.reverted += 1;
            let t = self.inner.time();
            self.note(|| json!({ "time": t, "reason": "local error estimate above the adaptive tolerance" }));
        }
        r
    }
}

// ---------------------------------------------------------------------------------------------
// Recording: probes, energies, frames — on a writer thread beside the integration.

/// Bytes of state copies the queue to the writer thread may hold.
const QUEUE_BYTES: usize = 4 << 20;
/// States are handed over in batches (fewer wake-ups of the writer): up to this many bytes or
/// states, or whatever accumulated within [`BATCH_TIME`].
const BATCH_BYTES: usize = 64 << 10;
const BATCH_STATES: usize = 32;
const BATCH_TIME: Duration = Duration::from_millis(50);

/// One accepted state: time (or load factor), free positions, free velocities.
type State = (f64, Vec<f64>, Vec<f64>);

enum ToWriter {
    States(Vec<State>),
    Finish,
}

/// What the writer thread reports when the run ends (summary.json fields).
#[derive(Default)]
struct Recorded {
    balance: BalanceMonitor,
    probe_rows: usize,
    energy_rows: usize,
    frames: usize,
    /// The writer thread's busy time (energies, frame fields, files) and the files' part of it.
    busy: Duration,
    files: Duration,
}

type WriterResult = (Recorded, Result<()>);

/// Records accepted states on a writer thread: the integration hands over a copy of each state and
/// goes on while the energies, probes and frames of the states before it are computed and written, in
/// order and with the same arithmetic as in line. The queue is bounded ([`QUEUE_BYTES`]): the
/// integration waits when the writer falls behind. [`Recorder::finish`] drains it and flushes
/// every file; an error of the writer comes back from a later [`Recorder::record`] or from
/// `finish`.
struct Recorder {
    queue: Option<std::sync::mpsc::SyncSender<ToWriter>>,
    worker: Option<std::thread::JoinHandle<WriterResult>>,
    pending: Vec<State>,
    batch: usize,
    last_sent: Instant,
    vtk: bool,
    /// Time the integration spent on output: copying states, waiting for a full queue and for the
    /// writer to finish.
    output_time: Duration,
    recorded: Recorded,
}

impl Recorder {
    fn new(built: &Arc<BuiltScene>, dir: &Path, static_run: bool) -> Result<Self> {
        let state_bytes = 16 * built.system.dof_free().max(1);
        let batch = (BATCH_BYTES / state_bytes).clamp(1, BATCH_STATES);
        let depth = (QUEUE_BYTES / (batch * state_bytes)).clamp(2, 64);
        let (queue, batches) = std::sync::mpsc::sync_channel::<ToWriter>(depth);
        let (ready_tx, ready) = std::sync::mpsc::sync_channel::<Result<()>>(1);
        let vtk = built.settings.output.vtk;
        let (built, dir) = (Arc::clone(built), dir.to_path_buf());
        let worker = std::thread::Builder::new()
            .name("origami-output".into())
            .spawn(move || -> WriterResult {
                let mut rec = match Recording::new(&built, &dir, static_run) {
                    Ok(rec) => rec,
                    Err(e) => {
                        let _ = ready_tx.send(Err(e));
                        return (Recorded::default(), Ok(()));
                    }
                };
                let _ = ready_tx.send(Ok(()));
                // Until `Finish`, an error, or the integration side is gone.
                let mut result = Ok(());
                'run: for message in batches.iter() {
                    let ToWriter::States(states) = message else { break };
                    for (t, q, v) in states {
                        if let Err(e) = rec.record(t, &q, &v) {
                            result = Err(e);
                            break 'run;
                        }
                    }
                }
                let finished = rec.finish();
                (rec.recorded(), result.and(finished))
            })
            .context("cannot start the output thread")?;
        ready.recv().context("the output thread stopped")??;
        Ok(Recorder {
            queue: Some(queue),
            worker: Some(worker),
            pending: Vec::with_capacity(batch),
            batch,
            last_sent: Instant::now(),
            vtk,
            output_time: Duration::ZERO,
            recorded: Recorded::default(),
        })
    }

    /// Hand one accepted state to the writer thread.
    fn record(&mut self, t: f64, q: &[f64], v: &[f64]) -> Result<()> {
        let start = Instant::now();
        self.pending.push((t, q.to_vec(), v.to_vec()));
        let interrupted = INTERRUPTED.load(Ordering::SeqCst);
        let sent = if self.pending.len() >= self.batch || self.last_sent.elapsed() >= BATCH_TIME || interrupted {
            self.send()
        } else {
            Ok(())
        };
        self.output_time += start.elapsed();
        if sent.is_err() {
            // The writer stopped on an error: report it.
            return self.finish();
        }
        if interrupted {
            return Err(Interrupted.into());
        }
        Ok(())
    }

    fn send(&mut self) -> std::result::Result<(), ()> {
        self.last_sent = Instant::now();
        if self.pending.is_empty() {
            return Ok(());
        }
        let states = std::mem::replace(&mut self.pending, Vec::with_capacity(self.batch));
        match &self.queue {
            Some(queue) => queue.send(ToWriter::States(states)).map_err(|_| ()),
            None => Err(()),
        }
    }

    /// Wait until the writer has recorded every state handed over, written the last one as a frame
    /// and flushed every file (at the end of every run, completed, failed or interrupted).
    fn finish(&mut self) -> Result<()> {
        let start = Instant::now();
        if self.send().is_ok() {
            if let Some(queue) = self.queue.take() {
                let _ = queue.send(ToWriter::Finish);
            }
        }
        self.queue = None;
        let r = match self.worker.take().map(|w| w.join()) {
            None => Ok(()),
            Some(Ok((recorded, r))) => {
                self.recorded = recorded;
                r
            }
            Some(Err(_)) => Err(anyhow::anyhow!("the output thread panicked")),
        };
        self.output_time += start.elapsed();
        r
    }
}

struct Column {
    probe: usize,
}

/// Watches the energy over the run (summary.json `energy_balance`): the largest growth of the
/// mechanical energy (kinetic + elastic + crease + gravity) beyond its initial value plus the
/// external work — which passive dampers can only lower, so growth means the integration created
/// energy — and the largest drift of `total_balance`, both relative to the energy scale (the
/// largest magnitude any term of the balance reaches).
#[derive(Default)]
struct BalanceMonitor {
    initial: Option<(f64, f64)>,
    max_growth: f64,
    max_growth_time: f64,
    max_drift: f64,
    scale: f64,
}

/// Growth beyond this fraction of the energy scale is reported as a warning.
const ENERGY_GROWTH_WARNING: f64 = 1e-2;

impl BalanceMonitor {
    /// `mechanical` = kinetic + elastic + crease + gravity; `work` = external work so far.
    fn add(&mut self, t: f64, mechanical: f64, work: f64, total: f64, terms: [f64; 6]) {
        let (m0, b0) = *self.initial.get_or_insert((mechanical, total));
        for x in terms {
            if x.is_finite() {
                self.scale = self.scale.max(x.abs());
            }
        }
        let growth = mechanical - m0 - work;
        if growth.is_finite() && growth > self.max_growth {
            self.max_growth = growth;
            self.max_growth_time = t;
        }
        if (total - b0).is_finite() {
            self.max_drift = self.max_drift.max((total - b0).abs());
        }
    }
    fn relative(&self, x: f64) -> f64 {
        if self.scale > 0.0 {
            x / self.scale
        } else {
            0.0
        }
    }
    /// A warning when energy was created beyond [`ENERGY_GROWTH_WARNING`] of the scale.
    fn warning(&self) -> Option<String> {
        let g = self.relative(self.max_growth);
        (g > ENERGY_GROWTH_WARNING).then(|| {
            format!(
                "the mechanical energy grew beyond its initial value plus the external work by {g:.2e} of the \
                 energy scale ({:.3e} J, largest at t = {:.6} s): the integration created energy. Try a smaller \
                 time_step, a smaller rho_inf, or newmark with energy_conserving = true (and energy_dissipation \
                 = 0.05 to damp the fast modes; docs/robustness.md)",
                self.max_growth, self.max_growth_time
            )
        })
    }
}

/// The recording itself, on the writer thread.
struct Recording<'a> {
    system: &'a System,
    probes: &'a [ResolvedProbe],
    ws: Workspace,
    probes_csv: Csv,
    energy_csv: Csv,
    row: Vec<f64>,
    crease_angles: Vec<f64>,
    node_angle: Vec<f64>,
    node_angle_count: Vec<usize>,
    element_energy: Vec<ElasticEnergy>,
    reference_area: Vec<f64>,
    cells: Vec<[usize; 4]>,
    // time integrals
    last: Option<(f64, f64, f64)>,
    dissipated: f64,
    work: f64,
    /// Energy-balance monitor (summary.json `energy_balance`).
    balance: BalanceMonitor,
    // frames
    dir: PathBuf,
    vtk: bool,
    frame_interval: Option<f64>,
    next_frame: f64,
    frames: Vec<(f64, String)>,
    /// `series.pvd`, created with the first frame.
    series: Option<Series>,
    last_frame_t: Option<f64>,
    // last recorded state
    last_state: Option<(f64, Vec<f64>, Vec<f64>)>,
    /// Everything recording costs: energies, frame fields and the files.
    output_time: Duration,
    /// The part of `output_time` spent encoding and writing the files.
    file_time: Duration,
    /// When the CSV tables were last flushed.
    last_flush: Instant,
    columns: Vec<Column>,
}

fn sub(a: &ancf_element::Vec3, b: &ancf_element::Vec3) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

impl<'a> Recording<'a> {
    fn new(built: &'a BuiltScene, dir: &Path, static_run: bool) -> Result<Self> {
        let system = &built.system;
        let model = system.model();
        let mut header = vec!["time".to_string()];
        let mut columns = Vec::new();
        for (i, p) in built.probes.iter().enumerate() {
            match p.kind {
                ProbeKind::Position => {
                    for c in ["x", "y", "z"] {
                        header.push(format!("{}.{c}", p.name));
                    }
                }
                ProbeKind::FoldAngle => header.push(format!("{}.fold_angle", p.name)),
            }
            columns.push(Column { probe: i });
        }
        let probes_csv = Csv::create(&dir.join("probes.csv"), &header)?;
        let energy_header: Vec<String> = [
            "time",
            "kinetic",
            "membrane",
            "bending",
            "crease",
            "gravity",
            "dissipated",
            "actuator_work",
            "total_balance",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        let energy_csv = Csv::create(&dir.join("energy.csv"), &energy_header)?;
        let nodes = model.nodes();
        let cells: Vec<[usize; 4]> = model
            .elements()
            .iter()
            .map(|e| {
                let mut c = [0usize; 4];
                for (k, n) in e.nodes.iter().take(4).enumerate() {
                    c[k] = *n;
                }
                c
            })
            .collect();
        let reference_area = cells
            .iter()
            .map(|c| {
                let p = |k: usize| nodes.get(c[k]).map_or(ancf_element::Vec3::zeros(), |n| n.reference);
                0.5 * (p(2) - p(0)).cross(&(p(3) - p(1))).norm()
            })
            .collect();
        let vtk = built.settings.output.vtk;
        // Frames of an earlier run into the same folder would not belong to this series.
        let _ = std::fs::remove_file(dir.join("series.pvd"));
        if let Ok(entries) = std::fs::read_dir(dir.join("frames")) {
            for e in entries.flatten() {
                let name = e.file_name().to_string_lossy().to_string();
                if name.starts_with("frame_") && (name.ends_with(".vtu") || name.ends_with(".tmp")) {
                    let _ = std::fs::remove_file(e.path());
                }
            }
        }
        if vtk {
            std::fs::create_dir_all(dir.join("frames"))
                .with_context(|| format!("cannot create {}", dir.join("frames").display()))?;
        }
        Ok(Recording {
            system,
            probes: &built.probes,
            ws: system.workspace(),
            probes_csv,
            energy_csv,
            row: Vec::new(),
            crease_angles: Vec::new(),
            node_angle: vec![0.0; nodes.len()],
            node_angle_count: vec![0; nodes.len()],
            element_energy: Vec::new(),
            reference_area,
            cells,
            last: None,
            dissipated: 0.0,
            work: 0.0,
            balance: BalanceMonitor::default(),
            dir: dir.to_path_buf(),
            vtk,
            frame_interval: if static_run { None } else { built.settings.output.frame_interval },
            next_frame: f64::NEG_INFINITY,
            frames: Vec::new(),
            series: None,
            last_frame_t: None,
            last_state: None,
            output_time: Duration::ZERO,
            file_time: Duration::ZERO,
            last_flush: Instant::now(),
            columns,
        })
    }

    /// Record one accepted state: a probes row, an energy row and, when due, a frame.
    fn record(&mut self, t: f64, q: &[f64], v: &[f64]) -> Result<()> {
        let start = Instant::now();
        let e = self.system.energy(&mut self.ws, q, v, t).context("energy evaluation failed")?;
        if let Some((t0, dp0, ep0)) = self.last {
            let dt = t - t0;
            self.dissipated += 0.5 * (dp0 + e.dissipated_power) * dt;
            self.work += 0.5 * (ep0 + e.external_power) * dt;
        }
        self.last = Some((t, e.dissipated_power, e.external_power));
        self.compute_crease_angles();
        let full = self.system.full_state(&self.ws);
        let model = self.system.model();
        let nodes = model.nodes();
        self.row.clear();
        self.row.push(t);
        for col in &self.columns {
            let p = &self.probes[col.probe];
            match p.kind {
                ProbeKind::Position => {
                    let mut m = [0.0; 3];
                    for &n in &p.nodes {
                        if let Some(x) = nodes.get(n).and_then(|n| full.get(n.position)) {
                            for c in 0..3 {
                                m[c] += x[c];
                            }
                        }
                    }
                    let k = p.nodes.len().max(1) as f64;
                    self.row.extend(m.map(|c| c / k));
                }
                ProbeKind::FoldAngle => {
                    let vals: Vec<f64> =
                        p.crease_nodes.iter().filter_map(|&i| self.crease_angles.get(i)).copied().collect();
                    let mean = if vals.is_empty() { f64::NAN } else { vals.iter().sum::<f64>() / vals.len() as f64 };
                    self.row.push(mean);
                }
            }
        }
        let files = Instant::now();
        self.probes_csv.row(&self.row)?;
        self.file_time += files.elapsed();
        let total = e.kinetic + e.membrane + e.bending + e.connector_potential + e.gravity_potential + self.dissipated
            - self.work;
        let mechanical = e.kinetic + e.membrane + e.bending + e.connector_potential + e.gravity_potential;
        self.balance.add(
            t,
            mechanical,
            self.work,
            total,
            [e.kinetic, e.membrane + e.bending, e.connector_potential, e.gravity_potential, self.dissipated, self.work],
        );
        let files = Instant::now();
        self.energy_csv.row(&[
            t,
            e.kinetic,
            e.membrane,
            e.bending,
            e.connector_potential,
            e.gravity_potential,
            self.dissipated,
            self.work,
            total,
        ])?;
        self.file_time += files.elapsed();
        match &mut self.last_state {
            Some((lt, lq, lv)) if lq.len() == q.len() => {
                *lt = t;
                lq.copy_from_slice(q);
                lv.copy_from_slice(v);
            }
            _ => self.last_state = Some((t, q.to_vec(), v.to_vec())),
        }
        let due = match self.frame_interval {
            None => true,
            Some(dt) => t >= self.next_frame - 1e-9 * dt,
        };
        if self.vtk && due {
            self.write_frame(t)?;
            if let Some(dt) = self.frame_interval {
                self.next_frame = ((t / dt + 1e-9).floor() + 1.0) * dt;
            }
        }
        // The tables reach the disk in step with the frames, and at least every FLUSH_INTERVAL.
        if (self.vtk && due) || self.last_flush.elapsed() >= output::FLUSH_INTERVAL {
            self.flush_tables()?;
        }
        self.output_time += start.elapsed();
        Ok(())
    }

    /// What summary.json reports of the recording.
    fn recorded(&mut self) -> Recorded {
        Recorded {
            balance: std::mem::take(&mut self.balance),
            probe_rows: self.probes_csv.rows(),
            energy_rows: self.energy_csv.rows(),
            frames: self.frames.len(),
            busy: self.output_time,
            files: self.file_time,
        }
    }

    /// Write the buffered CSV rows to disk.
    fn flush_tables(&mut self) -> Result<()> {
        let files = Instant::now();
        let r = self.probes_csv.flush().and(self.energy_csv.flush());
        self.last_flush = Instant::now();
        self.file_time += files.elapsed();
        r
    }

    /// Fold angle of every crease node of the current full state (in the workspace).
    fn compute_crease_angles(&mut self) {
        let full = self.system.full_state(&self.ws);
        let model = self.system.model();
        self.crease_angles.clear();
        let g = |s: &ancf_assembly::SlotRef| full.get(s.gvec).map(|x| s.coeff * x);
        for cn in model.crease_nodes() {
            let a = match (g(&cn.tangent), g(&cn.transverse_a), g(&cn.transverse_b)) {
                (Some(t), Some(a), Some(b)) => tsda::fold_angle(&t, &a, &b).unwrap_or(f64::NAN),
                _ => f64::NAN,
            };
            self.crease_angles.push(a);
        }
    }

    /// Write the last recorded state as a frame if it is not one already (the last frame), and
    /// flush the tables: called at the end of every run, completed, failed or interrupted.
    fn finish(&mut self) -> Result<()> {
        let start = Instant::now();
        let frame = match self.last_state.take() {
            Some((t, q, v)) if self.vtk && self.last_frame_t != Some(t) => {
                self.system.expand(&mut self.ws, &q, &v, t);
                self.compute_crease_angles();
                let r = self.write_frame(t);
                self.last_state = Some((t, q, v));
                r
            }
            last => {
                self.last_state = last;
                Ok(())
            }
        };
        let tables = self.flush_tables();
        self.output_time += start.elapsed();
        frame.and(tables)
    }

    /// Write a frame of the workspace's current full state and rewrite the series index.
    fn write_frame(&mut self, t: f64) -> Result<()> {
        let full = self.system.full_state(&self.ws);
        let model = self.system.model();
        let nodes = model.nodes();
        let mut points = Vec::with_capacity(nodes.len());
        let mut disp = Vec::with_capacity(nodes.len());
        for n in nodes {
            let x = full.get(n.position).copied().unwrap_or(n.reference);
            points.push([x[0], x[1], x[2]]);
            disp.push(sub(&x, &n.reference));
        }
        self.node_angle.iter_mut().for_each(|a| *a = 0.0);
        self.node_angle_count.iter_mut().for_each(|a| *a = 0);
        for (cn, a) in model.crease_nodes().iter().zip(&self.crease_angles) {
            if cn.node < self.node_angle.len() && a.is_finite() {
                self.node_angle[cn.node] += a;
                self.node_angle_count[cn.node] += 1;
            }
        }
        for (a, &c) in self.node_angle.iter_mut().zip(&self.node_angle_count) {
            if c > 0 {
                *a /= c as f64;
            }
        }
        let full = full.to_vec();
        self.system.element_energies(&full, &mut self.ws, &mut self.element_energy);
        let membrane: Vec<f64> = self.element_energy.iter().map(|e| e.membrane).collect();
        let bending: Vec<f64> = self.element_energy.iter().map(|e| e.bending).collect();
        let density: Vec<f64> = self
            .element_energy
            .iter()
            .zip(&self.reference_area)
            .map(|(e, a)| if *a > 0.0 { (e.membrane + e.bending) / a } else { 0.0 })
            .collect();
        let frame = Frame {
            points: &points,
            displacement: &disp,
            fold_angle: &self.node_angle,
            cells: &self.cells,
            strain_energy_density: &density,
            membrane_energy: &membrane,
            bending_energy: &bending,
        };
        let files = Instant::now();
        let name = format!("frames/frame_{:05}.vtu", self.frames.len());
        output::write_file(&self.dir.join(&name), output::vtu(&frame, t).as_bytes())?;
        let series = match &mut self.series {
            Some(s) => s,
            None => self.series.insert(Series::create(&self.dir.join("series.pvd"))?),
        };
        series.add(t, &name)?;
        self.frames.push((t, name));
        self.last_frame_t = Some(t);
        self.file_time += files.elapsed();
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------------
// Progress bar.

struct ProgressBar {
    enabled: bool,
    last: Option<Instant>,
    drawn: bool,
}

impl ProgressBar {
    fn new(quiet: bool) -> Self {
        ProgressBar { enabled: !quiet && std::io::stderr().is_terminal(), last: None, drawn: false }
    }
    fn draw(&mut self, fraction: f64, label: &str) {
        if !self.enabled {
            return;
        }
        let now = Instant::now();
        if self.last.is_some_and(|l| now.duration_since(l) < Duration::from_millis(100)) && fraction < 1.0 {
            return;
        }
        self.last = Some(now);
        let width = 30usize;
        let filled = ((fraction.clamp(0.0, 1.0)) * width as f64).round() as usize;
        err_text!("\r[{}{}] {:5.1}% {label}\x1b[K", "#".repeat(filled), " ".repeat(width - filled), 100.0 * fraction);
        self.drawn = true;
    }
    fn clear(&mut self) {
        if self.enabled && self.drawn {
            err_text!("\r\x1b[K");
            self.drawn = false;
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The run.

/// Totals of a run, for the summary and the final line.
#[derive(Default)]
struct Totals {
    accepted: usize,
    rejected: usize,
    newton_iterations: usize,
    factorizations: usize,
    /// Factorizations redone as LU (the iteration matrix was not positive definite).
    lu_fallbacks: usize,
    /// Step attempts on which modified Newton stalled and full Newton took over.
    full_newton_fallbacks: usize,
    evaluations: usize,
    evaluate: Duration,
    factorize: Option<Duration>,
    solve: Option<Duration>,
    final_time: f64,
    /// summary.json `rejections`: the first rejected attempts with their reasons.
    rejections: Vec<serde_json::Value>,
}

/// Parse, build (with the load factor for static scenes) and explain errors as the CLI does.
pub fn load_scene(path: &Path) -> std::result::Result<BuiltScene, CliError> {
    let src = std::fs::read_to_string(path)
        .map_err(|e| CliError::Input(format!("cannot read scene file {}: {e}", path.display())))?;
    let base = path.parent().unwrap_or(Path::new(""));
    let scene = origami_scene::parse_in(&src, base).map_err(|e| scene_error(path, &e))?;
    let options = origami_scene::BuildOptions {
        static_load_factor: matches!(scene.integrator.kind, IntegratorKind::Static { .. }),
    };
    origami_scene::build_with(&scene, options).map_err(|e| scene_error(path, &e))
}

fn scene_error(path: &Path, e: &origami_scene::SceneError) -> CliError {
    let mut msg = format!("invalid scene {}", path.display());
    if let Some(line) = e.line() {
        msg += &format!(" (line {line}");
        if let Some(key) = e.key() {
            msg += &format!(", key `{key}`");
        }
        msg += ")";
    }
    CliError::Input(format!("{msg}: {e}"))
}

fn integrator_json(kind: &IntegratorKind, s: &origami_scene::IntegratorSettings) -> Value {
    let newton = match s.newton {
        NewtonKind::Full => "full",
        NewtonKind::Modified => "modified",
    };
    let mut v = match *kind {
        IntegratorKind::GeneralizedAlpha { rho_inf } => json!({"kind": "generalized-alpha", "rho_inf": rho_inf}),
        IntegratorKind::Newmark { beta, gamma, energy_conserving, energy_dissipation } => json!({
            "kind": "newmark",
            "beta": beta,
            "gamma": gamma,
            "energy_conserving": energy_conserving,
            "energy_dissipation": energy_dissipation,
        }),
        IntegratorKind::Static { load_steps } => json!({"kind": "static", "load_steps": load_steps}),
    };
    if let Value::Object(m) = &mut v {
        if !matches!(kind, IntegratorKind::Static { .. }) {
            m.insert("time_step".into(), json!(s.time_step));
            m.insert("duration".into(), json!(s.duration));
            m.insert("adaptive".into(), json!(s.adaptive));
        }
        m.insert("newton".into(), json!(newton));
        m.insert("tolerance".into(), json!(s.tolerance));
        m.insert("max_iterations".into(), json!(s.max_iterations));
        m.insert("max_step_halvings".into(), json!(s.max_step_halvings));
        let backtracks = match kind {
            IntegratorKind::Static { .. } => s.max_backtracks.unwrap_or(LineSearch::default().max_backtracks),
            _ => s.max_backtracks.unwrap_or(NewtonOptions::default().max_backtracks),
        };
        m.insert("max_backtracks".into(), json!(backtracks));
    }
    v
}

/// κ₁ estimate of `S = m M + d C + k K` at the initial state.
fn condition_estimate(system: &System, q: &[f64], v: &[f64], t: f64, c: IterationCoefficients) -> Result<f64> {
    let n = system.dof_free();
    let nnz = system.row_idx().len();
    let mut ws = system.workspace();
    let mut ev = Evaluation::new(n, nnz);
    let Evaluation { force, stiffness, damping } = &mut ev;
    system.evaluate(&mut ws, q, v, t, Output { force, stiffness: Some(stiffness), damping: Some(damping) })?;
    let mut s = vec![0.0; nnz];
    iteration_matrix(c, system.mass(), &ev.damping, &ev.stiffness, &mut s)?;
    let mut lu = SparseLu::new(n, Pattern { col_ptr: system.col_ptr(), row_idx: system.row_idx() })?;
    lu.factorize(&s)?;
    Ok(lu.condition_estimate()?)
}

fn secs(d: Duration) -> f64 {
    d.as_secs_f64()
}

/// Set by Ctrl-C (SIGINT), SIGTERM or SIGHUP: the run stops after the step in progress, with
/// every result file flushed and summary.json written.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// The recorder's answer once [`INTERRUPTED`] is set.
#[derive(Debug)]
struct Interrupted;

impl std::fmt::Display for Interrupted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("interrupted (Ctrl-C or a termination signal)")
    }
}

impl std::error::Error for Interrupted {}

/// The first signal asks for a clean stop; a second one ends the process at once (exit 130).
fn stop_cleanly_on_signals() {
    let _ = ctrlc::set_handler(|| {
        if INTERRUPTED.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
        err_line!("\ninterrupt: stopping after the current step and writing the results (again to quit at once)");
    });
}

/// Run a scene; returns the final line on success.
pub fn run(args: &RunArgs) -> std::result::Result<String, CliError> {
    let wall = Instant::now();
    stop_cleanly_on_signals();
    let built = Arc::new(load_scene(&args.scene)?);
    let dir = &args.out;
    std::fs::create_dir_all(dir)
        .map_err(|e| CliError::Run(format!("cannot create output folder {}: {e}", dir.display())))?;
    if !args.quiet {
        err_text!("{}", built.summary());
    }
    let system = &built.system;
    let settings = built.settings.integrator;
    let kind = settings.kind;
    let static_run = matches!(kind, IntegratorKind::Static { .. });
    let mut rec = Recorder::new(&built, dir, static_run).map_err(|e| CliError::Run(format!("{e:#}")))?;
    let mut sys = Sys { system, ws: system.workspace(), evaluations: 0, evaluate_time: Duration::ZERO };
    let q0 = system.reference_free();
    let v0 = vec![0.0; q0.len()];
    let mut bar = ProgressBar::new(args.quiet);
    let mut totals = Totals::default();
    let mut io_error: Option<anyhow::Error> = None;

    // Condition estimate of the iteration matrix at the start.
    let coeffs = match kind {
        IntegratorKind::GeneralizedAlpha { rho_inf } => {
            let p = solver::integrator::AlphaParameters::from_rho_inf(rho_inf).ok();
            p.map(|p| {
                let h = settings.time_step;
                IterationCoefficients {
                    mass: (1.0 - p.alpha_m) / (p.beta * h * h * (1.0 - p.alpha_f)),
                    damping: p.gamma / (p.beta * h),
                    stiffness: 1.0,
                }
            })
        }
        IntegratorKind::Newmark { beta, gamma, .. } => {
            let h = settings.time_step;
            Some(IterationCoefficients { mass: 1.0 / (beta * h * h), damping: gamma / (beta * h), stiffness: 1.0 })
        }
        IntegratorKind::Static { .. } => Some(IterationCoefficients { mass: 0.0, damping: 0.0, stiffness: 1.0 }),
    };
    let t0 = 0.0;
    let (condition, condition_error) = match coeffs.map(|c| condition_estimate(system, &q0, &v0, t0, c)) {
        Some(Ok(k)) => (Some(k), None),
        Some(Err(e)) => (None, Some(format!("{e:#}"))),
        None => (None, Some("no iteration coefficients".to_string())),
    };
    let condition_matrix = match (kind, coeffs) {
        (IntegratorKind::Static { .. }, _) => "K at the reference state (static tangent)".to_string(),
        (_, Some(c)) => {
            format!("S = c_M M + c_C C + K at the reference state, c_M = {:e} 1/s^2, c_C = {:e} 1/s", c.mass, c.damping)
        }
        _ => String::new(),
    };

    let mut outcome: std::result::Result<(), String> = Ok(());
    if let Err(e) = rec.record(t0, &q0, &v0) {
        outcome = Err(format!("{e:#}"));
    }

    if outcome.is_ok() {
        match kind {
            IntegratorKind::Static { load_steps } => {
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
                let r = StaticSolver::new(&sys, options).and_then(|mut solver| {
                    let mut q = q0.clone();
                    let mut levels = 0usize;
                    let r = solver.solve(&mut sys, &mut q, |rep| {
                        levels += 1;
                        totals.accepted = levels;
                        totals.final_time = rep.load_factor;
                        if let Err(e) = rec.record(rep.load_factor, rep.q, &v0) {
                            io_error = Some(e);
                            return ControlFlow::Break(());
                        }
                        bar.draw(rep.load_factor, &format!("load factor {:.4}, {levels} levels", rep.load_factor));
                        ControlFlow::Continue(())
                    });
                    totals.factorizations = solver.linear_solver().factorizations();
                    totals.lu_fallbacks = solver.linear_solver().counts().lu_fallbacks;
                    r
                });
                match r {
                    Ok(stats) => {
                        totals.accepted = stats.load_levels;
                        totals.rejected = stats.rejected_levels;
                        totals.newton_iterations = stats.newton_iterations;
                        totals.factorizations = stats.factorizations;
                        totals.factorize = Some(stats.timing.factorize);
                        totals.solve = Some(stats.timing.solve);
                        totals.final_time = stats.load_factor;
                    }
                    Err(e) => outcome = Err(e.to_string()),
                }
            }
            IntegratorKind::GeneralizedAlpha { .. } | IntegratorKind::Newmark { .. } => {
                let newton = NewtonOptions {
                    strategy: match settings.newton {
                        NewtonKind::Full => NewtonStrategy::Full,
                        NewtonKind::Modified => NewtonStrategy::MODIFIED,
                    },
                    max_iterations: settings.max_iterations,
                    increment_tolerance: settings.tolerance,
                    residual_tolerance: settings.tolerance,
                    ..NewtonOptions::default()
                };
                let newton = match settings.max_backtracks {
                    Some(max_backtracks) => NewtonOptions { max_backtracks, ..newton },
                    None => newton,
                };
                let made: std::result::Result<Box<dyn Integrator>, SolverError> = match kind {
                    IntegratorKind::GeneralizedAlpha { rho_inf } => {
                        GeneralizedAlpha::new(&sys, rho_inf, GeneralizedAlphaForm::ArnoldBruls, newton)
                            .map(|i| Box::new(i) as Box<dyn Integrator>)
                    }
                    IntegratorKind::Newmark { energy_conserving: true, energy_dissipation, .. } => {
                        Newmark::energy_decaying(&sys, energy_dissipation, newton)
                            .map(|i| Box::new(i) as Box<dyn Integrator>)
                    }
                    IntegratorKind::Newmark { beta, gamma, energy_conserving: false, .. } => {
                        Newmark::new(&sys, beta, gamma, newton).map(|i| Box::new(i) as Box<dyn Integrator>)
                    }
                    IntegratorKind::Static { .. } => unreachable_static(),
                };
                match made {
                    Err(e) => outcome = Err(format!("cannot set up the integrator: {e}")),
                    Ok(mut inner) => {
                        let mut integ = Counting { inner: inner.as_mut(), failed: 0, reverted: 0, log: Vec::new() };
                        let h = settings.time_step;
                        let mut driver = DriverOptions::new(settings.duration, h);
                        driver.max_halvings = settings.max_step_halvings.min(u32::MAX as usize) as u32;
                        if settings.adaptive {
                            let min_step = h * 0.5f64.powi(settings.max_step_halvings.min(60) as i32);
                            let max_step = (100.0 * h).min(settings.duration);
                            driver.adaptive = Some(AdaptiveStep::new(1e-6, min_step, max_step));
                        }
                        let r = integ.initialize(&mut sys, t0, &q0, &v0).and_then(|_| {
                            simulate(
                                &mut integ,
                                &mut sys,
                                &driver,
                                |rep| {
                                    totals.accepted += 1;
                                    totals.final_time = rep.t;
                                    if let Err(e) = rec.record(rep.t, rep.q, rep.v) {
                                        io_error = Some(e);
                                        return ControlFlow::Break(());
                                    }
                                    ControlFlow::Continue(())
                                },
                                |p| {
                                    bar.draw(
                                        p.fraction(),
                                        &format!(
                                            "t = {:.5} s, {} steps ({} rejected)",
                                            p.t, p.accepted_steps, p.rejected_steps
                                        ),
                                    )
                                },
                            )
                        });
                        let c = integ.counters();
                        totals.rejected = integ.failed + integ.reverted;
                        totals.rejections = std::mem::take(&mut integ.log);
                        totals.newton_iterations = c.newton_iterations;
                        totals.factorizations = c.factorizations;
                        totals.lu_fallbacks = c.lu_fallbacks;
                        totals.full_newton_fallbacks = c.full_newton_fallbacks;
                        totals.factorize = Some(c.timing.factorize);
                        totals.solve = Some(c.timing.solve);
                        if let Err(e) = r {
                            outcome = Err(e.to_string());
                        }
                    }
                }
            }
        }
    }
    bar.clear();
    if let Some(e) = io_error {
        outcome = Err(if e.is::<Interrupted>() { e.to_string() } else { format!("writing results failed: {e:#}") });
    }
    if let Err(e) = rec.finish() {
        if outcome.is_ok() {
            outcome = Err(format!("writing results failed: {e:#}"));
        }
    }
    totals.evaluations = sys.evaluations;
    totals.evaluate = sys.evaluate_time;

    let recorded = &rec.recorded;
    let wall_total = wall.elapsed();
    let status = if outcome.is_ok() { "completed" } else { "failed" };
    let summary = json!({
        "title": built.title,
        "scene": args.scene.display().to_string(),
        "status": status,
        "failure": outcome.as_ref().err(),
        "effects": built.effects,
        "assembled": system.effects(),
        "notes": built.notes,
        "dof_total": system.dof_total(),
        "dof_free": system.dof_free(),
        "plate_elements": system.model().elements().len(),
        "crease_tsdas": built.crease_connectors.len(),
        "integrator": integrator_json(&kind, &settings),
        "final_time": totals.final_time,
        "time_is_load_factor": static_run,
        "accepted_steps": totals.accepted,
        "rejected_steps": totals.rejected,
        "rejections": totals.rejections,
        "newton_iterations": totals.newton_iterations,
        "evaluations": totals.evaluations,
        "factorizations": totals.factorizations,
        "lu_fallbacks": totals.lu_fallbacks,
        "full_newton_fallbacks": totals.full_newton_fallbacks,
        "wall_time_s": {
            "assembly": secs(totals.evaluate),
            "factorization": totals.factorize.map(secs),
            "solve": totals.solve.map(secs),
            "output": secs(rec.output_time),
            "output_thread": secs(recorded.busy),
            "output_files": secs(recorded.files),
            "total": secs(wall_total),
        },
        "condition_estimate": condition,
        "condition_estimate_error": condition_error,
        "condition_matrix": condition_matrix,
        "energy_balance": {
            "scale_J": recorded.balance.scale,
            "max_growth": recorded.balance.relative(recorded.balance.max_growth),
            "max_growth_time": recorded.balance.max_growth_time,
            "max_drift": recorded.balance.relative(recorded.balance.max_drift),
            "warning": if static_run { None } else { recorded.balance.warning() },
        },
        "probe_rows": recorded.probe_rows,
        "energy_rows": recorded.energy_rows,
        "frames": recorded.frames,
        "files": {
            "probes": "probes.csv",
            "energy": "energy.csv",
            "series": if rec.vtk { Some("series.pvd") } else { None },
        },
    });
    let text = serde_json::to_string_pretty(&summary).unwrap_or_else(|_| "{}".to_string());
    let summary_written = output::write_atomic(&dir.join("summary.json"), format!("{text}\n").as_bytes());

    if let Some(w) = recorded.balance.warning().filter(|_| !static_run) {
        eprintln!("warning: {w}");
    }
    let unit = if static_run { "load factor" } else { "s simulated" };
    let what = if static_run { "load levels" } else { "steps" };
    let line = format!(
        "{} {} in {} {what} ({} rejected), {} Newton iterations, wall time {:.2} s (output {:.2} s); results in {}",
        fmt_g(totals.final_time),
        unit,
        totals.accepted,
        totals.rejected,
        totals.newton_iterations,
        wall_total.as_secs_f64(),
        rec.output_time.as_secs_f64(),
        dir.display()
    );
    match (outcome, summary_written) {
        (Ok(()), Ok(())) => Ok(format!("completed: {line}")),
        (Ok(()), Err(e)) => Err(CliError::Run(format!("writing summary.json failed: {e:#}"))),
        (Err(reason), _) => Err(CliError::Run(format!(
            "failed: {reason}\nstopped after {line} (all output up to the last good step is kept)"
        ))),
    }
}

fn unreachable_static() -> std::result::Result<Box<dyn Integrator>, SolverError> {
    Err(SolverError::InvalidParameter { name: "kind", value: f64::NAN, reason: "static is not a time integrator" })
}

fn fmt_g(v: f64) -> String {
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s.is_empty() {
        "0".into()
    } else {
        s.to_string()
    }
}
