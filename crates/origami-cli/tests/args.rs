//! The command line itself: help, suggestions, version, exit codes, `--set`, scene error reports,
//! and a clean stop on SIGINT / SIGTERM with an `interrupted` summary (exit 130).

mod common;

use common::{origami, read_csv, run_summary, simple_fold, stderr, stdout, summary, temp_dir};
use origami_run::RunStatus;

#[test]
fn every_command_has_its_help_and_the_version_is_printed() {
    let o = origami(&["--help"]);
    assert!(o.status.success(), "{}", stderr(&o));
    for word in ["run", "check", "new", "Exit codes", "origami run SCENE.toml"] {
        assert!(stdout(&o).contains(word), "`{word}` in {}", stdout(&o));
    }
    let o = origami(&["run", "--help"]);
    assert!(o.status.success());
    for word in ["--out", "--quiet", "--set", "KEY=VALUE", "SIGTERM"] {
        assert!(stdout(&o).contains(word), "`{word}` in run --help: {}", stdout(&o));
    }
    assert!(!stdout(&origami(&["check", "--help"])).contains("--quiet"), "check has its own help");
    assert!(stdout(&origami(&["help", "new"])).contains("miura-ori"));
    let o = origami(&["--version"]);
    assert!(o.status.success());
    assert_eq!(stdout(&o).trim(), format!("origami {}", env!("CARGO_PKG_VERSION")));
}

#[test]
fn a_mistyped_command_or_option_gets_a_suggestion_and_exit_2() {
    let o = origami(&["rn", "scene.toml"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("unrecognized subcommand 'rn'") && stderr(&o).contains("'run'"), "{}", stderr(&o));
    let o = origami(&["run", "scene.toml", "--qiet"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--quiet"), "{}", stderr(&o));
    let o = origami(&["run", "scene.toml", "--set", "no-equals-sign"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("not KEY=VALUE"), "{}", stderr(&o));
    assert_eq!(origami(&[]).status.code(), Some(2), "no command");
}

#[test]
fn set_overrides_a_scene_key_validated_like_the_file() {
    let dir = temp_dir("args", "set");
    let path = dir.join("scene.toml");
    std::fs::write(&path, simple_fold("[1, 1]", "1 ms", "4 ms", "")).unwrap();
    let out = dir.join("out");
    let run = |sets: &[&str]| {
        let mut args = vec!["run", path.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"];
        sets.iter().for_each(|s| args.extend(["--set", s]));
        origami(&args)
    };
    // An existing key (units parsed as in the file) and a new one (under its table's header).
    let o = run(&["integrator.time_step=0.5 ms", "integrator.max_step_halvings=3", "output.vtk=false"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = run_summary(&out);
    assert_eq!(s.accepted_steps, 8, "4 ms in 0.5 ms steps");
    let stepping = s.integrator.stepping.expect("a dynamic run");
    assert_eq!(stepping.time_step, 0.5e-3);
    assert_eq!(s.integrator.max_step_halvings, 3);
    assert_eq!(s.frames, 0, "vtk off");
    assert_eq!(read_csv(&out.join("probes.csv")).1.len(), 9);
    // A bad value: exit 2, the key named, the `--set` named, no run.
    std::fs::remove_dir_all(&out).unwrap();
    let o = run(&["sheet.thickness=7 kg"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let msg = stderr(&o);
    assert!(msg.contains("`sheet.thickness`") && msg.contains("--set sheet.thickness=7 kg"), "{msg}");
    assert!(
        msg.contains("  | --set sheet.thickness=7 kg\n  |                       ^^^^"),
        "the --set with a caret: {msg}"
    );
    assert!(!out.join("summary.json").exists());
    let o = run(&["sheet.thicknes=0.2 mm"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("`sheet.thicknes`"), "an unknown key stays unknown: {}", stderr(&o));
    let o = run(&["supports[4].kind=pinned"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    // `check` takes them too.
    let c = origami(&["check", path.to_str().unwrap(), "--set", "integrator.time_step=0.25 ms"]);
    assert!(c.status.success() && stdout(&c).contains("step 0.00025 s"), "{}", stdout(&c));
}

#[test]
fn a_scene_error_shows_its_line_once_with_a_caret() {
    let dir = temp_dir("args", "report");
    let path = dir.join("scene.toml");
    let scene = simple_fold("[1, 1]", "1 ms", "4 ms", "").replace("[pattern]", "[pattern");
    std::fs::write(&path, &scene).unwrap();
    let o = origami(&["check", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let msg = stderr(&o);
    let line = scene.lines().position(|l| l == "[pattern").unwrap() + 1;
    assert_eq!(msg.matches(&format!("line {line}")).count(), 1, "{msg}");
    assert!(msg.contains(&format!("{line} | [pattern\n")), "the offending text: {msg}");
    assert!(msg.lines().last().unwrap().trim_start().starts_with("| ") && msg.contains('^'), "{msg}");
}

/// Sends `signal` to a run of a long scene once rows are on disk; returns its output folder and
/// the finished process's output.
#[cfg(unix)]
fn interrupt_run(name: &str, signal: &str) -> (std::path::PathBuf, std::process::Output) {
    let dir = temp_dir("args", name);
    let path = dir.join("scene.toml");
    let out = dir.join("out");
    std::fs::write(&path, simple_fold("[2, 2]", "0.5 ms", "1000 s", "")).unwrap();
    let child = std::process::Command::new(common::BIN)
        .args(["run", path.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    while std::fs::read_to_string(out.join("probes.csv")).map_or(true, |t| t.lines().count() < 20) {
        assert!(started.elapsed().as_secs() < 120, "no rows after 120 s");
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let kill = std::process::Command::new("kill").args([signal, &child.id().to_string()]).status().unwrap();
    assert!(kill.success());
    (out, child.wait_with_output().unwrap())
}

/// Ctrl-C (SIGINT) and SIGTERM stop the run after the step in progress: exit 130, summary.json
/// says `interrupted` with the time reached, and every row up to that step is on disk.
#[cfg(unix)]
#[test]
fn sigint_and_sigterm_stop_cleanly_with_an_interrupted_summary() {
    for signal in ["-INT", "-TERM"] {
        let (out, o) = interrupt_run(&format!("signal{signal}"), signal);
        let msg = stderr(&o);
        assert_eq!(o.status.code(), Some(130), "{signal}: {msg}");
        assert!(msg.contains("interrupted at ") && msg.contains("all output up to the last step is kept"), "{msg}");
        let raw = summary(&out);
        assert_eq!(raw["status"], "interrupted");
        let s = run_summary(&out);
        assert_eq!(s.status, RunStatus::Interrupted);
        assert!(s.failure.is_none());
        let (_, rows) = read_csv(&out.join("probes.csv"));
        let (_, e) = read_csv(&out.join("energy.csv"));
        assert_eq!(rows.len(), s.accepted_steps + 1, "initial state + every accepted step");
        assert_eq!((e.len(), s.probe_rows), (rows.len(), rows.len()));
        let t_last = rows.last().unwrap()[0];
        assert!(t_last > 0.0 && t_last == s.final_time, "the time reached: {t_last} vs {}", s.final_time);
        // The last state is a frame too.
        let pvd = std::fs::read_to_string(out.join("series.pvd")).unwrap();
        assert_eq!(pvd.matches("<DataSet").count(), s.frames);
        assert!(pvd.contains(&format!("timestep=\"{t_last}\"")), "{pvd}");
    }
}
