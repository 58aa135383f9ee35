//! The size study of `cargo xtask work-precision` (alone: `cargo xtask work-precision --sizes`):
//! Miura-ori sheets of n×n cells, 1 element per facet, a few full-Newton steps each, through
//! `origami run`. Per size: time per step split into assembly, factorization and solve (the
//! run's own counters in summary.json), the Cholesky factor's ordering, fill and flops (summary
//! `cholesky`), peak RSS, and the per-step floor — one factorization, two evaluations and two
//! solves at this run's mean costs, what any Newton step needs at least — with our ratio to it.
//! Writes its own generated block of `docs/performance.md`.

use crate::data;
use crate::numerics;
use crate::plot::{self, Chart, Series};
use crate::report::{fmt_s, Md};
use crate::runner::{self, Runner};
use toml::Value;

const BEGIN: &str = "<!-- BEGIN cargo xtask work-precision --sizes (generated; do not edit) -->";
const END: &str = "<!-- END cargo xtask work-precision --sizes -->";

/// Issue 11's target for a 16×16-cell sheet, full Newton (s per step).
const TARGET_16: f64 = 0.15;

struct SizePoint {
    cells: i64,
    dof: usize,
    elements: usize,
    steps: usize,
    iterations: usize,
    factorizations: usize,
    assembly: f64,
    factorization: f64,
    solve: f64,
    /// Per step: assembly + factorization + solve.
    per_step: f64,
    per_step_total: f64,
    floor: f64,
    rss_mb: Option<f64>,
    cholesky: Option<origami_run::CholeskySummary>,
}

fn run_size(runner: &mut Runner, base: &toml::Table, n: i64) -> Result<SizePoint, String> {
    let (steps, dt) = (4, 0.1e-3);
    let mut s = base.clone();
    data::set_key(&mut s, "pattern.cells", Value::Array(vec![Value::Integer(n), Value::Integer(n)]));
    data::set_key(&mut s, "pattern.elements_per_facet", Value::Array(vec![Value::Integer(1), Value::Integer(1)]));
    // Issue 11's size targets are stated for full Newton: a tangent and a factorization at
    // every iteration, the cost that grows fastest with size.
    data::set_key(&mut s, "integrator.newton", Value::String("full".into()));
    data::set_key(&mut s, "integrator.time_step", Value::Float(dt));
    data::set_key(&mut s, "integrator.duration", Value::Float(dt * steps as f64));
    data::set_key(&mut s, "integrator.adaptive", Value::Boolean(false));
    data::set_key(&mut s, "output.vtk", Value::Boolean(false));
    data::remove_key(&mut s, "output.frame_interval");
    eprint!("  sizes: {n}×{n} cells:");
    let run = runner.run(&format!("scale-miura-{n}x{n}"), &s)?;
    let sm = &run.summary;
    let k = sm.accepted_steps.max(1) as f64;
    let w = &sm.wall_time_s;
    let (fact, solve) = (w.factorization.unwrap_or(0.0).max(0.0), w.solve.unwrap_or(0.0).max(0.0));
    let mean = |total: f64, count: usize| if count > 0 { total / count as f64 } else { 0.0 };
    let floor = mean(fact, sm.factorizations)
        + 2.0 * mean(w.assembly, sm.evaluations)
        + 2.0 * mean(solve, sm.newton_iterations);
    Ok(SizePoint {
        cells: n,
        dof: sm.dof_free,
        elements: sm.plate_elements,
        steps: sm.accepted_steps,
        iterations: sm.newton_iterations,
        factorizations: sm.factorizations,
        assembly: w.assembly / k,
        factorization: fact / k,
        solve: solve / k,
        per_step: (w.assembly + fact + solve) / k,
        per_step_total: run.wall_time() / k,
        floor,
        rss_mb: run.peak_rss_kb.map(|k| k as f64 / 1024.0),
        cholesky: sm.cholesky.clone(),
    })
}

fn study(runner: &mut Runner, quick: bool) -> Result<Vec<SizePoint>, String> {
    let (base, _) = runner::base_scene("miura-2x2.toml")?;
    let cells: &[i64] = if quick { &[2, 4] } else { &[2, 4, 8, 16, 32] };
    cells.iter().map(|&n| run_size(runner, &base, n)).collect()
}

/// `amd 3.9e6 / 1.15 Gflop` for each ordering the run's Cholesky compared, the used one first.
fn orderings(c: &origami_run::CholeskySummary) -> String {
    let name = |o: &str| if o == "amd" { "AMD".to_string() } else { "ND".to_string() };
    c.orderings
        .iter()
        .map(|o| {
            format!(
                "{} {:.2}× / {:.2} Gflop",
                name(&o.ordering),
                o.factor_nnz as f64 / c.matrix_lower_nnz as f64,
                o.flops / 1e9
            )
        })
        .collect::<Vec<_>>()
        .join("; ")
}

fn section(points: &[SizePoint], quick: bool) -> Md {
    let mut md = Md::default();
    md.h3("Cost against size: Miura-ori n×n cells (1 element per facet, 4 steps of 0.1 ms, full Newton)");
    md.line(&format!(
        "Generated — do not edit; rerun `cargo xtask work-precision --sizes`{}. Commit `{}`, {}, machine: {} \
         (load average {} when the study started: the machine was shared, absolute times are slow and noisy). \
         Per step: the run's own counters (summary.json `wall_time_s`) over its accepted steps; the start's \
         factorization of M is in the factorization share. Fill: stored entries of L over those of the \
         matrix's lower triangle, for each ordering the symbolic analysis compared, the one used first \
         (AMD: approximate minimum degree; ND: nested dissection of the pattern's graph, \
         `crates/solver/src/ordering.rs`). Floor: one factorization, two evaluations and two solves at the \
         run's mean cost of each — what any Newton step needs at least.",
        if quick { " (--quick: 2×2 and 4×4 only)" } else { "" },
        runner::commit(),
        runner::today(),
        runner::machine(),
        std::fs::read_to_string("/proc/loadavg").map_or("n/a".into(), |l| l
            .split(' ')
            .take(3)
            .collect::<Vec<_>>()
            .join(" ")),
    ));
    md.blank();
    let rows: Vec<Vec<String>> = points
        .iter()
        .map(|s| {
            vec![
                format!("{0}×{0}", s.cells),
                s.elements.to_string(),
                s.dof.to_string(),
                format!("{} / {} / {}", s.steps, s.iterations, s.factorizations),
                fmt_s(s.per_step),
                fmt_s(s.assembly),
                fmt_s(s.factorization),
                fmt_s(s.solve),
                s.cholesky.as_ref().map_or("n/a".into(), orderings),
                fmt_s(s.floor),
                format!("{:.1}×", s.per_step / s.floor),
                fmt_s(s.per_step_total),
                s.rss_mb.map_or("n/a".into(), |m| format!("{m:.0} MB")),
            ]
        })
        .collect();
    md.table(
        &[
            "cells",
            "elements",
            "free DOF",
            "steps / Newton its / factorizations",
            "time / step",
            "assembly",
            "factorization",
            "solve",
            "fill / flops per factorization",
            "floor / step",
            "ratio to floor",
            "wall / step (incl. setup)",
            "peak RSS",
        ],
        &rows,
    );
    let dofs: Vec<f64> = points.iter().map(|s| s.dof as f64).collect();
    let fit = |f: &dyn Fn(&SizePoint) -> f64| {
        numerics::loglog_fit(&dofs, &points.iter().map(f).collect::<Vec<_>>())
            .map_or("?".into(), |f| format!("{:.2}", f.0))
    };
    let rss = if points.iter().all(|s| s.rss_mb.is_some()) {
        format!(", peak RSS ∝ DOF^{}", fit(&|s| s.rss_mb.unwrap_or(0.0)))
    } else {
        String::new()
    };
    md.line(&format!(
        "Least-squares fits on log-log axes over all {} sizes: time per step ∝ DOF^{} (assembly ^{}, \
         factorization ^{}, solve ^{}){rss}. Peak RSS from `/usr/bin/time -v` (the child's maximum resident \
         set size).",
        points.len(),
        fit(&|s| s.per_step),
        fit(&|s| s.assembly),
        fit(&|s| s.factorization),
        fit(&|s| s.solve),
    ));
    md.blank();
    if let Some(p) = points.iter().find(|s| s.cells == 16) {
        md.line(&format!(
            "**16×16 cells against the target of {} per step:** {} per step ({:.1}× the target); its floor on this \
             machine in this run is {} ({} per factorization), so we run at {:.1}× the floor{}.",
            fmt_s(TARGET_16),
            fmt_s(p.per_step),
            p.per_step / TARGET_16,
            fmt_s(p.floor),
            fmt_s(p.factorization * p.steps as f64 / p.factorizations.max(1) as f64),
            p.per_step / p.floor,
            if p.floor > TARGET_16 { "; the floor alone is above the target here" } else { "" }
        ));
        md.blank();
    }
    let series = vec![
        Series::marked("time per step (s)", points.iter().map(|s| (s.dof as f64, s.per_step)).collect()),
        Series::marked("factorization per step (s)", points.iter().map(|s| (s.dof as f64, s.factorization)).collect()),
        Series::marked("floor per step (s)", points.iter().map(|s| (s.dof as f64, s.floor)).collect()),
        Series::marked(
            "peak RSS (GB)",
            points.iter().filter_map(|s| s.rss_mb.map(|m| (s.dof as f64, m / 1024.0))).collect(),
        ),
    ];
    let fig = runner::root().join("validation").join("figures").join("scaling-miura");
    let chart = Chart {
        title: "Miura-ori n×n cells: cost against size",
        x_label: "free DOF",
        y_label: "time per step (s) / peak RSS (GB)",
        log_x: true,
        log_y: true,
        guides: Vec::new(),
    };
    if let Ok(files) = plot::chart(&fig, &chart, &series) {
        for f in files.iter().filter(|f| f.ends_with(".png")) {
            let name = std::path::Path::new(f).file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
            md.line(&format!("![{name}](../validation/figures/{name})"));
            md.blank();
        }
    }
    md
}

/// Runs the size study with `runner` and writes its block of `docs/performance.md`.
pub fn write(runner: &mut Runner, quick: bool) -> Result<(), String> {
    let points = study(runner, quick)?;
    let md = section(&points, quick);
    let path = runner::root().join("docs").join("performance.md");
    let doc = std::fs::read_to_string(&path).unwrap_or_else(|_| "# Performance\n".into());
    std::fs::write(&path, crate::workprec::splice_block(&doc, md.text(), BEGIN, END)).map_err(|e| e.to_string())?;
    println!("wrote the size study to {}", path.display());
    Ok(())
}

/// `cargo xtask work-precision --sizes`: the size study alone.
pub fn main(quick: bool) -> Result<bool, String> {
    let bin = runner::build_cli()?;
    let work = runner::target_dir().join("xtask-work").join(if quick { "sizes-quick" } else { "sizes" });
    let mut runner = Runner::new(bin, work)?;
    write(&mut runner, quick)?;
    Ok(true)
}
