//! `origami` — run, check and create ancf-origami scenes.
//!
//! ```text
//! origami run SCENE.toml [--out DIR] [--quiet]   integrate a scene, stream results into DIR
//! origami check SCENE.toml                       parse and build a scene, print its size and effects
//! origami new KIND                               print a documented template scene
//!                                                (plate | simple-fold | miura-ori | pendulum)
//! origami new fold FILE.fold                     print a documented scene for a FOLD file
//! ```
//!
//! Exit codes: 0 success, 2 invalid input (usage, unreadable or invalid scene: the message names
//! the key and line), 1 a run that failed (the message gives the time, residual and worst DOF;
//! everything up to the last good step stays on disk).

/// `eprint!` that ignores a closed stderr instead of panicking.
macro_rules! err_text {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = write!(std::io::stderr(), $($t)*);
    }};
}
/// `eprintln!` that ignores a closed stderr instead of panicking.
macro_rules! err_line {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($t)*);
    }};
}

mod output;
mod run;
mod templates;

use std::path::PathBuf;
use std::process::ExitCode;

/// An error at the CLI edge, with its exit code.
#[derive(Debug)]
pub enum CliError {
    /// Bad usage or invalid scene: exit 2.
    Input(String),
    /// A run that failed: exit 1.
    Run(String),
}

const USAGE: &str = "\
usage:
  origami run SCENE.toml [--out DIR] [--quiet]
      integrate the scene; writes DIR/probes.csv, energy.csv, summary.json and
      (unless [output] vtk = false) frames/frame_NNNNN.vtu with series.pvd.
      DIR defaults to out/<scene name>.
  origami check SCENE.toml
      parse and build the scene without running it; prints DOF counts and effects.
  origami new KIND
      print a documented template scene; KIND is one of: plate, simple-fold, miura-ori, pendulum.
  origami new fold FILE.fold
      print a documented scene for a FOLD crease pattern (its sizes, sets, an element size).
  origami help | --help | --version

exit codes: 0 success, 2 invalid input, 1 failed run";

fn parse_run(args: &[String]) -> Result<run::RunArgs, CliError> {
    let mut scene = None;
    let mut out = None;
    let mut quiet = false;
    let mut i = 0;
    while i < args.len() {
        let a = &args[i];
        match a.as_str() {
            "--quiet" | "-q" => quiet = true,
            "--out" | "-o" => {
                i += 1;
                let dir = args.get(i).ok_or_else(|| CliError::Input("`--out` needs a folder".into()))?;
                out = Some(PathBuf::from(dir));
            }
            s if s.starts_with("--out=") => out = Some(PathBuf::from(&s["--out=".len()..])),
            s if s.starts_with('-') && s.len() > 1 => {
                return Err(CliError::Input(format!("unknown option `{s}` for `run`\n{USAGE}")))
            }
            s => {
                if scene.is_some() {
                    return Err(CliError::Input(format!("unexpected argument `{s}`: give one scene file")));
                }
                scene = Some(PathBuf::from(s));
            }
        }
        i += 1;
    }
    let scene = scene.ok_or_else(|| CliError::Input(format!("`run` needs a scene file\n{USAGE}")))?;
    let out = out.unwrap_or_else(|| {
        let stem = scene.file_stem().map_or("scene".into(), |s| s.to_string_lossy().to_string());
        PathBuf::from("out").join(stem)
    });
    Ok(run::RunArgs { scene, out, quiet })
}

fn check(args: &[String]) -> Result<String, CliError> {
    let [path] = args else {
        return Err(CliError::Input(format!("`check` needs exactly one scene file\n{USAGE}")));
    };
    let path = PathBuf::from(path);
    let built = run::load_scene(&path)?;
    let s = &built.system;
    let mut text = format!("{}: ok\n", path.display());
    if !built.title.is_empty() {
        text += &format!("title: {}\n", built.title);
    }
    if let Some(fold) = &built.fold {
        text += &fold.report();
    }
    text += &format!(
        "DOF: {} total, {} free; {} plate elements, {} crease TSDAs, {} connectors\n",
        s.dof_total(),
        s.dof_free(),
        s.model().elements().len(),
        built.crease_connectors.len(),
        s.model().connectors().len()
    );
    text += &format!(
        "effects on: {}\n",
        if built.effects.is_empty() { "none".to_string() } else { built.effects.join(", ") }
    );
    text += &format!("assembled: {}\n", s.effects().join("; "));
    let i = built.settings.integrator;
    text += &match i.kind {
        origami_scene::IntegratorKind::GeneralizedAlpha { rho_inf } => format!(
            "integrator: generalized-alpha (rho_inf {rho_inf}), step {} s, duration {} s\n",
            i.time_step, i.duration
        ),
        origami_scene::IntegratorKind::Newmark { beta, gamma, energy_conserving, energy_dissipation } => format!(
            "integrator: newmark (beta {beta}, gamma {gamma}{}), step {} s, duration {} s\n",
            match (energy_conserving, energy_dissipation > 0.0) {
                (true, false) => ", energy-conserving mean-value form".to_string(),
                (true, true) => format!(", energy-decaying mean-value form, dissipation {energy_dissipation}"),
                _ => String::new(),
            },
            i.time_step,
            i.duration
        ),
        origami_scene::IntegratorKind::Static { load_steps } => {
            format!("integrator: static, {load_steps} load steps (gravity and loads scaled by the load factor)\n")
        }
    };
    for p in &built.probes {
        text += &format!("probe `{}`: {:?} of {} nodes\n", p.name, p.kind, p.nodes.len());
    }
    for n in &built.notes {
        text += &format!("note: {n}\n");
    }
    Ok(text.trim_end().to_string())
}

fn new(args: &[String]) -> Result<String, CliError> {
    if let [kind, file] = args {
        if kind == "fold" {
            let skeleton = include_str!("../templates/fold.toml");
            return origami_scene::fold_template(skeleton, std::path::Path::new(file))
                .map(|s| s.trim_end().to_string())
                .map_err(|e| CliError::Input(format!("`new fold {file}`: {e}")));
        }
    }
    let [kind] = args else {
        return Err(CliError::Input(format!("`new` needs a kind: {}", templates::KINDS.join(", "))));
    };
    templates::template(kind).map(|s| s.trim_end().to_string()).ok_or_else(|| {
        CliError::Input(format!("unknown template `{kind}`; available: {}", templates::KINDS.join(", ")))
    })
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("run") => parse_run(&args[1..]).and_then(|a| run::run(&a)),
        Some("check") => check(&args[1..]),
        Some("new") => new(&args[1..]),
        Some("help" | "--help" | "-h") => Ok(USAGE.to_string()),
        Some("--version" | "-V") => Ok(format!("origami {}", env!("CARGO_PKG_VERSION"))),
        Some(other) => Err(CliError::Input(format!("unknown command `{other}`\n{USAGE}"))),
        None => Err(CliError::Input(USAGE.to_string())),
    };
    match result {
        Ok(text) => {
            {
                use std::io::Write;
                let _ = writeln!(std::io::stdout(), "{text}");
            }
            ExitCode::SUCCESS
        }
        Err(CliError::Input(msg)) => {
            err_line!("error: {msg}");
            ExitCode::from(2)
        }
        Err(CliError::Run(msg)) => {
            err_line!("{msg}");
            ExitCode::from(1)
        }
    }
}
