//! The full mesh-convergence studies of `cargo xtask validate` (issue #11 item 9): each case's
//! meshes run in turn over the scene's whole span until two successive ones agree within
//! [`AGREE_PCT`], the history figure and snapshots of the finest, and the table and reading of
//! docs/validation.md (the difference of every mesh to the finest and to the next finer one, the
//! mesh the paper curve needs, how long the finest pair agrees).

use super::{
    col_name, data, duration, figure_list, figures_dir, history_chart, mesh_label, mesh_value, no_frames, variant, Case,
};
use crate::numerics::{self, compare, Difference};
use crate::plot;
use crate::report::{fmt_pct, fmt_s, Md};
use crate::runner::{self, Run, Runner};
use toml::Value;

/// A mesh study refines until two successive meshes agree this well (max norm over the whole
/// span, % of the finer history's range; issue #11 item 9).
pub(super) const AGREE_PCT: f64 = 1.0;
/// The reading calls a refinement stalled when it shrinks the successive difference by less than
/// this factor (a converging discretisation of order ≥ 1 shrinks it by about 2 per halving).
const STALL_FACTOR: f64 = 1.25;

struct MeshRun {
    mesh: [i64; 2],
    run: Run,
    t: Vec<f64>,
    y: Vec<f64>,
}

/// Runs the case's meshes in turn over the whole span `dur` until two successive ones agree within
/// [`AGREE_PCT`] (or the list ends).
fn run_meshes(
    runner: &mut Runner,
    case: &Case,
    base: &toml::Table,
    (probe, axis, dur): (&str, usize, f64),
) -> Result<Vec<MeshRun>, String> {
    let mut runs: Vec<MeshRun> = Vec::new();
    for &m in &case.meshes {
        let mut s = variant(base, &[(case.mesh_key, mesh_value(m))]);
        if let Some(h) = case.study_step {
            data::set_key(&mut s, "integrator.time_step", Value::Float(h));
        }
        // The study may stop at any mesh, so every mesh of a case with snapshots keeps its frames.
        if case.snapshots {
            data::set_key(&mut s, "output.vtk", Value::Boolean(true));
            data::set_key(&mut s, "output.frame_interval", Value::Float(dur / 40.0));
        } else {
            no_frames(&mut s);
        }
        let run = runner.run(&format!("{}-{}", case.key, col_name(m)), &s)?;
        let (t, y) = run.vertical(probe, axis)?;
        runs.push(MeshRun { mesh: m, run, t, y });
        if let [.., coarse, fine] = runs.as_slice() {
            let d = compare(&coarse.t, &coarse.y, &fine.t, &fine.y);
            eprintln!("  {} against {}: {:.3} % of the range", col_name(coarse.mesh), col_name(fine.mesh), d.max_pct());
            if d.max_pct() <= AGREE_PCT {
                break;
            }
        }
    }
    Ok(runs)
}

pub(super) fn mesh_case_full(runner: &mut Runner, case: &Case, md: &mut Md) -> Result<(), String> {
    let (base, src) = runner::base_scene(case.file)?;
    let probe = data::position_probe(&base).ok_or_else(|| format!("{}: no position probe", case.key))?;
    let axis = data::vertical_axis(&base);
    let dur = duration(&base);
    eprintln!("{}: meshes {:?}, {dur} s", case.title, case.meshes);
    let runs = run_meshes(runner, case, &base, (&probe, axis, dur))?;
    let finest = runs.last().ok_or("no runs")?;
    let diffs: Vec<Difference> = runs.iter().map(|r| compare(&r.t, &r.y, &finest.t, &finest.y)).collect();
    // Each mesh against the next finer one (none for the finest).
    let steps: Vec<Option<Difference>> =
        (0..runs.len()).map(|i| runs.get(i + 1).map(|f| compare(&runs[i].t, &runs[i].y, &f.t, &f.y))).collect();
    let fig = figures_dir();
    let comp = ["x", "y", "z"][axis];
    let curves: Vec<(String, Vec<f64>, Vec<f64>)> = runs
        .iter()
        .map(|r| {
            (
                format!("{} ({} el.)", mesh_label(r.mesh, case.per_facet), r.run.summary.plate_elements),
                r.t.clone(),
                r.y.clone(),
            )
        })
        .collect();
    let mut files = history_chart(
        &fig.join(format!("{}-history", case.key)),
        &format!("{}: {probe} vertical displacement", case.title),
        &format!("{probe} {comp} displacement (mm)"),
        &curves,
    );
    if case.snapshots {
        let paths = runner::frames(&finest.run);
        let n = paths.len();
        let pick: Vec<usize> = if n <= 8 { (0..n).collect() } else { (0..8).map(|k| k * (n - 1) / 7).collect() };
        let frames: Vec<data::Frame> = pick
            .iter()
            .filter_map(|&i| std::fs::read_to_string(&paths[i]).ok().and_then(|x| data::parse_vtu(&x).ok()))
            .collect();
        if frames.is_empty() {
            eprintln!("warning: {}: no VTU frames to draw", case.key);
        } else {
            match plot::snapshots(
                &fig.join(format!("{}-snapshots", case.key)),
                &format!("{}: deformed shape, {}", case.title, mesh_label(finest.mesh, case.per_facet)),
                &frames,
                case.view,
            ) {
                Ok(f) => files.extend(f),
                Err(e) => eprintln!("warning: snapshots failed: {e}"),
            }
        }
    }
    md.h2(&format!("{} (paper {})", case.title, case.figure));
    md.line(&format!(
        "Scene `{src}`, `{}` varied; {dur} s simulated (the scene's whole span){}; probe `{probe}` ({comp} \
         displacement). Differences are to the finest mesh ({}) and to the next finer one, on each mesh's own \
         output times, in % of the finer history's range; the meshes are refined until two successive ones agree \
         within {} over the whole span.",
        case.mesh_key,
        case.study_step.map_or(String::new(), |h| format!(
            " at a step of {} ms instead of the scene's, fine enough not to dominate the differences",
            h * 1e3
        )),
        mesh_label(finest.mesh, case.per_facet),
        fmt_pct(AGREE_PCT)
    ));
    md.blank();
    figure_list(md, &files);
    let mut rows = Vec::new();
    for ((r, d), next) in runs.iter().zip(&diffs).zip(&steps) {
        let s = &r.run.summary;
        rows.push(vec![
            mesh_label(r.mesh, case.per_facet),
            s.plate_elements.to_string(),
            s.dof_free.to_string(),
            s.accepted_steps.to_string(),
            s.newton_iterations.to_string(),
            fmt_s(r.run.wall_time()),
            fmt_s(r.run.wall_time() / s.final_time),
            if std::ptr::eq(r, finest) { "—".into() } else { fmt_pct(d.max_pct()) },
            if std::ptr::eq(r, finest) { "—".into() } else { fmt_pct(d.rms_pct()) },
            next.as_ref().map_or("—".into(), |n| fmt_pct(n.max_pct())),
        ]);
    }
    md.table(
        &[
            "mesh",
            "elements",
            "free DOF",
            "steps",
            "Newton its",
            "wall",
            "wall / simulated s",
            "max Δ to finest",
            "RMS Δ to finest",
            "max Δ to next finer",
        ],
        &rows,
    );
    // Reading from the numbers.
    let others: Vec<(&MeshRun, &Difference)> = runs.iter().zip(&diffs).take(runs.len() - 1).collect();
    let maxes: Vec<f64> = others.iter().map(|(_, d)| d.max_pct()).collect();
    let monotone = maxes.windows(2).all(|w| w[1] < w[0]);
    let f = numerics::factors(&maxes);
    let within1 = others.iter().find(|(_, d)| d.max_pct() <= 1.0);
    let mut text = format!(
        "**Reading.** The range of the finest history is {:.2} mm. Max differences to the finest mesh: {}. ",
        1e3 * diffs.last().map_or(f64::NAN, |d| d.range),
        others
            .iter()
            .map(|(r, d)| format!("{} {}", mesh_label(r.mesh, case.per_facet), fmt_pct(d.max_pct())))
            .collect::<Vec<_>>()
            .join(", ")
    );
    if maxes.len() >= 2 {
        text += &format!(
            "They {} with refinement (successive factors {}). ",
            if monotone { "shrink monotonically" } else { "do not shrink monotonically" },
            f.iter().map(|x| format!("{x:.2}")).collect::<Vec<_>>().join(", ")
        );
    }
    match within1 {
        Some((r, d)) => {
            text += &format!(
                "The coarsest mesh within 1 % of the finest is {} ({} max, {} RMS) at {} per simulated second, \
                 against {} for the finest. ",
                mesh_label(r.mesh, case.per_facet),
                fmt_pct(d.max_pct()),
                fmt_pct(d.rms_pct()),
                fmt_s(r.run.wall_time() / r.run.summary.final_time),
                fmt_s(finest.run.wall_time() / finest.run.summary.final_time)
            )
        }
        None => text += "No coarser mesh comes within 1 % of the finest one. ",
    }
    text += &needed_mesh(&runs, &steps, case);
    text += "A difference to the finest mesh measures convergence, not the error to the exact solution: the \
             finest mesh's own error is not known from these runs (see docs/performance.md for a finer reference).";
    md.line(&text);
    md.blank();
    Ok(())
}

/// Which mesh the paper curve needs: the coarser mesh of the first pair of successive meshes that
/// agree within [`AGREE_PCT`] over the whole span (the study stops there), or that none did.
fn needed_mesh(runs: &[MeshRun], steps: &[Option<Difference>], case: &Case) -> String {
    let label = |m| mesh_label(m, case.per_facet);
    // How long the finest pair agrees within AGREE_PCT: a history that converges over its first
    // part and departs after an event says where the meshes start to matter.
    let until = match (runs, steps.iter().rev().flatten().next()) {
        ([.., coarse, fine], Some(d)) => {
            match numerics::first_departure(&coarse.t, &coarse.y, &fine.t, &fine.y, AGREE_PCT / 100.0 * d.range) {
                Some(t) => format!(
                    "{} and {} agree within {} of the range up to t = {t:.3} s. ",
                    label(coarse.mesh),
                    label(fine.mesh),
                    fmt_pct(AGREE_PCT)
                ),
                None => String::new(),
            }
        }
        _ => String::new(),
    };
    let agreed =
        steps.iter().enumerate().find_map(|(i, d)| d.as_ref().filter(|d| d.max_pct() <= AGREE_PCT).map(|d| (i, d)));
    let verdict = match agreed {
        Some((i, d)) => format!(
            "Successive meshes first agree within {} at {} against {} ({} max over the whole span), so the \
             paper curve needs {} ({} per simulated second). ",
            fmt_pct(AGREE_PCT),
            label(runs[i].mesh),
            label(runs[i + 1].mesh),
            fmt_pct(d.max_pct()),
            label(runs[i].mesh),
            fmt_s(runs[i].run.wall_time() / runs[i].run.summary.final_time)
        ),
        None => {
            let successive: Vec<f64> = steps.iter().flatten().map(Difference::max_pct).collect();
            let factors = numerics::factors(&successive);
            let stalled = factors.last().is_some_and(|f| *f < STALL_FACTOR);
            format!(
                "No two successive meshes up to {} agree within {} over the whole span (successive differences {}; \
                 factors {}){}, so the paper curve needs a mesh finer than {}. ",
                label(runs[runs.len() - 1].mesh),
                fmt_pct(AGREE_PCT),
                successive.iter().map(|x| fmt_pct(*x)).collect::<Vec<_>>().join(", "),
                factors.iter().map(|x| format!("{x:.2}")).collect::<Vec<_>>().join(", "),
                if stalled { ": the last refinement no longer shrinks the difference" } else { "" },
                label(runs[runs.len().saturating_sub(2)].mesh)
            )
        }
    };
    verdict + &until
}
