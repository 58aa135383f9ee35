//! End-to-end tests of the `origami` binary on small versions of the paper scenes: output files,
//! templates, invalid scenes (exit 2, key and line named) and a diverging run (exit 1, output kept).

mod common;

use common::{origami, read_csv as csv, run_scene_file, stderr, stdout, summary};
use std::path::{Path, PathBuf};
use std::process::Output;

fn temp_dir(name: &str) -> PathBuf {
    common::temp_dir("origami-cli-tests", name)
}

/// Write `scene` into `dir/scene.toml` and run it into `dir/out`.
fn run_scene(dir: &Path, scene: &str) -> (Output, PathBuf) {
    let out = dir.join("out");
    (run_scene_file(&dir.join("scene.toml"), scene, &out), out)
}

/// Attribute `name="…"` of the first tag containing it.
fn attr(xml: &str, name: &str) -> String {
    let key = format!("{name}=\"");
    let start = xml.find(&key).unwrap_or_else(|| panic!("attribute {name}")) + key.len();
    xml[start..].split('"').next().unwrap().to_string()
}

/// The whitespace-separated values of the `<DataArray … Name="name" …>` element.
fn data_array(xml: &str, name: &str) -> Vec<f64> {
    let key = format!("Name=\"{name}\"");
    let at = xml.find(&key).unwrap_or_else(|| panic!("DataArray {name}"));
    let body_start = at + xml[at..].find('>').unwrap() + 1;
    let body_end = body_start + xml[body_start..].find("</DataArray>").unwrap();
    xml[body_start..body_end].split_whitespace().map(|v| v.parse().unwrap()).collect()
}

/// Checks one `.vtu` frame; returns (points, cells).
fn check_vtu(path: &Path) -> (usize, usize) {
    let xml = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(xml.starts_with("<?xml"), "XML declaration");
    assert!(xml.contains("<VTKFile type=\"UnstructuredGrid\""));
    assert!(xml.trim_end().ends_with("</VTKFile>"), "complete file");
    let points: usize = attr(&xml, "NumberOfPoints").parse().unwrap();
    let cells: usize = attr(&xml, "NumberOfCells").parse().unwrap();
    assert_eq!(data_array(&xml, "Points").len(), 3 * points);
    assert_eq!(data_array(&xml, "displacement").len(), 3 * points);
    assert_eq!(data_array(&xml, "fold_angle").len(), points);
    let conn = data_array(&xml, "connectivity");
    assert_eq!(conn.len(), 4 * cells);
    assert!(conn.iter().all(|&n| n >= 0.0 && (n as usize) < points), "connectivity within the points");
    assert_eq!(data_array(&xml, "offsets").len(), cells);
    assert_eq!(*data_array(&xml, "offsets").last().unwrap(), (4 * cells) as f64);
    assert!(data_array(&xml, "types").iter().all(|&t| t == 9.0), "VTK_QUAD cells");
    for name in ["strain_energy_density", "membrane_energy", "bending_energy"] {
        let v = data_array(&xml, name);
        assert_eq!(v.len(), cells, "{name}");
        assert!(v.iter().all(|e| e.is_finite() && *e >= 0.0), "{name} finite, non-negative");
    }
    (points, cells)
}

/// Checks the series index and every frame it lists; returns the number of frames.
fn check_series(out: &Path, points: usize, cells: usize) -> usize {
    let pvd = std::fs::read_to_string(out.join("series.pvd")).expect("series.pvd");
    assert!(pvd.contains("<VTKFile type=\"Collection\"") && pvd.trim_end().ends_with("</VTKFile>"));
    let files: Vec<&str> = pvd.split("file=\"").skip(1).map(|s| s.split('"').next().unwrap()).collect();
    assert!(!files.is_empty());
    let mut last_t = f64::NEG_INFINITY;
    for part in pvd.split("timestep=\"").skip(1) {
        let t: f64 = part.split('"').next().unwrap().parse().unwrap();
        assert!(t > last_t, "increasing frame times");
        last_t = t;
    }
    for f in &files {
        assert_eq!(check_vtu(&out.join(f)), (points, cells), "{f}");
    }
    let on_disk = std::fs::read_dir(out.join("frames")).unwrap().count();
    assert_eq!(on_disk, files.len(), "every frame on disk is in the series");
    files.len()
}

fn simple_fold(elements: &str, step: &str, duration: &str, extra_integrator: &str) -> String {
    format!(
        r#"
title = "small simple fold"
[sheet]
youngs_modulus = "7.09 GPa"
poisson_ratio = 0.187
thickness = "0.127 mm"
density = "1384 kg/m^3"
[pattern]
kind = "simple-fold"
facet_length = "40 mm"
facet_width = "20 mm"
fold_angle = "60 deg"
elements_per_facet = {elements}
[creases]
stiffness_per_length = "0.188 N/rad"
damping_per_node = "2e-5 N*mm*s/rad"
[[supports]]
nodes = "top-edge"
kind = "clamped"
[[masses]]
nodes = "bottom-edge"
mass = "5.43 g"
[effects]
gravity = true
masses = true
crease_springs = true
crease_damping = true
[integrator]
kind = "generalized-alpha"
time_step = "{step}"
duration = "{duration}"
{extra_integrator}
[[probes]]
name = "marker"
nodes = "bottom-edge-mid"
[[probes]]
name = "crease"
kind = "fold-angle"
nodes = "crease"
[output]
frame_interval = "1 ms"
"#
    )
}

#[test]
fn simple_fold_run_writes_every_output() {
    let dir = temp_dir("simple_fold");
    let (o, out) = run_scene(&dir, &simple_fold("[2, 2]", "0.5 ms", "5 ms", ""));
    assert!(o.status.success(), "run failed: {}", stderr(&o));
    let line = stdout(&o);
    assert!(line.starts_with("completed: 0.005 s simulated in 10 steps (0 rejected)"), "{line}");
    assert!(line.contains("results in"), "{line}");

    let (header, rows) = csv(&out.join("probes.csv"));
    assert_eq!(header, ["time", "marker.x", "marker.y", "marker.z", "crease.fold_angle"]);
    assert_eq!(rows.len(), 11, "initial state + 10 steps");
    assert_eq!(rows[0][0], 0.0);
    assert!((rows[10][0] - 0.005).abs() < 1e-12);
    // Initial state: the marker at the bottom-edge midpoint of the stress-free fold, 60° crease.
    assert!((rows[0][4] - 60f64.to_radians()).abs() < 1e-9, "rest fold angle {}", rows[0][4]);
    assert!(rows[10][3] < rows[0][3], "the payload falls");

    let (eh, erows) = csv(&out.join("energy.csv"));
    assert_eq!(
        eh,
        ["time", "kinetic", "membrane", "bending", "crease", "gravity", "dissipated", "actuator_work", "total_balance"]
    );
    assert_eq!(erows.len(), 11);
    let last = &erows[10];
    assert!(last[1] > 0.0 && last[5] < 0.0, "kinetic energy from lost potential");
    assert!(last[6] >= 0.0, "dissipation is non-negative");
    let sum = last[1] + last[2] + last[3] + last[4] + last[5] + last[6] - last[7];
    assert!((sum - last[8]).abs() <= 1e-12 * last[5].abs().max(1e-30) + 1e-18);
    // Energy balance: the drift is small against the energy exchanged.
    assert!(last[8].abs() < 0.05 * last[5].abs(), "balance {} vs gravity {}", last[8], last[5]);

    let s = summary(&out);
    assert_eq!(s["status"], "completed");
    assert_eq!(s["title"], "small simple fold");
    assert_eq!(s["accepted_steps"], 10);
    assert_eq!(s["rejected_steps"], 0);
    assert!(s["newton_iterations"].as_u64().unwrap() >= 10);
    assert!(s["factorizations"].as_u64().unwrap() >= 1);
    assert_eq!(s["dof_total"], 144);
    assert_eq!(s["dof_free"], 117);
    assert!((s["final_time"].as_f64().unwrap() - 0.005).abs() < 1e-12);
    let effects: Vec<&str> = s["effects"].as_array().unwrap().iter().map(|e| e.as_str().unwrap()).collect();
    assert_eq!(effects, ["membrane", "bending", "gravity", "masses", "crease_springs", "crease_damping"]);
    assert!(s["notes"].as_array().unwrap().is_empty());
    assert!(s["condition_estimate"].as_f64().unwrap() > 1.0);
    for k in ["assembly", "factorization", "solve", "total"] {
        assert!(s["wall_time_s"][k].as_f64().unwrap() >= 0.0, "{k}");
    }
    assert!(s["failure"].is_null());

    // 2 × 2 plates per facet: 15 nodes, 8 cells; frames at 0, 1, …, 5 ms.
    assert_eq!(check_series(&out, 15, 8), 6);
    assert_eq!(s["frames"], 6);
}

#[test]
fn rigid_pendulum_without_vtk() {
    let dir = temp_dir("rigid_pendulum");
    let scene = r#"
[sheet]
youngs_modulus = "2e14 Pa"
poisson_ratio = 0.3
thickness = "0.01 m"
density = "7850 kg/m^3"
[pattern]
kind = "plate"
size = ["1 m", "0.1 m"]
elements = [2, 1]
[[supports]]
nodes = { near = [0, "0.05 m", 0] }
kind = "pinned"
[[connectors]]
kind = "tsda-ground"
nodes = { near = [0, "0.05 m", 0] }
stiffness = "1000 N*m/rad"
axis = [0, 0, 1]
[world]
gravity = [0, -9.81, 0]
[effects]
gravity = true
connectors = true
[integrator]
kind = "generalized-alpha"
time_step = "1 ms"
duration = "20 ms"
[[probes]]
name = "tip"
nodes = { near = ["1 m", "0.05 m", 0] }
[output]
vtk = false
"#;
    let (o, out) = run_scene(&dir, scene);
    assert!(o.status.success(), "{}", stderr(&o));
    let (header, rows) = csv(&out.join("probes.csv"));
    assert_eq!(header, ["time", "tip.x", "tip.y", "tip.z"]);
    assert_eq!(rows.len(), 21);
    assert!(rows[20][2] < 0.05, "the tip swings down");
    assert!(!out.join("frames").exists() && !out.join("series.pvd").exists());
    let s = summary(&out);
    assert_eq!(s["frames"], 0);
    assert_eq!(s["effects"], serde_json::json!(["membrane", "bending", "gravity", "connectors"]));
}

#[test]
fn soft_pendulum_newmark_modified_newton() {
    let dir = temp_dir("soft_pendulum");
    let scene = r#"
[sheet]
youngs_modulus = "1 MPa"
poisson_ratio = 0.47
thickness = "1 mm"
density = "1100 kg/m^3"
[pattern]
kind = "plate"
size = ["100 mm", "100 mm"]
elements = [2, 2]
[[supports]]
nodes = "corner-x0y0"
kind = "pinned"
[[supports]]
nodes = "corner-x0y1"
kind = "pinned"
[[connectors]]
kind = "tsda-ground"
nodes = "corner-x0y0"
stiffness = "0.1 N*mm/rad"
damping = "0.001 N*mm*s/rad"
axis = [0, 1, 0]
[[connectors]]
kind = "tsda-ground"
nodes = "corner-x0y1"
stiffness = "0.1 N*mm/rad"
damping = "0.001 N*mm*s/rad"
axis = [0, 1, 0]
[world]
gravity = [0, 0, -9.81]
[effects]
gravity = true
connectors = true
[integrator]
kind = "newmark"
time_step = "1 ms"
duration = "20 ms"
newton = "modified"
[[probes]]
name = "tip"
nodes = { near = ["100 mm", "50 mm", 0] }
[[probes]]
name = "edge"
nodes = "edge-x1"
[output]
frame_interval = "10 ms"
"#;
    let (o, out) = run_scene(&dir, scene);
    assert!(o.status.success(), "{}", stderr(&o));
    let (header, rows) = csv(&out.join("probes.csv"));
    assert_eq!(header.len(), 7);
    assert_eq!(rows.len(), 21);
    // The edge probe is the mean of its three nodes: its y is the plate's mid-line.
    assert!((rows[0][5] - 0.05).abs() < 1e-12);
    assert!(rows[20][3] < 0.0, "the free edge falls");
    let (_, e) = csv(&out.join("energy.csv"));
    assert!(e[20][6] > 0.0, "connector dampers dissipate");
    let s = summary(&out);
    assert_eq!(s["integrator"]["kind"], "newmark");
    assert_eq!(s["integrator"]["newton"], "modified");
    assert!(s["factorizations"].as_u64().unwrap() < s["newton_iterations"].as_u64().unwrap());
    // Frames at 0, 10, 20 ms.
    assert_eq!(check_series(&out, 9, 4), 3);
}

#[test]
fn miura_small_run() {
    let dir = temp_dir("miura");
    let scene = r#"
[sheet]
youngs_modulus = "7.09 GPa"
poisson_ratio = 0.187
thickness = "0.127 mm"
density = "1384 kg/m^3"
[pattern]
kind = "miura-ori"
cells = [1, 1]
a = "20 mm"
b = "20 mm"
gamma = "60 deg"
zigzag_fold_angle = "80 deg"
elements_per_facet = [1, 1]
[creases]
stiffness_per_length = "0.188 N/rad"
damping_per_node = "2e-5 N*mm*s/rad"
[[supports]]
nodes = "corner-00"
kind = "pinned"
[[supports]]
nodes = "corner-10"
kind = "pinned"
[[masses]]
nodes = "corner-01"
mass = "40.56 g"
[effects]
gravity = true
masses = true
crease_springs = true
crease_damping = true
[integrator]
kind = "generalized-alpha"
time_step = "0.2 ms"
duration = "2 ms"
[[probes]]
name = "payload"
nodes = "corner-01"
[[probes]]
name = "zigzag"
kind = "fold-angle"
nodes = "zigzag-creases"
[output]
frame_interval = "1 ms"
"#;
    let (o, out) = run_scene(&dir, scene);
    assert!(o.status.success(), "{}", stderr(&o));
    let (header, rows) = csv(&out.join("probes.csv"));
    assert_eq!(header, ["time", "payload.x", "payload.y", "payload.z", "zigzag.fold_angle"]);
    assert_eq!(rows.len(), 11);
    assert!((rows[0][4].abs() - 80f64.to_radians()).abs() < 1e-6, "zigzag rest angle {}", rows[0][4]);
    // 1 × 1 cell of 2 × 2 facets, one plate each: 9 nodes, 4 cells; frames at 0, 1, 2 ms.
    assert_eq!(check_series(&out, 9, 4), 3);
}

#[test]
fn static_run_has_one_row_per_load_step() {
    let dir = temp_dir("static");
    let scene = r#"
[sheet]
youngs_modulus = "7.09 GPa"
poisson_ratio = 0.187
thickness = "1 mm"
density = "1384 kg/m^3"
[pattern]
kind = "plate"
size = ["40 mm", "20 mm"]
elements = [2, 1]
[[supports]]
nodes = "edge-x0"
kind = "clamped"
[[loads]]
kind = "force"
nodes = "edge-x1"
force = [0, 0, "-1 mN"]
[effects]
gravity = true
loads = true
[integrator]
kind = "static"
load_steps = 4
[[probes]]
name = "tip"
nodes = "edge-x1"
"#;
    let (o, out) = run_scene(&dir, scene);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).starts_with("completed: 1 load factor in 4 load levels"), "{}", stdout(&o));
    let (_, rows) = csv(&out.join("probes.csv"));
    let times: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    assert_eq!(times, [0.0, 0.25, 0.5, 0.75, 1.0]);
    // Gravity and the load are stepped in with the load factor: the deflection grows with λ,
    // nearly linearly for this small sag.
    let w: Vec<f64> = rows.iter().map(|r| r[3]).collect();
    assert_eq!(w[0], 0.0);
    assert!(w[1] < 0.0 && w[2] < w[1] && w[4] < w[3]);
    assert!((w[1] / w[4] - 0.25).abs() < 0.02, "first level deflects a quarter: {w:?}");
    let s = summary(&out);
    assert_eq!(s["time_is_load_factor"], true);
    assert_eq!(s["accepted_steps"], 4);
    assert!(s["condition_estimate"].as_f64().unwrap() > 1.0);
    assert_eq!(check_series(&out, 6, 2), 5);
}

#[test]
fn templates_pass_check() {
    let dir = temp_dir("templates");
    for kind in ["plate", "simple-fold", "miura-ori", "pendulum"] {
        let o = origami(&["new", kind]);
        assert!(o.status.success(), "new {kind}: {}", stderr(&o));
        let text = stdout(&o);
        assert!(text.lines().next().unwrap().starts_with('#'), "{kind}: documented");
        let path = dir.join(format!("{kind}.toml"));
        std::fs::write(&path, text).unwrap();
        let c = origami(&["check", path.to_str().unwrap()]);
        assert!(c.status.success(), "check {kind}: {}", stderr(&c));
        let report = stdout(&c);
        assert!(report.contains("DOF:") && report.contains("effects on:"), "{report}");
    }
    let o = origami(&["new", "crane"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("plate, simple-fold, miura-ori, pendulum"), "{}", stderr(&o));
}

#[test]
fn paper_scenes_pass_check() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../validation/scenes");
    for (name, dof) in [("rigid-pendulum", 135), ("soft-pendulum", 225), ("simple-fold", 420), ("miura-2x2", 1755)] {
        let path = root.join(format!("{name}.toml"));
        let o = origami(&["check", path.to_str().unwrap()]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        assert!(stdout(&o).contains(&format!("DOF: {dof} total")), "{name}: {}", stdout(&o));
    }
}

#[test]
fn invalid_scenes_exit_2_naming_key_and_line() {
    let dir = temp_dir("invalid");
    let good = simple_fold("[2, 2]", "0.5 ms", "5 ms", "");
    let cases: Vec<(&str, String, &str, usize)> = vec![
        ("wrong units", good.replace("\"0.127 mm\"", "\"7 kg\""), "sheet.thickness", 6),
        ("unknown key", good.replace("thickness =", "thicknes ="), "sheet.thicknes", 6),
        ("missing value", good.replace("thickness = \"0.127 mm\"\n", ""), "sheet.thickness", 3),
        ("unknown node set", good.replace("\"top-edge\"", "\"top-edgee\""), "supports[0].nodes", 18),
        ("NaN", good.replace("0.187", "nan"), "sheet.poisson_ratio", 5),
        ("out of range", good.replace("0.187", "0.7"), "sheet.poisson_ratio", 5),
        (
            "key of another kind",
            good.replace("kind = \"generalized-alpha\"", "kind = \"generalized-alpha\"\nload_steps = 3"),
            "integrator.load_steps",
            30,
        ),
        ("negative step", good.replace("\"0.5 ms\"", "\"-0.5 ms\""), "integrator.time_step", 30),
        ("huge mesh", good.replace("[2, 2]", "[10000, 10000]"), "pattern.elements_per_facet", 13),
    ];
    for (what, scene, key, line) in cases {
        let (o, out) = run_scene(&dir, &scene);
        let msg = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{what}: {msg}");
        assert!(msg.contains(&format!("`{key}`")), "{what}: key `{key}` in {msg}");
        assert!(msg.contains(&format!("line {line}")), "{what}: line {line} in {msg}");
        assert!(!out.join("summary.json").exists(), "{what}: no run");
        let c = origami(&["check", dir.join("scene.toml").to_str().unwrap()]);
        assert_eq!(c.status.code(), Some(2), "check, {what}");
        assert!(stderr(&c).contains(&format!("`{key}`")), "check, {what}");
    }
    // TOML syntax error: the line is named.
    let (o, _) = run_scene(&dir, &good.replace("density = \"1384 kg/m^3\"", "density = "));
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("line 7"), "{}", stderr(&o));
    // Unreadable file, bad usage, empty and binary input: exit 2, no panic.
    for args in [
        vec!["run", "/nonexistent/scene.toml"],
        vec!["check"],
        vec!["run"],
        vec!["frobnicate"],
        vec![],
        vec!["run", "x.toml", "--bogus"],
    ] {
        let o = origami(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"));
    }
    for junk in ["", "\u{0}\u{1}\u{2}", "[[[", "sheet = 3", "[sheet]\nyoungs_modulus = \"1e400 Pa\""] {
        let (o, _) = run_scene(&dir, junk);
        assert_eq!(o.status.code(), Some(2), "{junk:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"));
    }
}

#[test]
fn diverging_run_exits_1_and_keeps_its_output() {
    let dir = temp_dir("diverging");
    // A 10 ms step is far too coarse for the falling payload; no halvings allowed.
    let (o, out) = run_scene(&dir, &simple_fold("[2, 2]", "10 ms", "0.5 s", "max_step_halvings = 0"));
    let msg = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{msg}");
    assert!(msg.contains("failed: time step failed at t = "), "{msg}");
    assert!(msg.contains("residual") && msg.contains("worst DOF"), "{msg}");
    assert!(!msg.contains("panicked"));
    let s = summary(&out);
    assert_eq!(s["status"], "failed");
    let reason = s["failure"].as_str().unwrap();
    assert!(reason.contains("worst DOF"), "{reason}");
    let accepted = s["accepted_steps"].as_u64().unwrap() as usize;
    assert!(accepted >= 1, "some good steps before the failure");
    assert!(s["rejected_steps"].as_u64().unwrap() >= 1);
    // The rejected attempt is listed, and it is the failure itself (no halvings allowed).
    let log = s["rejections"].as_array().unwrap();
    assert_eq!(log.len() as u64, s["rejected_steps"].as_u64().unwrap());
    assert!(reason.contains(log[0]["worst_dof_description"].as_str().unwrap()), "{reason} vs {}", log[0]);
    let (header, rows) = csv(&out.join("probes.csv"));
    assert_eq!(header.len(), 5);
    assert_eq!(rows.len(), accepted + 1, "initial state + every accepted step");
    let t_last = rows.last().unwrap()[0];
    assert!((t_last - s["final_time"].as_f64().unwrap()).abs() < 1e-12);
    assert!(msg.contains(&format!("t = {t_last}")), "fails at the step after the last good one: {msg}");
    let (_, e) = csv(&out.join("energy.csv"));
    assert_eq!(e.len(), rows.len());
    // The last good state is a frame too, and the series is valid.
    let frames = check_series(&out, 15, 8);
    assert_eq!(frames, rows.len());
}

#[test]
fn no_progress_bar_when_stderr_is_not_a_terminal_and_reruns_replace_frames() {
    let dir = temp_dir("no_progress");
    let path = dir.join("scene.toml");
    let out = dir.join("out");
    std::fs::write(&path, simple_fold("[1, 1]", "1 ms", "4 ms", "")).unwrap();
    // A stale frame from an earlier, longer run must not survive into this series.
    std::fs::create_dir_all(out.join("frames")).unwrap();
    std::fs::write(out.join("frames/frame_00099.vtu"), "stale").unwrap();
    let o = origami(&["run", path.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains('\r'), "no progress bar on a pipe: {:?}", stderr(&o));
    assert!(stderr(&o).contains("DOF"), "the build summary is shown without --quiet");
    assert_eq!(check_series(&out, 6, 2), 5);
    let help = origami(&["help"]);
    assert!(help.status.success() && stdout(&help).contains("origami run SCENE.toml"));
}
