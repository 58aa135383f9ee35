//! `cargo xtask stress`: the numerical-stability stress scenes of `validation/stress/` through the
//! release CLI; every criterion is evaluated from the run's files and `docs/robustness.md` is
//! written from the results (fast variants of the same cases: `crates/origami-cli/tests/stress.rs`).

use crate::data::{self, Table};
use crate::report::Md;
use crate::runner;
use origami_run::{Rejection, RunStatus, RunSummary};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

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

fn through_flat(ctx: &mut Ctx, rows: &mut Vec<Row>) -> Result<(), String> {
    let case = "1 through flat";
    let s = scene("through-flat.toml")?;
    let o = ctx.run("through-flat", &s)?;
    if !o.completed() {
        not_completed(rows, case, &o);
    } else {
        let th = o.col("probes.csv", "crease.fold_angle")?;
        let t = o.col("probes.csv", "time")?;
        let (crossed, back, min) = through_flat_and_back(&th);
        row(
            rows,
            case,
            "fold angle changes sign and comes back",
            crossed && back,
            format!("min θ = {:.2}°, back through flat: {back}", min.to_degrees()),
            o.wall,
        );
        let dt = t[1] - t[0];
        let bound = 2.0 * (2.0 * 9.81 * (1.0 - 20f64.to_radians().cos()) / 0.020).sqrt() * dt;
        let jump = max_jump(&th);
        row(rows, case, "row-to-row |Δθ| ≤ 2·θ̇max·Δt", jump <= bound, format!("{jump:.3e} rad ≤ {bound:.3e}"), 0.0);
        let e = energy(&o)?;
        let d = max_drift(&e.balance) / e.scale;
        row(
            rows,
            case,
            "|Δ total_balance| ≤ 1e-4 × scale (energy-conserving Newmark avg. acc., undamped)",
            d <= 1e-4,
            format!("{d:.2e} × scale ({:.2e} J)", e.scale),
            0.0,
        );
    }
    // The plain trapezoidal rule on the same scene and step.
    let mut plain = s.clone();
    data::remove_key(&mut plain, "integrator.energy_conserving");
    let p = ctx.run("through-flat-trapezoidal", &plain)?;
    contrast(rows, case, "plain trapezoidal rule, same step", drift_report(&p), p.wall);

    // The paper's 0.127 mm sheet (t/w = 6.35e-3).
    let case = "1 through flat (0.127 mm sheet)";
    let mut thin = s.clone();
    data::set_key(&mut thin, "sheet.thickness", "0.127 mm".into());
    let o = ctx.run("through-flat-0.127mm", &thin)?;
    if !o.completed() {
        not_completed(rows, case, &o);
    } else {
        let th = o.col("probes.csv", "crease.fold_angle")?;
        let e = energy(&o)?;
        let d = max_drift(&e.balance) / e.scale;
        let (_, back, min) = through_flat_and_back(&th);
        row(
            rows,
            case,
            "completes; changes sign and comes back; |Δ total_balance| ≤ 1e-4 × scale",
            back && d <= 1e-4,
            format!(
                "{}; min θ {:.2}°, back: {back}; drift {d:.2e} × scale; largest row-to-row |Δθ| {:.3} rad \
                 (facet flutter at the crease, not held to the rigid-facet bound)",
                o.status(),
                min.to_degrees(),
                max_jump(&th)
            ),
            o.wall,
        );
    }
    // The energy-decaying form on the thin sheet: the energy can only fall, the facet flutter is
    // damped, and it runs without step rejections.
    let mut decay = thin.clone();
    data::set_key(&mut decay, "integrator.energy_dissipation", num(0.05));
    let o = ctx.run("through-flat-0.127mm-decaying", &decay)?;
    if !o.completed() {
        not_completed(rows, case, &o);
    } else {
        let th = o.col("probes.csv", "crease.fold_angle")?;
        let (_, back, _) = through_flat_and_back(&th);
        let g = o.max_growth();
        let e = energy(&o)?;
        let fall = (e.mechanical[0] - e.mechanical.last().copied().unwrap_or(f64::NAN)) / e.scale;
        row(
            rows,
            case,
            "energy-decaying form (α = 0.05): completes; changes sign and comes back; energy never grows (≤ 1e-3 × scale)",
            back && g <= 1e-3,
            format!(
                "{}; growth {g:.1e} × scale, energy removed by the end {fall:.2} × scale; largest row-to-row |Δθ| {:.3} rad",
                o.status(),
                max_jump(&th)
            ),
            o.wall,
        );
    }
    let mut ga = thin.clone();
    data::remove_key(&mut ga, "integrator.energy_conserving");
    data::set_key(&mut ga, "integrator.kind", "generalized-alpha".into());
    let o = ctx.run("through-flat-0.127mm-galpha", &ga)?;
    let detail = format!("{}; energy growth {:.1e} × scale", drift_report(&o), o.max_growth());
    contrast(rows, case, "generalized-α ρ∞ = 0.8, same step", detail, o.wall);
    // Plain trapezoidal on the thin sheet; halvings capped at 3 to bound the cost of the blow-up.
    let mut thin_plain = thin.clone();
    data::remove_key(&mut thin_plain, "integrator.energy_conserving");
    data::set_key(&mut thin_plain, "integrator.max_step_halvings", toml::Value::Integer(3));
    let p = ctx.run("through-flat-0.127mm-trapezoidal", &thin_plain)?;
    contrast(rows, case, "plain trapezoidal rule, same step", drift_report(&p), p.wall);
    Ok(())
}

fn nearly_closed(ctx: &mut Ctx, rows: &mut Vec<Row>) -> Result<(), String> {
    let case = "2 nearly closed";
    let o = ctx.run("nearly-closed", &scene("nearly-closed.toml")?)?;
    if !o.completed() {
        not_completed(rows, case, &o);
        return Ok(());
    }
    let th = o.col("probes.csv", "crease.fold_angle")?;
    let pi = std::f64::consts::PI;
    let inside = th.iter().all(|&a| a > 0.0 && a < pi);
    let (max, min) = th.iter().fold((f64::MIN, f64::MAX), |(a, b), &v| (a.max(v), b.min(v)));
    let mut peak = th[0];
    let mut fallback = 0.0f64;
    for &a in &th {
        peak = peak.max(a);
        fallback = fallback.max(peak - a);
    }
    let jump = max_jump(&th);
    let last = *th.last().unwrap_or(&f64::NAN);
    row(
        rows,
        case,
        "θ in (0, π), falls back < 5°, jump < 0.2 rad",
        inside && fallback < 5f64.to_radians() && jump < 0.2,
        format!(
            "θ in [{:.2}°, {:.2}°], fall-back {:.2}°, jump {jump:.3} rad",
            min.to_degrees(),
            max.to_degrees(),
            fallback.to_degrees()
        ),
        o.wall,
    );
    row(rows, case, "final θ > 170°", last > 170f64.to_radians(), format!("{:.2}°", last.to_degrees()), 0.0);
    Ok(())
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

fn thin_stiff(ctx: &mut Ctx, rows: &mut Vec<Row>) -> Result<(), String> {
    let case = "3 thin and stiff";
    let base = scene("thin-stiff.toml")?;
    let meshes = [1i64, 2, 4, 8];
    let mut conds = Vec::new();
    for ratio in [1e-2, 1e-3, 1e-4] {
        let mut runs = Vec::new();
        let mut info = Vec::new();
        let mut wall = 0.0;
        let mut clean = true;
        for n in meshes {
            let mut s = base.clone();
            data::set_key(&mut s, "sheet.thickness", num(ratio * 0.020));
            data::set_key(&mut s, "pattern.elements_per_facet", toml::Value::Array(vec![n.into(), n.into()]));
            let o = ctx.run(&format!("thin-{ratio:e}-{n}x{n}"), &s)?;
            wall += o.wall;
            if !o.completed() {
                not_completed(rows, case, &o);
                clean = false;
                continue;
            }
            let c = o.summary.as_ref().and_then(|s| s.condition_estimate).unwrap_or(f64::NAN);
            let rejected = o.summary.as_ref().map_or(usize::MAX, |s| s.rejected_steps);
            clean &= rejected == 0;
            info.push(format!("{n}×{n}: {}, cond {c:.2e}", o.status()));
            if n == 8 {
                conds.push(c);
            }
            runs.push((n, o));
        }
        row(
            rows,
            case,
            &format!("t/w = {ratio:.0e}: Newton converges at the scene's step on all four meshes (no rejected step)"),
            clean && runs.len() == meshes.len(),
            info.join("; "),
            wall,
        );
        if runs.len() < meshes.len() {
            continue;
        }
        let finest = &runs[meshes.len() - 1].1;
        let z = finest.col("probes.csv", "marker.z")?;
        let range = z.iter().map(|v| (v - z[0]).abs()).fold(0.0, f64::max);
        let mut errs = Vec::new();
        for (_, o) in &runs[..meshes.len() - 1] {
            errs.push(history_difference(o, finest, "marker.z")? / range);
        }
        let (e2, e4) = (errs[1], errs[2]);
        row(
            rows,
            case,
            &format!("t/w = {ratio:.0e}: mesh convergence — payload history of 4×4 within 1 % of 8×8, closer than 2×2"),
            range > 0.0 && e4 <= 0.01 && e4 < e2,
            format!(
                "max difference to 8×8 in % of its {:.3} mm drop: 1×1 {:.3} %, 2×2 {:.3} %, 4×4 {:.4} %",
                range * 1e3,
                errs[0] * 100.0,
                e2 * 100.0,
                e4 * 100.0
            ),
            0.0,
        );
    }
    let grows = conds.len() == 3 && conds.iter().all(|c| c.is_finite()) && conds.windows(2).all(|w| w[1] > w[0]);
    let list: Vec<String> = conds.iter().map(|c| format!("{c:.2e}")).collect();
    row(rows, case, "condition estimate finite, grows with slenderness (8×8)", grows, list.join(" < "), 0.0);
    // Without the residual backtracking the 2 µm sheet on 2×2 needs a halved step where it wrinkles.
    let mut s = base.clone();
    data::set_key(&mut s, "sheet.thickness", num(1e-4 * 0.020));
    data::set_key(&mut s, "pattern.elements_per_facet", toml::Value::Array(vec![2.into(), 2.into()]));
    data::set_key(&mut s, "integrator.max_backtracks", toml::Value::Integer(0));
    let o = ctx.run("thin-1e-4-2x2-no-backtracking", &s)?;
    let first =
        o.rejections().first().map(|r| format!("; first at t = {:.4} s: {:?}", r.time, r.reason)).unwrap_or_default();
    contrast(rows, case, "t/w = 1e-4, 2×2, residual backtracking off", format!("{}{first}", o.status()), o.wall);
    Ok(())
}

fn large_steps(ctx: &mut Ctx, rows: &mut Vec<Row>, file: &str, label: &str, case: &str) -> Result<(), String> {
    let base = scene(file)?;
    let dt = data::get(&base, "integrator.time_step").and_then(data::quantity).ok_or("no time_step")?;
    let mut runs: Vec<(f64, Out)> = Vec::new();
    for k in [1.0, 10.0, 100.0] {
        let mut s = base.clone();
        data::set_key(&mut s, "integrator.time_step", num(dt * k));
        let o = ctx.run(&format!("{label}-{k}x"), &s)?;
        if !o.completed() {
            not_completed(rows, case, &o);
            continue;
        }
        let e = energy(&o)?;
        let g = growth(&e) / e.scale;
        row(
            rows,
            case,
            &format!("{k}× step: no energy growth beyond external work + 1e-3 × scale"),
            g <= 1e-3,
            format!("{}; max growth {g:.2e} × scale", o.status()),
            o.wall,
        );
        runs.push((k, o));
    }
    if runs.len() < 3 {
        return Ok(());
    }
    // Accuracy against a reference at a tenth of the step: generalized-α is second order
    // (docs/solver.md: measured slopes 2.0), so from 1× to 10× the error should grow ~100-fold;
    // at 100× (a few steps per fold period) it is past the asymptotic range and keeps growing.
    let mut s = base.clone();
    data::set_key(&mut s, "integrator.time_step", num(dt * 0.1));
    let reference = ctx.run(&format!("{label}-0.1x-reference"), &s)?;
    if !reference.completed() {
        not_completed(rows, case, &reference);
        return Ok(());
    }
    let mut errs = Vec::new();
    for (_, o) in &runs {
        errs.push(history_difference(o, &reference, "marker.z")?);
    }
    let order = (errs[1] / errs[0]).log10();
    row(
        rows,
        case,
        "error vs a 0.1× reference: second order from 1× to 10× (observed order 1.5 … 2.5), and larger still at 100×",
        (1.5..=2.5).contains(&order) && errs[2] > errs[1],
        format!(
            "max marker z error: 1× {:.3e} mm, 10× {:.3e} mm, 100× {:.3e} mm; observed order {order:.2}",
            errs[0] * 1e3,
            errs[1] * 1e3,
            errs[2] * 1e3
        ),
        reference.wall,
    );
    Ok(())
}

fn long_run(ctx: &mut Ctx, rows: &mut Vec<Row>) -> Result<(), String> {
    let base = scene("long-run.toml")?;
    let case = "5 long run";
    let nm = ctx.run("long-run-newmark", &base)?;
    if nm.completed() {
        let e = energy(&nm)?;
        let d = max_drift(&e.balance) / e.scale;
        row(
            rows,
            case,
            "energy-conserving Newmark avg. acc., 10 s: |Δ total_balance| ≤ 1e-3 × scale",
            d <= 1e-3,
            format!("{}; {d:.2e} × scale", nm.status()),
            nm.wall,
        );
    } else {
        not_completed(rows, case, &nm);
    }
    let mut plain = base.clone();
    data::remove_key(&mut plain, "integrator.energy_conserving");
    let p = ctx.run("long-run-trapezoidal", &plain)?;
    contrast(rows, case, "plain trapezoidal rule, 10 s", drift_report(&p), p.wall);
    let mut ga = plain.clone();
    data::set_key(&mut ga, "integrator.kind", "generalized-alpha".into());
    let g = ctx.run("long-run-galpha", &ga)?;
    if g.completed() {
        let e = energy(&g)?;
        let gr = growth(&e) / e.scale;
        row(
            rows,
            case,
            "generalized-α, 10 s: energy ≤ initial + 1e-3 × scale",
            gr <= 1e-3,
            format!("max growth {gr:.2e} × scale"),
            g.wall,
        );
    } else {
        not_completed(rows, case, &g);
    }
    // Case 9 over 1 s.
    let case = "9 balance independent of the integrator";
    let mut avg = base.clone();
    data::set_key(&mut avg, "integrator.duration", num(1.0));
    let mut diss = avg.clone();
    data::remove_key(&mut diss, "integrator.energy_conserving");
    data::set_key(&mut diss, "integrator.gamma", num(0.6));
    data::set_key(&mut diss, "integrator.beta", num(0.3025));
    let a = ctx.run("balance-newmark-avg-1s", &avg)?;
    let d = ctx.run("balance-newmark-gamma0.6-1s", &diss)?;
    if a.completed() && d.completed() {
        let (ea, ed) = (energy(&a)?, energy(&d)?);
        let drift = max_drift(&ea.balance);
        let fall = ed.balance[0] - ed.balance.last().copied().unwrap_or(f64::NAN);
        row(
            rows,
            case,
            "γ = 0.6 balance falls > 10 × energy-conserving avg.-acc. drift (1 s)",
            fall > 10.0 * drift.max(1e-4 * ed.scale),
            format!("fall {:.2e} × scale, avg. acc. drift {:.2e} × scale", fall / ed.scale, drift / ea.scale),
            a.wall + d.wall,
        );
    } else {
        row(rows, case, "runs complete", false, format!("{} / {}", a.status(), d.status()), a.wall + d.wall);
    }
    Ok(())
}

fn snap(ctx: &mut Ctx, rows: &mut Vec<Row>) -> Result<(), String> {
    let case = "6 snap-through (fold pushed through flat)";
    let o = ctx.run("snap-through", &scene("snap-through.toml")?)?;
    if !o.completed() {
        not_completed(rows, case, &o);
        return Ok(());
    }
    let th = o.col("probes.csv", "crease.fold_angle")?;
    let last = *th.last().unwrap_or(&f64::NAN);
    let rej = o.summary.is_some();
    row(
        rows,
        case,
        "completes, rejected steps reported, final θ < −10°",
        rej && last < -10f64.to_radians(),
        format!("{}; θ 30° → {:.2}°", o.status(), last.to_degrees()),
        o.wall,
    );
    Ok(())
}

/// Mirror image of the crease line across the plane of the two pinned edges of the bistable fold
/// (x of the crease, m): top edge at (0, 0), crease at (0, −L), bottom edge at
/// (L sin θ0, −L − L cos θ0) in the (x, z) plane of the scene.
fn bistable_mirror_x(length: f64, fold_angle: f64) -> f64 {
    let (top, crease) = ([0.0, 0.0], [0.0, -length]);
    let bottom = [length * fold_angle.sin(), -length - length * fold_angle.cos()];
    let d = [bottom[0] - top[0], bottom[1] - top[1]];
    let n = (d[0] * d[0] + d[1] * d[1]).sqrt();
    let u = [d[0] / n, d[1] / n];
    let s = (crease[0] - top[0]) * u[0] + (crease[1] - top[1]) * u[1];
    let foot = [top[0] + s * u[0], top[1] + s * u[1]];
    2.0 * foot[0] - crease[0]
}

fn bistable_snap(ctx: &mut Ctx, rows: &mut Vec<Row>) -> Result<(), String> {
    let case = "6 bistable snap (pinned fold)";
    let base = scene("bistable-snap.toml")?;
    let mirror = bistable_mirror_x(0.020, 20f64.to_radians());
    let finals = |o: &Out| -> Result<(f64, f64, f64), String> {
        let th = o.col("probes.csv", "crease.fold_angle")?;
        let x = o.col("probes.csv", "apex.x")?;
        let min = th.iter().cloned().fold(f64::INFINITY, f64::min);
        Ok((*th.last().unwrap_or(&f64::NAN), *x.last().unwrap_or(&f64::NAN), min))
    };
    let growth = |o: &Out| o.max_growth();
    let o = ctx.run("bistable-snap-20N", &base)?;
    if o.completed() {
        let (th, x, _) = finals(&o)?;
        let rej = o.summary.as_ref().map(|s| s.rejected_steps);
        let log = o.rejections();
        // Every rejection is listed (up to the CLI's cap) with its time and reason.
        let listed = rej.is_some_and(|n| log.len() == n.min(origami_run::REJECTION_LOG_LIMIT))
            && log.iter().all(|r| r.time.is_finite() && !r.reason.is_empty());
        let mut times: Vec<String> = log.iter().map(|r| format!("{:.1}", r.time * 1e3)).collect();
        times.dedup();
        let g = growth(&o);
        row(
            rows,
            case,
            "20 N (above the limit load): completes, rejected steps reported (each with time and reason), ends on the mirror side, no energy created",
            listed && th < -15f64.to_radians() && (x - mirror).abs() <= 0.1 * mirror && g <= 1e-2,
            format!(
                "{}, rejected at t = {} ms; final θ {:.2}°, crease x {:.3} mm (mirror {:.3} mm); energy growth {g:.1e} × scale",
                o.status(),
                times.join(", "),
                th.to_degrees(),
                x * 1e3,
                mirror * 1e3
            ),
            o.wall,
        );
    } else {
        not_completed(rows, case, &o);
    }
    let mut below = base.clone();
    let mut load = toml::Table::new();
    load.insert("kind".into(), "force".into());
    load.insert("nodes".into(), "crease".into());
    load.insert("force".into(), toml::Value::Array(vec!["10 N".into(), num(0.0), num(0.0)]));
    below.insert("loads".into(), toml::Value::Array(vec![toml::Value::Table(load)]));
    let o = ctx.run("bistable-snap-10N", &below)?;
    if o.completed() {
        let (_, x, min) = finals(&o)?;
        row(
            rows,
            case,
            "10 N (below the limit load): stays on its side (θ > 15° throughout)",
            min > 15f64.to_radians() && growth(&o) <= 1e-2,
            format!("{}; min θ {:.2}°, final crease x {:.3} mm", o.status(), min.to_degrees(), x * 1e3),
            o.wall,
        );
    } else {
        not_completed(rows, case, &o);
    }
    for rho in [0.8, 0.5] {
        let mut ga = below.clone();
        data::remove_key(&mut ga, "integrator.energy_conserving");
        data::remove_key(&mut ga, "integrator.energy_dissipation");
        data::set_key(&mut ga, "integrator.kind", "generalized-alpha".into());
        data::set_key(&mut ga, "integrator.rho_inf", num(rho));
        let o = ctx.run(&format!("bistable-snap-10N-galpha-{rho}"), &ga)?;
        let detail = if o.completed() {
            let (_, _, min) = finals(&o)?;
            let warned = o.summary.as_ref().is_some_and(|s| s.energy_balance.warning.is_some());
            format!(
                "{}; min θ {:.2}° ({}); energy growth {:.2e} × scale, summary warning: {warned}",
                o.status(),
                min.to_degrees(),
                if min < 0.0 { "snapped spuriously" } else { "stayed" },
                growth(&o)
            )
        } else {
            drift_report(&o)
        };
        contrast(rows, case, &format!("10 N with generalized-α ρ∞ = {rho}, same step"), detail, o.wall);
    }
    Ok(())
}

fn divergence(ctx: &mut Ctx, rows: &mut Vec<Row>) -> Result<(), String> {
    let case = "7 divergence diagnosed (Miura)";
    let o = ctx.run("divergence-miura", &scene("divergence-miura.toml")?)?;
    let msg = o.stderr.clone();
    let named = msg.contains("failed: time step failed at t = ")
        && msg.contains("residual")
        && msg.contains("worst DOF")
        && msg.contains("node")
        && msg.contains("element");
    let p = Table::read(&o.dir.join("probes.csv"));
    let accepted = o.summary.as_ref().map_or(usize::MAX, |s| s.accepted_steps);
    let intact = p
        .as_ref()
        .is_ok_and(|t| t.columns[0].len() == accepted + 1 && t.columns.iter().flatten().all(|v| v.is_finite()));
    let first = msg.lines().find(|l| l.contains("failed")).unwrap_or("").replace('|', "/");
    row(
        rows,
        case,
        "exit 1; time, residual, worst DOF (node, element); probes.csv intact",
        o.code == Some(1) && named && intact && !msg.contains("panicked"),
        format!("exit {:?}, {} accepted steps, probes intact: {intact}; `{}`", o.code, accepted, first.trim()),
        o.wall,
    );
    Ok(())
}

pub fn main() -> Result<bool, String> {
    let bin = runner::build_cli()?;
    let work = runner::target_dir().join("stress");
    let _ = std::fs::remove_dir_all(&work);
    std::fs::create_dir_all(&work).map_err(|e| format!("{}: {e}", work.display()))?;
    let mut ctx = Ctx { bin, work, counter: 0 };
    let mut rows = Vec::new();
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
    divergence(&mut ctx, &mut rows)?;
    let total = start.elapsed().as_secs_f64();
    let criteria = rows.iter().filter(|r| !r.contrast).count();
    let passed = rows.iter().filter(|r| !r.contrast && r.pass).count();
    write_doc(&rows, total, &runner::root().join("docs").join("robustness.md"))?;
    eprintln!("{passed}/{criteria} criteria pass; docs/robustness.md written ({total:.0} s)");
    Ok(passed == criteria)
}

fn write_doc(rows: &[Row], total: f64, path: &Path) -> Result<(), String> {
    let mut md = Md::default();
    md.h1("Robustness: numerical-stability stress cases");
    md.line("Generated by `cargo xtask stress` from the scenes in `validation/stress/` (each scene's header");
    md.line("states its case and criteria) run through the release `origami` binary. Do not edit by hand.");
    md.line(&format!(
        "Run on {} ({}), commit {}; {total:.0} s in total. Wall times are per run (or per group of runs) on a",
        runner::today(),
        runner::machine(),
        runner::commit()
    ));
    md.line("machine that may be shared with other jobs.");
    md.blank();
    md.line("Energy scale = max over time of |gravity potential| and kinetic energy. `total_balance` in");
    md.line("`energy.csv` is computed from the elements, springs and masses, independently of the integrator.");
    md.blank();
    let table: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            vec![
                r.case.replace('|', "\\|"),
                r.criterion.replace('|', "\\|"),
                format!(
                    "{} — {}",
                    if r.contrast {
                        "*contrast*"
                    } else if r.pass {
                        "**PASS**"
                    } else {
                        "**FAIL**"
                    },
                    r.result.replace('|', "\\|")
                ),
                if r.wall > 0.0 { format!("{:.1} s", r.wall) } else { "″".into() },
            ]
        })
        .collect();
    md.table(&["case", "criterion", "result", "wall"], &table);
    let criteria = rows.iter().filter(|r| !r.contrast).count();
    let passed = rows.iter().filter(|r| !r.contrast && r.pass).count();
    md.line(&format!("{passed} of {criteria} criteria pass. *Contrast* rows are not criteria: they show the plain"));
    md.line("trapezoidal rule on the same scene and step as the energy-conserving form beside it.");
    md.blank();
    md.h2("Energy-conserving Newmark");
    md.line("The plain trapezoidal rule (Newmark β = ¼, γ = ½) conserves energy only for linear systems. On");
    md.line("these nonlinear sheets its per-step defect, V(q_n) − V(q_{n+1}) − ½(Q_n + Q_{n+1})·Δq = O(h³), drifts —");
    md.line("and on thin sheets, whose membrane modes have ωh ≫ 1, it pumps energy into them until Newton fails");
    md.line("(the contrast rows). The criteria above use the energy-conserving mean-value form");
    md.line("(`integrator.energy_conserving = true`; `Newmark::energy_conserving`, docs/solver.md): the same");
    md.line("kinematics, with Gonzalez's discrete-gradient term added to the mean force so that it does exactly");
    md.line("the work −ΔV over each step; the balance then holds to the Newton tolerance. `energy.csv` is");
    md.line("computed from the elements, springs and masses, so it measures this and does not assume it.");
    md.blank();
    md.line("Conserving is not always what a thin sheet needs: undamped, the 0.127 mm sheet keeps the energy");
    md.line("that reaches its fast modes, and the fold angle at the crease flutters at the step frequency");
    md.line("while Newton works hard (many rejected steps). `energy_dissipation = α` (the energy-decaying form,");
    md.line("`Newmark::energy_decaying`) takes exactly α‖Δq̇‖²_M out per step, so the energy can only fall, for");
    md.line("any nonlinearity. Generalized-α has no such bound for nonlinear systems: on the bistable pinned");
    md.line("fold it creates energy and snaps below the limit load (case 6 contrast rows); `summary.json`'s");
    md.line("`energy_balance.max_growth` (mechanical energy beyond its initial value plus the external work)");
    md.line("flags such runs and the CLI prints a warning above 1 % of the energy scale.");
    md.blank();
    md.h2("Cases not run here");
    md.line("* **8 — bad input never panics**: property-based fuzzing of the scene reader in");
    md.line("  `crates/scene/tests/fuzz_scenes.rs` (proptest; `cargo test -p origami-scene --test fuzz_scenes`),");
    md.line("  and the CLI's invalid-scene tests in `crates/origami-cli/tests/cli.rs` (exit 2, key and line named).");
    md.line("* **7 — divergence on the simple fold**: `diverging_run_exits_1_and_keeps_its_output` in");
    md.line("  `crates/origami-cli/tests/cli.rs`; the Miura variant is above.");
    md.blank();
    md.h2("Fast variants");
    md.line("`cargo test -p origami-cli --test stress` runs coarse, short versions of cases 1–7 and 9 (each a");
    md.line("few seconds); its comments give the measured margins and the places where the fast variant differs");
    md.line("(step, span, ρ∞) from the full scene.");
    std::fs::write(path, md.text()).map_err(|e| format!("{}: {e}", path.display()))
}
