//! `cargo xtask stress`: the numerical-stability stress scenes of `validation/stress/` through the
//! release CLI; every criterion is evaluated from the run's files and `docs/robustness.md` is
//! written from the results (fast variants of the same cases: `crates/origami-cli/tests/stress.rs`).
//! This file holds the runner (`Ctx`, `Out`) and the row helpers; the cases are in
//! `stress/fold_cases.rs` (the crease angle: through flat, nearly closed, snap-through, divergence)
//! and `stress/step_cases.rs` (thin sheets, large steps, long runs), `stress/contact_cases.rs` (the drop onto the ground, the fold closed flat against itself),
//! the document in `stress/doc.rs`.

mod body_cases;
mod contact_cases;
mod doc;
mod fold_cases;
mod step_cases;

use crate::data::Table;
use crate::runner;
use body_cases::bistable_snap_payload_body;
use contact_cases::{closed_flat, ground_drop};
use fold_cases::{bistable_snap, divergence, nearly_closed, snap, through_flat};
use origami_run::{Rejection, RunStatus, RunSummary};
use std::path::PathBuf;
use std::process::Command;
use std::time::Instant;
use step_cases::{large_steps, long_run, thin_stiff};

/// One run of the CLI (successful or not).
struct Out {
    dir: PathBuf,
    code: Option<i32>,
    stderr: String,
    wall: f64,
    /// summary.json (`None`: the run wrote none, or it did not read back).
    summary: Option<RunSummary>,
}

impl Out {
    fn table(&self, name: &str) -> Result<Table, String> {
        Table::read(&self.dir.join(name))
    }
    fn col(&self, file: &str, name: &str) -> Result<Vec<f64>, String> {
        let t = self.table(file)?;
        t.column(name).map(<[f64]>::to_vec).ok_or_else(|| format!("{}: no column {name}", self.dir.display()))
    }
    fn completed(&self) -> bool {
        self.code == Some(0) && self.summary.as_ref().is_some_and(|s| s.status == RunStatus::Completed)
    }
    fn status(&self) -> String {
        match &self.summary {
            Some(s) => format!("{} ({} steps, {} rejected)", s.status, s.accepted_steps, s.rejected_steps),
            None => "no summary".to_string(),
        }
    }
    fn failure(&self) -> Option<&str> {
        self.summary.as_ref().and_then(|s| s.failure.as_deref())
    }
    /// The largest energy growth relative to the energy scale (NaN without a summary).
    fn max_growth(&self) -> f64 {
        self.summary.as_ref().map_or(f64::NAN, |s| s.energy_balance.max_growth)
    }
    fn rejections(&self) -> &[Rejection] {
        self.summary.as_ref().map_or(&[][..], |s| s.rejections.as_slice())
    }
}

struct Ctx {
    bin: PathBuf,
    work: PathBuf,
    counter: usize,
}

impl Ctx {
    fn run(&mut self, label: &str, scene: &toml::Table) -> Result<Out, String> {
        self.counter += 1;
        let dir = self.work.join(format!("{:02}-{label}", self.counter));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let path = dir.join("scene.toml");
        let text = toml::to_string(scene).map_err(|e| format!("{label}: {e}"))?;
        std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
        let out = dir.join("out");
        eprint!("  run {label} … ");
        let start = Instant::now();
        let o = Command::new(&self.bin)
            .arg("run")
            .arg(&path)
            .arg("--out")
            .arg(&out)
            .arg("--quiet")
            .output()
            .map_err(|e| format!("cannot run {}: {e}", self.bin.display()))?;
        let wall = start.elapsed().as_secs_f64();
        let summary = RunSummary::read(&out.join("summary.json")).ok();
        let r = Out {
            dir: out,
            code: o.status.code(),
            stderr: String::from_utf8_lossy(&o.stderr).into_owned(),
            wall,
            summary,
        };
        eprintln!("{} in {wall:.1} s", r.status());
        Ok(r)
    }
}

fn scene(name: &str) -> Result<toml::Table, String> {
    let path = runner::root().join("validation").join("stress").join(name);
    let text = std::fs::read_to_string(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))
}

fn num(v: f64) -> toml::Value {
    toml::Value::Float(v)
}

/// Energy columns: (total_balance, mechanical, actuator_work, scale).
struct Energy {
    balance: Vec<f64>,
    mechanical: Vec<f64>,
    work: Vec<f64>,
    scale: f64,
}

fn energy(o: &Out) -> Result<Energy, String> {
    let t = o.table("energy.csv")?;
    let c = |n: &str| t.column(n).map(<[f64]>::to_vec).ok_or_else(|| format!("energy.csv: no {n}"));
    let (k, m, b, cr, g) = (c("kinetic")?, c("membrane")?, c("bending")?, c("crease")?, c("gravity")?);
    let mechanical = (0..k.len()).map(|i| k[i] + m[i] + b[i] + cr[i] + g[i]).collect();
    let scale = g.iter().chain(&k).fold(0.0f64, |a, v| a.max(v.abs()));
    Ok(Energy { balance: c("total_balance")?, mechanical, work: c("actuator_work")?, scale })
}

fn max_drift(x: &[f64]) -> f64 {
    x.iter().fold(0.0f64, |a, v| a.max((v - x[0]).abs()))
}

fn growth(e: &Energy) -> f64 {
    (0..e.mechanical.len()).map(|i| e.mechanical[i] - e.mechanical[0] - e.work[i]).fold(f64::NEG_INFINITY, f64::max)
}

/// Whether a fold-angle history goes below zero (through flat), whether it comes back above zero
/// after that, and its minimum.
fn through_flat_and_back(th: &[f64]) -> (bool, bool, f64) {
    let neg = th.iter().position(|&a| a < 0.0);
    let back = neg.is_some_and(|i| th[i..].iter().any(|&a| a > 0.0));
    (neg.is_some(), back, th.iter().cloned().fold(f64::INFINITY, f64::min))
}

fn max_jump(x: &[f64]) -> f64 {
    x.windows(2).map(|w| (w[1] - w[0]).abs()).fold(0.0, f64::max)
}

/// A table row: case, criterion, result (PASS/FAIL + numbers), wall time. A contrast row reports
/// a run that is not a criterion (e.g. the plain trapezoidal rule next to the energy-conserving
/// form) and is not counted.
struct Row {
    case: String,
    criterion: String,
    pass: bool,
    contrast: bool,
    result: String,
    wall: f64,
}

fn row(rows: &mut Vec<Row>, case: &str, criterion: &str, pass: bool, result: String, wall: f64) {
    eprintln!("    {} {case}: {criterion}: {result}", if pass { "PASS" } else { "FAIL" });
    rows.push(Row { case: case.into(), criterion: criterion.into(), pass, contrast: false, result, wall });
}

fn contrast(rows: &mut Vec<Row>, case: &str, what: &str, result: String, wall: f64) {
    eprintln!("    (contrast) {case}: {what}: {result}");
    rows.push(Row { case: case.into(), criterion: what.into(), pass: true, contrast: true, result, wall });
}

/// The run's status and, if it has an energy file, its largest balance drift relative to the scale.
fn drift_report(o: &Out) -> String {
    let drift = energy(o)
        .ok()
        .filter(|e| e.balance.len() > 1 && e.scale > 0.0)
        .map(|e| format!("max |Δ total_balance| = {:.2e} × scale", max_drift(&e.balance) / e.scale))
        .unwrap_or_else(|| "no energy rows".into());
    let why = if o.completed() {
        String::new()
    } else {
        let f = o.failure().unwrap_or("");
        format!(" — {}", f.split(": no convergence").next().unwrap_or(f))
    };
    format!("{}{why}; {drift}", o.status())
}

fn not_completed(rows: &mut Vec<Row>, case: &str, o: &Out) {
    let why = o.failure().map(str::to_string).unwrap_or_else(|| o.stderr.lines().next().unwrap_or("").to_string());
    let drift = energy(o)
        .ok()
        .filter(|e| e.balance.len() > 1 && e.scale > 0.0)
        .map(|e| format!("; before it, max |Δ total_balance| = {:.2e} × scale", max_drift(&e.balance) / e.scale))
        .unwrap_or_default();
    row(rows, case, "run completes", false, format!("{}: {why}{drift}", o.status()), o.wall);
}

/// Largest |Δ(a) − Δ(b)| of a probe column's change from its start, over the times both runs
/// recorded (`a`'s output times that `b` has too, within 1e-9 s: the times are sums of steps).
fn history_difference(a: &Out, b: &Out, column: &str) -> Result<f64, String> {
    let (ta, za) = (a.col("probes.csv", "time")?, a.col("probes.csv", column)?);
    let (tb, zb) = (b.col("probes.csv", "time")?, b.col("probes.csv", column)?);
    let (a0, b0) = (za.first().copied().unwrap_or(f64::NAN), zb.first().copied().unwrap_or(f64::NAN));
    let mut worst = 0.0f64;
    let mut j = 0;
    for (t, z) in ta.iter().zip(&za) {
        while j < tb.len() && tb[j] < t - 1e-9 {
            j += 1;
        }
        if j < tb.len() && (tb[j] - t).abs() <= 1e-9 {
            worst = worst.max(((z - a0) - (zb[j] - b0)).abs());
        }
    }
    Ok(worst)
}

pub fn main(payload_body_only: bool) -> Result<bool, String> {
    let bin = runner::build_cli()?;
    let work = runner::target_dir().join("stress");
    let _ = std::fs::remove_dir_all(&work);
    std::fs::create_dir_all(&work).map_err(|e| format!("{}: {e}", work.display()))?;
    let mut ctx = Ctx { bin, work, counter: 0 };
    let mut rows = Vec::new();
    if payload_body_only {
        // `cargo xtask stress --payload-body`: case 6b alone, docs/robustness.md untouched.
        bistable_snap_payload_body(&mut ctx, &mut rows)?;
        return Ok(rows.iter().all(|r| r.pass));
    }
    let start = Instant::now();
    eprintln!("stress cases (validation/stress/):");
    through_flat(&mut ctx, &mut rows)?;
    nearly_closed(&mut ctx, &mut rows)?;
    thin_stiff(&mut ctx, &mut rows)?;
    large_steps(&mut ctx, &mut rows, "large-steps.toml", "large-steps", "4 large steps (simple fold)")?;
    large_steps(&mut ctx, &mut rows, "large-steps-miura.toml", "large-steps-miura", "4 large steps (Miura-ori)")?;
    long_run(&mut ctx, &mut rows)?;
    snap(&mut ctx, &mut rows)?;
    bistable_snap(&mut ctx, &mut rows)?;
    bistable_snap_payload_body(&mut ctx, &mut rows)?;
    divergence(&mut ctx, &mut rows)?;
    ground_drop(&mut ctx, &mut rows)?;
    closed_flat(&mut ctx, &mut rows)?;
    eprintln!("fuzz (case 8):");
    let fuzz = crate::fuzz::run(&crate::fuzz::Options::full())?;
    row(
        &mut rows,
        "8 bad input never panics",
        "10⁶ generated and mutated scene texts and FOLD files: no panic, hang or failure that is not an error",
        fuzz.findings.is_empty(),
        format!(
            "{} inputs, {:.0} per second, {} finding(s) (fuzz section below)",
            fuzz.inputs,
            fuzz.inputs as f64 / fuzz.seconds,
            fuzz.findings.len()
        ),
        fuzz.seconds,
    );
    let total = start.elapsed().as_secs_f64();
    let criteria = rows.iter().filter(|r| !r.contrast).count();
    let passed = rows.iter().filter(|r| !r.contrast && r.pass).count();
    doc::write_doc(&rows, total, &fuzz, &runner::root().join("docs").join("robustness.md"))?;
    eprintln!("{passed}/{criteria} criteria pass; docs/robustness.md written ({total:.0} s)");
    Ok(passed == criteria)
}
