//! `cargo xtask contact-cost`: what contact costs per step. The closed-flat fold of stress case 11
//! (`validation/stress/closed-flat.toml`, 4×4 elements per facet, 32 plates) through the release
//! CLI in one run, four ways: no contact; self-contact; ground contact with a plane 1 m below
//! (evaluated at every Gauss point, never touched); both. The table goes to stdout for
//! `docs/performance.md` ("Contact cost"); per evaluation as well as per step, since the runs
//! take different paths (without self-contact the fold passes through itself).

use crate::runner;
use origami_run::RunSummary;
use std::process::Command;

/// One variant: its label and its `[effects]`/`[world]` edits of the scene.
fn variant(base: &toml::Table, self_contact: bool, ground: bool) -> toml::Table {
    let mut t = base.clone();
    if let Some(toml::Value::Table(fx)) = t.get_mut("effects") {
        fx.insert("self_contact".into(), toml::Value::Boolean(self_contact));
        fx.insert("ground_contact".into(), toml::Value::Boolean(ground));
    }
    if ground {
        let plane: toml::Table = toml::from_str("point = [0, 0, -1.0]\nnormal = [0, 0, 1]").expect("a plane");
        let world = t.entry("world").or_insert_with(|| toml::Value::Table(toml::Table::new()));
        if let toml::Value::Table(w) = world {
            w.insert("ground".into(), toml::Value::Table(plane));
        }
    }
    t
}

pub fn main() -> Result<bool, String> {
    let bin = runner::build_cli()?;
    let work = runner::target_dir().join("contact-cost");
    let _ = std::fs::remove_dir_all(&work);
    std::fs::create_dir_all(&work).map_err(|e| format!("{}: {e}", work.display()))?;
    let path = runner::root().join("validation").join("stress").join("closed-flat.toml");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let base: toml::Table = toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    println!(
        "| contact | steps (rejected) | Newton iterations | evaluations | assembly per evaluation | wall per step |"
    );
    println!("|---|---|---|---|---|---|");
    let mut reference = None;
    for (label, sc, g) in [("off", false, false), ("self", true, false), ("ground", false, true), ("both", true, true)]
    {
        let dir = work.join(label);
        std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let scene = dir.join("scene.toml");
        let src = toml::to_string(&variant(&base, sc, g)).map_err(|e| e.to_string())?;
        std::fs::write(&scene, src).map_err(|e| format!("{}: {e}", scene.display()))?;
        let out = dir.join("out");
        let status = Command::new(&bin)
            .args(["run".as_ref(), scene.as_os_str(), "--out".as_ref(), out.as_os_str(), "--quiet".as_ref()])
            .status()
            .map_err(|e| format!("cannot run {}: {e}", bin.display()))?;
        let s = RunSummary::read(&out.join("summary.json")).map_err(|e| format!("{label}: {e}"))?;
        if !status.success() {
            return Err(format!("{label}: the run failed: {:?}", s.failure));
        }
        let per_eval = s.wall_time_s.assembly / s.evaluations.max(1) as f64;
        let per_step = s.wall_time_s.total / s.accepted_steps.max(1) as f64;
        let (e0, w0) = *reference.get_or_insert((per_eval, per_step));
        println!(
            "| {label} | {} ({}) | {} | {} | {:.3} ms ({:.1}×) | {:.2} ms ({:.1}×) |",
            s.accepted_steps,
            s.rejected_steps,
            s.newton_iterations,
            s.evaluations,
            1e3 * per_eval,
            per_eval / e0,
            1e3 * per_step,
            per_step / w0
        );
    }
    Ok(true)
}
