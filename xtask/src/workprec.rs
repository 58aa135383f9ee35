//! `cargo xtask work-precision [--quick] [--sizes]`: error against a reference versus wall time,
//! and cost growth with size ([`crate::sizes`]; `--sizes` runs only that).

use crate::data;
use crate::numerics::{self, compare};
use crate::plot::{self, Chart, Series};
use crate::report::{fmt_pct, fmt_s, Md};
use crate::runner::{self, Run, Runner};
use std::time::Instant;
use toml::Value;

pub struct Options {
    pub quick: bool,
    /// Only the size study (`crate::sizes`).
    pub sizes: bool,
}

const BEGIN: &str = "<!-- BEGIN cargo xtask work-precision (generated; do not edit) -->";
const END: &str = "<!-- END cargo xtask work-precision -->";

/// The settings of one run (one point of a curve).
#[derive(Clone, Debug)]
struct Setting {
    mesh: [i64; 2],
    dt: f64,
    integrator: Integrator,
    newton: &'static str,
    gauss: i64,
    tolerance: Option<f64>,
    /// Adaptive steps from `dt` to this `integrator.accuracy` (`None`: constant step).
    accuracy: Option<f64>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Integrator {
    Newmark,
    Alpha(f64),
    /// The mean-value Newmark form: energy-conserving (α = 0) or energy-decaying (α > 0).
    MeanValue(f64),
}

impl Setting {
    fn label(&self, per_facet: bool) -> String {
        let m = if per_facet {
            format!("{}×{}/facet", self.mesh[0], self.mesh[1])
        } else {
            format!("{}×{}", self.mesh[0], self.mesh[1])
        };
        let i = match self.integrator {
            Integrator::Newmark => "Newmark ¼,½".to_string(),
            Integrator::Alpha(r) => format!("GA ρ∞={r}"),
            Integrator::MeanValue(0.0) => "energy-conserving Newmark".to_string(),
            Integrator::MeanValue(a) => format!("energy-decaying α={a}"),
        };
        let h = match self.accuracy {
            Some(a) => format!("adaptive accuracy={a} from h={} ms", self.dt * 1e3),
            None => format!("h={} ms", self.dt * 1e3),
        };
        format!("{m}, {h}, {i}, {} Newton, Gauss {}", self.newton, self.gauss)
    }

    fn apply(&self, base: &toml::Table, mesh_key: &str, duration: f64) -> toml::Table {
        let mut s = base.clone();
        data::set_key(&mut s, mesh_key, Value::Array(vec![Value::Integer(self.mesh[0]), Value::Integer(self.mesh[1])]));
        data::set_key(&mut s, "integrator.time_step", Value::Float(self.dt));
        data::set_key(&mut s, "integrator.duration", Value::Float(duration));
        for k in ["rho_inf", "beta", "gamma", "adaptive", "accuracy", "energy_conserving", "energy_dissipation"] {
            data::remove_key(&mut s, &format!("integrator.{k}"));
        }
        match self.integrator {
            Integrator::Newmark => data::set_key(&mut s, "integrator.kind", Value::String("newmark".into())),
            Integrator::Alpha(r) => {
                data::set_key(&mut s, "integrator.kind", Value::String("generalized-alpha".into()));
                data::set_key(&mut s, "integrator.rho_inf", Value::Float(r));
            }
            Integrator::MeanValue(a) => {
                data::set_key(&mut s, "integrator.kind", Value::String("newmark".into()));
                data::set_key(&mut s, "integrator.energy_conserving", Value::Boolean(true));
                if a > 0.0 {
                    data::set_key(&mut s, "integrator.energy_dissipation", Value::Float(a));
                }
            }
        }
        data::set_key(&mut s, "integrator.newton", Value::String(self.newton.into()));
        if let Some(a) = self.accuracy {
            data::set_key(&mut s, "integrator.adaptive", Value::Boolean(true));
            data::set_key(&mut s, "integrator.accuracy", Value::Float(a));
        }
        if let Some(t) = self.tolerance {
            data::set_key(&mut s, "integrator.tolerance", Value::Float(t));
            data::set_key(&mut s, "integrator.max_iterations", Value::Integer(60));
        }
        data::set_key(&mut s, "sheet.gauss_order", Value::Integer(self.gauss));
        data::set_key(&mut s, "output.vtk", Value::Boolean(false));
        data::remove_key(&mut s, "output.frame_interval");
        s
    }
}

struct WpCase {
    key: &'static str,
    file: &'static str,
    title: &'static str,
    mesh_key: &'static str,
    per_facet: bool,
    duration: f64,
    reference: Setting,
    base: Setting,
    meshes: Vec<[i64; 2]>,
    dts: Vec<f64>,
    rhos: Vec<f64>,
    /// The adaptive curve: `integrator.accuracy` values, from the base setting's step.
    accuracies: Vec<f64>,
}

/// The adaptive curve of every full case.
const ACCURACIES: [f64; 4] = [0.1, 0.03, 0.01, 0.003];

fn wp_cases(quick: bool) -> Vec<WpCase> {
    let base = |mesh: [i64; 2], dt: f64| Setting {
        mesh,
        dt,
        integrator: Integrator::Alpha(0.8),
        newton: "full",
        gauss: 4,
        tolerance: None,
        accuracy: None,
    };
    let reference = |mesh: [i64; 2], dt: f64| Setting { gauss: 5, tolerance: Some(1e-12), ..base(mesh, dt) };
    if quick {
        return vec![WpCase {
            key: "soft-pendulum",
            file: "soft-pendulum.toml",
            title: "Soft plate pendulum",
            mesh_key: "pattern.elements",
            per_facet: false,
            duration: 0.02,
            reference: reference([4, 4], 0.5e-3),
            base: base([2, 2], 1e-3),
            meshes: vec![[2, 2], [4, 4]],
            dts: vec![2e-3, 1e-3],
            rhos: vec![0.5, 0.8],
            accuracies: vec![0.01],
        }];
    }
    // Every base setting is the scenes' default, modified Newton (docs/solver.md); the Newton curve
    // adds full Newton.
    let modified = |s: Setting| Setting { newton: "modified", ..s };
    vec![
        WpCase {
            key: "soft-pendulum",
            file: "soft-pendulum.toml",
            title: "Soft plate pendulum",
            mesh_key: "pattern.elements",
            per_facet: false,
            duration: 0.1,
            reference: modified(reference([16, 16], 0.25e-3)),
            base: modified(base([8, 8], 1e-3)),
            meshes: vec![[2, 2], [4, 4], [8, 8], [12, 12]],
            dts: vec![8e-3, 4e-3, 2e-3, 1e-3, 0.5e-3],
            rhos: vec![0.0, 0.5, 0.8, 0.95],
            accuracies: ACCURACIES.to_vec(),
        },
        WpCase {
            key: "simple-fold",
            file: "simple-fold.toml",
            title: "Simple fold",
            mesh_key: "pattern.elements_per_facet",
            per_facet: true,
            duration: 0.04,
            reference: reference([8, 4], 0.025e-3),
            base: modified(base([4, 4], 0.1e-3)),
            meshes: vec![[2, 2], [4, 2], [4, 4], [8, 4]],
            dts: vec![1.6e-3, 0.8e-3, 0.4e-3, 0.2e-3, 0.1e-3, 0.05e-3],
            rhos: vec![0.0, 0.5, 0.8, 0.95],
            accuracies: ACCURACIES.to_vec(),
        },
        WpCase {
            key: "miura-2x2",
            file: "miura-2x2.toml",
            title: "Miura-ori 2×2 cells",
            mesh_key: "pattern.elements_per_facet",
            per_facet: true,
            duration: 0.01,
            reference: reference([4, 4], 0.025e-3),
            base: modified(base([2, 2], 0.1e-3)),
            meshes: vec![[1, 1], [2, 2], [3, 3], [4, 4]],
            dts: vec![1.6e-3, 0.8e-3, 0.4e-3, 0.2e-3, 0.1e-3, 0.05e-3],
            rhos: vec![0.0, 0.5, 0.8, 0.95],
            accuracies: ACCURACIES.to_vec(),
        },
    ]
}

struct Point {
    family: &'static str,
    setting: Setting,
    param: String,
    err_max: f64,
    err_rms: f64,
    wall: f64,
    run: Run,
}

struct CaseResult {
    title: &'static str,
    per_facet: bool,
    reference: Setting,
    ref_run: Run,
    base: Setting,
    duration: f64,
    points: Vec<Point>,
    files: Vec<String>,
}

fn run_case(runner: &mut Runner, c: &WpCase) -> Result<CaseResult, String> {
    let (base_scene, _) = runner::base_scene(c.file)?;
    let probe = data::position_probe(&base_scene).ok_or_else(|| format!("{}: no position probe", c.key))?;
    let axis = data::vertical_axis(&base_scene);
    eprintln!("work-precision {}: reference {}", c.key, c.reference.label(c.per_facet));
    let ref_run =
        runner.run(&format!("wp-{}-reference", c.key), &c.reference.apply(&base_scene, c.mesh_key, c.duration))?;
    let (rt, ry) = ref_run.vertical(&probe, axis)?;
    let mut plan: Vec<(&'static str, Setting, String)> = Vec::new();
    for &m in &c.meshes {
        plan.push(("mesh", Setting { mesh: m, ..c.base.clone() }, format!("{}×{}", m[0], m[1])));
    }
    for &dt in &c.dts {
        plan.push(("time step", Setting { dt, ..c.base.clone() }, format!("h={} ms", dt * 1e3)));
    }
    for &a in &c.accuracies {
        plan.push(("adaptive", Setting { accuracy: Some(a), ..c.base.clone() }, format!("accuracy={a}")));
    }
    plan.push(("integrator", Setting { integrator: Integrator::Newmark, ..c.base.clone() }, "Newmark".into()));
    for &r in &c.rhos {
        plan.push(("integrator", Setting { integrator: Integrator::Alpha(r), ..c.base.clone() }, format!("ρ∞={r}")));
    }
    for (a, name) in [(0.0, "energy-conserving".to_string()), (0.05, "energy-decaying α=0.05".to_string())] {
        plan.push(("integrator", Setting { integrator: Integrator::MeanValue(a), ..c.base.clone() }, name));
    }
    for n in ["full", "modified"] {
        plan.push(("Newton", Setting { newton: n, ..c.base.clone() }, n.to_string()));
    }
    for g in [3, 4, 5] {
        plan.push(("quadrature", Setting { gauss: g, ..c.base.clone() }, format!("{g}×{g}")));
    }
    let mut points = Vec::new();
    let total = plan.len();
    for (i, (family, s, param)) in plan.into_iter().enumerate() {
        eprint!("  [{}/{}] {family} {param}:", i + 1, total);
        match runner
            .run(&format!("wp-{}-{}", c.key, s.label(c.per_facet)), &s.apply(&base_scene, c.mesh_key, c.duration))
        {
            Ok(run) => {
                let (t, y) = run.vertical(&probe, axis)?;
                let d = compare(&t, &y, &rt, &ry);
                points.push(Point {
                    family,
                    setting: s,
                    param,
                    err_max: d.max_pct(),
                    err_rms: d.rms_pct(),
                    wall: run.wall_time(),
                    run,
                });
            }
            Err(e) => eprintln!("  skipped: {e}"),
        }
    }
    // Figure: one curve per family.
    let mut series = Vec::new();
    for fam in ["mesh", "time step", "adaptive", "integrator", "Newton", "quadrature"] {
        let pts: Vec<(f64, f64)> =
            points.iter().filter(|p| p.family == fam).map(|p| (p.wall, p.err_max.max(1e-6))).collect();
        if !pts.is_empty() {
            series.push(Series::marked(fam, pts));
        }
    }
    let fig = runner::root().join("validation").join("figures").join(format!("work-precision-{}", c.key));
    let title = format!("{}: work-precision (reference {})", c.title, c.reference.label(c.per_facet));
    let files = plot::chart(
        &fig,
        &Chart {
            title: &format!("{}: error vs wall time", c.title),
            x_label: "wall time of the run (s)",
            y_label: "max |Δ tip| to reference (% of range)",
            log_x: true,
            log_y: true,
            guides: vec![(1.0, "1 %".into()), (0.1, "0.1 %".into())],
        },
        &series,
    )
    .unwrap_or_else(|e| {
        eprintln!("warning: {title}: {e}");
        Vec::new()
    });
    Ok(CaseResult {
        title: c.title,
        per_facet: c.per_facet,
        reference: c.reference.clone(),
        ref_run,
        base: c.base.clone(),
        duration: c.duration,
        points,
        files,
    })
}

/// The cheapest adaptive run reaching `target` (% of range) against the cheapest constant-step run
/// of the same setting (the time-step curve) reaching it, measured in the same run.
fn adaptive_against_constant(adaptive: &[&Point], constant: &[&Point], target: f64) -> String {
    fn best<'a>(pts: &[&'a Point], target: f64) -> Option<&'a Point> {
        numerics::cheapest(pts, |p| p.wall, |p| p.err_max, target).copied()
    }
    match (best(adaptive, target), best(constant, target)) {
        (Some(a), Some(c)) => format!(
            "at {} the adaptive step ({}: {} steps, {} error) takes {} against {} for the best constant step \
             ({}: {} error), {:.2}× {}; ",
            fmt_pct(target),
            a.param,
            a.run.summary.accepted_steps,
            fmt_pct(a.err_max),
            fmt_s(a.wall),
            fmt_s(c.wall),
            c.param,
            fmt_pct(c.err_max),
            c.wall / a.wall,
            if a.wall < c.wall { "faster" } else { "**slower**" }
        ),
        (None, _) => format!("no adaptive run reaches {}; ", fmt_pct(target)),
        (Some(a), None) => {
            format!("the adaptive step reaches {} ({}), no constant step of the curve does; ", fmt_pct(target), a.param)
        }
    }
}

fn splice(doc: &str, section: &str) -> String {
    splice_block(doc, section, BEGIN, END)
}

/// `doc` with the block between `begin` and `end` replaced by `section` (appended if absent).
pub fn splice_block(doc: &str, section: &str, begin: &str, end: &str) -> String {
    let block = format!("{begin}\n{section}{end}\n");
    match (doc.find(begin), doc.find(end)) {
        (Some(a), Some(b)) if b > a => {
            format!("{}{}{}", &doc[..a], block, doc[b + end.len()..].trim_start_matches('\n'))
        }
        _ => format!("{}\n{}", doc.trim_end_matches('\n').to_string() + "\n", block),
    }
}

pub fn main(opts: Options) -> Result<bool, String> {
    if opts.sizes {
        return crate::sizes::main(opts.quick);
    }
    let start = Instant::now();
    let bin = runner::build_cli()?;
    let work = runner::target_dir().join("xtask-work").join(if opts.quick { "wp-quick" } else { "work-precision" });
    let mut runner = Runner::new(bin, work)?;
    let mut results = Vec::new();
    for c in wp_cases(opts.quick) {
        match run_case(&mut runner, &c) {
            Ok(r) => results.push(r),
            Err(e) => eprintln!("error: work-precision {}: {e}", c.key),
        }
        eprintln!("  … {:.0} s elapsed", start.elapsed().as_secs_f64());
    }

    let mut md = Md::default();
    md.h2("Work-precision (`cargo xtask work-precision`)");
    md.line(&format!(
        "Generated — do not edit; rerun `cargo xtask work-precision`{}. Commit `{}`, {}, machine: {}. \
         Every point is one `origami run` of a scene from `validation/scenes/` with one setting changed from a \
         base setting; the error is the max-norm difference of the probe's vertical-displacement history to a \
         reference run (finest mesh, smallest step, Gauss 5×5, Newton tolerance 1e-12), in % of the reference \
         history's range, on each run's own output times. Wall time is the CLI's total for the run \
         (summary.json), including setup and output; `CPU (child)` is the child's user + system time from \
         `/usr/bin/time -v`, a cross-check when the machine was shared with other jobs.",
        if opts.quick { " (this is the --quick version: tiny spans, not for decisions)" } else { "" },
        runner::commit(),
        runner::today(),
        runner::machine()
    ));
    md.blank();
    let mut recs = Vec::new();
    for r in &results {
        md.h3(&format!("{} — first {} s", r.title, r.duration));
        md.line(&format!(
            "Reference: {} ({} free DOF, {} wall). Base setting (the point every curve passes through): {}.",
            r.reference.label(r.per_facet),
            r.ref_run.summary.dof_free,
            fmt_s(r.ref_run.wall_time()),
            r.base.label(r.per_facet)
        ));
        md.blank();
        for f in r.files.iter().filter(|f| f.ends_with(".png")) {
            let name = std::path::Path::new(f).file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
            md.line(&format!("![{name}](../validation/figures/{name})"));
            md.blank();
        }
        let rows: Vec<Vec<String>> = r
            .points
            .iter()
            .map(|p| {
                let s = &p.run.summary;
                vec![
                    p.family.to_string(),
                    p.param.clone(),
                    s.dof_free.to_string(),
                    format!("{} ({})", s.accepted_steps, s.rejected_steps),
                    s.newton_iterations.to_string(),
                    s.factorizations.to_string(),
                    fmt_s(p.wall),
                    p.run.cpu_s.map_or("n/a".into(), fmt_s),
                    fmt_pct(p.err_max),
                    fmt_pct(p.err_rms),
                ]
            })
            .collect();
        md.table(
            &[
                "curve",
                "setting",
                "free DOF",
                "steps (rejected)",
                "Newton its",
                "factorizations",
                "wall",
                "CPU (child)",
                "max error",
                "RMS error",
            ],
            &rows,
        );
        let mut line = String::from("**Cheapest settings** (smallest wall time among the runs above): ");
        for target in [1.0, 0.1] {
            match numerics::cheapest(&r.points, |p| p.wall, |p| p.err_max, target) {
                Some(p) => {
                    line += &format!(
                        "for {} — {} ({} error, {}); ",
                        fmt_pct(target),
                        p.setting.label(r.per_facet),
                        fmt_pct(p.err_max),
                        fmt_s(p.wall)
                    );
                    recs.push((r.title, target, p.setting.label(r.per_facet), p.err_max, p.wall));
                }
                None => line += &format!("for {} — none of these runs reaches it; ", fmt_pct(target)),
            }
        }
        // Per-family observations.
        let fam = |f: &str| r.points.iter().filter(|p| p.family == f).collect::<Vec<_>>();
        line += &adaptive_against_constant(&fam("adaptive"), &fam("time step"), 1.0);
        let full = fam("Newton").into_iter().find(|p| p.setting.newton == "full");
        let modi = fam("Newton").into_iter().find(|p| p.setting.newton == "modified");
        if let (Some(a), Some(b)) = (full, modi) {
            line += &format!(
                "modified Newton takes {} against {} for full Newton ({:.2}×) with errors {} vs {}; ",
                fmt_s(b.wall),
                fmt_s(a.wall),
                a.wall / b.wall,
                fmt_pct(b.err_max),
                fmt_pct(a.err_max)
            );
        }
        let q = fam("quadrature");
        if q.len() == 3 {
            line += &format!(
                "Gauss 3×3/4×4/5×5: errors {} / {} / {}, wall {} / {} / {}.",
                fmt_pct(q[0].err_max),
                fmt_pct(q[1].err_max),
                fmt_pct(q[2].err_max),
                fmt_s(q[0].wall),
                fmt_s(q[1].wall),
                fmt_s(q[2].wall)
            );
        }
        md.line(&line);
        md.blank();
    }

    md.h3("Recommended settings (from the data above)");
    if recs.is_empty() {
        md.line("No case produced results.");
    } else {
        md.table(
            &["case", "target", "cheapest setting measured", "its error", "wall"],
            &recs
                .iter()
                .map(|r| vec![r.0.to_string(), fmt_pct(r.1), r.2.clone(), fmt_pct(r.3), fmt_s(r.4)])
                .collect::<Vec<_>>(),
        );
        md.line(
            "These are the cheapest *measured* points, one setting changed at a time from the base; a combination \
             not run here (e.g. a coarser mesh with a larger step) may be cheaper still. A 1 % answer is \
             what a template should default to.",
        );
    }
    md.blank();
    md.line(&format!(
        "_{} runs, {:.0} s of simulation wall time, {:.0} s in all._",
        runner.total_runs,
        runner.total_wall,
        start.elapsed().as_secs_f64()
    ));
    md.blank();
    let path = runner::root().join("docs").join("performance.md");
    let doc = std::fs::read_to_string(&path).unwrap_or_else(|_| "# Performance\n".into());
    std::fs::write(&path, splice(&doc, md.text())).map_err(|e| e.to_string())?;
    println!("wrote {} ({:.0} s)", path.display(), start.elapsed().as_secs_f64());
    if let Err(e) = crate::sizes::write(&mut runner, opts.quick) {
        eprintln!("error: size study: {e}");
    }
    Ok(!results.is_empty())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splice_replaces_only_the_generated_block() {
        let doc = "# Performance\n\n## Element\n\ntext\n";
        let a = splice(doc, "one\n");
        assert!(a.starts_with(doc) && a.contains("one\n") && a.ends_with(&format!("{END}\n")));
        let b = splice(&a, "two\n");
        assert!(b.starts_with(doc) && b.contains("two\n") && !b.contains("one\n"));
        assert_eq!(b.matches(BEGIN).count(), 1);
        let c = splice(&format!("{b}\n## Later\n"), "three\n");
        assert!(c.contains("## Later") && c.contains("three"));
    }
}
