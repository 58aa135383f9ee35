//! `cargo xtask speed [--baseline REV] [--quick]`: wall time of the paper scenes as a user runs
//! them (`origami run`, whole process, outputs included), and — with `--baseline` — the same
//! scenes run by an older commit built into `target/baseline/` in the same run, so every
//! speed-up is a ratio measured side by side on one machine. Also the agreement of the two
//! histories (largest difference over the range of the baseline's history). Writes
//! `docs/speed.md`. `XTASK_SPEED_BIN=PATH` times that binary instead of building the working tree.

use crate::data;
use crate::runner::{self, Run, Runner};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::Command;

/// Options of `cargo xtask speed`.
pub struct Options {
    /// Commit (or any revision) to build and time beside the working tree.
    pub baseline: Option<String>,
    /// Shorten every scene to 0.05 s.
    pub quick: bool,
    /// An already built `origami` binary of the baseline revision (skips its build).
    pub baseline_bin: Option<PathBuf>,
}

/// A longer step than the scene's, to show what accuracy costs in time: this tree runs the scene
/// with `integrator.time_step` set to it, the baseline the scene as it is.
type StepOverride = Option<&'static str>;

/// The scenes timed: file, position probe, what it is, and a step override.
const CASES: [(&str, &str, &str, StepOverride); 5] = [
    ("simple-fold.toml", "marker", "README main job: simple fold, 4×4 per facet, 0.5 s", None),
    ("simple-fold.toml", "marker", "README main job at 0.25 ms (baseline at the scene's 0.1 ms)", Some("0.25 ms")),
    ("miura-2x2.toml", "payload", "Miura-ori paper scene, 2×2 cells, 3×3 per facet, 0.5 s", None),
    ("miura-2x2.toml", "payload", "Miura-ori paper scene at 0.25 ms (baseline at the scene's 0.1 ms)", Some("0.25 ms")),
    ("soft-pendulum.toml", "tip", "soft plate pendulum (seed §4.1)", None),
];

/// Builds `rev` from a detached worktree under `target/baseline/`; the binary's path.
fn build_baseline(rev: &str) -> Result<PathBuf, String> {
    let base = runner::target_dir().join("baseline");
    let tree = base.join(rev.replace('/', "_"));
    if !tree.join("Cargo.toml").exists() {
        std::fs::create_dir_all(&base).map_err(|e| format!("cannot create {}: {e}", base.display()))?;
        eprintln!("$ git worktree add --detach {} {rev}", tree.display());
        let ok = Command::new("git")
            .args(["worktree", "add", "--detach"])
            .arg(&tree)
            .arg(rev)
            .current_dir(runner::root())
            .status()
            .map(|s| s.success())
            .unwrap_or(false);
        if !ok {
            return Err(format!("cannot check out {rev} into {}", tree.display()));
        }
    }
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let target = base.join("target");
    eprintln!("$ cargo build --release -p origami-cli  (baseline {rev}, target {})", target.display());
    let ok = Command::new(cargo)
        .args(["build", "--release", "-p", "origami-cli"])
        .env("CARGO_TARGET_DIR", &target)
        .current_dir(&tree)
        .status()
        .map(|s| s.success())
        .unwrap_or(false);
    let bin = target.join("release").join("origami");
    if !ok || !bin.exists() {
        return Err(format!("building the baseline {rev} failed"));
    }
    Ok(bin)
}

/// Largest |a(t) − b(t)| over the common times, `b` interpolated linearly, divided by the range
/// of `b`.
pub fn relative_difference(a: &(Vec<f64>, Vec<f64>), b: &(Vec<f64>, Vec<f64>)) -> f64 {
    let (tb, yb) = b;
    let range = yb.iter().cloned().fold(f64::NEG_INFINITY, f64::max) - yb.iter().cloned().fold(f64::INFINITY, f64::min);
    let mut worst = 0.0f64;
    for (&t, &y) in a.0.iter().zip(&a.1) {
        let k = tb.partition_point(|&x| x < t);
        let yi = if k == 0 {
            if (tb[0] - t).abs() > 1e-12 {
                continue;
            }
            yb[0]
        } else if k == tb.len() {
            continue;
        } else {
            let (t0, t1) = (tb[k - 1], tb[k]);
            let w = if t1 > t0 { (t - t0) / (t1 - t0) } else { 1.0 };
            yb[k - 1] + w * (yb[k] - yb[k - 1])
        };
        worst = worst.max((y - yi).abs());
    }
    if range > 0.0 {
        worst / range
    } else {
        worst
    }
}

fn scene(file: &str, quick: bool) -> Result<toml::Table, String> {
    let (mut table, _) = runner::base_scene(file)?;
    if quick {
        data::set_key(&mut table, "integrator.duration", toml::Value::String("0.05 s".into()));
    }
    Ok(table)
}

fn history(run: &Run, scene: &toml::Table, probe: &str) -> Result<(Vec<f64>, Vec<f64>), String> {
    run.vertical(probe, data::vertical_axis(scene))
}

/// Runs the study; `Ok(false)` never happens (there are no pass/fail criteria: the numbers are
/// the report).
pub fn main(opts: Options) -> Result<bool, String> {
    // `XTASK_SPEED_BIN` times a copy of the working tree's binary instead of building it (so
    // that a build running beside the study cannot swap the binary between two cases).
    let bin = match std::env::var_os("XTASK_SPEED_BIN") {
        Some(path) => PathBuf::from(path),
        None => runner::build_cli()?,
    };
    let work = runner::target_dir().join("xtask-speed");
    let mut current = Runner::new(bin, work.join("current"))?;
    let mut baseline = match &opts.baseline {
        Some(rev) => {
            let bin = match &opts.baseline_bin {
                Some(bin) => bin.clone(),
                None => build_baseline(rev)?,
            };
            Some((rev.clone(), Runner::new(bin, work.join("baseline"))?))
        }
        None => None,
    };
    let mut md = String::new();
    let _ = writeln!(md, "# Speed of the paper scenes, `origami run` as a user runs it\n");
    let _ = writeln!(
        md,
        "Generated by `cargo xtask speed{}{}` on {} ({}), commit {}. Wall time of the whole process \
         (outputs included), one run each, both codes in the same run.\n",
        opts.baseline.as_ref().map(|b| format!(" --baseline {b}")).unwrap_or_default(),
        if opts.quick { " --quick" } else { "" },
        runner::today(),
        runner::machine(),
        runner::commit(),
    );
    let _ = writeln!(
        md,
        "| scene | DOF | steps | Newton its | factorizations | wall (s) | baseline wall (s) | speed-up | history difference (of range) |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|");
    for (file, probe, what, step) in CASES {
        let table = scene(file, opts.quick)?;
        let mut own = table.clone();
        if let Some(step) = step {
            data::set_key(&mut own, "integrator.time_step", toml::Value::String(step.into()));
        }
        let now = current.run(file, &own)?;
        let (base_wall, ratio, diff) = match baseline.as_mut() {
            Some((_, b)) => {
                let old = b.run(file, &table)?;
                let d = relative_difference(&history(&now, &table, probe)?, &history(&old, &table, probe)?);
                (format!("{:.2}", old.wall), format!("{:.1}×", old.wall / now.wall), format!("{:.2e}", d))
            }
            None => ("–".into(), "–".into(), "–".into()),
        };
        let s = &now.summary;
        let _ = writeln!(
            md,
            "| {what} | {} | {} | {} | {} | {:.2} | {base_wall} | {ratio} | {diff} |",
            s.dof_free, s.accepted_steps, s.newton_iterations, s.factorizations, now.wall
        );
    }
    if let Some((rev, _)) = &baseline {
        let _ = writeln!(
            md,
            "\nBaseline: `{rev}` built by `cargo xtask speed --baseline {rev}` into `target/baseline/` (or given by `--baseline-bin`). The \
             history difference is the largest difference of the position probe's vertical history, the \
             baseline interpolated to this run's times, over the range of the baseline's history."
        );
    }
    let path = runner::root().join("docs").join("speed.md");
    std::fs::write(&path, &md).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    eprintln!("wrote {}", path.display());
    print!("{md}");
    Ok(true)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn difference_interpolates_and_scales_by_range() {
        let b = (vec![0.0, 1.0, 2.0], vec![0.0, 2.0, 4.0]);
        let a = (vec![0.0, 0.5, 1.5, 2.0], vec![0.0, 1.1, 3.0, 4.0]);
        // At t = 0.5 the baseline is 1.0: difference 0.1 over a range of 4.
        assert!((relative_difference(&a, &b) - 0.1 / 4.0).abs() < 1e-12);
        assert_eq!(relative_difference(&b, &b), 0.0);
    }
}
