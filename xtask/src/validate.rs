//! `cargo xtask validate [--quick] [--update-references] [--only fold|payload-body]`: the paper's
//! validation cases. `--only fold` runs only the FOLD scenes' full figures and sections
//! ([`crate::fold_validation::only`]) and puts them in place of those of docs/validation.md;
//! `--only payload-body` only the rigid-payload comparison ([`crate::payload_body::only`]).
//! The options are read in [`options`].

use crate::data::{self, Table};
use crate::numerics::{self, compare, Difference, Pendulum};
use crate::plot::{self, Chart, Series, View};
use crate::report::{fmt_pct, fmt_s, Md};
use crate::runner::{self, Run, Runner};
use std::path::{Path, PathBuf};
use std::time::Instant;
use toml::Value;

#[path = "validate_mesh_study.rs"]
mod mesh_study;
#[path = "validate_options.rs"]
mod options;
use mesh_study::mesh_case_full;
pub use options::{only_ok, Options};

/// RK4 step of the pendulum reference (s).
const RK4_STEP: f64 = 1e-5;
/// Pass limit of the rigid pendulum: max tip error in % of the reference's range.
const RIGID_LIMIT_PCT: f64 = 0.5;
/// A quick result may move this far (max norm, % of the range) from its stored copy.
const DRIFT_PCT: f64 = 0.1;

/// A mesh-convergence case.
struct Case {
    key: &'static str,
    file: &'static str,
    title: &'static str,
    figure: &'static str,
    mesh_key: &'static str,
    per_facet: bool,
    /// Meshes of the full study, coarse to fine: run in turn until two successive ones agree
    /// within [`mesh_study::AGREE_PCT`].
    meshes: Vec<[i64; 2]>,
    quick_meshes: Vec<[i64; 2]>,
    quick_ref: [i64; 2],
    quick_duration: f64,
    /// Time step of the full study when the scene's would dominate the mesh differences.
    study_step: Option<f64>,
    snapshots: bool,
    view: View,
}

fn cases() -> Vec<Case> {
    vec![
        Case {
            key: "soft-pendulum",
            file: "soft-pendulum.toml",
            title: "Soft plate pendulum",
            figure: "Fig. 2b",
            mesh_key: "pattern.elements",
            per_facet: false,
            meshes: vec![[2, 2], [4, 4], [8, 8], [16, 16], [32, 32]],
            quick_meshes: vec![[2, 2], [4, 4]],
            quick_ref: [8, 8],
            quick_duration: 0.1,
            // Over 0.5 s the scene's 1 ms step moves the 8×8 history by 3.1 % of its range against
            // 0.125 ms, 0.5 ms by 1.1 %, 0.25 ms by 0.61 % (tolerance 1e-6 against 1e-10: 0.026 %).
            study_step: Some(0.25e-3),
            snapshots: false,
            view: View { azimuth: 30.0, elevation: 20.0, up: 2 },
        },
        Case {
            key: "simple-fold",
            file: "simple-fold.toml",
            title: "Simple fold",
            figure: "Fig. 5c/5d",
            mesh_key: "pattern.elements_per_facet",
            per_facet: true,
            meshes: vec![[2, 2], [4, 4], [8, 4], [16, 8]],
            quick_meshes: vec![[2, 2]],
            quick_ref: [4, 4],
            quick_duration: 0.05,
            // The scene's 0.1 ms moves the marker by 0.045 % of its range against 0.025 ms over 0.5 s.
            study_step: None,
            snapshots: true,
            view: View { azimuth: 35.0, elevation: 15.0, up: 2 },
        },
        Case {
            key: "miura-2x2",
            file: "miura-2x2.toml",
            title: "Miura-ori 2×2 cells",
            figure: "Fig. 6c/6d",
            mesh_key: "pattern.elements_per_facet",
            per_facet: true,
            meshes: vec![[2, 2], [3, 3], [4, 4], [6, 6]],
            quick_meshes: vec![[1, 1], [2, 2]],
            quick_ref: [3, 3],
            quick_duration: 0.02,
            // The scene's 0.1 ms and 0.25 ms give payload histories 1.4e-4 of the range apart
            // (docs/performance.md).
            study_step: None,
            snapshots: true,
            view: View { azimuth: 30.0, elevation: 25.0, up: 2 },
        },
    ]
}

fn mesh_value(m: [i64; 2]) -> Value {
    Value::Array(vec![Value::Integer(m[0]), Value::Integer(m[1])])
}

fn mesh_label(m: [i64; 2], per_facet: bool) -> String {
    if per_facet {
        format!("{}×{} per facet", m[0], m[1])
    } else {
        format!("{}×{}", m[0], m[1])
    }
}

fn col_name(m: [i64; 2]) -> String {
    format!("m{}x{}", m[0], m[1])
}

/// The scene's duration (s).
fn duration(scene: &toml::Table) -> f64 {
    data::get(scene, "integrator.duration").and_then(data::quantity).unwrap_or(f64::NAN)
}

pub(crate) fn variant(base: &toml::Table, edits: &[(&str, Value)]) -> toml::Table {
    let mut s = base.clone();
    for (k, v) in edits {
        data::set_key(&mut s, k, v.clone());
    }
    s
}

pub(crate) fn no_frames(s: &mut toml::Table) {
    data::set_key(s, "output.vtk", Value::Boolean(false));
    data::remove_key(s, "output.frame_interval");
}

fn reference_dir() -> PathBuf {
    runner::root().join("validation").join("reference")
}

pub(crate) fn figures_dir() -> PathBuf {
    runner::root().join("validation").join("figures")
}

fn rel(p: &str) -> String {
    let root = runner::root().display().to_string();
    p.strip_prefix(&format!("{root}/")).unwrap_or(p).to_string()
}

fn history_chart(stem: &Path, title: &str, y_label: &str, curves: &[(String, Vec<f64>, Vec<f64>)]) -> Vec<String> {
    let series: Vec<Series> = curves
        .iter()
        .map(|(n, t, y)| Series::line(n.clone(), t.iter().zip(y).map(|(t, y)| (*t, 1e3 * y)).collect()))
        .collect();
    let chart = Chart { title, x_label: "time (s)", y_label, log_x: false, log_y: false, guides: Vec::new() };
    plot::chart(stem, &chart, &series).unwrap_or_else(|e| {
        eprintln!("warning: figure {} failed: {e}", stem.display());
        Vec::new()
    })
}

fn rk4_rows(times: &[f64]) -> Vec<f64> {
    Pendulum::PAPER.tip_vertical(times, RK4_STEP)
}

pub(crate) fn figure_list(md: &mut Md, files: &[String]) {
    for f in files.iter().filter(|f| f.ends_with(".png")) {
        let name = Path::new(f).file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
        md.line(&format!("![{name}](../{})", rel(f)));
        md.blank();
    }
    let svgs: Vec<String> = files.iter().filter(|f| f.ends_with(".svg")).map(|f| format!("`{}`", rel(f))).collect();
    if !svgs.is_empty() {
        md.line(&format!("Vector versions: {}.", svgs.join(", ")));
        md.blank();
    }
}

// ---------------------------------------------------------------------------------------------
// Rigid pendulum.

struct RigidResult {
    diff: Difference,
    run: Run,
}

fn rigid(runner: &mut Runner, md: Option<&mut Md>) -> Result<RigidResult, String> {
    let (base, src) = runner::base_scene("rigid-pendulum.toml")?;
    let mut scene = base.clone();
    no_frames(&mut scene);
    let run = runner.run("rigid-pendulum", &scene)?;
    let probe = data::position_probe(&base).ok_or("rigid pendulum: no position probe")?;
    let axis = data::vertical_axis(&base);
    let (t, y) = run.vertical(&probe, axis)?;
    let reference = rk4_rows(&t);
    let diff = compare(&t, &y, &t, &reference);
    eprintln!(
        "rigid pendulum: max tip error {:.3e} m = {} of the range {:.4} m (RMS {})",
        diff.max_abs,
        fmt_pct(diff.max_pct()),
        diff.range,
        fmt_pct(diff.rms_pct())
    );
    if let Some(md) = md {
        let fig = figures_dir();
        let mut files = history_chart(
            &fig.join("rigid-pendulum-tip"),
            "Rigid pendulum: tip vertical displacement",
            "tip y displacement (mm)",
            &[("ANCF (origami run)".into(), t.clone(), y.clone()), ("1-DOF RK4".into(), t.clone(), reference.clone())],
        );
        let err: Vec<f64> = y.iter().zip(&reference).map(|(a, b)| a - b).collect();
        files.extend(history_chart(
            &fig.join("rigid-pendulum-error"),
            "Rigid pendulum: ANCF − 1-DOF reference",
            "tip error (mm)",
            &[("ANCF − RK4".into(), t.clone(), err)],
        ));
        let s = &run.summary;
        md.h2("Rigid pendulum on a TSDA (paper Fig. 2a)");
        md.line(&format!(
            "Scene `{src}` ({} plate elements, {} free DOF, {} steps). Reference: the one-degree-of-freedom \
             equation I φ̈ = −k φ − m g (L/2) cos φ, I = m(L²/3 + w²/12), L = 1 m, w = 0.1 m, t = 0.01 m, \
             ρ = 7850 kg/m³, k = 1000 N·m/rad, RK4 at 1e-5 s (`validation/reference/rigid-pendulum-rk4.csv`). \
             Compared: the tip's vertical (y) displacement at every step.",
            s.plate_elements, s.dof_free, s.accepted_steps
        ));
        md.blank();
        figure_list(md, &files);
        md.table(
            &[
                "max error (m)",
                "max error (% of range)",
                "RMS error (% of range)",
                "range (m)",
                "limit",
                "wall time",
                "wall / simulated s",
            ],
            &[vec![
                format!("{:.3e}", diff.max_abs),
                fmt_pct(diff.max_pct()),
                fmt_pct(diff.rms_pct()),
                format!("{:.5}", diff.range),
                fmt_pct(RIGID_LIMIT_PCT),
                fmt_s(run.wall_time()),
                fmt_s(run.wall_time() / s.final_time),
            ]],
        );
        let verdict = if diff.max_pct() <= RIGID_LIMIT_PCT { "within" } else { "outside" };
        md.line(&format!(
            "**Reading.** Over {:.2} s the ANCF tip follows the rigid-body solution to {} of its {:.1} mm range \
             at worst ({} RMS), {verdict} the {} limit. The error is the sum of the time discretisation \
             (h = {} s) and the link's small elastic deformation (the ANCF link is stiff but not rigid), so \
             it is an upper bound of the TSDA's own error.",
            s.final_time,
            fmt_pct(diff.max_pct()),
            1e3 * diff.range,
            fmt_pct(diff.rms_pct()),
            fmt_pct(RIGID_LIMIT_PCT),
            data::get(&base, "integrator.time_step").and_then(data::quantity).map_or("?".into(), |h| format!("{h}")),
        ));
        md.blank();
    }
    Ok(RigidResult { diff, run })
}

// ---------------------------------------------------------------------------------------------
// Quick cases: run, compare to stored references, update them.

struct QuickRow {
    case: String,
    what: String,
    value_pct: f64,
    limit_pct: f64,
}

fn quick_scene(base: &toml::Table, case: &Case, m: [i64; 2]) -> toml::Table {
    let mut s =
        variant(base, &[(case.mesh_key, mesh_value(m)), ("integrator.duration", Value::Float(case.quick_duration))]);
    no_frames(&mut s);
    s
}

fn read_tolerances() -> Vec<(String, String, f64)> {
    // case,column,observed_max_pct,tolerance_max_pct (a missing file gives no tolerances, so every
    // comparison reports NaN and fails)
    let Ok(mut reader) = csv::Reader::from_path(reference_dir().join("quick-tolerances.csv")) else {
        return Vec::new();
    };
    reader
        .records()
        .filter_map(|r| r.ok())
        .filter(|r| r.len() >= 4)
        .map(|r| (r[0].to_string(), r[1].to_string(), r[3].trim().parse().unwrap_or(f64::NAN)))
        .collect()
}

fn quick(runner: &mut Runner, update: bool) -> Result<bool, String> {
    let refdir = reference_dir();
    std::fs::create_dir_all(&refdir).map_err(|e| e.to_string())?;
    let mut rows: Vec<QuickRow> = Vec::new();
    // (case, column, observed_max_pct, tolerance_max_pct)
    let mut tolerances_out: Vec<(String, String, f64, f64)> = Vec::new();
    let mut readme_rows = Vec::new();

    // Rigid pendulum against the stored RK4 reference.
    let rk4_path = refdir.join("rigid-pendulum-rk4.csv");
    if update {
        let times: Vec<f64> = (0..=1000).map(|i| i as f64 * 1e-3).collect();
        let y = rk4_rows(&times);
        let t = Table { header: vec!["time".into(), "tip_y".into()], columns: vec![times, y] };
        std::fs::write(&rk4_path, t.to_csv()).map_err(|e| e.to_string())?;
        eprintln!("wrote {}", rk4_path.display());
    }
    let stored = Table::read(&rk4_path)?;
    let (st, sy) =
        (stored.column("time").ok_or("no time")?.to_vec(), stored.column("tip_y").ok_or("no tip_y")?.to_vec());
    let fresh = rk4_rows(&st);
    let rk4_drift = compare(&st, &fresh, &st, &sy);
    rows.push(QuickRow {
        case: "rigid-pendulum".into(),
        what: "stored RK4 vs recomputed".into(),
        value_pct: rk4_drift.max_pct(),
        limit_pct: 1e-6,
    });
    let (base, _) = runner::base_scene("rigid-pendulum.toml")?;
    let mut scene = base.clone();
    no_frames(&mut scene);
    let run = runner.run("rigid-pendulum", &scene)?;
    let probe = data::position_probe(&base).ok_or("rigid pendulum: no position probe")?;
    let (t, y) = run.vertical(&probe, data::vertical_axis(&base))?;
    let d = compare(&t, &y, &st, &sy);
    rows.push(QuickRow {
        case: "rigid-pendulum".into(),
        what: "ANCF vs stored RK4 (max)".into(),
        value_pct: d.max_pct(),
        limit_pct: RIGID_LIMIT_PCT,
    });
    readme_rows.push(format!(
        "| `rigid-pendulum-rk4.csv` | tip y displacement of the 1-DOF pendulum, RK4 at 1e-5 s, every 1 ms for 1 s | \
         `xtask::numerics::Pendulum::tip_vertical` | ANCF tip within {} of the range (now {}) |",
        fmt_pct(RIGID_LIMIT_PCT),
        fmt_pct(d.max_pct())
    ));

    let tolerances = read_tolerances();
    for case in cases() {
        let (base, src) = runner::base_scene(case.file)?;
        let probe = data::position_probe(&base).ok_or_else(|| format!("{}: no position probe", case.key))?;
        let axis = data::vertical_axis(&base);
        let path = refdir.join(format!("{}-quick.csv", case.key));
        if update {
            let mut table = Table { header: vec!["time".into()], columns: vec![Vec::new()] };
            let r = runner.run(
                &format!("{}-ref-{}", case.key, col_name(case.quick_ref)),
                &quick_scene(&base, &case, case.quick_ref),
            )?;
            let (rt, ry) = r.vertical(&probe, axis)?;
            table.columns[0] = rt.clone();
            table.header.push("reference".into());
            table.columns.push(ry.clone());
            for &m in &case.quick_meshes {
                let c = runner.run(&format!("{}-{}", case.key, col_name(m)), &quick_scene(&base, &case, m))?;
                let (ct, cy) = c.vertical(&probe, axis)?;
                table.header.push(col_name(m));
                table.columns.push(rt.iter().map(|&x| numerics::interp(&ct, &cy, x)).collect());
                let d = compare(&ct, &cy, &rt, &ry);
                let tol = (1.25 * d.max_pct() + 0.1).max(0.2);
                let tol = (tol * 10.0).ceil() / 10.0;
                tolerances_out.push((case.key.to_string(), col_name(m), d.max_pct(), tol));
            }
            std::fs::write(&path, table.to_csv()).map_err(|e| e.to_string())?;
            eprintln!("wrote {}", path.display());
            readme_rows.push(format!(
                "| `{}-quick.csv` | `{probe}` vertical displacement, first {} s: `reference` = {} mesh, {} = coarse meshes \
                 (each interpolated to the reference's times) | `{src}` with `{}` and `integrator.duration` edited, \
                 `output.vtk = false` | coarse vs reference within `quick-tolerances.csv`; coarse vs its stored copy within {} |",
                case.key,
                case.quick_duration,
                mesh_label(case.quick_ref, case.per_facet),
                case.quick_meshes.iter().map(|m| format!("`{}`", col_name(*m))).collect::<Vec<_>>().join(", "),
                case.mesh_key,
                fmt_pct(DRIFT_PCT)
            ));
        }
        let stored = Table::read(&path)?;
        let rt = stored.column("time").ok_or("no time")?.to_vec();
        let ry = stored.column("reference").ok_or("no reference")?.to_vec();
        for &m in &case.quick_meshes {
            let c = runner.run(&format!("{}-{}", case.key, col_name(m)), &quick_scene(&base, &case, m))?;
            let (ct, cy) = c.vertical(&probe, axis)?;
            let d = compare(&ct, &cy, &rt, &ry);
            let tol = if update {
                tolerances_out
                    .iter()
                    .rev()
                    .find_map(|(k, c, _, t)| (k == case.key && *c == col_name(m)).then_some(*t))
                    .unwrap_or(f64::NAN)
            } else {
                tolerances.iter().find(|(k, c, _)| k == case.key && *c == col_name(m)).map_or(f64::NAN, |x| x.2)
            };
            rows.push(QuickRow {
                case: case.key.into(),
                what: format!(
                    "{} vs stored {} (max)",
                    mesh_label(m, case.per_facet),
                    mesh_label(case.quick_ref, case.per_facet)
                ),
                value_pct: d.max_pct(),
                limit_pct: tol,
            });
            if let Some(sc) = stored.column(&col_name(m)) {
                let dd = compare(&rt, &rt.iter().map(|&x| numerics::interp(&ct, &cy, x)).collect::<Vec<_>>(), &rt, sc);
                let dd = Difference { range: d.range, ..dd };
                rows.push(QuickRow {
                    case: case.key.into(),
                    what: format!("{} vs its stored copy (drift)", mesh_label(m, case.per_facet)),
                    value_pct: dd.max_pct(),
                    limit_pct: DRIFT_PCT,
                });
            }
        }
    }
    for (case, what, value_pct, limit_pct) in crate::fold_validation::quick(runner)? {
        rows.push(QuickRow { case, what, value_pct, limit_pct });
    }
    if update {
        let header = ["case", "column", "observed_max_pct", "tolerance_max_pct"].map(String::from);
        let rows = tolerances_out.iter().map(|(k, c, o, t)| vec![k.clone(), c.clone(), format!("{o}"), format!("{t}")]);
        std::fs::write(refdir.join("quick-tolerances.csv"), data::csv_text(&header, rows))
            .map_err(|e| e.to_string())?;
        let readme = format!(
            "# Stored references for `cargo xtask validate --quick`\n\n\
             Regenerate all of them with `cargo xtask validate --quick --update-references` (never edit by hand).\n\n\
             * produced by: `cargo xtask validate --quick --update-references`\n\
             * commit: `{}`\n* date: {}\n* machine: {}\n\n\
             | file | content | how | checked by `--quick` |\n|---|---|---|---|\n{}\n\
             | `quick-tolerances.csv` | per coarse mesh: its max difference to the stored reference when the \
             references were made (`observed_max_pct`) and the pass limit `tolerance_max_pct` = \
             ⌈1.25·observed + 0.1⌉ (to 0.1 %, at least 0.2 %) | written with the references | — |\n\n\
             Differences are max-norm differences of the probe history in % of the reference history's \
             peak-to-peak range, on the coarse run's output times (reference interpolated linearly). \
             `--quick` exits with status 1 when any check exceeds its limit.\n",
            runner::commit(),
            runner::today(),
            runner::machine(),
            readme_rows.join("\n")
        );
        std::fs::write(refdir.join("README.md"), readme).map_err(|e| e.to_string())?;
        eprintln!("wrote {}", refdir.join("README.md").display());
    }
    println!("\nquick validation (differences in % of the reference's range):");
    println!("{:<16} {:<48} {:>12} {:>10}  result", "case", "check", "value", "limit");
    let mut ok = true;
    for r in &rows {
        let pass = r.value_pct.is_finite() && r.limit_pct.is_finite() && r.value_pct <= r.limit_pct;
        ok &= pass;
        println!(
            "{:<16} {:<48} {:>11.4}% {:>9.3}%  {}",
            r.case,
            r.what,
            r.value_pct,
            r.limit_pct,
            if pass { "ok" } else { "DRIFT" }
        );
    }
    Ok(ok)
}

pub fn main(opts: Options) -> Result<bool, String> {
    let start = Instant::now();
    let bin = runner::build_cli()?;
    let work = runner::target_dir().join("xtask-work").join(if opts.quick { "validate-quick" } else { "validate" });
    let mut runner = Runner::new(bin, work)?;
    if opts.only_fold {
        return crate::fold_validation::only(&mut runner, start);
    }
    if opts.payload_body_only {
        return crate::payload_body::only(&mut runner);
    }
    if opts.quick || opts.update_references {
        let ok = quick(&mut runner, opts.update_references)?;
        println!(
            "quick validation: {} runs, {:.1} s of simulations, {:.1} s in all",
            runner.total_runs,
            runner.total_wall,
            start.elapsed().as_secs_f64()
        );
        if !opts.quick {
            eprintln!("(--update-references without --quick updates the quick references only)");
        }
        return Ok(ok);
    }
    std::fs::create_dir_all(figures_dir()).map_err(|e| e.to_string())?;
    if !plot::init_fonts() {
        eprintln!(
            "warning: no font at /usr/share/fonts/truetype/dejavu/DejaVuSans.ttf: SVG figures only, without text"
        );
    }
    let mut md = Md::default();
    md.h1("Validation");
    md.line(&format!(
        "Generated by `cargo xtask validate` — do not edit; rerun it. Commit `{}`, {}, machine: {}. \
         Figures in `validation/figures/` (PNG and SVG). Each run is `origami run SCENE --quiet` on a \
         variant of a scene in `validation/scenes/`; wall times are the CLI's own (summary.json).",
        runner::commit(),
        runner::today(),
        runner::machine()
    ));
    md.blank();
    md.line(
        "`cargo xtask validate --quick` (CI) runs coarse meshes over short spans and compares them with the \
             stored references in `validation/reference/` (see its README for the tolerances).",
    );
    md.blank();
    let r = rigid(&mut runner, Some(&mut md))?;
    let mut ok = r.diff.max_pct() <= RIGID_LIMIT_PCT;
    let _ = &r.run;
    let path = runner::root().join("docs").join("validation.md");
    for case in cases() {
        // Write what is done so far, so that an interrupted run still leaves a readable page.
        let _ = std::fs::write(&path, format!("{}\n_(in progress: {} next)_\n", md.text(), case.title));
        if let Err(e) = mesh_case_full(&mut runner, &case, &mut md) {
            eprintln!("error: {}: {e}", case.key);
            md.h2(case.title);
            md.line(&format!("**Not produced:** {e}"));
            md.blank();
            ok = false;
        }
    }
    // The general-facet patch tests and cantilever studies run in `cargo test` (ancf-assembly's
    // `general_facets*`), not here: their hand-kept section is copied so that regenerating keeps it.
    md.include(&runner::root().join("validation").join("patch-tests.md"));
    ok &= crate::fold_validation::full(&mut runner, &mut md);
    ok &= crate::payload_body::full(&mut runner, &mut md);
    md.line(&format!(
        "_Total: {} runs, {:.0} s of simulation wall time, {:.0} s for the whole `cargo xtask validate`._",
        runner.total_runs,
        runner.total_wall,
        start.elapsed().as_secs_f64()
    ));
    std::fs::write(&path, md.text()).map_err(|e| e.to_string())?;
    println!("wrote {} ({:.0} s)", path.display(), start.elapsed().as_secs_f64());
    Ok(ok)
}
