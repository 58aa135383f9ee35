//! A whole scene with a rigid body through the run pipeline: a steel sphere on a ball joint to
//! ground swings beside a clamped plate; probes.csv follows a body point that stays on its circle
//! about the joint, and every frame has a well-formed body surface file listed in bodies.pvd.

use origami_run::{load_scene, run, RunOptions, RunStatus};
use std::sync::Arc;

const SCENE: &str = r#"
title = "sphere pendulum beside a plate"
[sheet]
youngs_modulus = "7.09 GPa"
poisson_ratio = 0.187
thickness = "0.127 mm"
density = "1384 kg/m^3"
[pattern]
kind = "plate"
size = ["40 mm", "20 mm"]
elements = [2, 1]
[[supports]]
nodes = "edge-x0"
kind = "clamped"
[[bodies]]
name = "bob"
density = "7850 kg/m^3"
shape = { kind = "sphere", radius = "5 mm" }
center = ["100 mm", "0 mm", "-34.641 mm"]   # 40 mm from the joint, 30° off the vertical
attach = { ground = ["80 mm", "0 mm", "0 mm"] }
[[bodies]]
name = "block"
mass = "10 g"
inertia = [[2e-7, 0, 0], [0, 3e-7, 0], [0, 0, 4e-7]]
center = ["0 mm", "30 mm", "0 mm"]
[effects]
gravity = true
rigid_bodies = true
[integrator]
kind = "generalized-alpha"
rho_inf = 0.8
time_step = "1 ms"
duration = "20 ms"
[[probes]]
name = "tip"
nodes = "edge-x1"
[[probes]]
name = "bob"
body = "bob"
point = ["105 mm", "0 mm", "-34.641 mm"]
[output]
frame_interval = "10 ms"
"#;

#[test]
fn a_body_scene_records_body_probes_and_body_frames() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("origami-run-bodies");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("scene.toml");
    std::fs::write(&path, SCENE).unwrap();
    let built = Arc::new(load_scene(&path, &[]).unwrap());
    assert_eq!(built.bodies.len(), 2);
    let options = RunOptions::new("scene.toml", dir.join("out"));
    let summary = run(&built, &options, &mut ()).unwrap();
    assert_eq!(summary.status, RunStatus::Completed, "{:?}", summary.failure);
    assert_eq!(summary.plate_elements, 2);
    let probes = std::fs::read_to_string(options.out.join("probes.csv")).unwrap();
    let mut lines = probes.lines();
    assert_eq!(lines.next().unwrap(), "time,tip.x,tip.y,tip.z,bob.x,bob.y,bob.z");
    // The probe point (5 mm beside the centre) keeps its distance from the fixed joint, and moves.
    let r0 = (0.025f64.powi(2) + 0.034641f64.powi(2)).sqrt();
    let (mut rows, mut moved) = (0, 0.0_f64);
    for l in lines {
        let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
        let r = ((v[4] - 0.08).powi(2) + v[5].powi(2) + v[6].powi(2)).sqrt();
        assert!((r - r0).abs() < 1e-6 * r0, "t = {}: distance {r} from the joint, {r0} at the start", v[0]);
        moved = moved.max((v[4] - 0.105).abs());
        rows += 1;
    }
    assert!(rows >= 20 && moved > 1e-4, "{rows} rows, the point moved {moved} m");
    let frames = options.out.join("frames");
    let series = std::fs::read_to_string(options.out.join("bodies.pvd")).unwrap();
    let mut count = 0;
    for k in 0..summary.frames {
        let name = format!("frames/bodies_{k:05}.vtu");
        assert!(series.contains(&name), "{name} listed in bodies.pvd");
        let xml = std::fs::read_to_string(options.out.join(&name)).unwrap();
        let mut reader = quick_xml::Reader::from_str(&xml);
        loop {
            match reader.read_event() {
                Ok(quick_xml::events::Event::Eof) => break,
                Ok(_) => {}
                Err(e) => panic!("{name}: {e}"),
            }
        }
        assert!(xml.contains("NumberOfCells=\"") && xml.contains("Name=\"types\""));
        count += 1;
    }
    assert!(count >= 2 && frames.join("frame_00000.vtu").exists());
}
