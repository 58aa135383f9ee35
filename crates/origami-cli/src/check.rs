//! `origami check`: parse and build a scene, report its size, effects and settings.

use crate::CliError;
use origami_scene::{BuiltScene, IntegratorKind, IntegratorSettings};
use std::fmt::Write as _;
use std::path::Path;

/// The report of `origami check SCENE` (with `--set` overrides).
pub fn check(path: &Path, set: &[(String, String)]) -> Result<String, CliError> {
    let built = origami_run::load_scene(path, set)?;
    let mut text = format!("{}: ok\n", path.display());
    if !built.title.is_empty() {
        let _ = writeln!(text, "title: {}", built.title);
    }
    if let Some(fold) = &built.fold {
        text += &fold.report();
    }
    sizes(&mut text, &built);
    text += &integrator_line(&built.settings.integrator);
    for p in &built.probes {
        let _ = writeln!(text, "probe `{}`: {:?} of {} nodes", p.name, p.kind, p.nodes.len());
    }
    for n in &built.notes {
        let _ = writeln!(text, "note: {n}");
    }
    for w in &built.warnings {
        let _ = writeln!(text, "warning: {w}");
    }
    Ok(text.trim_end().to_string())
}

fn sizes(text: &mut String, built: &BuiltScene) {
    let s = &built.system;
    let _ = writeln!(
        text,
        "DOF: {} total, {} free; {} plate elements, {} crease TSDAs, {} connectors",
        s.dof_total(),
        s.dof_free(),
        s.model().elements().len(),
        built.crease_connectors.len(),
        s.model().connectors().len()
    );
    let effects = if built.effects.is_empty() { "none".to_string() } else { built.effects.join(", ") };
    let _ = writeln!(text, "effects on: {effects}");
    let _ = writeln!(text, "assembled: {}", s.effects().join("; "));
}

fn integrator_line(i: &IntegratorSettings) -> String {
    match i.kind {
        IntegratorKind::GeneralizedAlpha { rho_inf } => format!(
            "integrator: generalized-alpha (rho_inf {rho_inf}), step {} s, duration {} s\n",
            i.time_step, i.duration
        ),
        IntegratorKind::Newmark { beta, gamma, energy_conserving, energy_dissipation } => format!(
            "integrator: newmark (beta {beta}, gamma {gamma}{}), step {} s, duration {} s\n",
            match (energy_conserving, energy_dissipation > 0.0) {
                (true, false) => ", energy-conserving mean-value form".to_string(),
                (true, true) => format!(", energy-decaying mean-value form, dissipation {energy_dissipation}"),
                _ => String::new(),
            },
            i.time_step,
            i.duration
        ),
        IntegratorKind::Static { load_steps } => {
            format!("integrator: static, {load_steps} load steps (gravity and loads scaled by the load factor)\n")
        }
    }
}
